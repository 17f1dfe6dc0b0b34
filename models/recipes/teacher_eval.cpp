// SPDX-License-Identifier: MIT
// teacher_eval: runs the statistical gaze teacher over synthetic dialogues (the library's own
// timing model) and prints the docs/calibration.md §1 statistics as one JSON line.
// Built and driven by models/recipes/fit_teacher.py:
//   teacher_eval hours=H seed=S fps=F [variant=cue] [corpus=FILE] key=value ...
// (keys: the teacher_params members, or with variant=cue the cue_teacher_params members)
// corpus=FILE replaces the synthetic timing by recorded dialogues (fit_teacher.py --corpus
// writes FILE): per dialogue a line "dialogue N_FRAMES FPS", then four lines of interval
// pairs "vad0 s e s e ...", "vad1 ...", "exact0 ...", "exact1 ...". The teacher then labels
// each agent from the extractor's voice activity (what dump-features --labels-from vad does)
// and the statistics are taken against the exact speech times (what tests/models/
// test_realism.cpp does), so the fit targets the labels the network is trained on.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "corpus_timing.hpp"
#include "s3gaze/training/gaze_teacher.hpp"

using namespace s3gaze;
using namespace s3gaze::gaze;

int main(int argc, char** argv) {
  teacher_params p;
  cue_teacher_params q;
  bool cue = false;
  double hours = 4.0, fps = 25.0;
  unsigned long long seed = 1;
  std::string corpus;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto eq = a.find('=');
    if (eq == std::string::npos) continue;
    std::string k = a.substr(0, eq);
    double v = std::atof(a.c_str() + eq + 1);
#define P(name) else if (k == #name) p.name = v;
#define Q(name) else if (k == #name) q.name = v;
    if (k == "hours") hours = v;
    else if (k == "variant") cue = a.substr(eq + 1) == "cue";
    else if (k == "fps") fps = v;
    else if (k == "corpus") corpus = a.substr(eq + 1);
    else if (k == "seed") seed = std::strtoull(a.c_str() + eq + 1, nullptr, 10);
    P(focus_scale_speaking) P(focus_scale_listening) P(avert_scale_speaking) P(avert_scale_listening)
    P(p_cognitive) P(cognitive_offset_mean_s) P(cognitive_offset_sd_s) P(cognitive_duration_mean_s)
    P(cognitive_duration_sd_s) P(min_turn_s) P(p_lookback) P(lookback_mean_s) P(lookback_sd_s)
    P(max_wait_s)
    Q(cognitive_min_rest_s) Q(cognitive_min_turn_s) Q(cognitive_offset_s) Q(cognitive_fraction) Q(cognitive_min_s) Q(cognitive_max_s)
    Q(lookback_s) Q(lookback_min_turn_s) Q(boundary_min_rest_s) Q(pause_delay_s) Q(gap_speaking_s) Q(gap_listening_s) Q(hold_speaking_s) Q(hold_listening_s) Q(yield_s)
    Q(regulating_min_s) Q(regulating_max_s) Q(silence_s) Q(hold_silence_s) Q(max_focus_speaking_s) Q(max_focus_listening_s) Q(fallback_s)
    else { std::fprintf(stderr, "unknown key %s\n", k.c_str()); return 2; }
#undef P
#undef Q
  }
  std::vector<std::uint8_t> all_focus;
  std::vector<teacher_input> all_in;
  std::vector<speech_interval> all_turns;
  if (!corpus.empty()) {
    std::vector<s3gaze_recipes::corpus_dialogue> dialogues;
    std::string err;
    if (!s3gaze_recipes::read_corpus_timing(corpus, dialogues, err)) {
      std::fprintf(stderr, "%s\n", err.c_str());
      return 2;
    }
    double offset_s = 0.0;
    std::vector<teacher_input> lab, ex;
    std::vector<speech_interval> te;
    for (const auto& d : dialogues) {
      fps = d.fps;
      for (int side = 0; side < 2; ++side) {
        if (s3gaze_recipes::corpus_teacher_inputs(d, side, lab, ex, te) != status::ok) {
          std::fprintf(stderr, "%s: a dialogue's intervals do not make teacher inputs\n", corpus.c_str());
          return 1;
        }
        cue_gaze_teacher tc(q);
        statistical_gaze_teacher ts(seed * 7919ull + all_turns.size() * 2 + side, p);
        for (std::size_t k = 0; k < d.frames; ++k) {
          const bool averted = cue ? tc.step(lab[k], 1.0 / fps).averted : ts.step(lab[k], 1.0 / fps).averted;
          all_focus.push_back(averted ? 0 : 1);
          all_in.push_back(ex[k]);
        }
        for (const auto& x : te) all_turns.push_back(speech_interval{x.start_s + offset_s, x.end_s + offset_s});
        offset_s += static_cast<double>(d.frames) / fps;
      }
    }
    hours = offset_s / 3600.0;
  }
  // Accumulate over 10-minute dialogues (the §1 recordings are 10 minutes), both parties.
  const double dialogue_s = 600.0;
  const int n_dialogues = corpus.empty() ? static_cast<int>(hours * 3600.0 / dialogue_s / 2.0 + 0.5) : 0;
  std::vector<speech_interval> a(4000), b(4000), ta(4000), tb(4000);
  const std::size_t frames = static_cast<std::size_t>(dialogue_s * fps);
  std::vector<teacher_input> in(frames);
  double offset_s = 0.0;
  for (int d = 0; d < n_dialogues; ++d) {
    std::size_t na = 0, nb = 0;
    if (generate_dialogue_timing(dialogue_s, seed * 1000003ull + d, a, na, b, nb) != status::ok) return 1;
    for (int side = 0; side < 2; ++side) {
      span<const speech_interval> own(side ? b.data() : a.data(), side ? nb : na);
      span<const speech_interval> par(side ? a.data() : b.data(), side ? na : nb);
      std::size_t nto = segment_turns(own, par, ta);
      std::size_t ntp = segment_turns(par, own, tb);
      make_teacher_inputs(own, par, span<const speech_interval>(ta.data(), nto),
                          span<const speech_interval>(tb.data(), ntp), fps, in);
      statistical_gaze_teacher t(seed * 7919ull + d * 2 + side, p);
      cue_gaze_teacher tc(q);
      for (std::size_t k = 0; k < frames; ++k) {
        const bool averted = cue ? tc.step(in[k], 1.0 / fps).averted : t.step(in[k], 1.0 / fps).averted;
        all_focus.push_back(averted ? 0 : 1);
        all_in.push_back(in[k]);
      }
      for (std::size_t i = 0; i < nto; ++i)
        all_turns.push_back(speech_interval{ta[i].start_s + offset_s, ta[i].end_s + offset_s});
      offset_s += dialogue_s;
    }
  }
  std::vector<float> scratch(all_focus.size() / 2 + 2);
  gaze_stats s;
  if (compute_gaze_stats(all_focus, all_in, all_turns, fps, scratch, s) != status::ok) return 1;
  std::printf("{\"focus_share\": %.4f, \"focus_share_speaking\": %.4f, \"focus_share_listening\": %.4f, "
              "\"focus_median_s\": %.3f, \"aversion_median_s\": %.3f, \"n_focus\": %zu, \"n_aversion\": %zu, "
              "\"n_long_turns\": %zu, \"hours\": %.3f, \"onset\": [",
              s.focus_share, s.focus_share_speaking, s.focus_share_listening, s.focus_median_s,
              s.aversion_median_s, s.n_focus_bouts, s.n_aversion_bouts, s.n_long_turns,
              corpus.empty() ? hours : static_cast<double>(all_focus.size()) / fps / 3600.0);
  for (int i = 0; i < 7; ++i) std::printf("%s%.4f", i ? ", " : "", s.onset[i]);
  std::printf("], \"end\": [");
  for (int i = 0; i < 5; ++i) std::printf("%s%.4f", i ? ", " : "", s.end[i]);
  std::printf("], \"turn_deciles\": [");
  std::vector<double> tl;
  for (auto& t : all_turns) tl.push_back(t.end_s - t.start_s);
  std::sort(tl.begin(), tl.end());
  for (int i = 1; i <= 9; ++i) std::printf("%s%.2f", i > 1 ? ", " : "", tl.empty() ? 0.0 : tl[tl.size() * i / 10]);
  std::printf("]}\n");
  return 0;
}
