// SPDX-License-Identifier: MIT
// annotate (S3 Section 4.2) on synthetic tracker streams with a known answer; the tracker
// CSV readers; the annotate tool end to end.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <s3gaze/eval/annotate.hpp>
#include <s3gaze/io/file.hpp>
#include <s3gaze/io/labels_csv.hpp>
#include <s3gaze/io/tracker_csv.hpp>

#include "synth.hpp"

using namespace s3gaze;

namespace {

struct score {
  double accuracy = 0.0;       // over frames with known truth; unknown output counts wrong
  double unknown_hit = 0.0;    // share of dropout frames labelled unknown
  std::size_t judged = 0;
};

score score_labels(const std::vector<std::int8_t>& out, const std::vector<std::int8_t>& truth) {
  score s;
  std::size_t ok = 0, drop = 0, drop_unknown = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] < 0) {
      ++drop;
      drop_unknown += out[i] < 0 ? 1 : 0;
      continue;
    }
    ++s.judged;
    ok += out[i] == truth[i] ? 1 : 0;
  }
  s.accuracy = static_cast<double>(ok) / static_cast<double>(s.judged);
  s.unknown_hit = drop ? static_cast<double>(drop_unknown) / static_cast<double>(drop) : 1.0;
  return s;
}

std::string tmp_dir() {
  namespace fs = std::filesystem;
  const fs::path p = fs::temp_directory_path() / ("s3gaze_eval_annotate_" + std::to_string(::getpid()));
  fs::create_directories(p);
  return p.string();
}

}  // namespace

TEST_CASE("I-DT finds fixations and ignores jitter within the threshold", "[eval][annotate]") {
  // 30 fps: 0.5 s at (0,0), saccade, 0.5 s at (10 deg, 0), jitter of +-0.4 deg.
  std::vector<double> t, y, p;
  std::vector<bool> v;
  for (int i = 0; i < 31; ++i) {
    t.push_back(i / 30.0);
    const double base = i < 15 ? 0.0 : (i == 15 ? 5.0 : 10.0);
    y.push_back(deg2rad(base + ((i % 3) - 1) * 0.4));
    p.push_back(deg2rad(((i % 2) ? 0.3 : -0.3)));
    v.push_back(true);
  }
  const auto fx = eval::detect_fixations_idt(t, y, p, v);
  REQUIRE(fx.size() == 2);
  CHECK(fx[0].first == 0);
  CHECK(fx[0].last == 14);
  CHECK(fx[1].first == 16);
  CHECK(fx[1].last == 30);
  CHECK(rad2deg(fx[1].yaw) == Approx(10.0).margin(0.2));
  // An invalid frame splits a window.
  v[7] = false;
  const auto fx2 = eval::detect_fixations_idt(t, y, p, v);
  REQUIRE(fx2.size() == 3);
  CHECK(fx2[0].last == 6);
  CHECK(fx2[1].first == 8);
}

TEST_CASE("annotate recovers labels, partner direction and cone on synthetic streams",
          "[eval][annotate]") {
  // Done-when: >= 95% frame accuracy, phi within 2 deg, partner direction within 2 deg.
  for (std::uint64_t seed : {7ull, 11ull, 2024ull}) {
    synth::config c;
    c.seed = seed;
    if (seed == 11) {  // another partner place and noisier tracking
      c.partner_yaw_deg = 8.0;
      c.partner_pitch_deg = -6.0;
      c.noise_deg = 0.4;
    }
    const synth::stream s = synth::generate(c);
    eval::annotate_result res;
    REQUIRE(eval::annotate(s.track, eval::annotate_config{}, res) == status::ok);
    REQUIRE(res.labels.size() == s.truth.size());
    const score sc = score_labels(res.labels.state, s.truth);
    INFO("seed " << seed << ": accuracy " << sc.accuracy << ", phi " << rad2deg(res.phi)
                 << " (true " << s.phi_true_deg << "), eps " << rad2deg(res.epsilon)
                 << ", partner " << rad2deg(res.partner_yaw) << "," << rad2deg(res.partner_pitch)
                 << ", fixations " << res.fixations << ", components " << res.components);
    CHECK(sc.accuracy >= 0.95);
    CHECK(std::fabs(rad2deg(res.phi) - s.phi_true_deg) <= 2.0);
    const double partner_err = rad2deg(eval::gaze_angle_between(
        res.partner_yaw, res.partner_pitch, deg2rad(c.partner_yaw_deg), deg2rad(c.partner_pitch_deg)));
    CHECK(partner_err <= 2.0);
    // Dropouts (1.5-3 s, longer than the 0.4 s bridge) come out unknown; blinks are bridged.
    CHECK(sc.unknown_hit >= 0.95);
    CHECK(res.bridged_gaps > 20);
  }
}

TEST_CASE("annotate refuses streams it cannot label", "[eval][annotate]") {
  eval::track empty;
  eval::annotate_result res;
  CHECK(eval::annotate(empty, {}, res) == status::invalid_argument);
  eval::track dead;
  for (int i = 0; i < 100; ++i) {
    eval::track_frame f;
    f.time_s = i / 30.0;
    f.tracked = false;
    dead.frames.push_back(f);
  }
  CHECK(eval::annotate(dead, {}, res) == status::invalid_argument);
}

TEST_CASE("OpenFace angles map to our conventions", "[eval][io]") {
  // Hand cases of the documented mapping (io/tracker_csv.hpp): gaze_angle_x > 0 looks to the
  // person's left (our +yaw); gaze_angle_y > 0 looks down (our +pitch); pose_Rx > 0 is chin
  // down (+pitch); pose_Ry > 0 turns the head to the person's right (our -yaw); pose_Rz > 0
  // tilts the top of the head to the person's left (our -roll).
  const std::string csv =
      "frame, timestamp, confidence, success, gaze_angle_x, gaze_angle_y, pose_Rx, pose_Ry, pose_Rz\n"
      "1, 0.000, 0.98, 1, 0.2, 0, 0.1, 0, 0\n"
      "2, 0.033, 0.98, 1, 0, 0.2, 0, 0.1, 0\n"
      "3, 0.067, 0.98, 1, 0, 0, 0, 0, 0.1\n";
  auto r = io::parse_tracker_csv(csv, "hand.csv");
  REQUIRE(r.ok());
  REQUIRE(r->frames.size() == 3);
  REQUIRE(r->has_head);
  const auto& f = r->frames;
  CHECK(f[0].gaze_yaw == Approx(0.2).margin(1e-9));
  CHECK(f[0].gaze_pitch == Approx(0.0).margin(1e-9));
  CHECK(f[0].head_pitch == Approx(0.1).margin(1e-9));
  CHECK(f[0].head_yaw == Approx(0.0).margin(1e-9));
  CHECK(f[1].gaze_pitch == Approx(0.2).margin(1e-9));  // yaw 0: exact
  CHECK(f[1].head_yaw == Approx(-0.1).margin(1e-9));
  CHECK(f[2].head_roll == Approx(-0.1).margin(1e-9));
  // Mirrored video flips yaw and roll.
  io::tracker_options mo;
  mo.mirror = true;
  auto m = io::parse_tracker_csv(csv, "hand.csv", mo);
  REQUIRE(m.ok());
  CHECK(m->frames[0].gaze_yaw == Approx(-0.2).margin(1e-9));
  CHECK(m->frames[1].head_yaw == Approx(0.1).margin(1e-9));
}

TEST_CASE("OpenFace CSV round trip keeps gaze and combined head rotations", "[eval][io]") {
  synth::config c;
  c.duration_s = 5.0;
  c.dropouts = 0;
  synth::stream s = synth::generate(c);
  // give the head large combined rotations so the Euler re-ordering matters
  for (std::size_t i = 0; i < s.track.frames.size(); ++i) {
    auto& f = s.track.frames[i];
    f.head_yaw = deg2rad(30.0 * std::sin(0.7 * i / 30.0));
    f.head_pitch = deg2rad(-20.0 + 15.0 * std::cos(1.1 * i / 30.0));
    f.head_roll = deg2rad(10.0 * std::sin(1.9 * i / 30.0));
  }
  const std::string text = synth::to_openface_csv(s.track);
  auto r = io::parse_tracker_csv(text, "synthetic_openface.csv");
  REQUIRE(r.ok());
  REQUIRE(r->frames.size() == s.track.frames.size());
  std::size_t checked = 0;
  for (std::size_t i = 0; i < r->frames.size(); ++i) {
    const auto& a = r->frames[i];
    const auto& b = s.track.frames[i];
    CHECK(a.tracked == b.tracked);
    if (!b.tracked) continue;
    ++checked;
    // %.6f radians in the text: 1e-5 rad tolerance
    CHECK(a.gaze_yaw == Approx(b.gaze_yaw).margin(1e-5));
    CHECK(a.gaze_pitch == Approx(b.gaze_pitch).margin(1e-5));
    CHECK(a.head_yaw == Approx(b.head_yaw).margin(1e-5));
    CHECK(a.head_pitch == Approx(b.head_pitch).margin(1e-5));
    CHECK(a.head_roll == Approx(b.head_roll).margin(1e-5));
  }
  CHECK(checked > 100);
  // Without the spaces after commas (some OpenFace post-processing writes it so).
  std::string tight = text;
  for (std::size_t k; (k = tight.find(", ")) != std::string::npos;) tight.erase(k + 1, 1);
  auto r2 = io::parse_tracker_csv(tight, "tight.csv");
  REQUIRE(r2.ok());
  REQUIRE(r2->frames.size() == r->frames.size());
  CHECK(r2->frames[10].gaze_yaw == r->frames[10].gaze_yaw);
  // Gaze vectors only (no gaze_angle columns).
  const std::string vec =
      "timestamp,success,confidence,gaze_0_x,gaze_0_y,gaze_0_z,gaze_1_x,gaze_1_y,gaze_1_z\n"
      "0.0,1,0.9,0.1,0.0,-0.995,0.1,0.0,-0.995\n";
  auto r3 = io::parse_tracker_csv(vec, "vec.csv");
  REQUIRE(r3.ok());
  CHECK_FALSE(r3->has_head);
  CHECK(r3->frames[0].gaze_yaw == Approx(std::atan2(0.1, 0.995)).margin(1e-9));
}

TEST_CASE("plain tracker CSV reads degrees in our conventions", "[eval][io]") {
  const std::string csv =
      "# a comment\n"
      "time_s,gaze_yaw_deg,gaze_pitch_deg,head_pitch_deg,head_yaw_deg,head_roll_deg,confidence\n"
      "0.0, 10, -5, 2, 3, 4, 0.9\n"
      "\n"
      "0.1,11,-6,2,3,4,0.2\n";
  auto r = io::parse_tracker_csv(csv, "plain.csv");
  REQUIRE(r.ok());
  REQUIRE(r->frames.size() == 2);
  CHECK(r->frames[0].gaze_yaw == Approx(deg2rad(10.0)));
  CHECK(r->frames[0].gaze_pitch == Approx(deg2rad(-5.0)));
  CHECK(r->frames[0].head_pitch == Approx(deg2rad(2.0)));
  CHECK(r->frames[0].head_yaw == Approx(deg2rad(3.0)));
  CHECK(r->frames[0].head_roll == Approx(deg2rad(4.0)));
  CHECK(r->frames[1].confidence == Approx(0.2));
}

#ifdef S3GAZE_TOOL_PATH
TEST_CASE("s3gaze annotate runs end to end on an OpenFace file", "[eval][annotate][tool]") {
  synth::config c;
  c.seed = 99;
  c.duration_s = 120.0;
  const synth::stream s = synth::generate(c);
  const std::string dir = tmp_dir();
  const std::string in = dir + "/track.csv", out = dir + "/labels.csv";
  REQUIRE(io::atomic_write_file(in, synth::to_openface_csv(s.track)).ok());
  const std::string cmd = std::string(S3GAZE_TOOL_PATH) + " annotate " + in + " -o " + out + " --quiet";
  REQUIRE(std::system(cmd.c_str()) == 0);
  auto lab = io::read_labels_or_intervals_csv(out);
  REQUIRE(lab.ok());
  REQUIRE_FALSE(lab->is_intervals);
  REQUIRE(lab->labels.size() == s.truth.size());
  const score sc = score_labels(lab->labels.state, s.truth);
  INFO("tool accuracy " << sc.accuracy);
  CHECK(sc.accuracy >= 0.95);
  // The header comment carries the partner direction and phi.
  bool found = false;
  for (const auto& cm : lab->comments) {
    if (cm.find("partner_yaw_deg=") == std::string::npos) continue;
    found = true;
    double py = 0, pp = 0, phi = 0, eps = 0;
    REQUIRE(std::sscanf(cm.c_str(), "partner_yaw_deg=%lf partner_pitch_deg=%lf phi_deg=%lf epsilon_deg=%lf",
                        &py, &pp, &phi, &eps) == 4);
    CHECK(std::fabs(py - c.partner_yaw_deg) <= 2.0);
    CHECK(std::fabs(pp - c.partner_pitch_deg) <= 2.0);
    CHECK(std::fabs(phi - s.phi_true_deg) <= 2.0);
  }
  CHECK(found);
  // --fps resamples.
  const std::string out10 = dir + "/labels10.csv";
  REQUIRE(std::system((std::string(S3GAZE_TOOL_PATH) + " annotate " + in + " -o " + out10 +
                       " --fps 10 --quiet").c_str()) == 0);
  auto lab10 = io::read_labels_csv(out10);
  REQUIRE(lab10.ok());
  CHECK(lab10->size() == Approx(s.truth.size() / 3.0).margin(2));
  std::filesystem::remove_all(dir);
}
#endif
