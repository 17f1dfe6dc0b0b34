// SPDX-License-Identifier: MIT
// Shared pieces of the pipeline tests (tests/pipeline): a two-agent scene, a synthetic
// dialogue, tags, bit-exact frame comparison, and offline / streamed runs of any
// pipeline<Config> with that scene type.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include <catch2/catch.hpp>

#include <s3gaze/pipeline/pipeline.hpp>

namespace s3gaze_test {

namespace sp = s3gaze::pipeline;
using fixture_scene = sp::pipeline<>::scene_type;

/// Two agents facing each other 1.2 m apart (names a_name, b_name) and a "poster" hotspot;
/// with `passerby`, a second hotspot walking past from t = 0 to 20 s.
inline fixture_scene two_agent_scene(const char* a_name, const char* b_name, bool passerby) {
  fixture_scene sc;
  s3gaze::gaze::agent a, b;
  a.name = a_name;
  a.position = s3gaze::vec3(-0.6f, 1.6f, 0.f);
  a.facing = s3gaze::vec3(1.f, 0.f, 0.f);
  b.name = b_name;
  b.position = s3gaze::vec3(0.6f, 1.7f, 0.f);
  b.facing = s3gaze::vec3(-1.f, 0.f, 0.f);
  sc.agents.push_back(a);
  sc.agents.push_back(b);
  fixture_scene::hotspot_type h;
  h.name = "poster";
  h.keys.push_back({0.0, s3gaze::vec3(0.f, 1.9f, 2.2f), 0.4f});
  sc.hotspots.push_back(h);
  if (passerby) {
    fixture_scene::hotspot_type m;
    m.name = "passerby";
    m.keys.push_back({0.0, s3gaze::vec3(2.5f, 1.7f, -2.5f), 0.2f});
    m.keys.push_back({20.0, s3gaze::vec3(2.5f, 1.7f, 2.5f), 0.4f});
    sc.hotspots.push_back(m);
  }
  return sc;
}

/// A voiced-like sound (harmonics of f0 with a 4 Hz syllable envelope) at sample i.
inline float voice(std::size_t i, double f0, double amp) {
  const double t = static_cast<double>(i) / 16000.0;
  const double env = 0.5 + 0.5 * std::sin(2 * 3.14159265358979 * 4.0 * t);
  return static_cast<float>(amp * env * (std::sin(2 * 3.14159265358979 * f0 * t) + 0.5 * std::sin(4 * 3.14159265358979 * f0 * t)));
}

/// Quiet deterministic noise (about -70 dBFS), so the VAD's noise floor is that of a room.
inline float hiss(std::uint32_t& s) {
  s = s * 1664525u + 1013904223u;
  return static_cast<float>((static_cast<double>(s >> 8) / 16777216.0 - 0.5) * 6e-4);
}

/// Alternating turns of voice() (200 Hz for a, 120 Hz for b, level 0.2), 2.5 s each with
/// 0.4 s gaps; track a speaks in even turns, b in odd ones. Over digital silence, or with
/// `with_hiss` over hiss() (seeds 1 and 2). Deterministic.
inline void dialogue(double seconds, std::vector<float>& a, std::vector<float>& b, bool with_hiss) {
  const std::size_t n = static_cast<std::size_t>(seconds * 16000);
  a.assign(n, 0.f);
  b.assign(n, 0.f);
  std::uint32_t sa = 1, sb = 2;
  const double turn = 2.5, gap = 0.4;
  for (std::size_t i = 0; i < n; ++i) {
    if (with_hiss) {
      a[i] = hiss(sa);
      b[i] = hiss(sb);
    }
    const double t = static_cast<double>(i) / 16000.0;
    const double cyc = std::fmod(t, 2 * (turn + gap));
    const bool first = cyc < turn + gap;
    const double in_turn = first ? cyc : cyc - (turn + gap);
    if (in_turn >= turn) continue;
    (first ? a : b)[i] += voice(i, first ? 200.0 : 120.0, 0.2);
  }
}

inline sp::tag_span tag(int agent, sp::tag_kind k, double start, double end, int hotspot = -1) {
  sp::tag_span t;
  t.agent = agent;
  t.kind = k;
  t.target_hotspot = hotspot;
  t.start_s = start;
  t.end_s = end;
  return t;
}

inline bool same_bits(const sp::agent_frame& x, const sp::agent_frame& y) {
  return std::memcmp(x.head, y.head, sizeof x.head) == 0 && std::memcmp(x.eye_left, y.eye_left, sizeof x.eye_left) == 0 &&
         std::memcmp(x.eye_right, y.eye_right, sizeof x.eye_right) == 0 &&
         std::memcmp(x.look_at, y.look_at, sizeof x.look_at) == 0 && x.state == y.state &&
         std::memcmp(&x.p_avert, &y.p_avert, 4) == 0 && std::memcmp(&x.blink, &y.blink, 4) == 0 &&
         x.target == y.target && std::memcmp(&x.speech, &y.speech, 4) == 0;
}

/// The two tracks through P::run().
template <class P = sp::pipeline<>>
std::vector<sp::agent_frame> offline(const typename P::scene_type& sc, const sp::run_inputs& in,
                                     const std::vector<float>& a, const std::vector<float>& b) {
  auto p = std::make_unique<P>();
  REQUIRE(p->init(sc, in) == s3gaze::status::ok);
  std::vector<sp::agent_frame> out(p->frame_count(a.size()) * 2);
  s3gaze::span<const float> tr[2] = {s3gaze::span<const float>(a.data(), a.size()), s3gaze::span<const float>(b.data(), b.size())};
  auto r = p->run(s3gaze::span<const s3gaze::span<const float>>(tr, 2), out);
  REQUIRE(r.st == s3gaze::status::ok);
  REQUIRE(r.frames == p->frame_count(a.size()));
  return out;
}

/// The two tracks through P::process() in blocks whose sizes cycle through `sizes`, then
/// P::finish().
template <class P = sp::pipeline<>>
std::vector<sp::agent_frame> streamed(const typename P::scene_type& sc, const sp::run_inputs& in,
                                      const std::vector<float>& a, const std::vector<float>& b,
                                      std::vector<std::size_t> sizes) {
  auto p = std::make_unique<P>();
  REQUIRE(p->init(sc, in) == s3gaze::status::ok);
  std::vector<sp::agent_frame> all, buf;
  std::size_t off = 0, k = 0;
  while (off < a.size()) {
    const std::size_t n = std::min(sizes[k++ % sizes.size()], a.size() - off);
    s3gaze::span<const float> tr[2] = {s3gaze::span<const float>(a.data() + off, n), s3gaze::span<const float>(b.data() + off, n)};
    buf.resize(p->max_frames(n) * 2);
    auto r = p->process(s3gaze::span<const s3gaze::span<const float>>(tr, 2), buf);
    REQUIRE(r.st == s3gaze::status::ok);
    all.insert(all.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.frames * 2));
    off += n;
  }
  buf.resize(p->frames_left() * 2);
  auto r = p->finish(buf);
  REQUIRE(r.st == s3gaze::status::ok);
  all.insert(all.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.frames * 2));
  return all;
}

}  // namespace s3gaze_test
