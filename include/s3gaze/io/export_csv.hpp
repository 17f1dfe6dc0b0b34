// io/export_csv.hpp: one row per frame and agent (docs/output-formats.md, "CSV").
//
// Columns: frame,time_s,agent,head_pitch_deg,head_yaw_deg,head_roll_deg,eye_left_pitch_deg,
// eye_left_yaw_deg,eye_right_pitch_deg,eye_right_yaw_deg,look_at_x,look_at_y,look_at_z,state,
// p_avert,blink,target,target_name,speech. Rows are ordered by frame, then by agent.
#pragma once

#include <string>

#include "animation.hpp"

namespace s3gaze::io {

inline constexpr const char* k_csv_header =
    "frame,time_s,agent,head_pitch_deg,head_yaw_deg,head_roll_deg,eye_left_pitch_deg,eye_left_yaw_deg,"
    "eye_right_pitch_deg,eye_right_yaw_deg,look_at_x,look_at_y,look_at_z,state,p_avert,blink,target,"
    "target_name,speech";

inline result<std::string> encode_csv(const animation& a, const export_options&) {
  using namespace detail::exp;
  if (auto v = validate(a); !v) return v.err();
  std::string o = k_csv_header;
  o += '\n';
  o.reserve(o.size() + a.frame_count * a.agents.size() * 120);
  std::vector<std::string> names, targets;
  for (const auto& t : a.agents) names.push_back(csv_field(t.name));
  for (const auto& n : a.target_names) targets.push_back(csv_field(n));
  for (std::size_t k = 0; k < a.frame_count; ++k) {
    for (std::size_t ai = 0; ai < a.agents.size(); ++ai) {
      const agent_frame& f = a.agents[ai].frames[k];
      append_int(o, static_cast<long long>(k));
      o += ',';
      append_fixed(o, frame_time(a, k), 6);
      o += ',';
      o += names[ai];
      auto num = [&](double v, int d) {
        o += ',';
        append_fixed(o, v, d);
      };
      for (int i = 0; i < 3; ++i) num(f.head[i] * k_deg, 4);
      for (int i = 0; i < 2; ++i) num(f.eye_left[i] * k_deg, 4);
      for (int i = 0; i < 2; ++i) num(f.eye_right[i] * k_deg, 4);
      for (int i = 0; i < 3; ++i) num(f.look_at[i], 4);
      o += ',';
      o += static_cast<char>('0' + (f.state ? 1 : 0));
      num(f.p_avert, 4);
      num(f.blink, 4);
      o += ',';
      append_int(o, f.target);
      o += ',';
      if (f.target >= 0) o += targets[static_cast<std::size_t>(f.target)];
      num(f.speech, 4);
      o += '\n';
    }
  }
  return o;
}

}  // namespace s3gaze::io
