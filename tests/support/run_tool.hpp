// SPDX-License-Identifier: MIT
// Runs the built s3gaze tool (S3GAZE_TOOL_PATH) with arguments and captures its exit code
// and combined stdout + stderr.
#pragma once

#include <cstdio>
#include <string>

#include <sys/wait.h>

#include <catch2/catch.hpp>

namespace s3gaze_test {

struct tool_result {
  int code;         ///< exit code, -1 if the tool did not exit normally (signal)
  std::string out;  ///< stdout + stderr
};

inline tool_result run_tool(const std::string& args) {
  const std::string cmd = std::string(S3GAZE_TOOL_PATH) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  std::string out;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int st = ::pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

}  // namespace s3gaze_test
