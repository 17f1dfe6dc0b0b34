// SPDX-License-Identifier: MIT
// S3GAZE_ASSERT_MODE_ABORT: a failing assert prints file:line and aborts (the CTest test
// expects the abort: WILL_FAIL).
#define S3GAZE_ASSERT_MODE S3GAZE_ASSERT_MODE_ABORT
#include <s3gaze/config.hpp>

int main(int argc, char**) {
  S3GAZE_ASSERT(argc == 1, "must pass");
  S3GAZE_ASSERT(argc == 2, "expected failure");
  return 0;
}
