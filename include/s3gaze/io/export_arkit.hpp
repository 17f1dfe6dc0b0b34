// SPDX-License-Identifier: MIT
// io/export_arkit.hpp: ARKit eye blendshape weights as CSV (docs/output-formats.md, "ARKit").
//
// One row per frame and agent: frame,time_s,agent, then eyeBlinkLeft, eyeLookDownLeft,
// eyeLookInLeft, eyeLookOutLeft, eyeLookUpLeft, eyeBlinkRight, eyeLookDownRight,
// eyeLookInRight, eyeLookOutRight, eyeLookUpRight, eyeWideLeft, eyeWideRight, each in [0, 1].
// weight = clamp(angle / range, 0, 1) with ranges export_options::eye_yaw_range_deg (in/out,
// default 30 deg), eye_up_range_deg (25) and eye_down_range_deg (25); eyeBlink* and eyeWide*
// from the upper lids, which follow the eyes' pitch and include the blink; see
// compute_eye_blendshapes.
#pragma once

#include <string>

#include "animation.hpp"

namespace s3gaze::io {

inline constexpr const char* k_arkit_header =
    "frame,time_s,agent,eyeBlinkLeft,eyeLookDownLeft,eyeLookInLeft,eyeLookOutLeft,eyeLookUpLeft,"
    "eyeBlinkRight,eyeLookDownRight,eyeLookInRight,eyeLookOutRight,eyeLookUpRight,eyeWideLeft,eyeWideRight";

inline result<std::string> encode_arkit(const animation& a, const export_options& opt) {
  using namespace detail::exp;
  if (auto v = validate(a); !v) return v.err();
  std::string o = k_arkit_header;
  o += '\n';
  for (std::size_t k = 0; k < a.frame_count; ++k) {
    for (const agent_track& t : a.agents) {
      const eye_blendshapes b = compute_eye_blendshapes(t.frames[k], opt);
      append_int(o, static_cast<long long>(k));
      o += ',';
      append_fixed(o, frame_time(a, k), 6);
      o += ',' + csv_field(t.name);
      const float v[12] = {b.blink_l, b.look_down_l, b.look_in_l, b.look_out_l, b.look_up_l,  b.blink_r,
                           b.look_down_r, b.look_in_r, b.look_out_r, b.look_up_r, b.wide_l, b.wide_r};
      for (float x : v) {
        o += ',';
        append_fixed(o, x, 6);
      }
      o += '\n';
    }
  }
  return o;
}

}  // namespace s3gaze::io
