// SPDX-License-Identifier: MIT
// io/export_livelink.hpp: Unreal Live Link Face CSV (docs/output-formats.md, "Live Link Face").
//
// The layout of the CSV the Live Link Face app records, which Unreal imports for MetaHumans:
// a header row, then one row per frame with Timecode, BlendShapeCount (= 61) and 61 values:
// the 52 ARKit blendshapes (in Live Link Face's order, EyeBlinkLeft .. TongueOut), then
// HeadYaw, HeadPitch, HeadRoll, LeftEyeYaw, LeftEyePitch, LeftEyeRoll, RightEyeYaw,
// RightEyePitch, RightEyeRoll in radians. So each row has 2 + 61 = 63 fields. One face per
// file (write_animation writes one file per agent). s3gaze drives the eye blendshapes
// (EyeBlink*, EyeLook*, EyeWide*: compute_eye_blendshapes) and the head/eye angles; the other blendshapes are 0.
// Angle signs are s3gaze's (yaw + toward the character's left, pitch + down, roll + top of
// the head toward the character's right); remap in Unreal's Live Link remap asset if the rig
// wants others. Timecode "HH:MM:SS:FF.mmm": FF is the frame within the second at the
// animation's rate, mmm the sub-frame fraction in thousandths.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

#include "animation.hpp"

namespace s3gaze::io {

/// The 52 ARKit blendshape names in Live Link Face CSV order.
inline constexpr const char* k_livelink_blendshapes[52] = {
    "EyeBlinkLeft", "EyeLookDownLeft", "EyeLookInLeft", "EyeLookOutLeft", "EyeLookUpLeft", "EyeSquintLeft",
    "EyeWideLeft", "EyeBlinkRight", "EyeLookDownRight", "EyeLookInRight", "EyeLookOutRight", "EyeLookUpRight",
    "EyeSquintRight", "EyeWideRight", "JawForward", "JawRight", "JawLeft", "JawOpen", "MouthClose",
    "MouthFunnel", "MouthPucker", "MouthRight", "MouthLeft", "MouthSmileLeft", "MouthSmileRight",
    "MouthFrownLeft", "MouthFrownRight", "MouthDimpleLeft", "MouthDimpleRight", "MouthStretchLeft",
    "MouthStretchRight", "MouthRollLower", "MouthRollUpper", "MouthShrugLower", "MouthShrugUpper",
    "MouthPressLeft", "MouthPressRight", "MouthLowerDownLeft", "MouthLowerDownRight", "MouthUpperUpLeft",
    "MouthUpperUpRight", "BrowDownLeft", "BrowDownRight", "BrowInnerUp", "BrowOuterUpLeft", "BrowOuterUpRight",
    "CheekPuff", "CheekSquintLeft", "CheekSquintRight", "NoseSneerLeft", "NoseSneerRight", "TongueOut"};
inline constexpr const char* k_livelink_angles[9] = {"HeadYaw",     "HeadPitch",     "HeadRoll",
                                                     "LeftEyeYaw",  "LeftEyePitch",  "LeftEyeRoll",
                                                     "RightEyeYaw", "RightEyePitch", "RightEyeRoll"};
inline constexpr int k_livelink_value_count = 61;

inline std::string livelink_timecode(double t_s, double fps) {
  const double frames_per_s = std::round(fps) > 0 ? std::round(fps) : 1.0;
  double whole = std::floor(t_s + 1e-9);
  const double sub = (t_s - whole) * frames_per_s;  // frame within the second, fractional
  double ff = std::floor(sub + 1e-6);
  double frac = sub - ff;
  if (frac < 0) frac = 0;
  long long ms = std::llround(frac * 1000.0);
  if (ms >= 1000) { ms = 999; }
  long long s = static_cast<long long>(whole);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%02lld:%02lld:%02lld:%02lld.%03lld", (s / 3600) % 24, (s / 60) % 60, s % 60,
                static_cast<long long>(ff), ms);
  return buf;
}

inline result<std::string> encode_livelink(const animation& a, std::size_t agent, const export_options& opt) {
  using namespace detail::exp;
  if (auto v = validate(a); !v) return v.err();
  if (agent >= a.agents.size()) return make_error("", "", "no agent " + std::to_string(agent));
  std::string o = "Timecode,BlendShapeCount";
  for (const char* n : k_livelink_blendshapes) o += std::string(",") + n;
  for (const char* n : k_livelink_angles) o += std::string(",") + n;
  o += '\n';
  const agent_track& t = a.agents[agent];
  for (std::size_t k = 0; k < a.frame_count; ++k) {
    const agent_frame& f = t.frames[k];
    const eye_blendshapes b = compute_eye_blendshapes(f, opt);
    float bs[52] = {};
    bs[0] = b.blink_l; bs[1] = b.look_down_l; bs[2] = b.look_in_l; bs[3] = b.look_out_l; bs[4] = b.look_up_l;
    bs[6] = b.wide_l;
    bs[7] = b.blink_r; bs[8] = b.look_down_r; bs[9] = b.look_in_r; bs[10] = b.look_out_r; bs[11] = b.look_up_r;
    bs[13] = b.wide_r;
    o += livelink_timecode(opt.timecode_start_s + frame_time(a, k), a.fps);
    o += ",61";
    for (float v : bs) {
      o += ',';
      append_fixed(o, v, 6);
    }
    const double ang[9] = {f.head[1], f.head[0], f.head[2], f.eye_left[1], f.eye_left[0], 0.0,
                           f.eye_right[1], f.eye_right[0], 0.0};
    for (double v : ang) {
      o += ',';
      append_fixed(o, v, 6);
    }
    o += '\n';
  }
  return o;
}

}  // namespace s3gaze::io
