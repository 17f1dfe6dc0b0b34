// SPDX-License-Identifier: MIT
// motion/eyelid.hpp: the upper eyelid follows the eye's pitch (lid-eye coupling), and blinks
// close it the rest of the way.
//
// Law (docs/calibration.md §3, "Eyelids"): the upper lid rotates with vertical gaze, down with
// gain 1.0 and up with gain 0.8 (the lid follows the eye about 1:1 over the central range,
// Becker & Fuchs 1988 "Lid-eye coordination during vertical gaze changes in man and monkey",
// J Neurophysiol 60; Evinger, Manning & Sibony 1991, Invest Ophthalmol Vis Sci 32; the upward gain is taken
// lower because the lid's rise under the brow is smaller than its fall). A lid rotated
// 50° down from its level-gaze position meets the lower lid (a 10 mm fissure on a 12 mm
// eyeball radius). So, with eye pitch p (radians, positive downward):
//   gaze closure  g = clamp(1.0 · p / 50°, 0, 1)          for p >= 0
//                 g = max(0.8 · p / 50°, -k_lid_raise_max) for p < 0 (raised; the floor is
//                     the rise at the eyes' 35° upward limit)
//   lid closure   c = g + (1 − g) · clamp(blink, 0, 1)
// c = 0 is the level-gaze lid, 1 closed, negative raised above level. A blink closes the lid
// fully (c = 1 at blink 1) whatever the gaze; during down gaze it travels only the part (1 − g)
// the lid has left, so it is partly hidden. No lag: lid saccades accompany the eye's with
// about the same timing (Becker & Fuchs 1988), so the lid uses the eye's pitch of the same
// frame. Float arithmetic, noexcept, no state: the same frame gives the same lid anywhere
// (the pipeline, the C API's s3gaze_frame_lids, the viewer).
#pragma once

namespace s3gaze {
namespace motion {

constexpr float k_lid_gain_down = 1.0f;  ///< lid rotation per degree of downward eye pitch
constexpr float k_lid_gain_up = 0.8f;    ///< lid rotation per degree of upward eye pitch
constexpr float k_lid_close_rad = 0.87266463f;  ///< 50°: lid rotation from level to closed
constexpr float k_lid_up_limit_rad = 0.61086524f;  ///< 35°: the eyes' upward motor limit
/// The most the lid rises above level (as a negative closure): 0.8 · 35° / 50° = 0.56.
constexpr float k_lid_raise_max = k_lid_gain_up * k_lid_up_limit_rad / k_lid_close_rad;

/// The lid's closure from gaze alone (no blink): −k_lid_raise_max .. 1.
constexpr float lid_gaze_closure(float pitch_rad) noexcept {
  if (!(pitch_rad == pitch_rad)) return 0.f;  // NaN: level
  if (pitch_rad >= 0.f) {
    const float g = k_lid_gain_down * pitch_rad / k_lid_close_rad;
    return g > 1.f ? 1.f : g;
  }
  const float g = k_lid_gain_up * pitch_rad / k_lid_close_rad;
  return g < -k_lid_raise_max ? -k_lid_raise_max : g;
}

/// Upper-lid closure of one eye with eye pitch `pitch_rad` and blink closure `blink`:
/// 0 the level-gaze lid, 1 closed, negative raised (down to −k_lid_raise_max).
constexpr float upper_lid_closure(float pitch_rad, float blink) noexcept {
  const float b = !(blink > 0.f) ? 0.f : blink > 1.f ? 1.f : blink;
  const float g = lid_gaze_closure(pitch_rad);
  return g + (1.f - g) * b;
}

}  // namespace motion
}  // namespace s3gaze
