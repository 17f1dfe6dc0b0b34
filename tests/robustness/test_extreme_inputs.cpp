// SPDX-License-Identifier: MIT
// Extreme and hostile inputs (issue 10): every case either yields frames that are finite,
// inside the joint limits and of the documented length (frame_count = ceil(samples * fps /
// 16000), pipeline/pipeline.hpp), or fails with a clear error (the tool: exit code 2 and a
// message naming the file, the place and the problem).
//
// Driven through the C++ pipeline API (pipeline<> with default_config) and through the tool
// (S3GAZE_TOOL_PATH) on scenes and WAVs written into a scratch directory; big or odd WAVs are
// generated here, never committed.
#include <catch2/catch.hpp>

#include "support/run_tool.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <s3gaze/core/rng.hpp>
#include <s3gaze/ik/limits.hpp>
#include <s3gaze/io/wav.hpp>
#include <s3gaze/pipeline/pipeline.hpp>

#include "support/alloc_counter.hpp"

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define S3GAZE_ROBUST_HAS_ASAN 1
#endif
#endif
#ifndef S3GAZE_ROBUST_HAS_ASAN
#define S3GAZE_ROBUST_HAS_ASAN 0
#endif

namespace fs = std::filesystem;
using s3gaze::status;
using s3gaze::vec3;
using s3gaze::pipeline::agent_frame;
using s3gaze::pipeline::run_inputs;
using s3gaze::pipeline::tag_kind;
using s3gaze::pipeline::tag_span;

namespace {

using pipe_t = s3gaze::pipeline::pipeline<>;
using scene_t = pipe_t::scene_type;
constexpr double k_fs = 16000.0;

// ---------------------------------------------------------------------------------------------
// Output checks.

// Tolerance on the joint limits: 1e-4 rad (0.006 deg). The IK clamps in double and the frames
// are float; interpolating between two in-range ticks stays in range (the limits are boxes),
// so only float rounding of a value at the limit can step over it.
constexpr double k_limit_tol = 1e-4;

struct frame_report {
  std::size_t non_finite = 0, eye_out = 0, head_out = 0, other_out = 0;
  double max_eye_yaw = 0, max_eye_pitch_up = 0, max_eye_pitch_down = 0;
  double max_head_yaw = 0, max_head_pitch_up = 0, max_head_pitch_down = 0, max_head_roll = 0;
};

bool finite(const agent_frame& f) {
  const float v[] = {f.head[0], f.head[1], f.head[2], f.eye_left[0], f.eye_left[1], f.eye_right[0],
                     f.eye_right[1], f.look_at[0], f.look_at[1], f.look_at[2], f.p_avert, f.blink, f.speech};
  for (float x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

frame_report inspect(const std::vector<agent_frame>& frames) {
  const s3gaze::ik::eye_limits el;
  const s3gaze::ik::head_limits hl;
  frame_report r;
  for (const agent_frame& f : frames) {
    if (!finite(f)) {
      ++r.non_finite;
      continue;
    }
    for (const float* e : {f.eye_left, f.eye_right}) {
      const double pitch = e[0], yaw = e[1];
      r.max_eye_yaw = std::max(r.max_eye_yaw, std::fabs(yaw));
      r.max_eye_pitch_up = std::max(r.max_eye_pitch_up, -pitch);
      r.max_eye_pitch_down = std::max(r.max_eye_pitch_down, pitch);
      if (std::fabs(yaw) > el.yaw_max + k_limit_tol || pitch > el.pitch_down + k_limit_tol ||
          -pitch > el.pitch_up + k_limit_tol)
        ++r.eye_out;
    }
    const double hp = f.head[0], hy = f.head[1], hr = f.head[2];
    r.max_head_yaw = std::max(r.max_head_yaw, std::fabs(hy));
    r.max_head_pitch_up = std::max(r.max_head_pitch_up, -hp);
    r.max_head_pitch_down = std::max(r.max_head_pitch_down, hp);
    r.max_head_roll = std::max(r.max_head_roll, std::fabs(hr));
    if (std::fabs(hy) > hl.yaw_max + k_limit_tol || hp > hl.pitch_down + k_limit_tol ||
        -hp > hl.pitch_up + k_limit_tol || std::fabs(hr) > hl.roll_max + k_limit_tol)
      ++r.head_out;
    if (!(f.blink >= 0.f && f.blink <= 1.f) || !(f.p_avert >= 0.f && f.p_avert <= 1.f) || f.state > 1)
      ++r.other_out;
  }
  return r;
}

// Finite, in the limits, frame_count frames of n agents.
void check_frames(const std::vector<agent_frame>& frames, std::size_t agents, std::size_t samples, double fps) {
  const std::size_t expect = static_cast<std::size_t>(std::ceil(static_cast<double>(samples) * fps / k_fs));
  REQUIRE(frames.size() == expect * agents);
  const frame_report r = inspect(frames);
  INFO("max |eye yaw| " << s3gaze::rad2deg(r.max_eye_yaw) << " deg, eye pitch up " << s3gaze::rad2deg(r.max_eye_pitch_up)
                        << " / down " << s3gaze::rad2deg(r.max_eye_pitch_down) << " deg; max |head yaw| "
                        << s3gaze::rad2deg(r.max_head_yaw) << ", head pitch up " << s3gaze::rad2deg(r.max_head_pitch_up)
                        << " / down " << s3gaze::rad2deg(r.max_head_pitch_down) << ", |roll| "
                        << s3gaze::rad2deg(r.max_head_roll) << " deg");
  CHECK(r.non_finite == 0);
  CHECK(r.eye_out == 0);
  CHECK(r.head_out == 0);
  CHECK(r.other_out == 0);
}

bool same(const agent_frame& a, const agent_frame& b) {
  return std::memcmp(a.head, b.head, sizeof a.head) == 0 && std::memcmp(a.eye_left, b.eye_left, sizeof a.eye_left) == 0 &&
         std::memcmp(a.eye_right, b.eye_right, sizeof a.eye_right) == 0 &&
         std::memcmp(a.look_at, b.look_at, sizeof a.look_at) == 0 && a.state == b.state && a.target == b.target &&
         std::memcmp(&a.blink, &b.blink, sizeof a.blink) == 0 && std::memcmp(&a.p_avert, &b.p_avert, sizeof a.p_avert) == 0;
}

// ---------------------------------------------------------------------------------------------
// Pipeline drivers.

template <class P>
struct run_out {
  status init = status::ok;
  status st = status::ok;
  std::vector<agent_frame> frames;
};

// Offline run().
template <class P = pipe_t>
run_out<P> run_offline(const typename P::scene_type& sc, const std::vector<std::vector<float>>& tracks,
                       run_inputs in = {}) {
  run_out<P> o;
  auto p = std::make_unique<P>();
  o.init = p->init(sc, in);
  if (!ok(o.init)) return o;
  std::vector<s3gaze::span<const float>> tr;
  for (const auto& t : tracks) tr.emplace_back(t.data(), t.size());
  const std::size_t n = tracks.empty() ? 0 : tracks[0].size();
  o.frames.resize(p->frame_count(n) * p->agent_count());
  const auto r = p->run(s3gaze::span<const s3gaze::span<const float>>(tr.data(), tr.size()), o.frames);
  o.st = r.st;
  o.frames.resize(r.frames * p->agent_count());
  return o;
}

// Streaming process() in `block`-sample blocks, then finish().
template <class P = pipe_t>
run_out<P> run_stream(const typename P::scene_type& sc, const std::vector<std::vector<float>>& tracks,
                      std::size_t block, run_inputs in = {}) {
  run_out<P> o;
  auto p = std::make_unique<P>();
  o.init = p->init(sc, in);
  if (!ok(o.init)) return o;
  const std::size_t n = tracks[0].size(), na = p->agent_count();
  std::vector<agent_frame> buf(std::max(p->max_frames(block), p->frame_count(P::k_latency_samples + 2 * block) + 4) * na);
  std::vector<s3gaze::span<const float>> tr(tracks.size());
  for (std::size_t off = 0; off < n; off += block) {
    const std::size_t m = std::min(block, n - off);
    for (std::size_t i = 0; i < tracks.size(); ++i) tr[i] = s3gaze::span<const float>(tracks[i].data() + off, m);
    const auto r = p->process(s3gaze::span<const s3gaze::span<const float>>(tr.data(), tr.size()), buf);
    if (!ok(r.st)) {
      o.st = r.st;
      return o;
    }
    o.frames.insert(o.frames.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.frames * na));
  }
  buf.resize(std::max(buf.size(), p->frames_left() * na));
  const auto r = p->finish(buf);
  o.st = r.st;
  o.frames.insert(o.frames.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.frames * na));
  return o;
}

s3gaze::gaze::agent make_agent(const char* name, vec3 pos, vec3 facing) {
  s3gaze::gaze::agent a;
  a.name = name;
  a.position = pos;
  a.facing = facing;
  return a;
}

template <class Scene = scene_t>
Scene two_agents() {
  Scene sc;
  REQUIRE(sc.agents.push_back(make_agent("a", vec3(-0.6f, 1.6f, 0.f), vec3(1, 0, 0))));
  REQUIRE(sc.agents.push_back(make_agent("b", vec3(0.6f, 1.65f, 0.f), vec3(-1, 0, 0))));
  typename Scene::hotspot_type lamp;
  lamp.name = "lamp";
  REQUIRE(lamp.keys.push_back({0.0, vec3(0.f, 2.2f, 1.5f), 0.4f}));
  REQUIRE(sc.hotspots.push_back(lamp));
  return sc;
}

// Deterministic speech-like signal: syllables (180 Hz + harmonics, 4 Hz envelope) in [on, off).
std::vector<float> speech(double seconds, double on_s, double off_s, double f0 = 180.0, float amp = 0.3f) {
  std::vector<float> x(static_cast<std::size_t>(seconds * k_fs));
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = i / k_fs;
    if (t < on_s || t >= off_s) continue;
    const double env = 0.5 - 0.5 * std::cos(2 * s3gaze::k_pi * 4 * t);
    const double w = 2 * s3gaze::k_pi * f0 * t;
    x[i] = static_cast<float>(amp * env * (std::sin(w) + 0.5 * std::sin(2 * w) + 0.25 * std::sin(3 * w)));
  }
  return x;
}

// ---------------------------------------------------------------------------------------------
// Tool drivers.

using s3gaze_test::tool_result;
constexpr auto tool = &s3gaze_test::run_tool;

bool contains(const std::string& s, const std::string& sub) { return s.find(sub) != std::string::npos; }

void write_bytes(const fs::path& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary);
  f << s;
  REQUIRE(f.good());
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// A WAV: PCM16 (format 1) or IEEE float32 (format 3), `channels` interleaved channels.
std::string wav_bytes(const std::vector<float>& interleaved, std::uint32_t rate, std::uint16_t channels, bool f32) {
  const std::uint16_t bps = f32 ? 4 : 2;
  const std::uint32_t data = static_cast<std::uint32_t>(interleaved.size() * bps);
  std::string d;
  auto u32 = [&](std::uint32_t v) { for (int i = 0; i < 4; ++i) d.push_back(static_cast<char>((v >> (8 * i)) & 255)); };
  auto u16 = [&](std::uint16_t v) { d.push_back(static_cast<char>(v & 255)); d.push_back(static_cast<char>(v >> 8)); };
  d += "RIFF";
  u32(36 + data);
  d += "WAVEfmt ";
  u32(16);
  u16(f32 ? 3 : 1);
  u16(channels);
  u32(rate);
  u32(rate * channels * bps);
  u16(static_cast<std::uint16_t>(channels * bps));
  u16(static_cast<std::uint16_t>(8 * bps));
  d += "data";
  u32(data);
  for (float x : interleaved) {
    if (f32) {
      std::uint32_t u;
      std::memcpy(&u, &x, 4);
      u32(u);
    } else {
      const float c = std::max(-1.f, std::min(1.f, x));
      u16(static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(c * 32767.0))));
    }
  }
  return d;
}

struct scratch {
  fs::path dir;
  scratch() {
    static int counter = 0;
    dir = fs::temp_directory_path() / ("s3gaze_robust_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string q(const std::string& name) const { return "'" + (dir / name).string() + "'"; }
  void wav(const std::string& name, const std::vector<float>& x, std::uint32_t rate = 16000, std::uint16_t ch = 1,
           bool f32 = false) const {
    write_bytes(dir / name, wav_bytes(x, rate, ch, f32));
  }
  void text(const std::string& name, const std::string& s) const { write_bytes(dir / name, s); }
};

// A two-agent scene JSON with audio a.wav / b.wav (`extra` goes at the top level).
std::string two_agent_scene(const std::string& extra = "", const std::string& agent_a_extra = "") {
  return R"({ "fps": 30, )" + extra + R"(
  "agents": [
    { "name": "a", "position": [-0.6, 1.6, 0.0], "facing": [1, 0, 0], "audio": "a.wav")" +
         agent_a_extra + R"( },
    { "name": "b", "position": [0.6, 1.65, 0.0], "facing": [-1, 0, 0], "audio": "b.wav" }
  ],
  "hotspots": [ { "name": "lamp", "position": [0.0, 2.2, 1.5], "salience": 0.4 } ]
})";
}

// Reads the tool's JSON animation back into agent frames (degrees -> radians) and checks it.
void check_tool_json(const fs::path& p, std::size_t agents, std::size_t samples16k, double fps) {
  const std::string text = slurp(p);
  REQUIRE(!text.empty());
  const auto j = nlohmann::json::parse(text);
  const std::size_t fc = j.at("frame_count").get<std::size_t>();
  REQUIRE(fc == static_cast<std::size_t>(std::ceil(static_cast<double>(samples16k) * fps / k_fs)));
  REQUIRE(j.at("agents").size() == agents);
  std::vector<agent_frame> frames;
  for (std::size_t k = 0; k < fc; ++k)
    for (std::size_t a = 0; a < agents; ++a) {
      const auto& A = j["agents"][a];
      REQUIRE(A["head"].size() == fc);
      agent_frame f = s3gaze::pipeline::neutral_frame();
      // Non-finite values cannot appear in JSON: nlohmann writes them as null, which
      // get<float>() rejects (the test then fails with a type error).
      for (int i = 0; i < 3; ++i) f.head[i] = static_cast<float>(s3gaze::deg2rad(A["head"][k][i].get<double>()));
      for (int i = 0; i < 2; ++i) {
        f.eye_left[i] = static_cast<float>(s3gaze::deg2rad(A["eye_left"][k][i].get<double>()));
        f.eye_right[i] = static_cast<float>(s3gaze::deg2rad(A["eye_right"][k][i].get<double>()));
      }
      for (int i = 0; i < 3; ++i) f.look_at[i] = A["look_at"][k][i].get<float>();
      f.blink = A["blink"][k].get<float>();
      f.p_avert = A["p_avert"][k].get<float>();
      f.state = A["state"][k].get<std::uint8_t>();
      frames.push_back(f);
    }
  // Degrees with the JSON's printed precision: allow a further 1e-4 rad through check_frames'
  // tolerance (the writer prints enough digits for float round trips, docs/output-formats.md).
  check_frames(frames, agents, samples16k, fps);
}

}  // namespace

// =============================================================================================
// Audio content.

TEST_CASE("silence only: finite, in the limits, frame_count frames, streamed == offline", "[robustness][audio]") {
  const auto sc = two_agents();
  const std::vector<std::vector<float>> tr(2, std::vector<float>(5 * 16000, 0.f));
  const auto off = run_offline(sc, tr);
  REQUIRE(off.init == status::ok);
  REQUIRE(off.st == status::ok);
  check_frames(off.frames, 2, tr[0].size(), 30);
  const auto str = run_stream(sc, tr, 160);
  REQUIRE(str.st == status::ok);
  REQUIRE(str.frames.size() == off.frames.size());
  for (std::size_t i = 0; i < off.frames.size(); ++i) REQUIRE(same(off.frames[i], str.frames[i]));
  // Nobody speaks: the speech flag stays 0.
  for (const auto& f : off.frames) CHECK(f.speech == 0.f);
}

TEST_CASE("clipped full-scale noise on both tracks", "[robustness][audio]") {
  const auto sc = two_agents();
  std::vector<std::vector<float>> tr(2, std::vector<float>(6 * 16000));
  s3gaze::rng r(11);
  for (auto& t : tr)
    for (float& x : t) x = static_cast<float>(std::max(-1.0, std::min(1.0, r.uniform(-3.0, 3.0))));  // 2/3 clipped
  const auto off = run_offline(sc, tr);
  REQUIRE(off.st == status::ok);
  check_frames(off.frames, 2, tr[0].size(), 30);
  // At 60 fps and in odd blocks too (the frame grid and the block grid disagree).
  run_inputs in;
  in.fps = 60;
  const auto str = run_stream(sc, tr, 333, in);
  REQUIRE(str.st == status::ok);
  check_frames(str.frames, 2, tr[0].size(), 60);
}

TEST_CASE("DC offset: constant +1, -1 and speech riding on +0.5", "[robustness][audio]") {
  const auto sc = two_agents();
  for (float dc : {1.0f, -1.0f, 0.5f}) {
    CAPTURE(dc);
    std::vector<std::vector<float>> tr(2, std::vector<float>(5 * 16000, dc));
    if (dc == 0.5f) {
      const auto s = speech(5.0, 0.5, 3.0);
      for (std::size_t i = 0; i < s.size(); ++i) tr[0][i] += 0.4f * s[i];
    }
    const auto off = run_offline(sc, tr);
    REQUIRE(off.st == status::ok);
    check_frames(off.frames, 2, tr[0].size(), 30);
  }
}

TEST_CASE("out-of-contract samples pushed straight into the API: NaN, Inf, 1e30", "[robustness][audio]") {
  // The io layer never produces these (the WAV reader rejects or sanitises them, below), but
  // an engine feeding live audio might: the frames must stay finite and in the limits.
  const auto sc = two_agents();
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity(), 1e30f}) {
    CAPTURE(bad);
    std::vector<std::vector<float>> tr = {speech(4.0, 0.3, 2.0), speech(4.0, 2.2, 3.8, 220.0)};
    for (std::size_t i = 8000; i < 8000 + 480; ++i) tr[0][i] = bad;  // 30 ms burst in a's speech
    tr[1][30000] = bad;                                              // one sample in b's
    const auto off = run_offline(sc, tr);
    REQUIRE(off.st == status::ok);
    check_frames(off.frames, 2, tr[0].size(), 30);
  }
}

// =============================================================================================
// WAV files through the tool.

TEST_CASE("NaN / Inf in a float WAV: the tool rejects it (exit 2, file + place + problem)", "[robustness][wav][cli]") {
  scratch s;
  std::vector<float> a = speech(2.0, 0.2, 1.5), b = speech(2.0, 0.0, 0.0);
  s.wav("b.wav", b);
  s.text("scene.json", two_agent_scene());
  struct bad_case {
    float v;
    const char* word;
  };
  for (bad_case c : {bad_case{std::numeric_limits<float>::quiet_NaN(), "NaN"},
                     bad_case{std::numeric_limits<float>::infinity(), "infinite"}}) {
    CAPTURE(c.word);
    std::vector<float> x = a;
    x[12345] = c.v;
    s.wav("a.wav", x, 16000, 1, true);
    const auto r = tool("animate " + s.q("scene.json") + " -o " + s.q("out.json"));
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(contains(r.out, "a.wav"));                           // the file
    CHECK(contains(r.out, "byte "));                            // the place (byte offset) ...
    CHECK(contains(r.out, "frame 12345"));                      // ... and the frame
    CHECK(contains(r.out, c.word));                             // the problem
    CHECK_FALSE(fs::exists(s.dir / "out.json"));                // nothing written
  }
}

TEST_CASE("NaN / Inf in a float WAV: wav_options::allow_non_finite sanitises it for the pipeline", "[robustness][wav]") {
  // The tool has no switch for this (its loader uses the default options); the API does.
  scratch s;
  std::vector<float> x = speech(3.0, 0.2, 2.5);
  for (std::size_t i = 1000; i < 1100; ++i) x[i] = std::numeric_limits<float>::quiet_NaN();
  x[20000] = std::numeric_limits<float>::infinity();
  x[20001] = -std::numeric_limits<float>::infinity();
  s.wav("nan.wav", x, 16000, 1, true);
  REQUIRE_FALSE(s3gaze::io::read_wav_16k((s.dir / "nan.wav").string()));
  s3gaze::io::wav_options opt;
  opt.allow_non_finite = true;
  auto w = s3gaze::io::read_wav_16k((s.dir / "nan.wav").string(), opt);
  REQUIRE(w);
  REQUIRE(w->samples.size() == x.size());
  for (float v : w->samples) REQUIRE(std::isfinite(v));
  CHECK(w->samples[1050] == 0.f);  // documented: NaN/Inf -> 0
  const auto sc = two_agents();
  const std::vector<std::vector<float>> tr = {w->samples, std::vector<float>(w->samples.size(), 0.f)};
  const auto off = run_offline(sc, tr);
  REQUIRE(off.st == status::ok);
  check_frames(off.frames, 2, tr[0].size(), 30);
}

TEST_CASE("a 0-sample WAV is a clear error, a 1-sample WAV gives one frame", "[robustness][wav][cli]") {
  scratch s;
  s.text("scene.json", two_agent_scene());
  s.wav("a.wav", {});
  s.wav("b.wav", {});
  auto r = tool("animate " + s.q("scene.json") + " -o " + s.q("out.json"));
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(contains(r.out, "a.wav"));
  CHECK(contains(r.out, "no samples"));
  CHECK_FALSE(fs::exists(s.dir / "out.json"));

  s.wav("a.wav", {0.5f});
  s.wav("b.wav", {-0.5f});
  r = tool("animate " + s.q("scene.json") + " -o " + s.q("out.json"));
  INFO(r.out);
  REQUIRE(r.code == 0);
  check_tool_json(s.dir / "out.json", 2, 1, 30);  // ceil(1 * 30 / 16000) = 1 frame
  // 1 sample at 1000 fps, streamed in blocks of 1: still one frame.
  r = tool("animate " + s.q("scene.json") + " -o " + s.q("out2.json") + " --fps 1000 --stream 1");
  INFO(r.out);
  REQUIRE(r.code == 0);
  check_tool_json(s.dir / "out2.json", 2, 1, 1000);

  // The API with 0 samples: no frames, no error.
  const auto sc = two_agents();
  const auto off = run_offline(sc, std::vector<std::vector<float>>(2));
  REQUIRE(off.st == status::ok);
  CHECK(off.frames.empty());
  const auto one = run_offline(sc, std::vector<std::vector<float>>(2, std::vector<float>(1, 1.f)));
  REQUIRE(one.st == status::ok);
  check_frames(one.frames, 2, 1, 30);
}

TEST_CASE("192 kHz 8-channel WAVs (resampled, channels averaged)", "[robustness][wav][cli]") {
  scratch s;
  constexpr std::uint32_t rate = 192000;
  constexpr std::uint16_t ch = 8;
  const double seconds = 2.0;
  const std::size_t frames = static_cast<std::size_t>(seconds * rate);
  for (int agent = 0; agent < 2; ++agent) {
    std::vector<float> x(frames * ch);
    for (std::size_t i = 0; i < frames; ++i) {
      const double t = static_cast<double>(i) / rate;
      const bool on = agent == 0 ? t < 1.0 : t >= 1.0;
      for (std::size_t c = 0; c < ch; ++c)  // each channel its own tone, some near Nyquist of 16 kHz
        x[i * ch + c] = on ? static_cast<float>(0.1 * std::sin(2 * s3gaze::k_pi * (150.0 + 1000.0 * c) * t)) : 0.f;
    }
    s.wav(agent == 0 ? "a.wav" : "b.wav", x, rate, ch, false);
  }
  // What the loader produces (the length the pipeline sees).
  auto w = s3gaze::io::read_wav_16k((s.dir / "a.wav").string());
  REQUIRE(w);
  REQUIRE(w->channels == ch);
  const std::size_t n16 = w->samples.size();
  CHECK(n16 >= 31990);  // 2 s at 16 kHz, give or take the resampler's edge
  CHECK(n16 <= 32010);
  for (float v : w->samples) REQUIRE(std::isfinite(v));
  s.text("scene.json", two_agent_scene());
  const auto r = tool("animate " + s.q("scene.json") + " -o " + s.q("out.json"));
  INFO(r.out);
  REQUIRE(r.code == 0);
  check_tool_json(s.dir / "out.json", 2, n16, 30);
}

// =============================================================================================
// Scene geometry.

TEST_CASE("agents with identical positions", "[robustness][scene]") {
  const std::vector<std::vector<float>> tr = {speech(4.0, 0.2, 1.8), speech(4.0, 2.0, 3.8, 230.0)};
  for (int facing : {0, 1}) {
    CAPTURE(facing);  // 0: facing each other (opposite), 1: both facing the same way
    scene_t sc;
    REQUIRE(sc.agents.push_back(make_agent("a", vec3(0.f, 1.6f, 0.f), vec3(0, 0, 1))));
    REQUIRE(sc.agents.push_back(make_agent("b", vec3(0.f, 1.6f, 0.f), facing ? vec3(0, 0, 1) : vec3(0, 0, -1))));
    const auto off = run_offline(sc, tr);
    REQUIRE(off.init == status::ok);
    REQUIRE(off.st == status::ok);
    check_frames(off.frames, 2, tr[0].size(), 30);
    const auto str = run_stream(sc, tr, 160);
    REQUIRE(str.frames.size() == off.frames.size());
    for (std::size_t i = 0; i < off.frames.size(); ++i) REQUIRE(same(off.frames[i], str.frames[i]));
  }
}

TEST_CASE("a hotspot at an agent's own head, looked at for the whole dialogue", "[robustness][scene]") {
  const std::vector<std::vector<float>> tr = {speech(4.0, 0.2, 1.8), speech(4.0, 2.0, 3.8, 230.0)};
  auto sc = two_agents();
  const auto& a = sc.agents[0];
  for (const vec3& p : {a.eye_midpoint(), a.head_pivot(), a.left_eye()}) {
    scene_t s2 = sc;
    typename scene_t::hotspot_type h;
    h.name = "self";
    REQUIRE(h.keys.push_back({0.0, p, 1.0f}));
    REQUIRE(s2.hotspots.push_back(h));
    tag_span t;
    t.kind = tag_kind::look_at;
    t.agent = 0;
    t.target_hotspot = 1;
    t.start_s = 0.0;
    t.end_s = 4.0;
    // And agent b told to look at agent b itself (the planner must not aim at its own eyes).
    tag_span u = t;
    u.agent = 1;
    u.target_hotspot = -1;
    u.target_agent = 1;
    const tag_span tags[] = {t, u};
    run_inputs in;
    in.tags = s3gaze::span<const tag_span>(tags, 2);
    const auto off = run_offline(s2, tr, in);
    REQUIRE(off.init == status::ok);
    REQUIRE(off.st == status::ok);
    check_frames(off.frames, 2, tr[0].size(), 30);
  }
}

TEST_CASE("the partner stands behind the agent", "[robustness][scene]") {
  const std::vector<std::vector<float>> tr = {speech(5.0, 0.2, 2.0), speech(5.0, 2.3, 4.8, 230.0)};
  for (float behind_x : {0.0f, 0.05f, -0.05f}) {  // dead behind, and just to either side
    CAPTURE(behind_x);
    scene_t sc;
    auto a = make_agent("a", vec3(0.f, 1.6f, 0.f), vec3(0, 0, 1));
    a.initial_partner = 1;
    REQUIRE(sc.agents.push_back(a));
    REQUIRE(sc.agents.push_back(make_agent("b", vec3(behind_x, 1.7f, -1.0f), vec3(0, 0, 1))));
    const auto off = run_offline(sc, tr);
    REQUIRE(off.init == status::ok);
    REQUIRE(off.st == status::ok);
    check_frames(off.frames, 2, tr[0].size(), 30);
  }
}

namespace {
struct eight_config : s3gaze::pipeline::default_config {
  static constexpr std::size_t max_agents = 8;
};
}  // namespace

TEST_CASE("ten agents: a clear capacity error, the largest configurable group (8) runs", "[robustness][scene][cli]") {
  // default_config::max_agents is 4, and pipeline<Config> static_asserts max_agents <= 8, so no
  // configuration holds ten agents: ten must be a clear error, and 8 (the maximum) must work.
  STATIC_REQUIRE(pipe_t::k_max_agents == 4);
  scratch s;
  std::string agents;
  const std::vector<float> x = speech(2.0, 0.2, 1.5);
  for (int i = 0; i < 10; ++i) {
    const double ang = 2 * s3gaze::k_pi * i / 10.0;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  R"(%s{ "name": "g%d", "position": [%.3f, 1.6, %.3f], "facing": [%.3f, 0, %.3f], "audio": "g%d.wav" })",
                  i ? ",\n" : "", i, 1.5 * std::cos(ang), 1.5 * std::sin(ang), -std::cos(ang), -std::sin(ang), i);
    agents += buf;
    s.wav("g" + std::to_string(i) + ".wav", x);
  }
  s.text("scene.json", R"({ "fps": 30, "agents": [)" + agents + "] }");
  const auto r = tool("animate " + s.q("scene.json") + " -o " + s.q("out.json"));
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(contains(r.out, "scene.json"));
  CHECK(contains(r.out, "/agents"));     // the place
  CHECK(contains(r.out, "10 agents"));   // the problem
  CHECK(contains(r.out, "at most 4"));

  // The API: the scene's fixed capacity refuses the fifth agent.
  scene_t sc;
  for (int i = 0; i < 4; ++i) REQUIRE(sc.agents.push_back(make_agent("x", vec3(float(i), 1.6f, 0.f), vec3(0, 0, 1))));
  CHECK_FALSE(sc.agents.push_back(make_agent("y", vec3(9.f, 1.6f, 0.f), vec3(0, 0, 1))));

  // Eight agents in a circle, everybody talking over everybody, with the max config.
  using pipe8 = s3gaze::pipeline::pipeline<eight_config>;
  pipe8::scene_type sc8;
  std::vector<std::vector<float>> tr;
  for (int i = 0; i < 8; ++i) {
    const float ang = static_cast<float>(2 * s3gaze::k_pi * i / 8.0);
    const std::string name = "g" + std::to_string(i);
    REQUIRE(sc8.agents.push_back(make_agent(name.c_str(), vec3(1.5f * std::cos(ang), 1.6f, 1.5f * std::sin(ang)),
                                            vec3(-std::cos(ang), 0, -std::sin(ang)))));
    tr.push_back(speech(4.0, 0.3 * i, 0.3 * i + 1.5, 150.0 + 10 * i));
  }
  const auto off = run_offline<pipe8>(sc8, tr);
  REQUIRE(off.init == status::ok);
  REQUIRE(off.st == status::ok);
  check_frames(off.frames, 8, tr[0].size(), 30);
}

TEST_CASE("hotspots moving faster than the eyes can follow", "[robustness][scene]") {
  // A salient hotspot that jumps 4 m sideways (about 100 deg of visual angle at 2 m) every
  // 50 ms, and one circling the agents at 20 rev/s; agent a is told to look at the jumper for
  // the whole dialogue, b at the circler.
  const double seconds = 3.2;
  auto sc = two_agents();
  typename scene_t::hotspot_type jump, circle;
  jump.name = "jumper";
  circle.name = "circler";
  for (std::size_t k = 0; k < scene_t::k_max_keys; ++k) {
    const double t = k * seconds / (scene_t::k_max_keys - 1);
    REQUIRE(jump.keys.push_back({t, vec3(k % 2 ? 2.f : -2.f, 1.6f, 2.f), 1.0f}));
    const double ang = 2 * s3gaze::k_pi * 20.0 * t + 0.3 * k;  // 20 rev/s, sampled with aliasing
    REQUIRE(circle.keys.push_back({t, vec3(float(1.5 * std::cos(ang)), 1.6f, float(1.5 * std::sin(ang))), 1.0f}));
  }
  REQUIRE(sc.hotspots.push_back(jump));
  REQUIRE(sc.hotspots.push_back(circle));
  tag_span t;
  t.kind = tag_kind::look_at;
  t.agent = 0;
  t.target_hotspot = 1;
  t.start_s = 0.0;
  t.end_s = seconds;
  tag_span u = t;
  u.agent = 1;
  u.target_hotspot = 2;
  const tag_span tags[] = {t, u};
  run_inputs in;
  in.tags = s3gaze::span<const tag_span>(tags, 2);
  in.fps = 100;  // one frame per control tick: frame-to-frame steps are the motion's own
  const std::vector<std::vector<float>> tr = {speech(seconds, 0.2, 1.5), speech(seconds, 1.7, 3.1, 230.0)};
  const auto off = run_offline(sc, tr, in);
  REQUIRE(off.init == status::ok);
  REQUIRE(off.st == status::ok);
  check_frames(off.frames, 2, tr[0].size(), 100);
  // The gaze (head + eye) moves by sub-movements, not by teleporting to wherever the hotspot
  // happens to be, and a saturated eye does not flip from one limit to the other when the
  // point crosses the back of the head (it used to: 90 deg between two frames). Bound: 20 deg
  // per 10 ms frame. Measured here: 15.3 deg (1530 deg/s, head and eyes turning together),
  // which is above human saccade peak velocities (~700 deg/s): a calibration question for
  // the motion layer, not a discontinuity.
  double max_step = 0;
  for (std::size_t k = 1; k < off.frames.size() / 2; ++k)
    for (std::size_t a = 0; a < 2; ++a) {
      const agent_frame& p = off.frames[2 * (k - 1) + a];
      const agent_frame& c = off.frames[2 * k + a];
      for (int e = 0; e < 2; ++e) {
        const float* pe = e ? p.eye_right : p.eye_left;
        const float* ce = e ? c.eye_right : c.eye_left;
        const double dp = (c.head[0] + ce[0]) - (p.head[0] + pe[0]);
        const double dy = (c.head[1] + ce[1]) - (p.head[1] + pe[1]);
        max_step = std::max(max_step, std::hypot(dp, dy));
      }
    }
  INFO("largest gaze step per 10 ms frame: " << s3gaze::rad2deg(max_step) << " deg");
  CHECK(s3gaze::rad2deg(max_step) <= 20.0);
}

// =============================================================================================
// Scripts.

TEST_CASE("tags covering the whole dialogue (API): every gaze and gesture kind at once", "[robustness][script]") {
  const double seconds = 4.0;
  const auto sc = two_agents();
  std::vector<tag_span> tags;
  for (int agent = 0; agent < 2; ++agent)
    for (std::size_t k = 0; k < s3gaze::gaze::k_tag_kind_count; ++k) {
      tag_span t;
      t.kind = static_cast<tag_kind>(k);
      t.agent = agent;
      t.start_s = 0.0;
      t.end_s = seconds;
      if (t.kind == tag_kind::look_at) {
        if (agent == 0) t.target_hotspot = 0;
        else t.target_agent = 0;
      }
      if (t.kind == tag_kind::nod || t.kind == tag_kind::shake) t.end_s = t.start_s;  // point tags
      tags.push_back(t);
      // The same again at the very end of the stream, and past it.
      t.start_s = t.kind == tag_kind::nod || t.kind == tag_kind::shake ? seconds : seconds - 0.01;
      t.end_s = t.kind == tag_kind::nod || t.kind == tag_kind::shake ? seconds : seconds + 10.0;
      tags.push_back(t);
    }
  run_inputs in;
  in.tags = tags;
  const std::vector<std::vector<float>> tr = {speech(seconds, 0.0, seconds), speech(seconds, 0.0, seconds, 230.0)};
  const auto off = run_offline(sc, tr, in);
  REQUIRE(off.init == status::ok);
  REQUIRE(off.st == status::ok);
  check_frames(off.frames, 2, tr[0].size(), 30);
  const auto str = run_stream(sc, tr, 160, in);
  REQUIRE(str.frames.size() == off.frames.size());
  for (std::size_t i = 0; i < off.frames.size(); ++i) REQUIRE(same(off.frames[i], str.frames[i]));
}

TEST_CASE("a tagged script whose tags cover the whole dialogue (tool)", "[robustness][script][cli]") {
  scratch s;
  s.wav("a.wav", speech(3.0, 0.2, 1.4));
  s.wav("b.wav", speech(3.0, 1.7, 2.8, 230.0));
  s.text("a.json", R"({"segments":[{"start":0.2,"end":1.4,"text":" Hello there my friend.","words":[
      {"word":" Hello","start":0.2,"end":0.5},{"word":" there","start":0.55,"end":0.8},
      {"word":" my","start":0.85,"end":1.0},{"word":" friend.","start":1.05,"end":1.4}]}]})");
  s.text("b.json", R"({"segments":[{"start":1.7,"end":2.8,"text":" Yes indeed.","words":[
      {"word":" Yes","start":1.7,"end":2.1},{"word":" indeed.","start":2.2,"end":2.8}]}]})");
  // Every word of both lines inside nested tags; a's open across its whole line.
  s.text("script.txt",
         "a: <aversion><avert-up><look-at:lamp><nod amp=10 dur=0.6>Hello there my friend.</nod></look-at></avert-up></aversion>\n"
         "b: <no-aversion><look-at:a><tilt>Yes indeed.</tilt></look-at></no-aversion>\n");
  const std::string scene = R"({ "fps": 30, "script": "script.txt",
  "agents": [
    { "name": "a", "position": [-0.6, 1.6, 0.0], "facing": [1, 0, 0], "audio": "a.wav", "transcript": "a.json" },
    { "name": "b", "position": [0.6, 1.65, 0.0], "facing": [-1, 0, 0], "audio": "b.wav", "transcript": "b.json" }
  ],
  "hotspots": [ { "name": "lamp", "position": [0.0, 2.2, 1.5], "salience": 0.4 } ]
})";
  s.text("scene.json", scene);
  auto r = tool("animate " + s.q("scene.json") + " -o " + s.q("out.json"));
  INFO(r.out);
  REQUIRE(r.code == 0);
  check_tool_json(s.dir / "out.json", 2, 3 * 16000, 30);
  r = tool("animate " + s.q("scene.json") + " -o " + s.q("out_s.json") + " --stream 160");
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(slurp(s.dir / "out_s.json") == slurp(s.dir / "out.json"));
}

// =============================================================================================
// A long stream (short version of examples/long_stream.cpp, which runs eight hours).


namespace {

// Deterministic two-agent dialogue, generated on the fly (the same generator as
// examples/long_stream.cpp): alternating turns (1-6 s) of syllable bursts (120-300 ms, pitch
// ~125 / ~210 Hz with harmonics, raised-cosine envelope), pauses of 40-200 ms, turn gaps of
// 0.2-1.2 s, a -70 dB noise floor.
class dialogue_synth {
 public:
  explicit dialogue_synth(std::uint64_t seed) : m_rng(seed) { next_turn(); }
  void fill(float* a, float* b, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      float s = 0.f;
      if (m_in_syllable) {
        const double u = static_cast<double>(m_pos) / static_cast<double>(m_len);
        const double env = 0.5 - 0.5 * std::cos(2.0 * s3gaze::k_pi * u);
        m_phase += 2.0 * s3gaze::k_pi * m_f0 * (1.0 + 0.05 * std::sin(s3gaze::k_pi * u)) / 16000.0;
        if (m_phase > 2.0 * s3gaze::k_pi) m_phase -= 2.0 * s3gaze::k_pi;
        s = static_cast<float>(0.3 * env * (std::sin(m_phase) + 0.5 * std::sin(2 * m_phase) + 0.25 * std::sin(3 * m_phase)));
      }
      const float n0 = static_cast<float>(m_rng.uniform(-3e-4, 3e-4));
      const float n1 = static_cast<float>(m_rng.uniform(-3e-4, 3e-4));
      a[i] = (m_speaker == 0 ? s : 0.f) + n0;
      b[i] = (m_speaker == 1 ? s : 0.f) + n1;
      if (++m_pos >= m_len) advance();
    }
  }

 private:
  void next_turn() {
    m_speaker = m_rng.bernoulli(0.8) ? 1 - m_speaker : m_speaker;
    m_turn_left = static_cast<std::size_t>(m_rng.uniform(1.0, 6.0) * 16000.0);
    m_f0 = (m_speaker == 0 ? 125.0 : 210.0) * m_rng.uniform(0.9, 1.1);
    start_segment(true);
  }
  void start_segment(bool syllable) {
    m_in_syllable = syllable;
    m_pos = 0;
    m_len = static_cast<std::size_t>((syllable ? m_rng.uniform(0.12, 0.30) : m_rng.uniform(0.04, 0.20)) * 16000.0);
  }
  void advance() {
    m_turn_left = m_turn_left > m_len ? m_turn_left - m_len : 0;
    if (m_turn_left == 0 && m_in_syllable) {
      m_in_syllable = false;
      m_pos = 0;
      m_len = static_cast<std::size_t>(m_rng.uniform(0.2, 1.2) * 16000.0);
      m_gap = true;
      return;
    }
    if (m_gap) {
      m_gap = false;
      next_turn();
      return;
    }
    start_segment(!m_in_syllable);
  }
  s3gaze::rng m_rng;
  int m_speaker = 1;
  bool m_in_syllable = false, m_gap = false;
  std::size_t m_pos = 0, m_len = 1, m_turn_left = 0;
  double m_f0 = 125.0, m_phase = 0.0;
};

long rss_kib() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return -1;
  long size = 0, resident = 0;
  const int n = std::fscanf(f, "%ld %ld", &size, &resident);
  std::fclose(f);
  return n == 2 ? resident * (sysconf(_SC_PAGESIZE) / 1024) : -1;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

TEST_CASE("long stream: 10 minutes in 10 ms blocks, no allocation, flat memory, no time drift", "[robustness][stream]") {
  // 10 min = 60000 blocks of 160 samples (about 1-2 s in Release). Windows: the first minute
  // after a 10 s warm-up, and the last minute.
  constexpr std::size_t k_block = 160, k_blocks = 60000, k_warm = 1000, k_win = 6000;
  const auto sc = two_agents();
  run_inputs in;
  in.seed = 7;
  auto p = std::make_unique<pipe_t>();
  REQUIRE(p->init(sc, in) == status::ok);
  std::vector<agent_frame> out(p->max_frames(k_block) * 2);
  std::vector<agent_frame> tail(p->frame_count(pipe_t::k_latency_samples + 4 * k_block) * 2 + 64);
  std::vector<double> first(k_win, 0.0), last(k_win, 0.0);  // touched before any RSS reading
  dialogue_synth synth(2026);
  float x0[k_block], x1[k_block];
  std::size_t frames = 0, bad = 0, errors = 0;
  long rss_warm = -1;
  long long allocs = -1;
  {
    s3gaze_test::alloc_guard g;
    for (std::size_t i = 0; i < k_blocks; ++i) {
      synth.fill(x0, x1, k_block);
      s3gaze::span<const float> bl[2] = {{x0, k_block}, {x1, k_block}};
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = p->process(s3gaze::span<const s3gaze::span<const float>>(bl, 2), out);
      const auto t1 = std::chrono::steady_clock::now();
      const double us = std::chrono::duration<double, std::micro>(t1 - t0).count();
      errors += r.st != status::ok;
      if (i >= k_warm && i < k_warm + k_win) first[i - k_warm] = us;
      if (i >= k_blocks - k_win) last[i - (k_blocks - k_win)] = us;
      if (i + 1 == k_warm) rss_warm = rss_kib();
      for (std::size_t k = 0; k < r.frames * 2; ++k) bad += !finite(out[k]);
      frames += r.frames;
    }
    allocs = g.count();
  }
  const long rss_end = rss_kib();
  const auto r = p->finish(tail);
  REQUIRE(r.st == status::ok);
  for (std::size_t k = 0; k < r.frames * 2; ++k) bad += !finite(tail[k]);
  frames += r.frames;
  CHECK(errors == 0);
  CHECK(bad == 0);
  CHECK(frames == p->frame_count(k_blocks * k_block));
  CHECK(frames == 18000);  // 600 s at 30 fps
  // The streaming hot path allocates nothing (pipeline.hpp's contract), so memory cannot grow
  // with the stream; RSS is a second, coarser check: at most 256 KiB (64 pages) of growth
  // between 10 s and 10 min, which allows stack/page-touch noise but not a per-block leak
  // (a leak of even 8 bytes per block would be 460 KiB here). The 8-hour figures are in
  // bench/README.md ("robustness").
  CHECK(allocs == 0);
  REQUIRE(rss_warm > 0);
  INFO("rss after 10 s: " << rss_warm << " KiB, after 10 min: " << rss_end << " KiB");
#if defined(__SANITIZE_ADDRESS__) || S3GAZE_ROBUST_HAS_ASAN
  // AddressSanitizer's shadow memory and quarantine make RSS meaningless; allocs == 0 above
  // still holds there.
  (void)rss_end;
#else
  CHECK(rss_end - rss_warm <= 256);
#endif
  // Per-block time: the median of the last minute within 2x that of the first minute. Medians,
  // because on a shared machine single blocks are preempted for milliseconds (the mean and max
  // measure the scheduler); a per-block cost growing with the stream length (a scan of
  // everything seen so far) would show as a ratio far above 2 after 60000 blocks.
  const double m_first = median(first), m_last = median(last);
  INFO("median per-block time: first minute " << m_first << " us, last minute " << m_last << " us");
  CHECK(m_first > 0.0);
  CHECK(m_last <= 2.0 * m_first);
}
