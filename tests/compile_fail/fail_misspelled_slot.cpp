// SPDX-License-Identifier: MIT
// A misspelled slot name does not name anything: no silent default.
// expect-gcc: 'aversoin' is not a member of 's3gaze::pipeline::slot'
// expect-clang: no template named 'aversoin' in namespace 's3gaze::pipeline::slot'
#include <s3gaze/pipeline/pipeline.hpp>
namespace sp = s3gaze::pipeline;
struct never_avert {
  void reset(std::uint64_t) noexcept {}
  float operator()(const float*) noexcept { return 0.f; }
};
using cfg = sp::default_config::with<sp::slot::aversoin<never_avert>>;
int main() { sp::pipeline<cfg> p; (void)p; }
