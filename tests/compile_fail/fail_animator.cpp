// SPDX-License-Identifier: MIT
// An animator without the agent index in reset().
// expect: s3gaze config, slot `animator`: needs `status reset(const gaze::agent& agent, std::size_t index, span<const tag_span> tags, std::uint64_t seed) noexcept`
#include <s3gaze/pipeline/pipeline.hpp>
namespace sp = s3gaze::pipeline;
struct bad_animator {
  s3gaze::status reset(const s3gaze::gaze::agent&, std::uint64_t) noexcept { return s3gaze::status::ok; }
  void step(const sp::animator_input&, sp::agent_pose&) noexcept {}
};
using cfg = sp::default_config::with<sp::slot::animator<bad_animator>>;
int main() { sp::pipeline<cfg> p; (void)p; }
