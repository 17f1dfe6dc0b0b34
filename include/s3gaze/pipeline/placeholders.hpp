// pipeline/placeholders.hpp: stand-in slots used by pipeline::default_config until (or
// unless) the real components are plugged in. Each is small, deterministic, allocation-free
// and honest about what it is NOT:
//
//   energy_vad_features   frame energy (dB) + a threshold voice-activity detector, 25 ms
//                         window / 10 ms hop. Not MFCC/filterbank/SSC: those fields stay 0.
//   turn_heuristic_aversion  p_avert from turn timing only (speakers look away early in a
//                         turn and come back near the end of a sentence; listeners mostly
//                         look at the speaker). Not the paper's network.
//   simple_planner        the paper's state machine thresholds (|dp| > 0.2 around 0.5), the
//                         salience random walk with kappa = 1.33 and shifted-gamma fixations,
//                         ambient aversion points around the partner, script overrides,
//                         look-at tags, salience capture (tau = 0.5), partner = last other
//                         speaker. A reduced version of the planner issue's design.
//   proportional_ik       head takes a fixed share of the gaze rotation (45% yaw, 30% pitch)
//                         through a critically damped spring; eyes converge on the target
//                         from the current head pose, clamped to +-45 / +-35 degrees.
//   blink_gesture_motion  blinks at shifted-gamma intervals and on large gaze shifts; nod and
//                         shake gestures from tags.
//   energy_rhythm         small head pitch bobbing following speech energy. Not a learned
//                         rhythm model.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "../core/math.hpp"
#include "../core/ring_buffer.hpp"
#include "../core/rng.hpp"
#include "../gaze/scene.hpp"
#include "slots.hpp"

namespace s3gaze::pipeline::placeholder {

/// The feature fields the audio front end produces; here only energy_db and speech are set.
struct feature_frame {
  float mfcc[13];
  float logfbank[26];
  float ssc[26];
  float mel[64];
  float energy_db;
  float f0_hz;
  bool voiced;
  bool speech;
};

/// Energy + threshold VAD, streaming, block-size invariant. Frame j covers samples
/// [j*160, j*160 + 400) of the stream (zero before the start), like python_speech_features.
class energy_vad_features {
 public:
  using frame_type = feature_frame;
  static constexpr int k_window = 400;
  static constexpr int k_hop = 160;
  /// Samples after a frame's start before it can be pulled.
  static constexpr int k_lookahead_samples = k_window;
  static constexpr float k_threshold_db = -45.f;  ///< speech above this frame energy
  static constexpr int k_onset_frames = 2;        ///< consecutive frames above to start
  static constexpr int k_hangover_frames = 20;    ///< frames below before speech ends

  void reset() noexcept { *this = energy_vad_features(); }
  void push(const float* x, std::size_t n) noexcept {
    for (std::size_t i = 0; i < n; ++i) {
      m_buf[m_pos] = x[i];
      m_pos = (m_pos + 1) % k_window;
      ++m_seen;
      if (m_seen >= k_window && (m_seen - k_window) % k_hop == 0) emit();
    }
  }
  bool pull(frame_type& f) noexcept {
    if (m_out.empty()) return false;
    f = m_out.pop();
    return true;
  }

 private:
  void emit() noexcept {
    double e = 0.0;
    for (int i = 0; i < k_window; ++i) e += static_cast<double>(m_buf[i]) * m_buf[i];
    feature_frame f{};
    f.energy_db = static_cast<float>(10.0 * std::log10(e / k_window + 1e-10));
    if (f.energy_db > k_threshold_db) {
      ++m_above;
      m_below = 0;
    } else {
      m_above = 0;
      ++m_below;
    }
    if (!m_speech && m_above >= k_onset_frames) m_speech = true;
    if (m_speech && m_below > k_hangover_frames) m_speech = false;
    f.speech = m_speech;
    f.voiced = m_speech;
    (void)m_out.push(f);  // the pipeline pulls after every hop: never more than 4 queued
  }
  float m_buf[k_window] = {};
  int m_pos = 0;
  long long m_seen = 0;
  int m_above = 0, m_below = 0;
  bool m_speech = false;
  ring_buffer<feature_frame, 8> m_out;
};

/// p_avert from turn timing. Smoothed (time constant 0.3 s) with a slow random component.
class turn_heuristic_aversion {
 public:
  void reset(rng r) noexcept {
    m_rng = r;
    m_p = 0.2f;
    m_noise = 0.f;
  }
  template <class Frame>
  float step(const aversion_input<Frame>& in) noexcept {
    float target;
    if (in.self_turn.speaking) {
      // Kendon 1967 / Argyle & Cook: speakers avert at the start of an utterance and look
      // back when they are about to yield the turn.
      target = in.self_turn.since_turn_start_s < 1.5 ? 0.8f : 0.55f;
      if (in.self_turn.until_sentence_end_s >= 0.0 && in.self_turn.until_sentence_end_s < 0.6)
        target = 0.15f;
    } else {
      target = in.partner_turn.speaking ? 0.2f : 0.35f;
    }
    // An Ornstein-Uhlenbeck-like wander so states change within long stretches too.
    m_noise += static_cast<float>(-0.02 * m_noise + 0.06 * m_rng.normal());
    m_noise = clamp(m_noise, -0.45f, 0.45f);
    const float a = static_cast<float>(k_tick_s / 0.3);
    m_p += a * (target + m_noise - m_p);
    return clamp(m_p, 0.f, 1.f);
  }

 private:
  rng m_rng{1};
  float m_p = 0.2f;
  float m_noise = 0.f;
};

/// The reduced S3 planner (see the file comment).
template <class Scene>
class simple_planner {
 public:
  static constexpr std::size_t k_max_agents = Scene::k_max_agents;
  static constexpr std::size_t k_max_hotspots = Scene::k_max_hotspots;
  static constexpr int k_lookahead_ticks = 0;
  static constexpr float k_kappa = 1.33f;
  static constexpr double k_fix_shape = 1.2394, k_fix_scale = 0.1880, k_fix_loc = 0.08;

  void reset(const Scene& scene, rng r) noexcept {
    m_scene = &scene;
    m_rng = r;
    for (std::size_t a = 0; a < k_max_agents; ++a) m_agent[a] = agent_state{};
    for (std::size_t a = 0; a < scene.agents.size(); ++a) {
      m_agent[a].partner = scene.default_partner(a);
      m_agent[a].last_speaker = m_agent[a].partner;
    }
    for (std::size_t h = 0; h < k_max_hotspots; ++h) m_prev_salience[h] = 0.f;
    m_first = true;
  }

  void step(const planner_input<k_max_agents>& in, gaze_decision* out) noexcept {
    const Scene& sc = *m_scene;
    const std::size_t n = in.n_agents;
    const double t = in.t_s;
    // Partner re-registration (N-party): the partner is the other agent who spoke last.
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b)
        if (b != a && in.speaking[b]) m_agent[a].last_speaker = static_cast<int>(b);
    for (std::size_t a = 0; a < n; ++a) {
      agent_state& s = m_agent[a];
      gaze_decision& d = out[a];
      d.shift = false;
      if (n > 2 && s.last_speaker >= 0 && s.last_speaker != s.partner) {
        s.partner = s.last_speaker;
        if (s.state == 0) d.shift = true;
      }
      const vec3 partner_pt =
          s.partner >= 0 ? sc.agents[static_cast<std::size_t>(s.partner)].eye_midpoint()
                         : vec3(sc.agents[a].local_to_world(vec3(0, 0, 2)));
      // Script overrides.
      bool force_focus = false, force_avert = false;
      int look_hotspot = -1, look_agent = -1;
      unsigned dir_mask = 0;  // bit 0 up, 1 down, 2 left, 3 right
      for (const tag_span& tg : in.tags) {
        if (tg.agent != a || !tg.active_at(t)) continue;
        switch (tg.kind) {
          case tag_kind::no_aversion: force_focus = true; break;
          case tag_kind::aversion: force_avert = true; break;
          case tag_kind::look_at:
            look_hotspot = tg.hotspot;
            look_agent = tg.target_agent;
            break;
          case tag_kind::avert_up: dir_mask |= 1u; break;
          case tag_kind::avert_down: dir_mask |= 2u; break;
          case tag_kind::avert_left: dir_mask |= 4u; break;
          case tag_kind::avert_right: dir_mask |= 8u; break;
          default: break;
        }
      }
      // Salience capture: a hotspot whose salience rises above 0.5 draws the gaze for 1 s.
      for (std::size_t h = 0; h < sc.hotspots.size(); ++h) {
        const float sal = sc.hotspots[h].salience_at(t);
        if (!m_first && sal > 0.5f && m_prev_salience[h] <= 0.5f && !force_focus) {
          s.capture = static_cast<int>(h);
          s.capture_until = t + 1.0;
        }
      }
      if (s.capture >= 0 && t >= s.capture_until) s.capture = -1;

      const float p = in.p_avert[a];
      if (m_first) s.p_ref = p;
      std::uint8_t want = s.state;
      if (s.state == 0 && p > 0.5f && p - s.p_ref > 0.2f) want = 1;
      if (s.state == 1 && p < 0.5f && s.p_ref - p > 0.2f) want = 0;
      if (want != s.state) s.p_ref = p;
      // Keep the reference moving with p inside a state so |dp| is measured from the extreme
      // reached since the last transition (focus: lowest p, averted: highest p).
      if (s.state == 0 && p < s.p_ref) s.p_ref = p;
      if (s.state == 1 && p > s.p_ref) s.p_ref = p;
      if (force_focus) want = 0;
      if (force_avert || look_hotspot >= 0 || look_agent >= 0 || s.capture >= 0) want = 1;

      if (look_hotspot >= 0 || look_agent >= 0 || s.capture >= 0) {
        const int h = look_hotspot >= 0 ? look_hotspot : s.capture;
        std::int16_t tgt;
        vec3 pt;
        if (look_agent >= 0 && look_hotspot < 0) {
          tgt = static_cast<std::int16_t>(look_agent);
          pt = sc.agents[static_cast<std::size_t>(look_agent)].eye_midpoint();
        } else {
          tgt = static_cast<std::int16_t>(n + static_cast<std::size_t>(h));
          pt = sc.hotspots[static_cast<std::size_t>(h)].position_at(t);
        }
        if (s.target != tgt) d.shift = true;
        s.target = tgt;
        s.point = pt;
        s.state = 1;
      } else if (want == 0) {
        if (s.state != 0 || s.target != s.partner) d.shift = true;
        s.state = 0;
        s.target = static_cast<std::int16_t>(s.partner);
        s.point = partner_pt;
      } else {
        if (s.state != 1 || t >= s.next_shift_s || s.target >= static_cast<int>(n) || dir_mask != s.dir_mask) {
          choose_aversion(a, t, partner_pt, dir_mask, s);
          d.shift = true;
        }
        s.state = 1;
      }
      s.dir_mask = dir_mask;
      d.look_at = s.point;
      d.state = s.state;
      d.target = s.target;
    }
    for (std::size_t h = 0; h < sc.hotspots.size(); ++h) m_prev_salience[h] = sc.hotspots[h].salience_at(t);
    m_first = false;
  }

 private:
  struct agent_state {
    int partner = -1;
    int last_speaker = -1;
    std::uint8_t state = 0;
    float p_ref = 0.f;
    std::int16_t target = -1;
    vec3 point{0, 0, 0};
    double next_shift_s = 0.0;
    int capture = -1;
    double capture_until = 0.0;
    unsigned dir_mask = 0;
  };

  // The paper's walk: p_i = s_i exp(-kappa max(1, 1/dur) |v_i - v_prev|), then sampling.
  // Candidates: hotspots and 6 ambient points around the partner (up, down, left, right,
  // up-left, up-right) at 10-18 degrees from the partner direction.
  void choose_aversion(std::size_t a, double t, const vec3& partner_pt, unsigned dir_mask,
                       agent_state& s) noexcept {
    const Scene& sc = *m_scene;
    const gaze::agent& ag = sc.agents[a];
    const vec3 eye = ag.eye_midpoint();
    vec3 to_p = partner_pt - eye;
    const float dist = std::max(0.3f, to_p.norm());
    const vec3 fwd = to_p / dist;
    vec3 left = vec3(0, 1, 0).cross(fwd);
    if (left.norm() < 1e-4f) left = ag.left();
    left.normalize();
    const vec3 up = fwd.cross(left).normalized();
    const float amp = ag.style.aversion_amplitude;
    constexpr std::size_t k_ambient = 6;
    // (left, up) unit offsets; weights follow the calibration's rough proportions
    // (sideways and down more common than up).
    static constexpr float dirs[k_ambient][3] = {{0.f, 1.f, 0.12f},  {0.f, -1.f, 0.2f},
                                                 {1.f, 0.f, 0.25f},  {-1.f, 0.f, 0.25f},
                                                 {0.7f, 0.7f, 0.09f}, {-0.7f, 0.7f, 0.09f}};
    vec3 cand[k_ambient + k_max_hotspots];
    double w[k_ambient + k_max_hotspots];
    std::size_t nc = 0;
    const float ang = static_cast<float>(deg2rad(m_rng.uniform(10.0, 18.0))) * amp;
    const float dur = static_cast<float>(s.next_shift_s > 0 ? std::max(0.05, t - (s.next_shift_s - 0.3)) : 1.0);
    const float kappa = k_kappa * std::max(1.f, 1.f / dur);
    const vec3 prev = s.point.allFinite() && s.point.norm() > 0 ? vec3((s.point - eye).normalized())
                                                               : fwd;
    for (std::size_t i = 0; i < k_ambient; ++i) {
      const float lx = dirs[i][0], uy = dirs[i][1];
      float sal = dirs[i][2];
      if (dir_mask) {
        const bool ok_dir = ((dir_mask & 1u) && uy > 0) || ((dir_mask & 2u) && uy < 0) ||
                            ((dir_mask & 4u) && lx > 0) || ((dir_mask & 8u) && lx < 0);
        if (!ok_dir) sal = 0.f;
      }
      const vec3 dir = (fwd + std::tan(ang) * (left * lx + up * uy)).normalized();
      cand[nc] = eye + dir * dist;
      w[nc] = sal * std::exp(-kappa * (dir - prev).norm());
      ++nc;
    }
    for (std::size_t h = 0; h < sc.hotspots.size(); ++h) {
      const vec3 pt = sc.hotspots[h].position_at(t);
      const vec3 dir = (pt - eye).normalized();
      float sal = sc.hotspots[h].salience_at(t);
      if (dir_mask) {
        const float lx = dir.dot(left), uy = dir.dot(up);
        const bool ok_dir = ((dir_mask & 1u) && uy > 0) || ((dir_mask & 2u) && uy < 0) ||
                            ((dir_mask & 4u) && lx > 0) || ((dir_mask & 8u) && lx < 0);
        if (!ok_dir) sal = 0.f;
      }
      // Things behind the agent are not candidates.
      if (dir.dot(ag.forward()) < -0.2f) sal = 0.f;
      cand[nc] = pt;
      w[nc] = sal * std::exp(-kappa * (dir - prev).norm());
      ++nc;
    }
    const std::size_t pick = m_rng.categorical(span<const double>(w, nc));
    s.point = cand[pick];
    s.target = pick < k_ambient ? std::int16_t(-1)
                                : static_cast<std::int16_t>(sc.agents.size() + (pick - k_ambient));
    // Hold an aversion target for a few fixations (the shifted gamma gives ~0.3 s each).
    double hold = 0.0;
    for (int i = 0; i < 3; ++i) hold += m_rng.shifted_gamma(k_fix_shape, k_fix_scale, k_fix_loc);
    s.next_shift_s = t + hold;
  }

  const Scene* m_scene = nullptr;
  rng m_rng{1};
  agent_state m_agent[k_max_agents];
  float m_prev_salience[k_max_hotspots > 0 ? k_max_hotspots : 1] = {};
  bool m_first = true;
};

/// Head takes a share of the gaze rotation; eyes make up the rest (see the file comment).
class proportional_ik {
 public:
  static constexpr float k_head_yaw_share = 0.45f, k_head_pitch_share = 0.30f;
  static constexpr float k_head_time_s = 0.18f;  ///< spring time constant of the head
  static constexpr float k_eye_time_s = 0.025f;  ///< fast first-order eye follow (saccade-like)
  static constexpr float k_eye_yaw_max = 0.785398f, k_eye_pitch_max = 0.610865f;

  void reset() noexcept { *this = proportional_ik(); }
  void step(const ik_input& in, agent_pose& out) noexcept {
    const gaze::agent& ag = *in.agent;
    const vec3 fwd = ag.forward(), left = ag.left(), up(0, 1, 0);
    const vec3 d = in.look_at - ag.eye_midpoint();
    const vec3 local(d.dot(left), d.dot(up), d.dot(fwd));
    const float gyaw = std::atan2(local.x(), local.z());
    const float gpitch = std::atan2(-local.y(), std::hypot(local.x(), local.z()));
    const float target[2] = {k_head_pitch_share * gpitch, k_head_yaw_share * gyaw};
    // Critically damped spring per axis (semi-implicit Euler at the tick rate).
    const float w = 1.f / k_head_time_s, dt = static_cast<float>(k_tick_s);
    for (int i = 0; i < 2; ++i) {
      const float acc = w * w * (target[i] - m_head[i]) - 2.f * w * m_vel[i];
      m_vel[i] += acc * dt;
      m_head[i] += m_vel[i] * dt;
    }
    const float head_pitch = m_head[0] + in.head_offset[0];
    const float head_yaw = m_head[1] + in.head_offset[1];
    const float head_roll = in.head_offset[2];
    out.head[0] = head_pitch;
    out.head[1] = head_yaw;
    out.head[2] = head_roll;
    // Eyes from the actual head pose: direction to the target in the head frame.
    const Eigen::Matrix3f r = (Eigen::AngleAxisf(head_yaw, vec3::UnitY()) *
                               Eigen::AngleAxisf(head_pitch, vec3::UnitX()) *
                               Eigen::AngleAxisf(head_roll, vec3::UnitZ()))
                                  .toRotationMatrix();
    const float half = 0.5f * ag.rig.interocular_m;
    for (int e = 0; e < 2; ++e) {
      const vec3 eye_local = r * vec3(e == 0 ? half : -half, 0.f, 0.f);
      const vec3 in_head = r.transpose() * (local - eye_local);
      float yaw = std::atan2(in_head.x(), in_head.z());
      float pitch = std::atan2(-in_head.y(), std::hypot(in_head.x(), in_head.z()));
      yaw = clamp(yaw, -k_eye_yaw_max, k_eye_yaw_max);
      pitch = clamp(pitch, -k_eye_pitch_max, k_eye_pitch_max);
      const float a = std::min(1.f, dt / k_eye_time_s);
      m_eye[e][0] += a * (pitch - m_eye[e][0]);
      m_eye[e][1] += a * (yaw - m_eye[e][1]);
    }
    out.eye_left[0] = m_eye[0][0];
    out.eye_left[1] = m_eye[0][1];
    out.eye_right[0] = m_eye[1][0];
    out.eye_right[1] = m_eye[1][1];
  }

 private:
  float m_head[2] = {0.f, 0.f};
  float m_vel[2] = {0.f, 0.f};
  float m_eye[2][2] = {{0.f, 0.f}, {0.f, 0.f}};
};

/// Blinks and scripted gestures.
class blink_gesture_motion {
 public:
  void reset(rng r) noexcept {
    m_rng = r;
    m_next_blink_s = 0.5 + m_rng.uniform(0.0, 2.0);
    m_blink_start_s = -1.0;
    m_last_gesture = -1.0;
  }
  /// Returns the blink closure; adds gesture rotation to `head_offset` (pitch, yaw, roll).
  float step(double t, std::uint8_t agent, bool gaze_shift, float shift_angle,
             span<const tag_span> tags, float* head_offset) noexcept {
    if (gaze_shift && shift_angle > 0.35f && t - m_blink_start_s > 0.5 && m_rng.bernoulli(0.5))
      m_blink_start_s = t;
    if (t >= m_next_blink_s) {
      m_blink_start_s = t;
      // Human blink intervals: a few seconds, right-skewed (gamma, mean ~3.6 s).
      m_next_blink_s = t + 0.6 + m_rng.gamma(2.0, 1.5);
    }
    float blink = 0.f;
    const double u = t - m_blink_start_s;
    if (m_blink_start_s >= 0 && u >= 0 && u < 0.25) blink = u < 0.07 ? float(u / 0.07) : float(1.0 - (u - 0.07) / 0.18);
    for (const tag_span& tg : tags) {
      if (tg.agent != agent || (tg.kind != tag_kind::nod && tg.kind != tag_kind::shake)) continue;
      const double g = t - tg.start_s;
      if (g < 0 || g >= 0.8) continue;
      const float s = static_cast<float>(std::sin(k_two_pi * g / 0.4) * (1.0 - g / 0.8));
      if (tg.kind == tag_kind::nod) head_offset[0] += 0.12f * s;
      else head_offset[1] += 0.15f * s;
    }
    return blink;
  }

 private:
  rng m_rng{1};
  double m_next_blink_s = 1.0;
  double m_blink_start_s = -1.0;
  double m_last_gesture = -1.0;
};

/// Speech-driven head bobbing: pitch follows the rise of energy while speaking.
class energy_rhythm {
 public:
  void reset() noexcept { *this = energy_rhythm(); }
  template <class Frame>
  void step(const Frame& f, float* head_offset) noexcept {
    const float e = f.speech ? clamp((f.energy_db + 45.f) / 30.f, 0.f, 1.f) : 0.f;
    m_fast += 0.35f * (e - m_fast);
    m_slow += 0.05f * (e - m_slow);
    m_pitch += 0.2f * (0.06f * (m_fast - m_slow) - m_pitch);
    m_yaw_phase += static_cast<float>(k_two_pi * 0.3 * k_tick_s);
    if (m_yaw_phase > static_cast<float>(k_two_pi)) m_yaw_phase -= static_cast<float>(k_two_pi);
    head_offset[0] += m_pitch;
    head_offset[1] += 0.02f * m_slow * std::sin(m_yaw_phase);
  }

 private:
  float m_fast = 0.f, m_slow = 0.f, m_pitch = 0.f, m_yaw_phase = 0.f;
};

}  // namespace s3gaze::pipeline::placeholder
