// SPDX-License-Identifier: MIT
// core/interval.hpp: a time interval [start_s, end_s) in seconds, the one type for speech spans,
// transcript sentences and labelled focus/aversion bouts (gaze::interval and eval::interval
// name it).
#pragma once

namespace s3gaze {

/// A time interval [start_s, end_s), seconds.
struct interval {
  double start_s = 0.0;
  double end_s = 0.0;
};

}  // namespace s3gaze
