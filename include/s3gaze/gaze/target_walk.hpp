// SPDX-License-Identifier: MIT
// gaze/target_walk.hpp: where an averted gaze lands (S3 §5.3) and the ambient aversion
// targets placed around the partner.
//
// Random walk over candidates (scene objects, other agents, ambient points):
//   w_i = s_i · exp(−κ · max(1, 1/dur) · ‖v_i − v_prev‖),   P(i) = w_i / Σ_j w_j
// (the paper's softmax over log s_i − κ·...), κ = 1.33, where v_i is the unit direction from
// the agent's eyes to candidate i, v_prev the direction of the current (previous) target and
// dur the duration of the fixation about to start, drawn first from the shifted gamma
// dur = 0.08 + Gamma(α = 1.2394, θ = 0.1880) s (docs/calibration.md §4). Short fixations thus
// favour near targets. The next shift of the walk comes when the fixation ends.
//
// Ambient targets: most scenes have few hotspots, so every aversion step also offers one
// ambient point at the partner's distance, displaced from the line of sight to the partner
// by an amplitude A in a direction class:
//   cognitive aversions (own turn began less than cognitive_window_s ago): up 70%, down 20%,
//   side 10%; intimacy aversions (otherwise): side 70%, down 20%, up 10% (Andrist et al.,
//   docs/calibration.md §2); side = left or right with equal odds;
//   A = floor + (−6.9 · ln(P / 15.7))°, P ~ U(1, 15) (the Eyes Alive amplitude law,
//   docs/calibration.md §3, 0.3–19°), shifted by floor = 5° (the eye-contact cone half-width) so
//   an aversion leaves the face; scaled by the agent's style.aversion_amplitude, capped at
//   60°; the direction within its class is jittered by up to ±tan⁻¹(0.5) ≈ 26.6° about the
//   class axis, never crossing into the opposite half-plane.
// "up" is above the agent's line of sight to the partner's eyes; "left" is toward the
// agent's left (+X when looking along +Z), as docs/conventions.md.
//
// Trigonometry is done with explicit polynomials (det_sin/det_cos below) so targets are
// bit-identical across standard libraries, like s3gaze::rng.
#pragma once

#include <cstddef>
#include <cstdint>

#include "../core/math.hpp"
#include "../core/rng.hpp"
#include "../core/span.hpp"

namespace s3gaze::gaze {

/// What a gaze target is.
enum class target_kind : std::uint8_t { focus = 0, avert = 1, look_at = 2 };

constexpr const char* to_string(target_kind k) noexcept {
  return k == target_kind::focus ? "focus" : (k == target_kind::avert ? "avert" : "look_at");
}

/// Direction class of an ambient aversion.
enum class aversion_direction : std::uint8_t { up = 0, down = 1, left = 2, right = 3 };

constexpr const char* to_string(aversion_direction d) noexcept {
  switch (d) {
    case aversion_direction::up: return "up";
    case aversion_direction::down: return "down";
    case aversion_direction::left: return "left";
    case aversion_direction::right: return "right";
  }
  return "?";
}

/// One candidate of the walk.
struct walk_candidate {
  vec3 point{0.0f, 0.0f, 0.0f};
  float salience = 0.0f;
  int agent = -1;    ///< another agent, or -1
  int hotspot = -1;  ///< a hotspot, or -1; both -1 = ambient point
  aversion_direction direction = aversion_direction::up;  ///< ambient only
};

namespace detail {
/// sin/cos by Taylor series for |x| <= ~1.1 (error < 1e-13 there): only + − * /.
inline double det_sin(double x) noexcept {
  const double x2 = x * x;
  double term = x, sum = x;
  for (int k = 1; k <= 9; ++k) {
    term *= -x2 / static_cast<double>((2 * k) * (2 * k + 1));
    sum += term;
  }
  return sum;
}
inline double det_cos(double x) noexcept {
  const double x2 = x * x;
  double term = 1.0, sum = 1.0;
  for (int k = 1; k <= 9; ++k) {
    term *= -x2 / static_cast<double>((2 * k - 1) * (2 * k));
    sum += term;
  }
  return sum;
}
inline vec3 safe_normalized(const vec3& v, const vec3& fallback) noexcept {
  const float n = v.norm();
  return n > 1e-9f ? vec3(v / n) : fallback;
}
}  // namespace detail

/// Line-of-sight frame of an agent looking at a point: forward, left, up (orthonormal).
struct sight_frame {
  vec3 forward, left, up;
  static sight_frame toward(const vec3& eye, const vec3& target) noexcept {
    sight_frame f;
    f.forward = detail::safe_normalized(target - eye, vec3(0.0f, 0.0f, 1.0f));
    f.left = detail::safe_normalized(vec3(0.0f, 1.0f, 0.0f).cross(f.forward), vec3(1.0f, 0.0f, 0.0f));
    f.up = f.forward.cross(f.left);
    return f;
  }
  /// Elevation and lateral components of the direction to p (positive = up / left).
  float elevation(const vec3& eye, const vec3& p) const noexcept { return (p - eye).dot(up); }
  float lateral(const vec3& eye, const vec3& p) const noexcept { return (p - eye).dot(left); }
};

/// The S3 target walk (policy: fixation(), weights(), choose()).
struct s3_target_walk {
  double kappa = 1.33;
  double gamma_shape = 1.2394;
  double gamma_scale = 0.1880;
  double gamma_loc = 0.08;

  /// Fixation duration of the next aversion target (seconds).
  double fixation(rng& r) const noexcept { return r.shifted_gamma(gamma_shape, gamma_scale, gamma_loc); }

  /// w_i for every candidate (out must hold c.size() values).
  void weights(const vec3& eye, const vec3& prev_point, span<const walk_candidate> c,
               double dur_s, double* out) const noexcept {
    const vec3 vp = detail::safe_normalized(prev_point - eye, vec3(0.0f, 0.0f, 1.0f));
    const double k = kappa * (dur_s > 0.0 && 1.0 / dur_s > 1.0 ? 1.0 / dur_s : 1.0);
    for (std::size_t i = 0; i < c.size(); ++i) {
      const vec3 vi = detail::safe_normalized(c[i].point - eye, vp);
      const double d = static_cast<double>((vi - vp).norm());
      out[i] = c[i].salience > 0.0f ? static_cast<double>(c[i].salience) * det_exp(-k * d) : 0.0;
    }
  }

  /// Draws a candidate index (c.size() if all weights are zero). scratch holds c.size().
  std::size_t choose(const vec3& eye, const vec3& prev_point, span<const walk_candidate> c,
                     double dur_s, rng& r, double* scratch) const noexcept {
    weights(eye, prev_point, c, dur_s, scratch);
    return r.categorical(span<const double>(scratch, c.size()));
  }
};

/// Ambient aversion targets around the partner.
struct ambient_targets {
  /// Direction-class probabilities {up, down, side} of cognitive and intimacy aversions.
  double cognitive_up = 0.7, cognitive_down = 0.2, cognitive_side = 0.1;
  double intimacy_up = 0.1, intimacy_down = 0.2, intimacy_side = 0.7;
  double floor_deg = 5.0;       ///< added to the Eyes Alive amplitude
  double max_deg = 60.0;        ///< cap after the style scale
  double jitter_ratio = 0.5;    ///< lateral jitter / axis (tan of the max jitter angle)

  aversion_direction draw_direction(bool cognitive, rng& r) const noexcept {
    const double w[3] = {cognitive ? cognitive_up : intimacy_up,
                         cognitive ? cognitive_down : intimacy_down,
                         cognitive ? cognitive_side : intimacy_side};
    const std::size_t k = r.categorical(span<const double>(w, 3));
    if (k == 0) return aversion_direction::up;
    if (k == 1) return aversion_direction::down;
    return r.bernoulli(0.5) ? aversion_direction::left : aversion_direction::right;
  }
  /// Amplitude in degrees: floor + (−6.9 ln(P/15.7)), P ~ U(1, 15); times `scale`, capped.
  double draw_amplitude_deg(double scale, rng& r) const noexcept {
    const double p = r.uniform(1.0, 15.0);
    double a = (floor_deg + (-6.9 * det_log(p / 15.7))) * scale;
    return a > max_deg ? max_deg : (a < 0.0 ? 0.0 : a);
  }
  /// The point at the partner's distance, `amplitude_deg` away from the line of sight in
  /// `dir`, with jitter u in [−1, 1] across the class axis.
  static vec3 place(const vec3& eye, const vec3& partner_point, aversion_direction dir,
                    double amplitude_deg, double jitter, double jitter_ratio) noexcept {
    const sight_frame f = sight_frame::toward(eye, partner_point);
    vec3 axis, across;
    switch (dir) {
      case aversion_direction::up: axis = f.up; across = f.left; break;
      case aversion_direction::down: axis = -f.up; across = f.left; break;
      case aversion_direction::left: axis = f.left; across = f.up; break;
      default: axis = -f.left; across = f.up; break;
    }
    const vec3 u = detail::safe_normalized(
        axis + across * static_cast<float>(jitter * jitter_ratio), axis);
    const double a = amplitude_deg * k_rad_per_deg;
    const vec3 d = f.forward * static_cast<float>(detail::det_cos(a)) +
                   u * static_cast<float>(detail::det_sin(a));
    const float dist = (partner_point - eye).norm();
    return eye + d * (dist > 0.05f ? dist : 1.0f);
  }
  /// Draws one ambient candidate.
  walk_candidate draw(const vec3& eye, const vec3& partner_point, aversion_direction dir,
                      double amplitude_scale, float salience, rng& r) const noexcept {
    walk_candidate c;
    c.direction = dir;
    c.salience = salience;
    const double amp = draw_amplitude_deg(amplitude_scale, r);
    const double jit = r.uniform(-1.0, 1.0);
    c.point = place(eye, partner_point, dir, amp, jit, jitter_ratio);
    return c;
  }
};

}  // namespace s3gaze::gaze
