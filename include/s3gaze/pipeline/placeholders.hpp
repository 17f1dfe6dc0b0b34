// pipeline/placeholders.hpp: stand-in slots used by pipeline::default_config until (or
// unless) the real components are plugged in. Each is small, deterministic, allocation-free
// and honest about what it is NOT:
//
//   energy_vad_features   frame energy (dB) + a threshold voice-activity detector, 25 ms
//                         window / 10 ms hop. Not MFCC/filterbank/SSC: those fields stay 0.
//   proportional_ik       head takes a fixed share of the gaze rotation (45% yaw, 30% pitch)
//                         through a critically damped spring; eyes converge on the target
//                         from the current head pose, clamped to +-45 / +-35 degrees.
//   blink_gesture_motion  blinks at shifted-gamma intervals and on large gaze shifts; nod and
//                         shake gestures from tags.
//   simple_animator       the two above as one animator slot (the default uses
//                         motion::gaze_controller instead, pipeline/components.hpp).
//   energy_rhythm         small head pitch bobbing following speech energy. Not a learned
//                         rhythm model.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "../audio/features.hpp"
#include "../core/math.hpp"
#include "../core/ring_buffer.hpp"
#include "../core/rng.hpp"
#include "../gaze/scene.hpp"
#include "slots.hpp"

namespace s3gaze::pipeline::placeholder {

/// The audio front end's frame; the placeholder extractor sets only energy_db and speech.
using feature_frame = audio::feature_frame;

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

/// Weights of proportional_ik_t. Derive and override.
struct ik_weights_defaults {
  static constexpr float head_yaw_share = 0.45f;    ///< share of the gaze yaw the head takes
  static constexpr float head_pitch_share = 0.30f;  ///< share of the gaze pitch the head takes
  static constexpr float head_time_s = 0.18f;       ///< spring time constant of the head
};

/// Head takes a share of the gaze rotation; eyes make up the rest (see the file comment).
template <class Weights = ik_weights_defaults>
class proportional_ik_t {
 public:
  static constexpr float k_head_yaw_share = Weights::head_yaw_share, k_head_pitch_share = Weights::head_pitch_share;
  static constexpr float k_head_time_s = Weights::head_time_s;
  static constexpr float k_eye_time_s = 0.025f;  ///< fast first-order eye follow (saccade-like)
  static constexpr float k_eye_yaw_max = 0.785398f, k_eye_pitch_max = 0.610865f;

  void reset() noexcept { *this = proportional_ik_t(); }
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

using proportional_ik = proportional_ik_t<>;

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
      if (tg.agent != static_cast<int>(agent) || (tg.kind != tag_kind::nod && tg.kind != tag_kind::shake)) continue;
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
    // Offset-free: only rises of energy relative to its slow average move the head, so the
    // dB reference of the features slot does not matter.
    const float e = f.energy_db / 30.f;
    if (!m_started) {
      m_fast = m_slow = e;
      m_started = true;
    }
    if (!f.speech) {
      m_pitch += 0.2f * (0.f - m_pitch);
      return;
    }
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
  bool m_started = false;
};

/// proportional_ik_t<Weights> + blink_gesture_motion as one animator slot.
template <class Weights = ik_weights_defaults>
class simple_animator_t {
 public:
  status reset(const gaze::agent& agent, std::size_t index, span<const tag_span> tags, std::uint64_t seed) noexcept {
    m_agent = &agent;
    m_index = static_cast<std::uint8_t>(index);
    m_tags = tags;
    m_ik.reset();
    m_motion.reset(rng(seed));
    m_last = vec3::Zero();
    return status::ok;
  }
  /// Streaming tags (pipeline::push_tag): the list grew in place; gestures are read from it
  /// at each step's time, so the new tags act as if given to reset().
  status append_tags(span<const tag_span> all, std::size_t /*first_new*/) noexcept {
    m_tags = all;
    return status::ok;
  }
  void step(const animator_input& in, agent_pose& out) noexcept {
    float offset[3] = {in.head_offset[0], in.head_offset[1], in.head_offset[2]};
    const vec3 eye = m_agent->eye_midpoint();
    float shift_angle = 0.f;
    if (in.decision.shift && m_last.norm() > 0.f) {
      const vec3 u = (m_last - eye).normalized(), v = (in.decision.look_at - eye).normalized();
      shift_angle = std::acos(clamp(u.dot(v), -1.f, 1.f));
    }
    m_last = in.decision.look_at;
    out.blink = m_motion.step(in.t_s, m_index, in.decision.shift, shift_angle, m_tags, offset);
    ik_input iin{m_agent, in.decision.look_at, {offset[0], offset[1], offset[2]}};
    const float blink = out.blink;
    m_ik.step(iin, out);
    out.blink = blink;
  }

 private:
  const gaze::agent* m_agent = nullptr;
  std::uint8_t m_index = 0;
  span<const tag_span> m_tags;
  proportional_ik_t<Weights> m_ik;
  blink_gesture_motion m_motion;
  vec3 m_last{0.f, 0.f, 0.f};
};

using simple_animator = simple_animator_t<>;

}  // namespace s3gaze::pipeline::placeholder
