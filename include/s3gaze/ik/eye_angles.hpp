// SPDX-License-Identifier: MIT
// ik/eye_angles.hpp: each eye's pitch and yaw toward a world look-at point, with vergence.
//
// g_eye = (B·H)⁻¹·(g − p) − e: the look-at point g is brought into the head frame (body
// rotation B, head rotation H, head pivot p in world) and the eye's offset e from the pivot
// is subtracted; the eye angles are the spherical angles of that vector (docs/conventions.md).
// Both eyes aim at the same point, so they converge (vergence) for near targets. Angles are
// then clamped to the motor range; the caller (the head-contribution solver) is responsible
// for moving the head so that clamping is not needed once the head has arrived.
//
// Not guaranteed: a target inside or behind an eye's centre gives the clamped extreme of the
// branch nearest the previous angle (no NaN, no sign flip), not a meaningful direction.
#pragma once

#include "../core/math.hpp"
#include "angles.hpp"
#include "limits.hpp"

namespace s3gaze {
namespace ik {

/// Where the eyes sit in the head frame (metres, relative to the head pivot).
/// Left is +X (docs/conventions.md); the left eye is at center + (interocular/2, 0, 0).
struct eye_rig {
  /// Pivot (top of the neck) to the mid-eye point; the scene's default rig_offsets::pivot_from_eyes
  /// is the negative of this default.
  vec3d center_offset = vec3d(0.0, 0.09, 0.08);
  double interocular_m = 0.063;

  vec3d left_offset() const noexcept { return center_offset + vec3d(0.5 * interocular_m, 0.0, 0.0); }
  vec3d right_offset() const noexcept { return center_offset - vec3d(0.5 * interocular_m, 0.0, 0.0); }
};

struct eye_pair {
  yaw_pitch left;
  yaw_pitch right;
  bool clamped = false;  ///< true when either eye hit its motor range
};

/// Unclamped angles of one eye (offset `eye_offset` in the head frame) toward `target_world`.
/// `world_from_head` = B·H; `yaw_hint` picks the yaw branch for targets behind the eye.
inline yaw_pitch eye_angles_raw(const mat3d& world_from_head, const vec3d& pivot_world,
                                const vec3d& eye_offset, const vec3d& target_world,
                                double yaw_hint = 0.0) noexcept {
  const vec3d local = world_from_head.transpose() * (target_world - pivot_world) - eye_offset;
  return angles_near(local, yaw_hint);
}

/// Both eyes toward `target_world`, clamped to `lim`. `hint` is the previous result (for the
/// yaw branch of targets behind the head); pass a default eye_pair when there is none.
/// soft_margin > 0 uses eye_limits::soft_clamped (C¹ saturation within that margin of the
/// limits) instead of a hard clamp.
inline eye_pair eye_angles(const mat3d& world_from_head, const vec3d& pivot_world,
                           const eye_rig& rig, const vec3d& target_world, const eye_limits& lim,
                           const eye_pair& hint = eye_pair{}, double soft_margin = 0.0) noexcept {
  eye_pair out;
  const yaw_pitch l = eye_angles_raw(world_from_head, pivot_world, rig.left_offset(), target_world,
                                     hint.left.yaw);
  const yaw_pitch r = eye_angles_raw(world_from_head, pivot_world, rig.right_offset(), target_world,
                                     hint.right.yaw);
  out.left = lim.soft_clamped(l, soft_margin);
  out.right = lim.soft_clamped(r, soft_margin);
  if (soft_margin > 0.0) {
    const eye_limits inner{lim.yaw_max - soft_margin, lim.pitch_up - soft_margin, lim.pitch_down - soft_margin};
    out.clamped = !inner.contains(l) || !inner.contains(r);
  } else {
    out.clamped = !lim.contains(l) || !lim.contains(r);
  }
  return out;
}

/// World direction of an eye's line of sight.
inline vec3d eye_direction_world(const mat3d& world_from_head, const yaw_pitch& eye) noexcept {
  return world_from_head * direction(eye);
}

}  // namespace ik
}  // namespace s3gaze
