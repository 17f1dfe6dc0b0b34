// SPDX-License-Identifier: MIT
// An aversion policy with step() instead of operator(): the contract names the expected call.
// expect: s3gaze config, slot `aversion`: needs `float operator()(const float* x) noexcept`
#include <s3gaze/pipeline/pipeline.hpp>
namespace sp = s3gaze::pipeline;
struct stepping_policy {
  void reset(std::uint64_t) noexcept {}
  float step(const float*) noexcept { return 0.f; }
};
using cfg = sp::default_config::with<sp::slot::aversion<stepping_policy>>;
int main() { sp::pipeline<cfg> p; (void)p; }
