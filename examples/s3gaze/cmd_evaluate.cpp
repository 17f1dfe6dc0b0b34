// SPDX-License-Identifier: MIT
// `s3gaze evaluate PRED TRUTH`: the S3 paper's gaze-aversion metrics (Section 6.1) of a
// prediction against a ground truth, beside the stare and statistical baselines (Table 2).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <s3gaze/eval/metrics.hpp>
#include <s3gaze/io/animation.hpp>
#include <s3gaze/io/file.hpp>
#include <s3gaze/io/labels_csv.hpp>

#include "command.hpp"

namespace {

bool looks_like_json(const std::string& path, const std::string& data) {
  if (path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0) return true;
  for (char c : data) {
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n') continue;
    return c == '{';
  }
  return false;
}

double median_step(const std::vector<double>& t) {
  if (t.size() < 2) return 1.0 / 30.0;
  std::vector<double> d;
  for (std::size_t i = 1; i < t.size(); ++i) d.push_back(t[i] - t[i - 1]);
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

nlohmann::json to_json(const s3gaze::eval::aversion_metrics& m) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"accuracy", num(m.accuracy)},
          {"iou", num(m.iou)},
          {"gaze_on_accuracy", num(m.gaze_on_accuracy)},
          {"gaze_off_accuracy", num(m.gaze_off_accuracy)},
          {"gaze_on_precision", num(m.gaze_on_precision)},
          {"gaze_off_precision", num(m.gaze_off_precision)},
          {"aversion_instance_ratio", num(m.aversion_instance_ratio)},
          {"pred_gaze_on", m.pred_gaze_on},
          {"pred_gaze_off", m.pred_gaze_off},
          {"matched_gaze_on", m.matched_gaze_on},
          {"matched_gaze_off", m.matched_gaze_off},
          {"pred_aversions", m.pred_aversions}};
}

int run_evaluate(s3gaze::cli::args& a) {
  using namespace s3gaze;
  std::string err;
  if (!a.parse({"--agent", "--tolerance", "--seed", "--runs", "-o", "--output"}, {"--json"}, err))
    return cli::bad_input(err);
  if (a.positional().size() != 2)
    return cli::bad_input("evaluate needs PRED and TRUTH (see s3gaze help evaluate)");
  double tol = 0.5;
  if (a.has("--tolerance")) {
    char* end = nullptr;
    const std::string s = a.get("--tolerance");
    tol = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || !(tol >= 0.0) || !std::isfinite(tol))
      return cli::bad_input("option --tolerance: '" + s + "' is not a non-negative number");
  }
  std::uint64_t seed = 1;
  int runs = 20;
  try {
    if (a.has("--seed")) seed = std::stoull(a.get("--seed"));
    if (a.has("--runs")) runs = std::stoi(a.get("--runs"));
  } catch (...) {
    return cli::bad_input("--seed and --runs take whole numbers");
  }
  if (runs < 1) return cli::bad_input("--runs must be at least 1");
  const std::string pred_path = a.positional()[0], truth_path = a.positional()[1];
  // PRED: animation JSON or labels CSV.
  auto pdata = io::read_file(pred_path);
  if (!pdata) return cli::bad_input(pdata.err().message());
  eval::label_track pred;
  if (looks_like_json(pred_path, *pdata)) {
    auto r = io::parse_animation_json(*pdata, pred_path);
    if (!r) return cli::bad_input(r.err().message());
    const std::string want = a.get("--agent");
    std::string names;
    const io::agent_track* ag = nullptr;
    for (const auto& t : r->agents) {
      names += (names.empty() ? "" : ", ") + t.name;
      if (t.name == want) ag = &t;
    }
    if (want.empty()) {
      if (r->agents.size() != 1)
        return cli::bad_input(pred_path + ": " + std::to_string(r->agents.size()) +
                              " agents (" + names + "): choose one with --agent NAME");
      ag = &r->agents[0];
    } else if (!ag) {
      return cli::bad_input(pred_path + ": no agent named '" + want + "' (agents: " + names + ")");
    }
    for (std::size_t k = 0; k < ag->frames.size(); ++k) {
      pred.time_s.push_back(static_cast<double>(k) / r->fps);
      pred.state.push_back(static_cast<std::int8_t>(ag->frames[k].state ? 1 : 0));
    }
    if (pred.size() == 0) return cli::bad_input(pred_path + ": the animation has no frames");
  } else {
    auto r = io::parse_labels_or_intervals_csv(*pdata, pred_path);
    if (!r) return cli::bad_input(r.err().message());
    if (r->is_intervals)
      return cli::bad_input(pred_path + ": PRED must be labels (time_s,state) or an animation JSON");
    pred = std::move(r->labels);
  }
  auto truth_r = io::read_labels_or_intervals_csv(truth_path);
  if (!truth_r) return cli::bad_input(truth_r.err().message());
  // The frame grid: the truth's label times, or the prediction's frames for interval lists.
  std::vector<double> grid;
  std::vector<std::int8_t> p, t;
  if (truth_r->is_intervals) {
    grid = pred.time_s;
    p = pred.state;
    t = eval::labels_from_intervals(truth_r->intervals, grid);
  } else {
    grid = truth_r->labels.time_s;
    t = truth_r->labels.state;
    p = eval::sample_labels(pred, grid, 0.75 * median_step(pred.time_s) + 1e-9);
  }
  const eval::aversion_metrics mp = eval::compute_metrics(grid, p, t, tol);
  if (mp.judged_frames == 0)
    return cli::bad_input("no frame is labelled in both " + pred_path + " and " + truth_path +
                          " (do their time ranges overlap?)");
  const eval::aversion_metrics ms = eval::compute_metrics(grid, eval::stare_baseline(grid.size()), t, tol);
  const eval::aversion_metrics mst = eval::statistical_baseline_metrics(grid, t, seed, runs, tol);
  std::string out;
  if (a.has("--json")) {
    nlohmann::json j = {{"pred", pred_path},
                        {"truth", truth_path},
                        {"tolerance_s", tol},
                        {"judged_frames", mp.judged_frames},
                        {"truth_gaze_on", mp.true_gaze_on},
                        {"truth_gaze_off", mp.true_gaze_off},
                        {"truth_aversions", mp.true_aversions},
                        {"metrics", to_json(mp)},
                        {"stare", to_json(ms)},
                        {"statistical", to_json(mst)},
                        {"statistical_runs", runs},
                        {"statistical_seed", seed}};
    out = j.dump(2) + "\n";
  } else {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "%zu frames judged; truth: %zu aversions, %zu gaze-on and %zu gaze-off "
                  "transitions; tolerance %.3g s\n",
                  mp.judged_frames, mp.true_aversions, mp.true_gaze_on, mp.true_gaze_off, tol);
    out += buf;
    std::snprintf(buf, sizeof buf, "%-24s %10s %10s %12s\n", "metric", "pred", "stare", "statistical");
    out += buf;
    auto row = [&](const char* name, double x, double y, double z) {
      std::snprintf(buf, sizeof buf, "%-24s %10.4f %10.4f %12.4f\n", name, x, y, z);
      out += buf;
    };
    row("accuracy", mp.accuracy, ms.accuracy, mst.accuracy);
    row("iou", mp.iou, ms.iou, mst.iou);
    row("gaze_on_accuracy", mp.gaze_on_accuracy, ms.gaze_on_accuracy, mst.gaze_on_accuracy);
    row("gaze_off_accuracy", mp.gaze_off_accuracy, ms.gaze_off_accuracy, mst.gaze_off_accuracy);
    row("aversion_instance_ratio", mp.aversion_instance_ratio, ms.aversion_instance_ratio,
        mst.aversion_instance_ratio);
    std::snprintf(buf, sizeof buf, "(statistical: mean of %d runs, seed %llu)\n", runs,
                  static_cast<unsigned long long>(seed));
    out += buf;
  }
  const std::string o = a.get("-o", a.get("--output"));
  if (!o.empty()) {
    auto w = io::atomic_write_file(o, out);
    if (!w) return cli::bad_input(w.err().message());
  } else {
    std::fputs(out.c_str(), stdout);
  }
  return cli::k_exit_ok;
}

}  // namespace

S3GAZE_REGISTER_COMMAND(
    evaluate, "gaze-aversion metrics of a prediction against ground truth, with baselines",
    "usage: s3gaze evaluate PRED TRUTH [--json] [--agent NAME] [--tolerance S] [--seed N]\n"
    "                       [--runs N] [-o FILE]\n"
    "  PRED:  an `s3gaze animate` JSON (pick the agent with --agent NAME) or a labels CSV\n"
    "         (time_s,state: 0 focus, 1 averted, -1 unknown)\n"
    "  TRUTH: a labels CSV or a focus-interval list (start_s,end_s; other times averted)\n"
    "  Frames unknown in either are left out. Metrics (S3 paper, Section 6.1): accuracy, IOU of\n"
    "  averted frames, gaze-on / gaze-off transition accuracy (a predicted transition within\n"
    "  --tolerance of a true one of the same kind, default 0.5 s, one-to-one), aversion-\n"
    "  instance ratio; beside the stare baseline and the statistical baseline (runs drawn\n"
    "  from the truth's own focus/aversion durations, mean of --runs 20, --seed 1).",
    run_evaluate);
