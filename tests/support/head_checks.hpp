// CALIBRATION.md §5 checks shared by the head-motion tests (tests/models): the median of
// motion::head_stats over clips, and the §5 ranges every head track must meet.
#pragma once
#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

#include "s3gaze/motion/head_teacher.hpp"

namespace s3gaze_test {

/// Field-wise median (upper median for an even count) of per-clip statistics. Requires >= 1.
inline s3gaze::motion::head_stats median_head_stats(const std::vector<s3gaze::motion::head_stats>& clips) {
  REQUIRE(!clips.empty());
  auto med = [&](auto field) {
    std::vector<double> v;
    v.reserve(clips.size());
    for (const auto& c : clips) v.push_back(field(c));
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  s3gaze::motion::head_stats m;
  for (int a = 0; a < 3; ++a) m.sd_deg[a] = med([a](const auto& c) { return c.sd_deg[a]; });
  m.speed_p50 = med([](const auto& c) { return c.speed_p50; });
  m.speed_p90 = med([](const auto& c) { return c.speed_p90; });
  m.speed_p99 = med([](const auto& c) { return c.speed_p99; });
  m.autocorr_1e_s = med([](const auto& c) { return c.autocorr_1e_s; });
  m.best_r = med([](const auto& c) { return c.best_r; });
  m.best_lag_s = med([](const auto& c) { return c.best_lag_s; });
  return m;
}

/// The §5 checks: per-axis spread inside the clip ranges (pitch 1.1-2.9, yaw 1.3-8.3,
/// roll 1.5-7.2 deg); pitch+yaw speed percentiles within a factor 1.5 of 6.8 / 18.3 / 41.6
/// deg/s (speakers differ by about 3x); autocorrelation below 1/e after t1e_lo..t1e_hi s
/// (§5: about 0.6 s); speed-energy r above r_lo (§5: 0.27, positive coupling).
inline void check_section5(const s3gaze::motion::head_stats& H, double t1e_lo, double t1e_hi, double r_lo) {
  CHECK(H.sd_deg[0] > 1.1);
  CHECK(H.sd_deg[0] < 2.9);
  CHECK(H.sd_deg[1] > 1.3);
  CHECK(H.sd_deg[1] < 8.3);
  CHECK(H.sd_deg[2] > 1.5);
  CHECK(H.sd_deg[2] < 7.2);
  CHECK(H.speed_p50 > 6.8 / 1.5);
  CHECK(H.speed_p50 < 6.8 * 1.5);
  CHECK(H.speed_p90 > 18.3 / 1.5);
  CHECK(H.speed_p90 < 18.3 * 1.5);
  CHECK(H.speed_p99 > 41.6 / 1.5);
  CHECK(H.speed_p99 < 41.6 * 1.5);
  CHECK(H.autocorr_1e_s > t1e_lo);
  CHECK(H.autocorr_1e_s < t1e_hi);
  CHECK(H.best_r > r_lo);
}

}  // namespace s3gaze_test
