// SPDX-License-Identifier: MIT
// io/export_csv.hpp: one row per frame and agent (docs/output-formats.md, "CSV").
//
// Columns: frame,time_s,agent,head_pitch_deg,head_yaw_deg,head_roll_deg,eye_left_pitch_deg,
// eye_left_yaw_deg,eye_right_pitch_deg,eye_right_yaw_deg,look_at_x,look_at_y,look_at_z,state,
// p_avert,blink,target,target_name,speech,lid_left,lid_right (upper-lid closure per eye,
// agent_frame::lid). Rows are ordered by frame, then by agent.
#pragma once

#include <string>

#include "animation.hpp"

namespace s3gaze::io {

inline constexpr const char* k_csv_header =
    "frame,time_s,agent,head_pitch_deg,head_yaw_deg,head_roll_deg,eye_left_pitch_deg,eye_left_yaw_deg,"
    "eye_right_pitch_deg,eye_right_yaw_deg,look_at_x,look_at_y,look_at_z,state,p_avert,blink,target,"
    "target_name,speech,lid_left,lid_right";

namespace detail::exp {

/// CSV rows written frame by frame (the streaming writer keeps one per file): names and
/// target names quoted once, then row() per frame and agent.
struct csv_rows {
  std::vector<std::string> names, targets;
  double fps = 30.0;
  explicit csv_rows(const animation& a) : fps(a.fps) {
    for (const auto& t : a.agents) names.push_back(csv_field(t.name));
    for (const auto& n : a.target_names) targets.push_back(csv_field(n));
  }
  /// Appends the row of frame k of agent ai.
  void row(std::string& o, std::size_t k, std::size_t ai, const agent_frame& f) const {
    append_int(o, static_cast<long long>(k));
    o += ',';
    append_fixed(o, static_cast<double>(k) / fps, 6);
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
    num(f.lid[0], 4);
    num(f.lid[1], 4);
    o += '\n';
  }
};

/// The CSV text of `a` (see the declaration in animation.hpp).
template <class Flush>
bool emit_csv(const animation& a, std::string& o, Flush&& flush) {
  o += k_csv_header;
  o += '\n';
  const csv_rows rows(a);
  for (std::size_t k = 0; k < a.frame_count; ++k) {
    for (std::size_t ai = 0; ai < a.agents.size(); ++ai) rows.row(o, k, ai, a.agents[ai].frames[k]);
    if (o.size() >= k_flush_bytes && !flush(o)) return false;
  }
  return flush(o);
}

}  // namespace detail::exp

inline result<std::string> encode_csv(const animation& a, const export_options&) {
  if (auto v = validate(a); !v) return v.err();
  std::string o;
  o.reserve(std::char_traits<char>::length(k_csv_header) + 1 + a.frame_count * a.agents.size() * 120);
  detail::exp::emit_csv(a, o, [](std::string&) { return true; });
  return o;
}

}  // namespace s3gaze::io
