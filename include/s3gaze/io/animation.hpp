// SPDX-License-Identifier: MIT
// io/animation.hpp: a whole animation (every agent, every frame, plus the scene it plays in)
// and io::write_animation, which writes it in any of the supported formats.
//
// The pipeline fills `animation::agents[i].frames` (pipeline::agent_frame, radians); the scene
// fields (positions, facing, eye offsets, hotspots, target names, audio) let the glTF, BVH,
// Maya and viewer outputs place the characters. Formats, units and rotation conventions are
// documented in docs/output-formats.md.
//
//   s3gaze::io::animation a;
//   a.fps = 30; a.frame_count = n;
//   a.agents.push_back({"alice", frames_a});  a.agents[0].position = {-0.6f, 1.6f, 0.f};
//   a.target_names = {"bob", "window"};
//   if (auto r = s3gaze::io::write_animation(a, "out.glb"); !r) fail(r.err().message());
//
// Every file is written with io::atomic_write_file (temporary file, then rename): on failure
// no output file is created or changed (for .gltf the .bin is written first, then the .gltf).
#pragma once

#include <array>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "../gaze/scene.hpp"  // gaze::rig_offsets: the default eye offsets
#include "../pipeline/animation.hpp"
#include "error.hpp"

namespace s3gaze::io {

using pipeline::agent_frame;

/// An eye's rotation centre in head-local coordinates (relative to the head pivot), metres:
/// (+-interocular/2, 0, 0) - pivot_from_eyes. The one source of the eye offsets: io::make_animation
/// uses each agent's rig, agent_track's defaults the default rig's, (+-0.0315, 0.09, 0.08) m.
inline std::array<float, 3> eye_offset(const gaze::rig_offsets& rig, bool left) {
  const vec3 e = vec3((left ? 0.5f : -0.5f) * rig.interocular_m, 0.f, 0.f) - rig.pivot_from_eyes;
  return {{e.x(), e.y(), e.z()}};
}

/// One agent: its frames and where it stands.
struct agent_track {
  agent_track() = default;
  agent_track(std::string name_, std::vector<agent_frame> frames_)
      : name(std::move(name_)), frames(std::move(frames_)) {}

  std::string name;                 ///< unique, non-empty; used for joint/node names (sanitised)
  std::vector<agent_frame> frames;  ///< frame_count frames
  /// World position of the head's rotation centre, the head pivot (metres): the scene's
  /// `position` (the eye midpoint) plus the facing-rotated rig.pivot_from_eyes. The skeleton's root sits
  /// k_root_to_neck + k_neck_length below it (see docs/output-formats.md, "Skeleton").
  std::array<float, 3> position{{0.f, 1.6f, 0.f}};
  /// Body facing: rotation about +Y (radians) of the agent's local frame; 0 faces world +Z.
  /// From a facing vector f: facing_yaw = atan2(f.x, f.z).
  float facing_yaw = 0.f;
  /// Eye rotation centres in head-local coordinates (metres). Left = the character's left = +X.
  std::array<float, 3> eye_left_offset = eye_offset(gaze::rig_offsets{}, true);
  std::array<float, 3> eye_right_offset = eye_offset(gaze::rig_offsets{}, false);
  std::string audio;  ///< optional: this agent's audio file (as written into the output; may be relative)
};

/// A hotspot (something that can be looked at), static (1 position) or moving (frame_count).
struct hotspot_track {
  std::string name;
  std::vector<std::array<float, 3>> positions;  ///< world metres; size 1 (static) or frame_count
};

/// The whole animation.
struct animation {
  double fps = 30.0;
  std::size_t frame_count = 0;
  std::vector<agent_track> agents;
  std::vector<hotspot_track> hotspots;
  /// agent_frame::target indexes this list (-1 none). Usually agent names then hotspot names.
  std::vector<std::string> target_names;
  std::string audio;  ///< optional: one mixed audio file for the whole conversation
  double duration_s() const noexcept { return fps > 0 ? static_cast<double>(frame_count) / fps : 0.0; }
};

/// Output formats.
enum class format {
  automatic,  ///< from the file extension (format_from_path)
  json,       ///< .json        s3gaze animation JSON (versioned; read back by read_animation_json)
  csv,        ///< .csv         one row per frame and agent
  bvh,        ///< .bvh         Biovision hierarchy, one skeleton per agent under a scene root
  gltf,       ///< .gltf (+.bin) glTF 2.0, node hierarchy per agent, rotation animation channels
  glb,        ///< .glb         binary glTF 2.0
  livelink,   ///< .livelink.csv / .livelink  Unreal Live Link Face CSV (one file per agent, see below)
  arkit,      ///< .arkit.csv / .arkit        ARKit eye blendshape weights, one row per frame and agent
  anim,       ///< .anim        Maya animImportExport curves for head and eye joints
  svg         ///< .svg         per-agent timeline, readable at a glance
};

/// "json", "csv", ... (the names accepted by parse_format and the tool's --format).
inline const char* to_string(format f) noexcept;
/// Parses a format name ("json", "gltf", "livelink", ...); error names the bad value.
inline result<format> parse_format(const std::string& name);
/// Format from a path's extension: .json .csv .bvh .gltf .glb .anim .svg, and the double
/// extensions .livelink.csv and .arkit.csv (also bare .livelink / .arkit). Error otherwise.
inline result<format> format_from_path(const std::string& path);

/// Options shared by the exporters.
struct export_options {
  /// Live Link Face timecode: frames per second of the timecode's frame field (the
  /// animation's fps is used when 0) and the start time of day in seconds.
  double timecode_start_s = 0.0;
  /// glTF: embed the binary buffer as a base64 data URI instead of a .bin next to the .gltf.
  bool gltf_embed_buffer = false;
  /// SVG: width in pixels of the plotted time axis (the whole image is a bit wider).
  int svg_width = 1200;
  /// ARKit / Live Link eye blendshapes: the eye angle (degrees) at which a weight reaches 1.
  /// weight = clamp(angle / range, 0, 1) in the blendshape's direction (docs/output-formats.md).
  float eye_yaw_range_deg = 30.f;   ///< eyeLookIn / eyeLookOut
  float eye_up_range_deg = 25.f;    ///< eyeLookUp
  float eye_down_range_deg = 25.f;  ///< eyeLookDown
};

/// Checks an animation before writing: fps > 0 and finite, frame_count frames per agent,
/// unique non-empty agent names, finite values, target in [-1, target_names.size()),
/// hotspot position counts 1 or frame_count. `file` names the output in the error.
inline result<void> validate(const animation& a, const std::string& file = "");

/// Writes `a` to `path` in format `f` (from the extension when automatic). Atomic.
/// livelink: Live Link Face is one face per file. With one agent the file is `path`; with
/// several, each agent goes to "<stem>_<agent name><ext>" beside `path` (e.g.
/// out.livelink.csv -> out_alice.livelink.csv, out_bob.livelink.csv) and `path` itself is
/// not written. Use write_animation_files to learn the paths.
inline result<void> write_animation(const animation& a, const std::string& path, format f = format::automatic,
                             const export_options& opt = {});
/// As write_animation, returning every path written (e.g. "x.gltf" and "x.bin").
inline result<std::vector<std::string>> write_animation_files(const animation& a, const std::string& path,
                                                       format f = format::automatic,
                                                       const export_options& opt = {});

/// Reads an animation JSON written by write_animation (format "s3gaze-animation", version 1).
/// Errors name the file, the line/column (syntax) or the JSON pointer (schema) and the problem.
inline result<animation> read_animation_json(const std::string& path);
/// Same, from text in memory; `file` is used in error messages.
inline result<animation> parse_animation_json(const std::string& text, const std::string& file = "");

// ---- in-memory encoders (the writers above call these; tests use them directly) --------
struct gltf_files {
  std::string json;  ///< the .gltf text (references `bin_uri` unless embedded)
  std::string bin;   ///< the .bin bytes (empty when embedded)
};
inline result<std::string> encode_json(const animation& a, const export_options& opt = {});
inline result<std::string> encode_csv(const animation& a, const export_options& opt = {});
inline result<std::string> encode_bvh(const animation& a, const export_options& opt = {});
inline result<gltf_files> encode_gltf(const animation& a, const std::string& bin_uri, const export_options& opt = {});
inline result<std::string> encode_glb(const animation& a, const export_options& opt = {});
inline result<std::string> encode_livelink(const animation& a, std::size_t agent, const export_options& opt = {});
inline result<std::string> encode_arkit(const animation& a, const export_options& opt = {});
inline result<std::string> encode_anim(const animation& a, const export_options& opt = {});
inline result<std::string> encode_svg(const animation& a, const export_options& opt = {});

/// Skeleton constants shared by BVH, glTF and Maya outputs (metres): root (upper chest)
/// -> neck base -> head rotation centre (= agent_track::position) -> eyes (eye offsets).
inline constexpr float k_root_to_neck = 0.05f;  ///< root to neck joint, along +Y
inline constexpr float k_neck_length = 0.10f;   ///< neck joint to head rotation centre, along +Y

}  // namespace s3gaze::io

// ---- helpers shared by the exporters, format names, validation ---------------------------
namespace s3gaze::io {
namespace detail::exp {

inline constexpr double k_deg = 57.29577951308232087680;  // degrees per radian

/// Bytes an encoder lets its output string grow to before it hands it to `flush` (which
/// writes it out and clears it) when writing a file in pieces (emit_json, emit_csv, emit_bvh).
inline constexpr std::size_t k_flush_bytes = std::size_t(1) << 20;

/// The text of a (validated) animation into `o`, calling flush(o) whenever o holds
/// k_flush_bytes or more (flush writes and clears it; false stops with false); the in-memory
/// encoders pass a flush that does nothing, so both give the same bytes. Defined in
/// export_json.hpp, export_csv.hpp, export_bvh.hpp.
template <class Flush>
bool emit_json(const animation& a, std::string& o, Flush&& flush);
template <class Flush>
bool emit_csv(const animation& a, std::string& o, Flush&& flush);
template <class Flush>
bool emit_bvh(const animation& a, std::string& o, Flush&& flush, bool reserve);

/// Locale-independent fixed-point number with `decimals` digits, trailing zeros trimmed,
/// "-0" written as "0".
inline void append_fixed(std::string& out, double v, int decimals) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  char* end = r.ptr;
  if (r.ec != std::errc()) {  // cannot happen for finite values in range; keep a fallback
    int n = std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    end = buf + (n > 0 ? n : 0);
  }
  char* dot = std::find(buf, end, '.');
  if (dot != end) {
    while (end > dot + 1 && end[-1] == '0') --end;
    if (end == dot + 1) end = dot;
  }
  if (end - buf == 2 && buf[0] == '-' && buf[1] == '0') {
    out += '0';
    return;
  }
  out.append(buf, end);
}
inline std::string fixed(double v, int decimals) {
  std::string s;
  append_fixed(s, v, decimals);
  return s;
}
inline void append_int(std::string& out, long long v) { out += std::to_string(v); }

/// A name usable as a joint/node identifier in BVH and Maya: [A-Za-z0-9_], not starting
/// with a digit.
inline std::string sanitize(const std::string& name) {
  std::string s;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    s += ok ? c : '_';
  }
  if (s.empty() || (s[0] >= '0' && s[0] <= '9')) s = "a_" + s;
  return s;
}

/// JSON string literal (quotes included).
inline std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\r': o += "\\r"; break;
      case '\t': o += "\\t"; break;
      default:
        if (c < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", c);
          o += b;
        } else {
          o += static_cast<char>(c);
        }
    }
  }
  return o + "\"";
}

/// XML text/attribute escape.
inline std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&apos;"; break;
      default: o += c;
    }
  }
  return o;
}

/// CSV field: quoted when it contains a comma, quote or newline.
inline std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) {
    if (c == '"') o += '"';
    o += c;
  }
  return o + "\"";
}

/// Quaternion (x, y, z, w), double precision.
struct quatd {
  double x = 0, y = 0, z = 0, w = 1;
};
inline quatd qmul(const quatd& a, const quatd& b) {
  return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}
inline quatd qaxis(int axis, double angle) {
  const double s = std::sin(angle / 2), c = std::cos(angle / 2);
  quatd q{0, 0, 0, c};
  (axis == 0 ? q.x : axis == 1 ? q.y : q.z) = s;
  return q;
}
inline quatd qnormalize(quatd q) {
  const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  return {q.x / n, q.y / n, q.z / n, q.w / n};
}
/// Head rotation: R = Ry(yaw) * Rx(pitch) * Rz(roll) (radians).
inline quatd head_quat(double pitch, double yaw, double roll) {
  return qnormalize(qmul(qmul(qaxis(1, yaw), qaxis(0, pitch)), qaxis(2, roll)));
}
/// Eye rotation in the head: R = Ry(yaw) * Rx(pitch) (radians).
inline quatd eye_quat(double pitch, double yaw) { return qnormalize(qmul(qaxis(1, yaw), qaxis(0, pitch))); }

/// Row-major 3x3 rotation matrix of q.
inline void qmatrix(const quatd& q, double m[3][3]) {
  const double x = q.x, y = q.y, z = q.z, w = q.w;
  m[0][0] = 1 - 2 * (y * y + z * z); m[0][1] = 2 * (x * y - z * w);     m[0][2] = 2 * (x * z + y * w);
  m[1][0] = 2 * (x * y + z * w);     m[1][1] = 1 - 2 * (x * x + z * z); m[1][2] = 2 * (y * z - x * w);
  m[2][0] = 2 * (x * z - y * w);     m[2][1] = 2 * (y * z + x * w);     m[2][2] = 1 - 2 * (x * x + y * y);
}
/// Euler angles (radians) for Maya's default rotate order "xyz": R = Rz(c) * Ry(b) * Rx(a)
/// (X applied first). Returns {a, b, c} = {rotateX, rotateY, rotateZ}.
inline void euler_xyz(const quatd& q, double out[3]) {
  double m[3][3];
  qmatrix(q, m);
  // R = Rz Ry Rx: m[2][0] = -sin(b), m[2][1] = cos b sin a, m[2][2] = cos b cos a,
  // m[1][0] = sin c cos b, m[0][0] = cos c cos b.
  const double sb = std::clamp(-m[2][0], -1.0, 1.0);
  out[1] = std::asin(sb);
  out[0] = std::atan2(m[2][1], m[2][2]);
  out[2] = std::atan2(m[1][0], m[0][0]);
}

inline bool finite3(const float* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

/// Time of frame i in seconds.
inline double frame_time(const animation& a, std::size_t i) { return static_cast<double>(i) / a.fps; }

/// Name of a target index ("" for -1 or out of range).
inline std::string target_name(const animation& a, int t) {
  return (t >= 0 && static_cast<std::size_t>(t) < a.target_names.size()) ? a.target_names[static_cast<std::size_t>(t)]
                                                                          : std::string();
}

/// Base64 (RFC 4648) for glTF data URIs.
inline std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string o;
  o.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    o += k[(v >> 18) & 63]; o += k[(v >> 12) & 63]; o += k[(v >> 6) & 63]; o += k[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16;
    o += k[(v >> 18) & 63]; o += k[(v >> 12) & 63]; o += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8);
    o += k[(v >> 18) & 63]; o += k[(v >> 12) & 63]; o += k[(v >> 6) & 63]; o += '=';
  }
  return o;
}

}  // namespace detail::exp

inline const char* to_string(format f) noexcept {
  switch (f) {
    case format::automatic: return "automatic";
    case format::json: return "json";
    case format::csv: return "csv";
    case format::bvh: return "bvh";
    case format::gltf: return "gltf";
    case format::glb: return "glb";
    case format::livelink: return "livelink";
    case format::arkit: return "arkit";
    case format::anim: return "anim";
    case format::svg: return "svg";
  }
  return "?";
}

inline result<format> parse_format(const std::string& name) {
  for (format f : {format::json, format::csv, format::bvh, format::gltf, format::glb, format::livelink,
                   format::arkit, format::anim, format::svg}) {
    if (name == to_string(f)) return f;
  }
  return make_error("", "", "unknown output format '" + name +
                                "' (expected json, csv, bvh, gltf, glb, livelink, arkit, anim or svg)");
}

inline result<format> format_from_path(const std::string& path) {
  auto ends = [&](const char* suf) {
    const std::string s(suf);
    if (path.size() < s.size()) return false;
    for (std::size_t i = 0; i < s.size(); ++i) {
      char c = path[path.size() - s.size() + i];
      if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
      if (c != s[i]) return false;
    }
    return true;
  };
  if (ends(".livelink.csv") || ends(".livelink")) return format::livelink;
  if (ends(".arkit.csv") || ends(".arkit")) return format::arkit;
  if (ends(".json")) return format::json;
  if (ends(".csv")) return format::csv;
  if (ends(".bvh")) return format::bvh;
  if (ends(".gltf")) return format::gltf;
  if (ends(".glb")) return format::glb;
  if (ends(".anim")) return format::anim;
  if (ends(".svg")) return format::svg;
  return make_error(path, "", "cannot tell the output format from the file extension (use .json .csv .bvh "
                              ".gltf .glb .livelink.csv .arkit.csv .anim .svg, or give the format)");
}

namespace detail::exp {
/// Checks one frame of agent `i` (frame k): finite values, target an index into `targets`
/// target names, state 0 or 1.
inline result<void> validate_frame(const agent_frame& f, std::size_t i, std::size_t k, std::size_t targets,
                                   const std::string& file) {
  const bool fin = finite3(f.head, 3) && finite3(f.eye_left, 2) && finite3(f.eye_right, 2) && finite3(f.look_at, 3) &&
                   std::isfinite(f.p_avert) && std::isfinite(f.blink) && std::isfinite(f.speech) &&
                   std::isfinite(f.lid[0]) && std::isfinite(f.lid[1]);
  const bool target_ok = f.target >= -1 && (f.target < 0 || static_cast<std::size_t>(f.target) < targets);
  if (fin && target_ok && f.state <= 1) return {};  // the common case builds no strings
  const std::string w = "agents[" + std::to_string(i) + "]";
  if (!fin) return make_error(file, w + ".frames[" + std::to_string(k) + "]", "non-finite value");
  if (f.target < -1 || (f.target >= 0 && static_cast<std::size_t>(f.target) >= targets))
    return make_error(file, w + ".frames[" + std::to_string(k) + "].target",
                      "target " + std::to_string(f.target) + " is not an index into the " + std::to_string(targets) +
                          " target names");
  if (f.state > 1) return make_error(file, w + ".frames[" + std::to_string(k) + "].state", "state must be 0 or 1");
  return {};
}
/// validate() without the frames when `frames` is false (a writer that checks each frame as
/// it comes, validate_frame).
inline result<void> validate_impl(const animation& a, const std::string& file, bool frames) {
  if (!(a.fps > 0) || !std::isfinite(a.fps)) return make_error(file, "fps", "fps must be a finite number > 0");
  if (a.agents.empty()) return make_error(file, "agents", "the animation has no agents");
  for (std::size_t i = 0; i < a.agents.size(); ++i) {
    const agent_track& t = a.agents[i];
    const std::string w = "agents[" + std::to_string(i) + "]";
    if (t.name.empty()) return make_error(file, w + ".name", "agent name is empty");
    for (std::size_t j = 0; j < i; ++j)
      if (a.agents[j].name == t.name) return make_error(file, w + ".name", "duplicate agent name '" + t.name + "'");
    for (std::size_t j = 0; j < i; ++j)
      if (sanitize(a.agents[j].name) == sanitize(t.name))
        return make_error(file, w + ".name", "agent names '" + a.agents[j].name + "' and '" + t.name +
                                                 "' map to the same joint name");
    if (frames && t.frames.size() != a.frame_count)
      return make_error(file, w + ".frames", "has " + std::to_string(t.frames.size()) + " frames, frame_count is " +
                                                 std::to_string(a.frame_count));
    if (!finite3(t.position.data(), 3) || !std::isfinite(t.facing_yaw) || !finite3(t.eye_left_offset.data(), 3) ||
        !finite3(t.eye_right_offset.data(), 3))
      return make_error(file, w, "non-finite position, facing or eye offset");
    if (frames)
      for (std::size_t k = 0; k < t.frames.size(); ++k)
        if (auto v = validate_frame(t.frames[k], i, k, a.target_names.size(), file); !v) return v;
  }
  for (std::size_t i = 0; i < a.hotspots.size(); ++i) {
    const hotspot_track& h = a.hotspots[i];
    const std::string w = "hotspots[" + std::to_string(i) + "]";
    if (h.positions.size() != 1 && h.positions.size() != a.frame_count)
      return make_error(file, w + ".positions", "needs 1 (static) or frame_count positions, has " +
                                                    std::to_string(h.positions.size()));
    for (const auto& p : h.positions)
      if (!finite3(p.data(), 3)) return make_error(file, w + ".positions", "non-finite position");
  }
  return {};
}
}  // namespace detail::exp

inline result<void> validate(const animation& a, const std::string& file) {
  return detail::exp::validate_impl(a, file, true);
}

/// ARKit eye blendshape weights of one frame.
struct eye_blendshapes {
  float blink_l, look_down_l, look_in_l, look_out_l, look_up_l;
  float blink_r, look_down_r, look_in_r, look_out_r, look_up_r;
  float wide_l, wide_r;
};

/// Gaze: weight = clamp(angle / range, 0, 1) in each blendshape's direction. Left eye: looking
/// out = toward the character's left = positive yaw; right eye: out = negative yaw; up =
/// negative pitch (pitch is + downward), down = positive pitch.
/// Lids, from each eye's upper-lid closure c (agent_frame::lid, motion/eyelid.hpp; it follows
/// the eye's pitch and includes the blink): eyeBlink = clamp(c, 0, 1), so looking down lowers
/// the lid partly (c = pitch / 50° without a blink) and a blink closes it fully; eyeWide =
/// clamp(−c / k_lid_raise_max, 0, 1), the lid raised by looking up (1 at the eyes' 35° upward
/// limit).
inline eye_blendshapes compute_eye_blendshapes(const agent_frame& f, const export_options& o) {
  auto w = [](double angle_rad, double range_deg) {
    const double v = angle_rad * detail::exp::k_deg / range_deg;
    return static_cast<float>(v < 0 ? 0 : v > 1 ? 1 : v);
  };
  auto clamp01 = [](float v) { return !(v > 0.f) ? 0.f : v > 1.f ? 1.f : v; };
  const double yr = o.eye_yaw_range_deg, ur = o.eye_up_range_deg, dr = o.eye_down_range_deg;
  eye_blendshapes b{};
  b.blink_l = clamp01(f.lid[0]);
  b.wide_l = clamp01(-f.lid[0] / motion::k_lid_raise_max);
  b.look_down_l = w(f.eye_left[0], dr);
  b.look_up_l = w(-f.eye_left[0], ur);
  b.look_out_l = w(f.eye_left[1], yr);
  b.look_in_l = w(-f.eye_left[1], yr);
  b.blink_r = clamp01(f.lid[1]);
  b.wide_r = clamp01(-f.lid[1] / motion::k_lid_raise_max);
  b.look_down_r = w(f.eye_right[0], dr);
  b.look_up_r = w(-f.eye_right[0], ur);
  b.look_out_r = w(-f.eye_right[1], yr);
  b.look_in_r = w(f.eye_right[1], yr);
  return b;
}

}  // namespace s3gaze::io

// ---- the exporters --------------------------------------------------------------------------
#include "export_json.hpp"
#include "export_csv.hpp"
#include "export_bvh.hpp"
#include "export_gltf.hpp"
#include "export_livelink.hpp"
#include "export_arkit.hpp"
#include "export_anim.hpp"
#include "export_svg.hpp"
#include "export_dispatch.hpp"
