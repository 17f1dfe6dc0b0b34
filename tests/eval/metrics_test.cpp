// SPDX-License-Identifier: MIT
// Metrics and baselines (S3 Section 6.1, Table 2) on hand-computed cases; labels CSV and
// tracker CSV error reporting; the evaluate tool and the tools' exit codes on bad input.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <s3gaze/eval/metrics.hpp>
#include <s3gaze/io/animation.hpp>
#include <s3gaze/io/file.hpp>
#include <s3gaze/io/labels_csv.hpp>
#include <s3gaze/io/tracker_csv.hpp>

#include "synth.hpp"

using namespace s3gaze;

namespace {

std::vector<double> seconds(std::size_t n, double fps = 1.0) {
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = static_cast<double>(i) / fps;
  return t;
}

std::string data_path(const std::string& name) {
  return std::string(S3GAZE_TEST_DATA_DIR) + "/eval/" + name;
}

}  // namespace

TEST_CASE("metrics equal a hand-computed case", "[eval][metrics]") {
  //            t = 0  1  2  3  4  5  6  7  8  9
  const std::vector<std::int8_t> truth{0, 0, 1, 1, 0, 0, 0, 1, 1, 0};
  const std::vector<std::int8_t> pred{0, 1, 1, 0, 0, 0, 0, 0, 1, 1};
  const auto t = seconds(10);
  // Agreement at 0, 2, 4, 5, 6, 8: 6/10. Averted: truth {2,3,7,8}, pred {1,2,8,9}:
  // intersection {2,8}, union {1,2,3,7,8,9}: 2/6. Truth gaze-off at 2 and 7, gaze-on at 4 and
  // 9; pred gaze-off at 1 and 8, gaze-on at 3. Two aversions each.
  const auto m = eval::compute_metrics(t, pred, truth, 0.5);
  CHECK(m.judged_frames == 10);
  CHECK(m.accuracy == Approx(0.6));
  CHECK(m.iou == Approx(1.0 / 3.0));
  CHECK(m.true_gaze_off == 2);
  CHECK(m.true_gaze_on == 2);
  CHECK(m.pred_gaze_off == 2);
  CHECK(m.pred_gaze_on == 1);
  CHECK(m.gaze_off_accuracy == 0.0);  // every predicted one is 1 s away
  CHECK(m.gaze_on_accuracy == 0.0);
  CHECK(m.aversion_instance_ratio == Approx(1.0));
  // With a 1 s tolerance: off 2<->1 and 7<->8 match (2/2); on 4<->3 (1/2), 9 has none.
  const auto m1 = eval::compute_metrics(t, pred, truth, 1.0);
  CHECK(m1.gaze_off_accuracy == Approx(1.0));
  CHECK(m1.gaze_on_accuracy == Approx(0.5));
  CHECK(m1.gaze_on_precision == Approx(1.0));
  CHECK(m1.gaze_off_precision == Approx(1.0));
}

TEST_CASE("metrics leave unknown frames out", "[eval][metrics]") {
  //          t = 0  1  2   3  4  5
  const std::vector<std::int8_t> truth{0, 0, 1, -1, 1, 0};
  const std::vector<std::int8_t> pred{0, 1, 1, 1, 0, 0};
  // Judged 0,1,2,4,5; agreement at 0, 2, 5: 3/5. Averted: truth {2,4}, pred {1,2}: 1/3.
  // Truth transitions between judged neighbours: off at 2, on at 5. Pred: off at 1 (its 1->0
  // at 4 follows the unknown frame 3 and is not counted). Aversions: truth 2 (the unknown
  // frame splits them), pred 1.
  const auto m = eval::compute_metrics(seconds(6), pred, truth, 1.0);
  CHECK(m.judged_frames == 5);
  CHECK(m.accuracy == Approx(0.6));
  CHECK(m.iou == Approx(1.0 / 3.0));
  CHECK(m.true_gaze_off == 1);
  CHECK(m.true_gaze_on == 1);
  CHECK(m.pred_gaze_off == 1);
  CHECK(m.pred_gaze_on == 0);
  CHECK(m.gaze_off_accuracy == Approx(1.0));
  CHECK(m.gaze_on_accuracy == 0.0);
  CHECK(m.true_aversions == 2);
  CHECK(m.pred_aversions == 1);
  CHECK(m.aversion_instance_ratio == Approx(0.5));
}

TEST_CASE("transition matching is one-to-one", "[eval][metrics]") {
  CHECK(eval::detail::match_within({1.0, 1.2}, {1.1}, 0.5) == 1);
  CHECK(eval::detail::match_within({1.0, 2.0}, {1.4, 1.6}, 0.5) == 2);
  CHECK(eval::detail::match_within({1.0}, {1.6}, 0.5) == 0);
  CHECK(eval::detail::match_within({1.0}, {1.5}, 0.5) == 1);  // the tolerance is inclusive
  CHECK(eval::detail::match_within({}, {1.0}, 0.5) == 0);
}

TEST_CASE("stare baseline scores exactly zero on IOU and transitions", "[eval][metrics]") {
  synth::config c;
  c.duration_s = 60.0;
  const synth::stream s = synth::generate(c);
  const auto t = seconds(s.truth.size(), c.fps);
  const auto m = eval::compute_metrics(t, eval::stare_baseline(t.size()), s.truth);
  REQUIRE(m.true_aversions > 5);
  CHECK(m.iou == 0.0);
  CHECK(m.gaze_on_accuracy == 0.0);
  CHECK(m.gaze_off_accuracy == 0.0);
  CHECK(m.aversion_instance_ratio == 0.0);
  std::size_t focus = 0, known = 0;
  for (auto v : s.truth) {
    known += v >= 0 ? 1 : 0;
    focus += v == 0 ? 1 : 0;
  }
  CHECK(m.accuracy == Approx(static_cast<double>(focus) / known));
}

TEST_CASE("statistical baseline is reproducible and built from the truth's runs",
          "[eval][metrics]") {
  synth::config c;
  c.duration_s = 120.0;
  const synth::stream s = synth::generate(c);
  const auto t = seconds(s.truth.size(), c.fps);
  const auto a = eval::statistical_baseline_metrics(t, s.truth, 42, 20);
  const auto b = eval::statistical_baseline_metrics(t, s.truth, 42, 20);
  const auto d = eval::statistical_baseline_metrics(t, s.truth, 43, 20);
  CHECK(a.accuracy == b.accuracy);
  CHECK(a.iou == b.iou);
  CHECK(a.gaze_on_accuracy == b.gaze_on_accuracy);
  CHECK(a.gaze_off_accuracy == b.gaze_off_accuracy);
  CHECK(a.aversion_instance_ratio == b.aversion_instance_ratio);
  CHECK(a.accuracy != d.accuracy);
  // Chance-level agreement: about focus share^2 + averted share^2 (0.5-0.75 here), IOU well
  // below a real predictor's, and about as many aversions as the truth.
  CHECK(a.accuracy > 0.4);
  CHECK(a.accuracy < 0.8);
  CHECK(a.iou > 0.05);
  CHECK(a.iou < 0.5);
  CHECK(a.aversion_instance_ratio == Approx(1.0).margin(0.3));
  // Every complete run of a generated sequence has a length found among the truth's runs.
  std::vector<std::size_t> fr, ar;
  eval::run_lengths(s.truth, fr, ar);
  REQUIRE(!fr.empty());
  REQUIRE(!ar.empty());
  rng r(5);
  const auto seq = eval::statistical_baseline(s.truth, r);
  REQUIRE(seq.size() == s.truth.size());
  std::vector<std::size_t> sf, sa;
  eval::run_lengths(seq, sf, sa);
  auto in = [](const std::vector<std::size_t>& pool, std::size_t v) {
    for (auto p : pool)
      if (p == v) return true;
    return false;
  };
  // skip the last run (cut by the end of the grid); two equal-state neighbours merge, which
  // cannot happen since the sequence alternates
  const bool last_is_focus = seq.back() == 0;
  for (std::size_t k = 0; k + (last_is_focus ? 1 : 0) < sf.size(); ++k) CHECK(in(fr, sf[k]));
  for (std::size_t k = 0; k + (last_is_focus ? 0 : 1) < sa.size(); ++k) CHECK(in(ar, sa[k]));
}

TEST_CASE("labels from focus intervals and resampling", "[eval][metrics]") {
  const std::vector<eval::interval> iv{{0.0, 2.0}, {4.0, 9.0}};
  const auto l = eval::labels_from_intervals(iv, seconds(11));
  const std::vector<std::int8_t> want{0, 0, 1, 1, 0, 0, 0, 0, 0, 1, 1};
  CHECK(l == want);
  eval::label_track src;
  src.time_s = {0.0, 1.0, 2.0};
  src.state = {0, 1, 0};
  const auto s = eval::sample_labels(src, {0.2, 0.6, 1.4, 2.4, 3.0}, 0.5);
  const std::vector<std::int8_t> want_s{0, 1, 1, 0, -1};
  CHECK(s == want_s);
}

TEST_CASE("labels and interval CSVs read and report errors", "[eval][io]") {
  auto iv = io::read_labels_or_intervals_csv(data_path("intervals.csv"));
  REQUIRE(iv.ok());
  REQUIRE(iv->is_intervals);
  REQUIRE(iv->intervals.size() == 2);
  CHECK(iv->intervals[1].start_s == 4.0);
  CHECK(iv->intervals[1].end_s == 9.0);
  eval::label_track l;
  l.time_s = {0.0, 0.5, 1.0};
  l.state = {0, 1, -1};
  const std::string text = io::format_labels_csv(l, {"partner_yaw_deg=1.000"});
  auto back = io::parse_labels_or_intervals_csv(text, "mem.csv");
  REQUIRE(back.ok());
  CHECK(back->labels.state == l.state);
  CHECK(back->labels.time_s == l.time_s);
  REQUIRE(back->comments.size() == 1);
  CHECK(back->comments[0] == "partner_yaw_deg=1.000");
  // Regression (found by fuzz_labels_csv): a huge time used to be cut by a 64-byte buffer.
  eval::label_track huge;
  huge.time_s = {0.0, 2.3e60};
  huge.state = {1, 0};
  auto hb = io::parse_labels_or_intervals_csv(io::format_labels_csv(huge), "huge.csv");
  REQUIRE(hb.ok());
  CHECK(hb->labels.state == huge.state);
  CHECK(hb->labels.time_s[1] == Approx(2.3e60));
  auto bad_state = io::parse_labels_or_intervals_csv("time_s,state\n0,0\n1,2\n", "s.csv");
  REQUIRE_FALSE(bad_state.ok());
  CHECK(bad_state.err().where == "line 3, column 2 (state)");
  auto bad_iv = io::parse_labels_or_intervals_csv("start_s,end_s\n3,1\n", "i.csv");
  REQUIRE_FALSE(bad_iv.ok());
  CHECK(bad_iv.err().where == "line 2, column 2 (end_s)");
  auto back_t = io::parse_labels_or_intervals_csv("time_s,state\n1,0\n1,1\n", "t.csv");
  REQUIRE_FALSE(back_t.ok());
  CHECK(back_t.err().problem.find("time must increase") != std::string::npos);
  auto no_header = io::parse_labels_or_intervals_csv("0,1\n", "h.csv");
  REQUIRE_FALSE(no_header.ok());
  CHECK(no_header.err().where == "line 1");
}

TEST_CASE("malformed tracker CSVs get file, line, column and problem", "[eval][io]") {
  {
    auto r = io::read_tracker_csv(data_path("openface_missing_column.csv"));
    REQUIRE_FALSE(r.ok());
    CHECK(r.err().file == data_path("openface_missing_column.csv"));
    CHECK(r.err().where == "line 1");
    CHECK(r.err().problem == "missing column 'gaze_angle_y'");
  }
  {
    auto r = io::read_tracker_csv(data_path("openface_non_numeric.csv"));
    REQUIRE_FALSE(r.ok());
    CHECK(r.err().where == "line 3, column 6 (gaze_angle_x)");
    CHECK(r.err().problem == "'0.1O' is not a finite number");
  }
  {
    auto r = io::read_tracker_csv(data_path("plain_time_backwards.csv"));
    REQUIRE_FALSE(r.ok());
    CHECK(r.err().where == "line 4, column 1 (time_s)");
    CHECK(r.err().problem.find("time must increase") != std::string::npos);
  }
  auto cells = io::parse_tracker_csv("timestamp,gaze_angle_x,gaze_angle_y\n0,0\n", "c.csv");
  REQUIRE_FALSE(cells.ok());
  CHECK(cells.err().where == "line 2");
  CHECK(cells.err().problem == "expected 3 cells as in the header, found 2");
  auto nan = io::parse_tracker_csv("timestamp,gaze_angle_x,gaze_angle_y\n0,nan,0\n", "n.csv");
  REQUIRE_FALSE(nan.ok());
  CHECK(nan.err().where == "line 2, column 2 (gaze_angle_x)");
  auto empty = io::parse_tracker_csv("", "e.csv");
  REQUIRE_FALSE(empty.ok());
  auto header_only = io::parse_tracker_csv("timestamp,gaze_angle_x,gaze_angle_y\n", "h.csv");
  REQUIRE_FALSE(header_only.ok());
  CHECK(header_only.err().problem == "no data rows after the header");
  auto unknown = io::parse_tracker_csv("a,b,c\n1,2,3\n", "u.csv");
  REQUIRE_FALSE(unknown.ok());
  CHECK(unknown.err().problem.find("unrecognised header") == 0);
  auto half_pose = io::parse_tracker_csv("timestamp,gaze_angle_x,gaze_angle_y,pose_Rx\n0,0,0,0\n", "p.csv");
  REQUIRE_FALSE(half_pose.ok());
  CHECK(half_pose.err().problem == "missing column 'pose_Ry'");
  auto no_time = io::parse_tracker_csv("frame,gaze_angle_x,gaze_angle_y\n1,0,0\n", "f.csv");
  REQUIRE_FALSE(no_time.ok());
  io::tracker_options o;
  o.fps = 25.0;
  auto with_fps = io::parse_tracker_csv("frame,gaze_angle_x,gaze_angle_y\n1,0,0\n2,0,0\n", "f.csv", o);
  REQUIRE(with_fps.ok());
  CHECK(with_fps->frames[1].time_s == Approx(0.04));
}

#ifdef S3GAZE_TOOL_PATH
namespace {

struct run_result {
  int code = -1;
  std::string out, err;
};

run_result run_tool(const std::string& args, const std::string& dir) {
  const std::string o = dir + "/stdout.txt", e = dir + "/stderr.txt";
  const std::string cmd = std::string(S3GAZE_TOOL_PATH) + " " + args + " >" + o + " 2>" + e;
  const int rc = std::system(cmd.c_str());
  run_result r;
  r.code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  auto so = io::read_file(o);
  auto se = io::read_file(e);
  if (so) r.out = *so;
  if (se) r.err = *se;
  return r;
}

std::string make_dir(const char* tag) {
  namespace fs = std::filesystem;
  const fs::path p = fs::temp_directory_path() / (std::string("s3gaze_eval_") + tag + "_" + std::to_string(::getpid()));
  fs::create_directories(p);
  return p.string();
}

}  // namespace

TEST_CASE("tools exit with 2 and name file, line and column on malformed tracker CSVs",
          "[eval][io][tool]") {
  const std::string dir = make_dir("badcsv");
  for (const char* cmd : {"annotate", "rhythm-extract"}) {
    const auto a = run_tool(std::string(cmd) + " " + data_path("openface_non_numeric.csv") + " -o " + dir + "/x.csv", dir);
    CHECK(a.code == 2);
    CHECK(a.err.find(data_path("openface_non_numeric.csv") + ": line 3, column 6 (gaze_angle_x): '0.1O' is not a finite number") != std::string::npos);
    const auto b = run_tool(std::string(cmd) + " " + data_path("plain_time_backwards.csv") + " -o " + dir + "/x.csv", dir);
    CHECK(b.code == 2);
    CHECK(b.err.find("line 4, column 1 (time_s): time must increase") != std::string::npos);
    const auto c = run_tool(std::string(cmd) + " " + data_path("openface_missing_column.csv") + " -o " + dir + "/x.csv", dir);
    CHECK(c.code == 2);
    CHECK(c.err.find("line 1: missing column 'gaze_angle_y'") != std::string::npos);
    const auto d = run_tool(std::string(cmd) + " " + dir + "/does_not_exist.csv -o " + dir + "/x.csv", dir);
    CHECK(d.code == 2);
    CHECK(d.err.find("cannot open file") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir + "/x.csv"));
  }
  const auto u = run_tool("annotate " + data_path("intervals.csv"), dir);
  CHECK(u.code == 2);  // no -o
  std::filesystem::remove_all(dir);
}

TEST_CASE("s3gaze evaluate: labels, intervals and animation JSON against baselines",
          "[eval][metrics][tool]") {
  const std::string dir = make_dir("evaluate");
  // Truth and a prediction that is the truth shifted by 0.2 s (6 frames).
  synth::config c;
  c.duration_s = 60.0;
  c.dropouts = 0;  // so every true transition has its shifted copy among judged frames
  const synth::stream s = synth::generate(c);
  eval::label_track truth, pred;
  truth.time_s = seconds(s.truth.size(), c.fps);
  truth.state = s.truth;
  pred.time_s = truth.time_s;
  pred.state.resize(s.truth.size());
  for (std::size_t i = 0; i < s.truth.size(); ++i) {
    std::int8_t v = s.truth[i >= 6 ? i - 6 : 0];
    pred.state[i] = v < 0 ? 0 : v;
  }
  REQUIRE(io::atomic_write_file(dir + "/truth.csv", io::format_labels_csv(truth)).ok());
  REQUIRE(io::atomic_write_file(dir + "/pred.csv", io::format_labels_csv(pred)).ok());
  const auto r = run_tool("evaluate " + dir + "/pred.csv " + dir + "/truth.csv --json --seed 9", dir);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out, nullptr, false);
  REQUIRE_FALSE(j.is_discarded());
  const auto want = eval::compute_metrics(truth.time_s, pred.state, truth.state, 0.5);
  CHECK(j["metrics"]["accuracy"].get<double>() == Approx(want.accuracy));
  CHECK(j["metrics"]["iou"].get<double>() == Approx(want.iou));
  CHECK(j["metrics"]["gaze_on_accuracy"].get<double>() == 1.0);  // 0.2 s late: within 0.5 s
  CHECK(j["metrics"]["gaze_off_accuracy"].get<double>() == 1.0);
  CHECK(j["stare"]["iou"].get<double>() == 0.0);
  CHECK(j["stare"]["gaze_on_accuracy"].get<double>() == 0.0);
  CHECK(j["stare"]["gaze_off_accuracy"].get<double>() == 0.0);
  const auto st = eval::statistical_baseline_metrics(truth.time_s, truth.state, 9, 20, 0.5);
  CHECK(j["statistical"]["accuracy"].get<double>() == Approx(st.accuracy));
  CHECK(j["statistical_runs"].get<int>() == 20);
  // The same seed gives the same report.
  const auto r2 = run_tool("evaluate " + dir + "/pred.csv " + dir + "/truth.csv --json --seed 9", dir);
  CHECK(r2.out == r.out);
  // A tolerance under the shift: no transition matches.
  const auto r3 = run_tool("evaluate " + dir + "/pred.csv " + dir + "/truth.csv --json --tolerance 0.1", dir);
  REQUIRE(r3.code == 0);
  const auto j3 = nlohmann::json::parse(r3.out, nullptr, false);
  CHECK(j3["metrics"]["gaze_on_accuracy"].get<double>() == 0.0);
  // Text table.
  const auto rt = run_tool("evaluate " + dir + "/pred.csv " + dir + "/truth.csv", dir);
  REQUIRE(rt.code == 0);
  CHECK(rt.out.find("accuracy") != std::string::npos);
  CHECK(rt.out.find("statistical") != std::string::npos);
  // Focus-interval truth on the prediction's grid.
  const auto ri = run_tool("evaluate " + dir + "/pred.csv " + data_path("intervals.csv") + " --json", dir);
  REQUIRE(ri.code == 0);
  // Animation JSON prediction with two agents (written by the exporters' own writer).
  io::animation anim;
  anim.fps = c.fps;
  anim.frame_count = pred.size();
  std::vector<pipeline::agent_frame> fa(pred.size(), pipeline::neutral_frame()), fb = fa;
  for (std::size_t i = 0; i < pred.size(); ++i) fa[i].state = static_cast<std::uint8_t>(pred.state[i]);
  anim.agents.emplace_back("alice", fa);
  anim.agents.emplace_back("bob", fb);
  anim.agents[1].position = {{1.f, 1.6f, 0.f}};
  const auto w = io::write_animation(anim, dir + "/anim.json");
  REQUIRE(w.ok());
  const auto ra = run_tool("evaluate " + dir + "/anim.json " + dir + "/truth.csv --json --agent alice", dir);
  INFO(ra.err);
  REQUIRE(ra.code == 0);
  const auto ja = nlohmann::json::parse(ra.out, nullptr, false);
  CHECK(ja["metrics"]["accuracy"].get<double>() == Approx(want.accuracy));
  const auto rb = run_tool("evaluate " + dir + "/anim.json " + dir + "/truth.csv --json --agent bob", dir);
  REQUIRE(rb.code == 0);
  CHECK(nlohmann::json::parse(rb.out)["metrics"]["iou"].get<double>() == 0.0);  // bob stares
  const auto rn = run_tool("evaluate " + dir + "/anim.json " + dir + "/truth.csv", dir);
  CHECK(rn.code == 2);
  CHECK(rn.err.find("--agent") != std::string::npos);
  const auto rx = run_tool("evaluate " + dir + "/anim.json " + dir + "/truth.csv --agent carol", dir);
  CHECK(rx.code == 2);
  CHECK(rx.err.find("no agent named 'carol'") != std::string::npos);
  std::filesystem::remove_all(dir);
}
#endif
