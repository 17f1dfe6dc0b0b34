// SPDX-License-Identifier: MIT
// A planner whose step() takes one agent's p_avert instead of the planner_input.
// expect: s3gaze config, slot `planner`: needs `template <class Scene> using planner = P<Scene>`
#include <s3gaze/pipeline/pipeline.hpp>
namespace sp = s3gaze::pipeline;
template <class Scene>
struct bad_planner {
  static constexpr int k_lookahead_ticks = 0;
  s3gaze::status reset(const Scene&, s3gaze::span<const sp::tag_span>, std::uint64_t) noexcept { return s3gaze::status::ok; }
  void step(float p_avert, sp::gaze_decision* out) noexcept { (void)p_avert; (void)out; }
};
using cfg = sp::default_config::with<sp::slot::planner<bad_planner>>;
int main() { sp::pipeline<cfg> p; (void)p; }
