// SPDX-License-Identifier: MIT
// docs/calibration.md §5 checks shared by the head-motion tests (tests/models): the median of
// motion::head_stats over clips, and the §5 ranges every head track must meet.
#pragma once
#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

#include "s3gaze/training/head_teacher.hpp"

namespace s3gaze_test {

/// Field-wise median (upper median for an even count) of per-clip statistics
/// (motion::median_head_stats). Requires >= 1.
inline s3gaze::motion::head_stats median_head_stats(std::vector<s3gaze::motion::head_stats> clips) {
  REQUIRE(!clips.empty());
  s3gaze::motion::head_stats m;
  REQUIRE(s3gaze::motion::median_head_stats(s3gaze::span<s3gaze::motion::head_stats>(clips.data(), clips.size()), m) ==
          s3gaze::status::ok);
  return m;
}
/// The §5 checks (motion::check_section5: the clip ranges of the spread, the speeds within a
/// factor 1.5, the 1/e time in t1e_lo..t1e_hi, r above r_lo), one CHECK each.
inline void check_section5(const s3gaze::motion::head_stats& H, double t1e_lo, double t1e_hi, double r_lo) {
  using s3gaze::motion::section5_result;
  const section5_result r = s3gaze::motion::check_section5(H, t1e_lo, t1e_hi, r_lo);
  for (int i = 0; i < section5_result::k_checks; ++i) {
    INFO("docs/calibration.md §5 check: " << section5_result::k_names[i]);
    CHECK(r.pass[i]);
  }
}
}  // namespace s3gaze_test
