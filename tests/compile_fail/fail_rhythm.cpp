// SPDX-License-Identifier: MIT
// A rhythm slot returning offsets instead of adding them to head_offset.
// expect: s3gaze config, slot `rhythm`: needs `void step(const frame_type& f, ik::head_anglesf& head_offset) noexcept`
#include <s3gaze/pipeline/pipeline.hpp>
namespace sp = s3gaze::pipeline;
struct bad_rhythm {
  void reset() noexcept {}
  float step(const s3gaze::audio::feature_frame&) noexcept { return 0.f; }
};
using cfg = sp::default_config::with<sp::slot::rhythm<bad_rhythm>>;
int main() { sp::pipeline<cfg> p; (void)p; }
