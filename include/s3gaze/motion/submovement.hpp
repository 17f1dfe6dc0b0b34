// SPDX-License-Identifier: MIT
// motion/submovement.hpp: movements as sums of minimum-jerk sub-movements (S3 paper, 5.4).
//
// A sub-movement from t0 to tf with displacement Δ has the unit-area velocity bell
//   v(t0, tf, t) = 30/(tf − t0)⁵ · (t − tf)²(t − t0)²            (t0 ≤ t ≤ tf, 0 elsewhere)
// scaled by Δ; its integral is the minimum-jerk position profile
//   s(τ) = 10τ³ − 15τ⁴ + 6τ⁵,  τ = (t − t0)/(tf − t0).
// Position, velocity and acceleration are all continuous (the bell starts and ends with zero
// velocity and zero acceleration), so any sum of them — overlapping or not — has no step in
// velocity. Peak velocity is 1.875·Δ/(tf − t0), at the midpoint.
//
// Saccade main sequence (docs/calibration.md §3): duration ≈ 2.2 ms/° · A + 21 ms; peak velocity
// saturating near 500°/s, modelled as V(A) = 500°/s · (1 − exp(−A / 14°)) (Baloh et al. 1975
// form). main_sequence_duration_s() returns the shortest duration ≥ the paper's 100 ms that
// also keeps 1.875·A/D ≤ V(A) and D ≥ 2.2 ms/°·A + 21 ms.
#pragma once

#include <cmath>
#include <cstddef>
#include <type_traits>

#include "../core/math.hpp"
#include "../core/static_vector.hpp"

namespace s3gaze {
namespace motion {

/// Minimum-jerk position fraction s(τ) for τ clamped to [0, 1].
inline double minjerk_position(double tau) noexcept {
  if (tau <= 0.0) return 0.0;
  if (tau >= 1.0) return 1.0;
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}

/// The paper's unit-area velocity bell v(t0, tf, t).
inline double minjerk_velocity(double t0, double tf, double t) noexcept {
  if (!(t > t0) || !(t < tf)) return 0.0;
  const double d = tf - t0;
  const double a = t - tf, b = t - t0;
  return 30.0 / (d * d * d * d * d) * a * a * b * b;
}

/// The default velocity profile of a sub-movement (the paper's minimum-jerk bell). A velocity
/// profile is any type with
///   static double position(double tau) noexcept;                  s(tau), s(0) = 0, s(1) = 1
///   static double velocity(double t0, double tf, double t) noexcept; ds/dt of the unit movement
///   static constexpr double k_peak_velocity;                      max ds/dtau (peak = k * D / T)
/// (pipeline/contract.hpp, slot velocity_profile); submovement_sum and gaze_controller take one.
struct minimum_jerk {
  static constexpr double k_peak_velocity = 1.875;
  static double position(double tau) noexcept { return minjerk_position(tau); }
  static double velocity(double t0, double tf, double t) noexcept { return minjerk_velocity(t0, tf, t); }
};

namespace detail {
template <class V, class = void>
struct is_velocity_profile : std::false_type {};
template <class V>
struct is_velocity_profile<V, std::void_t<decltype(V::position(0.0)), decltype(V::velocity(0.0, 1.0, 0.5)),
                                          decltype(V::k_peak_velocity)>>
    : std::integral_constant<bool, std::is_convertible<decltype(V::position(0.0)), double>::value &&
                                       std::is_convertible<decltype(V::velocity(0.0, 1.0, 0.5)), double>::value &&
                                       noexcept(V::position(0.0)) && noexcept(V::velocity(0.0, 1.0, 0.5))> {};
}  // namespace detail

/// Main-sequence peak velocity (rad/s) for a saccade of amplitude a (rad).
inline double main_sequence_peak_velocity(double amplitude_rad) noexcept {
  const double a = amplitude_rad < 0.0 ? -amplitude_rad : amplitude_rad;
  return deg2rad(500.0) * (1.0 - det_exp(-a / deg2rad(14.0)));
}

/// Eye sub-movement duration (s) for amplitude a (rad): at least `min_s` (paper: 100 ms),
/// the main-sequence duration, and long enough for the peak velocity to stay on the main
/// sequence (peak_factor: the velocity profile's k_peak_velocity, 1.875 for minimum jerk).
inline double main_sequence_duration_s(double amplitude_rad, double min_s = 0.1,
                                       double peak_factor = minimum_jerk::k_peak_velocity) noexcept {
  const double a = amplitude_rad < 0.0 ? -amplitude_rad : amplitude_rad;
  double d = 2.2e-3 * rad2deg(a) + 0.021;
  const double v = main_sequence_peak_velocity(a);
  if (v > 0.0) {
    const double dv = peak_factor * a / v;
    if (dv > d) d = dv;
  }
  return d > min_s ? d : min_s;
}

/// A sum of sub-movements (shape: Profile, minimum jerk by default) in Dim dimensions, at
/// most N in flight.
/// Completed sub-movements are folded into a base value by retire(); position(t) and
/// velocity(t) are exact closed forms (no integration, so any frame rate samples the same
/// curve).
template <int Dim, std::size_t N, class Profile = minimum_jerk>
class submovement_sum {
  static_assert(detail::is_velocity_profile<Profile>::value,
                "velocity profile: needs `static double position(double tau) noexcept` (s(0) = 0, s(1) = 1), "
                "`static double velocity(double t0, double tf, double t) noexcept` and "
                "`static constexpr double k_peak_velocity` (pipeline/contract.hpp)");

 public:
  using profile_type = Profile;
  struct sub {
    double t0 = 0.0, tf = 0.0;
    double delta[Dim] = {};
  };

  void reset(const double* start) noexcept {
    m_active.clear();
    for (int i = 0; i < Dim; ++i) m_base[i] = start[i];
  }

  /// Adds a sub-movement starting at t0 lasting duration_s. If N are already in flight, the
  /// one ending first is folded in immediately (a position step: never happens with the
  /// controller's schedules, whose capacity covers the worst case).
  void add(double t0, double duration_s, const double* delta) noexcept {
    if (!(duration_s > 1e-6)) {
      for (int i = 0; i < Dim; ++i) m_base[i] += delta[i];
      return;
    }
    if (m_active.full()) {
      std::size_t k = 0;
      for (std::size_t j = 1; j < m_active.size(); ++j)
        if (m_active[j].tf < m_active[k].tf) k = j;
      fold(k);
    }
    sub s;
    s.t0 = t0;
    s.tf = t0 + duration_s;
    for (int i = 0; i < Dim; ++i) s.delta[i] = delta[i];
    m_active.push_back(s);
  }

  /// Folds sub-movements that have ended by t into the base.
  void retire(double t) noexcept {
    for (std::size_t j = 0; j < m_active.size();) {
      if (m_active[j].tf <= t) {
        fold(j);
      } else {
        ++j;
      }
    }
  }

  /// Removes the sub-movements that start after t: they contribute nothing up to t, so the
  /// curve up to t is unchanged (a planned movement that is called off).
  void drop_unstarted(double t) noexcept {
    for (std::size_t j = 0; j < m_active.size();) {
      if (m_active[j].t0 > t) {
        for (std::size_t k = j + 1; k < m_active.size(); ++k) m_active[k - 1] = m_active[k];
        m_active.pop_back();
      } else {
        ++j;
      }
    }
  }

  /// Shifts the whole curve (base) by d: used for pursuit of a slowly moving target.
  void offset(const double* d) noexcept {
    for (int i = 0; i < Dim; ++i) m_base[i] += d[i];
  }

  void position(double t, double* out) const noexcept {
    for (int i = 0; i < Dim; ++i) out[i] = m_base[i];
    for (const sub& s : m_active) {
      const double f = Profile::position((t - s.t0) / (s.tf - s.t0));
      for (int i = 0; i < Dim; ++i) out[i] += f * s.delta[i];
    }
  }
  void velocity(double t, double* out) const noexcept {
    for (int i = 0; i < Dim; ++i) out[i] = 0.0;
    for (const sub& s : m_active) {
      const double v = Profile::velocity(s.t0, s.tf, t);
      for (int i = 0; i < Dim; ++i) out[i] += v * s.delta[i];
    }
  }
  /// Where the curve ends once every sub-movement in flight has completed.
  void planned_end(double* out) const noexcept {
    for (int i = 0; i < Dim; ++i) out[i] = m_base[i];
    for (const sub& s : m_active)
      for (int i = 0; i < Dim; ++i) out[i] += s.delta[i];
  }
  /// Latest end time of the sub-movements in flight (or -inf-like when none).
  double end_time() const noexcept {
    double e = -1e300;
    for (const sub& s : m_active) e = s.tf > e ? s.tf : e;
    return e;
  }
  bool moving() const noexcept { return !m_active.empty(); }
  std::size_t in_flight() const noexcept { return m_active.size(); }

 private:
  void fold(std::size_t j) noexcept {
    for (int i = 0; i < Dim; ++i) m_base[i] += m_active[j].delta[i];
    // keep order stable (determinism does not depend on it, but summation order does)
    for (std::size_t k = j + 1; k < m_active.size(); ++k) m_active[k - 1] = m_active[k];
    m_active.pop_back();
  }

  double m_base[Dim] = {};
  static_vector<sub, N> m_active;
};

}  // namespace motion
}  // namespace s3gaze
