// SPDX-License-Identifier: MIT
// A turn tracker whose push() takes the wrong arguments.
// expect: s3gaze config, slot `turn_tracker`: needs `static constexpr std::size_t k_lookahead_frames`
#include <s3gaze/pipeline/pipeline.hpp>
namespace sp = s3gaze::pipeline;
struct bad_tracker {
  static constexpr std::size_t k_lookahead_frames = 10;
  void reset() noexcept {}
  void set_sentences(s3gaze::span<const s3gaze::gaze::interval>) noexcept {}
  bool push(bool own, s3gaze::gaze::turn_timing& out) noexcept { (void)own; (void)out; return false; }
};
using cfg = sp::default_config::with<sp::slot::turn_tracker<bad_tracker>>;
int main() { sp::pipeline<cfg> p; (void)p; }
