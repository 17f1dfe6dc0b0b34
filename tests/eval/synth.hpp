// SPDX-License-Identifier: MIT
// Synthetic tracker streams with a known answer, for the annotate and rhythm tests.
//
// A person alternates focus bouts (looking at a partner at a known direction) and aversion
// bouts (looking 9-25 deg away). Within a bout the gaze rests on one or two targets; between
// targets it makes a minimum-jerk saccade (main sequence 2.2 ms/deg + 21 ms). On top: per-frame
// jitter, microsaccades (0.1-0.8 deg, ~1.5/s), blinks (~0.4/s, N(0.19, 0.04) s: confidence
// drops and the gaze pitch jumps, as OpenFace does with closed lids) and dropouts (tracking
// lost for 1.5-3 s: success = 0, the truth is unknown there). Durations follow
// docs/calibration.md §1 (log-normal bouts), clamped.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include <s3gaze/core/rng.hpp>
#include <s3gaze/eval/track.hpp>

namespace synth {

struct config {
  double fps = 30.0;
  double duration_s = 180.0;
  double partner_yaw_deg = -12.0;
  double partner_pitch_deg = 4.0;
  double focus_radius_deg = 3.0;   // focus targets lie within this cone around the partner
  double avert_min_deg = 9.0;      // aversion targets lie between these angles
  double avert_max_deg = 25.0;
  double noise_deg = 0.3;          // per-axis jitter sd
  double blink_rate_hz = 0.4;
  int dropouts = 3;
  std::uint64_t seed = 7;
};

struct stream {
  s3gaze::eval::track track;
  std::vector<std::int8_t> truth;  // per frame: 0 focus, 1 averted, -1 unknown (dropout)
  double phi_true_deg = 0.0;       // middle of the empty annulus between focus and aversion
};

inline double clampd(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

inline stream generate(const config& c) {
  using s3gaze::deg2rad;
  s3gaze::rng r(c.seed);
  stream s;
  s.phi_true_deg = 0.5 * (c.focus_radius_deg + c.avert_min_deg);
  const std::size_t n = static_cast<std::size_t>(c.duration_s * c.fps);
  // 1. Target sequence: (start time, yaw, pitch in degrees, state).
  struct target {
    double t, yaw, pitch;
    int state;
  };
  std::vector<target> tg;
  double t = 0.0;
  bool focus = true;
  while (t < c.duration_s) {
    const double dur = focus ? clampd(r.lognormal(0.731, 0.6), 0.8, 8.0)
                             : clampd(r.lognormal(0.04, 0.6), 0.4, 3.0);
    const int spots = r.bernoulli(0.3) ? 2 : 1;
    for (int k = 0; k < spots; ++k) {
      double rad, th = r.uniform(0.0, 2.0 * s3gaze::k_pi);
      if (focus) {
        rad = c.focus_radius_deg * std::sqrt(r.uniform());
      } else {
        rad = r.uniform(c.avert_min_deg, c.avert_max_deg);
        if (r.bernoulli(0.4)) th = 0.5 * s3gaze::k_pi + r.uniform(-0.6, 0.6);  // mostly down
      }
      const double yaw = c.partner_yaw_deg + rad * std::cos(th) / std::cos(deg2rad(c.partner_pitch_deg));
      const double pitch = c.partner_pitch_deg + rad * std::sin(th);
      tg.push_back({t + dur * k / spots, yaw, pitch, focus ? 0 : 1});
    }
    t += dur;
    focus = !focus;
  }
  // 2. Per-frame gaze with saccades, microsaccades, jitter.
  std::vector<double> gy(n), gp(n);
  std::size_t ti = 0;
  double ms_y = 0.0, ms_p = 0.0, next_ms = r.exponential(1.5);
  s.truth.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double ts = static_cast<double>(i) / c.fps;
    while (ti + 1 < tg.size() && tg[ti + 1].t <= ts) {
      ++ti;
      ms_y = ms_p = 0.0;
    }
    double y = tg[ti].yaw, p = tg[ti].pitch;
    int st = tg[ti].state;
    // Saccade from the previous target, starting at tg[ti].t.
    if (ti > 0) {
      const double amp = std::hypot(tg[ti].yaw - tg[ti - 1].yaw, tg[ti].pitch - tg[ti - 1].pitch);
      const double sd = 0.0022 * amp + 0.021;
      const double u = (ts - tg[ti].t) / sd;
      if (u < 1.0) {
        const double m = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
        y = tg[ti - 1].yaw + m * (tg[ti].yaw - tg[ti - 1].yaw);
        p = tg[ti - 1].pitch + m * (tg[ti].pitch - tg[ti - 1].pitch);
        if (u < 0.5) st = tg[ti - 1].state;
      }
    }
    if (ts >= next_ms) {
      const double a = r.uniform(0.1, 0.8), th = r.uniform(0.0, 2.0 * s3gaze::k_pi);
      ms_y += a * std::cos(th);
      ms_p += a * std::sin(th);
      // microsaccades wander around the target rather than away from it
      ms_y *= 0.6;
      ms_p *= 0.6;
      next_ms = ts + r.exponential(1.5);
    }
    gy[i] = y + ms_y + r.normal(0.0, c.noise_deg);
    gp[i] = p + ms_p + r.normal(0.0, c.noise_deg);
    s.truth[i] = static_cast<std::int8_t>(st);
  }
  // 3. Frames; blinks and dropouts.
  s.track.frames.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto& f = s.track.frames[i];
    f.time_s = static_cast<double>(i) / c.fps;
    f.gaze_yaw = deg2rad(gy[i]);
    f.gaze_pitch = deg2rad(gp[i]);
    f.head_yaw = 0.4 * f.gaze_yaw;
    f.head_pitch = 0.4 * f.gaze_pitch;
    f.head_roll = 0.0;
    f.confidence = 0.97;
    f.tracked = true;
  }
  for (double bt = r.exponential(c.blink_rate_hz); bt < c.duration_s;
       bt += r.exponential(c.blink_rate_hz)) {
    const double d = clampd(r.normal(0.19, 0.04), 0.08, 0.32);
    for (std::size_t i = static_cast<std::size_t>(bt * c.fps);
         i < n && static_cast<double>(i) / c.fps < bt + d; ++i) {
      s.track.frames[i].confidence = 0.3;
      s.track.frames[i].gaze_pitch += deg2rad(15.0);
    }
  }
  for (int k = 0; k < c.dropouts; ++k) {
    const double st = c.duration_s * (k + 0.5) / (c.dropouts + 0.5);
    const double d = r.uniform(1.5, 3.0);
    for (std::size_t i = static_cast<std::size_t>(st * c.fps);
         i < n && static_cast<double>(i) / c.fps < st + d; ++i) {
      auto& f = s.track.frames[i];
      f.tracked = false;
      f.confidence = 0.0;
      f.gaze_yaw = f.gaze_pitch = 0.0;
      s.truth[i] = -1;
    }
  }
  return s;
}

/// OpenFace pose angles (Rx, Ry, Rz; R = Rx·Ry·Rz in the camera frame) of our head rotation
/// R = Ry(yaw)·Rx(pitch)·Rz(roll), via R_of = M·R·M with M = diag(1, -1, -1).
inline void head_to_openface(double yaw, double pitch, double roll, double& rx, double& ry,
                             double& rz) {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  const Eigen::Matrix3d M = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  const Eigen::Matrix3d Q = M * R * M;
  ry = std::asin(clampd(Q(0, 2), -1.0, 1.0));
  rx = std::atan2(-Q(1, 2), Q(2, 2));
  rz = std::atan2(-Q(0, 1), Q(0, 0));
}

/// The stream as OpenFace 2.x FeatureExtraction CSV text (", " separators, as OpenFace).
inline std::string to_openface_csv(const s3gaze::eval::track& tr) {
  std::string s =
      "frame, face_id, timestamp, confidence, success, gaze_0_x, gaze_0_y, gaze_0_z, gaze_1_x, "
      "gaze_1_y, gaze_1_z, gaze_angle_x, gaze_angle_y, pose_Tx, pose_Ty, pose_Tz, pose_Rx, "
      "pose_Ry, pose_Rz\n";
  char buf[512];
  for (std::size_t i = 0; i < tr.frames.size(); ++i) {
    const auto& f = tr.frames[i];
    // our direction d -> camera g = (d.x, -d.y, -d.z)
    const double dx = std::sin(f.gaze_yaw) * std::cos(f.gaze_pitch), dy = -std::sin(f.gaze_pitch),
                 dz = std::cos(f.gaze_yaw) * std::cos(f.gaze_pitch);
    const double gx = dx, gyv = -dy, gz = -dz;
    const double ax = std::atan2(gx, -gz), ay = std::atan2(gyv, -gz);
    double rx, ry, rz;
    head_to_openface(f.head_yaw, f.head_pitch, f.head_roll, rx, ry, rz);
    if (!f.tracked) {
      std::snprintf(buf, sizeof buf,
                    "%zu, 0, %.3f, %.2f, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0\n", i + 1,
                    f.time_s, f.confidence);
    } else {
      std::snprintf(buf, sizeof buf,
                    "%zu, 0, %.3f, %.2f, 1, %.6f, %.6f, %.6f, %.6f, %.6f, %.6f, %.6f, %.6f, 10.0, "
                    "5.0, 600.0, %.6f, %.6f, %.6f\n",
                    i + 1, f.time_s, f.confidence, gx, gyv, gz, gx, gyv, gz, ax, ay, rx, ry, rz);
    }
    s += buf;
  }
  return s;
}

}  // namespace synth
