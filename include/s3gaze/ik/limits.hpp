// SPDX-License-Identifier: MIT
// ik/limits.hpp: joint ranges for the eyes and the head (radians).
//
// Eye motor range (docs/calibration.md §3): ±45° horizontal, ±35° vertical. Head range (relative to
// the body/neck frame): yaw ±75°, pitch 45° up / 50° down, roll ±35° — the comfortable active
// range of the neck, not its anatomical extreme. Limits are boxes on the Euler angles.
#pragma once

#include <cmath>

#include "../core/math.hpp"
#include "angles.hpp"

namespace s3gaze {
namespace ik {

/// Eye-in-head range. pitch is positive downward: valid pitch is [-pitch_up, pitch_down].
struct eye_limits {
  double yaw_max = deg2rad(45.0);
  double pitch_up = deg2rad(35.0);
  double pitch_down = deg2rad(35.0);

  bool contains(const yaw_pitch& e, double tol = 1e-9) const noexcept {
    return e.yaw <= yaw_max + tol && e.yaw >= -yaw_max - tol && e.pitch <= pitch_down + tol &&
           e.pitch >= -pitch_up - tol;
  }
  yaw_pitch clamped(const yaw_pitch& e) const noexcept {
    return {clamp(e.yaw, -yaw_max, yaw_max), clamp(e.pitch, -pitch_up, pitch_down)};
  }
  /// Like clamped(), but C¹: identity up to `margin` inside each limit, then a tanh knee that
  /// approaches the limit without reaching it (so a saturating eye has no velocity step).
  yaw_pitch soft_clamped(const yaw_pitch& e, double margin) const noexcept {
    if (!(margin > 0.0)) return clamped(e);
    return {soft(e.yaw, -yaw_max, yaw_max, margin), soft(e.pitch, -pitch_up, pitch_down, margin)};
  }
  static double soft(double x, double lo, double hi, double m) noexcept {
    const double khi = hi - m, klo = lo + m;
    if (x > khi) return khi + m * std::tanh((x - khi) / m);
    if (x < klo) return klo + m * std::tanh((x - klo) / m);
    return x;
  }
  bool valid() const noexcept {
    return yaw_max > 0.0 && pitch_up > 0.0 && pitch_down > 0.0 && yaw_max < k_pi * 0.5 &&
           pitch_up < k_pi * 0.5 && pitch_down < k_pi * 0.5;
  }
};

/// Head-on-body range. pitch positive downward; roll positive toward the character's right.
struct head_limits {
  double yaw_max = deg2rad(75.0);
  double pitch_up = deg2rad(45.0);
  double pitch_down = deg2rad(50.0);
  double roll_max = deg2rad(35.0);

  bool contains(const head_angles& h, double tol = 1e-9) const noexcept {
    return h.yaw <= yaw_max + tol && h.yaw >= -yaw_max - tol && h.pitch <= pitch_down + tol &&
           h.pitch >= -pitch_up - tol && h.roll <= roll_max + tol && h.roll >= -roll_max - tol;
  }
  head_angles clamped(const head_angles& h) const noexcept {
    return {clamp(h.pitch, -pitch_up, pitch_down), clamp(h.yaw, -yaw_max, yaw_max),
            clamp(h.roll, -roll_max, roll_max)};
  }
  yaw_pitch clamped(const yaw_pitch& h) const noexcept {
    return {clamp(h.yaw, -yaw_max, yaw_max), clamp(h.pitch, -pitch_up, pitch_down)};
  }
  bool valid() const noexcept {
    return yaw_max > 0.0 && pitch_up > 0.0 && pitch_down > 0.0 && roll_max >= 0.0 &&
           yaw_max < k_pi && pitch_up < k_pi * 0.5 && pitch_down < k_pi * 0.5 && roll_max < k_pi * 0.5;
  }
};

}  // namespace ik
}  // namespace s3gaze
