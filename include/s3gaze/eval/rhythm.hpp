// SPDX-License-Identifier: MIT
// eval/rhythm.hpp: the rhythmic (speech-driven) part of a tracked head motion.
//
// The S3 paper (Section 4.3) models head rotation as a gaze-driven part (the head turning
// toward where the eyes go) plus a rhythmic part (beats with speech), and extracts the
// latter for training:
//  1. Split the stream into sliding windows (window_s long, every hop_s).
//  2. In each window, DTW (eval/dtw.hpp) between the eye (gaze) rotation and the head
//     rotation, both (pitch, yaw) with the window mean removed: cost matrix, accumulated
//     cost, backtracking. The window's alignment cost is the path cost per path step divided
//     by the head's mean distance from its window mean (the cost of pairing it with a still
//     gaze): a dimensionless "share of the head motion the gaze does not explain". Without
//     this normalisation (ours) the rhythm itself sets every window's cost, and the mean
//     splits windows where the head follows the gaze about at random.
//     Two refinements of ours: the gaze side carries band_s of context on each side
//     (subsequence DTW within a Sakoe-Chiba band), so a head that lags the gaze near a window
//     edge can still be paired with the gaze that drove it; and the constant offset left by
//     centring a lagged signal is estimated along the path and removed before re-aligning
//     (twice). Without them a head that follows the gaze exactly, 0.1-0.2 s late, scored
//     worse than a still head on the synthetic streams of tests/eval.
//  3. Windows whose cost is below the mean over all windows: the head follows the gaze
//     there, so subtract the aligned gaze rotation from the head (for head frame i, the
//     mean of the gaze frames the path pairs with i), scaled by `gain` (1, the paper) or, with
//     fit_gain, by the least-squares gain of head on aligned gaze clamped to [0, 1]; then
//     remove the window mean. Other windows: re-centre, i.e. subtract the window's mean head
//     pose so the window sits at the rest pose. Roll has no gaze counterpart: re-centred.
//  4. Concatenate: the windows overlap and are cross-faded with Hann weights, which
//     interpolates across the jumps between neighbouring windows' results.
// Frames with tracker failure or low confidence are first filled by linear interpolation of
// head and gaze across the gap.
//
// Output: per input frame, rhythmic (pitch, yaw, roll) in radians around the rest pose.
// Not guaranteed: a rhythm slower than the window (about 1/window_s Hz) is removed with the
// window means, and a gaze shift inside a window where the head does not follow is kept.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "../core/math.hpp"
#include "../core/status.hpp"
#include "dtw.hpp"
#include "track.hpp"

namespace s3gaze::eval {

struct rhythm_config {
  double window_s = 2.0;
  double hop_s = 0.5;
  double band_s = 0.5;          ///< DTW band: the head may lag or lead the gaze this much
  double min_confidence = 0.75;
  bool fit_gain = false;        ///< false: subtract the aligned gaze as is (the paper)
};

struct rhythm_result {
  std::vector<double> time_s;
  std::vector<double> pitch, yaw, roll;  ///< radians
  std::size_t windows = 0;
  std::size_t subtracted_windows = 0;    ///< windows below the mean cost
  double mean_cost = 0.0;                ///< mean normalised cost (see step 2)
  std::vector<double> window_start_s;    ///< per window: start time
  std::vector<double> window_cost;       ///< per window: normalised DTW cost
  std::vector<bool> window_subtracted;   ///< per window: gaze subtracted (else re-centred)
};

namespace detail {

/// The input's channels (times, gaze and head angles) with invalid frames filled.
struct rhythm_channels {
  std::vector<double> t, gp, gy, hp, hy, hr;
  std::vector<bool> ok;
};

/// Copies the track into channels and marks the frames to trust. invalid_argument when the
/// times do not increase or no frame is valid.
inline status load_rhythm_channels(const track& in, const rhythm_config& cfg, rhythm_channels& c) {
  const std::size_t n = in.frames.size();
  c.t.resize(n);
  c.gp.resize(n);
  c.gy.resize(n);
  c.hp.resize(n);
  c.hy.resize(n);
  c.hr.resize(n);
  c.ok.resize(n);
  std::size_t n_ok = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const track_frame& f = in.frames[i];
    if (i > 0 && !(f.time_s > in.frames[i - 1].time_s)) return status::invalid_argument;
    c.t[i] = f.time_s;
    c.gp[i] = f.gaze_pitch;
    c.gy[i] = f.gaze_yaw;
    c.hp[i] = f.head_pitch;
    c.hy[i] = f.head_yaw;
    c.hr[i] = f.head_roll;
    c.ok[i] = f.tracked && f.confidence >= cfg.min_confidence && std::isfinite(f.gaze_yaw) &&
              std::isfinite(f.gaze_pitch) && std::isfinite(f.head_pitch) &&
              std::isfinite(f.head_yaw) && std::isfinite(f.head_roll);
    n_ok += c.ok[i] ? 1 : 0;
  }
  return n_ok == 0 ? status::invalid_argument : status::ok;
}

/// Fills the gaps between valid frames by linear interpolation (held flat at the ends).
inline void fill_rhythm_gaps(rhythm_channels& c) {
  const std::size_t n = c.t.size();
  std::vector<double>* ch[5] = {&c.gp, &c.gy, &c.hp, &c.hy, &c.hr};
  std::size_t prev = n;
  for (std::size_t i = 0; i <= n; ++i) {
    if (i < n && !c.ok[i]) continue;
    const std::size_t a = prev, b = i;  // gap (a, b)
    for (std::size_t k = (a == n ? 0 : a + 1); k < b; ++k)
      for (auto* v : ch) {
        if (a == n && b == n) break;
        if (a == n) (*v)[k] = (*v)[b];
        else if (b == n) (*v)[k] = (*v)[a];
        else (*v)[k] = (*v)[a] + (c.t[k] - c.t[a]) / (c.t[b] - c.t[a]) * ((*v)[b] - (*v)[a]);
      }
    prev = i;
  }
}

/// The sliding windows in frames: length, DTW band and the start of each (the last one flush
/// with the end).
struct rhythm_windows {
  std::size_t wlen = 0, band = 0;
  std::vector<std::size_t> starts;
};
inline rhythm_windows make_rhythm_windows(const std::vector<double>& t, const rhythm_config& cfg) {
  const std::size_t n = t.size();
  rhythm_windows w;
  const double dt = (t[n - 1] - t[0]) / static_cast<double>(n - 1);
  std::size_t wlen = static_cast<std::size_t>(std::lround(cfg.window_s / dt));
  std::size_t hop = static_cast<std::size_t>(std::lround(cfg.hop_s / dt));
  w.band = static_cast<std::size_t>(std::lround(cfg.band_s / dt));
  wlen = std::max<std::size_t>(4, std::min(wlen, n));
  hop = std::max<std::size_t>(1, std::min(hop, wlen));
  for (std::size_t s = 0; s + wlen <= n; s += hop) w.starts.push_back(s);
  if (w.starts.empty() || w.starts.back() + wlen < n) w.starts.push_back(n - wlen);
  w.wlen = wlen;
  return w;
}

/// Window rows of (pitch, yaw) minus their mean over the window [s, s + wlen); the context
/// [c0, c0 + clen) (the window plus up to `band` frames each side) is centred by the same mean.
inline void centred_rows(std::size_t wlen, std::size_t s, std::size_t c0, std::size_t clen, const std::vector<double>& p,
                         const std::vector<double>& y, std::vector<double>& dst) {
  double mp = 0.0, my = 0.0;
  for (std::size_t k = 0; k < wlen; ++k) {
    mp += p[s + k];
    my += y[s + k];
  }
  mp /= static_cast<double>(wlen);
  my /= static_cast<double>(wlen);
  for (std::size_t k = 0; k < clen; ++k) {
    dst[2 * k] = p[c0 + k] - mp;
    dst[2 * k + 1] = y[c0 + k] - my;
  }
}

/// One window's alignment of head to gaze (step 2).
struct rhythm_window {
  std::size_t start, ctx_start, ctx_len;
  double cost;  ///< normalised DTW cost
  std::vector<std::pair<std::size_t, std::size_t>> path;
};

/// Step 2 for the window at s: subsequence DTW of the centred head rows `a` against the gaze
/// rows `b` with `band` frames of context, the lag offset removed twice, the cost normalised.
/// internal if DTW gives no path.
inline status align_rhythm_window(const rhythm_channels& c, const rhythm_windows& ws, std::size_t s,
                                  std::vector<double>& a, std::vector<double>& b, rhythm_window& w) {
  const std::size_t n = c.t.size(), wlen = ws.wlen, band = ws.band;
  const std::size_t c0 = s >= band ? s - band : 0;
  const std::size_t c1 = std::min(n, s + wlen + band);
  const std::size_t clen = c1 - c0;
  centred_rows(wlen, s, s, wlen, c.hp, c.hy, a);
  centred_rows(wlen, s, c0, clen, c.gp, c.gy, b);
  // Subsequence DTW of the head window against the gaze with `band` frames of context: the
  // head may lag (or lead) the gaze by up to band_s, also across the window edges.
  dtw_result r = dtw_subsequence(a.data(), wlen, b.data(), clen, 2, band, s - c0);
  // Removing each signal's own mean leaves an offset when the head lags: the lagged
  // window holds more of the old pose. Estimate it along the path and align again.
  for (int pass = 0; pass < 2 && !r.path.empty(); ++pass) {
    double op = 0.0, oy = 0.0;
    for (const auto& pr : r.path) {
      op += a[2 * pr.first] - b[2 * pr.second];
      oy += a[2 * pr.first + 1] - b[2 * pr.second + 1];
    }
    op /= static_cast<double>(r.path.size());
    oy /= static_cast<double>(r.path.size());
    for (std::size_t k = 0; k < clen; ++k) {
      b[2 * k] += op;
      b[2 * k + 1] += oy;
    }
    r = dtw_subsequence(a.data(), wlen, b.data(), clen, 2, band, s - c0);
  }
  if (r.path.empty()) return status::internal;
  // Normalise by the cost of pairing the head with a still gaze (its mean distance from the
  // window mean): 1 = aligning with the gaze explains nothing, near 0 = the head follows.
  double still = 0.0;
  for (std::size_t k = 0; k < wlen; ++k) still += std::hypot(a[2 * k], a[2 * k + 1]);
  still /= static_cast<double>(wlen);
  const double per_step = r.cost / static_cast<double>(r.path.size());
  w = rhythm_window{s, c0, clen, per_step / (still > 1e-9 ? still : 1e-9), std::move(r.path)};
  return status::ok;
}

/// Step 3 for a window the head follows the gaze in: the centred head rows `a` minus the gaze
/// rows `b` the path pairs with each head frame (their mean), times the gain (1, or the
/// least-squares gain clamped to [0, 1] with fit_gain), re-centred, into rp / ry.
inline void subtract_aligned_gaze(const rhythm_window& w, std::size_t wlen, const rhythm_config& cfg,
                                  const std::vector<double>& a, const std::vector<double>& b, std::vector<double>& ag,
                                  std::vector<double>& cnt, std::vector<double>& rp, std::vector<double>& ry) {
  std::fill(ag.begin(), ag.end(), 0.0);
  std::fill(cnt.begin(), cnt.end(), 0.0);
  for (const auto& pr : w.path) {
    ag[2 * pr.first] += b[2 * pr.second];
    ag[2 * pr.first + 1] += b[2 * pr.second + 1];
    cnt[pr.first] += 1.0;
  }
  double num = 0.0, den = 0.0;
  for (std::size_t k = 0; k < wlen; ++k) {
    ag[2 * k] /= cnt[k];
    ag[2 * k + 1] /= cnt[k];
    num += a[2 * k] * ag[2 * k] + a[2 * k + 1] * ag[2 * k + 1];
    den += ag[2 * k] * ag[2 * k] + ag[2 * k + 1] * ag[2 * k + 1];
  }
  double g = 1.0;
  if (cfg.fit_gain) g = den > 1e-12 ? clamp(num / den, 0.0, 1.0) : 0.0;
  double mp = 0.0, my = 0.0;
  for (std::size_t k = 0; k < wlen; ++k) {
    rp[k] = a[2 * k] - g * ag[2 * k];
    ry[k] = a[2 * k + 1] - g * ag[2 * k + 1];
    mp += rp[k];
    my += ry[k];
  }
  mp /= static_cast<double>(wlen);
  my /= static_cast<double>(wlen);
  for (std::size_t k = 0; k < wlen; ++k) {
    rp[k] -= mp;
    ry[k] -= my;
  }
}

/// Step 4: the Hann cross-fade of the windows' results.
struct rhythm_mix {
  std::vector<double> p, y, r, w;
  explicit rhythm_mix(std::size_t n) : p(n, 0.0), y(n, 0.0), r(n, 0.0), w(n, 0.0) {}
  /// Adds the window at s: pitch rp, yaw ry, roll = head roll minus its window mean.
  void add(std::size_t s, std::size_t wlen, const std::vector<double>& rp, const std::vector<double>& ry,
           const std::vector<double>& hr) {
    double mr = 0.0;
    for (std::size_t k = 0; k < wlen; ++k) mr += hr[s + k];
    mr /= static_cast<double>(wlen);
    for (std::size_t k = 0; k < wlen; ++k) {
      // Hann weight, floored so the first and last frames of the stream still get a value.
      const double h =
          0.5 - 0.5 * std::cos(k_two_pi * (static_cast<double>(k) + 0.5) / static_cast<double>(wlen));
      const double wt = h + 1e-6;
      p[s + k] += wt * rp[k];
      y[s + k] += wt * ry[k];
      r[s + k] += wt * (hr[s + k] - mr);
      w[s + k] += wt;
    }
  }
};

}  // namespace detail

/// Extracts the rhythmic head motion. invalid_argument when there are fewer than 2 frames,
/// times do not increase, or no frame is valid.
inline status extract_rhythm(const track& in, const rhythm_config& cfg, rhythm_result& out) {
  out = rhythm_result{};
  const std::size_t n = in.frames.size();
  if (n < 2) return status::invalid_argument;
  detail::rhythm_channels c;
  const status st = detail::load_rhythm_channels(in, cfg, c);
  if (st != status::ok) return st;
  detail::fill_rhythm_gaps(c);
  const detail::rhythm_windows ws = detail::make_rhythm_windows(c.t, cfg);
  const std::size_t wlen = ws.wlen;
  // Step 2: align every window.
  std::vector<detail::rhythm_window> wins;
  std::vector<double> a(2 * wlen), b(2 * (wlen + 2 * ws.band));
  double cost_sum = 0.0;
  for (std::size_t s : ws.starts) {
    detail::rhythm_window w;
    if (detail::align_rhythm_window(c, ws, s, a, b, w) != status::ok) return status::internal;
    cost_sum += w.cost;
    wins.push_back(std::move(w));
  }
  out.windows = wins.size();
  out.mean_cost = cost_sum / static_cast<double>(wins.size());
  // Steps 3 and 4: per window, subtract the aligned gaze or re-centre; cross-fade.
  detail::rhythm_mix mix(n);
  std::vector<double> rp(wlen), ry(wlen), ag(2 * wlen), cnt(wlen);
  for (const detail::rhythm_window& w : wins) {
    const std::size_t s = w.start;
    detail::centred_rows(wlen, s, s, wlen, c.hp, c.hy, a);
    const bool subtract = w.cost < out.mean_cost;
    out.window_start_s.push_back(c.t[s]);
    out.window_cost.push_back(w.cost);
    out.window_subtracted.push_back(subtract);
    if (subtract) {
      ++out.subtracted_windows;
      detail::centred_rows(wlen, s, w.ctx_start, w.ctx_len, c.gp, c.gy, b);
      detail::subtract_aligned_gaze(w, wlen, cfg, a, b, ag, cnt, rp, ry);
    } else {
      for (std::size_t k = 0; k < wlen; ++k) {
        rp[k] = a[2 * k];
        ry[k] = a[2 * k + 1];
      }
    }
    mix.add(s, wlen, rp, ry, c.hr);
  }
  out.time_s = c.t;
  out.pitch.resize(n);
  out.yaw.resize(n);
  out.roll.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.pitch[i] = mix.p[i] / mix.w[i];
    out.yaw[i] = mix.y[i] / mix.w[i];
    out.roll[i] = mix.r[i] / mix.w[i];
  }
  return status::ok;
}

}  // namespace s3gaze::eval
