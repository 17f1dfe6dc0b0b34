// SPDX-License-Identifier: MIT
// `s3gaze annotate TRACK.csv -o LABELS.csv`: focus/aversion labels from tracked video
// (the S3 paper's Section 4.2; eval/annotate.hpp).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <s3gaze/eval/annotate.hpp>
#include <s3gaze/io/file.hpp>
#include <s3gaze/io/labels_csv.hpp>
#include <s3gaze/io/tracker_csv.hpp>

#include "command.hpp"

namespace {

bool parse_num(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(v);
}

int run_annotate(s3gaze::cli::args& a) {
  using namespace s3gaze;
  std::string err;
  if (!a.parse({"-o", "--output", "--fps", "--input-fps", "--min-confidence", "--max-gap",
                "--dispersion-deg", "--min-fixation"},
               {"--mirror", "--quiet"}, err))
    return cli::bad_input(err);
  if (a.positional().size() != 1) return cli::bad_input("annotate needs one TRACK.csv (see s3gaze help annotate)");
  const std::string out_path = a.get("-o", a.get("--output"));
  if (out_path.empty()) return cli::bad_input("annotate needs -o LABELS.csv");
  eval::annotate_config cfg;
  io::tracker_options topt;
  topt.mirror = a.has("--mirror");
  double fps = 0.0;
  struct opt_t {
    const char* name;
    double* dst;
    double lo;
  } opts[] = {{"--fps", &fps, 0.0},
              {"--input-fps", &topt.fps, 0.0},
              {"--min-confidence", &cfg.min_confidence, 0.0},
              {"--max-gap", &cfg.max_bridge_s, 0.0},
              {"--dispersion-deg", &cfg.idt.max_dispersion_deg, 0.0},
              {"--min-fixation", &cfg.idt.min_duration_s, 0.0}};
  for (auto& o : opts) {
    if (!a.has(o.name)) continue;
    double v;
    if (!parse_num(a.get(o.name), v) || v < o.lo)
      return cli::bad_input(std::string("option ") + o.name + ": '" + a.get(o.name) +
                            "' is not a non-negative number");
    *o.dst = v;
  }
  const std::string in_path = a.positional()[0];
  auto tr = io::read_tracker_csv(in_path, topt);
  if (!tr) return cli::bad_input(tr.err().message());
  eval::annotate_result res;
  const status st = eval::annotate(*tr, cfg, res);
  if (!ok(st))
    return cli::bad_input(in_path + ": cannot annotate (" + to_string(st) + "): found " +
                          std::to_string(res.fixations) +
                          " fixations; need at least 2 (is the gaze tracked? try --min-confidence "
                          "or --dispersion-deg)");
  eval::label_track labels = fps > 0.0 ? eval::resample_labels(res.labels, fps) : res.labels;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "partner_yaw_deg=%.3f partner_pitch_deg=%.3f phi_deg=%.3f epsilon_deg=%.3f",
                rad2deg(res.partner_yaw), rad2deg(res.partner_pitch), rad2deg(res.phi),
                rad2deg(res.epsilon));
  std::vector<std::string> comments{
      "s3gaze annotate " + in_path,
      buf,
  };
  std::size_t nf = 0, na = 0, nu = 0;
  for (auto s : labels.state) (s == 0 ? nf : s == 1 ? na : nu)++;
  std::snprintf(buf, sizeof buf,
                "fixations=%zu components=%zu transitions=%zu bridged_gaps=%zu frames=%zu "
                "focus=%zu averted=%zu unknown=%zu",
                res.fixations, res.components, res.transitions, res.bridged_gaps, labels.size(),
                nf, na, nu);
  comments.emplace_back(buf);
  comments.emplace_back("state: 0 focus, 1 averted, -1 unknown");
  auto w = io::atomic_write_file(out_path, io::format_labels_csv(labels, comments));
  if (!w) return cli::bad_input(w.err().message());
  if (!a.has("--quiet"))
    std::printf("%s: %s; %s\n", out_path.c_str(), comments[1].c_str(), comments[2].c_str());
  return cli::k_exit_ok;
}

}  // namespace

S3GAZE_REGISTER_COMMAND(
    annotate, "focus/aversion labels from an OpenFace or plain gaze/head track",
    "usage: s3gaze annotate TRACK.csv -o LABELS.csv [options]\n"
    "  TRACK.csv: OpenFace 2.x FeatureExtraction CSV, or time_s,gaze_yaw_deg,gaze_pitch_deg,\n"
    "             head_pitch_deg,head_yaw_deg,head_roll_deg[,confidence] (our conventions)\n"
    "  writes time_s,state (0 focus, 1 averted, -1 unknown) with the partner direction and\n"
    "  the cone angle phi in '#' header comments\n"
    "options:\n"
    "  --fps N             resample the labels to N frames/s (default: one per input frame)\n"
    "  --input-fps N       frame rate of an OpenFace file without a timestamp column\n"
    "  --min-confidence C  frames below are gaps (default 0.75)\n"
    "  --max-gap S         gaps up to S seconds are bridged, longer ones unknown (default 0.4)\n"
    "  --dispersion-deg D  I-DT dispersion threshold, yaw+pitch range (default 3.0; 4-6 for\n"
    "                      noisy webcam tracking)\n"
    "  --min-fixation S    I-DT minimum fixation duration (default 0.10)\n"
    "  --mirror            the video is mirrored: flip yaw and roll\n"
    "  --quiet             print nothing on success",
    run_annotate);
