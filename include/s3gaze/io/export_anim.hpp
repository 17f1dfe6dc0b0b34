// SPDX-License-Identifier: MIT
// io/export_anim.hpp: Maya animImportExport ".anim" curves (docs/output-formats.md, "Maya .anim").
//
// For each agent, curves rotate.rotateX/Y/Z on the joints <agent>_head, <agent>_eye_L and
// <agent>_eye_R (the names glTF and BVH use). Angles in degrees for Maya's default joint
// rotate order "xyz" (R = Rz Ry Rx): each frame's s3gaze rotation (head Ry Rx Rz, eye Ry Rx)
// is converted exactly, so the joints need no change of rotate order. Key k (time k / fps)
// is at Maya frame k + 1 in the timeUnit of the animation's fps (15 game, 24 film, 25 pal,
// 30 ntsc, 48 show, 50 palf, 60 ntscf, other whole rates "<n>fps"); for a fractional fps the
// keys are placed at fractional ntsc frames (t * 30 + 1). Linear tangents.
// Load in Maya with File > Import (animImportExport plug-in), "Match by node name".
#pragma once

#include <cmath>
#include <string>

#include "animation.hpp"

namespace s3gaze::io {
namespace detail::exp {
inline std::pair<std::string, double> maya_time_unit(double fps) {
  struct u { double fps; const char* name; };
  static const u units[] = {{15, "game"}, {24, "film"}, {25, "pal"}, {30, "ntsc"}, {48, "show"}, {50, "palf"}, {60, "ntscf"}};
  for (const u& x : units)
    if (std::fabs(fps - x.fps) < 1e-9) return {x.name, fps};
  if (std::fabs(fps - std::round(fps)) < 1e-9) return {std::to_string(static_cast<long long>(std::round(fps))) + "fps", fps};
  return {"ntsc", 30.0};
}
}  // namespace detail::exp

inline result<std::string> encode_anim(const animation& a, const export_options&) {
  using namespace detail::exp;
  if (auto v = validate(a); !v) return v.err();
  const auto [unit, unit_fps] = maya_time_unit(a.fps);
  std::string o = "animVersion 1.1;\nmayaVersion 2024;\ntimeUnit " + unit +
                  ";\nlinearUnit cm;\nangularUnit deg;\nstartTime 1;\nendTime ";
  append_fixed(o, a.frame_count ? frame_time(a, a.frame_count - 1) * unit_fps + 1 : 1, 4);
  o += ";\n";
  int row = 0;
  std::vector<double> curve[3];
  for (const agent_track& t : a.agents) {
    const std::string n = sanitize(t.name);
    for (int j = 0; j < 3; ++j) {
      const std::string node = n + (j == 0 ? "_head" : j == 1 ? "_eye_L" : "_eye_R");
      for (auto& c : curve) c.assign(a.frame_count, 0.0);
      for (std::size_t k = 0; k < a.frame_count; ++k) {
        const agent_frame& f = t.frames[k];
        const quatd q = j == 0 ? head_quat(f.head[0], f.head[1], f.head[2])
                               : j == 1 ? eye_quat(f.eye_left[0], f.eye_left[1]) : eye_quat(f.eye_right[0], f.eye_right[1]);
        double e[3];
        euler_xyz(q, e);
        for (int c = 0; c < 3; ++c) {
          double d = e[c] * k_deg;
          if (k > 0) {  // keep curves continuous across +-180
            const double prev = curve[c][k - 1];
            while (d - prev > 180) d -= 360;
            while (d - prev < -180) d += 360;
          }
          curve[c][k] = d;
        }
      }
      for (int c = 0; c < 3; ++c) {
        const char axis = static_cast<char>('X' + c);
        o += std::string("anim rotate.rotate") + axis + " rotate" + axis + " " + node + " " + std::to_string(row) +
             " 0 " + std::to_string(c) + ";\n";
        o += "animData {\n  input time;\n  output angular;\n  weighted 0;\n  preInfinity constant;\n"
             "  postInfinity constant;\n  keys {\n";
        for (std::size_t k = 0; k < a.frame_count; ++k) {
          o += "    ";
          append_fixed(o, frame_time(a, k) * unit_fps + 1, 4);
          o += ' ';
          append_fixed(o, curve[c][k], 4);
          o += " linear linear 1 1 0;\n";
        }
        o += "  }\n}\n";
      }
      ++row;
    }
  }
  return o;
}

}  // namespace s3gaze::io
