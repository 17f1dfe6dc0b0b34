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

#include <cstdint>

#include "../core/rng.hpp"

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
/// 0.5 is a clear Δp swing); a fixed minimum also removes people's short bouts, so the default
/// configuration uses hold_state_machine below. With both at 0 it is s3_state_machine.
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

/// s3_state_machine with drawn bout durations (the default configuration's state machine). On
/// entering a state (by step(), force(), or seed()/reset(): the initial focus) it draws a hold
/// time from a log-normal, exp(N(mu, sigma)) seconds with Fit's k_focus_hold_mu / _sigma or
/// k_averted_hold_mu / _sigma, cut at k_focus_hold_max_s / k_averted_hold_max_s, in planner
/// frames (100 Hz). The hold carries the bout; the aversion network's p only moves its end
/// within bounds:
///   - early: once cue_fraction of the hold has passed, S3's Δp / threshold rules on p (tracked
///     through the hold) may end the state (a turn's start averts, the end of a turn returns);
///     before that nothing does;
///   - late: when the hold is over the state ends (after patience_frames more frames, 0 by
///     default, during which the S3 rules may end it), an aversion always and a focus once p
///     has moved towards aversion at all since the focus began (by more than moved_delta): a p
///     that never asks (a policy that never averts) keeps the focus.
/// So every bout lies between cue_fraction and 1 of its drawn hold (focus: until p moves).
/// Why: people's bouts are log-normal with many short and a few very long ones
/// (docs/calibration.md §1: focus p10 0.55 s, p90 8.28 s); a fixed minimum removes the short
/// ones, and a state machine whose bouts are ended by the network's cues (a hold followed by a
/// wait for Δp, or long holds cut by large swings of p) makes the rate and the deciles depend on
/// how p moves on the voice at hand: on unseen voices and real speech it averted more or less
/// often than on the training voices. Bounding the cues' effect to [cue_fraction, 1] of a drawn
/// hold keeps §1's rate and spread on any speech while speech still times the changes.
/// Fit's hold parameters and bounds are fitted so that the OUTPUT bouts (drawn bouts moved by
/// the cues and by the planner's other rules) match §1's deciles, aversion rate and focus mean
/// (models/recipes/calibrate_hold.py, models/data/dwell_fit.json ->
/// models/s3gaze/models/dwell_fit.hpp). seed() gives the state machine its own random stream
/// (the planner calls it per agent after reset()).
template <class Fit>
struct hold_state_machine : s3_state_machine {
  static constexpr int k_max_hold_frames = 6000;  ///< a drawn hold is cut at 60 s at most

  void reset() noexcept {
    s3_state_machine::reset();
    m_rng = rng(m_seed);
    start(false);
  }
  void seed(std::uint64_t s) noexcept {
    m_seed = s;
    reset();
  }
  /// The share of its drawn hold a state is kept before the S3 rules may end it.
  float cue_fraction = static_cast<float>(Fit::k_cue_fraction);
  /// Frames after the hold during which the S3 rules may end the state before it ends anyway.
  int patience_frames = 0;
  /// Focus ends by itself (after the hold and the patience) only once p has moved towards
  /// aversion by more than this since the focus began. An aversion always ends with its hold.
  float moved_delta = static_cast<float>(Fit::k_moved_delta);

  bool step(float p) noexcept {
    if (m_left > 0) --m_left;
    if (m_elapsed < k_max_hold_frames) ++m_elapsed;
    const bool was = averted();
    const float swing = was ? reference() - p : p - reference();
    if (swing > moved_delta) m_moved = true;
    const bool over = m_left == 0;
    const bool cue = static_cast<float>(m_elapsed) >= cue_fraction * static_cast<float>(m_hold);
    bool now = s3_state_machine::step(p, over || cue);
    if (now == was && over) {
      if (m_wait >= patience_frames && (was || m_moved)) {
        s3_state_machine::force(!was, p);
        now = !was;
      } else {
        ++m_wait;
      }
    }
    if (now != was) start(now);
    return now;
  }
  void force(bool averted_state, float p) noexcept {
    if (averted_state != averted()) start(averted_state);
    m_moved = false;
    s3_state_machine::force(averted_state, p);
  }
  int hold_left() const noexcept { return m_left; }
  int hold_drawn() const noexcept { return m_hold; }

 private:
  void start(bool averted_state) noexcept {
    m_hold = m_left = draw(averted_state);
    m_elapsed = 0;
    m_wait = 0;
    m_moved = false;
  }
  int draw(bool averted_state) noexcept {
    const double s = averted_state ? m_rng.lognormal(Fit::k_averted_hold_mu, Fit::k_averted_hold_sigma)
                                   : m_rng.lognormal(Fit::k_focus_hold_mu, Fit::k_focus_hold_sigma);
    const double cap = averted_state ? Fit::k_averted_hold_max_s : Fit::k_focus_hold_max_s;
    const double f = (s < cap ? s : cap) * 100.0;
    return f >= k_max_hold_frames ? k_max_hold_frames : static_cast<int>(f + 0.5);
  }
  rng m_rng{0};
  std::uint64_t m_seed = 0;
  int m_hold = 0;
  int m_left = 0;
  int m_elapsed = 0;
  int m_wait = 0;
  bool m_moved = false;
};

}  // namespace s3gaze::gaze
