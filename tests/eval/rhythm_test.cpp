// SPDX-License-Identifier: MIT
// DTW against a brute-force reference; rhythmic head extraction (S3 Section 4.3) on a
// synthetic head motion = gaze-driven part + a known rhythm; the rhythm-extract tool.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <unistd.h>

#include <s3gaze/core/rng.hpp>
#include <s3gaze/eval/dtw.hpp>
#include <s3gaze/eval/rhythm.hpp>
#include <s3gaze/io/file.hpp>
#include <s3gaze/io/tracker_csv.hpp>

using namespace s3gaze;

namespace {

// Least total cost over every monotone path (steps (1,0), (0,1), (1,1)) within the band,
// by plain recursion over all paths: exponential, fine for n, m <= 6.
double brute_force(const std::vector<double>& a, const std::vector<double>& b, std::size_t dims,
                   std::size_t i, std::size_t j, std::size_t band) {
  const std::size_t n = a.size() / dims, m = b.size() / dims;
  const std::size_t off = i > j ? i - j : j - i;
  if (off > band) return std::numeric_limits<double>::infinity();
  double c = 0.0;
  for (std::size_t d = 0; d < dims; ++d) c += (a[i * dims + d] - b[j * dims + d]) * (a[i * dims + d] - b[j * dims + d]);
  c = std::sqrt(c);
  if (i == n - 1 && j == m - 1) return c;
  double best = std::numeric_limits<double>::infinity();
  if (i + 1 < n) best = std::min(best, brute_force(a, b, dims, i + 1, j, band));
  if (j + 1 < m) best = std::min(best, brute_force(a, b, dims, i, j + 1, band));
  if (i + 1 < n && j + 1 < m) best = std::min(best, brute_force(a, b, dims, i + 1, j + 1, band));
  return c + best;
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= x.size();
  my /= y.size();
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxy / std::sqrt(sxx * syy);
}

// A speaker's head = gaze-driven part + rhythm. Gaze shifts every 1-3 s; half of them the head
// follows (10-25 deg), the others are eye-only (4-12 deg: under ~20 deg people often move the
// eyes alone, docs/calibration.md §3). The gaze-driven part is the followed gaze trajectory
// replayed with a lag that varies between 0.07 and 0.23 s, i.e. a time warp of the gaze: the
// situation DTW is designed for. Rhythm: two sines per axis (1.3 and 2.3 Hz pitch, 0.9 and
// 1.7 Hz yaw, 1.1 Hz roll), 1-2 deg, like the talking-head spreads of docs/calibration.md §5.
struct rhythm_case {
  eval::track track;
  std::vector<double> rp, ry, rr;  // the true rhythm, degrees
  std::vector<std::string> labels;   // debug: shifts in each 2 s window at 0.5 s steps
};

rhythm_case make_rhythm_case(std::uint64_t seed, double fps = 30.0, double dur = 90.0) {
  rng r(seed);
  const std::size_t n = static_cast<std::size_t>(dur * fps);
  struct shift {
    double t, dy, dp;
    bool follow;
  };
  std::vector<shift> sh;
  for (double t = 1.0; t < dur; t += r.uniform(1.0, 3.0)) {
    const bool follow = r.bernoulli(0.5);
    const double amp = follow ? r.uniform(10.0, 25.0) : r.uniform(4.0, 12.0);
    const double th = r.uniform(0.0, 2.0 * k_pi);
    sh.push_back({t, amp * std::cos(th), 0.5 * amp * std::sin(th), follow});
  }
  // Gaze paths: each shift a 0.25 s minimum-jerk move; keep the targets within +-30 deg by
  // pulling back toward the centre.
  auto path = [&](double t, bool follow, double& y, double& p) {
    y = 0.0;
    p = 0.0;
    for (const shift& s : sh) {
      if (s.follow != follow) continue;
      const double u = (t - s.t) / 0.25;
      if (u <= 0.0) break;
      const double m = u >= 1.0 ? 1.0 : u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
      y += m * (s.dy - 0.3 * y);  // centre pull: 30% of the way back per shift
      p += m * (s.dp - 0.3 * p);
    }
  };
  const double ph[5] = {r.uniform(0, 6.28), r.uniform(0, 6.28), r.uniform(0, 6.28), r.uniform(0, 6.28),
                        r.uniform(0, 6.28)};
  rhythm_case c;
  c.track.frames.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = i / fps;
    // gaze = followed part + eye-only part; head = followed part, lagged
    double gy, gp, fy, fp, ey, ep;
    path(t, true, gy, gp);
    path(t, false, ey, ep);
    gy += ey;
    gp += ep;
    const double lag = 0.15 + 0.08 * std::sin(0.3 * t);
    path(t - lag, true, fy, fp);
    const double rp = 1.5 * std::sin(2 * k_pi * 1.3 * t + ph[0]) + 0.8 * std::sin(2 * k_pi * 2.3 * t + ph[1]);
    const double ry = 2.0 * std::sin(2 * k_pi * 0.9 * t + ph[2]) + 1.0 * std::sin(2 * k_pi * 1.7 * t + ph[3]);
    const double rr = 1.2 * std::sin(2 * k_pi * 1.1 * t + ph[4]);
    c.rp.push_back(rp);
    c.ry.push_back(ry);
    c.rr.push_back(rr);
    auto& f = c.track.frames[i];
    f.time_s = t;
    f.gaze_yaw = deg2rad(gy + r.normal(0.0, 0.2));
    f.gaze_pitch = deg2rad(gp + r.normal(0.0, 0.2));
    f.head_yaw = deg2rad(fy + ry + r.normal(0.0, 0.2));
    f.head_pitch = deg2rad(fp + rp + r.normal(0.0, 0.2));
    f.head_roll = deg2rad(rr + r.normal(0.0, 0.2));
  }
  for (double w0 = 0.0; w0 + 2.0 <= dur + 1e-9; w0 += 0.5) {
    std::string l;
    for (const shift& s : sh)
      if (s.t >= w0 - 0.3 && s.t < w0 + 2.0) l += s.follow ? "F" : "e";
    c.labels.push_back(l);
  }
  while (c.labels.size() < 400) c.labels.push_back("?");
  return c;
}

}  // namespace

TEST_CASE("DTW equals a brute-force search over all paths", "[eval][dtw]") {
  rng r(5);
  for (int trial = 0; trial < 300; ++trial) {
    const std::size_t n = 1 + r.uniform_int(6), m = 1 + r.uniform_int(6), dims = 1 + r.uniform_int(2);
    std::vector<double> a(n * dims), b(m * dims);
    for (double& v : a) v = r.normal(0.0, 1.0);
    for (double& v : b) v = r.normal(0.0, 1.0);
    const std::size_t band = trial % 3 == 0 ? std::numeric_limits<std::size_t>::max()
                                            : std::max<std::size_t>(n > m ? n - m : m - n, 1 + r.uniform_int(3));
    const eval::dtw_result res = eval::dtw(a.data(), n, b.data(), m, dims, band);
    const double ref = brute_force(a, b, dims, 0, 0, band);
    INFO("n " << n << " m " << m << " dims " << dims << " band " << band);
    REQUIRE(std::isfinite(ref));
    CHECK(res.cost == Approx(ref).epsilon(1e-12));
    // The path is monotone, continuous, from (0,0) to (n-1,m-1), and its cost is the total.
    REQUIRE(!res.path.empty());
    CHECK(res.path.front() == std::make_pair<std::size_t, std::size_t>(0, 0));
    CHECK(res.path.back() == std::make_pair(n - 1, m - 1));
    std::vector<double> C;
    eval::dtw_cost_matrix(a.data(), n, b.data(), m, dims, C);
    double sum = C[0];
    for (std::size_t k = 1; k < res.path.size(); ++k) {
      const auto [i0, j0] = res.path[k - 1];
      const auto [i1, j1] = res.path[k];
      CHECK(i1 - i0 <= 1);
      CHECK(j1 - j0 <= 1);
      CHECK(i1 + j1 > i0 + j0);
      sum += C[i1 * m + j1];
    }
    CHECK(sum == Approx(res.cost).epsilon(1e-12));
  }
}

// Subsequence reference: free start anywhere in row 0 and free end anywhere in the last row,
// cells within |j - (i + offset)| <= band.
double brute_force_sub(const std::vector<double>& a, const std::vector<double>& b, std::size_t dims,
                       std::size_t i, std::size_t j, std::size_t band, std::size_t offset) {
  const std::size_t n = a.size() / dims, m = b.size() / dims;
  const std::size_t c0 = i + offset;
  if ((j > c0 ? j - c0 : c0 - j) > band) return std::numeric_limits<double>::infinity();
  double c = 0.0;
  for (std::size_t d = 0; d < dims; ++d) c += (a[i * dims + d] - b[j * dims + d]) * (a[i * dims + d] - b[j * dims + d]);
  c = std::sqrt(c);
  if (i == n - 1) return c;  // free end (moving on along the last row only adds cost)
  double best = std::numeric_limits<double>::infinity();
  best = std::min(best, brute_force_sub(a, b, dims, i + 1, j, band, offset));
  if (j + 1 < m) best = std::min(best, brute_force_sub(a, b, dims, i, j + 1, band, offset));
  if (j + 1 < m) best = std::min(best, brute_force_sub(a, b, dims, i + 1, j + 1, band, offset));
  return c + best;
}

TEST_CASE("subsequence DTW equals a brute-force search", "[eval][dtw]") {
  rng r(8);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = 1 + r.uniform_int(5), dims = 1 + r.uniform_int(2);
    const std::size_t offset = r.uniform_int(3), band = 1 + r.uniform_int(3);
    const std::size_t m = n + offset + r.uniform_int(4);
    std::vector<double> a(n * dims), b(m * dims);
    for (double& v : a) v = r.normal(0.0, 1.0);
    for (double& v : b) v = r.normal(0.0, 1.0);
    double ref = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < m; ++j) ref = std::min(ref, brute_force_sub(a, b, dims, 0, j, band, offset));
    const auto res = eval::dtw_subsequence(a.data(), n, b.data(), m, dims, band, offset);
    INFO("n " << n << " m " << m << " offset " << offset << " band " << band);
    REQUIRE(std::isfinite(ref));
    CHECK(res.cost == Approx(ref).epsilon(1e-12));
    REQUIRE(!res.path.empty());
    CHECK(res.path.front().first == 0);
    CHECK(res.path.back().first == n - 1);
    std::vector<double> C;
    eval::dtw_cost_matrix(a.data(), n, b.data(), m, dims, C);
    double sum = C[res.path[0].first * m + res.path[0].second];
    for (std::size_t k = 1; k < res.path.size(); ++k) {
      const auto [i0, j0] = res.path[k - 1];
      const auto [i1, j1] = res.path[k];
      CHECK(i1 - i0 <= 1);
      CHECK(j1 - j0 <= 1);
      CHECK(i1 + j1 > i0 + j0);
      sum += C[i1 * m + j1];
    }
    CHECK(sum == Approx(res.cost).epsilon(1e-12));
  }
}

TEST_CASE("DTW aligns a delayed copy along the delay", "[eval][dtw]") {
  std::vector<double> a(40), b(40);
  for (int i = 0; i < 40; ++i) {
    a[i] = std::sin(0.3 * i);
    b[i] = std::sin(0.3 * (i - 4));  // b lags a by 4 samples
  }
  const auto res = eval::dtw(a.data(), 40, b.data(), 40, 1);
  std::size_t on_diag4 = 0;
  for (auto [i, j] : res.path) on_diag4 += (j == i + 4) ? 1 : 0;
  CHECK(on_diag4 >= 30);
  // Only the 4 unmatched samples at each end cost much: far below the unwarped pairing.
  double diag = 0.0;
  for (int i = 0; i < 40; ++i) diag += std::fabs(a[i] - b[i]);
  CHECK(res.cost < 0.3 * diag);
}

TEST_CASE("rhythm extraction recovers a rhythm added to gaze-driven head motion",
          "[eval][rhythm]") {
  for (std::uint64_t seed : {3ull, 17ull}) {
    const rhythm_case c = make_rhythm_case(seed);
    eval::rhythm_result res;
    REQUIRE(eval::extract_rhythm(c.track, eval::rhythm_config{}, res) == status::ok);
    REQUIRE(res.pitch.size() == c.rp.size());
    std::vector<double> est, ref, raw;
    for (std::size_t i = 0; i < c.rp.size(); ++i) {
      est.push_back(rad2deg(res.pitch[i]));
      est.push_back(rad2deg(res.yaw[i]));
      ref.push_back(c.rp[i]);
      ref.push_back(c.ry[i]);
      raw.push_back(rad2deg(c.track.frames[i].head_pitch));
      raw.push_back(rad2deg(c.track.frames[i].head_yaw));
    }
    std::vector<double> er, rr;
    for (std::size_t i = 0; i < c.rr.size(); ++i) {
      er.push_back(rad2deg(res.roll[i]));
      rr.push_back(c.rr[i]);
    }
    const double corr = pearson(est, ref), corr_raw = pearson(raw, ref);
    if (std::getenv("S3GAZE_RHYTHM_DEBUG")) std::printf("seed %llu corr %.4f raw %.4f subtracted %zu/%zu\n", (unsigned long long)seed, corr, corr_raw, res.subtracted_windows, res.windows);
    if (std::getenv("S3GAZE_RHYTHM_DEBUG_WINDOWS")) {
      for (std::size_t w = 0; w < res.windows; ++w) {
        const std::size_t i0 = static_cast<std::size_t>(res.window_start_s[w] * 30.0 + 0.5);
        double e = 0.0;
        for (std::size_t i = i0; i < i0 + 60 && i < c.rp.size(); ++i)
          e += std::pow(rad2deg(res.pitch[i]) - c.rp[i], 2) + std::pow(rad2deg(res.yaw[i]) - c.ry[i], 2);
        std::printf("w %6.2f cost %6.3f sub %d err %6.3f  %s\n", res.window_start_s[w],
                    rad2deg(res.window_cost[w]), (int)res.window_subtracted[w], std::sqrt(e / 120.0),
                    c.labels[w].c_str());
      }
    }
    INFO("seed " << seed << ": correlation " << corr << " (raw head " << corr_raw << "), windows "
                 << res.windows << ", subtracted " << res.subtracted_windows);
    CHECK(corr >= 0.9);
    CHECK(corr_raw < 0.5);  // the task is not trivial: the raw head is mostly gaze-driven
    CHECK(pearson(er, rr) >= 0.9);
  }
}

TEST_CASE("rhythm extraction refuses bad streams", "[eval][rhythm]") {
  eval::rhythm_result res;
  eval::track t;
  CHECK(eval::extract_rhythm(t, {}, res) == status::invalid_argument);
  t.frames.resize(10);
  for (int i = 0; i < 10; ++i) t.frames[i].time_s = 0.0;  // times do not increase
  CHECK(eval::extract_rhythm(t, {}, res) == status::invalid_argument);
}

#ifdef S3GAZE_TOOL_PATH
TEST_CASE("s3gaze rhythm-extract runs end to end on a plain CSV", "[eval][rhythm][tool]") {
  namespace fs = std::filesystem;
  const rhythm_case c = make_rhythm_case(23, 30.0, 60.0);
  const fs::path dir = fs::temp_directory_path() / ("s3gaze_eval_rhythm_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string csv = "time_s,gaze_yaw_deg,gaze_pitch_deg,head_pitch_deg,head_yaw_deg,head_roll_deg\n";
  char buf[256];
  for (const auto& f : c.track.frames) {
    std::snprintf(buf, sizeof buf, "%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", f.time_s, rad2deg(f.gaze_yaw),
                  rad2deg(f.gaze_pitch), rad2deg(f.head_pitch), rad2deg(f.head_yaw), rad2deg(f.head_roll));
    csv += buf;
  }
  const std::string in = (dir / "track.csv").string(), out = (dir / "rhythm.csv").string();
  REQUIRE(io::atomic_write_file(in, csv).ok());
  REQUIRE(std::system((std::string(S3GAZE_TOOL_PATH) + " rhythm-extract " + in + " -o " + out + " --quiet").c_str()) == 0);
  auto text = io::read_file(out);
  REQUIRE(text.ok());
  // Parse time_s,pitch_deg,yaw_deg,roll_deg.
  std::vector<double> est, ref;
  std::size_t row = 0;
  std::size_t pos = text->find("time_s,pitch_deg,yaw_deg,roll_deg\n");
  REQUIRE(pos != std::string::npos);
  pos += 34;
  while (pos < text->size()) {
    double t, p, y, r;
    REQUIRE(std::sscanf(text->c_str() + pos, "%lf,%lf,%lf,%lf", &t, &p, &y, &r) == 4);
    REQUIRE(row < c.rp.size());
    est.push_back(p);
    est.push_back(y);
    ref.push_back(c.rp[row]);
    ref.push_back(c.ry[row]);
    ++row;
    pos = text->find('\n', pos);
    if (pos == std::string::npos) break;
    ++pos;
  }
  REQUIRE(row == c.rp.size());
  CHECK(pearson(est, ref) >= 0.9);
  // A track without head pose cannot be processed: exit code 2.
  const std::string nohead = (dir / "nohead.csv").string();
  REQUIRE(io::atomic_write_file(nohead, "timestamp,gaze_angle_x,gaze_angle_y\n0,0,0\n0.1,0,0\n").ok());
  const int rc = std::system((std::string(S3GAZE_TOOL_PATH) + " rhythm-extract " + nohead + " -o " +
                              (dir / "x.csv").string() + " 2>/dev/null").c_str());
  CHECK(WEXITSTATUS(rc) == 2);
  fs::remove_all(dir);
}
#endif
