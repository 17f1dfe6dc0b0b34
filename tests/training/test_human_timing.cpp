// SPDX-License-Identifier: MIT
// The human-timing statistics (training/s3gaze/training/human_timing.hpp) on a made-up 60 s
// animation at 100 fps whose answers are known by construction: bouts, eye eccentricity and
// motor-limit runs, two saccades per eye, the head leading a voice envelope by 0.2 s, a still
// listener and one nod at one of the partner's two long pauses (at the other the head goes down
// and stays down: not a nod). The thresholds come from
// models/data/human_timing_targets.json, as s3gaze-train stats reads them; the last case runs
// the tool on the same animation written as JSON, and on bad input.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include <s3gaze/io/animation.hpp>
#include <s3gaze/training/human_timing.hpp>

using namespace s3gaze;

namespace {

training::timing_definitions definitions() {
  std::ifstream f(std::string(S3GAZE_SOURCE_DIR) + "/models/data/human_timing_targets.json");
  REQUIRE(f.good());
  std::stringstream ss;
  ss << f.rdbuf();
  const auto j = nlohmann::json::parse(ss.str()).at("definitions");
  training::timing_definitions d;
  const char* bad = training::timing_definitions_from_json(j, d);
  INFO("definitions: " << (bad ? bad : "ok"));
  REQUIRE(bad == nullptr);
  // The construction below assumes these (it would need other numbers otherwise).
  REQUIRE(d.saccade_speed_deg_s > 20.0);
  REQUIRE(d.saccade_speed_deg_s < 400.0);
  REQUIRE(d.eccentricity_deg[0] == 25.0);
  REQUIRE(d.eccentricity_deg[1] == 30.0);
  REQUIRE(d.at_limit_within_deg < 5.0);
  REQUIRE(d.long_pause_min_s <= 0.6);
  REQUIRE(d.long_pause_min_s > 0.2);
  REQUIRE(d.long_pause_after_speech_s <= 2.4);
  REQUIRE(d.nod_min_deg < 3.0);
  REQUIRE(d.nod_window_s[0] <= 0.1);
  REQUIRE(d.nod_window_s[1] >= 0.3);
  REQUIRE(d.nod_window_s[1] <= 1.4);
  REQUIRE(d.nod_max_s >= 0.45);
  REQUIRE(d.nod_max_s <= 1.0);
  REQUIRE(d.talking_turn_min_s <= 9.0);
  REQUIRE(d.lid_level_deg <= 5.0);
  REQUIRE(d.lid_down_deg < 20.0);
  return d;
}

constexpr double fps = 100.0;
constexpr std::size_t n = 6000;
constexpr double f_hz = 0.4, lead_s = 0.2;

bool in(double t, double a, double b) { return t >= a - 1e-9 && t < b - 1e-9; }

struct scene {
  std::vector<pipeline::agent_frame> a, b;
  std::vector<float> energy_a;
};

scene make() {
  scene s;
  s.a.assign(n, pipeline::neutral_frame());
  s.b.assign(n, pipeline::neutral_frame());
  s.energy_a.assign(n, -60.f);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = k / fps;
    auto& f = s.a[k];
    // State: focus 0-2 (cut by the start), aversion 2-3, focus 3-6, aversion 6-6.5,
    // focus 6.5-10.5, aversion 10.5-12.5, focus to the end (cut).
    f.state = (in(t, 2, 3) || in(t, 6, 6.5) || in(t, 10.5, 12.5)) ? 1 : 0;
    // Left eye: a saccade to 28 deg yaw at 4 deg per frame from frame 1000, held, and back
    // from frame 1300; a slow 0.2 deg-per-frame drift (20 deg/s) of pitch at 50 s (no saccade).
    double ly = 0.0;
    if (k >= 1000 && k < 1300) ly = std::min<double>(28.0, 4.0 * (k - 1000));
    if (k >= 1300 && k < 1307) ly = 28.0 - 4.0 * (k - 1300);
    f.eye_left[1] = static_cast<float>(deg2rad(ly));
    if (k >= 5000) f.eye_left[0] = static_cast<float>(deg2rad(std::min<double>(5.0, 0.2 * (k - 5000))));
    // Right eye: a jump to the downward motor limit (35 deg) for 0.5 s at 30 s.
    if (k >= 3000 && k < 3050) f.eye_right[0] = static_cast<float>(deg2rad(35.0));
    // A speaks in [10, 20) and [31, 41): the head's pitch speed is the energy envelope 0.2 s later.
    if (in(t, 10, 20) || in(t, 31, 41)) {
      f.speech = 1.f;
      f.head[0] = static_cast<float>(deg2rad(4.0 * std::sin(2.0 * k_pi * f_hz * t)));
      s.energy_a[k] = static_cast<float>(-40.0 + 20.0 * std::abs(std::cos(2.0 * k_pi * f_hz * (t - lead_s))));
    }
    // B speaks in [20.5, 23), [23.6, 26), [26.2, 29.5): long pauses at 23.0 (0.6 s) and 29.5 (to
    // the end); A nods (3 deg down and back) once, 0.1 s into the first; 0.1 s into the second
    // A's head goes 3 deg down in 0.3 s and stays there until A speaks (a gaze shift, no nod).
    s.b[k].speech = (in(t, 20.5, 23.0) || in(t, 23.6, 26.0) || in(t, 26.2, 29.5)) ? 1.f : 0.f;
    if (in(t, 23.1, 23.5)) f.head[0] = static_cast<float>(deg2rad(3.0 * std::sin(k_pi * (t - 23.1) / 0.4)));
    if (in(t, 29.6, 31.0)) f.head[0] = static_cast<float>(deg2rad(std::min(3.0, 10.0 * (t - 29.6))));
    // Lids: the right eye's 35 deg jump lowers its lid (closure 35 / 50 = 0.7), no blinks.
    pipeline::set_lids(f);
    pipeline::set_lids(s.b[k]);
  }
  return s;
}

}  // namespace

TEST_CASE("human timing: every figure on a made-up animation with known answers", "[training][human_timing]") {
  const auto def = definitions();
  const scene s = make();
  training::timing_raw raw;
  REQUIRE(training::measure_agent(s.a, s.b, s.energy_a, fps, def, raw) == status::ok);
  const training::timing_figures f = training::summarize(raw);

  // State: 3 aversions in 1 minute; focus bouts 3 and 4 s, aversion bouts 1, 0.5 and 2 s.
  CHECK(f.minutes == Approx(1.0));
  CHECK(f.aversions_per_min == Approx(3.0));
  REQUIRE(f.focus.n == 2);
  CHECK(f.focus.mean == Approx(3.5));
  CHECK(f.focus.decile[0] == Approx(3.0));
  CHECK(f.focus.decile[4] == Approx(3.0));
  CHECK(f.focus.decile[5] == Approx(4.0));
  REQUIRE(f.aversion.n == 3);
  CHECK(f.aversion.mean == Approx(3.5 / 3.0));
  CHECK(f.aversion.decile[0] == Approx(0.5));
  CHECK(f.aversion.decile[3] == Approx(1.0));
  CHECK(f.aversion.decile[6] == Approx(2.0));
  CHECK(f.aversion.decile[8] == Approx(2.0));

  // Eccentricity: left eye above 25 deg in frames 1007-1300 (294), right eye at 35 deg in 50
  // frames; of 12000 eye frames. The right eye sits at the motor limit for 0.5 s.
  CHECK(f.share_above[0] == Approx(344.0 / 12000.0));
  CHECK(f.share_above[1] == Approx(50.0 / 12000.0));
  CHECK(f.longest_at_limit_s == Approx(0.5));

  // Saccades: 28 deg at 400 deg/s twice (left), 35 deg at 3500 deg/s twice (right); the
  // 20 deg/s drift is not one.
  REQUIRE(f.saccade_amp.n == 4);
  CHECK(f.saccade_amp.decile[0] == Approx(28.0).epsilon(1e-4));
  CHECK(f.saccade_amp.max == Approx(35.0).epsilon(1e-4));
  CHECK(f.saccade_peak.decile[0] == Approx(400.0).epsilon(1e-3));
  CHECK(f.saccade_peak.max == Approx(3500.0).epsilon(1e-3));

  // Head and voice: two own turns of 10 s, the head leading the energy by 0.2 s.
  REQUIRE(f.has_energy);
  REQUIRE(f.n_talking == 2);
  CHECK(f.talking.best_r > 0.8);
  CHECK(f.talking.best_lag_s == Approx(lead_s).margin(1.01 / 30.0));
  // Listener against speaker: one partner turn (20.5-29.5 s), the head still but for a nod.
  REQUIRE(f.n_listening == 1);
  CHECK(f.listening.sd_deg[0] < 0.5 * f.talking.sd_deg[0]);
  CHECK(f.listening.speed_p90 < 0.5 * f.talking.speed_p90);
  CHECK(f.listening.speed_mean < 0.5 * f.talking.speed_mean);
  CHECK(f.talking.speed_mean > 0.0);
  // The speaker's pitch: 4 deg sin at 0.4 Hz, mean speed 4 * 0.4 * 4 = 6.4 deg/s (a little under,
  // after §5's 5-frame smoothing at 30 fps).
  CHECK(f.talking.speed_mean == Approx(6.4).epsilon(0.05));
  // Nods: one at the first of the partner's two long pauses, none at the second.
  CHECK(f.long_pauses == 2);
  CHECK(f.nods == 1);
  CHECK(f.nod_share == Approx(0.5));

  // Without energy: no head-voice figures, the rest unchanged.
  training::timing_raw quiet;
  REQUIRE(training::measure_agent(s.a, s.b, {}, fps, def, quiet) == status::ok);
  CHECK_FALSE(training::summarize(quiet).has_energy);
  CHECK(training::summarize(quiet).aversions_per_min == Approx(3.0));

  // Pooled: counts add, rates and shares stay.
  training::timing_raw pooled = raw;
  pooled.append(raw);
  const auto p = training::summarize(pooled);
  CHECK(p.aversions_per_min == Approx(3.0));
  CHECK(p.focus.n == 4);
  CHECK(p.saccade_amp.n == 8);
  CHECK(p.long_pauses == 4);
  CHECK(p.n_talking == 4);
  CHECK(p.share_above[0] == Approx(f.share_above[0]));
}

TEST_CASE("human timing: lid closure against eye pitch", "[training][human_timing]") {
  const auto def = definitions();
  // 10 s at 100 fps: both eyes level for 4 s (a full blink of 0.2 s inside: left out), 20 deg
  // down for 3 s, 20 deg up for 3 s; lids by the law (down 20/50 = 0.4, up -0.8 * 20/50 = -0.32).
  std::vector<pipeline::agent_frame> a(1000, pipeline::neutral_frame()), b = a;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const float p = k < 400 ? 0.f : k < 700 ? static_cast<float>(deg2rad(20.0)) : static_cast<float>(deg2rad(-20.0));
    a[k].eye_left[0] = a[k].eye_right[0] = p;
    a[k].blink = k >= 100 && k < 120 ? 1.f : 0.f;
    pipeline::set_lids(a[k]);
    pipeline::set_lids(b[k]);
  }
  training::timing_raw raw;
  REQUIRE(training::measure_agent(a, b, {}, fps, def, raw) == status::ok);
  const auto f = training::summarize(raw);
  REQUIRE(f.lid_frames[0] == 760);
  REQUIRE(f.lid_frames[1] == 600);
  REQUIRE(f.lid_frames[2] == 600);
  CHECK(f.lid_mean[0] == 0.0);
  CHECK(f.lid_mean[1] == Approx(0.4).epsilon(1e-5));
  CHECK(f.lid_mean[2] == Approx(-0.32).epsilon(1e-5));
  // r of the lids and the pitches, computed here directly.
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (const auto& fr : a)
    for (int e = 0; e < 2 && fr.blink == 0.f; ++e) {
      const double x = rad2deg(static_cast<double>(e ? fr.eye_right[0] : fr.eye_left[0])), y = fr.lid[e];
      sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y;
    }
  const double m = 1960.0;
  const double r = (sxy - sx * sy / m) / std::sqrt((sxx - sx * sx / m) * (syy - sy * sy / m));
  CHECK(f.lid_pitch_r == Approx(r).epsilon(1e-9));
  CHECK(f.lid_pitch_r > 0.99);
  // A blink left in would count: the blink's frames are what the definition leaves out.
  REQUIRE(raw.lid_n == 1960.0);
  // Lids that ignore the pitch: r 0, means equal.
  for (auto& fr : a) fr.lid[0] = fr.lid[1] = 0.1f;
  REQUIRE(training::measure_agent(a, b, {}, fps, def, raw) == status::ok);
  const auto g = training::summarize(raw);
  CHECK(g.lid_pitch_r == 0.0);
  CHECK(g.lid_mean[1] == Approx(g.lid_mean[0]));
}

TEST_CASE("human timing: bad input is refused", "[training][human_timing]") {
  const auto def = definitions();
  const scene s = make();
  training::timing_raw raw;
  std::vector<pipeline::agent_frame> shorter(s.b.begin(), s.b.end() - 1);
  CHECK(training::measure_agent(s.a, shorter, s.energy_a, fps, def, raw) == status::invalid_argument);
  CHECK(training::measure_agent(s.a, s.b, std::vector<float>(10), fps, def, raw) == status::invalid_argument);
  CHECK(training::measure_agent(s.a, s.b, s.energy_a, 0.0, def, raw) == status::invalid_argument);
  CHECK(training::measure_agent(s.a, s.b, s.energy_a, fps, training::timing_definitions{}, raw) ==
        status::invalid_argument);
}

#if defined(S3GAZE_TRAIN_TOOL_PATH)
namespace {
struct run_result {
  int code;
  std::string out;
};
run_result run_train_tool(const std::string& args) {
  const std::string cmd = std::string(S3GAZE_TRAIN_TOOL_PATH) + " stats " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  std::string out;
  char buf[4096];
  std::size_t k;
  while ((k = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, k);
  const int st = ::pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}
}  // namespace

TEST_CASE("human timing: s3gaze-train stats on the made-up animation written as JSON", "[training][human_timing]") {
  const scene s = make();
  io::animation anim;
  anim.fps = fps;
  anim.frame_count = n;
  anim.agents.push_back(io::agent_track("a", s.a));
  anim.agents.push_back(io::agent_track("b", s.b));
  namespace fs = std::filesystem;
  const std::string dir = "human_timing_cli";
  fs::create_directories(dir);
  REQUIRE(io::write_animation(anim, dir + "/made_up.json"));
  fs::remove(dir + "/made_up.stats.json");
  const run_result r = run_train_tool(dir + "/made_up.json --json " + dir + "/made_up.stats.json");
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("aversions per minute            3.00") != std::string::npos);
  std::ifstream f(dir + "/made_up.stats.json");
  REQUIRE(f.good());
  std::stringstream ss;
  ss << f.rdbuf();
  const auto j = nlohmann::json::parse(ss.str());
  const auto& a = j.at("agents").at(0);
  CHECK(a.at("aversions_per_min").get<double>() == Approx(3.0));
  CHECK(a.at("focus_bouts_s").at("n").get<int>() == 2);
  CHECK(a.at("saccade_amplitude_deg").at("max").get<double>() == Approx(35.0).epsilon(1e-4));
  CHECK(a.at("eye_longest_at_limit_s").get<double>() == Approx(0.5));
  CHECK(a.at("long_pauses").get<int>() == 2);
  CHECK(a.at("nods").get<int>() == 1);
  CHECK(a.at("head_voice").is_null());  // no audio in the made-up animation
  CHECK(a.at("lid").at("mean_down").get<double>() == Approx(0.7).epsilon(1e-5));  // the right eye's 35 deg
  CHECK(a.at("lid").at("frames").at(1).get<int>() == 50);
  CHECK(a.at("lid").at("pitch_r").get<double>() > 0.9);
  CHECK(j.at("eye_motor_range_deg").at("yaw").get<double>() == Approx(45.0));
  // Pooled: agent b never changes state and has no saccades.
  CHECK(j.at("pooled").at("aversions_per_min").get<double>() == Approx(1.5));
  CHECK(j.at("pooled").at("saccade_amplitude_deg").at("n").get<int>() == 4);

  // Bad input: the message names the file; exit 2; no output written.
  {
    std::ofstream(dir + "/broken.json") << "{\"format\": \"s3gaze-animation\", ";
    fs::remove(dir + "/broken.stats.json");
    const run_result b = run_train_tool(dir + "/broken.json --json " + dir + "/broken.stats.json");
    CHECK(b.code == 2);
    CHECK(b.out.find("broken.json") != std::string::npos);
    CHECK_FALSE(fs::exists(dir + "/broken.stats.json"));
  }
  {
    std::ofstream(dir + "/targets.json") << "{\"definitions\": {\"saccade_speed_deg_s\": 30}}";
    const run_result b = run_train_tool(dir + "/made_up.json --targets " + dir + "/targets.json");
    CHECK(b.code == 2);
    CHECK(b.out.find("targets.json") != std::string::npos);
  }
  {
    io::animation one = anim;
    one.agents.pop_back();
    REQUIRE(io::write_animation(one, dir + "/one.json"));
    const run_result b = run_train_tool(dir + "/one.json");
    CHECK(b.code == 2);
    CHECK(b.out.find("one.json: /agents") != std::string::npos);
  }
}
#endif
