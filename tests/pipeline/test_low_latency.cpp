// SPDX-License-Identifier: MIT
// Tests of pipeline<low_latency_config> (pipeline/low_latency_config.hpp): the measured
// audio-to-frame latency of a sharp speech onset of the microphone agent (<= 150 ms; the same
// measurement on default_config gives its ~1.3 s), frames released within k_latency_samples,
// offline == streamed bit for bit in several block sizes, and no allocation in process().
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include <s3gaze/pipeline/low_latency_config.hpp>

#include "support/alloc_counter.hpp"
#include "support/pipeline_fixture.hpp"

namespace sp = s3gaze::pipeline;
using ll_t = sp::pipeline<sp::low_latency_config>;
using def_t = sp::pipeline<>;
using scene_t = ll_t::scene_type;
static_assert(std::is_same<scene_t, def_t::scene_type>::value, "same scene type as default_config");

namespace {

scene_t two_agent_scene() { return s3gaze_test::two_agent_scene("character", "user", false); }
// Alternating turns over room hiss (s3gaze_test::dialogue).
void dialogue(double seconds, std::vector<float>& a, std::vector<float>& b) { s3gaze_test::dialogue(seconds, a, b, true); }
using s3gaze_test::hiss;
using s3gaze_test::offline;
using s3gaze_test::same_bits;
using s3gaze_test::streamed;
using s3gaze_test::tag;
using s3gaze_test::voice;

// The character (agent 0) is silent; the user (agent 1, the microphone) is silent (room hiss)
// until `onset_sample`, where a voice starts at full level. Streams one sample per process()
// call at `fps` (so the release is seen to the sample) and returns the samples pushed, counted
// from the onset, when the first frame whose speech flag
// shows the user speaking came out (-1: never). `frame_time_s` gets that frame's time.
template <class P>
long onset_latency_samples(double fps, std::size_t onset_sample, double& frame_time_s) {
  const std::size_t n = onset_sample + 3 * 16000;
  std::vector<float> a(n), b(n);
  std::uint32_t sa = 11, sb = 12;
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = hiss(sa);
    b[i] = hiss(sb) + (i >= onset_sample ? voice(i - onset_sample + 1000, 140.0, 0.25) : 0.f);
  }
  auto p = std::make_unique<P>();
  sp::run_inputs in;
  in.fps = fps;
  in.seed = 3;
  REQUIRE(p->init(two_agent_scene(), in) == s3gaze::status::ok);
  std::vector<sp::agent_frame> buf(p->max_frames(1) * 2);
  std::size_t frames = 0;
  for (std::size_t off = 0; off < n; ++off) {
    s3gaze::span<const float> tr[2] = {s3gaze::span<const float>(a.data() + off, 1), s3gaze::span<const float>(b.data() + off, 1)};
    auto r = p->process(s3gaze::span<const s3gaze::span<const float>>(tr, 2), buf);
    REQUIRE(r.st == s3gaze::status::ok);
    for (std::size_t k = 0; k < r.frames; ++k) {
      const std::size_t idx = frames + k;
      if (buf[k * 2 + 1].speech == 1.f) {
        frame_time_s = static_cast<double>(idx) / fps;
        return static_cast<long>(off + 1) - static_cast<long>(onset_sample);
      }
      REQUIRE(buf[k * 2 + 0].speech == 0.f);  // the character stays silent
    }
    frames += r.frames;
  }
  return -1;
}

}  // namespace

TEST_CASE("low_latency_config: a sharp speech onset of the microphone agent is in the frames within 150 ms",
          "[pipeline][latency][low_latency]") {
  STATIC_REQUIRE(sp::low_latency_config::k_latency_samples == ll_t::k_latency_samples);
  STATIC_REQUIRE(sp::low_latency_config::k_latency_s <= 0.150);
  // Onsets at several phases of the 10 ms hop and of the output frames.
  for (double fps : {30.0, 100.0}) {
    for (std::size_t onset : {std::size_t(32000), std::size_t(32000 + 37), std::size_t(32000 + 101), std::size_t(40159)}) {
      double t_frame = 0.0;
      const long lat = onset_latency_samples<ll_t>(fps, onset, t_frame);
      const double onset_s = static_cast<double>(onset) / 16000.0;
      INFO("fps " << fps << ", onset " << onset_s << " s: first speaking frame at " << t_frame << " s, out after "
                  << lat << " samples (" << lat / 16.0 << " ms) of audio past the onset");
      REQUIRE(lat >= 0);
      CHECK(lat <= 2400);  // 150 ms
      CHECK(lat <= static_cast<long>(ll_t::k_latency_samples));
      // The frame that shows it is the onset's, not a later one: within a frame (and the
      // 25 ms analysis window and the VAD's two-frame confirmation) of the onset.
      CHECK(t_frame >= onset_s - 0.03);
      CHECK(t_frame <= onset_s + 0.03 + 1.0 / fps);
    }
  }
  // The same measurement on default_config: its ~1.3 s (the measurement sees the difference).
  double t_frame = 0.0;
  const long lat_def = onset_latency_samples<def_t>(30.0, 32000, t_frame);
  INFO("default_config: out after " << lat_def << " samples");
  CHECK(lat_def > 16000);
  CHECK(lat_def <= static_cast<long>(def_t::k_latency_samples));
}

TEST_CASE("low_latency_config: frames are released within k_latency_samples", "[pipeline][stream][low_latency]") {
  const scene_t sc = two_agent_scene();
  std::vector<float> a, b;
  dialogue(4.0, a, b);
  for (double fps : {30.0, 60.0, 100.0}) {
    auto p = std::make_unique<ll_t>();
    sp::run_inputs in;
    in.fps = fps;
    REQUIRE(p->init(sc, in) == s3gaze::status::ok);
    std::vector<sp::agent_frame> buf(p->max_frames(160) * 2);
    std::size_t got = 0;
    for (std::size_t off = 0; off + 160 <= a.size(); off += 160) {
      s3gaze::span<const float> tr[2] = {s3gaze::span<const float>(a.data() + off, 160), s3gaze::span<const float>(b.data() + off, 160)};
      auto r = p->process(s3gaze::span<const s3gaze::span<const float>>(tr, 2), buf);
      REQUIRE(r.st == s3gaze::status::ok);
      got += r.frames;
      const std::size_t n = off + 160;
      if (n > ll_t::k_latency_samples) REQUIRE(got >= p->frame_count(n - ll_t::k_latency_samples));
      REQUIRE(got <= p->frame_count(n));
    }
  }
  CHECK(ll_t::k_latency_samples == 160 + ll_t::features_type::k_lookahead_samples);
  CHECK(ll_t::k_latency_samples == 2294);
}

TEST_CASE("low_latency_config: streaming gives the offline frames bit for bit in any block size",
          "[pipeline][stream][determinism][low_latency]") {
  const scene_t sc = two_agent_scene();
  std::vector<float> a, b;
  dialogue(9.3, a, b);
  sp::timed_word words_a[] = {{0.5, 0.9, false}, {1.0, 2.4, true}, {6.3, 8.2, true}};
  sp::tag_span tags[] = {tag(0, sp::tag_kind::avert_up, 6.0, 7.5), tag(1, sp::tag_kind::nod, 3.5, 3.5)};
  for (double fps : {30.0, 100.0}) {
    sp::run_inputs in;
    in.fps = fps;
    in.seed = 7;
    in.words[0] = words_a;
    in.tags = tags;
    const auto ref = offline<ll_t>(sc, in, a, b);
    REQUIRE(!ref.empty());
    for (std::vector<std::size_t> sizes : {std::vector<std::size_t>{160}, {480}, {7}, {1, 333, 4096, 17}}) {
      CAPTURE(fps, sizes[0]);
      const auto got = streamed<ll_t>(sc, in, a, b, sizes);
      REQUIRE(got.size() == ref.size());
      std::size_t mismatches = 0;
      for (std::size_t i = 0; i < ref.size(); ++i) mismatches += same_bits(ref[i], got[i]) ? 0 : 1;
      REQUIRE(mismatches == 0);
    }
    // Not default_config's frames: the slots differ (speech flags, turn timing, head offsets).
    const auto def = offline<def_t>(sc, in, a, b);
    REQUIRE(def.size() == ref.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) differ += same_bits(ref[i], def[i]) ? 0 : 1;
    CHECK(differ > ref.size() / 2);
  }
}

TEST_CASE("low_latency_config: no allocation after init over a 2-minute two-agent stream", "[pipeline][alloc][live][low_latency]") {
  const scene_t sc = two_agent_scene();
  std::vector<float> a, b;
  dialogue(30.0, a, b);  // looped 4 times = 2 minutes
  std::vector<sp::timed_word> words;
  for (int i = 0; i < 80; ++i) words.push_back({i * 1.5, i * 1.5 + 1.2, i % 3 == 2});
  auto p = std::make_unique<ll_t>();
  sp::run_inputs in;
  in.words[0] = words;
  in.stream_word_capacity = 8;
  in.stream_tag_capacity = 16;
  REQUIRE(p->init(sc, in) == s3gaze::status::ok);
  std::vector<sp::agent_frame> buf(2 * std::max(p->max_frames(160), p->frame_count(ll_t::k_latency_samples + 480)));
  std::size_t frames = 0;
  long long allocs = -1;
  bool all_ok = true;  // no Catch2 assertion inside the guard (a reporter may allocate)
  {
    s3gaze_test::alloc_guard g;
    for (int loop = 0; loop < 4; ++loop) {
      for (std::size_t off = 0; off < a.size(); off += 160) {
        if ((off / 160) % 3 == 0) {
          const double t = static_cast<double>(p->samples()) / 16000.0;
          const float w = static_cast<float>(std::sin(0.3 * t));
          all_ok = all_ok && p->set_agent_pose(0, t, s3gaze::vec3(-0.6f + 0.1f * w, 1.6f, 0.05f * w),
                                               s3gaze::vec3(1.f, 0.f, 0.3f * w)) == s3gaze::status::ok;
        }
        s3gaze::span<const float> tr[2] = {s3gaze::span<const float>(a.data() + off, 160), s3gaze::span<const float>(b.data() + off, 160)};
        auto r = p->process(s3gaze::span<const s3gaze::span<const float>>(tr, 2), buf);
        all_ok = all_ok && r.st == s3gaze::status::ok;
        frames += r.frames;
      }
      all_ok = all_ok && p->push_word(1, {loop * 30.0 + 29.0, loop * 30.0 + 29.5, true}) == s3gaze::status::ok;
      const double t0 = (loop + 1) * 30.0;
      all_ok = all_ok && p->push_tag(tag(0, sp::tag_kind::avert_down, t0 + 2.0, t0 + 6.0)) == s3gaze::status::ok;
      all_ok = all_ok && p->push_tag(tag(1, sp::tag_kind::nod, t0 + 3.0, t0 + 3.0)) == s3gaze::status::ok;
    }
    auto r = p->finish(buf);
    all_ok = all_ok && r.st == s3gaze::status::ok;
    frames += r.frames;
    allocs = g.count();
  }
  REQUIRE(all_ok);
  CHECK(allocs == 0);
  CHECK(frames == static_cast<std::size_t>(120 * 30));
}

TEST_CASE("low_latency::causal_rhythm adds the wrapped slot's output k_delay_frames late", "[pipeline][low_latency]") {
  // The causal rhythm slot against the wrapped net_rhythm fed ahead as the default pipeline
  // feeds it: step j of the causal slot gives what the wrapped slot's step for frame j - 16 gives.
  using inner_t = sp::net_rhythm<s3gaze::models::rhythm_v1, 0>;
  STATIC_REQUIRE(sp::low_latency::rhythm_slot::k_delay_frames == inner_t::k_lookahead_frames);
  STATIC_REQUIRE(inner_t::k_lookahead_frames == 16);
  std::vector<float> a, b;
  dialogue(6.0, a, b);
  s3gaze::audio::feature_extractor<> fx;
  std::vector<s3gaze::audio::feature_frame> ff;
  s3gaze::audio::feature_frame f;
  for (std::size_t i = 0; i < a.size(); i += 1600) {
    const std::size_t m = std::min<std::size_t>(1600, a.size() - i);
    REQUIRE(fx.push(s3gaze::span<const float>(a.data() + i, m)) == m);
    while (fx.pull(f)) ff.push_back(f);
  }
  fx.finish();
  while (fx.pull(f)) ff.push_back(f);
  REQUIRE(ff.size() > 500);
  auto causal = std::make_unique<sp::low_latency::rhythm_slot>();
  auto ahead = std::make_unique<inner_t>();
  causal->reset(99);
  ahead->reset(99);
  const std::size_t D = inner_t::k_lookahead_frames;
  std::vector<s3gaze::ik::head_anglesf> c(ff.size()), r(ff.size());
  for (std::size_t j = 0; j < ff.size(); ++j) {
    causal->push_ahead(ff[j]);
    causal->step(ff[j], c[j]);
    ahead->push_ahead(ff[j]);
    if (j >= D) ahead->step(ff[j - D], r[j - D]);
  }
  double moved = 0.0;
  for (std::size_t j = 0; j < D; ++j) CHECK((c[j].pitch == 0.f && c[j].yaw == 0.f && c[j].roll == 0.f));
  for (std::size_t j = D; j < ff.size(); ++j) {
    REQUIRE(std::memcmp(&c[j], &r[j - D], sizeof c[j]) == 0);
    moved = std::max(moved, static_cast<double>(std::abs(c[j].pitch)));
  }
  CHECK(moved > 1e-3);
}
