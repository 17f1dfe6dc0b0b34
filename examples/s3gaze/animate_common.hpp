// SPDX-License-Identifier: MIT
// Shared by `s3gaze animate`, `batch` and `demo`: option parsing and one scene -> files.
#pragma once

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <s3gaze/io/animate_stream.hpp>
#include <s3gaze/io/animation.hpp>
#include <s3gaze/io/export_viewer.hpp>
#include <s3gaze/io/pipeline_inputs.hpp>
#include <s3gaze_viewer_page.hpp>  // generated from viewer/dist/viewer.html (cmake/viewer_page.cmake)
#include <s3gaze/pipeline/low_latency_config.hpp>
#include <s3gaze/pipeline/pipeline.hpp>

#include "command.hpp"

namespace s3gaze::cli {

using tool_pipeline = s3gaze::pipeline::pipeline<s3gaze::pipeline::default_config>;
/// `animate --low-latency`: pipeline/low_latency_config.hpp (docs/latency.md).
using low_latency_pipeline = s3gaze::pipeline::pipeline<s3gaze::pipeline::low_latency_config>;

struct animate_request {
  std::string scene;
  std::string output;
  io::format format = io::format::automatic;
  bool viewer = false;  ///< write the viewer page (--format viewer, or OUT ending in .html)
  io::animate_options run;
  io::pipeline_load_options load;
  bool low_latency = false;  ///< low_latency_pipeline instead of tool_pipeline
};

struct animate_outcome {
  int code = k_exit_ok;
  std::string message;               ///< error message (file: place: problem)
  std::vector<std::string> written;  ///< files written
  std::vector<std::string> warnings; ///< valid but probably wrong input (file: place: problem)
  std::vector<std::string> notes;    ///< not errors, for stderr (a WAV read from a pipe, audio the viewer page links)
};

/// OUT ends in .html / .htm (any case): the viewer page.
inline bool is_html_path(const std::string& p) {
  std::string t = p.substr(p.size() > 5 ? p.size() - 5 : 0);
  for (char& c : t) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return t == ".html" || (t.size() >= 4 && t.substr(t.size() - 4) == ".htm");
}

inline bool parse_u64(const std::string& s, std::uint64_t& v) {
  if (s.empty() || s[0] == '-' || s[0] == '+') return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long long x = std::strtoull(s.c_str(), &end, 10);
  if (errno || !end || *end) return false;
  v = x;
  return true;
}

/// --format/--fps/--seed/--stream/--pad/--no-face-scan/--low-latency into `req`; false + err on a bad value.
inline bool parse_animate_options(const args& a, animate_request& req, std::string& err) {
  if (a.has("--format") && a.get("--format") == "viewer") {
    req.viewer = true;
  } else if (a.has("--format")) {
    auto f = io::parse_format(a.get("--format"));
    if (!f) {
      err = "--format: " + f.err().problem;
      return false;
    }
    req.format = *f;
  }
  if (a.has("--fps")) {
    const std::string s = a.get("--fps");
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || !end || *end || !(v > 0.0 && v <= 1000.0)) {
      err = "--fps: '" + s + "' is not a frame rate in (0, 1000]";
      return false;
    }
    req.run.fps = v;
  }
  if (a.has("--seed") && !parse_u64(a.get("--seed"), req.run.seed)) {
    err = "--seed: '" + a.get("--seed") + "' is not an unsigned integer";
    return false;
  }
  if (a.has("--stream")) {
    std::uint64_t b = 0;
    if (!parse_u64(a.get("--stream"), b) || b == 0 || b > (1u << 24)) {
      err = "--stream: '" + a.get("--stream") + "' is not a block size in [1, 16777216] samples";
      return false;
    }
    req.run.stream_block = static_cast<std::size_t>(b);
  }
  if (a.has("--face-scan") && a.has("--no-face-scan")) {
    err = "--face-scan and --no-face-scan contradict each other (face scanning is on by default)";
    return false;
  }
  req.run.face_scan = !a.has("--no-face-scan");
  req.low_latency = a.has("--low-latency");
  req.load.pad_tracks = a.has("--pad");
  req.load.strict = a.has("--strict");
  return true;
}

/// Loads, animates and writes one scene with the pipeline P. Never throws; bad input gives
/// k_exit_bad_input.
template <class P>
animate_outcome animate_one_with(const animate_request& req) {
  animate_outcome out;
  io::format fmt = req.format;
  const bool viewer = req.viewer || (fmt == io::format::automatic && is_html_path(req.output));
  if (fmt == io::format::automatic && !viewer) {
    auto f = io::format_from_path(req.output);
    if (!f) {
      out.code = k_exit_bad_input;
      out.message = f.err().message() + " (give --format)";
      return out;
    }
    fmt = *f;
  }
  // Warnings first (so --strict can name them all), then the load proper. The audio stays on
  // disk and is read in blocks, frames written as they come (io/animate_stream.hpp), so memory
  // does not grow with the audio's length; the viewer page embeds the whole animation.
  io::pipeline_load_options lo = req.load;
  lo.strict = false;
  lo.stream_audio = !viewer;
  auto job = io::load_pipeline_job<P>(req.scene, lo);
  if (!job) {
    out.code = k_exit_bad_input;
    out.message = job.err().message();
    return out;
  }
  out.notes = job->notes;
  for (const auto& w : job->warnings) out.warnings.push_back(w.message());
  if (req.load.strict && !job->warnings.empty()) {
    out.code = k_exit_bad_input;
    out.message = job->warnings.front().message() + " (--strict makes warnings errors)";
    return out;
  }
  if (viewer) {
    auto anim = io::animate(*job, req.run, req.output);
    if (!anim) {
      out.code = k_exit_failure;
      out.message = anim.err().message();
      return out;
    }
    auto v = io::write_viewer_html(req.output, s3gaze_viewer_page::page(), &*anim);
    if (!v) {
      out.code = k_exit_bad_input;
      out.message = v.err().message();
      return out;
    }
    out.written.push_back(req.output);
    for (const auto& l : v->linked)
      out.notes.push_back(req.output + ": links " + l + " (audio over the embedding limit: keep it beside the page)");
    return out;
  }
  auto w = io::animate_to_file(*job, req.run, req.output, fmt);
  if (!w) {
    // A file that cannot be read or written is the user's input; a pipeline failure is ours.
    const bool ours = w.err().file == job->scene.path && w.err().problem.rfind("pipeline", 0) == 0;
    out.code = ours ? k_exit_failure : k_exit_bad_input;
    out.message = w.err().message();
    return out;
  }
  out.written = *w;
  return out;
}

/// Loads, animates and writes one scene (req.low_latency: low_latency_pipeline).
inline animate_outcome animate_one(const animate_request& req) {
  return req.low_latency ? animate_one_with<low_latency_pipeline>(req) : animate_one_with<tool_pipeline>(req);
}

}  // namespace s3gaze::cli
