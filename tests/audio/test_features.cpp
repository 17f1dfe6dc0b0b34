// SPDX-License-Identifier: MIT
// Feature parity with python_speech_features, streaming bit-identity, allocation counting.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>

#include "audio_test_util.hpp"
#include "support/alloc_counter.hpp"
#include <s3gaze/core/rng.hpp>

using namespace s3gaze;
using audio::feature_frame;

namespace {

struct parity_stats {
  double mfcc = 0, logfbank = 0, ssc_rel = 0;
};

template <class P>
parity_stats compare(const std::string& wav, const std::string& ref) {
  const auto x = audio_test::load_wav(wav);
  REQUIRE(!x.empty());
  const auto j = audio_test::load_json(ref);
  REQUIRE(j.is_object());
  REQUIRE(j.contains("mfcc"));
  const auto& mf = j["mfcc"];
  const auto& lf = j["logfbank"];
  const auto& ss = j["ssc"];
  REQUIRE(mf.size() > 0);
  REQUIRE(j["num_samples"].get<std::size_t>() == x.size());
  const auto fr = audio_test::extract<P>(x);
  REQUIRE(fr.size() == mf.size());
  REQUIRE(lf.size() == fr.size());
  REQUIRE(ss.size() == fr.size());
  parity_stats st;
  for (std::size_t k = 0; k < fr.size(); ++k) {
    REQUIRE(mf[k].size() == 13);
    REQUIRE(lf[k].size() == 26);
    REQUIRE(ss[k].size() == 26);
    for (int i = 0; i < 13; ++i)
      st.mfcc = std::max(st.mfcc, std::abs(double(fr[k].mfcc[i]) - mf[k][i].get<double>()));
    for (int i = 0; i < 26; ++i) {
      st.logfbank = std::max(st.logfbank, std::abs(double(fr[k].logfbank[i]) - lf[k][i].get<double>()));
      const double r = ss[k][i].get<double>();
      st.ssc_rel = std::max(st.ssc_rel, std::abs(double(fr[k].ssc[i]) - r) / std::abs(r));
    }
  }
  return st;
}

}  // namespace

TEST_CASE("psf filterbank bins match the reference", "[audio][mfcc]") {
  int b[28];
  audio::psf_bins<26>(512, 16000.0, 0.0, 8000.0, b);
  const int ref[28] = {0, 2, 4, 7, 10, 13, 16, 20, 24, 29, 34, 40, 46, 53,
                       60, 68, 77, 87, 97, 109, 122, 136, 152, 169, 188, 209, 231, 256};
  for (int i = 0; i < 28; ++i) CHECK(b[i] == ref[i]);
}

TEST_CASE("det_logf is accurate", "[audio][dsp]") {
  double worst = 0;
  for (double x = 1e-30; x < 1e30; x *= 1.0137) {
    const float xf = static_cast<float>(x);
    const double e = std::abs(double(audio::det_logf(xf)) - std::log(double(xf)));
    worst = std::max(worst, e / std::max(1.0, std::abs(std::log(double(xf)))));
  }
  CHECK(worst < 3e-7);  // ~2 ulp relative (absolute below |ln x| = 1)
  CHECK(std::abs(audio::det_logf(2.220446049250313e-16f) - (-36.04365338911715)) < 1e-5);
}

TEST_CASE("real FFT matches a float64 DFT", "[audio][fft]") {
  static audio::real_fft<512> fft;
  float x[512], re[257], im[257];
  s3gaze::rng r(7);
  for (float& v : x) v = static_cast<float>(r.uniform(-1.0, 1.0));
  fft.forward(x, re, im);
  double worst = 0, peak = 0;
  for (int k = 0; k <= 256; ++k) {
    double sr = 0, si = 0;
    for (int n = 0; n < 512; ++n) {
      sr += x[n] * std::cos(2 * 3.14159265358979323846 * k * n / 512);
      si -= x[n] * std::sin(2 * 3.14159265358979323846 * k * n / 512);
    }
    worst = std::max(worst, std::hypot(re[k] - sr, im[k] - si));
    peak = std::max(peak, std::hypot(sr, si));
  }
  // float32: error grows like log2(N) ulps of the largest value.
  CHECK(worst < 1e-5 * peak);
}

// Tolerances from the issue: mfcc and logfbank within 1e-3 absolute, ssc within 1e-3
// relative, on every frame (digital silence included).
TEST_CASE("mfcc, logfbank, ssc match python_speech_features on every reference WAV",
          "[audio][mfcc][parity]") {
  const char* names[] = {"utt_hello_enus", "utt_counting_enus", "utt_news_enus_m3", "utt_tomorrow_en_f3",
                         "dialogue_speakerA", "dialogue_speakerB", "dialogue_mix"};
  for (const char* n : names) {
    SECTION(n) {
      const auto st = compare<audio::default_features>(std::string(n) + ".wav", std::string(n) + ".psf.json");
      INFO(n << ": max |d mfcc| " << st.mfcc << ", max |d logfbank| " << st.logfbank
             << ", max rel d ssc " << st.ssc_rel);
      CHECK(st.mfcc < 1e-3);
      CHECK(st.logfbank < 1e-3);
      CHECK(st.ssc_rel < 1e-3);
    }
  }
}

TEST_CASE("float-scale policy matches psf on samples in [-1, 1]", "[audio][mfcc][parity]") {
  const auto st = compare<audio::float_scale_features>("utt_hello_enus.wav", "utt_hello_enus.psf_floatscale.json");
  INFO("mfcc " << st.mfcc << " logfbank " << st.logfbank << " ssc " << st.ssc_rel);
  CHECK(st.mfcc < 1e-3);
  CHECK(st.logfbank < 1e-3);
  CHECK(st.ssc_rel < 1e-3);
}

TEST_CASE("digital silence gives psf's constants", "[audio][mfcc]") {
  std::vector<float> z(16000, 0.0f);
  const auto fr = audio_test::extract<>(z);
  REQUIRE(fr.size() == audio::feature_extractor<>::frame_count(z.size()));
  for (const auto& f : fr) {
    for (float v : f.logfbank) CHECK(std::abs(v - (-36.04365338911715)) < 1e-4);
    CHECK(std::abs(f.ssc[0] - 63.49) < 0.01);
    CHECK_FALSE(f.speech);
    CHECK_FALSE(f.voiced);
    CHECK(f.energy_db < -6.0f);
  }
}

namespace {
bool same_bits(const feature_frame& a, const feature_frame& b) {
  return std::memcmp(a.mfcc, b.mfcc, sizeof a.mfcc) == 0 &&
         std::memcmp(a.logfbank, b.logfbank, sizeof a.logfbank) == 0 &&
         std::memcmp(a.ssc, b.ssc, sizeof a.ssc) == 0 && std::memcmp(a.mel, b.mel, sizeof a.mel) == 0 &&
         std::memcmp(&a.energy_db, &b.energy_db, 4) == 0 && std::memcmp(&a.f0_hz, &b.f0_hz, 4) == 0 &&
         std::memcmp(&a.periodicity, &b.periodicity, 4) == 0 && a.voiced == b.voiced &&
         a.speech == b.speech && a.index == b.index;
}
}  // namespace

TEST_CASE("streaming in blocks of 1, 7, 160, 4096 is bit-identical to the offline run",
          "[audio][streaming]") {
  const auto x = audio_test::load_wav("utt_tomorrow_en_f3.wav");
  REQUIRE(!x.empty());
  const auto ref = audio_test::extract<>(x);
  REQUIRE(ref.size() == audio::feature_extractor<>::frame_count(x.size()));
  static audio::feature_extractor<> fx;
  for (std::size_t block : {std::size_t(1), std::size_t(7), std::size_t(160), std::size_t(4096)}) {
    fx.reset();
    std::vector<feature_frame> got;
    feature_frame f;
    for (std::size_t pos = 0; pos < x.size();) {
      const std::size_t n = std::min(block, x.size() - pos);
      const std::size_t took = fx.push(span<const float>(x.data() + pos, n));
      REQUIRE(took == n);
      pos += took;
      while (fx.pull(f)) got.push_back(f);
    }
    fx.finish();
    while (fx.pull(f)) got.push_back(f);
    INFO("block " << block);
    REQUIRE(got.size() == ref.size());
    std::size_t diff = 0;
    for (std::size_t k = 0; k < got.size(); ++k) diff += same_bits(got[k], ref[k]) ? 0 : 1;
    CHECK(diff == 0);
  }
}

TEST_CASE("latency: frame k is released once 160k + k_latency_samples samples are in",
          "[audio][streaming]") {
  using fx_t = audio::feature_extractor<>;
  static fx_t fx;
  fx.reset();
  std::vector<float> x(20000, 0.0f);
  feature_frame f;
  std::int64_t released = 0;
  for (std::size_t n = 0; n < x.size(); ++n) {
    fx.push(span<const float>(&x[n], 1));
    while (fx.pull(f)) {
      CHECK(f.index == released);
      // pushed n + 1 samples: release happens exactly when 160 k + latency is reached
      CHECK(std::int64_t(n + 1) == 160 * f.index + fx_t::k_latency_samples);
      ++released;
    }
  }
  CHECK(released > 0);
}

TEST_CASE("streaming extraction allocates nothing after set-up", "[audio][alloc]") {
  const auto x = audio_test::load_wav("utt_hello_enus.wav");
  REQUIRE(!x.empty());
  static audio::feature_extractor<> fx;
  fx.init();
  feature_frame f;
  long long frames = 0;
  {
    s3gaze_test::alloc_guard g;
    for (std::size_t pos = 0; pos < x.size(); pos += 7) {
      fx.push(span<const float>(x.data() + pos, std::min<std::size_t>(7, x.size() - pos)));
      while (fx.pull(f)) ++frames;
    }
    fx.finish();
    while (fx.pull(f)) ++frames;
    fx.reset();
    REQUIRE(g.count() == 0);
  }
  CHECK(frames == static_cast<long long>(audio::feature_extractor<>::frame_count(x.size())));
}

TEST_CASE("non-finite input samples are zeroed and counted", "[audio][streaming]") {
  static audio::feature_extractor<> fx;
  fx.reset();
  std::vector<float> x(1000, 0.1f);
  x[10] = std::nanf("");
  x[20] = INFINITY;
  fx.push(span<const float>(x));
  CHECK(fx.non_finite_samples() == 2);
  fx.finish();
  feature_frame f;
  while (fx.pull(f))
    for (float v : f.mfcc) CHECK(std::isfinite(v));
}

namespace {
struct no_pitch_policy : audio::features_defaults {
  static constexpr bool pitch = false;
  static constexpr bool vad = false;
};
}  // namespace

// Regression: with pitch = false the decimator never advanced and held back the ring, so
// run() stopped taking samples once the ring was full and looped for ever.
TEST_CASE("a policy without pitch runs through a long signal", "[audio][streaming]") {
  const auto x = audio_test::load_wav("utt_tomorrow_en_f3.wav");
  REQUIRE(!x.empty());
  std::vector<float> y;
  while (y.size() < 4 * audio::feature_extractor<no_pitch_policy>::k_ring) y.insert(y.end(), x.begin(), x.end());
  static audio::feature_extractor<no_pitch_policy> fx;
  std::vector<feature_frame> out(fx.frame_count(y.size()));
  REQUIRE(fx.run(span<const float>(y), span<feature_frame>(out)) == out.size());
  // The psf features do not depend on the pitch switch.
  const auto ref = audio_test::extract<>(y);
  REQUIRE(ref.size() == out.size());
  for (std::size_t k = 0; k < out.size(); k += 97) {
    CHECK(std::memcmp(out[k].mfcc, ref[k].mfcc, sizeof out[k].mfcc) == 0);
    CHECK(std::memcmp(out[k].mel, ref[k].mel, sizeof out[k].mel) == 0);
    CHECK_FALSE(out[k].voiced);
  }
}
