// SPDX-License-Identifier: MIT
// io/tracker_csv.hpp: per-frame gaze and head-pose tracks from OpenFace 2.x or a plain CSV.
//
// Two formats, told apart by the header line (lines starting with '#' and blank lines are
// skipped; cells may have spaces around them, as OpenFace writes "frame, face_id, ..."):
//
// 1. OpenFace 2.x FeatureExtraction output. Columns used (any order, others ignored):
//      timestamp (s)           required, unless `frame` is there and fps is given
//      confidence, success     optional (default 1, 1)
//      gaze_angle_x, gaze_angle_y (rad)       or, when absent, gaze_0_x..z and gaze_1_x..z
//      pose_Rx, pose_Ry, pose_Rz (rad)        optional as a group (head pose)
//    OpenFace's frame is the camera's: x to the image right, y down, z away from the camera;
//    the face at rest looks along -z. Its documentation (wiki, "Output Format"):
//      gaze_angle_x = atan2(g.x, -g.z): positive when the person looks to the image right,
//        which is the person's own left (they face the camera);
//      gaze_angle_y = atan2(g.y, -g.z): positive when the person looks down;
//      pose_R* "in radians around X, Y, Z, R = Rx·Ry·Rz, world coordinates with the camera as
//        origin": pitch (Rx), yaw (Ry), roll (Rz) with the axes above.
//    Ours (docs/conventions.md): +X the person's left, +Y up, +Z toward the camera, so
//    ours = M·camera with M = diag(1, -1, -1) (a half turn about x). Hence:
//      gaze: our direction d = (g.x, -g.y, -g.z); yaw = atan2(d.x, d.z) = gaze_angle_x;
//            pitch (+down) = atan2(-d.y, hypot(d.x, d.z)) = atan2(tan(gaze_angle_y),
//            hypot(tan(gaze_angle_x), 1)), i.e. gaze_angle_y up to second order.
//      head: R_ours = M·R_of·Mᵀ = Rx(Rx)·Ry(-Ry)·Rz(-Rz), re-decomposed into our order
//            Ry(yaw)·Rx(pitch)·Rz(roll). For small angles: head pitch = +pose_Rx (chin
//            down), head yaw = -pose_Ry, head roll = -pose_Rz.
//    If a recording shows the opposite signs (a mirrored video, for one), set
//    tracker_options::mirror (flips yaw and roll of gaze and head).
//
// 2. Plain CSV, already in our conventions and in degrees:
//      time_s,gaze_yaw_deg,gaze_pitch_deg,head_pitch_deg,head_yaw_deg,head_roll_deg[,confidence]
//    gaze_* is the eye-in-world gaze (head and eyes together) like OpenFace's gaze_angle.
//
// Errors name the file, "line L, column C (name)" (C counts cells from 1) and the problem:
// missing column, wrong number of cells, non-numeric or non-finite cell, time not increasing.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "../core/math.hpp"
#include "../eval/track.hpp"
#include "error.hpp"
#include "file.hpp"

namespace s3gaze::io {

struct tracker_options {
  double fps = 0.0;     ///< frame rate for OpenFace files without `timestamp` (time = (frame-1)/fps)
  bool mirror = false;  ///< flip yaw and roll (mirrored video)
};

enum class tracker_format { openface, plain };

namespace detail {

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

inline std::vector<std::string_view> split_cells(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == ',') {
      cells.push_back(trim(line.substr(start, i - start)));
      start = i + 1;
    }
  }
  return cells;
}

/// A CSV text split into non-comment, non-blank lines with their 1-based line numbers.
struct csv_lines {
  std::vector<std::string_view> text;
  std::vector<std::size_t> number;
  std::vector<std::string_view> comments;  ///< '#' lines, without the '#'
};

inline csv_lines split_lines(std::string_view data) {
  csv_lines out;
  std::size_t line_no = 0, start = 0;
  for (std::size_t i = 0; i <= data.size(); ++i) {
    if (i == data.size() || data[i] == '\n') {
      ++line_no;
      std::string_view l = data.substr(start, i - start);
      start = i + 1;
      const std::string_view t = trim(l);
      if (t.empty()) continue;
      if (t.front() == '#') {
        out.comments.push_back(trim(t.substr(1)));
        continue;
      }
      out.text.push_back(l);
      out.number.push_back(line_no);
    }
  }
  // A UTF-8 byte-order mark before the header.
  if (!out.text.empty() && out.text[0].size() >= 3 && out.text[0].substr(0, 3) == "\xEF\xBB\xBF")
    out.text[0].remove_prefix(3);
  return out;
}

inline std::string cell_place(std::size_t line, std::size_t col, std::string_view name) {
  std::string s = "line " + std::to_string(line) + ", column " + std::to_string(col);
  if (!name.empty()) s += " (" + std::string(name) + ")";
  return s;
}

/// Parses a finite double occupying the whole cell.
inline bool parse_double(std::string_view cell, double& v) {
  // 400 bytes hold any finite double in fixed notation (DBL_MAX has 309 digits), so what
  // format_labels_csv writes always reads back.
  if (cell.empty() || cell.size() > 400) return false;
  char buf[416];
  cell.copy(buf, cell.size());
  buf[cell.size()] = '\0';
  char* end = nullptr;
  errno = 0;
  v = std::strtod(buf, &end);
  if (end != buf + cell.size()) return false;
  return std::isfinite(v);
}

inline std::string describe_cell(std::string_view cell) {
  if (cell.empty()) return "empty cell, expected a number";
  std::string c(cell.substr(0, 32));
  for (char& ch : c)
    if (static_cast<unsigned char>(ch) < 0x20 || static_cast<unsigned char>(ch) >= 0x7f) ch = '?';
  return "'" + c + (cell.size() > 32 ? "...'" : "'") + " is not a finite number";
}

}  // namespace detail

/// Parses tracker CSV text. `file` is used in error messages.
inline result<eval::track> parse_tracker_csv(std::string_view data, const std::string& file,
                                             const tracker_options& opt = {}) {
  using namespace detail;
  const csv_lines lines = split_lines(data);
  if (lines.text.empty()) return make_error(file, "", "no header line: the file is empty");
  const std::vector<std::string_view> header = split_cells(lines.text[0]);
  std::map<std::string, std::size_t, std::less<>> col;
  for (std::size_t c = 0; c < header.size(); ++c) col.emplace(std::string(header[c]), c);
  const std::size_t hl = lines.number[0];
  const auto has = [&](const char* name) { return col.count(name) != 0; };
  const bool plain = has("gaze_yaw_deg") || has("time_s");
  const bool openface = has("timestamp") || has("gaze_angle_x") || has("gaze_0_x") ||
                        has("pose_Rx") || has("frame");
  if (!plain && !openface)
    return make_error(file, "line " + std::to_string(hl),
                      "unrecognised header: expected OpenFace 2.x columns (timestamp, "
                      "confidence, success, gaze_angle_x, gaze_angle_y, pose_Rx, pose_Ry, "
                      "pose_Rz) or time_s,gaze_yaw_deg,gaze_pitch_deg,head_pitch_deg,"
                      "head_yaw_deg,head_roll_deg[,confidence]");
  const auto missing = [&](const std::string& what) {
    return make_error(file, "line " + std::to_string(hl), "missing column '" + what + "'");
  };
  // Column indices; npos = absent.
  constexpr std::size_t none = static_cast<std::size_t>(-1);
  const auto idx = [&](const char* name) { return has(name) ? col.find(name)->second : none; };
  eval::track out;
  if (plain) {
    for (const char* c : {"time_s", "gaze_yaw_deg", "gaze_pitch_deg", "head_pitch_deg",
                          "head_yaw_deg", "head_roll_deg"})
      if (!has(c)) return missing(c);
  } else {
    if (!has("timestamp") && !(has("frame") && opt.fps > 0.0))
      return missing(has("frame") ? "timestamp' (or give the frame rate with --fps"
                                  : "timestamp");
    const bool angles = has("gaze_angle_x") || has("gaze_angle_y");
    if (angles) {
      if (!has("gaze_angle_x")) return missing("gaze_angle_x");
      if (!has("gaze_angle_y")) return missing("gaze_angle_y");
    } else {
      for (const char* c : {"gaze_0_x", "gaze_0_y", "gaze_0_z", "gaze_1_x", "gaze_1_y", "gaze_1_z"})
        if (!has(c)) return missing(has("gaze_0_x") ? c : "gaze_angle_x");
    }
    const int pose = (has("pose_Rx") ? 1 : 0) + (has("pose_Ry") ? 1 : 0) + (has("pose_Rz") ? 1 : 0);
    if (pose != 0 && pose != 3)
      return missing(!has("pose_Rx") ? "pose_Rx" : !has("pose_Ry") ? "pose_Ry" : "pose_Rz");
    out.has_head = pose == 3;
  }
  const double sgn = opt.mirror ? -1.0 : 1.0;
  std::vector<double> vals(header.size());
  for (std::size_t li = 1; li < lines.text.size(); ++li) {
    const std::size_t ln = lines.number[li];
    const std::vector<std::string_view> cells = split_cells(lines.text[li]);
    if (cells.size() != header.size())
      return make_error(file, "line " + std::to_string(ln),
                        "expected " + std::to_string(header.size()) + " cells as in the header, found " +
                            std::to_string(cells.size()));
    const auto get = [&](std::size_t c, double& v) -> bool { return parse_double(cells[c], v); };
    const auto bad = [&](std::size_t c) {
      return make_error(file, cell_place(ln, c + 1, header[c]), describe_cell(cells[c]));
    };
    // Parse only the columns we use (OpenFace has hundreds; some may be non-numeric).
    eval::track_frame f;
    double v = 0.0;
    std::size_t tcol;
    if (plain) {
      tcol = idx("time_s");
      const char* names[5] = {"gaze_yaw_deg", "gaze_pitch_deg", "head_pitch_deg", "head_yaw_deg",
                              "head_roll_deg"};
      double a[5];
      for (int k = 0; k < 5; ++k) {
        const std::size_t c = idx(names[k]);
        if (!get(c, a[k])) return bad(c);
      }
      f.gaze_yaw = sgn * deg2rad(a[0]);
      f.gaze_pitch = deg2rad(a[1]);
      f.head_pitch = deg2rad(a[2]);
      f.head_yaw = sgn * deg2rad(a[3]);
      f.head_roll = sgn * deg2rad(a[4]);
      if (has("confidence")) {
        const std::size_t c = idx("confidence");
        if (!get(c, f.confidence)) return bad(c);
      }
      if (!get(tcol, f.time_s)) return bad(tcol);
    } else {
      if (has("timestamp")) {
        tcol = idx("timestamp");
        if (!get(tcol, f.time_s)) return bad(tcol);
      } else {
        tcol = idx("frame");
        if (!get(tcol, v)) return bad(tcol);
        f.time_s = (v - 1.0) / opt.fps;
      }
      if (has("confidence")) {
        const std::size_t c = idx("confidence");
        if (!get(c, f.confidence)) return bad(c);
      }
      if (has("success")) {
        const std::size_t c = idx("success");
        if (!get(c, v)) return bad(c);
        f.tracked = v > 0.5;
      }
      double gx, gy, gz;
      if (has("gaze_angle_x")) {
        double ax, ay;
        std::size_t c = idx("gaze_angle_x");
        if (!get(c, ax)) return bad(c);
        c = idx("gaze_angle_y");
        if (!get(c, ay)) return bad(c);
        // camera-frame direction with -z = 1 (toward the camera)
        gx = std::tan(ax);
        gy = std::tan(ay);
        gz = -1.0;
      } else {
        double g[6];
        const char* names[6] = {"gaze_0_x", "gaze_0_y", "gaze_0_z", "gaze_1_x", "gaze_1_y", "gaze_1_z"};
        for (int k = 0; k < 6; ++k) {
          const std::size_t c = idx(names[k]);
          if (!get(c, g[k])) return bad(c);
        }
        gx = g[0] + g[3];
        gy = g[1] + g[4];
        gz = g[2] + g[5];
      }
      // ours: d = (g.x, -g.y, -g.z)
      const double dx = gx, dy = -gy, dz = -gz;
      if (dx == 0.0 && dy == 0.0 && dz == 0.0) {
        f.tracked = false;  // OpenFace writes zeros when tracking failed
      } else {
        f.gaze_yaw = sgn * std::atan2(dx, dz);
        f.gaze_pitch = std::atan2(-dy, std::hypot(dx, dz));
      }
      if (out.has_head) {
        double r[3];
        const char* names[3] = {"pose_Rx", "pose_Ry", "pose_Rz"};
        for (int k = 0; k < 3; ++k) {
          const std::size_t c = idx(names[k]);
          if (!get(c, r[k])) return bad(c);
        }
        // R_ours = Rx(rx)·Ry(-ry)·Rz(-rz); decompose as Ry(yaw)·Rx(pitch)·Rz(roll):
        // R(1,2) = -sin(pitch), R(0,2) = sin(yaw)cos(pitch), R(2,2) = cos(yaw)cos(pitch),
        // R(1,0) = cos(pitch)sin(roll), R(1,1) = cos(pitch)cos(roll).
        using M3 = Eigen::Matrix3d;
        const M3 R = (Eigen::AngleAxisd(r[0], Eigen::Vector3d::UnitX()) *
                      Eigen::AngleAxisd(-r[1], Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(-r[2], Eigen::Vector3d::UnitZ()))
                         .toRotationMatrix();
        const double sp = R(1, 2) < -1.0 ? 1.0 : (R(1, 2) > 1.0 ? -1.0 : -R(1, 2));
        f.head_pitch = std::asin(sp);
        f.head_yaw = sgn * std::atan2(R(0, 2), R(2, 2));
        f.head_roll = sgn * std::atan2(R(1, 0), R(1, 1));
      }
    }
    if (!out.frames.empty() && !(f.time_s > out.frames.back().time_s)) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "time must increase: %.6g s after %.6g s on the previous row",
                    f.time_s, out.frames.back().time_s);
      return make_error(file, cell_place(ln, tcol + 1, header[tcol]), buf);
    }
    out.frames.push_back(f);
  }
  if (out.frames.empty()) return make_error(file, "", "no data rows after the header");
  return out;
}

/// Reads a tracker CSV file (see parse_tracker_csv).
inline result<eval::track> read_tracker_csv(const std::string& path,
                                            const tracker_options& opt = {}) {
  auto data = read_file(path);
  if (!data) return data.err();
  return parse_tracker_csv(*data, path, opt);
}

}  // namespace s3gaze::io
