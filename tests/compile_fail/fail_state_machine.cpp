// SPDX-License-Identifier: MIT
// A state machine without force() (overrides, mutual gaze and partner changes need it).
// expect: state_machine: needs `void reset() noexcept`, `bool step(float p) noexcept` (true = averted), `void force(bool averted, float p) noexcept` and `bool averted() const noexcept`
#include <s3gaze/pipeline/pipeline.hpp>
namespace sp = s3gaze::pipeline;
struct no_force {
  void reset() noexcept {}
  bool step(float p) noexcept { return p > 0.5f; }
  bool averted() const noexcept { return false; }
};
using cfg = sp::default_config::with<sp::slot::state_machine<no_force>>;
int main() { sp::pipeline<cfg> p; (void)p; }
