// SPDX-License-Identifier: MIT
// pipeline/slots.hpp: what the pipeline hands each slot and what it expects back, per agent
// and per control tick (100 Hz, one tick per 10 ms feature hop). Core: no allocation.
//
// A slot is a type named in the pipeline's config; the members each slot must have are the
// contract of pipeline/contract.hpp. For every tick j (time t = j * 0.01 s) the pipeline calls,
// in this order (stage 1 per feature frame, stage 2 when the turn trackers release tick j):
//   features[a].push() / pull()           -> the feature frame of agent a
//   turn_tracker[a].push(own, partner)    -> gaze::turn_timing of agent a
//   rhythm[a].push_ahead(frame)           (rhythm slots with a lookahead only)
//   aversion[a](x)                        -> p_avert of agent a (x: gaze/aversion_features.hpp)
//   planner.step(planner_input, out)      -> a gaze_decision per agent
//   rhythm[a].step(frame, head_offset)    -> rhythmic head offsets (animator_input::head_offset)
//   animator[a].step(animator_input, agent_pose&) -> head and eye angles, blink
// Each slot keeps its own state and randomness (an s3gaze::rng forked from the run's seed
// with a fixed stream id), so the same inputs and seed give the same bits however the audio
// is split into blocks.
#pragma once

#include <cstddef>
#include <cstdint>

#include "../core/math.hpp"
#include "../core/span.hpp"
#include "../gaze/scene.hpp"
#include "../ik/angles.hpp"
#include "inputs.hpp"

namespace s3gaze::pipeline {

/// The control rate of the pipeline: one tick per feature hop.
inline constexpr int k_sample_rate = 16000;
inline constexpr int k_hop_samples = 160;
inline constexpr double k_tick_s = 0.01;

/// What the planner decides for one agent at a tick.
struct gaze_decision {
  vec3 look_at{0.f, 0.f, 0.f};  ///< world point (metres)
  std::uint8_t state = 0;        ///< 0 focus, 1 averted
  std::int16_t target = -1;      ///< agents 0..n-1, then hotspots n..n+h-1; -1 = ambient point
  bool shift = false;            ///< a new gaze target was chosen at this tick
  int partner = -1;              ///< the agent's current conversational partner
};

/// Per-agent pose the IK/motion slots produce at a tick (radians).
struct agent_pose {
  float head[3] = {0.f, 0.f, 0.f};   ///< pitch, yaw, roll relative to the body facing
  float eye_left[2] = {0.f, 0.f};    ///< pitch, yaw local to the head
  float eye_right[2] = {0.f, 0.f};
  float blink = 0.f;
};

/// Input of the planner at a tick.
template <std::size_t MaxAgents>
struct planner_input {
  double t_s = 0.0;
  std::size_t n_agents = 0;
  float p_avert[MaxAgents] = {};
  bool speaking[MaxAgents] = {};
};

/// Input of the animator slot (IK + motion: gaze target -> head, eyes, blinks) for one agent.
struct animator_input {
  double t_s = 0.0;
  gaze_decision decision;
  ik::head_anglesf head_offset;  ///< rhythmic head (radians), added to the head
  /// The agent posed at t_s (gaze::scene::agent_at: moving agents, live pose updates); null =
  /// as given to reset(). An animator moves its rig when position or facing change.
  const gaze::agent* agent = nullptr;
};

}  // namespace s3gaze::pipeline
