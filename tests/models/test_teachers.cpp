// SPDX-License-Identifier: MIT
// Tests of the statistical gaze teacher (training/gaze_teacher.hpp) and the head-motion teacher
// (training/head_teacher.hpp) against docs/calibration.md §1 and §5, on synthetic dialogues made
// inside the test by the library's own timing model (deterministic seeds). No data files.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "s3gaze/training/gaze_teacher.hpp"
#include "s3gaze/training/head_teacher.hpp"
#include "recipes/corpus_timing.hpp"
#include "support/alloc_counter.hpp"
#include "support/head_checks.hpp"

using namespace s3gaze;
using namespace s3gaze::gaze;

namespace {

struct labelled {
  std::vector<std::uint8_t> focus;
  std::vector<teacher_input> in;
  std::vector<speech_interval> turns;
};

// n_dialogues 10-minute dialogues (both parties labelled), concatenated.
labelled label_dialogues(int n_dialogues, std::uint64_t seed, double fps = 25.0, bool cue = false) {
  labelled L;
  const double secs = 600.0;
  std::vector<speech_interval> a(4000), b(4000), ta(4000), tb(4000);
  const std::size_t frames = static_cast<std::size_t>(secs * fps);
  std::vector<teacher_input> in(frames);
  double offset = 0.0;
  for (int d = 0; d < n_dialogues; ++d) {
    std::size_t na = 0, nb = 0;
    REQUIRE(generate_dialogue_timing(secs, seed * 1000 + d, a, na, b, nb) == status::ok);
    REQUIRE(na > 50);
    REQUIRE(nb > 50);
    for (int side = 0; side < 2; ++side) {
      span<const speech_interval> own(side ? b.data() : a.data(), side ? nb : na);
      span<const speech_interval> par(side ? a.data() : b.data(), side ? na : nb);
      const std::size_t nto = segment_turns(own, par, ta), ntp = segment_turns(par, own, tb);
      REQUIRE(make_teacher_inputs(own, par, span<const speech_interval>(ta.data(), nto),
                                  span<const speech_interval>(tb.data(), ntp), fps, in) == status::ok);
      statistical_gaze_teacher t(seed * 77 + d * 2 + side);
      cue_gaze_teacher c;
      for (std::size_t k = 0; k < frames; ++k) {
        const bool averted = cue ? c.step(in[k], 1.0 / fps).averted : t.step(in[k], 1.0 / fps).averted;
        L.focus.push_back(averted ? 0 : 1);
        L.in.push_back(in[k]);
      }
      for (std::size_t i = 0; i < nto; ++i) L.turns.push_back({ta[i].start_s + offset, ta[i].end_s + offset});
      offset += secs;
    }
  }
  return L;
}

gaze_stats stats_of(const labelled& L, double fps = 25.0) {
  std::vector<float> scratch(L.focus.size() / 2 + 2);
  gaze_stats s;
  REQUIRE(compute_gaze_stats(L.focus, L.in, L.turns, fps, scratch, s) == status::ok);
  return s;
}

}  // namespace

TEST_CASE("bout laws reproduce the docs/calibration.md §1 deciles", "[models][teacher]") {
  // z at the decile points maps exactly to the deciles; the median is z = 0.
  REQUIRE(k_focus_bouts.at(0.0, 1.0) == Approx(2.04).epsilon(1e-9));
  REQUIRE(k_aversion_bouts.at(0.0, 1.0) == Approx(0.96).epsilon(1e-9));
  REQUIRE(k_focus_bouts.at(1.2815515655, 1.0) == Approx(8.28).epsilon(1e-6));
  REQUIRE(k_aversion_bouts.at(-1.2815515655, 1.0) == Approx(0.17).epsilon(1e-6));
  // Sampled: 20000 draws, empirical median within 3% (sampling sd of a median ~1%).
  rng r(5);
  std::vector<double> v(20000);
  for (auto& x : v) x = k_focus_bouts.sample(r, 1.0);
  std::nth_element(v.begin(), v.begin() + 10000, v.end());
  REQUIRE(v[10000] == Approx(2.04).epsilon(0.03));
}

TEST_CASE("timing model: turn lengths like docs/calibration.md §1 (median 2 s)", "[models][teacher]") {
  std::vector<speech_interval> a(8000), b(8000), ta(8000);
  std::size_t na = 0, nb = 0;
  REQUIRE(generate_dialogue_timing(3600.0, 3, a, na, b, nb) == status::ok);
  const std::size_t nt = segment_turns(span<const speech_interval>(a.data(), na),
                                       span<const speech_interval>(b.data(), nb), ta);
  REQUIRE(nt > 200);
  std::vector<double> len;
  for (std::size_t i = 0; i < nt; ++i) len.push_back(ta[i].end_s - ta[i].start_s);
  std::sort(len.begin(), len.end());
  // §1: median 2 s at 1 s resolution, 90th percentile 9 s. Tolerances: the §1 values are
  // rounded to whole seconds, so +-0.5 s on the median and 6..11 s on the 90th percentile.
  REQUIRE(len[len.size() / 2] == Approx(2.0).margin(0.5));
  REQUIRE(len[len.size() * 9 / 10] > 6.0);
  REQUIRE(len[len.size() * 9 / 10] < 11.0);
  // Both parties talk a comparable amount.
  double sa = 0, sb = 0;
  for (std::size_t i = 0; i < na; ++i) sa += a[i].end_s - a[i].start_s;
  for (std::size_t i = 0; i < nb; ++i) sb += b[i].end_s - b[i].start_s;
  REQUIRE(sa / (sa + sb) > 0.3);
  REQUIRE(sa / (sa + sb) < 0.7);
}

TEST_CASE("gaze teacher reproduces docs/calibration.md §1 over long dialogues", "[models][teacher]") {
  // 12 ten-minute dialogues x 2 parties = 4 h of labels, a fresh seed (the fit used seed 1).
  const labelled L = label_dialogues(12, 424242);
  const gaze_stats s = stats_of(L);
  INFO("focus " << s.focus_share << " speaking " << s.focus_share_speaking << " listening "
                << s.focus_share_listening << " focus median " << s.focus_median_s << " aversion median "
                << s.aversion_median_s);
  REQUIRE(s.n_focus_bouts > 1000);
  REQUIRE(s.n_long_turns > 300);
  // Shares: §1 reports 0.723 (sd across people 0.138); the per-person sd of the mean over
  // 48 people is 0.02: tolerance +-0.03 around each share, and speaking < listening.
  REQUIRE(s.focus_share == Approx(0.723).margin(0.03));
  REQUIRE(s.focus_share_speaking == Approx(0.69).margin(0.03));
  REQUIRE(s.focus_share_listening == Approx(0.76).margin(0.03));
  REQUIRE(s.focus_share_speaking < s.focus_share_listening - 0.03);
  // Bout medians within 25% of §1 (2.04 s, 0.96 s): events (cognitive, look-back) cut focus
  // bouts, the fit trades this against the shares and profiles.
  REQUIRE(s.focus_median_s == Approx(2.04).epsilon(0.25));
  REQUIRE(s.aversion_median_s == Approx(0.96).epsilon(0.25));
  // Onset dip: focus in bins 0 and +1 (first two seconds of own long turns) at least 0.06
  // below the pre-onset baseline (bins -3..-1); §1: 0.733 -> 0.625, a dip of 0.11.
  const double pre = (s.onset[0] + s.onset[1] + s.onset[2]) / 3.0;
  const double dip = (s.onset[3] + s.onset[4]) / 2.0;
  INFO("onset pre " << pre << " dip " << dip);
  REQUIRE(pre - dip > 0.06);
  REQUIRE(dip == Approx(0.625).margin(0.06));
  // End rise: bins -1/0 above bin -3 by at least 0.04 (§1: 0.671 -> 0.755, +0.08).
  INFO("end " << s.end[0] << " " << s.end[2] << " " << s.end[3]);
  REQUIRE(s.end[2] - s.end[0] > 0.04);
  REQUIRE(s.end[2] == Approx(0.755).margin(0.06));
}

namespace {
std::vector<s3gaze_recipes::corpus_dialogue> read_corpus_file(const std::string& path) {
  std::vector<s3gaze_recipes::corpus_dialogue> out;
  std::string err;
  const bool ok = s3gaze_recipes::read_corpus_timing(path, out, err);
  INFO(err);
  REQUIRE(ok);
  for (const auto& d : out) {
    for (const auto& v : d.sp) REQUIRE(!v.empty());
    for (const auto& v : d.sentences) REQUIRE(!v.empty());
  }
  return out;
}
}  // namespace

TEST_CASE("cue teacher (the distillation labels): docs/calibration.md §1 on held-out corpus dialogues", "[models][teacher]") {
  // The deterministic variant labels the training data from the extractor's voice activity
  // (s3gaze-train dump_features --labels-from vad), and the pipeline's gaze is judged against the
  // exact speech times (tests/models/test_realism.cpp). It was fitted that way on the training
  // dialogues of the corpus (models/data/teacher_fit_cue.json). Here: the three held-out
  // dialogues (d0009/d0019/d0029, 30 min of agent tracks; never used by the fit), their VAD
  // and exact intervals copied to tests/data/models/cue_heldout_timing.txt. Tolerances: shares
  // +-0.04 (half an hour of tracks, ~100 long turns: the shares of single 5-minute dialogues
  // spread by about 0.03), bout medians within 25 %, onset dip and end rise at least 0.03.
  const auto dialogues = read_corpus_file(std::string(S3GAZE_TEST_DATA_DIR) + "/models/cue_heldout_timing.txt");
  REQUIRE(dialogues.size() == 3);
  std::vector<std::uint8_t> focus;
  std::vector<teacher_input> ins;
  std::vector<speech_interval> turns;
  double offset = 0.0;
  for (const auto& d : dialogues) {
    REQUIRE(d.frames > 20000);
    std::vector<teacher_input> lab, ex;
    std::vector<speech_interval> te;
    for (int side = 0; side < 2; ++side) {
      // The network's turn timing from the same voice activity and sentences (as dump_features).
      REQUIRE(s3gaze_recipes::corpus_teacher_inputs(d, side, lab, ex, te) == status::ok);
      cue_gaze_teacher t;
      for (std::size_t k = 0; k < d.frames; ++k) {
        focus.push_back(t.step(lab[k], 1.0 / d.fps).averted ? 0 : 1);
        ins.push_back(ex[k]);
      }
      for (const auto& x : te) turns.push_back({x.start_s + offset, x.end_s + offset});
      offset += static_cast<double>(d.frames) / d.fps;
    }
  }
  std::vector<float> scratch(focus.size() / 2 + 2);
  gaze_stats s;
  REQUIRE(compute_gaze_stats(focus, ins, turns, 100.0, scratch, s) == status::ok);
  INFO("focus " << s.focus_share << " speaking " << s.focus_share_speaking << " listening "
                << s.focus_share_listening << " focus median " << s.focus_median_s << " aversion median "
                << s.aversion_median_s << " onset " << s.onset[0] << " " << s.onset[1] << " " << s.onset[2] << " "
                << s.onset[3] << " " << s.onset[4] << " end " << s.end[0] << " " << s.end[2]);
  REQUIRE(s.n_long_turns > 80);
  REQUIRE(s.focus_share == Approx(0.723).margin(0.04));
  REQUIRE(s.focus_share_speaking == Approx(0.69).margin(0.04));
  REQUIRE(s.focus_share_listening == Approx(0.76).margin(0.04));
  REQUIRE(s.focus_median_s == Approx(2.04).epsilon(0.25));
  REQUIRE(s.aversion_median_s == Approx(0.96).epsilon(0.25));
  REQUIRE((s.onset[0] + s.onset[1]) / 2.0 - (s.onset[3] + s.onset[4]) / 2.0 > 0.03);
  REQUIRE(s.end[2] - s.end[0] > 0.03);
}

TEST_CASE("cue teacher: each rule is keyed to what the network sees at the time", "[models][teacher]") {
  // Hand-made frames at 100 Hz: every rule of cue_gaze_teacher from its documented trigger.
  constexpr double dt = 0.01;
  const cue_teacher_params P;
  auto frame = [](bool own, bool partner, float rest) {
    teacher_input in;
    in.own_speaking = own;
    in.partner_speaking = partner;
    in.own_turn = own;
    in.sentence_remaining_s = own ? rest : 0.f;
    return in;
  };
  auto run = [&](cue_gaze_teacher& t, int frames, bool own, bool partner, float rest) {
    int averted = 0;
    for (int k = 0; k < frames; ++k) averted += t.step(frame(own, partner, rest), dt).averted ? 1 : 0;
    return averted;
  };
  SECTION("a pause inside a sentence: a regulating aversion starts at once") {
    cue_gaze_teacher t;
    REQUIRE(run(t, 40, false, false, 0.f) == 0);  // 0.4 s silence (below silence_s)
    REQUIRE(run(t, 30, true, false, 2.0f) == 0);  // 0.3 s of speech, before the cognitive offset
    REQUIRE(t.step(frame(false, false, 0.f), dt).averted);
    REQUIRE(t.step(frame(false, false, 0.f), dt).kind == teacher_kind::regulating);
  }
  SECTION("a run that ends its sentence: no aversion when the partner takes the floor") {
    cue_gaze_teacher t;
    run(t, 40, false, false, 0.f);
    REQUIRE(run(t, 30, true, false, 0.01f) == 0);  // the sentence ends with the run
    REQUIRE(run(t, 10, false, false, 0.f) == 0);
    REQUIRE(run(t, 100, false, true, 0.f) == 0);  // the partner speaks within pause_delay_s
  }
  SECTION("a run that ends its sentence: an aversion after pause_delay_s of silence") {
    cue_gaze_teacher t;
    run(t, 40, false, false, 0.f);
    run(t, 30, true, false, 0.01f);
    const int wait = static_cast<int>(P.pause_delay_s / dt);
    REQUIRE(run(t, wait - 2, false, false, 0.f) == 0);
    REQUIRE(run(t, 5, false, false, 0.f) > 0);
  }
  SECTION("cognitive: after the onset when enough of the sentence is left, not otherwise") {
    const int offset = static_cast<int>(P.cognitive_offset_s / dt);
    cue_gaze_teacher t;
    run(t, 40, false, false, 0.f);
    REQUIRE(run(t, offset - 2, true, false, static_cast<float>(P.cognitive_min_rest_s) + 1.f) == 0);
    int cognitive = 0;
    for (int k = 0; k < 20; ++k)
      cognitive += t.step(frame(true, false, static_cast<float>(P.cognitive_min_rest_s) + 1.f), dt).kind ==
                   teacher_kind::cognitive;
    REQUIRE(cognitive > 10);
    cue_gaze_teacher u;  // the same onset, a short sentence: no cognitive aversion
    run(u, 40, false, false, 0.f);
    REQUIRE(run(u, offset + 100, true, false, static_cast<float>(P.cognitive_min_rest_s) * 0.5f) == 0);
  }
}

TEST_CASE("cue teacher on the synthetic timing model: the profile holds, deterministic", "[models][teacher]") {
  // The library's timing model (no VAD) is not what the cue teacher was fitted on (it has
  // fewer short turns and no VAD fragmentation), so its shares sit lower there (measured:
  // focus 0.653, speaking 0.610 over 4 h); only the shape is checked: an onset dip, a rise
  // before turn ends, shares within 0.1, and determinism.
  const labelled L = label_dialogues(12, 515151, 25.0, true);
  const gaze_stats s = stats_of(L);
  INFO("focus " << s.focus_share << " speaking " << s.focus_share_speaking << " listening "
                << s.focus_share_listening << " onset " << s.onset[0] << " " << s.onset[1] << " " << s.onset[3]
                << " " << s.onset[4] << " end " << s.end[0] << " " << s.end[2]);
  REQUIRE(s.n_focus_bouts > 1000);
  REQUIRE(s.focus_share == Approx(0.723).margin(0.1));
  REQUIRE(s.focus_share_listening == Approx(0.76).margin(0.1));
  REQUIRE((s.onset[0] + s.onset[1]) / 2.0 - (s.onset[3] + s.onset[4]) / 2.0 > 0.02);
  REQUIRE(s.end[3] - s.end[0] > 0.03);
  // Deterministic: no seed, the same inputs give the same labels.
  const labelled L2 = label_dialogues(1, 515151, 25.0, true);
  REQUIRE(std::equal(L2.focus.begin(), L2.focus.end(), L.focus.begin()));
}

TEST_CASE("gaze teacher: deterministic, allocation-free, any frame rate", "[models][teacher]") {
  const labelled a = label_dialogues(1, 9), b = label_dialogues(1, 9);
  REQUIRE(a.focus == b.focus);
  const labelled c = label_dialogues(1, 10);
  REQUIRE(a.focus != c.focus);
  // 100 Hz (the network's frame rate) gives the same statistics within tolerance.
  const labelled h = label_dialogues(3, 31, 100.0);
  const gaze_stats s = stats_of(h, 100.0);
  REQUIRE(s.focus_share == Approx(0.723).margin(0.05));
  // step() never allocates.
  statistical_gaze_teacher t(1);
  teacher_input in;
  in.own_turn = true;
  s3gaze_test::alloc_guard g;
  float acc = 0;
  for (int k = 0; k < 10000; ++k) {
    in.s_since_turn_start = k * 0.01f;
    acc += t.step(in, 0.01).p_avert;
  }
  REQUIRE(g.count() == 0);
  REQUIRE(acc > 0.f);
}

TEST_CASE("gaze teacher without lookahead still averts at onsets", "[models][teacher]") {
  // Streaming use without s_until_turn_end / s_until_next_turn: cognitive aversions start
  // at the onset, there is no look-back; the onset dip must remain.
  labelled L = label_dialogues(6, 5150);
  // Re-label with the lookahead fields removed.
  std::vector<std::uint8_t> f2;
  statistical_gaze_teacher t(99);
  for (std::size_t k = 0; k < L.in.size(); ++k) {
    teacher_input in = L.in[k];
    in.s_until_turn_end = -1.f;
    in.s_until_next_turn = -1.f;
    in.turn_length_s = -1.f;
    if (k % 15000 == 0) t.reset(99 + k);
    f2.push_back(t.step(in, 1.0 / 25.0).averted ? 0 : 1);
  }
  L.focus = f2;
  const gaze_stats s = stats_of(L);
  const double pre = (s.onset[0] + s.onset[1] + s.onset[2]) / 3.0;
  const double dip = (s.onset[3] + s.onset[4]) / 2.0;
  REQUIRE(pre - dip > 0.04);
  REQUIRE(s.focus_share == Approx(0.72).margin(0.06));
}

TEST_CASE("head teacher: docs/calibration.md §5 statistics on synthetic speech", "[models][head_teacher]") {
  const double fps = 100.0, secs = 120.0;
  std::vector<speech_interval> a(2000), b(2000);
  std::vector<motion::head_stats> clips;
  for (int d = 0; d < 5; ++d) {
    std::size_t na = 0, nb = 0;
    REQUIRE(generate_dialogue_timing(secs, 700 + d, a, na, b, nb) == status::ok);
    const std::size_t n = static_cast<std::size_t>(secs * fps);
    std::vector<motion::prosody_frame> pr(n);
    motion::make_synthetic_prosody(span<const speech_interval>(a.data(), na),
                                   span<const speech_interval>(b.data(), nb), fps, 1700 + d,
                                   span<motion::prosody_frame>(pr));
    std::vector<ik::head_anglesf> h(n);
    REQUIRE(motion::run_head_teacher(pr, fps, 2700 + d, h) == status::ok);
    std::vector<float> e(n), scratch(3 * (n + 2));
    for (std::size_t k = 0; k < n; ++k) e[k] = pr[k].energy_db;
    motion::head_stats s;
    REQUIRE(motion::compute_head_stats(h, e, fps, scratch, s) == status::ok);
    clips.push_back(s);
  }
  const motion::head_stats m = s3gaze_test::median_head_stats(clips);
  INFO("sd " << m.sd_deg[0] << " " << m.sd_deg[1] << " " << m.sd_deg[2] << " speed " << m.speed_p50 << " "
             << m.speed_p90 << " " << m.speed_p99 << " t1e " << m.autocorr_1e_s << " r " << m.best_r << " lag "
             << m.best_lag_s);
  // §5 (tests/support/head_checks.hpp), with a tighter time scale for the teacher, 0.4-0.9 s
  // (§5: about 0.6 s), and a coupling of at least 0.15 with the head leading by 0.05-0.35 s.
  s3gaze_test::check_section5(m, 0.4, 0.9, 0.15);
  CHECK(m.best_lag_s > 0.05);
  CHECK(m.best_lag_s < 0.35);
}

TEST_CASE("head teacher: deterministic and quiet without speech", "[models][head_teacher]") {
  const std::size_t n = 3000;
  std::vector<motion::prosody_frame> pr(n);  // silence, nobody speaks
  std::vector<ik::head_anglesf> h1(n), h2(n);
  REQUIRE(motion::run_head_teacher(pr, 100.0, 5, h1) == status::ok);
  REQUIRE(motion::run_head_teacher(pr, 100.0, 5, h2) == status::ok);
  double mx = 0;
  for (std::size_t k = 0; k < n; ++k) {
    REQUIRE(h1[k].pitch == h2[k].pitch);
    REQUIRE(h1[k].yaw == h2[k].yaw);
    mx = std::max(mx, std::abs(rad2deg(double(h1[k].yaw))));
  }
  // Listening drift only: yaw stays within ~4 sd of the listening spread (1.9 deg).
  REQUIRE(mx < 8.0);
  REQUIRE(mx > 0.2);  // not frozen
  std::vector<ik::head_anglesf> bad(n - 1);
  REQUIRE(motion::run_head_teacher(pr, 100.0, 5, bad) == status::invalid_argument);
}

TEST_CASE("teacher_aversion_policy (experimental): the teacher from the planner's 134-value features", "[models][teacher]") {
  // Speech flags of synthetic dialogues -> the planner's turn timing (VAD-only, no transcript)
  // -> features [130..133] -> the policy.
  const double fps = 100.0, secs = 600.0;
  const std::size_t n = static_cast<std::size_t>(secs * fps);
  std::vector<speech_interval> a(4000), b(4000), ta(4000), tb(4000);
  std::vector<std::uint8_t> focus;
  std::vector<teacher_input> ins;
  std::vector<speech_interval> turns;
  std::vector<teacher_input> in(n);
  double offset = 0;
  for (int d = 0; d < 4; ++d) {
    std::size_t na = 0, nb = 0;
    REQUIRE(generate_dialogue_timing(secs, 8800 + d, a, na, b, nb) == status::ok);
    for (int side = 0; side < 2; ++side) {
      span<const speech_interval> own(side ? b.data() : a.data(), side ? nb : na);
      span<const speech_interval> par(side ? a.data() : b.data(), side ? na : nb);
      const std::size_t nto = segment_turns(own, par, ta), ntp = segment_turns(par, own, tb);
      REQUIRE(make_teacher_inputs(own, par, span<const speech_interval>(ta.data(), nto),
                                  span<const speech_interval>(tb.data(), ntp), fps, in) == status::ok);
      std::vector<std::uint8_t> fo(n), fp(n);
      for (std::size_t k = 0; k < n; ++k) {
        fo[k] = in[k].own_speaking;
        fp[k] = in[k].partner_speaking;
      }
      std::vector<turn_timing> tt(n);
      REQUIRE(compute_turn_timing(span<const std::uint8_t>(fo), span<const std::uint8_t>(fp),
                                  span<const interval>(), span<turn_timing>(tt)) == status::ok);
      teacher_aversion_policy pol;
      pol.reset(31 + d * 2 + side);
      float x[k_aversion_feature_count] = {};
      for (std::size_t k = 0; k < n; ++k) {
        x[aversion_feature::k_own_speaking] = tt[k].own_speaking ? 1.f : 0.f;
        x[aversion_feature::k_partner_speaking] = tt[k].partner_speaking ? 1.f : 0.f;
        x[aversion_feature::k_turn_elapsed] = tt[k].own_speaking ? tt[k].turn_elapsed_s : 0.f;
        x[aversion_feature::k_sentence_remaining] = tt[k].own_speaking ? tt[k].sentence_remaining_s : 0.f;
        const float p = pol(x);
        REQUIRE((p == 0.f || p == 1.f));
        focus.push_back(p > 0.5f ? 0 : 1);
        ins.push_back(in[k]);
      }
      for (std::size_t i = 0; i < nto; ++i) turns.push_back({ta[i].start_s + offset, ta[i].end_s + offset});
      offset += secs;
    }
  }
  std::vector<float> scratch(focus.size() / 2 + 2);
  gaze_stats s;
  REQUIRE(compute_gaze_stats(focus, ins, turns, fps, scratch, s) == status::ok);
  const double pre = (s.onset[0] + s.onset[1] + s.onset[2]) / 3.0;
  const double dip = (s.onset[3] + s.onset[4]) / 2.0;
  INFO("focus " << s.focus_share << " speaking " << s.focus_share_speaking << " listening "
                << s.focus_share_listening << " medians " << s.focus_median_s << " " << s.aversion_median_s
                << " onset pre " << pre << " dip " << dip);
  // NOT calibrated in this mode (measured: focus 0.63, speaking 0.61, listening 0.66, no
  // clear onset dip; docs/models.md). Only what holds is asserted: it averts and focuses in
  // plausible proportions, with bouts of human-like length.
  REQUIRE(s.focus_share > 0.5);
  REQUIRE(s.focus_share < 0.85);
  REQUIRE(s.n_aversion_bouts > 500);
  REQUIRE(s.focus_median_s > 1.0);
  REQUIRE(s.focus_median_s < 4.0);
  REQUIRE(s.aversion_median_s > 0.5);
  REQUIRE(s.aversion_median_s < 2.0);
  (void)pre;
  (void)dip;
}
