// SPDX-License-Identifier: MIT
// Replaceable parts of the real animator (pipeline/contract.hpp): the run-time parameters reach
// the slots through pipeline::animator_slot() before init() or through the animator's settings
// type; the sub-movement shape (velocity_profile) and the head solver (head_ik) are honoured;
// replacing a part by an identical one changes no bit.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include <s3gaze/pipeline/pipeline.hpp>

namespace sp = s3gaze::pipeline;
namespace motion = s3gaze::motion;
namespace ik = s3gaze::ik;

namespace {

template <class Scene>
Scene dyad() {
  Scene sc;
  s3gaze::gaze::agent a, b;
  a.name = "alice";
  a.position = s3gaze::vec3(-0.6f, 1.6f, 0.f);
  a.facing = s3gaze::vec3(1.f, 0.f, 0.f);
  b.name = "bob";
  b.position = s3gaze::vec3(0.6f, 1.7f, 0.f);
  b.facing = s3gaze::vec3(-1.f, 0.f, 0.f);
  sc.agents.push_back(a);
  sc.agents.push_back(b);
  return sc;
}

// Alternating 2.5 s turns of a harmonic tone with a 4 Hz syllable envelope.
void dialogue(double seconds, std::vector<float>& a, std::vector<float>& b) {
  const std::size_t n = static_cast<std::size_t>(seconds * 16000);
  a.assign(n, 0.f);
  b.assign(n, 0.f);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / 16000.0;
    const double cyc = std::fmod(t, 5.8);
    const bool first = cyc < 2.9;
    if ((first ? cyc : cyc - 2.9) >= 2.5) continue;
    const double env = 0.5 + 0.5 * std::sin(2 * 3.14159265358979 * 4.0 * t);
    const double f0 = first ? 200.0 : 120.0;
    (first ? a : b)[i] = static_cast<float>(0.2 * env * std::sin(2 * 3.14159265358979 * f0 * t));
  }
}

template <class Config, class Setup>
std::vector<sp::agent_frame> run(Setup&& setup) {
  using pipe = sp::pipeline<Config>;
  const auto sc = dyad<typename pipe::scene_type>();
  std::vector<float> a, b;
  dialogue(9.0, a, b);
  auto p = std::make_unique<pipe>();
  setup(*p);
  sp::run_inputs in;
  in.fps = 60.0;
  in.seed = 11;
  REQUIRE(p->init(sc, in) == s3gaze::status::ok);
  std::vector<sp::agent_frame> out(p->frame_count(a.size()) * 2);
  s3gaze::span<const float> tr[2] = {s3gaze::span<const float>(a.data(), a.size()),
                                     s3gaze::span<const float>(b.data(), b.size())};
  const auto r = p->run(s3gaze::span<const s3gaze::span<const float>>(tr, 2), out);
  REQUIRE(r.st == s3gaze::status::ok);
  REQUIRE(r.frames * 2 == out.size());
  return out;
}
template <class Config>
std::vector<sp::agent_frame> run() {
  return run<Config>([](auto&) {});
}

bool same_bits(const std::vector<sp::agent_frame>& x, const std::vector<sp::agent_frame>& y) {
  if (x.size() != y.size()) return false;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const sp::agent_frame &f = x[i], &g = y[i];
    if (std::memcmp(f.head, g.head, sizeof f.head) || std::memcmp(f.eye_left, g.eye_left, sizeof f.eye_left) ||
        std::memcmp(f.eye_right, g.eye_right, sizeof f.eye_right) || f.state != g.state ||
        std::memcmp(&f.blink, &g.blink, sizeof f.blink))
      return false;
  }
  return true;
}

// The largest frame-to-frame head change (radians), a measure of the head's speed.
double max_head_step(const std::vector<sp::agent_frame>& x) {
  double m = 0.0;
  for (std::size_t i = 2; i < x.size(); ++i)
    for (int k = 0; k < 2; ++k) m = std::max(m, static_cast<double>(std::fabs(x[i].head[k] - x[i - 2].head[k])));
  return m;
}

// The head's path length (radians, pitch and yaw), a measure of how much it moves.
double head_path(const std::vector<sp::agent_frame>& x) {
  double m = 0.0;
  for (std::size_t i = 2; i < x.size(); ++i)
    for (int k = 0; k < 2; ++k) m += std::fabs(x[i].head[k] - x[i - 2].head[k]);
  return m;
}

struct slow_head_settings : motion::controller_defaults {
  static motion::controller_params params() noexcept {
    motion::controller_params p;
    p.head_duration_s = 1.5;
    p.head_peak_velocity = s3gaze::deg2rad(40.0);
    return p;
  }
};
// No rhythmic head, so the head moves only with the gaze (and the listener nods of the
// backchannel layer, the same in every run here).
struct no_rhythm {
  void reset() noexcept {}
  void step(const s3gaze::audio::feature_frame&, s3gaze::ik::head_anglesf&) noexcept {}
};
using quiet = sp::default_config::with<sp::slot::rhythm<no_rhythm>>;

struct same_jerk : motion::minimum_jerk {};  // the default shape under another name
// Constant velocity: no bell (a velocity step at both ends).
struct constant_velocity {
  static constexpr double k_peak_velocity = 1.0;
  static double position(double tau) noexcept { return tau <= 0.0 ? 0.0 : (tau >= 1.0 ? 1.0 : tau); }
  static double velocity(double t0, double tf, double t) noexcept { return t > t0 && t < tf ? 1.0 / (tf - t0) : 0.0; }
};

}  // namespace

TEST_CASE("animator parameters set through animator_slot() before init() reach the controller", "[pipeline][slots]") {
  // The listener nods are added to the head outside the animator: off, so the head's fastest
  // step is the controller's.
  const auto nods_off = [](auto& p) {
    for (std::size_t a = 0; a < 2; ++a) p.backchannel(a).enabled = false;
  };
  const auto base = run<quiet>(nods_off);
  const auto slow = run<quiet>([&](auto& p) {
    nods_off(p);
    for (std::size_t a = 0; a < 2; ++a) {
      p.animator_slot(a).params.head_duration_s = 1.5;
      p.animator_slot(a).params.head_peak_velocity = s3gaze::deg2rad(40.0);
    }
  });
  CHECK_FALSE(same_bits(base, slow));
  CHECK(max_head_step(slow) < max_head_step(base));  // a slower head
  // the same parameters from the configuration (the animator's settings) give the same bits
  using cfg = quiet::with<sp::slot::animator<sp::s3_animator<slow_head_settings>>>;
  CHECK(same_bits(run<cfg>(nods_off), slow));
  // head-contribution weights through the slot: a head that holds still (all weight on the
  // current head) moves less than the default
  const auto still = run<quiet>([&](auto& p) {
    nods_off(p);
    for (std::size_t a = 0; a < 2; ++a) p.animator_slot(a).head_ik().weights = ik::head_weights{0.0, 1.0, 0.0};
  });
  CHECK_FALSE(same_bits(base, still));
  CHECK(head_path(still) < head_path(base));
}

TEST_CASE("init() keeps what was set on the slots", "[pipeline][slots]") {
  auto p = std::make_unique<sp::pipeline<>>();
  p->animator_slot(1).params.eye_gain = 1.0;
  p->animator_slot(1).head_ik().weights.w_e = 0.5;
  sp::run_inputs in;
  REQUIRE(p->init(dyad<sp::pipeline<>::scene_type>(), in) == s3gaze::status::ok);
  CHECK(p->animator_slot(1).params.eye_gain == 1.0);
  CHECK(p->animator_slot(1).head_ik().weights.w_e == 0.5);
  CHECK(p->animator_slot(0).params.eye_gain == motion::controller_params{}.eye_gain);
}

TEST_CASE("the listener-backchannel layer nods the listener's head, backchannel(a).enabled = false before init() removes it",
          "[pipeline][slots]") {
  // The test dialogue: alternating 2.5 s turns with 0.4 s pauses, so each agent listens to 2.5 s
  // of speech and a pause (>= cue_s = 0.2 s) about every 5.8 s: nods at 4 of 5 of them.
  const auto on = run<quiet>();
  const auto off = run<quiet>([](auto& p) {
    for (std::size_t a = 0; a < 2; ++a) p.backchannel(a).enabled = false;
  });
  CHECK_FALSE(same_bits(on, off));
  // The gaze decisions are the same; the head pitch goes down (pitch + is down) by a nod's
  // amplitude (2-7 deg) where the layer nods, and only while the agent does not speak at the
  // nod's start.
  double most_down[2] = {0.0, 0.0};
  for (std::size_t i = 0; i < on.size(); ++i) {
    REQUIRE(on[i].state == off[i].state);
    REQUIRE(on[i].target == off[i].target);
    most_down[i % 2] = std::max(most_down[i % 2], static_cast<double>(on[i].head[0] - off[i].head[0]));
  }
  for (int a = 0; a < 2; ++a) {
    INFO("agent " << a << ": the nods' largest pitch " << s3gaze::rad2deg(most_down[a]) << " deg");
    CHECK(most_down[a] > s3gaze::deg2rad(1.5));
    CHECK(most_down[a] < s3gaze::deg2rad(7.5));
  }
  // Off: the same bits as a layer whose nods never happen (p_nod = 0).
  const auto never = run<quiet>([](auto& p) {
    for (std::size_t a = 0; a < 2; ++a) p.backchannel(a).params.p_nod = 0.0;
  });
  CHECK(same_bits(never, off));
  // init() keeps what was set.
  auto p = std::make_unique<sp::pipeline<>>();
  p->backchannel(1).enabled = false;
  p->backchannel(0).params.p_nod = 0.25;
  sp::run_inputs in;
  REQUIRE(p->init(dyad<sp::pipeline<>::scene_type>(), in) == s3gaze::status::ok);
  CHECK_FALSE(p->backchannel(1).enabled);
  CHECK(p->backchannel(0).enabled);
  CHECK(p->backchannel(0).params.p_nod == 0.25);
  CHECK(p->backchannel(1).params.p_nod == sp::listener_backchannel_law().p_nod);
}

TEST_CASE("the velocity profile slot shapes every sub-movement, and the same shape changes nothing", "[pipeline][slots]") {
  const auto base = run<sp::default_config>();
  CHECK(same_bits(run<sp::default_config::with<sp::slot::velocity_profile<same_jerk>>>(), base));
  CHECK(same_bits(run<sp::default_config::with<>>(), base));
  const auto linear = run<sp::default_config::with<sp::slot::velocity_profile<constant_velocity>>>();
  CHECK_FALSE(same_bits(linear, base));
  // the state and p_avert do not depend on the motion layer
  REQUIRE(linear.size() == base.size());
  std::size_t same_state = 0;
  for (std::size_t i = 0; i < base.size(); ++i) same_state += base[i].state == linear[i].state;
  CHECK(same_state == base.size());
}
