// SPDX-License-Identifier: MIT
// pipeline/animation.hpp: one frame of animation for one agent, the unit the pipeline emits.
//
// A plain aggregate: no allocation, no exceptions, trivially copyable, so the streaming
// pipeline can fill fixed arrays of it from its noexcept hot path. Angles are radians here
// (degrees appear only at the I/O boundary, see io/animation.hpp and docs/output-formats.md).
//
// Conventions (docs/conventions.md): right-handed, Y up, the character faces its local +Z;
// yaw positive toward the character's left (rotation about +Y), pitch positive downward
// (rotation about +X: positive pitch tilts +Z toward -Y), roll positive tilting the top of the
// head toward the character's right (rotation about +Z). Head rotation relative to the body's
// rest facing is R = Ry(yaw) * Rx(pitch) * Rz(roll). Eye angles are local to the head:
// R_eye_in_head = Ry(eye_yaw) * Rx(eye_pitch).
#pragma once

#include <cstdint>
#include <type_traits>

#include "../motion/eyelid.hpp"

namespace s3gaze::pipeline {

/// Gaze state of an agent.
enum class gaze_state : std::uint8_t { focus = 0, averted = 1 };

/// One frame for one agent.
struct agent_frame {
  float head[3];          ///< pitch, yaw, roll (radians), relative to the agent's facing
  float eye_left[2];      ///< pitch, yaw (radians), local to the head
  float eye_right[2];     ///< pitch, yaw (radians), local to the head
  float look_at[3];       ///< world point looked at (metres)
  std::uint8_t state;     ///< 0 focus on the partner, 1 averted (gaze_state)
  float p_avert;          ///< probability of aversion from the net, 0..1
  float blink;            ///< eyelid closure, 0 open .. 1 closed
  std::int16_t target;    ///< index into the animation's target names, -1 none
  float speech;           ///< this agent speaking: 0 or 1 (may be fractional when smoothed)
  float lid[2];           ///< upper-lid closure of the left, right eye: 0 the level-gaze lid, 1 closed,
                          ///< negative raised; follows the eye's pitch and includes the blink
                          ///< (motion/eyelid.hpp, set_lids)
};

static_assert(std::is_trivially_copyable<agent_frame>::value, "agent_frame must stay POD");
static_assert(std::is_standard_layout<agent_frame>::value, "agent_frame must stay POD");

/// A frame with everything at rest: looking straight ahead, eyes open, no target.
constexpr agent_frame neutral_frame() noexcept {
  return agent_frame{{0.f, 0.f, 0.f}, {0.f, 0.f}, {0.f, 0.f}, {0.f, 0.f, 0.f}, 0, 0.f, 0.f, -1, 0.f, {0.f, 0.f}};
}

/// Sets the frame's lids from its eyes' pitch and its blink (the law of motion/eyelid.hpp).
constexpr void set_lids(agent_frame& f) noexcept {
  f.lid[0] = motion::upper_lid_closure(f.eye_left[0], f.blink);
  f.lid[1] = motion::upper_lid_closure(f.eye_right[0], f.blink);
}

}  // namespace s3gaze::pipeline
