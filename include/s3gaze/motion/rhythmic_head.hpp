// SPDX-License-Identifier: MIT
// motion/rhythmic_head.hpp: speech-driven rhythmic head motion (S3 paper, Section 5.5) and
// listener nods.
//
// rhythmic_head<Net> runs a sequence network over the per-frame feature vectors of
// motion/rhythm_features.hpp (100 frames per second) and outputs Δθ_head = (pitch, yaw, roll)
// per frame, radians, which the caller adds to the gaze-driven head (the `head_delta` of
// gaze_controller::step, resampled to the animation frame rate).
//
// The default network, rhythm_net, is the paper's Bi-LSTM -> attention -> linear:
//   net::bidirectional<net::lstm<73, 16>, 8>     Bi-LSTM, 16 per direction, backward pass over
//                                                 an 8-frame (80 ms) lookahead
//   net::attention<32, 32, 2, 8>                  2-head self-attention over 32 frames: 23 past,
//                                                 the current one and 8 (80 ms) ahead
//   net::dense<32, 3>                             linear output, radians
// (sized so the network costs about a microsecond per frame; models/recipes/train_rhythm.py
// trains exactly this form.) Streaming latency = the sum of the lookaheads = 16 frames =
// 160 ms (<= 300 ms): the output for feature frame t is available once frame t + 16 has been
// pushed. The network is always run in
// this streaming form, offline too (process_offline() pushes the sequence and then repeats the
// last frame to drain it), so offline and streamed outputs are the same bits and a trained
// model must be trained on the same truncated context (the net runtime's streaming form; see
// net/bidirectional.hpp and net/attention.hpp for the exact truncation).
// Training target: the models engineer distils the training kit's head teacher
// (training/s3gaze/training/head_teacher.hpp); inputs are built with
// build_rhythm_features(); the weights may carry the input normalisation (net::model applies
// input_mean/input_std).
//
// process_full_context() is the paper's offline form (backward pass and attention over the whole
// sequence); it gives different numbers from streaming and is only for full-context weights.
//
// Outputs are made safe whatever the weights: non-finite values become 0, each axis is scaled by
// output_scale and clamped to ±max_abs (defaults 20° pitch, 25° yaw, 20° roll). Non-finite
// inputs are replaced by 0 before the network. push() is noexcept and does not allocate.
//
// listener_nods: small nods of a listener at the partner's pauses (the partner spoke for at least
// min_turn_s and has been silent for cue_s): with probability p_nod, U(delay_min_s, delay_max_s)
// after the pause began (at the earliest when it is seen), a single sin² nod of amplitude
// N(4°, 1°) clamped to [2°, 7°] lasting 0.45 s; none while the agent itself speaks, none within
// refractory_s of the previous one. The partner's speech before a pause is counted over runs
// joined across silences shorter than cue_s (cue_s = 0: every silence is a pause). The
// defaults here: cue_s 0, p_nod 0.5, delay U(0.15, 0.35) s, refractory 2.5 s; the pipeline's
// backchannel layer sets its own (pipeline::listener_backchannel_params()).
//
// Not guaranteed: realism with untrained or random weights (the default-models issue trains
// them); bit-identity across SIMD instruction sets (net runtime: float rounding only).
#pragma once

#include <cmath>
#include <cstddef>

#include "../core/math.hpp"
#include "../core/rng.hpp"
#include "../core/span.hpp"
#include "../core/status.hpp"
#include "../ik/angles.hpp"
#include "../net/attention.hpp"
#include "../net/bidirectional.hpp"
#include "../net/dense.hpp"
#include "../net/lstm.hpp"
#include "../net/model.hpp"
#include "rhythm_features.hpp"

namespace s3gaze {
namespace motion {

inline constexpr std::size_t k_rhythm_hidden = 16;
inline constexpr std::size_t k_rhythm_bilstm_lookahead = 8;
inline constexpr std::size_t k_rhythm_attention_window = 32;
inline constexpr std::size_t k_rhythm_attention_heads = 2;
inline constexpr std::size_t k_rhythm_attention_lookahead = 8;

/// The default rhythmic-head network (see the file comment).
using rhythm_net =
    net::model<float, k_rhythm_features, k_rhythm_outputs,
               net::bidirectional<net::lstm<k_rhythm_features, k_rhythm_hidden>, k_rhythm_bilstm_lookahead>,
               net::attention<2 * k_rhythm_hidden, k_rhythm_attention_window, k_rhythm_attention_heads,
                              k_rhythm_attention_lookahead>,
               net::dense<2 * k_rhythm_hidden, k_rhythm_outputs>>;

inline constexpr std::size_t k_rhythm_latency_frames = rhythm_net::k_latency;
inline constexpr double k_rhythm_latency_s = static_cast<double>(rhythm_net::k_latency) / k_rhythm_frame_rate;
static_assert(k_rhythm_latency_frames == 16, "rhythm_net latency is documented as 16 frames (160 ms)");
static_assert(k_rhythm_latency_s <= 0.3, "streaming latency must stay within 300 ms");

struct rhythmic_head_params {
  double output_scale[3] = {1.0, 1.0, 1.0};  ///< pitch, yaw, roll
  double max_abs[3] = {deg2rad(20.0), deg2rad(25.0), deg2rad(20.0)};
};

/// Streaming rhythmic head controller around a sequence network (default rhythm_net).
/// Net needs k_in == k_rhythm_features, k_out == 3, k_latency, reset(), bound(), and
/// bool forward(const float* in, float* out) noexcept (net::model provides them).
template <class Net = rhythm_net>
class rhythmic_head {
  static_assert(Net::k_in == k_rhythm_features, "the rhythm network takes k_rhythm_features inputs");
  static_assert(Net::k_out == k_rhythm_outputs, "the rhythm network outputs (pitch, yaw, roll)");

 public:
  static constexpr std::size_t k_latency_frames = Net::k_latency;
  static constexpr double k_latency_s = static_cast<double>(Net::k_latency) / k_rhythm_frame_rate;

  rhythmic_head_params params{};

  /// The network, to bind weights: `h.net().bind<models::rhythm_v1>()` or `h.net().bind(table)`.
  Net& net() noexcept { return m_net; }
  const Net& net() const noexcept { return m_net; }
  bool ready() const noexcept { return m_net.bound(); }

  /// Clears the network state and the feature references (a new stream).
  void reset() noexcept {
    m_net.reset();
    m_features.reset();
    m_pushed = 0;
    for (float& v : m_last) v = 0.0f;
  }

  /// Pushes feature frame n (k_rhythm_features floats). Returns true when `out` received the
  /// Δθ of frame n − k_latency_frames. Without bound weights, returns false.
  bool push(const float* features, ik::head_angles& out) noexcept {
    if (!m_net.bound()) return false;
    for (std::size_t i = 0; i < k_rhythm_features; ++i) {
      const float v = features[i];
      m_last[i] = (v == v && v < 3e38f && v > -3e38f) ? v : 0.0f;
    }
    ++m_pushed;
    float y[k_rhythm_outputs];
    if (!m_net.forward(m_last, y)) return false;
    out = sanitize(y);
    return true;
  }

  /// Builds the feature vector from an audio feature frame (+ transcript cues) with this
  /// stream's running references and pushes it.
  template <class Frame>
  bool push_frame(const Frame& f, const transcript_cues& cues, ik::head_angles& out,
                  const rhythm_norm& norm = rhythm_norm{}) noexcept {
    float x[k_rhythm_features];
    build_rhythm_features(f, cues, norm, m_features, x);
    return push(x, out);
  }

  /// End of stream: repeats the last frame to drain the outputs still in the lookahead.
  /// Writes up to out.size() of them; returns how many were written (<= k_latency_frames).
  std::size_t flush(span<ik::head_angles> out) noexcept {
    std::size_t n = 0;
    if (!m_net.bound() || m_pushed == 0) return 0;
    const std::size_t pending = m_pushed < k_latency_frames ? m_pushed : k_latency_frames;
    float last[k_rhythm_features];
    for (std::size_t i = 0; i < k_rhythm_features; ++i) last[i] = m_last[i];
    for (std::size_t k = 0; k < k_latency_frames && n < out.size() && n < pending; ++k) {
      ik::head_angles h;
      if (push(last, h)) out[n++] = h;
    }
    return n;
  }

  /// Offline: out[t] = Δθ of frame t for features (frames × k_rhythm_features floats); the same
  /// bits as streaming push() + flush(). Resets first.
  status process_offline(span<const float> features, span<ik::head_angles> out) noexcept {
    if (!m_net.bound()) return status::not_initialized;
    if (features.size() % k_rhythm_features != 0) return status::invalid_argument;
    const std::size_t frames = features.size() / k_rhythm_features;
    if (out.size() != frames) return status::invalid_argument;
    reset();
    std::size_t n = 0;
    for (std::size_t t = 0; t < frames; ++t) {
      ik::head_angles h;
      if (push(features.data() + t * k_rhythm_features, h)) out[n++] = h;
    }
    n += flush(out.subspan(n, frames - n));
    for (; n < frames; ++n) out[n] = ik::head_angles{};  // unreachable with net::model
    return status::ok;
  }

  /// Floats of workspace process_full_context() needs for `frames` frames.
  static constexpr std::size_t full_context_workspace_floats(std::size_t frames) noexcept {
    return Net::workspace_floats(frames) + frames * k_rhythm_outputs + 16;
  }

  /// Offline with full context: the Bi-LSTM's backward pass and the attention see the whole
  /// sequence (the paper's offline form, as PyTorch computes it). NOT the same numbers as
  /// push()/process_offline() (which truncate the future to the streaming lookahead); use it
  /// only with weights trained on full context. `workspace`: full_context_workspace_floats()
  /// floats, 64-byte aligned.
  status process_full_context(span<const float> features, span<ik::head_angles> out,
                              span<float> workspace) noexcept {
    if (!m_net.bound()) return status::not_initialized;
    if (features.size() % k_rhythm_features != 0) return status::invalid_argument;
    const std::size_t frames = features.size() / k_rhythm_features;
    if (out.size() != frames) return status::invalid_argument;
    if (workspace.size() < full_context_workspace_floats(frames)) return status::invalid_argument;
    if (frames == 0) return status::ok;
    // inputs are used as given here (the caller's sequence), non-finite values included; the
    // outputs are sanitised below
    const std::size_t net_ws = Net::workspace_floats(frames);
    float* y = workspace.data() + net_ws;
    const status st = m_net.forward_sequence(features.data(), frames, y, workspace.first(net_ws));
    if (st != status::ok) return st;
    for (std::size_t t = 0; t < frames; ++t) out[t] = sanitize(y + t * k_rhythm_outputs);
    m_net.reset();
    return status::ok;
  }

 private:
  ik::head_angles sanitize(const float* y) const noexcept {
    double v[3];
    for (int i = 0; i < 3; ++i) {
      const double x = static_cast<double>(y[i]) * params.output_scale[i];
      v[i] = (x == x) ? clamp(x, -params.max_abs[i], params.max_abs[i]) : 0.0;
    }
    return ik::head_angles{v[0], v[1], v[2]};
  }

  Net m_net{};
  rhythm_feature_state m_features{};
  float m_last[k_rhythm_features] = {};
  std::size_t m_pushed = 0;
};

struct listener_nod_params {
  double min_turn_s = 0.8;
  double cue_s = 0.0;  ///< the partner's silence that makes a pause (0: any)
  double p_nod = 0.5;
  double delay_min_s = 0.15, delay_max_s = 0.35;
  double amplitude_mean = deg2rad(4.0), amplitude_sd = deg2rad(1.0);
  double amplitude_min = deg2rad(2.0), amplitude_max = deg2rad(7.0);
  double duration_s = 0.45;
  double refractory_s = 2.5;
};

/// Listener nods at the partner's pauses (see the file comment). One step per frame at a fixed
/// rate (default 100 fps, the feature rate); returns the head delta (pitch only) for the frame.
class listener_nods {
 public:
  void reset(std::uint64_t seed, double fps = k_rhythm_frame_rate,
             const listener_nod_params& p = listener_nod_params{}) noexcept {
    m_p = p;
    m_rng = rng(seed);
    m_dt = 1.0 / fps;
    m_frame = 0;
    m_partner_run_s = 0.0;
    m_silence_frames = 0;
    m_pause_seen = false;
    m_prev_partner = false;
    m_nod_t0 = -1e9;
    m_nod_amp = 0.0;
    m_last_nod = -1e9;
    m_count = 0;
  }

  ik::head_angles step(bool self_speaking, bool partner_speaking) noexcept {
    const double t = static_cast<double>(m_frame) * m_dt;
    ++m_frame;
    if (partner_speaking) {
      m_partner_run_s += m_dt;
      m_silence_frames = 0;
      m_pause_seen = false;
    } else if (m_prev_partner || m_silence_frames > 0) {
      ++m_silence_frames;  // of this silence, this frame included
      long need = std::lround(m_p.cue_s / m_dt);
      if (need < 1) need = 1;
      if (!m_pause_seen && m_silence_frames >= need) {  // the partner paused
        m_pause_seen = true;
        const double onset = t - static_cast<double>(m_silence_frames - 1) * m_dt;  // its first silent frame
        if (!self_speaking && m_partner_run_s >= m_p.min_turn_s && t - m_last_nod >= m_p.refractory_s &&
            m_rng.bernoulli(m_p.p_nod)) {
          const double t0 = onset + m_rng.uniform(m_p.delay_min_s, m_p.delay_max_s);
          m_nod_t0 = t0 > t ? t0 : t;
          m_nod_amp = clamp(m_rng.normal(m_p.amplitude_mean, m_p.amplitude_sd), m_p.amplitude_min, m_p.amplitude_max);
          m_last_nod = m_nod_t0;
          ++m_count;
        }
        m_partner_run_s = 0.0;
      }
    }
    m_prev_partner = partner_speaking;
    ik::head_angles d;
    const double tau = (t - m_nod_t0) / m_p.duration_s;
    if (tau > 0.0 && tau < 1.0) {
      const double s = std::sin(k_pi * tau);
      d.pitch = m_nod_amp * s * s;
    }
    return d;
  }
  long long count() const noexcept { return m_count; }
  double last_nod_time() const noexcept { return m_last_nod; }

 private:
  listener_nod_params m_p{};
  rng m_rng{};
  double m_dt = 0.01;
  std::uint64_t m_frame = 0;
  double m_partner_run_s = 0.0;
  long m_silence_frames = 0;
  bool m_pause_seen = false;
  bool m_prev_partner = false;
  double m_nod_t0 = -1e9, m_nod_amp = 0.0, m_last_nod = -1e9;
  long long m_count = 0;
};

}  // namespace motion
}  // namespace s3gaze
