// SPDX-License-Identifier: MIT
// motion/blink.hpp: blink events and the eyelid-closure curve.
//
// Spontaneous blinks: start-to-start intervals loc + Gamma(2, θ) with loc = 0.6 s and θ chosen
// so the mean interval is 60 / rate_per_min (default 22/min, between the resting 17/min and
// the conversational 26/min of docs/calibration.md §3; gaze-shift blinks add to it). Gaze-shift
// blinks: a shift whose head movement has amplitude H starts a blink with probability
// p = p_max · min(1, H / head_full), p_max = 0.8, head_full = 25° (large shifts are often
// accompanied by a blink, more so the more the head takes; docs/calibration.md §3). Duration
// N(0.19, 0.04) s clamped to [0.1, 0.4] s. No blink starts within `refractory_s` of the
// previous start.
// Closure curve: rises over the first 30% of the blink (smoothstep), falls over the rest
// (eyelids close fast and open slowly); exactly 0 outside the blink.
#pragma once

#include "../core/math.hpp"
#include "../core/rng.hpp"

namespace s3gaze {
namespace motion {

struct blink_params {
  double rate_per_min = 22.0;
  double min_interval_s = 0.6;
  double duration_mean_s = 0.19;
  double duration_sd_s = 0.04;
  double duration_min_s = 0.1, duration_max_s = 0.4;
  double shift_p_max = 0.8;
  double shift_head_full = deg2rad(25.0);
  double refractory_s = 0.4;
  double close_fraction = 0.3;
  bool valid() const noexcept {
    return rate_per_min > 0.0 && 60.0 / rate_per_min > min_interval_s && min_interval_s >= 0.0 &&
           duration_min_s > 0.0 && duration_max_s >= duration_min_s && close_fraction > 0.0 &&
           close_fraction < 1.0 && shift_p_max >= 0.0 && shift_p_max <= 1.0 && shift_head_full > 0.0;
  }
};

/// Closure at fraction τ of a blink.
inline double blink_closure(double tau, double close_fraction = 0.3) noexcept {
  if (!(tau > 0.0) || !(tau < 1.0)) return 0.0;
  if (tau < close_fraction) return smoothstep(0.0, close_fraction, tau);
  return 1.0 - smoothstep(close_fraction, 1.0, tau);
}

/// Blink scheduler: spontaneous blinks plus blinks triggered by gaze shifts.
class blink_generator {
 public:
  void reset(const blink_params& p, rng r, double t_s) noexcept {
    m_p = p;
    m_rng = r;
    m_start = -1e9;
    m_dur = p.duration_mean_s;
    m_count = 0;
    m_next = t_s + next_interval();
  }
  /// Time of the next spontaneous blink.
  double next_time() const noexcept { return m_next; }
  /// Starts the due spontaneous blink (call at next_time()).
  void fire_spontaneous() noexcept {
    const double t = m_next;
    start(t);
    m_next = t + next_interval();
  }
  /// A gaze shift at t whose head moves by head_amplitude (rad): maybe blink now.
  void on_shift(double t, double head_amplitude) noexcept {
    const double x = head_amplitude / m_p.shift_head_full;
    const double p = m_p.shift_p_max * (x < 1.0 ? (x > 0.0 ? x : 0.0) : 1.0);
    if (!m_rng.bernoulli(p)) return;
    if (t - m_start < m_p.refractory_s) return;
    start(t);
    m_next = t + next_interval();  // the spontaneous clock restarts after a blink
  }
  double closure(double t) const noexcept {
    return blink_closure((t - m_start) / m_dur, m_p.close_fraction);
  }
  long long count() const noexcept { return m_count; }
  double last_start() const noexcept { return m_start; }
  double last_duration() const noexcept { return m_dur; }

 private:
  double next_interval() noexcept {
    const double mean = 60.0 / m_p.rate_per_min;
    return m_rng.shifted_gamma(2.0, (mean - m_p.min_interval_s) / 2.0, m_p.min_interval_s);
  }
  void start(double t) noexcept {
    if (t - m_start < m_p.refractory_s) return;
    m_start = t;
    m_dur = clamp(m_rng.normal(m_p.duration_mean_s, m_p.duration_sd_s), m_p.duration_min_s,
                  m_p.duration_max_s);
    ++m_count;
  }

  blink_params m_p{};
  rng m_rng{};
  double m_start = -1e9, m_dur = 0.19, m_next = 0.0;
  long long m_count = 0;
};

}  // namespace motion
}  // namespace s3gaze
