// SPDX-License-Identifier: MIT
// The teacher_eval corpus-timing format (written by models/recipes/fit_teacher.py --corpus and
// copied for the held-out dialogues to tests/data/models/cue_heldout_timing.txt), read by
// models/recipes/teacher_eval.cpp and tests/models/test_teachers.cpp. Per dialogue, a line
// "dialogue N_FRAMES FPS", then six lines of interval pairs "TAG s e s e ...": vad0, vad1 (the
// extractor's voice activity of both agents), exact0, exact1 (their exact speech), sent0, sent1
// (their transcript sentences).
#pragma once
#include <cstddef>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "s3gaze/gaze/aversion_features.hpp"
#include "s3gaze/training/gaze_teacher.hpp"

namespace s3gaze_recipes {

struct corpus_dialogue {
  std::size_t frames = 0;
  double fps = 100.0;
  std::vector<s3gaze::gaze::speech_interval> sp[4];  ///< vad0, vad1, exact0, exact1
  std::vector<s3gaze::gaze::interval> sentences[2];  ///< sent0, sent1
};

/// Reads every dialogue of `path`. False, with `err` naming the file, the line and the problem,
/// on a file that cannot be opened or a malformed block.
inline bool read_corpus_timing(const std::string& path, std::vector<corpus_dialogue>& out, std::string& err) {
  out.clear();
  std::ifstream f(path);
  if (!f) {
    err = path + ": cannot open";
    return false;
  }
  std::string line;
  std::size_t line_no = 0;
  auto fail = [&](const std::string& what) {
    err = path + ":" + std::to_string(line_no) + ": " + what;
    return false;
  };
  auto pairs = [&](const char* tag, auto& v) {
    if (!std::getline(f, line)) return fail(std::string("missing the '") + tag + "' line");
    ++line_no;
    std::istringstream is(line);
    std::string t;
    is >> t;
    if (t != tag) return fail(std::string("expected '") + tag + "', found '" + t + "'");
    double a0, a1;
    while (is >> a0 >> a1) v.push_back({a0, a1});
    return true;
  };
  while (std::getline(f, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::istringstream is(line);
    std::string tag;
    corpus_dialogue d;
    is >> tag >> d.frames >> d.fps;
    if (tag != "dialogue" || d.frames == 0 || !(d.fps > 0.0)) return fail("expected 'dialogue N_FRAMES FPS'");
    const char* tags[4] = {"vad0", "vad1", "exact0", "exact1"};
    for (int i = 0; i < 4; ++i)
      if (!pairs(tags[i], d.sp[i])) return false;
    if (!pairs("sent0", d.sentences[0]) || !pairs("sent1", d.sentences[1])) return false;
    out.push_back(std::move(d));
  }
  return true;
}

/// Agent `side`'s teacher inputs of dialogue `d`: `lab` from the voice activity with the
/// network's turn timing (what dump-features --labels-from vad labels), `ex` from the exact
/// speech (what the statistics are judged against), and the exact turns.
inline s3gaze::status corpus_teacher_inputs(const corpus_dialogue& d, int side, std::vector<s3gaze::gaze::teacher_input>& lab,
                                            std::vector<s3gaze::gaze::teacher_input>& ex,
                                            std::vector<s3gaze::gaze::speech_interval>& exact_turns) {
  using namespace s3gaze;
  using namespace s3gaze::gaze;
  const int o = 1 - side;
  std::vector<std::uint8_t> flags[2];
  for (int s = 0; s < 2; ++s) {
    flags[s].resize(d.frames);
    if (const status st = flags_from_intervals(d.sp[s], d.fps, flags[s]); st != status::ok) return st;
  }
  std::vector<turn_timing> tt(d.frames);
  if (const status st = compute_turn_timing(span<const std::uint8_t>(flags[side]), span<const std::uint8_t>(flags[o]),
                                            span<const interval>(d.sentences[side]), span<turn_timing>(tt));
      st != status::ok)
    return st;
  auto turns_of = [](const std::vector<speech_interval>& own, const std::vector<speech_interval>& par) {
    std::vector<speech_interval> t(own.size() + 1);
    t.resize(segment_turns(own, par, t));
    return t;
  };
  const auto tv = turns_of(d.sp[side], d.sp[o]), tvp = turns_of(d.sp[o], d.sp[side]);
  exact_turns = turns_of(d.sp[2 + side], d.sp[2 + o]);
  const auto tep = turns_of(d.sp[2 + o], d.sp[2 + side]);
  lab.assign(d.frames, teacher_input{});
  ex.assign(d.frames, teacher_input{});
  if (const status st = make_teacher_inputs(d.sp[side], d.sp[o], tv, tvp, d.fps, lab); st != status::ok) return st;
  if (const status st = add_network_timing(tt, lab); st != status::ok) return st;
  return make_teacher_inputs(d.sp[2 + side], d.sp[2 + o], exact_turns, tep, d.fps, ex);
}

}  // namespace s3gaze_recipes
