// SPDX-License-Identifier: MIT
// s3gaze: the command-line tool. Subcommands live in cmd_<name>.cpp files.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <s3gaze/net/simd/kernels.hpp>
#include <s3gaze/version.hpp>

#include "command.hpp"

namespace {
void print_help() {
  std::printf("s3gaze %s - speech, script and scene driven head and eye animation\n\n",
              S3GAZE_VERSION_STRING);
  std::printf("usage: s3gaze <command> [options]\n       s3gaze help <command>\n\ncommands:\n");
  for (auto& [name, info] : s3gaze::cli::registry())
    std::printf("  %-16s %s\n", name.c_str(), info.summary);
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
    std::printf("s3gaze %s\n", S3GAZE_VERSION_STRING);
#if defined(S3GAZE_DISPATCH) && S3GAZE_DISPATCH
    std::printf("isa: %s (run-time dispatch)\n", s3gaze::net::active_isa_name());
#else
    std::printf("isa: %s (compile time)\n", s3gaze::net::active_isa_name());
#endif
    return k_exit_ok;
  }
  if (cmd == "--help" || cmd == "-h") {
    print_help();
    return k_exit_ok;
  }
  if (cmd == "help") {
    if (argc < 3) {
      print_help();
      return k_exit_ok;
    }
    auto it = registry().find(argv[2]);
    if (it == registry().end()) return bad_input(std::string("unknown command '") + argv[2] + "'");
    std::printf("%s\n", it->second.usage);
    return k_exit_ok;
  }
  auto it = registry().find(cmd);
  if (it == registry().end()) {
    std::fprintf(stderr, "s3gaze: error: unknown command '%s' (see s3gaze --help)\n", cmd.c_str());
    return k_exit_bad_input;
  }
  std::vector<std::string> rest(argv + 2, argv + argc);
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
    std::fprintf(stderr, "s3gaze: internal error: %s\n", e.what());
    return k_exit_failure;
  }
}
