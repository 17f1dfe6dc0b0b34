// SPDX-License-Identifier: MIT
// The same slot twice is refused (which one would win is not obvious to a reader).
// expect: a slot is given twice
#include <s3gaze/pipeline/pipeline.hpp>
namespace sp = s3gaze::pipeline;
using cfg = sp::default_config::with<sp::slot::max_agents<2>, sp::slot::max_agents<3>>;
int main() { sp::pipeline<cfg> p; (void)p; }
