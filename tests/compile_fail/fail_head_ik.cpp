// SPDX-License-Identifier: MIT
// A head solver without the eye reach the controller plans with.
// expect: head_ik: needs `ik::yaw_pitch solve(const ik::head_query& q) const noexcept` and members `ik::eye_limits eye_reach` and `ik::head_limits limits`
#include <s3gaze/pipeline/pipeline.hpp>
namespace sp = s3gaze::pipeline;
struct no_reach {
  s3gaze::ik::head_limits limits{};
  s3gaze::ik::yaw_pitch solve(const s3gaze::ik::head_query& q) const noexcept { return q.gaze; }
};
using cfg = sp::default_config::with<sp::slot::head_ik<no_reach>>;
int main() { sp::pipeline<cfg> p; (void)p; }
