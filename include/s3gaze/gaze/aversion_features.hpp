// SPDX-License-Identifier: MIT
// gaze/aversion_features.hpp: the per-frame input vector of the aversion network.
//
// One vector per agent and frame (100 Hz, frame i at t = i · 0.01 s), 134 floats, in this
// FIXED order (the trainer and the generated network depend on it; never reorder):
//
//   [  0,  13)  own MFCC (13)                      audio::feature_frame::mfcc
//   [ 13,  39)  own log filterbank (26)            audio::feature_frame::logfbank
//   [ 39,  65)  own spectral subband centroids (26) audio::feature_frame::ssc
//   [ 65, 130)  the partner's same 65 values, same order
//   [130]       own speaking flag (0 / 1)
//   [131]       partner speaking flag (0 / 1)
//   [132]       seconds since the own current turn began; 0 when not speaking; clamp 10
//   [133]       seconds until the own current sentence ends (transcript sentence if one
//               covers the frame, else the end of the voice-activity run, seen through a
//               fixed lookahead window: when the run does not end inside the window the
//               value is the clamp, 10, meaning "not in sight"); 0 when not speaking;
//               clamp 10
//
// The model is symmetric: the partner's p_avert comes from the same network fed with the
// two streams swapped (assemble(partner, own, swapped timing)). A "turn" is a run of
// speaking frames in which pauses shorter than turn_tracker::k_bridge_s (0.3 s) do not end
// the turn (during such a pause [130] and [132] are 0; when speech resumes [132] continues
// counting from the turn's start).
//
// Streaming: turn_tracker<L> decides frame t once the speaking flag of frame t + L has been
// pushed (L = lookahead in frames, default 100 = 1 s); the VAD-based "until sentence end"
// value is exact when the end lies within L frames and 10 (the clamp) otherwise.
// compute_turn_timing() (offline) runs the same tracker and pads the end with silence, so
// offline and streamed values are bit-identical.
//
// Assembly takes any frame type with arrays `mfcc[13]`, `logfbank[26]`, `ssc[26]`
// (s3gaze::audio::feature_frame of the audio front end).
#pragma once

#include <cstddef>
#include <cstdint>

#include "../core/interval.hpp"
#include "../core/ring_buffer.hpp"
#include "../core/span.hpp"
#include "../core/status.hpp"

namespace s3gaze::gaze {

inline constexpr std::size_t k_aversion_feature_count = 134;
inline constexpr double k_feature_rate_hz = 100.0;

/// Offsets into the 134-vector.
namespace aversion_feature {
inline constexpr std::size_t k_mfcc = 0, k_n_mfcc = 13;
inline constexpr std::size_t k_logfbank = 13, k_n_logfbank = 26;
inline constexpr std::size_t k_ssc = 39, k_n_ssc = 26;
inline constexpr std::size_t k_per_stream = 65;  ///< mfcc + logfbank + ssc
inline constexpr std::size_t k_partner = 65;     ///< start of the partner's 65 values
inline constexpr std::size_t k_own_speaking = 130;
inline constexpr std::size_t k_partner_speaking = 131;
inline constexpr std::size_t k_turn_elapsed = 132;
inline constexpr std::size_t k_sentence_remaining = 133;
inline constexpr float k_time_clamp_s = 10.0f;
}  // namespace aversion_feature

/// The four turn-timing inputs of one agent at one frame.
struct turn_timing {
  bool own_speaking = false;
  bool partner_speaking = false;
  float turn_elapsed_s = 0.0f;        ///< [132]
  float sentence_remaining_s = 0.0f;  ///< [133]

  /// The same frame seen from the partner's side needs the partner's own timing; this only
  /// swaps the two flags (used by tests of symmetry).
  turn_timing with_flags_swapped() const noexcept {
    turn_timing t = *this;
    t.own_speaking = partner_speaking;
    t.partner_speaking = own_speaking;
    return t;
  }
};

namespace detail {
template <class Frame>
inline void copy_stream(const Frame& f, float* out) noexcept {
  static_assert(sizeof(f.mfcc) / sizeof(f.mfcc[0]) == aversion_feature::k_n_mfcc, "mfcc[13]");
  static_assert(sizeof(f.logfbank) / sizeof(f.logfbank[0]) == aversion_feature::k_n_logfbank,
                "logfbank[26]");
  static_assert(sizeof(f.ssc) / sizeof(f.ssc[0]) == aversion_feature::k_n_ssc, "ssc[26]");
  for (std::size_t i = 0; i < aversion_feature::k_n_mfcc; ++i) out[i] = static_cast<float>(f.mfcc[i]);
  for (std::size_t i = 0; i < aversion_feature::k_n_logfbank; ++i)
    out[13 + i] = static_cast<float>(f.logfbank[i]);
  for (std::size_t i = 0; i < aversion_feature::k_n_ssc; ++i) out[39 + i] = static_cast<float>(f.ssc[i]);
}
}  // namespace detail

/// Writes the 134 values for one agent and frame into out[0..134).
template <class Frame>
inline void assemble_aversion_features(const Frame& own, const Frame& partner,
                                       const turn_timing& timing, float* out) noexcept {
  detail::copy_stream(own, out);
  detail::copy_stream(partner, out + aversion_feature::k_partner);
  const float c = aversion_feature::k_time_clamp_s;
  out[aversion_feature::k_own_speaking] = timing.own_speaking ? 1.0f : 0.0f;
  out[aversion_feature::k_partner_speaking] = timing.partner_speaking ? 1.0f : 0.0f;
  const float e = timing.own_speaking ? timing.turn_elapsed_s : 0.0f;
  const float r = timing.own_speaking ? timing.sentence_remaining_s : 0.0f;
  out[aversion_feature::k_turn_elapsed] = e < 0.0f ? 0.0f : (e > c ? c : e);
  out[aversion_feature::k_sentence_remaining] = r < 0.0f ? 0.0f : (r > c ? c : r);
}
template <class Frame>
inline status assemble_aversion_features(const Frame& own, const Frame& partner,
                                         const turn_timing& timing, span<float> out) noexcept {
  if (out.size() < k_aversion_feature_count) return status::invalid_argument;
  assemble_aversion_features(own, partner, timing, out.data());
  return status::ok;
}

/// A time interval [start_s, end_s) (core/interval.hpp).
using interval = s3gaze::interval;

/// Causal-with-lookahead turn timing of ONE agent (the agent's own flag; the partner flag
/// is copied through with the same delay). Allocation-free; push one frame at a time.
///
///   turn_tracker<100> tr; tr.set_sentences(sentences);   // optional, transcript sentences
///   if (tr.push(own_speaking[n], partner_speaking[n], out)) use(out);  // out is frame n-100
///   ... at the end: while (tr.flush(out)) use(out);
template <std::size_t LookaheadFrames = 100>
class turn_tracker {
 public:
  static constexpr std::size_t k_lookahead_frames = LookaheadFrames;
  static constexpr double k_bridge_s = 0.3;  ///< pauses shorter than this do not end a turn
  static constexpr double k_dt = 1.0 / k_feature_rate_hz;

  /// Transcript sentences of this agent, sorted by start, non-overlapping (the span must
  /// outlive the tracker). Empty = voice activity only.
  void set_sentences(span<const interval> sentences) noexcept { m_sentences = sentences; }

  void reset() noexcept {
    m_flags.clear();
    m_pflags.clear();
    m_next_out = 0;
    m_pushed = 0;
    m_padded = 0;
    m_turn_start = -1;
    m_last_speech = -1000000;
    m_sentence_cursor = 0;
  }

  /// Pushes the flags of the next frame; when the frame `LookaheadFrames` earlier is now
  /// decided, writes it to `out` and returns true.
  bool push(bool own_speaking, bool partner_speaking, turn_timing& out) noexcept {
    m_flags.push_overwrite(own_speaking);
    m_pflags.push_overwrite(partner_speaking);
    ++m_pushed;
    if (m_pushed <= static_cast<std::int64_t>(LookaheadFrames)) return false;
    emit(out);
    return true;
  }
  /// At the end of the stream: decides the remaining frames as if silence followed.
  /// Returns false when nothing is left.
  bool flush(turn_timing& out) noexcept {
    if (m_next_out >= m_pushed) return false;
    m_flags.push_overwrite(false);  // padding: silence after the end
    m_pflags.push_overwrite(false);
    ++m_padded;
    emit(out);
    return true;
  }
  std::int64_t next_frame() const noexcept { return m_next_out; }

 private:
  // The buffer holds frames [m_next_out, m_next_out + size); index 0 = the frame to emit.
  void emit(turn_timing& out) noexcept {
    const std::int64_t n = m_next_out;
    // the buffer holds frames [total - size, total)
    const std::int64_t total = m_pushed + m_padded;
    const std::size_t base =
        static_cast<std::size_t>(n - (total - static_cast<std::int64_t>(m_flags.size())));
    const bool sp = m_flags[base];
    out.own_speaking = sp;
    out.partner_speaking = m_pflags[base];
    const std::int64_t bridge = static_cast<std::int64_t>(k_bridge_s * k_feature_rate_hz + 0.5);
    if (sp) {
      if (m_turn_start < 0 || n - m_last_speech > bridge) m_turn_start = n;
      m_last_speech = n;
      out.turn_elapsed_s = static_cast<float>(static_cast<double>(n - m_turn_start) * k_dt);
      // sentence end: transcript first
      const double t = static_cast<double>(n) * k_dt;
      double rem = -1.0;
      while (m_sentence_cursor < m_sentences.size() && m_sentences[m_sentence_cursor].end_s <= t)
        ++m_sentence_cursor;
      if (m_sentence_cursor < m_sentences.size() && m_sentences[m_sentence_cursor].start_s <= t)
        rem = m_sentences[m_sentence_cursor].end_s - t;
      if (rem < 0.0) {
        std::size_t k = 1;
        while (base + k < m_flags.size() && m_flags[base + k]) ++k;
        // the run's end is in sight iff a silent frame was found inside the buffer
        rem = base + k < m_flags.size() ? static_cast<double>(k) * k_dt
                                        : static_cast<double>(aversion_feature::k_time_clamp_s);
      }
      out.sentence_remaining_s = static_cast<float>(rem);
    } else {
      out.turn_elapsed_s = 0.0f;
      out.sentence_remaining_s = 0.0f;
    }
    if (out.turn_elapsed_s > aversion_feature::k_time_clamp_s)
      out.turn_elapsed_s = aversion_feature::k_time_clamp_s;
    if (out.sentence_remaining_s > aversion_feature::k_time_clamp_s)
      out.sentence_remaining_s = aversion_feature::k_time_clamp_s;
    ++m_next_out;
  }

  ring_buffer<bool, LookaheadFrames + 1> m_flags;
  ring_buffer<bool, LookaheadFrames + 1> m_pflags;
  span<const interval> m_sentences;
  std::size_t m_sentence_cursor = 0;
  std::int64_t m_next_out = 0, m_pushed = 0, m_padded = 0;
  std::int64_t m_turn_start = -1, m_last_speech = -1000000;
};

/// Offline: turn timing of every frame (own/partner flags per frame, optional sentences).
/// Identical to streaming the same flags through turn_tracker<L> and flushing.
template <std::size_t LookaheadFrames = 100>
inline status compute_turn_timing(span<const std::uint8_t> own_speaking,
                                  span<const std::uint8_t> partner_speaking,
                                  span<const interval> sentences,
                                  span<turn_timing> out) noexcept {
  if (partner_speaking.size() != own_speaking.size() || out.size() < own_speaking.size())
    return status::invalid_argument;
  turn_tracker<LookaheadFrames> tr;
  tr.set_sentences(sentences);
  std::size_t k = 0;
  turn_timing t;
  for (std::size_t i = 0; i < own_speaking.size(); ++i)
    if (tr.push(own_speaking[i] != 0, partner_speaking[i] != 0, t)) out[k++] = t;
  while (k < own_speaking.size() && tr.flush(t)) out[k++] = t;
  return k == own_speaking.size() ? status::ok : status::internal;
}

}  // namespace s3gaze::gaze
