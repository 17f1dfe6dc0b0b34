// SPDX-License-Identifier: MIT
// `s3gaze rhythm-extract TRACK.csv -o RHYTHM.csv`: the rhythmic part of a tracked head
// motion (the S3 paper's Section 4.3; eval/rhythm.hpp).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <s3gaze/eval/rhythm.hpp>
#include <s3gaze/io/file.hpp>
#include <s3gaze/io/tracker_csv.hpp>

#include "command.hpp"

namespace {

bool parse_pos(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(v) && v > 0.0;
}

int run_rhythm_extract(s3gaze::cli::args& a) {
  using namespace s3gaze;
  std::string err;
  if (!a.parse({"-o", "--output", "--window", "--hop", "--band", "--input-fps",
                "--min-confidence"},
               {"--fit-gain", "--mirror", "--quiet"}, err))
    return cli::bad_input(err);
  if (a.positional().size() != 1)
    return cli::bad_input("rhythm-extract needs one TRACK.csv (see s3gaze help rhythm-extract)");
  const std::string out_path = a.get("-o", a.get("--output"));
  if (out_path.empty()) return cli::bad_input("rhythm-extract needs -o RHYTHM.csv");
  eval::rhythm_config cfg;
  cfg.fit_gain = a.has("--fit-gain");
  io::tracker_options topt;
  topt.mirror = a.has("--mirror");
  struct opt_t {
    const char* name;
    double* dst;
  } opts[] = {{"--window", &cfg.window_s},
              {"--hop", &cfg.hop_s},
              {"--band", &cfg.band_s},
              {"--input-fps", &topt.fps},
              {"--min-confidence", &cfg.min_confidence}};
  for (auto& o : opts) {
    if (!a.has(o.name)) continue;
    if (!parse_pos(a.get(o.name), *o.dst))
      return cli::bad_input(std::string("option ") + o.name + ": '" + a.get(o.name) +
                            "' is not a positive number");
  }
  const std::string in_path = a.positional()[0];
  auto tr = io::read_tracker_csv(in_path, topt);
  if (!tr) return cli::bad_input(tr.err().message());
  if (!tr->has_head)
    return cli::bad_input(in_path + ": no head pose columns (pose_Rx, pose_Ry, pose_Rz)");
  eval::rhythm_result res;
  const status st = eval::extract_rhythm(*tr, cfg, res);
  if (!ok(st))
    return cli::bad_input(in_path + ": cannot extract the rhythm (" + to_string(st) +
                          "): needs at least 2 frames, one of them tracked");
  std::string s = "# s3gaze rhythm-extract " + in_path + "\n";
  char buf[1400];  // %.6f/%.4f of any finite double fit (DBL_MAX has 309 digits)
  std::snprintf(buf, sizeof buf,
                "# windows=%zu subtracted=%zu mean_normalised_cost=%.4f window_s=%.3f hop_s=%.3f "
                "gain=%s\n",
                res.windows, res.subtracted_windows, res.mean_cost, cfg.window_s, cfg.hop_s,
                cfg.fit_gain ? "fit" : "1");
  s += buf;
  s += "time_s,pitch_deg,yaw_deg,roll_deg\n";
  for (std::size_t i = 0; i < res.time_s.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.6f,%.4f,%.4f,%.4f\n", res.time_s[i], rad2deg(res.pitch[i]),
                  rad2deg(res.yaw[i]), rad2deg(res.roll[i]));
    s += buf;
  }
  auto w = io::atomic_write_file(out_path, s);
  if (!w) return cli::bad_input(w.err().message());
  if (!a.has("--quiet"))
    std::printf("%s: %zu frames, %zu of %zu windows had the gaze subtracted\n", out_path.c_str(),
                res.time_s.size(), res.subtracted_windows, res.windows);
  return cli::k_exit_ok;
}

// The name has a dash, so register by hand (the macro takes an identifier).
const s3gaze::cli::registrar k_rhythm_extract_registrar(
    "rhythm-extract", "rhythmic head motion from a gaze/head track (DTW against the gaze)",
    "usage: s3gaze rhythm-extract TRACK.csv -o RHYTHM.csv [options]\n"
    "  TRACK.csv: as for annotate, with head pose\n"
    "  writes time_s,pitch_deg,yaw_deg,roll_deg: the head motion with the gaze-driven part\n"
    "  removed, around the rest pose\n"
    "options:\n"
    "  --window S          sliding DTW window (default 2.0 s)\n"
    "  --hop S             window step (default 0.5 s)\n"
    "  --band S            largest head-gaze lag the DTW may align (default 0.5 s)\n"
    "  --fit-gain          subtract the least-squares share of the aligned gaze (default: all\n"
    "                      of it, as the paper)\n"
    "  --min-confidence C  frames below are interpolated over (default 0.75)\n"
    "  --input-fps N       frame rate of an OpenFace file without a timestamp column\n"
    "  --mirror            the video is mirrored: flip yaw and roll\n"
    "  --quiet             print nothing on success",
    run_rhythm_extract);

}  // namespace
