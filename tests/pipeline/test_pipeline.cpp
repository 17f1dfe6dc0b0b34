// SPDX-License-Identifier: MIT
// Tests of pipeline<Config>: offline == streaming (bit for bit, any block size), frame count
// and latency, no allocation after init(), input validation, and the script tags' effect.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include <s3gaze/pipeline/pipeline.hpp>

#include "support/alloc_counter.hpp"
#include "support/pipeline_fixture.hpp"

namespace sp = s3gaze::pipeline;
using pipe_t = sp::pipeline<>;
using scene_t = pipe_t::scene_type;

namespace {

scene_t two_agent_scene() { return s3gaze_test::two_agent_scene("alice", "bob", true); }
// Alternating turns of a voiced-like signal over digital silence (s3gaze_test::dialogue).
void dialogue(double seconds, std::vector<float>& a, std::vector<float>& b) { s3gaze_test::dialogue(seconds, a, b, false); }
using s3gaze_test::offline;
using s3gaze_test::same_bits;
using s3gaze_test::streamed;
using s3gaze_test::tag;

}  // namespace

TEST_CASE("streaming gives the offline frames bit for bit in any block size", "[pipeline][stream]") {
  const scene_t sc = two_agent_scene();
  std::vector<float> a, b;
  dialogue(12.3, a, b);
  sp::timed_word words_a[] = {{0.5, 0.9, false}, {1.0, 2.4, true}, {6.3, 8.2, true}};
  sp::tag_span tags[] = {tag(0, sp::tag_kind::avert_up, 6.0, 7.5), tag(1, sp::tag_kind::nod, 3.5, 3.5)};
  for (double fps : {24.0, 30.0, 60.0, 100.0, 120.0}) {
    sp::run_inputs in;
    in.fps = fps;
    in.seed = 7;
    in.words[0] = words_a;
    in.tags = tags;
    const auto ref = offline(sc, in, a, b);
    REQUIRE(!ref.empty());
    for (std::vector<std::size_t> sizes : {std::vector<std::size_t>{160}, {480}, {1024}, {7}, {1, 333, 4096, 17}}) {
      CAPTURE(fps, sizes[0]);
      const auto got = streamed(sc, in, a, b, sizes);
      REQUIRE(got.size() == ref.size());
      std::size_t mismatches = 0;
      for (std::size_t i = 0; i < ref.size(); ++i) mismatches += same_bits(ref[i], got[i]) ? 0 : 1;
      REQUIRE(mismatches == 0);
    }
  }
}

TEST_CASE("frame count is ceil(n * fps / 16000) and frames are not all alike", "[pipeline][offline]") {
  const scene_t sc = two_agent_scene();
  std::vector<float> a, b;
  dialogue(10.0, a, b);
  for (std::size_t n : {std::size_t(1), std::size_t(159), std::size_t(533), std::size_t(16000), a.size()}) {
    std::vector<float> ta(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(n)), tb(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n));
    sp::run_inputs in;
    in.fps = 30;
    const auto out = offline(sc, in, ta, tb);
    CHECK(out.size() == 2 * static_cast<std::size_t>(std::ceil(n * 30.0 / 16000.0)));
  }
  sp::run_inputs in;
  const auto out = offline(sc, in, a, b);
  // Speech flags follow the tracks: alice speaks at 1 s, bob at 4 s (turns of 2.5 s + 0.4 s gap).
  CHECK(out[2 * 30 + 0].speech == 1.f);
  CHECK(out[2 * 30 + 1].speech == 0.f);
  CHECK(out[2 * 120 + 1].speech == 1.f);
  CHECK(out[2 * 120 + 0].speech == 0.f);
  // Something moves: head yaw and state vary over the 10 s.
  int averted = 0, blinks = 0;
  float yaw_min = 1e9f, yaw_max = -1e9f;
  for (std::size_t k = 0; k < out.size(); ++k) {
    averted += out[k].state;
    blinks += out[k].blink > 0.5f;
    yaw_min = std::min(yaw_min, out[k].head[1]);
    yaw_max = std::max(yaw_max, out[k].head[1]);
    REQUIRE(std::isfinite(out[k].head[0]));
    REQUIRE(std::isfinite(out[k].eye_left[1]));
  }
  CHECK(averted > 0);
  CHECK(averted < static_cast<int>(out.size()));
  CHECK(blinks > 0);
  CHECK(yaw_max - yaw_min > 0.02f);
}

TEST_CASE("frames are released within the documented latency", "[pipeline][stream]") {
  const scene_t sc = two_agent_scene();
  std::vector<float> a, b;
  dialogue(3.0, a, b);
  for (double fps : {30.0, 60.0}) {
    auto p = std::make_unique<pipe_t>();
    sp::run_inputs in;
    in.fps = fps;
    REQUIRE(p->init(sc, in) == s3gaze::status::ok);
    std::vector<sp::agent_frame> buf(p->max_frames(160) * 2);
    std::size_t got = 0;
    for (std::size_t off = 0; off + 160 <= a.size(); off += 160) {
      s3gaze::span<const float> tr[2] = {s3gaze::span<const float>(a.data() + off, 160),
                                         s3gaze::span<const float>(b.data() + off, 160)};
      auto r = p->process(s3gaze::span<const s3gaze::span<const float>>(tr, 2), buf);
      REQUIRE(r.st == s3gaze::status::ok);
      got += r.frames;
      const std::size_t n = off + 160;
      // Every frame whose time is at least k_latency_samples before the audio's end is out.
      if (n > pipe_t::k_latency_samples) {
        const std::size_t due = p->frame_count(n - pipe_t::k_latency_samples);
        REQUIRE(got >= due);
      }
      // ... and no frame is released before its time.
      REQUIRE(got <= p->frame_count(n));
    }
  }
  // The documented formula: interpolation + feature lookahead + 1 s turn-timing lookahead.
  CHECK(pipe_t::k_latency_samples == 160 + pipe_t::features_type::k_lookahead_samples + 160 * 100);
}

TEST_CASE("no allocation after init over a 10-minute two-agent stream", "[pipeline][alloc][live]") {
  const scene_t sc = two_agent_scene();
  std::vector<float> a, b;
  dialogue(30.0, a, b);  // 30 s of dialogue, looped 20 times = 10 minutes
  std::vector<sp::timed_word> words;
  for (int i = 0; i < 400; ++i) words.push_back({i * 1.5, i * 1.5 + 1.2, i % 3 == 2});
  sp::tag_span tags[] = {tag(0, sp::tag_kind::no_aversion, 100.0, 110.0),
                         tag(1, sp::tag_kind::look_at, 200.0, 203.0, 0)};
  auto p = std::make_unique<pipe_t>();
  sp::run_inputs in;
  in.words[0] = words;
  in.tags = tags;
  in.stream_word_capacity = 32;
  in.stream_tag_capacity = 64;
  REQUIRE(p->init(sc, in) == s3gaze::status::ok);
  // Room for one block's frames, or for finish()'s (the frames within the latency).
  std::vector<sp::agent_frame> buf(2 * std::max(p->max_frames(160), p->frame_count(pipe_t::k_latency_samples + 480)));
  std::size_t frames = 0;
  {
    s3gaze_test::alloc_guard g;
    for (int loop = 0; loop < 20; ++loop) {
      for (std::size_t off = 0; off < a.size(); off += 160) {
        // A scene that changes while live: alice's pose and the poster every 30 ms, stamped
        // with the audio's time (the tracked camera case); old keys are dropped, so the key
        // lists never fill.
        if ((off / 160) % 3 == 0) {
          const double t = static_cast<double>(p->samples()) / 16000.0;
          const float w = static_cast<float>(std::sin(0.3 * t));
          REQUIRE(p->set_agent_pose(0, t, s3gaze::vec3(-0.6f + 0.1f * w, 1.6f, 0.05f * w),
                                    s3gaze::vec3(1.f, 0.f, 0.3f * w)) == s3gaze::status::ok);
          const s3gaze::vec3 ball(2.f * w, 1.2f, 1.5f);
          REQUIRE(p->set_hotspot(0, t + 0.001, &ball, 0.3f + 0.2f * w) == s3gaze::status::ok);
        }
        s3gaze::span<const float> tr[2] = {s3gaze::span<const float>(a.data() + off, 160),
                                           s3gaze::span<const float>(b.data() + off, 160)};
        auto r = p->process(s3gaze::span<const s3gaze::span<const float>>(tr, 2), buf);
        frames += r.frames;
      }
      REQUIRE(p->push_word(1, {loop * 30.0 + 29.0, loop * 30.0 + 29.5, true}) == s3gaze::status::ok);
      // Tags for the next 30 s, pushed while streaming: they reach the planner and the
      // animators (gestures) without allocating.
      const double t0 = (loop + 1) * 30.0;
      REQUIRE(p->push_tag(tag(0, sp::tag_kind::avert_down, t0 + 2.0, t0 + 6.0)) == s3gaze::status::ok);
      REQUIRE(p->push_tag(tag(1, sp::tag_kind::nod, t0 + 3.0, t0 + 3.0)) == s3gaze::status::ok);
      REQUIRE(p->push_tag(tag(0, sp::tag_kind::look_at, t0 + 10.0, t0 + 11.0, 1)) == s3gaze::status::ok);
    }
    auto r = p->finish(buf);
    frames += r.frames;
    REQUIRE(g.count() == 0);
  }
  CHECK(frames == static_cast<std::size_t>(600 * 30));
  // The keys still held: those pending within the latency, plus the one before.
  CHECK(p->scene().agent_keys[0].size() < 50);
  CHECK(p->scene().hotspots[0].keys.size() < 50);
}

TEST_CASE("init and process reject bad input with a status", "[pipeline][errors]") {
  const scene_t sc = two_agent_scene();
  auto p = std::make_unique<pipe_t>();
  std::vector<sp::agent_frame> buf(64);
  float x[160] = {};
  s3gaze::span<const float> tr[2] = {s3gaze::span<const float>(x, 160), s3gaze::span<const float>(x, 160)};
  const s3gaze::span<const s3gaze::span<const float>> blocks(tr, 2);
  CHECK(p->process(blocks, buf).st == s3gaze::status::not_initialized);

  sp::run_inputs in;
  in.fps = 0;
  CHECK(p->init(sc, in) == s3gaze::status::invalid_argument);
  in.fps = std::nan("");
  CHECK(p->init(sc, in) == s3gaze::status::invalid_argument);
  in.fps = 30;
  sp::timed_word bad_words[] = {{1.0, std::numeric_limits<double>::infinity(), false}};
  in.words[1] = bad_words;
  CHECK(p->init(sc, in) == s3gaze::status::non_finite);
  sp::timed_word backwards[] = {{2.0, 2.5, false}, {1.0, 1.5, false}};
  in.words[1] = backwards;
  CHECK(p->init(sc, in) == s3gaze::status::out_of_range);
  in.words[1] = {};
  sp::tag_span bad_tag[] = {tag(0, sp::tag_kind::look_at, 1.0, 2.0, 5)};  // hotspot 5 of 2
  in.tags = bad_tag;
  CHECK(p->init(sc, in) == s3gaze::status::out_of_range);
  sp::tag_span bad_agent[] = {tag(3, sp::tag_kind::aversion, 1.0, 2.0)};
  in.tags = bad_agent;
  CHECK(p->init(sc, in) == s3gaze::status::invalid_argument);
  in.tags = {};
  scene_t empty;
  CHECK(p->init(empty, in) != s3gaze::status::ok);

  REQUIRE(p->init(sc, in) == s3gaze::status::ok);
  std::vector<sp::agent_frame> tiny(1);
  CHECK(p->process(blocks, tiny).st == s3gaze::status::capacity_exceeded);
  s3gaze::span<const float> uneven[2] = {s3gaze::span<const float>(x, 160), s3gaze::span<const float>(x, 100)};
  CHECK(p->process(s3gaze::span<const s3gaze::span<const float>>(uneven, 2), buf).st == s3gaze::status::invalid_argument);
  CHECK(p->process(blocks.first(1), buf).st == s3gaze::status::invalid_argument);
  CHECK(p->push_tag(tag(0, sp::tag_kind::look_at, 1.0, 2.0)) == s3gaze::status::invalid_argument);
  CHECK(p->push_word(1, {0.0, 0.5, false}) == s3gaze::status::capacity_exceeded);  // no stream capacity
}

TEST_CASE("script tags steer the gaze", "[pipeline][tags]") {
  const scene_t sc = two_agent_scene();
  std::vector<float> a, b;
  dialogue(12.0, a, b);
  sp::tag_span tags[] = {tag(0, sp::tag_kind::no_aversion, 0.0, 6.0),
                         tag(0, sp::tag_kind::look_at, 7.0, 9.0, 0),
                         tag(1, sp::tag_kind::aversion, 2.0, 5.0)};
  sp::run_inputs in;
  in.fps = 30;
  in.tags = tags;
  const auto out = offline(sc, in, a, b);
  REQUIRE(out.size() == 2 * 360);
  for (std::size_t k = 0; k < 180; ++k) {
    CAPTURE(k);
    REQUIRE(out[2 * k].state == 0);
    REQUIRE(out[2 * k].target == 1);  // alice looks at bob
  }
  // look-at: from one tick after 7 s to 9 s alice's target is the poster (index 2 + 0).
  for (std::size_t k = 211; k < 270; ++k) {
    CAPTURE(k);
    REQUIRE(out[2 * k].target == 2);
    REQUIRE(std::abs(out[2 * k].look_at[1] - 1.9f) < 1e-4f);
  }
  for (std::size_t k = 61; k < 150; ++k) REQUIRE(out[2 * k + 1].state == 1);
}

TEST_CASE("mixed track: speech spans decide who speaks", "[pipeline][mixed]") {
  const scene_t sc = two_agent_scene();
  std::vector<float> a, b;
  dialogue(8.0, a, b);
  std::vector<float> mix(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) mix[i] = 0.7f * (a[i] + b[i]);
  sp::speech_span spans[] = {{0, 0.0, 2.5}, {1, 2.9, 5.4}, {0, 5.8, 8.0}};
  sp::run_inputs in;
  in.mode = sp::audio_mode::mixed;
  in.speech = spans;
  auto p = std::make_unique<pipe_t>();
  REQUIRE(p->init(sc, in) == s3gaze::status::ok);
  std::vector<sp::agent_frame> out(p->frame_count(mix.size()) * 2);
  s3gaze::span<const float> tr[1] = {s3gaze::span<const float>(mix.data(), mix.size())};
  auto r = p->run(s3gaze::span<const s3gaze::span<const float>>(tr, 1), out);
  REQUIRE(r.st == s3gaze::status::ok);
  REQUIRE(r.frames == 240);
  CHECK(out[2 * 30].speech == 1.f);      // 1 s: alice
  CHECK(out[2 * 30 + 1].speech == 0.f);
  CHECK(out[2 * 120 + 1].speech == 1.f);  // 4 s: bob
  CHECK(out[2 * 120].speech == 0.f);
  sp::speech_span bad[] = {{5, 0.0, 1.0}};
  in.speech = bad;
  CHECK(p->init(sc, in) == s3gaze::status::invalid_argument);
}

TEST_CASE("the seed changes the animation, the same seed repeats it", "[pipeline][determinism]") {
  const scene_t sc = two_agent_scene();
  std::vector<float> a, b;
  dialogue(8.0, a, b);
  sp::run_inputs in;
  in.seed = 1;
  const auto x = offline(sc, in, a, b);
  const auto y = offline(sc, in, a, b);
  in.seed = 2;
  const auto z = offline(sc, in, a, b);
  REQUIRE(x.size() == z.size());
  std::size_t same_xy = 0, same_xz = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    same_xy += same_bits(x[i], y[i]);
    same_xz += same_bits(x[i], z[i]);
  }
  CHECK(same_xy == x.size());
  CHECK(same_xz < x.size() / 2);
}

namespace {

// Streams like streamed(), pushing each of `late_tags` (sorted by start) at the last moment the
// documented bound allows: before the process() call that would take samples() past
// 16000 * start_s + k_latency_samples - 320. Every push must be accepted.
std::vector<sp::agent_frame> streamed_with_tags(const scene_t& sc, const sp::run_inputs& in, const std::vector<float>& a,
                                                const std::vector<float>& b, std::size_t block,
                                                const std::vector<sp::tag_span>& late_tags) {
  auto p = std::make_unique<pipe_t>();
  REQUIRE(p->init(sc, in) == s3gaze::status::ok);
  std::vector<sp::agent_frame> all, buf;
  std::size_t off = 0, next_tag = 0;
  const double lat = static_cast<double>(pipe_t::k_latency_samples);
  while (off < a.size()) {
    const std::size_t n = std::min(block, a.size() - off);
    while (next_tag < late_tags.size() &&
           static_cast<double>(p->samples() + n) > 16000.0 * late_tags[next_tag].start_s + lat - 320.0) {
      CAPTURE(next_tag, p->samples(), p->next_tag_time_s());
      REQUIRE(p->push_tag(late_tags[next_tag]) == s3gaze::status::ok);
      ++next_tag;
    }
    s3gaze::span<const float> tr[2] = {s3gaze::span<const float>(a.data() + off, n),
                                       s3gaze::span<const float>(b.data() + off, n)};
    buf.resize(p->max_frames(n) * 2);
    auto r = p->process(s3gaze::span<const s3gaze::span<const float>>(tr, 2), buf);
    REQUIRE(r.st == s3gaze::status::ok);
    all.insert(all.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.frames * 2));
    off += n;
    // The documented bound between the decided ticks and the audio.
    if (p->samples() > pipe_t::k_latency_samples)
      REQUIRE(16000.0 * p->next_tag_time_s() <= static_cast<double>(p->samples()) - lat + 320.0 + 1e-6);
  }
  while (next_tag < late_tags.size()) REQUIRE(p->push_tag(late_tags[next_tag++]) == s3gaze::status::ok);
  buf.resize(p->frames_left() * 2);
  auto r = p->finish(buf);
  REQUIRE(r.st == s3gaze::status::ok);
  all.insert(all.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.frames * 2));
  CHECK(p->push_tag(tag(0, sp::tag_kind::nod, 100.0, 100.0)) == s3gaze::status::invalid_argument);  // after finish
  return all;
}

std::size_t mismatches(const std::vector<sp::agent_frame>& x, const std::vector<sp::agent_frame>& y) {
  REQUIRE(x.size() == y.size());
  std::size_t m = 0;
  for (std::size_t i = 0; i < x.size(); ++i) m += same_bits(x[i], y[i]) ? 0 : 1;
  return m;
}

}  // namespace

TEST_CASE("tags pushed mid-stream act exactly as if given to init", "[pipeline][stream][tags]") {
  const scene_t sc = two_agent_scene();
  std::vector<float> a, b;
  dialogue(14.0, a, b);
  const sp::tag_span init_tags[] = {tag(1, sp::tag_kind::nod, 1.5, 1.5), tag(0, sp::tag_kind::avert_left, 0.5, 2.0),
                                    tag(0, sp::tag_kind::nod, 12.0, 12.0)};
  // Sorted by start. Gaze tags of every kind, and overlapping nods of alice (plus a shake and
  // a tilt) so the order in which the controller sums them matters: offline its queue holds
  // them all from the start (the nod at 12 s last, pushed at init here too), streamed they
  // arrive one by one; when the short nod at 9.0 s ends, three nods are still running.
  // 6.07 is not a multiple of 0.01 in binary (the 5 ms slack), 11.0 starts exactly on a tick.
  std::vector<sp::tag_span> late = {tag(1, sp::tag_kind::no_aversion, 3.0, 6.0),
                                    tag(1, sp::tag_kind::nod, 5.0, 5.0),
                                    tag(0, sp::tag_kind::avert_up, 6.07, 7.5),
                                    tag(0, sp::tag_kind::look_at, 8.0, 9.5, 0),
                                    tag(0, sp::tag_kind::nod, 9.0, 9.4),
                                    tag(0, sp::tag_kind::shake, 9.05, 9.05),
                                    tag(0, sp::tag_kind::nod, 9.1, 10.6),
                                    tag(0, sp::tag_kind::tilt, 9.15, 10.5),
                                    tag(0, sp::tag_kind::nod, 9.2, 10.5),
                                    tag(0, sp::tag_kind::nod, 9.3, 10.4),
                                    tag(1, sp::tag_kind::aversion, 10.0, 12.0),
                                    tag(0, sp::tag_kind::avert_down, 11.0, 13.0)};
  late[8].attributes.push_back({s3gaze::gaze::fixed_name("amp"), 8.0f});
  late[9].attributes.push_back({s3gaze::gaze::fixed_name("amp"), 3.3f});
  std::vector<sp::tag_span> every(std::begin(init_tags), std::end(init_tags));
  every.insert(every.end(), late.begin(), late.end());
  for (double fps : {30.0, 100.0}) {
    sp::run_inputs in;
    in.fps = fps;
    in.seed = 11;
    in.tags = every;
    const auto ref = offline(sc, in, a, b);  // all tags known at init
    REQUIRE(!ref.empty());
    in.tags = init_tags;
    const auto without = offline(sc, in, a, b);
    // The late tags matter: a good share of the frames change.
    CHECK(mismatches(ref, without) > ref.size() / 10);
    in.stream_tag_capacity = late.size();
    for (std::size_t block : {std::size_t(160), std::size_t(480), std::size_t(1024), std::size_t(7)}) {
      CAPTURE(fps, block);
      const auto got = streamed_with_tags(sc, in, a, b, block, late);
      REQUIRE(mismatches(ref, got) == 0);
    }
  }
}

TEST_CASE("a tag pushed too late is refused, its clipped copy acts as if given to init", "[pipeline][stream][tags]") {
  const scene_t sc = two_agent_scene();
  std::vector<float> a, b;
  dialogue(12.0, a, b);
  sp::run_inputs in;
  in.fps = 30;
  in.stream_tag_capacity = 4;
  const sp::tag_span look = tag(0, sp::tag_kind::look_at, 4.0, 9.0, 0);  // alice looks at the poster
  const sp::tag_span nod = tag(1, sp::tag_kind::nod, 4.5, 4.5);
  auto run = [&](bool push_clipped, double& clip_s) {
    auto p = std::make_unique<pipe_t>();
    REQUIRE(p->init(sc, in) == s3gaze::status::ok);
    std::vector<sp::agent_frame> all, buf(p->max_frames(160) * 2);
    bool tried = false;
    for (std::size_t off = 0; off < a.size(); off += 160) {
      if (!tried && p->next_tag_time_s() > 5.0) {
        tried = true;
        CHECK(p->push_tag(look) == s3gaze::status::out_of_range);  // frames from 4 s are decided
        CHECK(p->push_tag(nod) == s3gaze::status::out_of_range);
        if (push_clipped) {
          sp::tag_span c = look;
          c.start_s = clip_s = p->next_tag_time_s();
          REQUIRE(p->push_tag(c) == s3gaze::status::ok);
        }
      }
      s3gaze::span<const float> tr[2] = {s3gaze::span<const float>(a.data() + off, 160),
                                         s3gaze::span<const float>(b.data() + off, 160)};
      auto r = p->process(s3gaze::span<const s3gaze::span<const float>>(tr, 2), buf);
      REQUIRE(r.st == s3gaze::status::ok);
      all.insert(all.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.frames * 2));
    }
    REQUIRE(tried);
    buf.resize(p->frames_left() * 2);
    auto r = p->finish(buf);
    REQUIRE(r.st == s3gaze::status::ok);
    all.insert(all.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.frames * 2));
    return all;
  };
  double clip_s = -1.0;
  const auto refused = run(false, clip_s);
  const auto ref_plain = offline(sc, in, a, b);
  CHECK(mismatches(ref_plain, refused) == 0);  // the refused tags changed nothing
  const auto clipped = run(true, clip_s);
  REQUIRE(clip_s > 5.0);
  sp::tag_span c = look;
  c.start_s = clip_s;
  const sp::tag_span with[] = {c};
  in.tags = with;
  const auto ref_clipped = offline(sc, in, a, b);
  CHECK(mismatches(ref_clipped, clipped) == 0);
  // ... and the clipped tag did act: alice looks at the poster (target 2) from about clip_s on.
  const std::size_t k0 = static_cast<std::size_t>(std::ceil(clip_s * 30.0)) + 1;
  for (std::size_t k = k0; k < 265; ++k) {
    CAPTURE(k);
    REQUIRE(clipped[2 * k].target == 2);
  }
  CHECK(mismatches(refused, clipped) > 100);
}

TEST_CASE("push_tag checks its input and its capacity", "[pipeline][tags][errors]") {
  const scene_t sc = two_agent_scene();
  auto p = std::make_unique<pipe_t>();
  sp::run_inputs in;
  in.stream_tag_capacity = 2;
  REQUIRE(p->init(sc, in) == s3gaze::status::ok);
  CHECK(p->next_tag_time_s() == 0.0);
  CHECK(p->push_tag(tag(2, sp::tag_kind::aversion, 1.0, 2.0)) == s3gaze::status::invalid_argument);  // agent 2 of 2
  CHECK(p->push_tag(tag(0, sp::tag_kind::look_at, 1.0, 2.0, 7)) == s3gaze::status::out_of_range);  // hotspot 7 of 2
  CHECK(p->push_tag(tag(0, sp::tag_kind::aversion, 2.0, 1.0)) == s3gaze::status::out_of_range);    // ends before it starts
  CHECK(p->push_tag(tag(0, sp::tag_kind::aversion, std::nan(""), 1.0)) == s3gaze::status::non_finite);
  CHECK(p->push_tag(tag(0, sp::tag_kind::aversion, 1.0, 2.0)) == s3gaze::status::ok);
  CHECK(p->push_tag(tag(1, sp::tag_kind::nod, 1.0, 1.0)) == s3gaze::status::ok);
  CHECK(p->push_tag(tag(1, sp::tag_kind::nod, 3.0, 3.0)) == s3gaze::status::capacity_exceeded);
}

namespace {

using s3gaze::vec3;

// A scene that changes while live: a walking alice, a turning bob, a camera hotspot that
// moves and a poster whose salience jumps (a capture), as keys at init ("full") or as the
// first key at init with the others pushed while streaming.
struct live_motion {
  std::vector<s3gaze::gaze::agent_key> alice, bob;
  std::vector<s3gaze::gaze::hotspot_key> camera, poster;
};

live_motion motion_keys() {
  live_motion m;
  for (int i = 0; i <= 12; ++i) {
    const double t = 0.9 * i + (i > 0 ? 0.013 : 0.0);  // off the 10 ms grid, except the first
    const float x = -0.6f + 0.05f * static_cast<float>(i % 5);
    m.alice.push_back({t, vec3(x, 1.6f, 0.1f * static_cast<float>(i % 3)), vec3(1.f, 0.f, 0.15f * static_cast<float>(i % 4) - 0.2f)});
    const float yaw = 0.35f * std::sin(0.7f * static_cast<float>(i));
    m.bob.push_back({0.8 * i, vec3(0.6f, 1.7f, 0.f), vec3(-std::cos(yaw), 0.f, std::sin(yaw))});
    m.camera.push_back({0.7 * i + 0.004, vec3(1.5f * std::sin(0.5f * static_cast<float>(i)), 1.5f, 1.2f), 0.2f + 0.05f * static_cast<float>(i % 4)});
  }
  m.poster = {{0.0, vec3(0.f, 1.9f, 2.2f), 0.4f}, {5.0, vec3(0.f, 1.9f, 2.2f), 0.4f},
              {5.0, vec3(0.f, 1.9f, 2.2f), 0.9f}, {6.5, vec3(0.f, 1.9f, 2.2f), 0.9f},
              {6.5, vec3(0.f, 1.9f, 2.2f), 0.3f}};
  return m;
}

scene_t live_scene(const live_motion& m, bool full) {
  scene_t sc = two_agent_scene();
  sc.hotspots[0].keys.clear();  // the poster
  scene_t::hotspot_type cam;
  cam.name = "camera";
  sc.hotspots.push_back(cam);
  const std::size_t n = full ? 1000 : 1;
  for (std::size_t i = 0; i < m.alice.size() && i < n; ++i) sc.agent_keys[0].push_back(m.alice[i]);
  for (std::size_t i = 0; i < m.bob.size() && i < n; ++i) sc.agent_keys[1].push_back(m.bob[i]);
  for (std::size_t i = 0; i < m.camera.size() && i < n; ++i) sc.hotspots[2].keys.push_back(m.camera[i]);
  for (std::size_t i = 0; i < m.poster.size() && i < n; ++i) sc.hotspots[0].keys.push_back(m.poster[i]);
  return sc;
}

// One pending live update: an agent pose (agent >= 0) or a hotspot key, and the time the
// previous key of the same item has (the update must arrive before the pipeline decides
// past it).
struct live_update {
  int agent = -1, hotspot = -1;
  s3gaze::gaze::agent_key ak;
  s3gaze::gaze::hotspot_key hk;
  double prev_t = 0.0;
  double t() const { return agent >= 0 ? ak.t_s : hk.t_s; }
};

std::vector<live_update> updates_of(const live_motion& m) {
  std::vector<live_update> u;
  for (std::size_t i = 1; i < m.alice.size(); ++i) { live_update x; x.agent = 0; x.ak = m.alice[i]; x.prev_t = m.alice[i - 1].t_s; u.push_back(x); }
  for (std::size_t i = 1; i < m.bob.size(); ++i) { live_update x; x.agent = 1; x.ak = m.bob[i]; x.prev_t = m.bob[i - 1].t_s; u.push_back(x); }
  for (std::size_t i = 1; i < m.camera.size(); ++i) { live_update x; x.hotspot = 2; x.hk = m.camera[i]; x.prev_t = m.camera[i - 1].t_s; u.push_back(x); }
  for (std::size_t i = 1; i < m.poster.size(); ++i) { live_update x; x.hotspot = 0; x.hk = m.poster[i]; x.prev_t = m.poster[i - 1].t_s; u.push_back(x); }
  return u;
}

s3gaze::status apply(pipe_t& p, const live_update& u) {
  if (u.agent >= 0) return p.set_agent_pose(static_cast<std::size_t>(u.agent), u.ak.t_s, u.ak.position, u.ak.facing);
  return p.set_hotspot(static_cast<std::size_t>(u.hotspot), u.hk.t_s, &u.hk.position, u.hk.salience);
}

// Streams in blocks of `block`, applying each update at the last moment that keeps the decided
// ticks at or before its previous key: before the process() call that would take samples()
// past 16000 * prev_t + k_latency_samples - 320 (the bound of push_tag).
std::vector<sp::agent_frame> streamed_live(const scene_t& sc, const sp::run_inputs& in, const std::vector<float>& a,
                                           const std::vector<float>& b, std::size_t block, std::vector<live_update> ups) {
  auto p = std::make_unique<pipe_t>();
  REQUIRE(p->init(sc, in) == s3gaze::status::ok);
  std::vector<bool> done(ups.size(), false);
  std::vector<sp::agent_frame> all, buf;
  std::size_t off = 0;
  const double lat = static_cast<double>(pipe_t::k_latency_samples);
  auto push_due = [&](double samples_after) {
    // Per item in key order: an item's keys go in sequence.
    for (std::size_t i = 0; i < ups.size(); ++i) {
      if (done[i] || samples_after <= 16000.0 * ups[i].prev_t + lat - 320.0) continue;
      CAPTURE(i, ups[i].t(), p->next_scene_time_s());
      REQUIRE(p->next_scene_time_s() <= ups[i].prev_t + 1e-9);
      REQUIRE(apply(*p, ups[i]) == s3gaze::status::ok);
      done[i] = true;
    }
  };
  while (off < a.size()) {
    const std::size_t n = std::min(block, a.size() - off);
    push_due(static_cast<double>(p->samples() + n));
    s3gaze::span<const float> tr[2] = {s3gaze::span<const float>(a.data() + off, n),
                                       s3gaze::span<const float>(b.data() + off, n)};
    buf.resize(p->max_frames(n) * 2);
    auto r = p->process(s3gaze::span<const s3gaze::span<const float>>(tr, 2), buf);
    REQUIRE(r.st == s3gaze::status::ok);
    all.insert(all.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.frames * 2));
    off += n;
  }
  push_due(1e18);
  buf.resize(p->frames_left() * 2);
  auto r = p->finish(buf);
  REQUIRE(r.st == s3gaze::status::ok);
  all.insert(all.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.frames * 2));
  return all;
}

}  // namespace

TEST_CASE("agent keys move the agents: gaze follows a walking partner, the body a turning facing", "[pipeline][scene][live]") {
  const live_motion m = motion_keys();
  std::vector<float> a, b;
  dialogue(11.0, a, b);
  sp::run_inputs in;
  in.seed = 5;
  const auto moving = offline(live_scene(m, true), in, a, b);
  const auto still = offline(live_scene(m, false), in, a, b);
  REQUIRE(moving.size() == still.size());
  // The scene's motion changes the frames, and bob's look-at point follows alice's keys.
  CHECK(mismatches(moving, still) > moving.size() / 2);
  const scene_t sc = live_scene(m, true);
  std::size_t near = 0, focus = 0;
  for (std::size_t k = 0; k < moving.size() / 2; ++k) {
    const sp::agent_frame& f = moving[2 * k + 1];  // bob
    if (f.state != 0) continue;
    ++focus;
    const vec3 eyes = sc.agent_at(0, static_cast<double>(k) / 30.0).eye_midpoint();
    near += (vec3(f.look_at[0], f.look_at[1], f.look_at[2]) - eyes).norm() < 0.05f;
  }
  CHECK(focus > 30);
  CHECK(near > focus * 9 / 10);
}

TEST_CASE("scene updates while streaming act exactly as the same keys at init", "[pipeline][stream][live]") {
  const live_motion m = motion_keys();
  std::vector<float> a, b;
  dialogue(12.0, a, b);
  const std::vector<live_update> ups = updates_of(m);
  for (double fps : {30.0, 60.0}) {
    sp::run_inputs in;
    in.fps = fps;
    in.seed = 9;
    const auto ref = offline(live_scene(m, true), in, a, b);
    const auto still = offline(live_scene(m, false), in, a, b);
    CHECK(mismatches(ref, still) > ref.size() / 2);
    for (std::size_t block : {std::size_t(160), std::size_t(480), std::size_t(1024), std::size_t(7)}) {
      CAPTURE(fps, block);
      const auto got = streamed_live(live_scene(m, false), in, a, b, block, ups);
      REQUIRE(mismatches(ref, got) == 0);
    }
  }
}

TEST_CASE("a late scene update holds the decided past: same as init with the hold key", "[pipeline][stream][live]") {
  std::vector<float> a, b;
  dialogue(9.0, a, b);
  sp::run_inputs in;
  in.seed = 3;
  const scene_t sc = two_agent_scene();  // static agents
  auto p = std::make_unique<pipe_t>();
  REQUIRE(p->init(sc, in) == s3gaze::status::ok);
  std::vector<sp::agent_frame> got, buf;
  double t_agent = -1, t_hot = -1, hold = -1;
  const vec3 pos(-0.4f, 1.55f, 0.3f), fac(0.8f, 0.f, 0.6f), cam(1.f, 1.4f, 1.f);
  for (std::size_t off = 0; off < a.size(); off += 160) {
    if (off == 16000 * 3) {  // 3 s of audio in: ticks to ~1.7 s are decided
      t_agent = p->next_scene_time_s();
      REQUIRE(t_agent > 1.0);
      CHECK(p->set_agent_pose(0, t_agent - 0.02, pos, fac) == s3gaze::status::out_of_range);  // decided
      REQUIRE(p->set_agent_pose(0, t_agent + 2.0, pos, fac) == s3gaze::status::ok);
      // The passerby's last key is at 20 s: a key at 4 s is backwards.
      CHECK(p->set_hotspot(1, 4.0, &cam, 0.9f) == s3gaze::status::out_of_range);
      REQUIRE(p->set_hotspot(0, t_agent + 1.0, &cam, -1.f) == s3gaze::status::ok);  // keeps salience 0.4
      t_hot = t_agent;
      hold = static_cast<double>(std::llround(t_agent * 100.0) - 1) * 0.01;  // the last decided tick
    }
    s3gaze::span<const float> tr[2] = {s3gaze::span<const float>(a.data() + off, 160),
                                       s3gaze::span<const float>(b.data() + off, 160)};
    buf.resize(p->max_frames(160) * 2);
    auto r = p->process(s3gaze::span<const s3gaze::span<const float>>(tr, 2), buf);
    REQUIRE(r.st == s3gaze::status::ok);
    got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.frames * 2));
  }
  buf.resize(p->frames_left() * 2);
  auto r = p->finish(buf);
  REQUIRE(r.st == s3gaze::status::ok);
  got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.frames * 2));
  // The same motion as keys at init: the static pose held at the last decided tick, then the key.
  scene_t ref_sc = two_agent_scene();
  ref_sc.agent_keys[0].push_back({hold, sc.agents[0].position, sc.agents[0].facing});
  ref_sc.agent_keys[0].push_back({t_agent + 2.0, pos, fac});
  ref_sc.hotspots[0].keys.push_back({hold, sc.hotspots[0].keys[0].position, 0.4f});
  ref_sc.hotspots[0].keys.push_back({t_hot + 1.0, cam, 0.4f});
  const auto ref = offline(ref_sc, in, a, b);
  CHECK(mismatches(ref, offline(sc, in, a, b)) > 0);
  REQUIRE(mismatches(ref, got) == 0);
}

TEST_CASE("set_agent_pose and set_hotspot check their input and their capacity", "[pipeline][live][errors]") {
  const scene_t sc = two_agent_scene();
  auto p = std::make_unique<pipe_t>();
  const vec3 pos(0.f, 1.6f, 0.f), fac(0.f, 0.f, 1.f);
  CHECK(p->set_agent_pose(0, 1.0, pos, fac) == s3gaze::status::not_initialized);
  CHECK(p->set_hotspot(0, 1.0, &pos, 0.5f) == s3gaze::status::not_initialized);
  sp::run_inputs in;
  REQUIRE(p->init(sc, in) == s3gaze::status::ok);
  CHECK(p->set_agent_pose(2, 1.0, pos, fac) == s3gaze::status::invalid_argument);  // agent 2 of 2
  CHECK(p->set_hotspot(2, 1.0, &pos, 0.5f) == s3gaze::status::invalid_argument);   // hotspot 2 of 2
  CHECK(p->set_agent_pose(0, 1.0, pos, vec3(0.f, 0.f, 0.f)) == s3gaze::status::invalid_argument);
  CHECK(p->set_agent_pose(0, std::nan(""), pos, fac) == s3gaze::status::non_finite);
  CHECK(p->set_agent_pose(0, 1.0, vec3(0.f, std::nanf(""), 0.f), fac) == s3gaze::status::non_finite);
  CHECK(p->set_hotspot(0, 1.0, &pos, 1.5f) == s3gaze::status::out_of_range);
  CHECK(p->set_hotspot(0, 1.0, nullptr, std::nanf("")) == s3gaze::status::non_finite);
  CHECK(p->set_agent_pose(0, -0.5, pos, fac) == s3gaze::status::out_of_range);  // before the stream
  REQUIRE(p->set_agent_pose(0, 2.0, pos, fac) == s3gaze::status::ok);
  CHECK(p->set_agent_pose(0, 1.0, pos, fac) == s3gaze::status::out_of_range);  // backwards
  CHECK(p->scene().agent_keys[0].size() == 2);  // the static pose at 0, then the key
  CHECK(p->scene().agent_keys[0][0].t_s == 0.0);
  // Within the 5 ms slack before the first tick: the keys stay in order.
  REQUIRE(p->set_agent_pose(1, -0.004, pos, fac) == s3gaze::status::ok);
  CHECK(p->scene().agent_keys[1].size() == 2);
  CHECK(p->scene().agent_keys[1][0].t_s == -0.004);  // the static pose held to the key's time
  REQUIRE(p->set_hotspot(1, 25.0, nullptr, 0.6f) == s3gaze::status::ok);
  CHECK(p->scene().hotspots[1].keys.size() == 3);  // nothing decided yet: no hold copy
  CHECK(p->scene().validate() == s3gaze::status::ok);
  // Capacity: the keys pending in the future fill the list.
  std::size_t accepted = 0;
  s3gaze::status st = s3gaze::status::ok;
  for (int i = 0; i < 100 && st == s3gaze::status::ok; ++i) {
    st = p->set_hotspot(0, 3.0 + i, nullptr, 0.1f);
    accepted += st == s3gaze::status::ok;
  }
  CHECK(st == s3gaze::status::capacity_exceeded);
  CHECK(accepted == scene_t::k_max_keys - 1);
  CHECK(p->scene().hotspots[0].keys.size() == scene_t::k_max_keys);
  std::vector<sp::agent_frame> buf(p->frames_left() * 2);
  REQUIRE(p->finish(buf).st == s3gaze::status::ok);
  CHECK(p->set_agent_pose(0, 5.0, pos, fac) == s3gaze::status::invalid_argument);  // after finish
}

TEST_CASE("face scanning: in eye contact the fixations move about the partner's face, switchable", "[pipeline][face_scan]") {
  const scene_t sc = two_agent_scene();
  std::vector<float> a, b;
  dialogue(40.0, a, b);
  sp::run_inputs in;
  in.fps = 100;  // one frame per decision tick
  in.seed = 3;
  CHECK(in.face_scan.enabled);  // on by default
  const auto on = offline(sc, in, a, b);
  in.face_scan.enabled = false;
  const auto off = offline(sc, in, a, b);
  REQUIRE(on.size() == off.size());
  REQUIRE(on.size() == 2 * 4000);
  std::size_t focus = 0, moved = 0, outside = 0, stare = 0;
  std::vector<double> follow;  // eye-in-head change over a fixation change / the change's angle
  for (std::size_t a_i = 0; a_i < 2; ++a_i) {
    const s3gaze::gaze::agent& face = sc.agents[1 - a_i];
    for (std::size_t k = 1; k < on.size() / 2; ++k) {
      const sp::agent_frame& f = on[2 * k + a_i];
      const sp::agent_frame& p = on[2 * (k - 1) + a_i];
      const sp::agent_frame& g = off[2 * k + a_i];
      // off: focus on the partner looks at its eye midpoint
      if (g.state == 0 && g.target == static_cast<int>(1 - a_i))
        stare += (s3gaze::vec3(g.look_at[0], g.look_at[1], g.look_at[2]) - face.position).norm() < 1e-6f ? 0 : 1;
      if (f.state != 0 || f.target != static_cast<int>(1 - a_i) || p.state != 0 || p.target != f.target) continue;
      ++focus;
      const s3gaze::vec3 d = s3gaze::vec3(f.look_at[0], f.look_at[1], f.look_at[2]) - face.position;
      const float u = d.dot(face.left()), v = d.y(), w = d.dot(face.forward());
      outside += (std::abs(u) <= 0.5f * face.rig.interocular_m + 0.01f + 1e-5f && v <= 0.015f + 1e-5f &&
                  v >= face.rig.mouth_from_eyes.y() - 0.01f - 1e-5f && std::abs(w) < 1e-5f)
                     ? 0
                     : 1;
      if (std::memcmp(f.look_at, p.look_at, sizeof f.look_at) == 0) continue;
      ++moved;
      // The eyes go there: the eye-in-head rotation from the frame before to 120 ms after
      // (a 2 deg saccade takes about 25 ms; the head hardly moves in 120 ms), against the
      // angle of the change seen from the agent.
      const std::size_t k2 = k + 12;
      const s3gaze::vec3 me = sc.agents[a_i].position;
      const s3gaze::vec3 r0 = (s3gaze::vec3(p.look_at[0], p.look_at[1], p.look_at[2]) - me).normalized();
      const s3gaze::vec3 r1 = (s3gaze::vec3(f.look_at[0], f.look_at[1], f.look_at[2]) - me).normalized();
      const double jump = std::acos(std::min(1.0, static_cast<double>(r0.dot(r1))));
      if (k2 >= on.size() / 2 || jump < 0.5 * 3.14159265358979 / 180) continue;
      const sp::agent_frame& f2 = on[2 * k2 + a_i];
      if (f2.state != 0 || std::memcmp(f2.look_at, f.look_at, sizeof f.look_at) != 0) continue;  // still that fixation
      const double dy = f2.eye_left[1] - p.eye_left[1], dp = f2.eye_left[0] - p.eye_left[0];
      follow.push_back(std::sqrt(dy * dy + dp * dp) / jump);
    }
  }
  std::sort(follow.begin(), follow.end());
  const double follow_median = follow.empty() ? 0.0 : follow[follow.size() / 2];
  INFO(focus << " focus frames, " << moved << " fixation changes; eye change / fixation change: median "
             << follow_median << " over " << follow.size());
  REQUIRE(focus > 2000);
  CHECK(stare == 0);
  CHECK(outside == 0);  // the reported look-at point stays on the partner's face
  // 178-211 ms median fixations: about 4-5 changes per second of focus (3-7 allowed)
  CHECK(moved > 3 * focus / 100);
  CHECK(moved < 7 * focus / 100);
  REQUIRE(follow.size() > 50);
  CHECK(follow_median > 0.7);  // the eyes carry the fixation changes (the head adds little)
  CHECK(follow_median < 1.3);
  // invalid parameters are refused at init
  auto pl = std::make_unique<pipe_t>();
  sp::run_inputs bad;
  bad.face_scan.speaking_median_s = -1;
  CHECK(pl->init(sc, bad) == s3gaze::status::invalid_argument);
}
