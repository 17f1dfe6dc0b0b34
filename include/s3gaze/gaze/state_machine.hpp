// SPDX-License-Identifier: MIT
// gaze/state_machine.hpp: the focus/aversion state machine of S3 (paper Fig. 5, §5.2).
//
// Per agent and frame it turns the aversion probability p (after the style remap) into a
// state: focus (looking at the partner) or averted. Thresholds (docs/calibration.md §4):
//   focus   -> averted  when Δp > 0.2 and p > 0.5
//   averted -> focus    when Δp > 0.2 and p < 0.5   (Δp taken as a drop, see below)
// Δp is measured against the EXTREME of p since the current state was entered: the lowest p
// seen while focused (a rise of more than 0.2 above that trough is needed to avert) and the
// highest p seen while averted (a fall of more than 0.2 below that peak is needed to return).
// This is a hysteresis: slow drifts across 0.5 do not flip the state, a clear swing does.
// At start the agent is focused with a trough of 0, so a p above 0.5 from the first frame
// averts. force() sets the state from outside (overrides, mutual gaze, partner change) and
// restarts the extreme at the current p.
//
// A state-machine policy is any type with reset(), step(p) -> bool (true = averted),
// force(averted, p) and averted(); the planner takes it from its Config.
#pragma once

namespace s3gaze::gaze {

struct s3_state_machine {
  float delta = 0.2f;      ///< |Δp| threshold
  float threshold = 0.5f;  ///< p threshold

  void reset() noexcept {
    m_averted = false;
    m_extreme = 0.0f;
  }
  /// Advances one frame with probability p; returns the new state (true = averted).
  /// may_change = false tracks the extreme but keeps the state (dwell_state_machine's hold).
  bool step(float p, bool may_change = true) noexcept {
    if (!m_averted) {
      if (p < m_extreme) m_extreme = p;
      if (may_change && p - m_extreme > delta && p > threshold) {
        m_averted = true;
        m_extreme = p;
      }
    } else {
      if (p > m_extreme) m_extreme = p;
      if (may_change && m_extreme - p > delta && p < threshold) {
        m_averted = false;
        m_extreme = p;
      }
    }
    return m_averted;
  }
  void force(bool averted, float p) noexcept {
    m_averted = averted;
    m_extreme = p;
  }
  bool averted() const noexcept { return m_averted; }
  float reference() const noexcept { return m_extreme; }

 private:
  bool m_averted = false;
  float m_extreme = 0.0f;
};

/// s3_state_machine with minimum bout durations: a state entered by step() (or force(), or
/// reset(): the initial focus) is kept for at least MinFocusFrames / MinAvertedFrames planner
/// frames (100 Hz) before step() may leave it; the Δp / threshold rules are otherwise the same.
/// A network trained frame by frame fragments the bouts it was taught (a flicker of p across
/// 0.5 is a clear Δp swing); the pipeline's default config uses this with the pair calibrated
/// for its aversion network on the training corpus (models/recipes/calibrate_dwell.py,
/// models/data/dwell_fit.json). With both at 0 it is s3_state_machine.
template <int MinFocusFrames, int MinAvertedFrames>
struct dwell_state_machine : s3_state_machine {
  static_assert(MinFocusFrames >= 0 && MinAvertedFrames >= 0, "minimum bout durations are frame counts");
  static constexpr int k_min_focus_frames = MinFocusFrames;
  static constexpr int k_min_averted_frames = MinAvertedFrames;

  void reset() noexcept {
    s3_state_machine::reset();
    m_dwell = 0;
  }
  bool step(float p) noexcept {
    if (m_dwell < 1000000) ++m_dwell;
    const bool was = averted();
    const bool now = s3_state_machine::step(p, m_dwell >= (was ? MinAvertedFrames : MinFocusFrames));
    if (now != was) m_dwell = 0;
    return now;
  }
  void force(bool averted_state, float p) noexcept {
    if (averted_state != averted()) m_dwell = 0;
    s3_state_machine::force(averted_state, p);
  }

 private:
  int m_dwell = 0;
};

}  // namespace s3gaze::gaze
