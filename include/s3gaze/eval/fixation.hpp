// SPDX-License-Identifier: MIT
// eval/fixation.hpp: dispersion-threshold fixation detection (I-DT) over a gaze stream.
//
// Salvucci & Goldberg, "Identifying fixations and saccades in eye-tracking protocols"
// (ETRA 2000), the I-DT algorithm, as the S3 paper (Pan et al. 2024, Section 4.2) uses it to
// turn noisy per-frame gaze into fixations before clustering:
//   a window of at least `min_duration_s` is a fixation when its dispersion
//   D = (max yaw - min yaw) + (max pitch - min pitch) is at most `max_dispersion_deg`;
//   it then grows frame by frame while D stays under the threshold.
// Windows never span invalid frames (unbridged tracking gaps). Jitter and microsaccades
// (0.1-1 deg, docs/calibration.md §3) stay inside the dispersion threshold, so they are
// absorbed into the fixation and its centroid; saccades break it.
//
// Defaults: 3.0 deg dispersion (about 1.5 deg per axis, so jitter of sd 0.3-0.4 deg and
// microsaccades under 1 deg stay inside) and 0.10 s minimum duration (the shortest
// conversational fixations, docs/calibration.md §3, median 178-211 ms). OpenFace gaze on
// real video is noisier than an eye tracker: raise max_dispersion_deg (4-6) for it.
//
// Not guaranteed: I-DT splits a long fixation when slow drift exceeds the threshold (the
// halves keep near-identical centroids, which is harmless for labelling).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "../core/math.hpp"

namespace s3gaze::eval {

struct idt_config {
  double max_dispersion_deg = 3.0;  ///< dispersion threshold (yaw range + pitch range), degrees
  double min_duration_s = 0.10;     ///< shortest fixation
};

/// A detected fixation: frames [first, last] inclusive.
struct fixation {
  std::size_t first = 0;
  std::size_t last = 0;
  double start_s = 0.0;
  double end_s = 0.0;     ///< time of the last frame
  double yaw = 0.0;       ///< centroid, radians
  double pitch = 0.0;     ///< centroid, radians
  double duration_s() const noexcept { return end_s - start_s; }
};

/// I-DT over parallel arrays (n frames): times, gaze yaw/pitch (radians), valid flags.
/// Returns fixations in time order.
inline std::vector<fixation> detect_fixations_idt(const std::vector<double>& time_s,
                                                  const std::vector<double>& yaw,
                                                  const std::vector<double>& pitch,
                                                  const std::vector<bool>& valid,
                                                  const idt_config& cfg = {}) {
  std::vector<fixation> out;
  const std::size_t n = time_s.size();
  if (yaw.size() != n || pitch.size() != n || valid.size() != n) return out;
  const double thr = deg2rad(cfg.max_dispersion_deg);
  std::size_t i = 0;
  while (i < n) {
    if (!valid[i]) {
      ++i;
      continue;
    }
    // Initial window: frames i..j with t[j] - t[i] >= min duration, all valid.
    std::size_t j = i;
    bool broken = false;
    double ymin = yaw[i], ymax = yaw[i], pmin = pitch[i], pmax = pitch[i];
    while (time_s[j] - time_s[i] < cfg.min_duration_s) {
      if (j + 1 >= n || !valid[j + 1]) {
        broken = true;
        break;
      }
      ++j;
      ymin = std::min(ymin, yaw[j]);
      ymax = std::max(ymax, yaw[j]);
      pmin = std::min(pmin, pitch[j]);
      pmax = std::max(pmax, pitch[j]);
    }
    if (broken) {
      i = j + 1;
      continue;
    }
    if ((ymax - ymin) + (pmax - pmin) > thr) {
      ++i;
      continue;
    }
    // Grow while the dispersion stays under the threshold.
    while (j + 1 < n && valid[j + 1]) {
      const double y0 = std::min(ymin, yaw[j + 1]), y1 = std::max(ymax, yaw[j + 1]);
      const double p0 = std::min(pmin, pitch[j + 1]), p1 = std::max(pmax, pitch[j + 1]);
      if ((y1 - y0) + (p1 - p0) > thr) break;
      ymin = y0;
      ymax = y1;
      pmin = p0;
      pmax = p1;
      ++j;
    }
    fixation f;
    f.first = i;
    f.last = j;
    f.start_s = time_s[i];
    f.end_s = time_s[j];
    double sy = 0.0, sp = 0.0;
    for (std::size_t k = i; k <= j; ++k) {
      sy += yaw[k];
      sp += pitch[k];
    }
    f.yaw = sy / static_cast<double>(j - i + 1);
    f.pitch = sp / static_cast<double>(j - i + 1);
    out.push_back(f);
    i = j + 1;
  }
  return out;
}

/// Unit gaze direction for (yaw, pitch) in the project's frame (+Z forward, +Y up, +X the
/// person's left): (sin yaw cos pitch, -sin pitch, cos yaw cos pitch).
inline vec3d gaze_direction(double yaw, double pitch) noexcept {
  return vec3d(std::sin(yaw) * std::cos(pitch), -std::sin(pitch), std::cos(yaw) * std::cos(pitch));
}

/// Angle between two gaze directions given as (yaw, pitch), radians.
inline double gaze_angle_between(double yaw_a, double pitch_a, double yaw_b,
                                 double pitch_b) noexcept {
  const vec3d a = gaze_direction(yaw_a, pitch_a), b = gaze_direction(yaw_b, pitch_b);
  // atan2 of |a x b| and a.b: accurate for small angles, unlike acos.
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace s3gaze::eval
