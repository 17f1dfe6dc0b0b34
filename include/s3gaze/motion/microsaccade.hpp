// SPDX-License-Identifier: MIT
// motion/microsaccade.hpp: fixational microsaccades (S3 paper, Section 5.7).
//
// In a fixation (the eyes' sub-movements toward the target have all completed) the first
// microsaccade comes max(min_fixation_s, N(0.5, 0.1)) s after the fixation starts, then at
// intervals N(0.5, 0.1) s (clamped to >= 0.2 s): so fixations shorter than 0.5 s have none,
// and a long fixation has close to 2 per second (docs/calibration.md §3: about 1–2 per second).
// Each one moves the eyes' fixational offset (a conjugate rotation added to both eyes' yaw and
// pitch by the controller) by a step of
// amplitude lognormal(median 0.35°, σ 0.45) clamped to [0.05°, 1.9°] in a uniform direction;
// the landing point stays within `radius` of the target (the step is reflected, and as a last
// resort shortened), so the gaze error stays under `radius` and amplitudes under 2°
// (docs/calibration.md: 0.1–1°, rarely up to 2°; the paper draws N(0, 2°) and keeps them under 2°).
// Each is a minimum-jerk sub-movement lasting 2.2 ms/°·A + 21 ms (main sequence).
// A gaze shift returns the offset to zero along with the saccade.
#pragma once

#include <cmath>

#include "../core/math.hpp"
#include "../core/rng.hpp"

namespace s3gaze {
namespace motion {

struct microsaccade_params {
  double interval_mean_s = 0.5;
  double interval_sd_s = 0.1;
  double interval_min_s = 0.2;
  double min_fixation_s = 0.5;
  double amplitude_median = deg2rad(0.35);
  double amplitude_sigma = 0.45;  // of ln(amplitude)
  double amplitude_min = deg2rad(0.05);
  double amplitude_max = deg2rad(1.9);
  double radius = deg2rad(0.35);
  bool valid() const noexcept {
    return interval_mean_s > 0.0 && interval_sd_s >= 0.0 && interval_min_s > 0.0 &&
           min_fixation_s >= 0.0 && amplitude_median > 0.0 && amplitude_sigma >= 0.0 &&
           amplitude_min > 0.0 && amplitude_max >= amplitude_min && radius > 0.0;
  }
};

struct microsaccade_sampler {
  static double first_delay(rng& r, const microsaccade_params& p) noexcept {
    const double d = r.normal(p.interval_mean_s, p.interval_sd_s);
    return d > p.min_fixation_s ? d : p.min_fixation_s;
  }
  static double interval(rng& r, const microsaccade_params& p) noexcept {
    const double d = r.normal(p.interval_mean_s, p.interval_sd_s);
    return d > p.interval_min_s ? d : p.interval_min_s;
  }
  /// New fixational offset (yaw, pitch) from the current one `off`.
  static void step(rng& r, const microsaccade_params& p, const double off[2], double out[2]) noexcept {
    const double a = clamp(p.amplitude_median * det_exp(r.normal(0.0, p.amplitude_sigma)),
                           p.amplitude_min, p.amplitude_max);
    const double phi = r.uniform(0.0, k_two_pi);
    const double dy = a * std::cos(phi), dp = a * std::sin(phi);
    double cy = off[0] + dy, cp = off[1] + dp;
    const double r2 = p.radius * p.radius;
    if (cy * cy + cp * cp > r2) {  // reflect the step
      cy = off[0] - dy;
      cp = off[1] - dp;
    }
    const double n2 = cy * cy + cp * cp;
    if (n2 > r2) {  // still outside: land on the boundary
      const double s = p.radius / std::sqrt(n2);
      cy *= s;
      cp *= s;
    }
    out[0] = cy;
    out[1] = cp;
  }
  static double duration_s(double amplitude_rad) noexcept {
    return 2.2e-3 * rad2deg(amplitude_rad < 0.0 ? -amplitude_rad : amplitude_rad) + 0.021;
  }
};

}  // namespace motion
}  // namespace s3gaze
