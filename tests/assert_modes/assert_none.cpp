// SPDX-License-Identifier: MIT
// S3GAZE_ASSERT_MODE_NONE: asserts are compiled out; the condition is not even evaluated.
#define S3GAZE_ASSERT_MODE S3GAZE_ASSERT_MODE_NONE
#include <s3gaze/config.hpp>

#include <cstdio>

static int evaluated = 0;
static bool side_effect() {
  ++evaluated;
  return false;
}

int main() {
  S3GAZE_ASSERT(side_effect(), "compiled out");
  std::printf("evaluated %d times\n", evaluated);
  return evaluated == 0 ? 0 : 1;
}
