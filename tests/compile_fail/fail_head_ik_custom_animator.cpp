// SPDX-License-Identifier: MIT
// slot::head_ik replaces the head solver of s3_animator; a custom animator has none.
// expect: slot::head_ik / slot::velocity_profile: the animator slot must be s3_animator<Settings>
#include <s3gaze/pipeline/pipeline.hpp>
namespace sp = s3gaze::pipeline;
struct still_animator {
  s3gaze::status reset(const s3gaze::gaze::agent&, std::size_t, s3gaze::span<const sp::tag_span>, std::uint64_t) noexcept {
    return s3gaze::status::ok;
  }
  void step(const sp::animator_input&, sp::agent_pose& out) noexcept { out = sp::agent_pose{}; }
};
using cfg = sp::default_config::with<sp::slot::animator<still_animator>, sp::slot::head_ik<s3gaze::ik::head_contribution<>>>;
int main() { sp::pipeline<cfg> p; (void)p; }
