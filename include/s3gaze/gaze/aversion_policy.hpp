// gaze/aversion_policy.hpp: where p_avert comes from.
//
// An aversion policy maps the 134-value feature vector of one agent and frame
// (gaze/aversion_features.hpp) to p_avert in [0, 1]. It is stateful (a recurrent network
// keeps its hidden state) and there is one instance per agent. The interface:
//
//   struct my_policy {
//     void reset(std::uint64_t seed) noexcept;          // start of a stream
//     float operator()(const float* features) noexcept; // features[0..134) -> p_avert
//   };
//
// The trained aversion network (net runtime / default models) implements exactly this.
// Until it exists, placeholder_aversion_policy stands in. It is NOT a learned model: it is
// the rule-based aversion model of Andrist et al. (CALIBRATION.md §2) written as a
// probability, reading only the turn-timing inputs [130..133]:
//   * cognitive aversion: while speaking and less than cognitive_s (1.2 s) into the turn,
//     p = p_high (0.8): speakers look away as they take the turn;
//   * floor management: while speaking and less than floor_s (2.3 s) before the sentence
//     ends (and at least half of cognitive_s into it), p = p_low (0.15): look back to give
//     the turn;
//   * intimacy aversions: otherwise p = p_low, except during aversions whose timing follows
//     the eye-contact statistics of CALIBRATION.md §1: focus gaps log-normal (μ = 0.731,
//     σ = 1.09 ln s: median 2.1 s, mean 3.75 s; speaking_gap_scale multiplies them while
//     speaking), aversion bouts log-normal (μ = 0.04, σ = 0.955: median 1.0 s, mean 1.44 s),
//     both clamped to [0.17, 12] s and drawn with s3gaze::rng from the reset seed; there
//     p = p_high.
// Deterministic for a seed; allocation-free.
#pragma once

#include <cstdint>

#include "../core/math.hpp"
#include "../core/rng.hpp"
#include "aversion_features.hpp"

namespace s3gaze::gaze {

class placeholder_aversion_policy {
 public:
  double cognitive_s = 1.2;
  double floor_s = 2.3;
  float p_high = 0.8f;
  float p_low = 0.15f;
  double focus_mu = 0.731, focus_sigma = 1.09;      ///< focus gaps, log-normal (ln s)
  double speaking_gap_scale = 1.0;                   ///< < 1: speakers avert more often
  double aversion_mu = 0.04, aversion_sigma = 0.955; ///< aversion bouts, log-normal (ln s)

  void reset(std::uint64_t seed) noexcept {
    m_rng.reseed(seed);
    m_frame = 0;
    m_next_start = -1.0;
    m_end = -1.0;
  }

  float operator()(const float* f) noexcept {
    const double t = static_cast<double>(m_frame++) / k_feature_rate_hz;
    const bool own = f[aversion_feature::k_own_speaking] > 0.5f;
    const double elapsed = f[aversion_feature::k_turn_elapsed];
    const double remaining = f[aversion_feature::k_sentence_remaining];
    if (m_next_start < 0.0) schedule(t, own);
    if (t >= m_end) schedule(t, own);  // the last intimacy aversion is over: plan the next
    if (own && remaining > 0.0 && remaining <= floor_s && elapsed >= 0.5 * cognitive_s)
      return p_low;
    if (own && elapsed < cognitive_s) return p_high;
    return (t >= m_next_start && t < m_end) ? p_high : p_low;
  }

 private:
  void schedule(double t, bool speaking) noexcept {
    const double gap = clamp(m_rng.lognormal(focus_mu, focus_sigma) * (speaking ? speaking_gap_scale : 1.0),
                             0.17, 12.0);
    const double dur = clamp(m_rng.lognormal(aversion_mu, aversion_sigma), 0.17, 12.0);
    m_next_start = t + gap;
    m_end = m_next_start + dur;
  }

  rng m_rng{0};
  std::int64_t m_frame = 0;
  double m_next_start = -1.0, m_end = -1.0;
};

}  // namespace s3gaze::gaze
