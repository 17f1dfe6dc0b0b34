// SPDX-License-Identifier: MIT
// motion/rhythm_features.hpp: the input vector of the rhythmic head network (S3 paper, 5.5).
//
// One vector per audio feature frame (100 frames per second, docs/conventions.md), built from
// the audio front end's feature frame (s3gaze::audio::feature_frame: mel[64], energy_db, f0_hz,
// voiced, speech) and, when a transcript exists, three word-level cues standing in for the
// paper's BERT features, and two prosody values relative to the speaker's running references.
// Layout (k_rhythm_features = 73 floats):
//
//   [0, 64)  mel[i]                     the front end's log-mel energies, as given
//   64       energy_db                  frame intensity (dB)
//   65       log F0                     ln(f0_hz / 100) if voiced and f0 > 0, else 0
//   66       voiced                     0 / 1
//   67       speech                     0 / 1 (voice activity of this agent's channel)
//   68       word onset                 1 in the frame where a word starts, else 0
//   69       sentence position          0 at a sentence's first word .. 1 at its last, 0 if none
//   70       speaking rate              words per second over the last 2 s, divided by 4
//   71       f0 re. reference           semitones of f0 above the speaker's running reference
//                                       (motion::f0_reference: ln f0 averaged over 1 s of
//                                       voicing), clipped to +-12; 0 if unvoiced or no reference
//   72       energy re. speech level    energy_db above the running speech level (an average
//                                       of energy_db over speech frames, time constant 2 s of
//                                       speech), clipped to +-24 dB; 0 outside speech
//
// Without a transcript, 68..70 are 0. 71 and 72 make the features of a frame depend on the
// frames before it: one rhythm_feature_state per stream carries the two references (reset it
// for a new stream). They give the network the speaker-independent form of the prosody that
// drives head motion (pitch accents are relative to the speaker's own range). Normalisation (per-dimension mean and inverse standard
// deviation) belongs to the trained weights: rhythm_norm carries it, identity by default.
// The network (motion/rhythmic_head.hpp) maps windows of these vectors to Δθ_head = (pitch,
// yaw, roll) per frame, radians.
#pragma once

#include <cstddef>
#include <type_traits>

#include "../core/math.hpp"
#include "f0_reference.hpp"

namespace s3gaze {
namespace motion {

inline constexpr std::size_t k_rhythm_mels = 64;
inline constexpr std::size_t k_rhythm_features = 73;
inline constexpr std::size_t k_rhythm_outputs = 3;  ///< Δ pitch, Δ yaw, Δ roll (radians)
inline constexpr double k_rhythm_frame_rate = 100.0;

namespace rhythm_index {
inline constexpr std::size_t mel = 0;
inline constexpr std::size_t energy_db = 64;
inline constexpr std::size_t log_f0 = 65;
inline constexpr std::size_t voiced = 66;
inline constexpr std::size_t speech = 67;
inline constexpr std::size_t word_onset = 68;
inline constexpr std::size_t sentence_position = 69;
inline constexpr std::size_t speaking_rate = 70;
inline constexpr std::size_t f0_semitones = 71;
inline constexpr std::size_t energy_re_level = 72;
}  // namespace rhythm_index

/// The running references behind features 71 and 72, one per stream (100 frames per second).
class rhythm_feature_state {
 public:
  static constexpr double k_st_clip = 12.0, k_db_clip = 24.0;
  static constexpr double k_level_time_constant_s = 2.0;  ///< of speech frames

  rhythm_feature_state() noexcept { reset(); }
  void reset() noexcept {
    m_f0.reset(k_rhythm_frame_rate);
    m_level = 0.0;
    m_have_level = false;
  }
  /// Folds in one frame and returns its two relative values (semitones, dB) in st, db.
  void update(bool voiced, double f0_hz, bool speech, double energy_db, float& st, float& db) noexcept {
    const bool f0_ok = voiced && f0_hz > 0.0 && f0_hz < 1e6;
    m_f0.update(f0_ok, f0_ok ? static_cast<float>(f0_hz) : 0.0f);
    st = f0_ok ? static_cast<float>(clamp(m_f0.semitones(static_cast<float>(f0_hz)), -k_st_clip, k_st_clip)) : 0.0f;
    db = 0.0f;
    if (speech && energy_db == energy_db && energy_db < 1e30 && energy_db > -1e30) {
      m_level = m_have_level ? m_level + k_level_rate * (energy_db - m_level) : energy_db;
      m_have_level = true;
      db = static_cast<float>(clamp(energy_db - m_level, -k_db_clip, k_db_clip));
    }
  }

 private:
  static constexpr double k_level_rate = 1.0 / (k_level_time_constant_s * k_rhythm_frame_rate);
  f0_reference m_f0;
  double m_level = 0.0;
  bool m_have_level = false;
};

/// Word-level cues for one frame (all zero without a transcript).
struct transcript_cues {
  float word_onset = 0.0f;
  float sentence_position = 0.0f;
  float words_per_s = 0.0f;
};

/// Per-dimension normalisation x' = (x − mean)·inv_std, shipped with the weights.
struct rhythm_norm {
  float mean[k_rhythm_features] = {};
  float inv_std[k_rhythm_features] = {};
  rhythm_norm() noexcept {
    for (std::size_t i = 0; i < k_rhythm_features; ++i) inv_std[i] = 1.0f;
  }
};

/// Fills out[k_rhythm_features] from any frame type with members mel[64], energy_db, f0_hz,
/// voiced, speech (s3gaze::audio::feature_frame has them), and folds the frame into `state`
/// (the stream's running references: frames must come in order). Non-finite inputs become 0.
template <class Frame>
inline void build_rhythm_features(const Frame& f, const transcript_cues& cues, const rhythm_norm& norm,
                                  rhythm_feature_state& state, float* out) noexcept {
  auto fin = [](double v) -> float { return (v == v && v < 1e30 && v > -1e30) ? static_cast<float>(v) : 0.0f; };
  if constexpr (std::is_same<std::remove_cv_t<std::remove_reference_t<decltype(f.mel[0])>>, float>::value) {
    // The same test on the float itself (no float lies in [1e30, 1e30f), nor in
    // (-1e30f, -1e30]), so the same outputs; this form vectorises.
    for (std::size_t i = 0; i < k_rhythm_mels; ++i) {
      const float v = f.mel[i];
      out[rhythm_index::mel + i] = (v == v && v < 1e30f && v > -1e30f) ? v : 0.0f;
    }
  } else {
    for (std::size_t i = 0; i < k_rhythm_mels; ++i) out[rhythm_index::mel + i] = fin(f.mel[i]);
  }
  out[rhythm_index::energy_db] = fin(f.energy_db);
  const bool voiced = static_cast<bool>(f.voiced);
  const double f0 = static_cast<double>(f.f0_hz);
  out[rhythm_index::log_f0] = (voiced && f0 > 0.0 && f0 < 1e6) ? static_cast<float>(det_log(f0 / 100.0)) : 0.0f;
  out[rhythm_index::voiced] = voiced ? 1.0f : 0.0f;
  out[rhythm_index::speech] = static_cast<bool>(f.speech) ? 1.0f : 0.0f;
  out[rhythm_index::word_onset] = fin(cues.word_onset);
  out[rhythm_index::sentence_position] = fin(cues.sentence_position);
  out[rhythm_index::speaking_rate] = fin(cues.words_per_s / 4.0f);
  state.update(voiced, f0, static_cast<bool>(f.speech), static_cast<double>(f.energy_db),
               out[rhythm_index::f0_semitones], out[rhythm_index::energy_re_level]);
  for (std::size_t i = 0; i < k_rhythm_features; ++i) out[i] = (out[i] - norm.mean[i]) * norm.inv_std[i];
}

}  // namespace motion
}  // namespace s3gaze
