// SPDX-License-Identifier: MIT
// S3GAZE_ASSERT_MODE_HANDLER: a failing assert calls the installed handler (which here
// exits 0 to report success); reaching the end means the handler was not called.
#define S3GAZE_ASSERT_MODE S3GAZE_ASSERT_MODE_HANDLER
#include <s3gaze/config.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>

static void handler(const char* cond, const char* msg, const char* file, int line) {
  const bool ok = std::strcmp(msg, "expected failure") == 0 && std::strstr(cond, "x == 2") && file && line > 0;
  std::printf("handler called: %s (%s) at %s:%d\n", cond, msg, file, line);
  std::exit(ok ? 0 : 3);
}

int main(int argc, char**) {
  s3gaze::set_assert_handler(handler);
  const int x = argc;  // 1
  S3GAZE_ASSERT(x == 1, "must pass");
  S3GAZE_ASSERT(x == 2, "expected failure");
  std::puts("handler was not called");
  return 1;
}
