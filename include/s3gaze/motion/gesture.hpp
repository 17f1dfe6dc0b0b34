// SPDX-License-Identifier: MIT
// motion/gesture.hpp: emblematic gestures from script tags as parametric curves.
//
// τ = (t − t0)/D in [0, 1]; every curve is exactly 0 outside [0, 1] and continuous with
// continuous first derivative at both ends. A is the amplitude (signed: a negative nod
// amplitude nods up), c the cycle count. env(τ) = smoothstep(0, 0.2, τ)·smoothstep(1, 0.8, τ),
// hold(τ) = smoothstep(0, 0.2, τ) − smoothstep(0.8, 1, τ).
//
//   nod      head pitch  = A·sin²(π c τ)                       (down and back, c times; A 8°, c 2, 0.4 s/cycle)
//   shake    head yaw    = A·sin(2π c τ)·env(τ)                (A 10°, c 2, 0.5 s/cycle)
//   tilt     head roll   = A·(smoothstep(0,.25,τ) − smoothstep(.75,1,τ))   (A 10°, 1.2 s)
//   eye-roll gaze        = A·(cos πτ, −sin πτ)·env(τ) (yaw, pitch): an arc over the top;
//            head pitch  = −0.15·A·sin²(πτ)                    (A 25°, 1.0 s)
//   look-up  gaze pitch  = −A·hold(τ), head pitch = −0.3·A·hold(τ)  (thinking; A 20°, 1.5 s)
//
// Head parts add to the body-local head angles; gaze parts add to the gaze direction (the
// look-at point moves, and the eyes follow it through the eye IK). The peak of each curve is
// exactly A (nod, shake's middle lobes, tilt, look-up gaze, eye-roll's upward gaze).
// Not guaranteed: the sum of overlapping gestures and the rest of the head motion is clamped
// to the head range by the controller, so a large amplitude on a turned head may saturate.
#pragma once

#include <cmath>

#include "../core/math.hpp"
#include "types.hpp"

namespace s3gaze {
namespace motion {

/// What a gesture adds at one instant (radians).
struct gesture_offset {
  double head_pitch = 0.0, head_yaw = 0.0, head_roll = 0.0;
  double gaze_yaw = 0.0, gaze_pitch = 0.0;

  gesture_offset& operator+=(const gesture_offset& o) noexcept {
    head_pitch += o.head_pitch;
    head_yaw += o.head_yaw;
    head_roll += o.head_roll;
    gaze_yaw += o.gaze_yaw;
    gaze_pitch += o.gaze_pitch;
    return *this;
  }
};

struct gesture_defaults {
  static double amplitude_deg(gesture_kind k) noexcept {
    switch (k) {
      case gesture_kind::nod: return 8.0;
      case gesture_kind::shake: return 10.0;
      case gesture_kind::tilt: return 10.0;
      case gesture_kind::eye_roll: return 25.0;
      case gesture_kind::look_up: return 20.0;
    }
    return 0.0;
  }
  static int cycles(gesture_kind k) noexcept {
    return (k == gesture_kind::nod || k == gesture_kind::shake) ? 2 : 1;
  }
  static double duration_s(gesture_kind k, int cycles) noexcept {
    switch (k) {
      case gesture_kind::nod: return 0.4 * cycles;
      case gesture_kind::shake: return 0.5 * cycles;
      case gesture_kind::tilt: return 1.2;
      case gesture_kind::eye_roll: return 1.0;
      case gesture_kind::look_up: return 1.5;
    }
    return 1.0;
  }
};

/// Resolved gesture parameters (defaults filled in).
struct gesture_curve {
  double t0_s = 0.0, duration_s = 1.0, amplitude = 0.0;  // amplitude in radians
  int cycles = 1;
  gesture_kind kind = gesture_kind::nod;

  static gesture_curve from(const gesture_span& g) noexcept {
    gesture_curve c;
    c.kind = g.kind;
    c.t0_s = g.t0_s;
    c.cycles = g.cycles > 0 ? g.cycles : gesture_defaults::cycles(g.kind);
    c.amplitude = deg2rad(g.amplitude_deg != 0.0f ? static_cast<double>(g.amplitude_deg)
                                                  : gesture_defaults::amplitude_deg(g.kind));
    if (g.duration_s > 0.0f)
      c.duration_s = g.duration_s;
    else if (g.t1_s > g.t0_s)
      c.duration_s = g.t1_s - g.t0_s;
    else
      c.duration_s = gesture_defaults::duration_s(g.kind, c.cycles);
    return c;
  }
  double end_s() const noexcept { return t0_s + duration_s; }

  gesture_offset at(double t) const noexcept {
    gesture_offset o;
    const double tau = (t - t0_s) / duration_s;
    if (!(tau > 0.0) || !(tau < 1.0)) return o;
    const double A = amplitude;
    const double env = smoothstep(0.0, 0.2, tau) * smoothstep(1.0, 0.8, tau);
    const double hold = smoothstep(0.0, 0.2, tau) - smoothstep(0.8, 1.0, tau);
    switch (kind) {
      case gesture_kind::nod: {
        const double s = std::sin(k_pi * cycles * tau);
        o.head_pitch = A * s * s;
        break;
      }
      case gesture_kind::shake: o.head_yaw = A * std::sin(k_two_pi * cycles * tau) * env; break;
      case gesture_kind::tilt:
        o.head_roll = A * (smoothstep(0.0, 0.25, tau) - smoothstep(0.75, 1.0, tau));
        break;
      case gesture_kind::eye_roll: {
        o.gaze_yaw = A * std::cos(k_pi * tau) * env;
        o.gaze_pitch = -A * std::sin(k_pi * tau) * env;
        const double s = std::sin(k_pi * tau);
        o.head_pitch = -0.15 * A * s * s;
        break;
      }
      case gesture_kind::look_up:
        o.gaze_pitch = -A * hold;
        o.head_pitch = -0.3 * A * hold;
        break;
    }
    return o;
  }
};

}  // namespace motion
}  // namespace s3gaze
