// SPDX-License-Identifier: MIT
// io/export_bvh.hpp: Biovision Hierarchy (docs/output-formats.md, "BVH").
//
// One ROOT "scene" (3 position channels, always 0) and under it, per agent, the chain
// <agent>_root -> <agent>_neck -> <agent>_head -> <agent>_eye_L, <agent>_eye_R. Every joint
// has 3 rotation channels in the order "Yrotation Xrotation Zrotation", i.e. R = Ry Rx Rz:
// Yrotation = yaw, Xrotation = pitch, Zrotation = roll, in degrees. <agent>_root holds the
// agent's facing (constant), the neck is identity, the head carries the head rotation and
// the eyes the eye rotations (roll 0). Offsets in metres; Y up; characters face +Z.
// Channels per frame: 3 + 15 * agents.
#pragma once

#include <string>

#include "animation.hpp"

namespace s3gaze::io {

namespace detail::exp {

/// The BVH text of `a` (see the declaration in animation.hpp).
template <class Flush>
bool emit_bvh(const animation& a, std::string& o, Flush&& flush, bool reserve) {
  o += "HIERARCHY\nROOT scene\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n";
  auto offset = [&](const std::string& ind, double x, double y, double z) {
    o += ind + "OFFSET " + fixed(x, 6) + " " + fixed(y, 6) + " " + fixed(z, 6) + "\n";
  };
  const char* rot = "CHANNELS 3 Yrotation Xrotation Zrotation\n";
  for (const agent_track& t : a.agents) {
    const std::string n = sanitize(t.name);
    o += "  JOINT " + n + "_root\n  {\n";
    offset("    ", t.position[0], static_cast<double>(t.position[1]) - k_root_to_neck - k_neck_length, t.position[2]);
    o += std::string("    ") + rot;
    o += "    JOINT " + n + "_neck\n    {\n";
    offset("      ", 0, k_root_to_neck, 0);
    o += std::string("      ") + rot;
    o += "      JOINT " + n + "_head\n      {\n";
    offset("        ", 0, k_neck_length, 0);
    o += std::string("        ") + rot;
    for (int e = 0; e < 2; ++e) {
      const auto& off = e == 0 ? t.eye_left_offset : t.eye_right_offset;
      o += "        JOINT " + n + (e == 0 ? "_eye_L" : "_eye_R") + "\n        {\n";
      offset("          ", off[0], off[1], off[2]);
      o += std::string("          ") + rot;
      o += "          End Site\n          {\n            OFFSET 0 0 0.02\n          }\n        }\n";
    }
    o += "      }\n    }\n  }\n";
  }
  o += "}\nMOTION\nFrames: " + std::to_string(a.frame_count) + "\nFrame Time: " + fixed(1.0 / a.fps, 7) + "\n";
  if (reserve) o.reserve(o.size() + a.frame_count * (6 + a.agents.size() * 15 * 8));
  for (std::size_t k = 0; k < a.frame_count; ++k) {
    o += "0 0 0";
    for (const agent_track& t : a.agents) {
      const agent_frame& f = t.frames[k];
      auto ch = [&](double yaw, double pitch, double roll) {
        o += ' ';
        append_fixed(o, yaw * k_deg, 4);
        o += ' ';
        append_fixed(o, pitch * k_deg, 4);
        o += ' ';
        append_fixed(o, roll * k_deg, 4);
      };
      ch(t.facing_yaw, 0, 0);
      ch(0, 0, 0);
      ch(f.head[1], f.head[0], f.head[2]);
      ch(f.eye_left[1], f.eye_left[0], 0);
      ch(f.eye_right[1], f.eye_right[0], 0);
    }
    o += '\n';
    if (o.size() >= k_flush_bytes && !flush(o)) return false;
  }
  return flush(o);
}

}  // namespace detail::exp

inline result<std::string> encode_bvh(const animation& a, const export_options&) {
  if (auto v = validate(a); !v) return v.err();
  std::string o;
  detail::exp::emit_bvh(a, o, [](std::string&) { return true; }, true);
  return o;
}

}  // namespace s3gaze::io
