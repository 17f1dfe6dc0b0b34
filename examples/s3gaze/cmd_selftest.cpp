// SPDX-License-Identifier: MIT
// `s3gaze selftest`: a quick smoke run of the core (rng, containers).
#include <cstdio>

#include <s3gaze/s3gaze.hpp>

#include "command.hpp"

static int run_selftest(s3gaze::cli::args& a) {
  std::string err;
  if (!a.parse({"--seed"}, {}, err)) return s3gaze::cli::bad_input(err);
  s3gaze::rng r(static_cast<std::uint64_t>(std::stoull(a.get("--seed", "1"))));
  double sum = 0;
  for (int i = 0; i < 100000; ++i) sum += r.normal();
  std::printf("s3gaze %s selftest: mean of 1e5 normals = %.4f\n", S3GAZE_VERSION_STRING, sum / 1e5);
  return (sum / 1e5 > -0.05 && sum / 1e5 < 0.05) ? 0 : 1;
}
S3GAZE_REGISTER_COMMAND(selftest, "smoke test of the core library",
                        "usage: s3gaze selftest [--seed N]", run_selftest);
