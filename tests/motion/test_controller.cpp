// SPDX-License-Identifier: MIT
// Tests of motion::gaze_controller: settling, limits, targets behind, head share, smooth
// velocity, main sequence, head lag, VOR, microsaccade and blink statistics, gestures,
// determinism and allocation.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <s3gaze/core/rng.hpp>
#include <s3gaze/motion/gaze_controller.hpp>

#include "support/alloc_counter.hpp"

using namespace s3gaze;
using namespace s3gaze::motion;
using ik::mat3d;

namespace {
double deg(double r) { return rad2deg(r); }
double rad(double d) { return deg2rad(d); }

mat3d random_rotation(rng& r) {
  Eigen::Quaterniond q(r.normal(), r.normal(), r.normal(), r.normal());
  q.normalize();
  return q.toRotationMatrix();
}

// World position and line of sight of each eye in a frame.
struct eye_rays {
  vec3d pos[2], dir[2];
};
eye_rays rays(const agent_rig& rig, const frame_pose& f) {
  const mat3d wfh = rig.world_from_body * ik::head_rotation(f.head);
  eye_rays e;
  e.pos[0] = rig.head_pivot_world + wfh * rig.eyes.left_offset();
  e.pos[1] = rig.head_pivot_world + wfh * rig.eyes.right_offset();
  e.dir[0] = wfh * ik::direction(f.eye_left);
  e.dir[1] = wfh * ik::direction(f.eye_right);
  return e;
}
double gaze_error(const agent_rig& rig, const frame_pose& f, const vec3d& target) {
  const eye_rays e = rays(rig, f);
  return std::max(ik::angle_between(e.dir[0], target - e.pos[0]), ik::angle_between(e.dir[1], target - e.pos[1]));
}
bool finite(const frame_pose& f) {
  return std::isfinite(f.head.pitch) && std::isfinite(f.head.yaw) && std::isfinite(f.head.roll) &&
         std::isfinite(f.eye_left.yaw) && std::isfinite(f.eye_left.pitch) && std::isfinite(f.eye_right.yaw) &&
         std::isfinite(f.eye_right.pitch) && std::isfinite(f.look_at_world.x()) && std::isfinite(f.blink);
}
// Gaze direction (yaw, pitch) of the look-at point relative to the body, from the pivot.
ik::yaw_pitch gaze_of(const agent_rig& rig, const frame_pose& f) {
  return ik::angles_of(rig.world_from_body.transpose() * (f.look_at_world - rig.head_pivot_world));
}
agent_rig front_rig() {
  agent_rig r;
  r.head_pivot_world = vec3d(0.0, 1.5, 0.0);
  return r;
}
vec3d point_at(const agent_rig& rig, double yaw_deg, double pitch_deg, double dist) {
  return rig.head_pivot_world + rig.world_from_body * (ik::direction(rad(yaw_deg), rad(pitch_deg)) * dist);
}
}  // namespace

TEST_CASE("property: any reachable target, start pose and body transform settles within 0.35 deg",
          "[motion][controller]") {
  rng r(2024);
  controller_params p;
  // settled, the gaze is off its target only by the fixational offset, which microsaccades keep
  // within their radius (0.35 deg); 1e-4 deg of slack for float rounding
  const double tol = deg(p.microsaccade.radius) + 1e-4;
  double worst = 0.0, worst_exact = 0.0;
  for (int trial = 0; trial < 400; ++trial) {
    // odd trials without microsaccades: then the eyes land exactly (the last eye sub-movement
    // is exact once close), up to float rounding of the rig arithmetic
    p.microsaccades = (trial % 2 == 0);
    agent_rig rig;
    rig.world_from_body = random_rotation(r);
    rig.head_pivot_world = vec3d(r.uniform(-5, 5), r.uniform(0, 2), r.uniform(-5, 5));
    gaze_controller<> c;
    REQUIRE(c.init(p, rig, 100 + trial) == status::ok);
    // random starting pose
    c.set_pose(ik::head_angles{r.uniform(-0.6, 0.6), r.uniform(-1.1, 1.1), 0.0},
               point_at(rig, r.uniform(-100, 100), r.uniform(-50, 50), r.uniform(0.5, 4)));
    // a target reachable by construction: head inside its range, mid-eye direction inside
    // 40 / 30 deg (the soft knee of the eye motor range) minus the vergence of the nearest
    // distance
    const ik::head_angles ht{rad(r.uniform(-40, 45)), rad(r.uniform(-70, 70)), 0.0};
    const ik::yaw_pitch et{rad(r.uniform(-36, 36)), rad(r.uniform(-26, 26))};
    const double dist = r.uniform(0.5, 4.0);
    const vec3d target = rig.head_pivot_world +
                         rig.world_from_body * ik::head_rotation(ht) * (rig.eyes.center_offset + ik::direction(et) * dist);
    gaze_command cmd;
    cmd.t_s = 0.5;
    cmd.point_world = target;
    cmd.kind = static_cast<gaze_kind>(trial % 5);
    cmd.dwell_s = (trial % 3 == 0) ? -1.0 : r.uniform(0.1, 3.0);
    REQUIRE(c.push_target(cmd));
    for (int k = 0; k <= 350; ++k) {
      const frame_pose f = c.step(k / 100.0);
      REQUIRE(finite(f));
      REQUIRE(p.head_limits.contains(f.head));
      REQUIRE(p.eye_limits.contains(f.eye_left));
      REQUIRE(p.eye_limits.contains(f.eye_right));
      if (f.t_s >= 2.5) {
        const double e = gaze_error(rig, f, target);
        worst = std::max(worst, e);
        if (!p.microsaccades) {
          worst_exact = std::max(worst_exact, e);
          REQUIRE(deg(e) < 1e-3);
        }
        INFO("trial " << trial << " t " << f.t_s << " error " << deg(e) << " deg; head " << deg(f.head.yaw) << " " << deg(f.head.pitch) << " eyes " << deg(f.eye_left.yaw) << " " << deg(f.eye_left.pitch) << " " << deg(f.eye_right.yaw) << " " << deg(f.eye_right.pitch) << " want head " << deg(ht.yaw) << " " << deg(ht.pitch) << " eye " << deg(et.yaw) << " " << deg(et.pitch) << " dist " << dist);
        REQUIRE(deg(e) < tol);
      }
    }
  }
  INFO("worst settled error " << deg(worst) << " deg; without microsaccades " << deg(worst_exact) << " deg");
  CHECK(deg(worst) < tol);
}

TEST_CASE("targets behind the character: no NaN, no flip, limits held", "[motion][controller]") {
  const controller_params p;
  const agent_rig rig = front_rig();
  gaze_controller<> c;
  REQUIRE(c.init(p, rig, 9) == status::ok);
  gaze_command cmd;
  cmd.t_s = 0.2;
  cmd.point_world = vec3d(0.3, 1.5, -2.0);  // behind, slightly to the left
  REQUIRE(c.push_target(cmd));
  double prev_yaw = 0.0;
  for (int k = 0; k <= 800; ++k) {
    const double t = k / 100.0;
    if (t > 3.0 && t <= 6.0) {  // sweep across the back to the right side, slowly
      const double x = 0.3 - 0.6 * (t - 3.0) / 3.0;
      c.update_target_point(vec3d(x, 1.5, -2.0));
    }
    if (k == 650) {  // and a new command directly behind-right
      gaze_command c2 = cmd;
      c2.t_s = t;
      c2.point_world = vec3d(-0.35, 1.5, -2.0);
      REQUIRE(c.push_target(c2));
    }
    const frame_pose f = c.step(t);
    REQUIRE(finite(f));
    REQUIRE(p.head_limits.contains(f.head));
    REQUIRE(p.eye_limits.contains(f.eye_left));
    REQUIRE(p.eye_limits.contains(f.eye_right));
    // the head never jumps (a flip would be 150 deg in one frame)
    REQUIRE(std::fabs(f.head.yaw - prev_yaw) < rad(3.0));
    prev_yaw = f.head.yaw;
    if (t > 1.5) {
      REQUIRE(f.head.yaw > p.head_limits.yaw_max - rad(1.0));  // stays turned to the left
      REQUIRE(f.eye_left.yaw > rad(40));
    }
  }
  // random targets anywhere, including behind, from random starts: finite and in range
  rng r(77);
  for (int trial = 0; trial < 40; ++trial) {
    gaze_controller<> g;
    REQUIRE(g.init(p, rig, trial) == status::ok);
    for (int k = 0; k < 10; ++k) {
      gaze_command q;
      q.t_s = 0.3 * k;
      q.point_world = rig.head_pivot_world + vec3d(r.normal(), r.normal(), r.normal()) * r.uniform(0.05, 3.0);
      REQUIRE(g.push_target(q));
    }
    for (int k = 0; k <= 400; ++k) {
      const frame_pose f = g.step(k / 100.0);
      REQUIRE(finite(f));
      REQUIRE(p.head_limits.contains(f.head));
      REQUIRE(p.eye_limits.contains(f.eye_left));
      REQUIRE(p.eye_limits.contains(f.eye_right));
    }
  }
}

namespace {
// Runs a single held shift to (yaw_deg, 0) from looking straight ahead; returns the
// gaze-driven head yaw share once settled.
double held_share(double yaw_deg) {
  controller_params p;
  const agent_rig rig = front_rig();
  gaze_controller<> c;
  REQUIRE(c.init(p, rig, 5) == status::ok);
  gaze_command cmd;
  cmd.t_s = 0.1;
  cmd.point_world = point_at(rig, yaw_deg, 0.0, 2.0);
  cmd.dwell_s = 3.0;
  REQUIRE(c.push_target(cmd));
  frame_pose f;
  for (int k = 0; k <= 300; ++k) f = c.step(k / 100.0);
  return f.head.yaw / rad(yaw_deg);
}
}  // namespace

TEST_CASE("head share of a held shift: < 10% at 10 deg, > 30% at 40 deg", "[motion][controller]") {
  const double s10 = held_share(10.0), s40 = held_share(40.0), sm40 = held_share(-40.0);
  INFO("share 10 deg " << s10 << ", 40 deg " << s40 << ", -40 deg " << sm40);
  CHECK(s10 < 0.10);
  CHECK(s10 >= 0.0);
  CHECK(s40 > 0.30);
  CHECK(sm40 > 0.30);
}

namespace {
struct trace {
  std::vector<double> t, gaze_yaw, head_yaw, eye_yaw;
};
trace run_shift(double yaw_deg, std::uint64_t seed, double fps, double t_end, bool microsaccades = true) {
  controller_params p;
  p.microsaccades = microsaccades;
  const agent_rig rig = front_rig();
  gaze_controller<> c;
  REQUIRE(c.init(p, rig, seed) == status::ok);
  gaze_command cmd;
  cmd.t_s = 0.2;
  cmd.point_world = point_at(rig, yaw_deg, 0.0, 2.0);
  cmd.dwell_s = 3.0;
  REQUIRE(c.push_target(cmd));
  trace tr;
  const int n = static_cast<int>(t_end * fps);
  for (int k = 0; k <= n; ++k) {
    const frame_pose f = c.step(k / fps);
    tr.t.push_back(f.t_s);
    tr.gaze_yaw.push_back(gaze_of(rig, f).yaw);
    tr.head_yaw.push_back(f.head.yaw);
    tr.eye_yaw.push_back(f.eye_left.yaw);
  }
  return tr;
}
std::vector<double> velocity(const std::vector<double>& x, double fps) {
  std::vector<double> v(x.size() - 1);
  for (std::size_t i = 0; i + 1 < x.size(); ++i) v[i] = (x[i + 1] - x[i]) * fps;
  return v;
}
double peak_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::fabs(x));
  return m;
}
double onset(const std::vector<double>& v, double frac, double fps) {
  const double th = frac * peak_abs(v);
  for (std::size_t i = 0; i < v.size(); ++i)
    if (std::fabs(v[i]) > th) return i / fps;
  return -1.0;
}
}  // namespace

TEST_CASE("velocity profiles are smooth: no step in velocity", "[motion][controller]") {
  const double fps = 2000.0;
  for (double amp : {8.0, 25.0, 40.0, 70.0}) {
    const trace tr = run_shift(amp, 31, fps, 2.0);
    for (const auto* x : {&tr.gaze_yaw, &tr.head_yaw, &tr.eye_yaw}) {
      const std::vector<double> v = velocity(*x, fps);
      const double pk = peak_abs(v);
      double max_dv = 0.0;
      for (std::size_t i = 0; i + 1 < v.size(); ++i) max_dv = std::max(max_dv, std::fabs(v[i + 1] - v[i]));
      INFO("amplitude " << amp << " deg: peak " << deg(pk) << " deg/s, largest change between 0.5 ms samples "
                        << deg(max_dv) << " deg/s");
      REQUIRE(pk > 0.0);
      // A velocity step would change v by a large fraction of the peak within one sample; a
      // minimum-jerk bell of the shortest (100 ms) duration changes by at most
      // 5.77/1.875 * peak * dt / D = 1.5% of the peak per 0.5 ms sample.
      REQUIRE(max_dv < 0.05 * pk);
    }
  }
}

TEST_CASE("eye peak velocity stays on the saccade main sequence, the head lags the eyes",
          "[motion][controller]") {
  const double fps = 2000.0;
  for (double amp : {5.0, 10.0, 20.0, 30.0, 45.0, 60.0, 90.0}) {
    for (std::uint64_t seed : {1ull, 2ull, 3ull}) {
      const trace tr = run_shift(amp, seed, fps, 2.0, false);
      const std::vector<double> vg = velocity(tr.gaze_yaw, fps), vh = velocity(tr.head_yaw, fps);
      const double pk = peak_abs(vg), vms = main_sequence_peak_velocity(rad(amp));
      INFO("amplitude " << amp << " deg: gaze peak " << deg(pk) << " deg/s, main sequence " << deg(vms) << " deg/s");
      // at most the main-sequence velocity for the shift's size (the primary sub-movement is
      // α·A + noise with α = 0.9, so it is rarely larger than A); at least half of it
      REQUIRE(pk <= vms * 1.02);
      REQUIRE(pk >= 0.5 * vms);
      if (amp >= 20.0) {  // shifts with a head movement
        const double lag = onset(vh, 0.05, fps) - onset(vg, 0.05, fps);
        INFO("head lag " << lag << " s");
        // latency U(100, 200) ms, plus the difference of the 5%-of-peak onsets of a 600 ms and
        // a 100-200 ms bell (about 35 ms minus 6 ms)
        REQUIRE(lag > 0.1);
        REQUIRE(lag < 0.26);
      }
    }
  }
}

TEST_CASE("VOR: with the head moving and the target still, gaze error stays under 0.5 deg",
          "[motion][controller]") {
  controller_params p;
  const agent_rig rig = front_rig();
  for (std::uint64_t seed : {4ull, 5ull}) {
    gaze_controller<> c;
    REQUIRE(c.init(p, rig, seed) == status::ok);
    const vec3d target = point_at(rig, 12.0, 5.0, 1.5);
    gaze_command cmd;
    cmd.t_s = 0.1;
    cmd.point_world = target;
    REQUIRE(c.push_target(cmd));
    gesture_span g;
    g.t0_s = 3.0;
    g.kind = gesture_kind::shake;
    g.amplitude_deg = 12.0;
    REQUIRE(c.push_gesture(g));
    double lo = 1e9, hi = -1e9, worst = 0.0;
    for (int k = 0; k <= 600; ++k) {
      const double t = k / 100.0;
      ik::head_angles d;
      if (t > 1.5) {
        d.yaw = rad(10.0) * std::sin(k_two_pi * 1.0 * t);
        d.pitch = rad(6.0) * std::sin(k_two_pi * 0.7 * t);
        d.roll = rad(5.0) * std::sin(k_two_pi * 0.4 * t);
      }
      const frame_pose f = c.step(t, d);
      if (t > 1.5) {
        lo = std::min(lo, f.head.yaw);
        hi = std::max(hi, f.head.yaw);
        worst = std::max(worst, gaze_error(rig, f, target));
        REQUIRE(deg(gaze_error(rig, f, target)) < 0.5);
      }
    }
    INFO("head yaw range " << deg(hi - lo) << " deg, worst gaze error " << deg(worst) << " deg");
    CHECK(deg(hi - lo) > 25.0);  // the head really moved
  }
}

TEST_CASE("microsaccade and blink statistics over a long fixation sequence", "[motion][controller]") {
  controller_params p;
  const agent_rig rig = front_rig();
  gaze_controller<> c;
  REQUIRE(c.init(p, rig, 123) == status::ok);
  rng r(55);
  const double t_end = 600.0;  // ten minutes of conversation-like fixations
  double t_next = 0.5;
  long long last_ms = 0;
  std::vector<double> amps;
  int blinks = 0;
  double closed_frames = 0.0;
  bool in_blink = false;
  for (int k = 0; k <= static_cast<int>(t_end * 100); ++k) {
    const double t = k / 100.0;
    if (t >= t_next) {  // a new fixation: a point near the partner's face, or an aversion
      gaze_command cmd;
      cmd.t_s = t;
      const bool avert = r.bernoulli(0.3);
      cmd.kind = avert ? gaze_kind::avert : gaze_kind::focus;
      cmd.point_world = point_at(rig, r.normal(0, avert ? 20 : 3), r.normal(0, avert ? 10 : 2), 1.5);
      const double hold = r.uniform(1.0, 5.0);
      cmd.dwell_s = hold;
      REQUIRE(c.push_target(cmd));
      t_next = t + hold;
    }
    const frame_pose f = c.step(t);
    if (c.microsaccade_count() != last_ms) {
      REQUIRE(c.microsaccade_count() == last_ms + 1);  // intervals >= 0.2 s > one frame
      last_ms = c.microsaccade_count();
      amps.push_back(deg(c.last_microsaccade_amplitude()));
    }
    if (f.blink > 0.0f && !in_blink) ++blinks;
    in_blink = f.blink > 0.0f;
    if (f.blink > 0.0f) closed_frames += 1.0;
  }
  REQUIRE(!amps.empty());
  const double ms_rate = amps.size() / t_end;
  std::vector<double> sorted = amps;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  const double blink_rate = blinks / (t_end / 60.0);
  const double mean_blink_s = closed_frames / 100.0 / blinks;
  INFO("microsaccades " << ms_rate << "/s, median amplitude " << median << " deg, max " << sorted.back()
                        << " deg; blinks " << blink_rate << "/min, mean duration " << mean_blink_s << " s");
  // docs/calibration.md §3: microsaccades 0.1-1 deg (rarely up to 2), about 1-2 per second
  CHECK(ms_rate >= 1.0);
  CHECK(ms_rate <= 2.0);
  CHECK(sorted.back() < 2.0);
  CHECK(median >= 0.1);
  CHECK(median <= 1.0);
  // blinks: 17/min at rest, 26/min in conversation; duration N(0.19, 0.04) s (the frame count
  // of a 0.19 s blink is about 18-19 frames at 100 fps)
  CHECK(blink_rate >= 17.0);
  CHECK(blink_rate <= 30.0);
  CHECK(mean_blink_s > 0.15);
  CHECK(mean_blink_s < 0.22);
  CHECK(c.blink_count() == blinks);
}

TEST_CASE("large gaze shifts make blinks likelier", "[motion][controller]") {
  auto shift_blinks = [](double amp_deg) {
    int with = 0;
    for (int s = 0; s < 200; ++s) {
      controller_params p;
      p.blink.rate_per_min = 1.0;  // (almost) no spontaneous blinks
      p.blink.min_interval_s = 0.5;
      const agent_rig rig = front_rig();
      gaze_controller<> c;
      REQUIRE(c.init(p, rig, 1000 + s) == status::ok);
      gaze_command cmd;
      cmd.t_s = 0.1;
      cmd.point_world = point_at(rig, amp_deg, 0.0, 2.0);
      REQUIRE(c.push_target(cmd));
      for (int k = 0; k <= 50; ++k) (void)c.step(k / 100.0);
      if (c.blink_count() > 0) ++with;
    }
    return with / 200.0;
  };
  const double small = shift_blinks(5.0), large = shift_blinks(60.0);
  INFO("P(blink) with a 5 deg shift " << small << ", with a 60 deg shift " << large);
  CHECK(small < 0.1);
  CHECK(large > 0.5);
}

namespace {
std::vector<frame_pose> run_with(const std::vector<gesture_span>& gs, double fps, double t_end) {
  controller_params p;
  const agent_rig rig = front_rig();
  gaze_controller<> c;
  REQUIRE(c.init(p, rig, 8) == status::ok);
  gaze_command cmd;
  cmd.t_s = 0.1;
  cmd.point_world = point_at(rig, 5.0, 3.0, 1.5);
  REQUIRE(c.push_target(cmd));
  for (const auto& g : gs) REQUIRE(c.push_gesture(g));
  std::vector<frame_pose> out;
  for (int k = 0; k <= static_cast<int>(t_end * fps); ++k) out.push_back(c.step(k / fps));
  return out;
}
}  // namespace

TEST_CASE("gesture tags produce their curves at the tagged times with the given amplitudes",
          "[motion][gesture]") {
  const double fps = 1000.0;
  const std::vector<frame_pose> base = run_with({}, fps, 6.0);
  const agent_rig rig = front_rig();
  struct expect {
    gesture_kind kind;
    float amp_deg, dur_s;
    int channel;  // 0 head pitch, 1 head yaw, 2 head roll, 3 gaze pitch
    double sign;
  };
  const expect cases[] = {{gesture_kind::nod, 10.f, 0.8f, 0, 1.0},     {gesture_kind::shake, 12.f, 1.0f, 1, 1.0},
                          {gesture_kind::tilt, 8.f, 1.2f, 2, 1.0},     {gesture_kind::look_up, 15.f, 1.5f, 3, -1.0},
                          {gesture_kind::eye_roll, 20.f, 1.0f, 3, -1.0}, {gesture_kind::nod, -6.f, 0.5f, 0, -1.0}};
  for (const expect& e : cases) {
    gesture_span g;
    g.t0_s = 2.5;
    g.t1_s = 2.5 + e.dur_s;
    g.kind = e.kind;
    g.amplitude_deg = e.amp_deg;
    const std::vector<frame_pose> run = run_with({g}, fps, 6.0);
    REQUIRE(run.size() == base.size());
    double peak = 0.0, t_peak = -1.0, first = -1.0, last = -1.0;
    for (std::size_t i = 0; i < run.size(); ++i) {
      double d = 0.0;
      switch (e.channel) {
        case 0: d = run[i].head.pitch - base[i].head.pitch; break;
        case 1: d = run[i].head.yaw - base[i].head.yaw; break;
        case 2: d = run[i].head.roll - base[i].head.roll; break;
        default: d = gaze_of(rig, run[i]).pitch - gaze_of(rig, base[i]).pitch; break;
      }
      const double s = e.sign * d;
      if (std::fabs(d) > 1e-12) {
        if (first < 0) first = run[i].t_s;
        last = run[i].t_s;
      }
      if (s > peak) {
        peak = s;
        t_peak = run[i].t_s;
      }
    }
    INFO("gesture " << static_cast<int>(e.kind) << ": peak " << deg(peak) << " deg at " << t_peak << " s, active "
                    << first << ".." << last << " s");
    // the curve lives inside the tagged span only
    REQUIRE(first >= g.t0_s);
    REQUIRE(last <= g.t1_s + 1e-9);
    REQUIRE(t_peak > g.t0_s);
    REQUIRE(t_peak < g.t1_s);
    // and peaks at the tagged amplitude (1 ms sampling: within 0.5%)
    REQUIRE(deg(peak) == Approx(std::fabs(e.amp_deg)).epsilon(0.005));
  }
  // gestures layer: a nod during a shake adds both
  gesture_span n, s;
  n.t0_s = s.t0_s = 2.0;
  n.kind = gesture_kind::nod;
  s.kind = gesture_kind::shake;
  const std::vector<frame_pose> both = run_with({n, s}, 100.0, 4.0);
  const std::vector<frame_pose> base100 = run_with({}, 100.0, 4.0);
  double dp = 0.0, dy = 0.0;
  for (std::size_t i = 0; i < both.size(); ++i) {
    dp = std::max(dp, std::fabs(both[i].head.pitch - base100[i].head.pitch));
    dy = std::max(dy, std::fabs(both[i].head.yaw - base100[i].head.yaw));
  }
  CHECK(deg(dp) > 7.0);
  CHECK(deg(dy) > 9.0);
}

TEST_CASE("deterministic: streamed, offline in blocks and at other frame rates", "[motion][controller]") {
  controller_params p;
  const agent_rig rig = front_rig();
  auto setup = [&](gaze_controller<>& c) {
    REQUIRE(c.init(p, rig, 4242) == status::ok);
    rng r(3);
    for (int k = 0; k < 20; ++k) {
      gaze_command cmd;
      cmd.t_s = 0.7 * k + 0.13;
      cmd.point_world = point_at(rig, r.normal(0, 25), r.normal(0, 10), r.uniform(0.6, 3));
      cmd.kind = static_cast<gaze_kind>(k % 5);
      REQUIRE(c.push_target(cmd));
    }
    gesture_span g;
    g.t0_s = 4.0;
    g.kind = gesture_kind::nod;
    REQUIRE(c.push_gesture(g));
  };
  gaze_controller<> a, b, c30;
  setup(a);
  setup(b);
  setup(c30);
  const int n = 1500;
  std::vector<frame_pose> fa(n), fb(n);
  for (int k = 0; k < n; ++k) fa[k] = a.step(k / 100.0);
  // offline in uneven blocks (1, 3, 7, 15, ... frames)
  int done = 0, blk = 1;
  while (done < n) {
    const int m = std::min(blk, n - done);
    REQUIRE(b.process(span<frame_pose>(fb.data() + done, m), static_cast<std::uint64_t>(done), 100.0) == status::ok);
    done += m;
    blk = blk * 2 + 1;
  }
  for (int k = 0; k < n; ++k) {
    REQUIRE(fa[k].head.yaw == fb[k].head.yaw);
    REQUIRE(fa[k].head.pitch == fb[k].head.pitch);
    REQUIRE(fa[k].eye_left.yaw == fb[k].eye_left.yaw);
    REQUIRE(fa[k].eye_right.pitch == fb[k].eye_right.pitch);
    REQUIRE(fa[k].blink == fb[k].blink);
    REQUIRE(fa[k].look_at_world == fb[k].look_at_world);
  }
  // 30 fps samples the same curves: compare at common instants (every 0.1 s)
  for (int k = 0; k < 450; ++k) {
    const frame_pose f = c30.step(k / 30.0);
    if (k % 3 == 0) {
      const frame_pose& g = fa[(k / 3) * 10];
      REQUIRE(std::fabs(f.head.yaw - g.head.yaw) < 1e-9);
      REQUIRE(std::fabs(f.eye_left.yaw - g.eye_left.yaw) < 1e-9);
      REQUIRE(std::fabs(f.eye_right.pitch - g.eye_right.pitch) < 1e-9);
      REQUIRE(std::fabs(f.blink - g.blink) < 1e-6);
    }
  }
  CHECK(a.blink_count() == c30.blink_count());
}

TEST_CASE("step() does not allocate, bad parameters are rejected", "[motion][controller]") {
  controller_params p;
  const agent_rig rig = front_rig();
  gaze_controller<> c;
  REQUIRE(c.init(p, rig, 1) == status::ok);
  std::vector<frame_pose> out(3000);
  {
    s3gaze_test::alloc_guard g;
    for (int k = 0; k < 3000; ++k) {
      if (k % 70 == 0) {
        gaze_command cmd;
        cmd.t_s = k / 100.0;
        cmd.point_world = point_at(rig, (k % 140 == 0) ? 30.0 : -20.0, 5.0, 2.0);
        (void)c.push_target(cmd);
      }
      if (k % 300 == 0) {
        gesture_span gs;
        gs.t0_s = k / 100.0;
        gs.kind = static_cast<gesture_kind>((k / 300) % 5);
        (void)c.push_gesture(gs);
      }
      out[k] = c.step(k / 100.0, ik::head_angles{0.01, 0.02, 0.03});
    }
    REQUIRE(g.count() == 0);
  }
  controller_params bad = p;
  bad.eye_gain = 0.4;  // α must be >= 0.5
  CHECK(c.init(bad, rig, 1) == status::invalid_argument);
  bad = p;
  bad.head_latency_max_s = 0.05;
  CHECK(c.init(bad, rig, 1) == status::invalid_argument);
  bad = p;
  bad.eye_limits.yaw_max = -1.0;
  CHECK(c.init(bad, rig, 1) == status::invalid_argument);
}

TEST_CASE("follow(): per-tick planner decisions, pursuit of a moving partner", "[motion][controller]") {
  controller_params p;
  const agent_rig rig = front_rig();
  gaze_controller<> c;
  REQUIRE(c.init(p, rig, 17) == status::ok);
  double worst = 0.0;
  for (int k = 0; k <= 800; ++k) {
    const double t = k / 100.0;
    // the partner walks sideways at 0.2 m/s, 1.5 m away; at t = 4 s the planner jumps to an
    // aversion point, at t = 5.5 s back to the partner
    const vec3d partner(-0.8 + 0.2 * t, 1.55, 1.5);
    gaze_command cmd;
    cmd.t_s = t;
    bool shift = (k == 0);
    if (t >= 4.0 && t < 5.5) {
      cmd.point_world = vec3d(1.0, 2.2, 1.5);
      cmd.kind = gaze_kind::avert_cognitive;
      shift = shift || k == 400;
    } else {
      cmd.point_world = partner;
      shift = shift || k == 550;
    }
    const frame_pose f = c.follow(cmd, shift);
    REQUIRE(finite(f));
    if ((t > 1.5 && t < 4.0) || t > 7.0) {
      const double e = gaze_error(rig, f, partner);
      worst = std::max(worst, e);
      REQUIRE(deg(e) < 0.5);
    }
    if (t > 5.0 && t < 5.5) REQUIRE(deg(gaze_error(rig, f, cmd.point_world)) < 0.5);
  }
  INFO("worst pursuit error " << deg(worst) << " deg");
  CHECK(deg(worst) < 0.5);
}

TEST_CASE("the body turning under a fixation: the eyes hold the world point, the head follows",
          "[motion][controller]") {
  controller_params p;
  agent_rig rig = front_rig();
  gaze_controller<> c;
  REQUIRE(c.init(p, rig, 21) == status::ok);
  const vec3d target(0.0, 1.6, 2.0);  // a world point, straight ahead at the start
  gaze_command cmd;
  cmd.t_s = 0.1;
  cmd.point_world = target;
  REQUIRE(c.push_target(cmd));
  double worst = 0.0;
  frame_pose f;
  for (int k = 0; k <= 700; ++k) {
    const double t = k / 100.0;
    // the body turns right at 20 deg/s from t = 1 s to t = 4 s (60 deg), then stops
    const double body_yaw = -rad(20.0) * clamp(t - 1.0, 0.0, 3.0);
    rig.world_from_body = ik::rot_y(body_yaw);
    c.set_rig(rig);
    f = c.step(t);
    REQUIRE(finite(f));
    REQUIRE(p.head_limits.contains(f.head));
    if (t > 1.0) {
      const double e = gaze_error(rig, f, target);
      worst = std::max(worst, e);
      REQUIRE(deg(e) < 0.5);
    }
  }
  INFO("worst error " << deg(worst) << " deg; final head yaw " << deg(f.head.yaw) << " deg, eye yaw "
                      << deg(f.eye_left.yaw) << " deg");
  // relative to the body the target is now 60 deg to the left: the head has taken a share
  // and the eyes are inside their reach
  CHECK(deg(f.head.yaw) > 20.0);
  CHECK(std::fabs(deg(f.eye_left.yaw)) < 40.0);
}

TEST_CASE("non-finite inputs are rejected and never reach the output", "[motion][controller]") {
  controller_params p;
  agent_rig rig = front_rig();
  gaze_controller<> c;
  REQUIRE(c.init(p, rig, 2) == status::ok);
  const double nan = std::nan("");
  gaze_command bad;
  bad.t_s = 0.1;
  bad.point_world = vec3d(nan, 1.0, 1.0);
  CHECK_FALSE(c.push_target(bad));
  bad.point_world = vec3d(0.0, 1.5, 2.0);
  bad.t_s = nan;
  CHECK_FALSE(c.push_target(bad));
  bad.t_s = 0.2;
  REQUIRE(c.push_target(bad));
  c.update_target_point(vec3d(0.0, std::numeric_limits<double>::infinity(), 1.0));
  agent_rig broken = rig;
  broken.head_pivot_world.x() = nan;
  c.set_rig(broken);
  gesture_span g;
  g.t0_s = 0.5;
  g.amplitude_deg = std::nanf("");
  CHECK_FALSE(c.push_gesture(g));
  g.amplitude_deg = 5.0f;
  g.duration_s = std::nanf("");
  g.t1_s = nan;
  REQUIRE(c.push_gesture(g));  // the duration falls back to the kind's default
  for (int k = 0; k < 300; ++k) {
    const frame_pose f = c.step(k % 50 == 7 ? nan : k / 100.0, ik::head_angles{nan, 1e300, 0.0});
    REQUIRE(finite(f));
  }
  gaze_controller<> d;
  CHECK(d.init(p, broken, 1) == status::non_finite);
}

TEST_CASE("small target jumps are saccades, not steps, slow motion is pursuit", "[motion][controller]") {
  controller_params p;
  p.microsaccades = false;
  const agent_rig rig = front_rig();
  gaze_controller<> c;
  REQUIRE(c.init(p, rig, 6) == status::ok);
  gaze_command cmd;
  cmd.t_s = 0.0;
  cmd.point_world = point_at(rig, 0.0, 0.0, 1.5);
  (void)c.follow(cmd, true);
  double prev_yaw = 0.0, max_step = 0.0;
  for (int k = 1; k <= 400; ++k) {
    cmd.t_s = k / 100.0;
    // 1.5 deg jump at t = 1 s (eyes to mouth-like), then slow drift at 5 deg/s from t = 2 s
    const double yaw = (k >= 100 ? 1.5 : 0.0) + (k >= 200 ? 5.0 * (cmd.t_s - 2.0) : 0.0);
    cmd.point_world = point_at(rig, yaw, 0.0, 1.5);
    const frame_pose f = c.follow(cmd, false);
    const double gy = deg(gaze_of(rig, f).yaw);
    if (k > 1) max_step = std::max(max_step, std::fabs(gy - prev_yaw));
    prev_yaw = gy;
    if (k == 160) REQUIRE(std::fabs(gy - 1.5) < 1e-6);  // the jump landed exactly
  }
  INFO("largest gaze change between 10 ms frames " << max_step << " deg");
  // a 1.5 deg jump taken in one frame would be 1.5 deg; as a 100 ms minimum-jerk saccade its
  // largest 10 ms step is about 1.875 * 1.5 * 0.1 = 0.28 deg
  CHECK(max_step < 0.4);
}
