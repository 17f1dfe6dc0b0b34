// SPDX-License-Identifier: MIT
// Tests of the rhythmic head controller (with small random weights: realism is the
// default-models issue's job) and of listener nods.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include <s3gaze/core/rng.hpp>
#include <s3gaze/motion/rhythmic_head.hpp>

#include "support/alloc_counter.hpp"

using namespace s3gaze;
using namespace s3gaze::motion;

namespace {
constexpr std::size_t L = rhythmic_head<>::k_latency_frames;  // frames of streaming latency

// Random fp32 weights for every tensor of the model, each 64-byte aligned.
struct random_weights {
  std::vector<float> buf;
  net::weight_table table;
  random_weights(double scale, std::uint64_t seed) {
    std::size_t total = 16;
    for (std::size_t i = 0; i < rhythm_net::k_tensors; ++i) total += rhythm_net::tensor_size(i) + 16;
    buf.assign(total, 0.0f);
    rng r(seed);
    float* p = buf.data();
    for (std::size_t i = 0; i < rhythm_net::k_tensors; ++i) {
      while (reinterpret_cast<std::uintptr_t>(p) % 64 != 0) ++p;
      const std::size_t n = rhythm_net::tensor_size(i);
      for (std::size_t k = 0; k < n; ++k) p[k] = static_cast<float>(r.uniform(-scale, scale));
      table.tensors[i] = p;
      table.sizes[i] = n;
      p += n;
    }
    table.count = rhythm_net::k_tensors;
    table.storage = net::storage_kind::fp32;
  }
};

struct fake_frame {  // the fields build_rhythm_features reads (audio::feature_frame has them)
  float mel[64];
  float energy_db;
  float f0_hz;
  bool voiced;
  bool speech;
};

std::vector<float> synthetic_features(std::size_t frames, std::uint64_t seed) {
  rng r(seed);
  rhythm_feature_state state;
  std::vector<float> x(frames * k_rhythm_features);
  for (std::size_t t = 0; t < frames; ++t) {
    fake_frame f;
    const bool speech = std::fmod(t * 0.01, 3.0) < 2.0;  // 2 s talk, 1 s pause
    for (float& m : f.mel) m = static_cast<float>(r.normal(speech ? -2.0 : -8.0, 1.0));
    f.energy_db = static_cast<float>(speech ? r.normal(-25, 5) : r.normal(-60, 3));
    f.voiced = speech && r.bernoulli(0.7);
    f.f0_hz = f.voiced ? static_cast<float>(r.uniform(90, 220)) : 0.0f;
    f.speech = speech;
    transcript_cues c;
    c.word_onset = (speech && t % 30 == 0) ? 1.0f : 0.0f;
    c.sentence_position = speech ? static_cast<float>(std::fmod(t * 0.01, 3.0) / 2.0) : 0.0f;
    c.words_per_s = speech ? 3.0f : 0.0f;
    build_rhythm_features(f, c, rhythm_norm{}, state, x.data() + t * k_rhythm_features);
  }
  return x;
}
}  // namespace

TEST_CASE("rhythm feature vector layout", "[motion][rhythm]") {
  static_assert(k_rhythm_features == 73, "documented layout");
  fake_frame f{};
  for (int i = 0; i < 64; ++i) f.mel[i] = static_cast<float>(i);
  f.energy_db = -20.0f;
  f.f0_hz = 200.0f;
  f.voiced = true;
  f.speech = true;
  transcript_cues c{1.0f, 0.5f, 2.0f};
  rhythm_feature_state state;
  float x[k_rhythm_features];
  build_rhythm_features(f, c, rhythm_norm{}, state, x);
  CHECK(x[rhythm_index::mel + 10] == 10.0f);
  CHECK(x[rhythm_index::energy_db] == -20.0f);
  CHECK(x[rhythm_index::log_f0] == Approx(std::log(2.0)));
  CHECK(x[rhythm_index::voiced] == 1.0f);
  CHECK(x[rhythm_index::speech] == 1.0f);
  CHECK(x[rhythm_index::word_onset] == 1.0f);
  CHECK(x[rhythm_index::sentence_position] == 0.5f);
  CHECK(x[rhythm_index::speaking_rate] == 0.5f);
  // the first voiced speech frame sets both references: 0 st, 0 dB
  CHECK(x[rhythm_index::f0_semitones] == 0.0f);
  CHECK(x[rhythm_index::energy_re_level] == 0.0f);
  // an octave up and 10 dB louder: the references move by one frame's rate only
  f.f0_hz = 400.0f;
  f.energy_db = -10.0f;
  build_rhythm_features(f, c, rhythm_norm{}, state, x);
  const double rate = 1.0 - std::exp(-0.01);  // 1 s of voicing at 100 frames per second
  CHECK(x[rhythm_index::f0_semitones] == Approx(12.0 * (1.0 - rate)).epsilon(1e-6));
  CHECK(x[rhythm_index::energy_re_level] == Approx(10.0 * (1.0 - 1.0 / 200.0)).epsilon(1e-6));
  // clipped at +-12 st and +-24 dB
  f.f0_hz = 3200.0f;
  f.energy_db = 40.0f;
  build_rhythm_features(f, c, rhythm_norm{}, state, x);
  CHECK(x[rhythm_index::f0_semitones] == 12.0f);
  CHECK(x[rhythm_index::energy_re_level] == 24.0f);
  f.voiced = false;
  f.speech = false;
  f.energy_db = std::nanf("");
  build_rhythm_features(f, transcript_cues{}, rhythm_norm{}, state, x);
  CHECK(x[rhythm_index::log_f0] == 0.0f);
  CHECK(x[rhythm_index::energy_db] == 0.0f);
  CHECK(x[rhythm_index::speaking_rate] == 0.0f);
  CHECK(x[rhythm_index::f0_semitones] == 0.0f);     // unvoiced
  CHECK(x[rhythm_index::energy_re_level] == 0.0f);  // not speech
  // a new stream: reset() forgets the references
  state.reset();
  f.voiced = true;
  f.speech = true;
  f.f0_hz = 100.0f;
  f.energy_db = -30.0f;
  build_rhythm_features(f, transcript_cues{}, rhythm_norm{}, state, x);
  CHECK(x[rhythm_index::f0_semitones] == 0.0f);
  CHECK(x[rhythm_index::energy_re_level] == 0.0f);
}

TEST_CASE("rhythmic head streams with the stated latency, output finite and bounded", "[motion][rhythm]") {
  STATIC_REQUIRE(rhythmic_head<>::k_latency_frames == 16);
  STATIC_REQUIRE(rhythmic_head<>::k_latency_s <= 0.3);
  const random_weights w(0.15, 1);
  rhythmic_head<> h;
  CHECK_FALSE(h.ready());
  REQUIRE(h.net().bind(w.table) == status::ok);
  REQUIRE(h.ready());
  const std::size_t frames = 1000;  // 10 s (kept short: the aarch64 CI runs this under qemu)
  const std::vector<float> x = synthetic_features(frames, 2);
  std::vector<ik::head_angles> streamed;
  std::size_t first_out = 0;
  for (std::size_t t = 0; t < frames; ++t) {
    ik::head_angles d;
    if (h.push(x.data() + t * k_rhythm_features, d)) {
      if (streamed.empty()) first_out = t;
      streamed.push_back(d);
    }
  }
  // the output of frame t arrives with frame t + 16 (160 ms at 100 frames/s), then every frame
  CHECK(first_out == L);
  REQUIRE(streamed.size() == frames - L);
  std::vector<ik::head_angles> tail(L);
  REQUIRE(h.flush(span<ik::head_angles>(tail)) == L);
  double spread = 0.0;
  for (const auto& d : streamed) {
    REQUIRE(std::isfinite(d.pitch));
    REQUIRE(std::isfinite(d.yaw));
    REQUIRE(std::isfinite(d.roll));
    REQUIRE(std::fabs(d.pitch) <= h.params.max_abs[0]);
    REQUIRE(std::fabs(d.yaw) <= h.params.max_abs[1]);
    REQUIRE(std::fabs(d.roll) <= h.params.max_abs[2]);
    spread += std::fabs(d.pitch - streamed[0].pitch);
  }
  CHECK(spread > 0.0);  // the output depends on the input (not a constant)

  // offline == streamed + flush, bit for bit
  std::vector<ik::head_angles> off(frames);
  REQUIRE(h.process_offline(span<const float>(x), span<ik::head_angles>(off)) == status::ok);
  for (std::size_t t = 0; t < streamed.size(); ++t) {
    REQUIRE(off[t].pitch == streamed[t].pitch);
    REQUIRE(off[t].yaw == streamed[t].yaw);
    REQUIRE(off[t].roll == streamed[t].roll);
  }
  for (std::size_t k = 0; k < L; ++k) REQUIRE(off[frames - L + k].yaw == tail[k].yaw);
}

TEST_CASE("rhythmic head: bounded lookahead, safe with wild weights and inputs, no allocation",
          "[motion][rhythm]") {
  const random_weights w(0.2, 3);
  const std::size_t frames = 400;
  std::vector<float> a = synthetic_features(frames, 4), b = a;
  const std::size_t cut = 250;  // inputs differ from frame 250 on
  rng r(9);
  for (std::size_t i = cut * k_rhythm_features; i < b.size(); ++i) b[i] += static_cast<float>(r.normal(0, 3));
  rhythmic_head<> ha, hb;
  REQUIRE(ha.net().bind(w.table) == status::ok);
  REQUIRE(hb.net().bind(w.table) == status::ok);
  std::vector<ik::head_angles> oa(frames), ob(frames);
  REQUIRE(ha.process_offline(span<const float>(a), span<ik::head_angles>(oa)) == status::ok);
  REQUIRE(hb.process_offline(span<const float>(b), span<ik::head_angles>(ob)) == status::ok);
  // frame t depends only on inputs up to t + L: frames before cut - L are untouched
  for (std::size_t t = 0; t + L < cut; ++t) {
    REQUIRE(oa[t].pitch == ob[t].pitch);
    REQUIRE(oa[t].yaw == ob[t].yaw);
    REQUIRE(oa[t].roll == ob[t].roll);
  }
  bool differs = false;
  for (std::size_t t = cut - L; t < frames; ++t) differs = differs || (oa[t].yaw != ob[t].yaw);
  CHECK(differs);

  // large weights and NaN / huge inputs: still finite and within the bounds
  const random_weights big(3.0, 5);
  rhythmic_head<> hw;
  REQUIRE(hw.net().bind(big.table) == status::ok);
  std::vector<float> wild = synthetic_features(200, 6);
  for (std::size_t i = 0; i < wild.size(); i += 7) wild[i] = (i % 2) ? std::nanf("") : 1e30f;
  std::vector<ik::head_angles> ow(200);
  REQUIRE(hw.process_offline(span<const float>(wild), span<ik::head_angles>(ow)) == status::ok);
  for (const auto& d : ow) {
    REQUIRE(std::isfinite(d.pitch));
    REQUIRE(std::isfinite(d.yaw));
    REQUIRE(std::fabs(d.pitch) <= hw.params.max_abs[0]);
    REQUIRE(std::fabs(d.yaw) <= hw.params.max_abs[1]);
    REQUIRE(std::fabs(d.roll) <= hw.params.max_abs[2]);
  }

  // full-context offline form: finite, bounded, deterministic, and different from streaming
  {
    std::vector<float> ws_raw(rhythmic_head<>::full_context_workspace_floats(frames) + 16);
    float* ws = ws_raw.data();
    while (reinterpret_cast<std::uintptr_t>(ws) % 64 != 0) ++ws;
    span<float> wsp(ws, rhythmic_head<>::full_context_workspace_floats(frames));
    std::vector<ik::head_angles> f1(frames), f2(frames);
    REQUIRE(ha.process_full_context(span<const float>(a), span<ik::head_angles>(f1), wsp) == status::ok);
    REQUIRE(ha.process_full_context(span<const float>(a), span<ik::head_angles>(f2), wsp) == status::ok);
    bool other = false;
    for (std::size_t t = 0; t < frames; ++t) {
      REQUIRE(std::isfinite(f1[t].yaw));
      REQUIRE(std::fabs(f1[t].yaw) <= ha.params.max_abs[1]);
      REQUIRE(f1[t].pitch == f2[t].pitch);
      other = other || (f1[t].pitch != oa[t].pitch);
    }
    CHECK(other);
    CHECK(ha.process_full_context(span<const float>(a), span<ik::head_angles>(f1), wsp.first(10)) ==
          status::invalid_argument);
  }
  // streaming push does not allocate
  ha.reset();
  {
    s3gaze_test::alloc_guard g;
    ik::head_angles d;
    for (std::size_t t = 0; t < frames; ++t) (void)ha.push(a.data() + t * k_rhythm_features, d);
    REQUIRE(g.count() == 0);
  }
  // unbound: no output, a clear status
  rhythmic_head<> none;
  ik::head_angles d;
  CHECK_FALSE(none.push(a.data(), d));
  CHECK(none.process_offline(span<const float>(a), span<ik::head_angles>(oa)) == status::not_initialized);
}

TEST_CASE("listener nods at the partner's pauses", "[motion][rhythm]") {
  listener_nods n;
  n.reset(42);
  int nods = 0, nod_frames = 0;
  double max_amp = 0.0;
  const int frames = 100 * 300;  // 5 min: partner talks 2.5 s, pauses 1.5 s
  double pause_start = -1.0;
  bool prev = false, prev_nodding = false;
  for (int k = 0; k < frames; ++k) {
    const double t = k * 0.01;
    const bool partner = std::fmod(t, 4.0) < 2.5;
    if (prev && !partner) pause_start = t;
    prev = partner;
    const ik::head_angles d = n.step(false, partner);
    REQUIRE(d.pitch >= 0.0);  // a nod goes down and back
    REQUIRE(d.yaw == 0.0);
    const bool nodding = d.pitch > 0.0;
    if (nodding && !prev_nodding) {
      ++nods;
      const double delay = t - pause_start;
      INFO("nod at " << t << " s, " << delay << " s after the pause began");
      REQUIRE(delay >= 0.14);
      REQUIRE(delay <= 0.37);
    }
    if (nodding) ++nod_frames;
    prev_nodding = nodding;
    max_amp = std::max(max_amp, d.pitch);
  }
  INFO("nods " << nods << " in 75 pauses, max amplitude " << rad2deg(max_amp) << " deg");
  CHECK(nods >= 20);  // p = 0.5 per pause, 75 pauses
  CHECK(nods <= 55);
  CHECK(rad2deg(max_amp) <= 7.0 + 1e-9);
  CHECK(rad2deg(max_amp) >= 2.0);
  CHECK(nods == n.count());
  // no nods while the agent itself speaks
  listener_nods s;
  s.reset(42);
  for (int k = 0; k < frames; ++k) {
    const double t = k * 0.01;
    REQUIRE(s.step(true, std::fmod(t, 4.0) < 2.5).pitch == 0.0);
  }
  CHECK(s.count() == 0);
}

TEST_CASE("listener nods: a pause is a silence of cue_s, shorter gaps join the partner's speech", "[motion][rhythm]") {
  listener_nod_params p;
  p.cue_s = 0.2;
  p.p_nod = 1.0;
  p.min_turn_s = 0.7;
  p.delay_min_s = 0.2;
  p.delay_max_s = 0.4;
  p.refractory_s = 0.8;
  // Every 4 s: the partner speaks 0.6 s, a 0.1 s gap, 1.8 s more, then pauses 1.5 s. The gap is
  // no pause (and does not cut the 0.6 s of speech from the rest: no pause would count
  // otherwise until 0.7 s of speech); each long pause gets exactly one nod.
  listener_nods n;
  n.reset(7, 100.0, p);
  int nods = 0;
  bool prev_nodding = false;
  for (int k = 0; k < 100 * 300; ++k) {
    const double t = k * 0.01, ph = std::fmod(t, 4.0);
    const bool partner = (ph < 0.6 - 1e-9) || (ph >= 0.7 - 1e-9 && ph < 2.5 - 1e-9);
    const ik::head_angles d = n.step(false, partner);
    const bool nodding = d.pitch > 0.0;
    if (nodding && !prev_nodding) {
      ++nods;
      const double delay = ph - 2.5;
      INFO("nod at " << t << " s, " << delay << " s after the pause began");
      REQUIRE(delay >= 0.19);
      REQUIRE(delay <= 0.42);
    }
    prev_nodding = nodding;
  }
  CHECK(nods == 75);
  CHECK(n.count() == 75);
  // Too little speech before each pause (0.5 s): no nods.
  listener_nods q;
  q.reset(7, 100.0, p);
  for (int k = 0; k < 100 * 60; ++k) (void)q.step(false, std::fmod(k * 0.01, 2.0) < 0.5 - 1e-9);
  CHECK(q.count() == 0);
}
