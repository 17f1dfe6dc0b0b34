// SPDX-License-Identifier: MIT
// motion/types.hpp: the inputs and outputs of the gaze and motion controller.
//
// Input per agent: a time-ordered stream of gaze commands (from the planner), the agent's rig,
// optional gesture spans (from script tags) and optional per-frame rhythmic head deltas.
// Output per agent and frame: motion::frame_pose. Units: seconds, metres, radians
// (docs/conventions.md).
#pragma once

#include <cstdint>

#include "../core/math.hpp"
#include "../ik/angles.hpp"
#include "../ik/eye_angles.hpp"

namespace s3gaze {
namespace motion {

using ik::gaze_kind;

/// One gaze target of the planner: "from time t_s, look at point_world".
/// The pipeline fills it from the planner's gaze::gaze_target.
struct gaze_command {
  double t_s = 0.0;         ///< when the shift starts (seconds from the start)
  vec3d point_world{0.0, 0.0, 1.0};  ///< look-at point, world metres
  gaze_kind kind = gaze_kind::focus;
  double dwell_s = -1.0;    ///< expected hold duration; < 0 = unknown (treated as a held gaze)
};

/// Emblematic gestures from script tags (<nod>, <shake>, <tilt>, <eye-roll>, <look-up>).
enum class gesture_kind : std::uint8_t { nod = 0, shake = 1, tilt = 2, eye_roll = 3, look_up = 4 };

/// A tagged gesture. Its curve starts at t0_s and lasts duration_s if > 0, else t1_s − t0_s if
/// > 0, else the kind's default. amplitude_deg <= 0 means the kind's default. cycles <= 0 means
/// the kind's default (nod 2, shake 2, others 1). See motion/gesture.hpp for the curves.
struct gesture_span {
  double t0_s = 0.0;
  double t1_s = 0.0;
  gesture_kind kind = gesture_kind::nod;
  float amplitude_deg = 0.0f;
  float duration_s = 0.0f;
  int cycles = 0;
};

/// The agent's rig: where the head pivot is in the world, how the body is turned, where the
/// eyes sit on the head.
struct agent_rig {
  ik::mat3d world_from_body = ik::mat3d::Identity();  ///< body (neck base) rotation in the world
  vec3d head_pivot_world{0.0, 1.5, 0.0};              ///< head rotation centre, world metres
  ik::eye_rig eyes{};                                 ///< eye offsets from the pivot (head frame)

  /// Rig from the scene's convention: `eye_mid_world` is the point between the eyes with the
  /// head neutral, `facing` the neutral forward direction (its horizontal part sets the body
  /// yaw).
  static agent_rig from_eyes(const vec3d& eye_mid_world, const vec3d& facing,
                             const ik::eye_rig& eyes = ik::eye_rig{}) noexcept {
    agent_rig r;
    const vec3d f(facing.x(), 0.0, facing.z());
    const double yaw = (f.squaredNorm() > 0.0) ? std::atan2(f.x(), f.z()) : 0.0;
    r.world_from_body = ik::rot_y(yaw);
    r.eyes = eyes;
    r.head_pivot_world = eye_mid_world - r.world_from_body * eyes.center_offset;
    return r;
  }
};

/// Per-frame output of one agent.
struct frame_pose {
  double t_s = 0.0;
  ik::head_angles head;  ///< body-local, R = Ry(yaw)·Rx(pitch)·Rz(roll), radians
  ik::yaw_pitch eye_left;   ///< head-local, R = Ry(yaw)·Rx(pitch), radians
  ik::yaw_pitch eye_right;
  /// The point both eyes aim at (world metres). While the head is still turning toward a far
  /// target, or for a target outside head + eye range, the eyes are held at their limits and
  /// do not reach it.
  vec3d look_at_world{0.0, 0.0, 0.0};
  float blink = 0.0f;                  ///< eyelid closure, 0 open .. 1 closed
  ik::gaze_kind kind = ik::gaze_kind::focus;  ///< kind of the gaze command in force
};

}  // namespace motion
}  // namespace s3gaze
