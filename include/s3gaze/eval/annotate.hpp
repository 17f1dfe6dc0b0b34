// SPDX-License-Identifier: MIT
// eval/annotate.hpp: per-frame focus/aversion labels from a tracked video of a speaker.
//
// The S3 paper's data preparation (Pan, Agrawal, Singh, TOG 2024, Section 4.2), step by step:
//  1. Frames with tracker failure or confidence < min_confidence are gaps (blinks, tracking
//     loss). A gap no longer than max_bridge_s between two good frames is bridged: the gaze is
//     interpolated linearly across it. Longer gaps (and gaps at the ends) stay unknown (-1).
//  2. I-DT fixation detection (eval/fixation.hpp) drops jitter and microsaccades.
//  3. A Gaussian mixture over fixation directions, weighted by duration (eval/gmm.hpp); the
//     mean of the largest component is the direction p of the off-screen partner.
//  4. The cone angle, Eq. 2:  phi = argmax_{phi >= eps} N(phi), N the number of focus/aversion
//     transitions between consecutive fixations when a fixation is "focus" iff its angle to p
//     is <= phi; eps = the smallest cone around p holding half the fixations of the partner
//     cluster (the median angle). The line search steps phi by phi_step_deg from eps to
//     phi_max_deg. N(phi) is flat over intervals of phi; we return the middle of the widest
//     interval reaching the maximum, i.e. the cone halfway between the outermost focus
//     fixation and the innermost aversion fixation.
//     Margin (our addition): a pair of consecutive fixations counts as a transition only when
//     one lies at least phi_margin_deg inside the cone and the other at least that far
//     outside. With margin 0 (the paper's exact count) small shifts between two spots of the
//     partner's face (eyes, mouth) that straddle a cone edge inside the partner cluster count
//     too, and on such data N(phi) peaks just above eps, cutting the partner cluster in half
//     (measured on the synthetic streams of tests/eval: phi 2.7-3.2 deg where the true cone
//     is 6). The default margin, half the I-DT dispersion threshold, is the resolution at
//     which fixations are told apart anyway.
//  5. Per-frame labels, Eq. 1: frame t is focus (0) iff angle(g_t, p) <= phi, averted (1)
//     otherwise, where g_t is the centroid of the fixation holding frame t (the raw,
//     possibly bridged, gaze for saccade frames).
//
// Not guaranteed: the partner must be where the person looks most of the time (true of
// interviews and dialogue shots, docs/calibration.md: focus ~72% of the time); a shot where the
// speaker mostly looks away gets a wrong partner direction.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "../core/math.hpp"
#include "../core/status.hpp"
#include "fixation.hpp"
#include "gmm.hpp"
#include "track.hpp"

namespace s3gaze::eval {

struct annotate_config {
  double min_confidence = 0.75;  ///< frames below are gaps (OpenFace: 0.75-0.9 usual)
  double max_bridge_s = 0.40;    ///< gaps up to this long are bridged (a blink is 0.1-0.3 s)
  idt_config idt{};
  gmm_config gmm{};
  double phi_step_deg = 0.05;    ///< line-search step of Eq. 2
  double phi_max_deg = 40.0;     ///< largest cone tried
  double phi_margin_deg = 1.5;   ///< transition margin of the line search (0: the paper's count)
};

struct annotate_result {
  label_track labels;         ///< one label per input frame (same times)
  double partner_yaw = 0.0;   ///< radians
  double partner_pitch = 0.0; ///< radians
  double phi = 0.0;           ///< cone half-angle, radians
  double epsilon = 0.0;       ///< lower bound of the line search, radians
  std::size_t fixations = 0;
  std::size_t components = 0;  ///< components of the chosen mixture
  std::size_t transitions = 0; ///< N(phi) at the chosen phi
  std::size_t bridged_gaps = 0;
  std::size_t unknown_frames = 0;
};

namespace detail {

/// Number of label changes between consecutive fixations for cone `phi` (angles precomputed):
/// pairs with one angle <= phi - margin and the other > phi + margin.
inline std::size_t count_transitions(const std::vector<double>& angle, double phi,
                                     double margin = 0.0) noexcept {
  std::size_t n = 0;
  for (std::size_t i = 1; i < angle.size(); ++i) {
    const double lo = angle[i] < angle[i - 1] ? angle[i] : angle[i - 1];
    const double hi = angle[i] < angle[i - 1] ? angle[i - 1] : angle[i];
    if (lo <= phi - margin && hi > phi + margin) ++n;
  }
  return n;
}

}  // namespace detail

/// Runs the whole labelling. Returns invalid_argument when the stream is empty, times are
/// not non-decreasing, or fewer than 2 fixations were found (nothing to cluster).
inline status annotate(const track& in, const annotate_config& cfg, annotate_result& out) {
  out = annotate_result{};
  const std::size_t n = in.frames.size();
  if (n == 0) return status::invalid_argument;
  std::vector<double> t(n), yaw(n), pitch(n);
  std::vector<bool> valid(n);
  for (std::size_t i = 0; i < n; ++i) {
    const track_frame& f = in.frames[i];
    if (i > 0 && f.time_s < in.frames[i - 1].time_s) return status::invalid_argument;
    t[i] = f.time_s;
    yaw[i] = f.gaze_yaw;
    pitch[i] = f.gaze_pitch;
    valid[i] = f.tracked && f.confidence >= cfg.min_confidence && std::isfinite(f.gaze_yaw) &&
               std::isfinite(f.gaze_pitch);
  }
  // 1. Bridge short gaps by linear interpolation between the good frames around them.
  for (std::size_t i = 0; i < n;) {
    if (valid[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && !valid[j]) ++j;  // gap [i, j)
    if (i > 0 && j < n && t[j] - t[i - 1] <= cfg.max_bridge_s + 1e-9) {
      const double t0 = t[i - 1], t1 = t[j];
      for (std::size_t k = i; k < j; ++k) {
        const double a = t1 > t0 ? (t[k] - t0) / (t1 - t0) : 0.5;
        yaw[k] = yaw[i - 1] + a * (yaw[j] - yaw[i - 1]);
        pitch[k] = pitch[i - 1] + a * (pitch[j] - pitch[i - 1]);
        valid[k] = true;
      }
      ++out.bridged_gaps;
    }
    i = j;
  }
  // 2. Fixations.
  const std::vector<fixation> fx = detect_fixations_idt(t, yaw, pitch, valid, cfg.idt);
  out.fixations = fx.size();
  if (fx.size() < 2) return status::invalid_argument;
  // 3. Mixture over fixation directions (degrees: better conditioned), weighted by duration.
  std::vector<double> fxd(fx.size()), fyd(fx.size()), fw(fx.size());
  for (std::size_t k = 0; k < fx.size(); ++k) {
    fxd[k] = rad2deg(fx[k].yaw);
    fyd[k] = rad2deg(fx[k].pitch);
    // a one-frame-period floor so instantaneous fixations still count a little
    fw[k] = fx[k].duration_s() + 1e-3;
  }
  const gmm_fit g = fit_gmm(fxd, fyd, fw, cfg.gmm);
  if (g.components.empty()) return status::internal;
  const std::size_t pc = g.largest();
  out.components = g.components.size();
  out.partner_yaw = deg2rad(g.components[pc].mean[0]);
  out.partner_pitch = deg2rad(g.components[pc].mean[1]);
  // Angles of all fixations to the partner; eps = median angle of the partner cluster.
  std::vector<double> ang(fx.size()), members;
  for (std::size_t k = 0; k < fx.size(); ++k) {
    ang[k] = gaze_angle_between(fx[k].yaw, fx[k].pitch, out.partner_yaw, out.partner_pitch);
    if (gmm_assign(g, fxd[k], fyd[k]) == pc) members.push_back(ang[k]);
  }
  if (members.empty()) members = ang;
  std::sort(members.begin(), members.end());
  out.epsilon = members[(members.size() - 1) / 2];
  // 4. Line search of Eq. 2 over phi in [eps, phi_max], middle of the widest maximal plateau.
  const double step = deg2rad(cfg.phi_step_deg > 1e-6 ? cfg.phi_step_deg : 0.05);
  const double phi_max = std::max(deg2rad(cfg.phi_max_deg), out.epsilon);
  const double margin = deg2rad(cfg.phi_margin_deg > 0.0 ? cfg.phi_margin_deg : 0.0);
  std::vector<std::size_t> counts;
  for (double phi = out.epsilon; phi <= phi_max + 1e-12; phi += step)
    counts.push_back(detail::count_transitions(ang, phi, margin));
  std::size_t best = 0;
  for (std::size_t c : counts) best = std::max(best, c);
  std::size_t run_start = 0, best_start = 0, best_len = 0;
  for (std::size_t k = 0; k <= counts.size(); ++k) {
    if (k < counts.size() && counts[k] == best) {
      if (k == 0 || counts[k - 1] != best) run_start = k;
      continue;
    }
    if (k > 0 && counts[k - 1] == best && k - run_start > best_len) {
      best_len = k - run_start;
      best_start = run_start;
    }
  }
  const double mid = static_cast<double>(best_start) + 0.5 * static_cast<double>(best_len - 1);
  out.phi = out.epsilon + mid * step;
  out.transitions = detail::count_transitions(ang, out.phi, margin);
  // 5. Per-frame labels (Eq. 1).
  std::vector<double> sy = yaw, sp = pitch;
  for (const fixation& f : fx)
    for (std::size_t k = f.first; k <= f.last; ++k) {
      sy[k] = f.yaw;
      sp[k] = f.pitch;
    }
  out.labels.time_s = t;
  out.labels.state.assign(n, k_unknown);
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid[i]) {
      ++out.unknown_frames;
      continue;
    }
    const double a = gaze_angle_between(sy[i], sp[i], out.partner_yaw, out.partner_pitch);
    out.labels.state[i] = a <= out.phi ? k_focus : k_averted;
  }
  return status::ok;
}

/// Resamples labels to a regular grid of `fps` frames per second over the labels' time span
/// (nearest label in time). fps <= 0 returns the input.
inline label_track resample_labels(const label_track& in, double fps) {
  if (!(fps > 0.0) || in.size() == 0) return in;
  label_track out;
  const double t0 = in.time_s.front(), t1 = in.time_s.back();
  std::size_t j = 0;
  for (std::size_t k = 0;; ++k) {
    const double t = t0 + static_cast<double>(k) / fps;
    if (t > t1 + 1e-9) break;
    while (j + 1 < in.size() && std::fabs(in.time_s[j + 1] - t) <= std::fabs(in.time_s[j] - t))
      ++j;
    out.time_s.push_back(t);
    out.state.push_back(in.state[j]);
  }
  return out;
}

}  // namespace s3gaze::eval
