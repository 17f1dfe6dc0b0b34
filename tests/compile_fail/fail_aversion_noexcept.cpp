// SPDX-License-Identifier: MIT
// An aversion policy whose call may throw: the hot path throws nothing.
// expect: s3gaze config, slot `aversion`: reset and operator() must be noexcept
#include <s3gaze/pipeline/pipeline.hpp>
namespace sp = s3gaze::pipeline;
struct throwing_policy {
  void reset(std::uint64_t) noexcept {}
  float operator()(const float*) { return 0.f; }
};
using cfg = sp::default_config::with<sp::slot::aversion<throwing_policy>>;
int main() { sp::pipeline<cfg> p; (void)p; }
