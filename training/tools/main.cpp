// SPDX-License-Identifier: MIT
// s3gaze-train: the training tool (not installed). Subcommands live in cmd_<name>.cpp files and
// register with the s3gaze tool's command framework (examples/s3gaze/command.hpp).
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <s3gaze/version.hpp>

#include "command.hpp"

namespace {
void print_help() {
  std::printf("s3gaze-train %s - training inputs and teacher labels for the s3gaze models\n\n",
              S3GAZE_VERSION_STRING);
  std::printf("usage: s3gaze-train <command> [options]\n       s3gaze-train help <command>\n\ncommands:\n");
  for (auto& [name, info] : s3gaze::cli::registry()) std::printf("  %-16s %s\n", name.c_str(), info.summary);
  std::printf("\n  --version        print the version\n  --help           this text\n");
}
}  // namespace

int main(int argc, char** argv) {
  using namespace s3gaze::cli;
  if (argc < 2) {
    print_help();
    return k_exit_bad_input;
  }
  const std::string cmd = argv[1];
  if (cmd == "--version" || cmd == "version") {
    std::printf("s3gaze-train %s\n", S3GAZE_VERSION_STRING);
    return k_exit_ok;
  }
  if (cmd == "--help" || cmd == "-h" || (cmd == "help" && argc < 3)) {
    print_help();
    return k_exit_ok;
  }
  const std::string name = cmd == "help" ? argv[2] : cmd;
  auto it = registry().find(name);
  if (it == registry().end()) {
    std::fprintf(stderr, "s3gaze-train: error: unknown command '%s' (see s3gaze-train --help)\n", name.c_str());
    return k_exit_bad_input;
  }
  std::vector<std::string> rest(argv + 2, argv + argc);
  if (cmd == "help") rest.assign(1, "--help");
  for (auto& a : rest) {
    if (a == "--help" || a == "-h") {
      std::printf("%s\n", it->second.usage);
      return k_exit_ok;
    }
  }
  args a(cmd, rest);
  try {
    return it->second.fn(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "s3gaze-train: internal error: %s\n", e.what());
    return k_exit_failure;
  }
}
