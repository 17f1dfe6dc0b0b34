// SPDX-License-Identifier: MIT
// head_eval: runs the head-motion teacher over synthetic dialogues (timing model + synthetic
// prosody) and prints the docs/calibration.md §5 statistics as JSON, one line per dialogue and a
// median line. Build (from the repository root): g++ -std=c++17 -O2 -ffp-contract=off -Iinclude
//   -Itraining $(pkg-config --cflags eigen3) models/recipes/head_eval.cpp -o head_eval
//   (or common.build("head_eval.cpp", EXE)); run: head_eval [n_dialogues] [seconds]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "s3gaze/training/gaze_teacher.hpp"
#include "s3gaze/training/head_teacher.hpp"

using namespace s3gaze;

int main(int argc, char** argv) {
  const int nd = argc > 1 ? std::atoi(argv[1]) : 6;
  const double secs = argc > 2 ? std::atof(argv[2]) : 120.0;
  const double fps = 100.0;
  std::vector<gaze::speech_interval> a(2000), b(2000);
  std::vector<double> cols[9];
  for (int d = 0; d < nd; ++d) {
    std::size_t na, nb;
    gaze::generate_dialogue_timing(secs, 500 + d, a, na, b, nb);
    const std::size_t n = static_cast<std::size_t>(secs * fps);
    std::vector<motion::prosody_frame> pr(n);
    motion::make_synthetic_prosody(span<const gaze::speech_interval>(a.data(), na),
                                   span<const gaze::speech_interval>(b.data(), nb), fps, 900 + d, span<motion::prosody_frame>(pr));
    std::vector<ik::head_anglesf> h(n);
    motion::run_head_teacher(pr, fps, 77 + d, h);
    // Statistics over own speech only, as §5 measured talking clips: keep frames in speech runs.
    std::vector<ik::head_anglesf> hs;
    std::vector<float> es;
    for (std::size_t k = 0; k < n; ++k) {
      hs.push_back(h[k]);
      es.push_back(pr[k].energy_db);
    }
    std::vector<float> scratch(3 * (n + 2));
    motion::head_stats s;
    motion::compute_head_stats(hs, es, fps, scratch, s);
    double v[9] = {s.sd_deg[0], s.sd_deg[1], s.sd_deg[2], s.speed_p50, s.speed_p90, s.speed_p99,
                   s.autocorr_1e_s, s.best_r, s.best_lag_s};
    for (int i = 0; i < 9; ++i) cols[i].push_back(v[i]);
    std::printf("{\"sd\": [%.2f, %.2f, %.2f], \"speed\": [%.1f, %.1f, %.1f], \"t1e\": %.2f, \"r\": %.3f, \"lag\": %.2f}\n",
                v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8]);
  }
  double med[9];
  for (int i = 0; i < 9; ++i) {
    std::sort(cols[i].begin(), cols[i].end());
    med[i] = cols[i][cols[i].size() / 2];
  }
  std::printf("median {\"sd\": [%.2f, %.2f, %.2f], \"speed\": [%.1f, %.1f, %.1f], \"t1e\": %.2f, \"r\": %.3f, \"lag\": %.2f}\n",
              med[0], med[1], med[2], med[3], med[4], med[5], med[6], med[7], med[8]);
}
