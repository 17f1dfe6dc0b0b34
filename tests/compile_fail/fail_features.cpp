// SPDX-License-Identifier: MIT
// A features slot without pull().
// expect: s3gaze config, slot `features`: needs `void reset() noexcept`, `void push(const float* x, std::size_t n) noexcept` and `bool pull(frame_type& f) noexcept`
#include <s3gaze/pipeline/pipeline.hpp>
namespace sp = s3gaze::pipeline;
struct no_pull {
  using frame_type = s3gaze::audio::feature_frame;
  static constexpr int k_lookahead_samples = 400;
  void reset() noexcept {}
  void push(const float*, std::size_t) noexcept {}
};
using cfg = sp::default_config::with<sp::slot::features<no_pull>>;
int main() { sp::pipeline<cfg> p; (void)p; }
