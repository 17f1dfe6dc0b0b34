// SPDX-License-Identifier: MIT
// io/rttm.hpp: RTTM diarization files (pyannote, NeMo) and per-speaker activity.
//
// Each non-empty, non-comment line has 10 whitespace-separated fields:
//   SPEAKER <file> <chnl> <tbeg> <tdur> <NA> <NA> <name> <NA> <NA>
// (fields 6, 7, 9, 10 are ignored; pyannote writes "<NA>", NeMo sometimes "<NA>" or a
// confidence). Other record types (SPKR-INFO, LEXEME, ...) are skipped. Errors name the
// file, the line and the field.
//
// speaker_activity() turns one speaker's segments into per-frame flags on the feature grid
// (frame k active when its centre 0.0125 + 0.01 k s lies in a segment); gate_by_speaker()
// makes a per-speaker feature stream from a mixed track's frames: speech := speech and
// active (and f0/voiced cleared where the speaker is silent).
#pragma once

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "../audio/features.hpp"
#include "error.hpp"
#include "file.hpp"

namespace s3gaze::io {

struct rttm_segment {
  std::string file;
  int channel = 1;
  double start_s = 0;
  double duration_s = 0;
  std::string speaker;
  int line = 0;  ///< 1-based line of the record in the file (for error messages)
  double end_s() const { return start_s + duration_s; }
};

struct rttm_data {
  std::vector<rttm_segment> segments;  ///< in file order
  std::vector<std::string> speakers;   ///< in order of first appearance
  std::size_t other_lines = 0;         ///< non-empty, non-comment lines that are not SPEAKER records
  int first_other_line = 0;            ///< the first of them (1-based), 0 if none
};

inline result<rttm_data> parse_rttm(const std::string& text, const std::string& name) {
  rttm_data d;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::vector<std::string> f;
    std::string tok;
    while (ls >> tok) f.push_back(tok);
    if (f.empty() || f[0][0] == '#' || f[0][0] == ';') continue;
    if (f[0] != "SPEAKER") {
      if (d.other_lines++ == 0) d.first_other_line = lineno;
      continue;
    }
    const std::string where = "line " + std::to_string(lineno);
    if (f.size() < 8) return make_error(name, where, "SPEAKER record has " + std::to_string(f.size()) + " fields, needs 10 (SPEAKER file chnl tbeg tdur <NA> <NA> name <NA> <NA>)");
    rttm_segment s;
    s.file = f[1];
    auto num = [&](const std::string& v, const char* field, double& out) -> bool {
      try {
        std::size_t used = 0;
        out = std::stod(v, &used);
        return used == v.size() && std::isfinite(out);
      } catch (...) {
        (void)field;
        return false;
      }
    };
    double ch = 1;
    if (!num(f[2], "chnl", ch)) return make_error(name, where + ", field 3 (chnl)", "not a number: '" + f[2] + "'");
    // A channel is a small non-negative integer; anything else would overflow the int
    // conversion (found by fuzzing: a 95-digit channel number).
    if (!(ch >= 0 && ch <= 65535 && ch == std::floor(ch)))
      return make_error(name, where + ", field 3 (chnl)", "channel must be an integer in [0, 65535]: '" + f[2] + "'");
    s.channel = static_cast<int>(ch);
    if (!num(f[3], "tbeg", s.start_s)) return make_error(name, where + ", field 4 (tbeg)", "not a number: '" + f[3] + "'");
    if (!num(f[4], "tdur", s.duration_s)) return make_error(name, where + ", field 5 (tdur)", "not a number: '" + f[4] + "'");
    if (s.start_s < 0) return make_error(name, where + ", field 4 (tbeg)", "negative start time");
    if (s.duration_s < 0) return make_error(name, where + ", field 5 (tdur)", "negative duration");
    s.speaker = f[7];
    s.line = lineno;
    if (std::find(d.speakers.begin(), d.speakers.end(), s.speaker) == d.speakers.end()) d.speakers.push_back(s.speaker);
    d.segments.push_back(std::move(s));
  }
  return d;
}

inline result<rttm_data> read_rttm(const std::string& path) {
  auto t = read_file(path);
  if (!t) return t.err();
  return parse_rttm(*t, path);
}

/// Per-frame activity of `speaker` on the feature grid (frame centres first_centre_s + k / frame_rate).
inline std::vector<bool> speaker_activity(const rttm_data& d, const std::string& speaker, std::size_t n_frames,
                                          double frame_rate = 100.0, double first_centre_s = 0.0125) {
  std::vector<bool> a(n_frames, false);
  for (const auto& s : d.segments) {
    if (s.speaker != speaker) continue;
    // frames with start <= centre < end
    const double k0 = std::ceil((s.start_s - first_centre_s) * frame_rate - 1e-9);
    const double k1 = std::ceil((s.end_s() - first_centre_s) * frame_rate - 1e-9);
    for (double k = std::max(0.0, k0); k < k1 && k < double(n_frames); k += 1.0) a[static_cast<std::size_t>(k)] = true;
  }
  return a;
}

/// A speaker's stream from a mixed track: speech/voiced/f0 kept only where the speaker is active.
inline std::vector<audio::feature_frame> gate_by_speaker(std::vector<audio::feature_frame> frames,
                                                         const std::vector<bool>& active) {
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const bool on = k < active.size() && active[k];
    if (!on) {
      frames[k].speech = false;
      frames[k].voiced = false;
      frames[k].f0_hz = 0.0f;
    }
  }
  return frames;
}

}  // namespace s3gaze::io
