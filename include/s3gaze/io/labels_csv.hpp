// SPDX-License-Identifier: MIT
// io/labels_csv.hpp: gaze labels and focus intervals as CSV.
//
// Labels CSV (what `s3gaze annotate` writes and `s3gaze evaluate` reads):
//     # partner_yaw_deg=-12.03 partner_pitch_deg=4.98 phi_deg=6.10 ...   (comments: '#')
//     time_s,state
//     0.000000,0
//     0.033333,1
//     0.066667,-1
//   state: 0 focus (looking at the partner), 1 averted, -1 unknown (not tracked). Times must
//   increase. The header line is required.
// Focus intervals CSV (a hand annotation of when the person looks at the partner):
//     start_s,end_s
//     0.0,2.4
//     3.1,7.9
//   end_s >= start_s; intervals may come in any order. Every other time is averted.
// (`s3gaze evaluate` also takes an `s3gaze animate` JSON as the prediction: it reads it with
// io::read_animation_json, io/animation.hpp, and uses each frame's `state`.)
//
// Errors name the file, "line L, column C (name)" or a JSON pointer, and the problem.
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "../eval/track.hpp"
#include "error.hpp"
#include "file.hpp"
#include "tracker_csv.hpp"

namespace s3gaze::io {

/// What a labels or intervals CSV holds (told apart by the header).
struct truth_file {
  bool is_intervals = false;
  eval::label_track labels;               ///< when !is_intervals
  std::vector<eval::interval> intervals;  ///< when is_intervals, sorted by start
  std::vector<std::string> comments;      ///< '#' lines without the '#'
};

/// Parses a labels CSV ("time_s,state") or a focus-interval CSV ("start_s,end_s").
inline result<truth_file> parse_labels_or_intervals_csv(std::string_view data,
                                                        const std::string& file) {
  using namespace detail;
  const csv_lines lines = split_lines(data);
  truth_file out;
  for (auto c : lines.comments) out.comments.emplace_back(c);
  if (lines.text.empty()) return make_error(file, "", "no header line: the file is empty");
  const std::vector<std::string_view> header = split_cells(lines.text[0]);
  const std::string hl = "line " + std::to_string(lines.number[0]);
  if (header.size() == 2 && header[0] == "time_s" && header[1] == "state") {
    out.is_intervals = false;
  } else if (header.size() == 2 && header[0] == "start_s" && header[1] == "end_s") {
    out.is_intervals = true;
  } else {
    return make_error(file, hl,
                      "unrecognised header: expected 'time_s,state' (labels) or "
                      "'start_s,end_s' (focus intervals)");
  }
  for (std::size_t li = 1; li < lines.text.size(); ++li) {
    const std::size_t ln = lines.number[li];
    const std::vector<std::string_view> cells = split_cells(lines.text[li]);
    if (cells.size() != 2)
      return make_error(file, "line " + std::to_string(ln),
                        "expected 2 cells, found " + std::to_string(cells.size()));
    double a = 0.0, b = 0.0;
    if (!parse_double(cells[0], a))
      return make_error(file, cell_place(ln, 1, header[0]), describe_cell(cells[0]));
    if (!parse_double(cells[1], b))
      return make_error(file, cell_place(ln, 2, header[1]), describe_cell(cells[1]));
    if (out.is_intervals) {
      if (b < a)
        return make_error(file, cell_place(ln, 2, header[1]),
                          "interval ends before it starts (" + std::string(cells[1]) + " < " +
                              std::string(cells[0]) + ")");
      out.intervals.push_back(eval::interval{a, b});
    } else {
      if (!(b == -1.0 || b == 0.0 || b == 1.0))
        return make_error(file, cell_place(ln, 2, header[1]),
                          "state must be 0 (focus), 1 (averted) or -1 (unknown), found '" +
                              std::string(cells[1].substr(0, 32)) + "'");
      if (!out.labels.time_s.empty() && !(a > out.labels.time_s.back()))
        return make_error(file, cell_place(ln, 1, header[0]),
                          "time must increase (" + std::string(cells[0].substr(0, 32)) +
                              " after the previous row)");
      out.labels.time_s.push_back(a);
      out.labels.state.push_back(static_cast<std::int8_t>(b));
    }
  }
  if (out.is_intervals) {
    std::sort(out.intervals.begin(), out.intervals.end(),
              [](const eval::interval& x, const eval::interval& y) { return x.start_s < y.start_s; });
  } else if (out.labels.size() == 0) {
    return make_error(file, "", "no data rows after the header");
  }
  return out;
}

inline result<truth_file> read_labels_or_intervals_csv(const std::string& path) {
  auto data = read_file(path);
  if (!data) return data.err();
  return parse_labels_or_intervals_csv(*data, path);
}

/// Reads a labels CSV; an intervals file is an error here.
inline result<eval::label_track> read_labels_csv(const std::string& path) {
  auto r = read_labels_or_intervals_csv(path);
  if (!r) return r.err();
  if (r->is_intervals)
    return make_error(path, "line 1", "this is a focus-interval list, expected 'time_s,state'");
  return std::move(r->labels);
}

/// Labels CSV text; each comment line is written as "# <comment>".
inline std::string format_labels_csv(const eval::label_track& labels,
                                     const std::vector<std::string>& comments = {}) {
  std::string s;
  for (const std::string& c : comments) s += "# " + c + "\n";
  s += "time_s,state\n";
  char buf[400];  // %.6f of any finite double fits (DBL_MAX has 309 digits)
  for (std::size_t i = 0; i < labels.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.6f,%d\n", labels.time_s[i], static_cast<int>(labels.state[i]));
    s += buf;
  }
  return s;
}

}  // namespace s3gaze::io
