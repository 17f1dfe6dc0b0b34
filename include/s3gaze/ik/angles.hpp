// SPDX-License-Identifier: MIT
// ik/angles.hpp: the rotation and angle conventions of docs/conventions.md, in double precision.
//
// Yaw is a right-hand rotation about +Y (positive toward the character's left, +X), pitch a
// right-hand rotation about +X (positive downward), roll a right-hand rotation about +Z
// (positive tilts the top of the head toward the character's right, -X). Head rotation is
// R = Ry(yaw)·Rx(pitch)·Rz(roll); eye rotation R = Ry(yaw)·Rx(pitch). The spherical angles of a
// direction d = (x, y, z) are yaw = atan2(x, z), pitch = atan2(-y, hypot(x, z)), so
// direction(yaw, pitch) = (sin yaw·cos pitch, -sin pitch, cos yaw·cos pitch).
//
// Not guaranteed: bit-identical trigonometry across libm implementations (std::sin, std::cos,
// std::atan2 are used here; glibc's are correctly rounded in practice on x86-64 and aarch64).
#pragma once

#include <cmath>
#include <cstdint>

#include "../core/math.hpp"

namespace s3gaze {
namespace ik {

using mat3d = Eigen::Matrix3d;

/// A direction as two angles (radians): yaw (left +) and pitch (down +).
struct yaw_pitch {
  double yaw = 0.0;
  double pitch = 0.0;
};

/// Head angles (radians), body-local, R = Ry(yaw)·Rx(pitch)·Rz(roll): a head pose or a head
/// rotation offset. The one type of head angles, in two precisions: head_angles (double) where
/// the IK and the gaze controller compute, head_anglesf (float) where an offset travels between
/// slots (the rhythm slot's output, animator_input::head_offset) and from the speech cues.
template <class T>
struct basic_head_angles {
  T pitch = T(0);
  T yaw = T(0);
  T roll = T(0);

  /// Adds o axis by axis, in T.
  constexpr basic_head_angles& operator+=(const basic_head_angles& o) noexcept {
    pitch += o.pitch;
    yaw += o.yaw;
    roll += o.roll;
    return *this;
  }
};
using head_angles = basic_head_angles<double>;
using head_anglesf = basic_head_angles<float>;

/// h in another precision, axis by axis (static_cast<U>).
template <class U, class T>
constexpr basic_head_angles<U> head_angles_cast(const basic_head_angles<T>& h) noexcept {
  return basic_head_angles<U>{static_cast<U>(h.pitch), static_cast<U>(h.yaw), static_cast<U>(h.roll)};
}

/// What a gaze shift is for. Drives the most-probable head contribution (ik::default_head_policy):
/// cognitive aversions carry more head than intimacy aversions (docs/calibration.md §2).
enum class gaze_kind : std::uint8_t {
  focus = 0,            ///< look at the current partner's face
  look_at = 1,          ///< look at a scene object or person (not an aversion)
  avert = 2,            ///< gaze aversion, reason unknown
  avert_cognitive = 3,  ///< aversion while planning speech (mostly up)
  avert_intimacy = 4,   ///< regulating aversion (mostly sideways, little head)
};

inline double wrap_pi(double a) noexcept {
  // into (-pi, pi]
  a = std::fmod(a + k_pi, k_two_pi);
  if (a <= 0.0) a += k_two_pi;
  return a - k_pi;
}

inline mat3d rot_x(double a) noexcept {
  const double c = std::cos(a), s = std::sin(a);
  mat3d m;
  m << 1, 0, 0, 0, c, -s, 0, s, c;
  return m;
}
inline mat3d rot_y(double a) noexcept {
  const double c = std::cos(a), s = std::sin(a);
  mat3d m;
  m << c, 0, s, 0, 1, 0, -s, 0, c;
  return m;
}
inline mat3d rot_z(double a) noexcept {
  const double c = std::cos(a), s = std::sin(a);
  mat3d m;
  m << c, -s, 0, s, c, 0, 0, 0, 1;
  return m;
}

/// R = Ry(yaw)·Rx(pitch)·Rz(roll).
inline mat3d head_rotation(const head_angles& h) noexcept {
  return rot_y(h.yaw) * rot_x(h.pitch) * rot_z(h.roll);
}
/// R = Ry(yaw)·Rx(pitch).
inline mat3d eye_rotation(const yaw_pitch& e) noexcept { return rot_y(e.yaw) * rot_x(e.pitch); }

/// Unit direction with the given spherical angles.
inline vec3d direction(double yaw, double pitch) noexcept {
  const double cp = std::cos(pitch);
  return vec3d(std::sin(yaw) * cp, -std::sin(pitch), std::cos(yaw) * cp);
}
inline vec3d direction(const yaw_pitch& a) noexcept { return direction(a.yaw, a.pitch); }

/// Spherical angles of d (need not be normalised). d = 0 gives (0, 0).
inline yaw_pitch angles_of(const vec3d& d) noexcept {
  const double h = std::sqrt(d.x() * d.x() + d.z() * d.z());
  yaw_pitch a;
  a.yaw = (h > 0.0) ? std::atan2(d.x(), d.z()) : 0.0;
  a.pitch = (h > 0.0 || d.y() != 0.0) ? std::atan2(-d.y(), h) : 0.0;
  return a;
}

/// Spherical angles of d with yaw unwrapped to the branch nearest `yaw_hint` (so a direction
/// behind the character continues the turn already under way instead of flipping sign).
inline yaw_pitch angles_near(const vec3d& d, double yaw_hint) noexcept {
  yaw_pitch a = angles_of(d);
  a.yaw = yaw_hint + wrap_pi(a.yaw - yaw_hint);
  return a;
}

/// Euler angles (R = Ry·Rx·Rz) of a rotation matrix; pitch in [-pi/2, pi/2].
inline head_angles head_angles_of(const mat3d& r) noexcept {
  head_angles h;
  // R·(0,0,1) = (sy·cp, -sp, cy·cp); R·(1,0,0) gives roll via row 1: r(1,0) = cp·sr, r(1,1) = cp·cr.
  const double sp = clamp(-r(1, 2), -1.0, 1.0);
  h.pitch = std::asin(sp);
  h.yaw = std::atan2(r(0, 2), r(2, 2));
  h.roll = std::atan2(r(1, 0), r(1, 1));
  return h;
}

/// Angle (radians) between two directions (need not be normalised); 0 if either is zero.
inline double angle_between(const vec3d& a, const vec3d& b) noexcept {
  const double c = a.cross(b).norm();
  const double d = a.dot(b);
  return (c == 0.0 && d == 0.0) ? 0.0 : std::atan2(c, d);
}

}  // namespace ik
}  // namespace s3gaze
