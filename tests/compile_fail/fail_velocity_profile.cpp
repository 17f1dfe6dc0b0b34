// SPDX-License-Identifier: MIT
// A velocity profile without its peak factor (head durations and the main sequence use it).
// expect: velocity_profile: needs `static double position(double tau) noexcept` (s(0) = 0, s(1) = 1)
#include <s3gaze/pipeline/pipeline.hpp>
namespace sp = s3gaze::pipeline;
struct linear_ramp {
  static double position(double tau) noexcept { return tau < 0.0 ? 0.0 : (tau > 1.0 ? 1.0 : tau); }
  static double velocity(double t0, double tf, double t) noexcept { return t > t0 && t < tf ? 1.0 / (tf - t0) : 0.0; }
};
using cfg = sp::default_config::with<sp::slot::velocity_profile<linear_ramp>>;
int main() { sp::pipeline<cfg> p; (void)p; }
