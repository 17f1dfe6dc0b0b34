// SPDX-License-Identifier: MIT
// with<> takes slot::NAME<...> entries only.
// expect: every entry must be a slot::NAME<...>
#include <s3gaze/pipeline/pipeline.hpp>
namespace sp = s3gaze::pipeline;
struct never_avert {
  void reset(std::uint64_t) noexcept {}
  float operator()(const float*) noexcept { return 0.f; }
};
using cfg = sp::default_config::with<never_avert>;
int main() { sp::pipeline<cfg> p; (void)p; }
