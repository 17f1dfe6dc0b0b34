// SPDX-License-Identifier: MIT
// Pitch and intensity against Praat 6.3.07; voice activity against the dialogue's turns.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "audio_test_util.hpp"
#include <s3gaze/core/rng.hpp>

using namespace s3gaze;

namespace {

struct pitch_stats {
  std::size_t frames = 0, both_voiced = 0, agree = 0, gross = 0;
  double median_rel = 0, r_intensity = 0;
};

pitch_stats pitch_vs_praat(const std::string& name) {
  const auto x = audio_test::load_wav(name + ".wav");
  REQUIRE(!x.empty());
  const auto grid = audio_test::load_grid(name + ".grid.csv");
  REQUIRE(!grid.empty());
  const auto fr = audio_test::extract<>(x);
  REQUIRE(!fr.empty());
  pitch_stats s;
  std::vector<double> rel;
  std::vector<double> ia, ib;
  const std::size_t n = std::min(fr.size(), grid.size());
  REQUIRE(n + 2 >= grid.size());
  for (std::size_t k = 0; k < n; ++k) {
    REQUIRE(std::abs(grid[k].t - (0.0125 + 0.01 * k)) < 1e-5);
    ++s.frames;
    const bool v = fr[k].voiced;
    if (v == grid[k].voiced) ++s.agree;
    if (v && grid[k].voiced) {
      ++s.both_voiced;
      const double e = std::abs(fr[k].f0_hz - grid[k].f0) / grid[k].f0;
      rel.push_back(e);
      if (e > 0.2) ++s.gross;
      if (std::isfinite(grid[k].intensity)) {
        ia.push_back(fr[k].energy_db);
        ib.push_back(grid[k].intensity);
      }
    }
  }
  REQUIRE(!rel.empty());
  std::sort(rel.begin(), rel.end());
  s.median_rel = rel[rel.size() / 2];
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < ia.size(); ++i) ma += ia[i], mb += ib[i];
  ma /= ia.size();
  mb /= ib.size();
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < ia.size(); ++i) {
    sab += (ia[i] - ma) * (ib[i] - mb);
    saa += (ia[i] - ma) * (ia[i] - ma);
    sbb += (ib[i] - mb) * (ib[i] - mb);
  }
  s.r_intensity = sab / std::sqrt(saa * sbb);
  return s;
}

}  // namespace

// Criteria of the issue, per file: voicing agreement >= 90% of frames; on frames both call
// voiced, median relative F0 error <= 2% and gross errors (> 20%) <= 3% of those frames;
// intensity r >= 0.95 against Praat's on voiced frames.
TEST_CASE("pitch and intensity agree with Praat", "[audio][pitch]") {
  const char* names[] = {"utt_hello_enus", "utt_counting_enus", "utt_news_enus_m3", "utt_tomorrow_en_f3",
                         "dialogue_speakerA", "dialogue_speakerB", "dialogue_mix"};
  for (const char* n : names) {
    SECTION(n) {
      const auto s = pitch_vs_praat(n);
      const double agree = double(s.agree) / s.frames;
      const double gross = double(s.gross) / s.both_voiced;
      INFO(n << ": voicing agreement " << agree << ", median rel F0 error " << s.median_rel
             << ", gross " << gross << " (" << s.both_voiced << " both-voiced frames), intensity r "
             << s.r_intensity);
      CHECK(agree >= 0.90);
      CHECK(s.median_rel <= 0.02);
      CHECK(gross <= 0.03);
      CHECK(s.r_intensity >= 0.95);
    }
  }
}

namespace {

std::vector<bool> speech_flags(const std::vector<float>& x) {
  const auto fr = audio_test::extract<>(x);
  std::vector<bool> s(fr.size());
  for (std::size_t k = 0; k < fr.size(); ++k) s[k] = fr[k].speech;
  return s;
}

double frame_time(std::size_t k) { return 0.0125 + 0.01 * double(k); }

std::vector<bool> turn_mask(const std::vector<audio_test::turn>& turns, char who, std::size_t n) {
  std::vector<bool> m(n, false);
  for (std::size_t k = 0; k < n; ++k)
    for (const auto& t : turns)
      if (t.speaker == who && frame_time(k) >= t.start_s && frame_time(k) < t.end_s) m[k] = true;
  return m;
}

double agreement(const std::vector<bool>& a, const std::vector<bool>& b) {
  std::size_t same = 0;
  for (std::size_t k = 0; k < a.size(); ++k) same += a[k] == b[k] ? 1 : 0;
  return double(same) / double(a.size());
}

// Speech segments as [onset, offset] times: onset = start of the first speech frame's hop
// (centre - 5 ms), offset = end of the last one (centre + 5 ms).
std::vector<std::pair<double, double>> segments(const std::vector<bool>& s) {
  std::vector<std::pair<double, double>> seg;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (s[k] && (k == 0 || !s[k - 1])) seg.push_back({frame_time(k) - 0.005, 0.0});
    if (s[k] && (k + 1 == s.size() || !s[k + 1])) seg.back().second = frame_time(k) + 0.005;
  }
  return seg;
}

double power_in_turns(const std::vector<float>& x, const std::vector<audio_test::turn>& turns, char who) {
  double p = 0;
  std::size_t n = 0;
  for (const auto& t : turns) {
    if (t.speaker != who) continue;
    for (std::size_t i = std::size_t(t.start_s * 16000); i < std::size_t(t.end_s * 16000) && i < x.size(); ++i) {
      p += double(x[i]) * x[i];
      ++n;
    }
  }
  return p / double(n);
}

}  // namespace

// The turn table's end times include espeak's end-of-utterance pause (220-350 ms of exact
// zeros or a decaying tail below -60 dBFS, checked below), which no detector can hear;
// offsets are therefore judged against the audible end of each turn (its last sample with
// |x| >= 1e-3, i.e. -60 dBFS, 33 LSB of int16), onsets against the table.
TEST_CASE("voice activity finds every turn's onset and offset within 50 ms", "[audio][vad]") {
  const auto turns = audio_test::load_turns();
  REQUIRE(turns.size() == 5);
  for (char who : {'A', 'B'}) {
    const auto x = audio_test::load_wav(std::string("dialogue_speaker") + who + ".wav");
    REQUIRE(!x.empty());
    const auto s = speech_flags(x);
    const auto seg = segments(s);
    std::vector<bool> truth(s.size(), false);
    std::size_t n_turns = 0;
    for (const auto& t : turns) {
      if (t.speaker != who) continue;
      ++n_turns;
      // audible extent: first and last samples with |x| >= 1e-3 inside the turn
      std::size_t i0 = std::size_t(t.start_s * 16000), i1 = std::min(x.size(), std::size_t(t.end_s * 16000));
      std::size_t first = i1, last = i0;
      for (std::size_t i = i0; i < i1; ++i)
        if (std::abs(x[i]) >= 1e-3f) {
          first = std::min(first, i);
          last = i;
        }
      REQUIRE(first < last);
      const double a_on = first / 16000.0, a_off = (last + 1) / 16000.0;
      CHECK(t.end_s - a_off > 0.2);  // the silent tail in the table
      for (std::size_t k = 0; k < s.size(); ++k)
        if (frame_time(k) >= a_on && frame_time(k) < a_off) truth[k] = true;
      double on = 1e9, off = 1e9;
      for (const auto& g : seg) {
        if (std::abs(g.first - t.start_s) < std::abs(on)) on = g.first - t.start_s;
        if (std::abs(g.second - a_off) < std::abs(off)) off = g.second - a_off;
      }
      INFO("speaker " << who << " turn " << t.start_s << "-" << t.end_s << " (acoustic " << a_on << "-"
                      << a_off << "): onset error " << on << " s, offset error " << off << " s");
      CHECK(std::abs(on) <= 0.05);
      CHECK(std::abs(off) <= 0.05);
    }
    CHECK(n_turns > 0);
    // Every segment lies inside one of this speaker's turns (nothing outside is speech).
    for (const auto& g : seg) {
      bool inside = false;
      for (const auto& t : turns)
        if (t.speaker == who && g.first >= t.start_s - 0.05 && g.second <= t.end_s + 0.05) inside = true;
      INFO("segment " << g.first << "-" << g.second);
      CHECK(inside);
    }
    INFO("speaker " << who << ": " << seg.size() << " segments, frame agreement with the acoustic turns "
                    << agreement(s, truth));
    CHECK(agreement(s, truth) >= 0.95);
  }
}

// White noise at 20 dB SNR (against the speaker's power inside their own turns, the
// stricter reference) and the other speaker's track bled in at -20 dB (x 0.1).
TEST_CASE("voice activity is robust to 20 dB SNR noise and -20 dB bleed", "[audio][vad]") {
  const auto turns = audio_test::load_turns();
  REQUIRE(turns.size() == 5);
  const auto a = audio_test::load_wav("dialogue_speakerA.wav");
  const auto b = audio_test::load_wav("dialogue_speakerB.wav");
  REQUIRE(!a.empty());
  REQUIRE(a.size() == b.size());
  for (char who : {'A', 'B'}) {
    const auto& self = who == 'A' ? a : b;
    const auto& other = who == 'A' ? b : a;
    const double p = power_in_turns(self, turns, who);
    REQUIRE(p > 0);
    const double sd = std::sqrt(p / 100.0);
    s3gaze::rng r(who == 'A' ? 11 : 12);
    std::vector<float> noisy(self.size());
    for (std::size_t i = 0; i < self.size(); ++i)
      noisy[i] = static_cast<float>(self[i] + 0.1 * other[i] + r.normal(0.0, sd));
    const auto clean = speech_flags(self);
    const auto got = speech_flags(noisy);
    REQUIRE(got.size() == clean.size());
    const double agree = agreement(got, clean);
    const double agree_truth = agreement(got, turn_mask(turns, who, got.size()));
    INFO("speaker " << who << ": agreement with the clean segmentation " << agree
                    << ", with the turns " << agree_truth);
    CHECK(agree >= 0.95);
    CHECK(agree_truth >= 0.85);  // the turn table includes ~350 ms silent tails (see above)
  }
}
