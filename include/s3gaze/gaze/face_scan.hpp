// SPDX-License-Identifier: MIT
// gaze/face_scan.hpp: eye contact is not a stare at one point. While an agent holds its gaze
// on another agent's face (the focus state), its fixations move about that face a few times
// a second, speakers more than listeners.
//
// The law (statistics of Dembinsky et al., ETRA 2024: fixations of 19 people in video
// conversation; docs/calibration.md §3, docs/models.md):
//   fixation duration  gamma with the fitted shape (2.96 while the agent speaks, 2.10 while
//                      it listens) scaled so that its median is the measured median (178 ms
//                      speaking, 211 ms listening; the published fits' scales, 75 and 125 ms,
//                      put their medians at 197 and 221 ms);
//   fixation point     on the partner's face plane (its left and up axes through its eye
//                      midpoint), drawn independently for each fixation from a normal
//                      distribution centred between the eyes and the mouth (a quarter of the
//                      way from the eye midpoint to the mouth: the eyes get most fixations),
//                      with an angular standard deviation of median_amplitude / 1.665 (the
//                      median distance between two independent 2-D normal draws is 1.665 sd),
//                      so the median fixation-to-fixation amplitude seen from the agent is
//                      1.95 deg speaking, 0.85 deg listening; held inside the face (the eyes'
//                      outer corners + 1 cm, from 1.5 cm above the eyes to 1 cm below the
//                      mouth, from the scene's head geometry: rig.interocular_m,
//                      rig.mouth_from_eyes).
// A fixation's point follows the partner when it moves (it is kept in the partner's face
// frame). The scanner only runs while the planner's decision is focus on an agent; any other
// decision resets it, and the next focus starts with a fresh fixation.
//
// Core header: no allocation, no exceptions; deterministic (its own random stream).
#pragma once

#include <cstdint>

#include "../core/math.hpp"
#include "../core/rng.hpp"
#include "scene.hpp"

namespace s3gaze::gaze {

struct face_scan_params {
  /// On by default; false: the eyes hold the partner's eye midpoint in eye contact (with
  /// microsaccades).
  bool enabled = true;
  // fixation durations: gamma(shape) scaled to the median (seconds)
  double speaking_shape = 2.96, speaking_median_s = 0.178;
  double listening_shape = 2.10, listening_median_s = 0.211;
  // median fixation-to-fixation amplitude seen from the agent (degrees)
  double speaking_amplitude_deg = 1.95, listening_amplitude_deg = 0.85;
  // the centre of the fixations: this fraction of the way from the eye midpoint to the mouth
  float centre_toward_mouth = 0.25f;
  // margins of the face box around the eyes and the mouth (metres)
  float side_margin_m = 0.01f, above_eyes_m = 0.015f, below_mouth_m = 0.01f;
  // the shortest fixation (seconds): a gamma draw below it is raised to it (one 10 ms tick)
  double min_fixation_s = 0.01;
  // after a gaze shift of the planner's (a turn to the partner), the first fixation lasts at
  // least this long, so that the head-and-eye shift ends before the fixations move (seconds;
  // the head's sub-movement takes about 0.6 s)
  double settle_s = 0.6;

  bool valid() const noexcept {
    return speaking_shape >= 1 && speaking_median_s > 0 && listening_shape >= 1 && listening_median_s > 0 &&
           speaking_amplitude_deg >= 0 && listening_amplitude_deg >= 0 && speaking_amplitude_deg < 20 &&
           listening_amplitude_deg < 20 && centre_toward_mouth >= 0 && centre_toward_mouth <= 1 &&
           side_margin_m >= 0 && above_eyes_m >= 0 && below_mouth_m >= 0 && min_fixation_s > 0 &&
           settle_s >= 0 && settle_s < 10;
  }
};

/// One agent's face scanner.
class face_scanner {
 public:
  /// Median distance between two independent draws of a 2-D normal, in standard deviations:
  /// 2 sqrt(ln 2).
  static constexpr double k_median_pair_distance_sd = 1.6651092223153954;

  /// Median of gamma(shape, 1): Chen & Rubin's approximation k - 1/3 + 8 / (405 k), within
  /// 0.2 % for k >= 2 and 1 % at k = 1 (the smallest shape valid() accepts).
  static constexpr double gamma_median(double k) noexcept { return k - 1.0 / 3.0 + 8.0 / (405.0 * k); }

  void reset(const face_scan_params& p, std::uint64_t seed) noexcept {
    m_p = p;
    m_scale[1] = p.speaking_median_s / gamma_median(p.speaking_shape);
    m_scale[0] = p.listening_median_s / gamma_median(p.listening_shape);
    m_rng = rng(seed);
    m_active = false;
    m_target = -1;
    m_next_t = 0.0;
    m_fixations = 0;
  }

  /// One decision tick at time t_s: `me` looks at `face` (the agent `target`, posed at t_s)
  /// in the focus state; `speaking` = this agent speaks now; `shift` = the planner chose this
  /// gaze target at this tick. Returns the fixation point (world) and sets `new_fixation` when
  /// a fixation starts at this tick.
  vec3 step(double t_s, const agent& me, const agent& face, int target, bool speaking, bool shift,
            bool& new_fixation) noexcept {
    new_fixation = false;
    const bool settle = shift || !m_active || target != m_target;
    if (settle || t_s >= m_next_t) {
      draw(me, face, speaking);
      m_active = true;
      m_target = target;
      double d = speaking ? m_rng.gamma(m_p.speaking_shape, m_scale[1]) : m_rng.gamma(m_p.listening_shape, m_scale[0]);
      if (!(d >= m_p.min_fixation_s)) d = m_p.min_fixation_s;
      if (settle && d < m_p.settle_s) d = m_p.settle_s;
      m_next_t = t_s + d;
      new_fixation = true;
      ++m_fixations;
    }
    return point_on(face);
  }
  /// The decision is not focus on an agent: the next focus starts afresh.
  void idle() noexcept { m_active = false; }

  long long fixation_count() const noexcept { return m_fixations; }

 private:
  void draw(const agent& me, const agent& face, bool speaking) noexcept {
    const vec3 d = face.eye_midpoint() - me.eye_midpoint();
    const double dist = static_cast<double>(d.norm());
    const double amp = (speaking ? m_p.speaking_amplitude_deg : m_p.listening_amplitude_deg) * (k_pi / 180.0);
    const double sd_m = dist * amp / k_median_pair_distance_sd;  // small angles: tan(x) = x within 0.04 % at 2 deg
    const float iod = face.rig.interocular_m;
    const vec3 m = face.rig.mouth_from_eyes;  // head-local: x left, y up, z forward
    const float cu = m_p.centre_toward_mouth * m.x(), cv = m_p.centre_toward_mouth * m.y();
    float u = cu + static_cast<float>(m_rng.normal(0.0, sd_m));
    float v = cv + static_cast<float>(m_rng.normal(0.0, sd_m));
    const float half = 0.5f * iod + m_p.side_margin_m;
    const float top = m_p.above_eyes_m, bottom = (m.y() < 0.f ? m.y() : 0.f) - m_p.below_mouth_m;
    u = u < -half ? -half : (u > half ? half : u);
    v = v < bottom ? bottom : (v > top ? top : v);
    m_u = u;
    m_v = v;
  }
  vec3 point_on(const agent& face) const noexcept { return face.local_to_world(vec3(m_u, m_v, 0.0f)); }

  face_scan_params m_p{};
  double m_scale[2] = {1.0, 1.0};  // gamma scales: listening, speaking
  rng m_rng{};
  bool m_active = false;
  int m_target = -1;
  double m_next_t = 0.0;
  float m_u = 0.f, m_v = 0.f;
  long long m_fixations = 0;
};

}  // namespace s3gaze::gaze
