// SPDX-License-Identifier: MIT
// eval/metrics.hpp: the S3 paper's gaze-aversion metrics (Section 6.1, Table 2) and its two
// baselines.
//
// Inputs are two label sequences on one frame grid (times t[i]); states are 0 focus,
// 1 averted, -1 unknown. A frame is judged when both labels are known; the rest are left out.
//  accuracy     share of judged frames where the labels agree
//  IOU          Jaccard index of the averted frames: |P ∩ T| / |P ∪ T| over judged frames
//               (1 when neither sequence averts at all)
//  gaze-on      a transition averted -> focus between two consecutive judged frames i-1, i,
//               at time t[i]; gaze-off: focus -> averted. A predicted transition matches a
//               true one of the same kind within ±tolerance_s (0.5 s by default), one-to-one
//               (greedy in time order, which gives a maximum matching for this interval
//               structure). Accuracy = matched / true transitions (recall; 1 when there are
//               no true and no predicted ones, 0 when there are only predicted ones); the
//               precision matched / predicted is reported beside it.
//  aversion-instance ratio  predicted aversion instances / true ones, an instance being a
//               maximal run of judged averted frames (0 when neither has any; +inf when
//               only the prediction has some).
// Baselines (Table 2): stare never averts; statistical alternates focus and aversion runs
// whose lengths (in frames) are drawn uniformly from the truth's own focus and aversion runs,
// starting in focus with the truth's focus share, over the whole grid; seeded with
// s3gaze::rng, its metrics averaged over `runs` (20) runs, run r using rng(seed).fork(r).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "../core/rng.hpp"
#include "track.hpp"

namespace s3gaze::eval {

struct aversion_metrics {
  double accuracy = 0.0;
  double iou = 0.0;
  double gaze_on_accuracy = 0.0;
  double gaze_off_accuracy = 0.0;
  double gaze_on_precision = 0.0;
  double gaze_off_precision = 0.0;
  double aversion_instance_ratio = 0.0;
  std::size_t judged_frames = 0;
  std::size_t true_gaze_on = 0, pred_gaze_on = 0, matched_gaze_on = 0;
  std::size_t true_gaze_off = 0, pred_gaze_off = 0, matched_gaze_off = 0;
  std::size_t true_aversions = 0, pred_aversions = 0;
};

namespace detail {

/// Greedy one-to-one matching of sorted time lists within ±tol. Returns the matched count.
inline std::size_t match_within(const std::vector<double>& truth, const std::vector<double>& pred,
                                double tol) noexcept {
  std::size_t j = 0, matched = 0;
  for (double t : truth) {
    while (j < pred.size() && pred[j] < t - tol - 1e-9) ++j;
    if (j < pred.size() && pred[j] <= t + tol + 1e-9) {
      ++matched;
      ++j;
    }
  }
  return matched;
}

inline double ratio_or(std::size_t num, std::size_t den, double if_both_zero,
                       double if_den_zero) noexcept {
  if (den == 0) return num == 0 ? if_both_zero : if_den_zero;
  return static_cast<double>(num) / static_cast<double>(den);
}

}  // namespace detail

/// Metrics of `pred` against `truth` (same length as `time_s`). Lengths must agree; if they
/// do not, the shorter length is used.
inline aversion_metrics compute_metrics(const std::vector<double>& time_s,
                                        const std::vector<std::int8_t>& pred,
                                        const std::vector<std::int8_t>& truth,
                                        double tolerance_s = 0.5) {
  aversion_metrics m;
  std::size_t n = time_s.size();
  n = pred.size() < n ? pred.size() : n;
  n = truth.size() < n ? truth.size() : n;
  auto judged = [&](std::size_t i) { return pred[i] >= 0 && truth[i] >= 0; };
  std::size_t agree = 0, inter = 0, uni = 0;
  std::vector<double> t_on, t_off, p_on, p_off;
  for (std::size_t i = 0; i < n; ++i) {
    if (!judged(i)) continue;
    ++m.judged_frames;
    const bool pa = pred[i] == k_averted, ta = truth[i] == k_averted;
    agree += pa == ta ? 1 : 0;
    inter += (pa && ta) ? 1 : 0;
    uni += (pa || ta) ? 1 : 0;
    const bool prev_judged = i > 0 && judged(i - 1);
    if (prev_judged) {
      if (truth[i - 1] != truth[i]) (ta ? t_off : t_on).push_back(time_s[i]);
      if (pred[i - 1] != pred[i]) (pa ? p_off : p_on).push_back(time_s[i]);
    }
    if (ta && !(prev_judged && truth[i - 1] == k_averted)) ++m.true_aversions;
    if (pa && !(prev_judged && pred[i - 1] == k_averted)) ++m.pred_aversions;
  }
  const double inf = std::numeric_limits<double>::infinity();
  m.accuracy = detail::ratio_or(agree, m.judged_frames, 0.0, 0.0);
  m.iou = detail::ratio_or(inter, uni, 1.0, 1.0);
  m.true_gaze_on = t_on.size();
  m.pred_gaze_on = p_on.size();
  m.true_gaze_off = t_off.size();
  m.pred_gaze_off = p_off.size();
  m.matched_gaze_on = detail::match_within(t_on, p_on, tolerance_s);
  m.matched_gaze_off = detail::match_within(t_off, p_off, tolerance_s);
  m.gaze_on_accuracy = detail::ratio_or(m.matched_gaze_on, m.true_gaze_on, 1.0, 0.0);
  m.gaze_off_accuracy = detail::ratio_or(m.matched_gaze_off, m.true_gaze_off, 1.0, 0.0);
  m.gaze_on_precision = detail::ratio_or(m.matched_gaze_on, m.pred_gaze_on, 1.0, 0.0);
  m.gaze_off_precision = detail::ratio_or(m.matched_gaze_off, m.pred_gaze_off, 1.0, 0.0);
  m.aversion_instance_ratio = detail::ratio_or(m.pred_aversions, m.true_aversions, 0.0, inf);
  return m;
}

/// The stare baseline: focus on every frame.
inline std::vector<std::int8_t> stare_baseline(std::size_t n) {
  return std::vector<std::int8_t>(n, static_cast<std::int8_t>(k_focus));
}

/// Run lengths (frames) of focus and aversion in `truth`; runs end at unknown frames.
inline void run_lengths(const std::vector<std::int8_t>& truth, std::vector<std::size_t>& focus,
                        std::vector<std::size_t>& averted) {
  focus.clear();
  averted.clear();
  std::size_t i = 0;
  while (i < truth.size()) {
    if (truth[i] < 0) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < truth.size() && truth[j] == truth[i]) ++j;
    (truth[i] == k_focus ? focus : averted).push_back(j - i);
    i = j;
  }
}

/// One statistical-baseline sequence of n frames (see the file comment).
inline std::vector<std::int8_t> statistical_baseline(const std::vector<std::int8_t>& truth,
                                                     rng& r) {
  const std::size_t n = truth.size();
  std::vector<std::size_t> fr, ar;
  run_lengths(truth, fr, ar);
  if (ar.empty() || fr.empty()) {
    return std::vector<std::int8_t>(n, static_cast<std::int8_t>(ar.empty() ? k_focus : k_averted));
  }
  std::size_t fsum = 0, asum = 0;
  for (std::size_t v : fr) fsum += v;
  for (std::size_t v : ar) asum += v;
  const double focus_share = static_cast<double>(fsum) / static_cast<double>(fsum + asum);
  std::vector<std::int8_t> out;
  out.reserve(n);
  bool focus = r.bernoulli(focus_share);
  while (out.size() < n) {
    const std::vector<std::size_t>& pool = focus ? fr : ar;
    std::size_t len = pool[static_cast<std::size_t>(r.uniform_int(pool.size()))];
    for (std::size_t k = 0; k < len && out.size() < n; ++k)
      out.push_back(static_cast<std::int8_t>(focus ? k_focus : k_averted));
    focus = !focus;
  }
  return out;
}

/// Metrics of the statistical baseline, averaged over `runs` seeded runs.
inline aversion_metrics statistical_baseline_metrics(const std::vector<double>& time_s,
                                                     const std::vector<std::int8_t>& truth,
                                                     std::uint64_t seed, int runs = 20,
                                                     double tolerance_s = 0.5) {
  aversion_metrics avg;
  if (runs < 1) runs = 1;
  const rng base(seed);
  for (int k = 0; k < runs; ++k) {
    rng r = base.fork(static_cast<std::uint64_t>(k));
    const aversion_metrics m =
        compute_metrics(time_s, statistical_baseline(truth, r), truth, tolerance_s);
    avg.accuracy += m.accuracy;
    avg.iou += m.iou;
    avg.gaze_on_accuracy += m.gaze_on_accuracy;
    avg.gaze_off_accuracy += m.gaze_off_accuracy;
    avg.gaze_on_precision += m.gaze_on_precision;
    avg.gaze_off_precision += m.gaze_off_precision;
    avg.aversion_instance_ratio += m.aversion_instance_ratio;
    avg.judged_frames = m.judged_frames;
    avg.true_gaze_on = m.true_gaze_on;
    avg.true_gaze_off = m.true_gaze_off;
    avg.true_aversions = m.true_aversions;
    avg.pred_gaze_on += m.pred_gaze_on;
    avg.pred_gaze_off += m.pred_gaze_off;
    avg.matched_gaze_on += m.matched_gaze_on;
    avg.matched_gaze_off += m.matched_gaze_off;
    avg.pred_aversions += m.pred_aversions;
  }
  const double inv = 1.0 / runs;
  avg.accuracy *= inv;
  avg.iou *= inv;
  avg.gaze_on_accuracy *= inv;
  avg.gaze_off_accuracy *= inv;
  avg.gaze_on_precision *= inv;
  avg.gaze_off_precision *= inv;
  avg.aversion_instance_ratio *= inv;
  // counts of the prediction side: rounded means
  const auto mean_count = [&](std::size_t s) {
    return static_cast<std::size_t>(static_cast<double>(s) * inv + 0.5);
  };
  avg.pred_gaze_on = mean_count(avg.pred_gaze_on);
  avg.pred_gaze_off = mean_count(avg.pred_gaze_off);
  avg.matched_gaze_on = mean_count(avg.matched_gaze_on);
  avg.matched_gaze_off = mean_count(avg.matched_gaze_off);
  avg.pred_aversions = mean_count(avg.pred_aversions);
  return avg;
}

/// Label of `src` nearest in time to each of `times`; times more than `max_gap_s` from every
/// source time get unknown. Source times must be non-decreasing.
inline std::vector<std::int8_t> sample_labels(const label_track& src,
                                              const std::vector<double>& times,
                                              double max_gap_s) {
  std::vector<std::int8_t> out(times.size(), static_cast<std::int8_t>(k_unknown));
  if (src.size() == 0) return out;
  std::size_t j = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double t = times[i];
    while (j + 1 < src.size() && std::fabs(src.time_s[j + 1] - t) <= std::fabs(src.time_s[j] - t))
      ++j;
    if (std::fabs(src.time_s[j] - t) <= max_gap_s) out[i] = src.state[j];
  }
  return out;
}

/// Labels at `times` from focus intervals: focus inside any [start, end), averted elsewhere.
inline std::vector<std::int8_t> labels_from_intervals(const std::vector<interval>& focus,
                                                      const std::vector<double>& times) {
  std::vector<std::int8_t> out(times.size(), static_cast<std::int8_t>(k_averted));
  for (std::size_t i = 0; i < times.size(); ++i)
    for (const interval& iv : focus)
      if (times[i] >= iv.start_s && times[i] < iv.end_s) {
        out[i] = static_cast<std::int8_t>(k_focus);
        break;
      }
  return out;
}

}  // namespace s3gaze::eval
