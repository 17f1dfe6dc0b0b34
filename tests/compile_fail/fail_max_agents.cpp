// SPDX-License-Identifier: MIT
// More agents than any configuration holds.
// expect: s3gaze config: max_agents must be in [1, k_agent_limit = 8]
#include <s3gaze/pipeline/pipeline.hpp>
namespace sp = s3gaze::pipeline;
using cfg = sp::default_config::with<sp::slot::max_agents<9>>;
int main() { sp::pipeline<cfg> p; (void)p; }
