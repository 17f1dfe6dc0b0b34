// SPDX-License-Identifier: MIT
// ik/head_contribution.hpp: how much of a gaze shift the head takes (S3 paper, Section 5.4).
//
//   θ_head = argmin_θ  w_p‖θ − θ_p‖² + w_h(1 − d)‖θ − θ_h‖² + w_e·d‖θ − θ_eye‖²,
//   d = min(dwell_s, 1),
//
// θ_eye: the gaze direction of the target (yaw, pitch relative to the body, seen from the head
// pivot); θ_h: the current head; θ_p = g(θ_eye, kind): the most probable head angle for that
// gaze direction, a replaceable policy. Each term is a weighted squared distance per axis, so
// the minimiser is the weighted mean, per axis:
//
//   θ* = (w_p θ_p + w_h(1 − d) θ_h + w_e d θ_eye) / (w_p + w_h(1 − d) + w_e d).
//
// Long holds (d → 1) pull the head toward the gaze, short glances (d → 0) keep it where it is.
// Afterwards the head is moved just enough that the eye-in-head angle stays inside the eye
// reach, then clamped to the head range. The reach is the eyes' comfortable range, not their
// motor range: people keep the eyes within about 20–25° of the head and turn the head for the
// rest (docs/calibration.md §3: eye amplitude saturating near 35°, the customary oculomotor
// range), so the head carries every part of a held gaze beyond 24° horizontally and 20°
// vertically (the eyes rest there, under the ±45°/±35° motor range).
//
// Default policy g (default_head_policy), per axis, with A the gaze angle:
//   g(A) = sign(A) · slope(kind) · ramp(|A| − dead_zone),
// ramp(x) = x for x ≥ s, x²/(4s)+x/2+s/4 for |x| < s (a C¹ soft knee of half-width s = 4°),
// 0 below. dead_zone = 15° (Freedman & Sparks 1997: no head contribution to shifts under about
// 15–20° starting from centre). slope: focus/look_at 0.70, generic aversion 0.70, cognitive
// aversion 0.85, intimacy aversion 0.35 (Andrist et al. 2013: head carries 0.4 of cognitive and
// 0.1 of intimacy aversions); the vertical slope is 0.8 times the horizontal one.
// Default weights w_p = 1, w_h = 0.5, w_e = 0.05: with a held gaze (d = 1) this gives a head
// share of 4.8% at 10° and 46% at 40° horizontally (tests/ik/test_ik.cpp); beyond about 50°
// the eye reach sets the head (the share grows to 1 − 24°/A).
//
// Not guaranteed: these defaults are a literature-based model, not fitted to motion capture;
// a learned mapping replaces it by supplying another Policy.
#pragma once

#include <type_traits>
#include <utility>

#include "../core/math.hpp"
#include "angles.hpp"
#include "limits.hpp"

namespace s3gaze {
namespace ik {

/// Objective weights of the head-contribution problem (paper 5.4).
struct head_weights {
  double w_p = 1.0;   ///< pull toward the most probable head angle θ_p
  double w_h = 0.5;   ///< pull toward the current head (scaled by 1 − dwell)
  double w_e = 0.05;  ///< pull toward the gaze direction (scaled by dwell)
  bool valid() const noexcept { return w_p >= 0.0 && w_h >= 0.0 && w_e >= 0.0 && w_p + w_h + w_e > 0.0; }
};

/// Parameters of the default parametric θ_p = g(θ_eye) model (see the file comment).
struct head_policy_params {
  double dead_zone = deg2rad(15.0);
  double knee = deg2rad(4.0);
  double slope_focus = 0.70;
  double slope_avert = 0.70;
  double slope_cognitive = 0.85;
  double slope_intimacy = 0.35;
  double vertical_scale = 0.8;
};

/// Default θ_p policy. A Policy is any type with
///   static yaw_pitch most_probable(const yaw_pitch& gaze, gaze_kind kind, const params_type&) noexcept;
/// and a default-constructible `params_type`.
struct default_head_policy {
  using params_type = head_policy_params;

  static double ramp(double x, double s) noexcept {
    if (x >= s) return x;
    if (x <= -s) return 0.0;
    return x * x / (4.0 * s) + 0.5 * x + 0.25 * s;
  }
  static double slope(gaze_kind k, const params_type& p) noexcept {
    switch (k) {
      case gaze_kind::avert_cognitive: return p.slope_cognitive;
      case gaze_kind::avert_intimacy: return p.slope_intimacy;
      case gaze_kind::avert: return p.slope_avert;
      case gaze_kind::focus:
      case gaze_kind::look_at:
      default: return p.slope_focus;
    }
  }
  static double axis(double a, double s, const params_type& p) noexcept {
    const double m = s * ramp((a < 0.0 ? -a : a) - p.dead_zone, p.knee);
    return a < 0.0 ? -m : m;
  }
  static yaw_pitch most_probable(const yaw_pitch& gaze, gaze_kind kind, const params_type& p) noexcept {
    const double s = slope(kind, p);
    return {axis(gaze.yaw, s, p), axis(gaze.pitch, s * p.vertical_scale, p)};
  }
};

namespace detail {
template <class P, class = void>
struct is_head_policy : std::false_type {};
template <class P>
struct is_head_policy<P, std::void_t<typename P::params_type,
                                     decltype(P::most_probable(std::declval<const yaw_pitch&>(),
                                                               gaze_kind::focus,
                                                               std::declval<const typename P::params_type&>()))>>
    : std::is_same<decltype(P::most_probable(std::declval<const yaw_pitch&>(), gaze_kind::focus,
                                             std::declval<const typename P::params_type&>())),
                   yaw_pitch> {};
}  // namespace detail

/// One head-contribution query.
struct head_query {
  yaw_pitch gaze;          ///< target direction relative to the body, from the head pivot
  yaw_pitch current_head;  ///< θ_h
  double dwell_s = 1.0;    ///< expected hold; < 0 = unknown (treated as 1 s)
  gaze_kind kind = gaze_kind::focus;
};

/// Closed-form head contribution with a replaceable θ_p policy.
template <class Policy = default_head_policy>
class head_contribution {
  static_assert(detail::is_head_policy<Policy>::value,
                "Policy needs params_type and static yaw_pitch most_probable(const yaw_pitch&, "
                "gaze_kind, const params_type&) noexcept");

 public:
  using policy_type = Policy;
  using params_type = typename Policy::params_type;

  head_weights weights{};
  params_type policy_params{};
  /// Eye reach used when planning the head: the eyes are kept inside this box once the head
  /// has arrived: their comfortable range (see the file comment), well inside the ±45°/±35°
  /// motor range.
  eye_limits eye_reach{deg2rad(24.0), deg2rad(20.0), deg2rad(20.0)};
  head_limits limits{};

  static double dwell_weight(double dwell_s) noexcept {
    if (!(dwell_s >= 0.0)) return 1.0;  // unknown or NaN: a held gaze
    return dwell_s < 1.0 ? dwell_s : 1.0;
  }

  /// θ_p for the query.
  yaw_pitch most_probable(const head_query& q) const noexcept {
    return Policy::most_probable(q.gaze, q.kind, policy_params);
  }

  /// The unconstrained minimiser of the objective (closed form, per axis).
  yaw_pitch solve_unconstrained(const head_query& q) const noexcept {
    const double d = dwell_weight(q.dwell_s);
    const yaw_pitch p = most_probable(q);
    const double a = weights.w_p, b = weights.w_h * (1.0 - d), c = weights.w_e * d;
    const double den = a + b + c;
    if (!(den > 0.0)) return q.current_head;
    return {(a * p.yaw + b * q.current_head.yaw + c * q.gaze.yaw) / den,
            (a * p.pitch + b * q.current_head.pitch + c * q.gaze.pitch) / den};
  }

  /// The objective value at θ (for tests and for comparing policies).
  double objective(const yaw_pitch& th, const head_query& q) const noexcept {
    const double d = dwell_weight(q.dwell_s);
    const yaw_pitch p = most_probable(q);
    auto sq = [](double x, double y) { return x * x + y * y; };
    return weights.w_p * sq(th.yaw - p.yaw, th.pitch - p.pitch) +
           weights.w_h * (1.0 - d) * sq(th.yaw - q.current_head.yaw, th.pitch - q.current_head.pitch) +
           weights.w_e * d * sq(th.yaw - q.gaze.yaw, th.pitch - q.gaze.pitch);
  }

  /// Minimiser, then the eye-reach constraint (|gaze − head| within eye_reach), then the head
  /// range. The angles are relative to the pivot; the controller refines the eye-reach step
  /// with the actual eye positions (motion::gaze_controller).
  yaw_pitch solve(const head_query& q) const noexcept {
    yaw_pitch h = solve_unconstrained(q);
    h.yaw = clamp(h.yaw, q.gaze.yaw - eye_reach.yaw_max, q.gaze.yaw + eye_reach.yaw_max);
    // eye pitch = gaze pitch − head pitch must lie in [-pitch_up, pitch_down]
    h.pitch = clamp(h.pitch, q.gaze.pitch - eye_reach.pitch_down, q.gaze.pitch + eye_reach.pitch_up);
    return limits.clamped(h);
  }
};

namespace detail {
/// A head-contribution solver (the animator's head_ik; pipeline/contract.hpp): const
/// solve(head_query) -> yaw_pitch, noexcept, and members eye_reach (eye_limits) and limits
/// (head_limits). head_contribution<Policy> is one.
template <class H, class = void>
struct is_head_solver : std::false_type {};
template <class H>
struct is_head_solver<H, std::void_t<decltype(std::declval<const H&>().solve(std::declval<const head_query&>())),
                                     decltype(std::declval<H&>().eye_reach), decltype(std::declval<H&>().limits)>>
    : std::integral_constant<
          bool, std::is_same<decltype(std::declval<const H&>().solve(std::declval<const head_query&>())), yaw_pitch>::value &&
                    std::is_same<std::decay_t<decltype(std::declval<H&>().eye_reach)>, eye_limits>::value &&
                    std::is_same<std::decay_t<decltype(std::declval<H&>().limits)>, head_limits>::value &&
                    noexcept(std::declval<const H&>().solve(std::declval<const head_query&>()))> {};
}  // namespace detail

}  // namespace ik
}  // namespace s3gaze
