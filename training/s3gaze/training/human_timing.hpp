// SPDX-License-Identifier: MIT
// training/human_timing.hpp (training kit, not installed): the human-timing statistics of an
// animation the pipeline wrote (docs/models.md, "Human timing"): how often and how long the
// agents look away, where the eyes rest in the head, how large and fast the eye saccades are,
// whether the head leads the voice, how the listener's head moves against the speaker's, and
// whether listeners nod at the partner's long pauses. `s3gaze-train stats` prints them beside
// the calibration values of models/data/human_timing_targets.json, which also holds every
// threshold of the definitions below (timing_definitions); nothing here has a default.
//
// Definitions (per agent; "pooled" concatenates the agents' bouts, frames, saccades and clips):
// - state: the output's `state` (0 focus, 1 aversion). Aversions per minute: the number of
//   focus -> aversion changes over the track's duration. Bouts: runs of one state; the first
//   and last run of a track are cut by its ends and left out. Deciles by nearest rank.
// - eye-in-head eccentricity, per eye: the angle between the eye's gaze direction
//   (Ry(yaw) Rx(pitch) +Z, docs/output-formats.md) and the head's forward (+Z), i.e.
//   acos(cos yaw cos pitch). Shares of frames above each threshold (both eyes' frames pooled);
//   "at the motor limit": an eye angle within `at_limit_within_deg` of the motor range
//   (motion::controller_params::eye_limits) on either axis; longest such run per eye.
// - saccade, per eye: a run of frames whose eye-in-head angular speed (the angle between
//   consecutive gaze directions x fps) exceeds `saccade_speed_deg_s`, from the frame before the
//   run to its last frame; amplitude = the angle between the directions there, peak = the
//   run's largest speed.
// - head and voice: motion::talking_head_stats (§5's statistics, measured as §5 did) of the
//   output's head rotation against the agent's speech energy (audio::feature_extractor's
//   energy_db, at the frame's time) over the agent's own turns of at least
//   `talking_turn_min_s` (gaze::segment_turns of the output's `speech` runs); r and lag at
//   the best lag, lag > 0 = head leads.
// - listener against speaker: the same statistics (spread: sd of pitch, yaw and roll; speed:
//   pitch+yaw angular speed, mean, p50 and p90) over the partner's turns of at least
//   `talking_turn_min_s` (the agent listening) against the agent's own turns (the agent
//   speaking), each the median over turns.
// - long pause of the partner: a silence of the partner of at least `long_pause_min_s` after
//   a partner speech run of at least `long_pause_after_speech_s`, the agent not speaking when
//   it starts. Nod: a down-and-back movement of the head's pitch (pitch + is downward) that
//   starts inside [pause start + nod_window_s[0], pause start + nod_window_s[1]]: from a frame
//   i there, the pitch goes down by at least `nod_min_deg` to a frame j and comes back up by
//   at least `nod_return_share` of that descent at a frame k, with k - i <= `nod_max_s` (a
//   slow drift or a gaze shift that stays down is not a nod).
// - lids, per eye: the output's upper-lid closure `lid` (0 the level-gaze lid, 1 closed,
//   negative raised) against the same eye's pitch (+ downward) over the frames without a blink
//   (`blink` 0: the lid's gaze coupling, not the blinks), both eyes' frames pooled: the Pearson
//   r, and the mean closure over the frames whose pitch is within `lid_level_deg` of level,
//   more than `lid_down_deg` downward and more than `lid_down_deg` upward.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include <s3gaze/ik/limits.hpp>
#include <s3gaze/motion/gaze_controller.hpp>
#include <s3gaze/pipeline/animation.hpp>

#include "gaze_teacher.hpp"
#include "head_teacher.hpp"

namespace s3gaze::training {

/// The thresholds of the definitions (models/data/human_timing_targets.json, "definitions").
struct timing_definitions {
  double saccade_speed_deg_s = 0;
  double eccentricity_deg[2] = {0, 0};
  double at_limit_within_deg = 0;
  double talking_turn_min_s = 0;
  double long_pause_min_s = 0, long_pause_after_speech_s = 0;
  double nod_min_deg = 0, nod_window_s[2] = {0, 0};
  double nod_return_share = 0, nod_max_s = 0;
  double lid_level_deg = 0, lid_down_deg = 0;
  bool valid() const noexcept {
    return saccade_speed_deg_s > 0 && eccentricity_deg[0] > 0 && eccentricity_deg[1] > 0 &&
           at_limit_within_deg >= 0 && talking_turn_min_s > 0 && long_pause_min_s > 0 &&
           long_pause_after_speech_s >= 0 && nod_min_deg > 0 && nod_window_s[1] > nod_window_s[0] &&
           nod_return_share > 0 && nod_return_share <= 1 && nod_max_s > 0 &&
           lid_level_deg > 0 && lid_down_deg >= lid_level_deg;
  }
};

/// timing_definitions_from_json's answer when every key is there but valid() fails.
inline constexpr const char* k_definitions_out_of_range = "a threshold out of range";

/// Reads the definitions from the "definitions" object of models/data/human_timing_targets.json
/// (any nlohmann::json-like type: find, end, is_number, is_array, size, get<double>). Returns
/// nullptr and fills `d` when every key is there and valid() holds; else the name of the first
/// missing or non-numeric key, or k_definitions_out_of_range. Throws nothing.
template <class Json>
const char* timing_definitions_from_json(const Json& x, timing_definitions& d) {
  const auto num = [&x](const char* key, double* v, std::size_t n) {
    const auto it = x.find(key);
    if (it == x.end()) return false;
    if (n == 1) {
      if (!it->is_number()) return false;
      v[0] = it->template get<double>();
      return true;
    }
    if (!it->is_array() || it->size() != n) return false;
    for (std::size_t i = 0; i < n; ++i) {
      if (!(*it)[i].is_number()) return false;
      v[i] = (*it)[i].template get<double>();
    }
    return true;
  };
  struct field {
    const char* key;
    double* v;
    std::size_t n;
  };
  const field fields[] = {{"saccade_speed_deg_s", &d.saccade_speed_deg_s, 1},
                          {"eccentricity_deg", d.eccentricity_deg, 2},
                          {"at_limit_within_deg", &d.at_limit_within_deg, 1},
                          {"talking_turn_min_s", &d.talking_turn_min_s, 1},
                          {"long_pause_min_s", &d.long_pause_min_s, 1},
                          {"long_pause_after_speech_s", &d.long_pause_after_speech_s, 1},
                          {"nod_min_deg", &d.nod_min_deg, 1},
                          {"nod_window_s", d.nod_window_s, 2},
                          {"nod_return_share", &d.nod_return_share, 1},
                          {"nod_max_s", &d.nod_max_s, 1},
                          {"lid_level_deg", &d.lid_level_deg, 1},
                          {"lid_down_deg", &d.lid_down_deg, 1}};
  for (const field& f : fields)
    if (!num(f.key, f.v, f.n)) return f.key;
  return d.valid() ? nullptr : k_definitions_out_of_range;
}

/// The raw material of one agent (or of several, pooled by append()).
struct timing_raw {
  double seconds = 0;
  std::size_t aversions = 0;
  std::vector<double> focus_bouts, aversion_bouts;  ///< seconds
  std::size_t eye_frames = 0;                       ///< frames x eyes
  std::size_t eye_above[2] = {0, 0};                ///< per eccentricity threshold
  double longest_at_limit_s = 0;                    ///< over eyes
  std::vector<double> saccade_amp_deg, saccade_peak_deg_s;
  bool has_energy = false;
  std::vector<motion::head_stats> talking, listening;  ///< per clip
  std::size_t long_pauses = 0, nods = 0;
  /// Lids (eye frames): sums for the lid-pitch correlation (pitch in degrees), and the lid's sum
  /// and count over level, down and up frames.
  double lid_n = 0, lid_sx = 0, lid_sy = 0, lid_sxx = 0, lid_syy = 0, lid_sxy = 0;
  double lid_sum[3] = {0, 0, 0}, lid_count[3] = {0, 0, 0};  ///< level, down, up

  void append(const timing_raw& o) {
    seconds += o.seconds;
    aversions += o.aversions;
    focus_bouts.insert(focus_bouts.end(), o.focus_bouts.begin(), o.focus_bouts.end());
    aversion_bouts.insert(aversion_bouts.end(), o.aversion_bouts.begin(), o.aversion_bouts.end());
    eye_frames += o.eye_frames;
    for (int i = 0; i < 2; ++i) eye_above[i] += o.eye_above[i];
    longest_at_limit_s = std::max(longest_at_limit_s, o.longest_at_limit_s);
    saccade_amp_deg.insert(saccade_amp_deg.end(), o.saccade_amp_deg.begin(), o.saccade_amp_deg.end());
    saccade_peak_deg_s.insert(saccade_peak_deg_s.end(), o.saccade_peak_deg_s.begin(), o.saccade_peak_deg_s.end());
    has_energy = has_energy || o.has_energy;
    talking.insert(talking.end(), o.talking.begin(), o.talking.end());
    listening.insert(listening.end(), o.listening.begin(), o.listening.end());
    long_pauses += o.long_pauses;
    nods += o.nods;
    lid_n += o.lid_n;
    lid_sx += o.lid_sx;
    lid_sy += o.lid_sy;
    lid_sxx += o.lid_sxx;
    lid_syy += o.lid_syy;
    lid_sxy += o.lid_sxy;
    for (int i = 0; i < 3; ++i) {
      lid_sum[i] += o.lid_sum[i];
      lid_count[i] += o.lid_count[i];
    }
  }
};

/// A distribution: count, mean, deciles 1..9 (nearest rank), p99 and max.
struct distribution {
  std::size_t n = 0;
  double mean = 0, decile[9] = {}, p99 = 0, max = 0;
};

/// The figures.
struct timing_figures {
  double minutes = 0, aversions_per_min = 0;
  distribution focus, aversion;                 ///< bout lengths, s
  double share_above[2] = {0, 0};               ///< eye frames above eccentricity_deg[i]
  double longest_at_limit_s = 0;
  distribution saccade_amp, saccade_peak;       ///< deg, deg/s
  bool has_energy = false;
  std::size_t n_talking = 0, n_listening = 0;   ///< clips
  motion::head_stats talking, listening;        ///< medians over clips
  std::size_t long_pauses = 0, nods = 0;
  double nod_share = 0;                         ///< nods / long pauses (0 without pauses)
  double lid_pitch_r = 0;                       ///< Pearson r of lid closure and eye pitch
  double lid_mean[3] = {0, 0, 0};               ///< mean lid closure: level, down, up frames
  std::size_t lid_frames[3] = {0, 0, 0};        ///< eye frames in each
};

namespace detail {
/// Whether pitch (degrees, + down; frames i0..) has a nod starting at a frame in [i0, i1]: down
/// by >= min_deg and back up by >= share of the descent within max_frames of its start.
inline bool has_nod(const std::vector<double>& pitch, long i0, long i1, long max_frames, double min_deg,
                    double share) {
  const long n = static_cast<long>(pitch.size());
  for (long i = std::max(0L, i0); i <= i1 && i < n; ++i) {
    double peak = pitch[static_cast<std::size_t>(i)];
    for (long k = i + 1; k <= i + max_frames && k < n; ++k) {
      const double p = pitch[static_cast<std::size_t>(k)];
      const double down = peak - pitch[static_cast<std::size_t>(i)];
      if (down >= min_deg && peak - p >= share * down) return true;
      peak = std::max(peak, p);
    }
  }
  return false;
}
inline double nearest_rank(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  std::size_t r = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size()) - 1e-9));
  r = std::max<std::size_t>(r, 1);
  return sorted[std::min(r, sorted.size()) - 1];
}
inline distribution describe(std::vector<double> v) {
  distribution d;
  d.n = v.size();
  if (v.empty()) return d;
  std::sort(v.begin(), v.end());
  double s = 0;
  for (double x : v) s += x;
  d.mean = s / static_cast<double>(v.size());
  for (int q = 1; q <= 9; ++q) d.decile[q - 1] = nearest_rank(v, q / 10.0);
  d.p99 = nearest_rank(v, 0.99);
  d.max = v.back();
  return d;
}
/// Gaze direction of an eye (pitch, yaw radians, local to the head): Ry(yaw) Rx(pitch) +Z.
inline void eye_dir(const float* e, double out[3]) {
  const double p = e[0], y = e[1];
  out[0] = std::sin(y) * std::cos(p);
  out[1] = -std::sin(p);
  out[2] = std::cos(y) * std::cos(p);
}
inline double angle_deg(const double a[3], const double b[3]) {
  const double c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  // atan2 of |a x b| and a.b: accurate for small angles too.
  const double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
  return rad2deg(std::atan2(std::sqrt(x * x + y * y + z * z), c));
}
/// Runs of speech > 0.5 as intervals in seconds.
inline std::vector<gaze::speech_interval> speech_runs(const std::vector<pipeline::agent_frame>& f, double fps) {
  std::vector<gaze::speech_interval> v;
  std::size_t k = 0;
  while (k < f.size()) {
    if (!(f[k].speech > 0.5f)) {
      ++k;
      continue;
    }
    const std::size_t b = k;
    while (k < f.size() && f[k].speech > 0.5f) ++k;
    v.push_back({b / fps, k / fps});
  }
  return v;
}
inline std::vector<gaze::speech_interval> turns_of(const std::vector<gaze::speech_interval>& own,
                                                   const std::vector<gaze::speech_interval>& par) {
  std::vector<gaze::speech_interval> t(own.size() + 1);
  t.resize(gaze::segment_turns(own, par, t));
  return t;
}
}  // namespace detail

/// The raw statistics of agent `self` against its partner `partner` (same length, `fps`).
/// `energy_db` is the agent's speech energy at each frame (empty: no head-voice figures).
/// invalid_argument on bad definitions, lengths or fps.
inline status measure_agent(const std::vector<pipeline::agent_frame>& self,
                            const std::vector<pipeline::agent_frame>& partner, const std::vector<float>& energy_db,
                            double fps, const timing_definitions& def, timing_raw& out) {
  out = timing_raw{};
  if (!def.valid() || !(fps > 0.0) || partner.size() != self.size() || self.size() < 2 ||
      (!energy_db.empty() && energy_db.size() != self.size()))
    return status::invalid_argument;
  const std::size_t n = self.size();
  out.seconds = n / fps;
  // ---- state: aversions and bouts ---------------------------------------------------------
  {
    std::size_t b = 0;
    for (std::size_t k = 1; k <= n; ++k) {
      if (k < n && self[k].state == self[b].state) continue;
      if (k < n && self[b].state == 0) ++out.aversions;  // focus -> aversion at frame k
      if (b > 0 && k < n) (self[b].state == 0 ? out.focus_bouts : out.aversion_bouts).push_back((k - b) / fps);
      b = k;
    }
  }
  // ---- eyes: eccentricity, motor limit, saccades ------------------------------------------
  const ik::eye_limits lim = motion::controller_params{}.eye_limits;
  const double within = deg2rad(def.at_limit_within_deg);
  const double fwd[3] = {0, 0, 1};
  for (int eye = 0; eye < 2; ++eye) {
    std::size_t run = 0, longest = 0;
    double prev[3] = {0, 0, 1};
    bool in_sacc = false;
    double start[3] = {0, 0, 1}, peak = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const float* e = eye == 0 ? self[k].eye_left : self[k].eye_right;
      double d[3];
      detail::eye_dir(e, d);
      const double ecc = detail::angle_deg(d, fwd);
      ++out.eye_frames;
      for (int i = 0; i < 2; ++i)
        if (ecc > def.eccentricity_deg[i]) ++out.eye_above[i];
      const bool at = std::abs(e[1]) >= lim.yaw_max - within || e[0] >= lim.pitch_down - within ||
                      e[0] <= -lim.pitch_up + within;
      run = at ? run + 1 : 0;
      longest = std::max(longest, run);
      if (k > 0) {
        const double speed = detail::angle_deg(prev, d) * fps;
        if (speed > def.saccade_speed_deg_s) {
          if (!in_sacc) {
            in_sacc = true;
            std::copy(prev, prev + 3, start);
            peak = 0;
          }
          peak = std::max(peak, speed);
        } else if (in_sacc) {
          in_sacc = false;
          out.saccade_amp_deg.push_back(detail::angle_deg(start, prev));
          out.saccade_peak_deg_s.push_back(peak);
        }
      }
      std::copy(d, d + 3, prev);
      if (self[k].blink != 0.f) continue;
      const double pd = rad2deg(static_cast<double>(e[0])), lid = self[k].lid[eye];
      out.lid_n += 1;
      out.lid_sx += pd;
      out.lid_sy += lid;
      out.lid_sxx += pd * pd;
      out.lid_syy += lid * lid;
      out.lid_sxy += pd * lid;
      const int bin = std::abs(pd) <= def.lid_level_deg ? 0 : pd > def.lid_down_deg ? 1 : pd < -def.lid_down_deg ? 2 : -1;
      if (bin >= 0) {
        out.lid_sum[bin] += lid;
        out.lid_count[bin] += 1;
      }
    }
    if (in_sacc) {
      out.saccade_amp_deg.push_back(detail::angle_deg(start, prev));
      out.saccade_peak_deg_s.push_back(peak);
    }
    out.longest_at_limit_s = std::max(out.longest_at_limit_s, longest / fps);
  }
  // ---- head: talking and listening clips, nods ---------------------------------------------
  const auto own = detail::speech_runs(self, fps), par = detail::speech_runs(partner, fps);
  const auto own_turns = detail::turns_of(own, par), par_turns = detail::turns_of(par, own);
  std::vector<ik::head_anglesf> head(n);
  for (std::size_t k = 0; k < n; ++k) head[k] = {self[k].head[0], self[k].head[1], self[k].head[2]};
  const std::size_t min_frames = static_cast<std::size_t>(std::lround(def.talking_turn_min_s * fps));
  std::vector<float> scratch(3 * (static_cast<std::size_t>(n * 30.0 / fps) + 2));
  auto clips = [&](const std::vector<gaze::speech_interval>& turns, const std::vector<float>& e,
                   std::vector<motion::head_stats>& dst) {
    std::vector<motion::frame_interval> iv;
    for (const auto& t : turns)
      iv.push_back({static_cast<std::size_t>(std::lround(t.start_s * fps)), static_cast<std::size_t>(std::lround(t.end_s * fps))});
    dst.resize(iv.size());
    motion::head_stats med;
    dst.resize(motion::talking_head_stats(head, e, fps, iv, min_frames, scratch, dst, med));
  };
  out.has_energy = !energy_db.empty();
  clips(own_turns, energy_db, out.talking);
  clips(par_turns, {}, out.listening);
  std::vector<double> pitch_deg(n);
  for (std::size_t k = 0; k < n; ++k) pitch_deg[k] = rad2deg(static_cast<double>(self[k].head[0]));
  for (std::size_t i = 0; i < par.size(); ++i) {
    const double p0 = par[i].end_s, p1 = i + 1 < par.size() ? par[i + 1].start_s : n / fps;
    if (p1 - p0 < def.long_pause_min_s || par[i].end_s - par[i].start_s < def.long_pause_after_speech_s) continue;
    const std::size_t k0 = static_cast<std::size_t>(std::lround(p0 * fps));
    if (k0 >= n || self[k0].speech > 0.5f) continue;
    ++out.long_pauses;
    const long w0 = std::lround((p0 + def.nod_window_s[0]) * fps), w1 = std::lround((p0 + def.nod_window_s[1]) * fps);
    if (detail::has_nod(pitch_deg, w0, w1, std::lround(def.nod_max_s * fps), def.nod_min_deg, def.nod_return_share))
      ++out.nods;
  }
  return status::ok;
}

/// The figures of raw statistics (of one agent or pooled).
inline timing_figures summarize(const timing_raw& r) {
  timing_figures f;
  f.minutes = r.seconds / 60.0;
  f.aversions_per_min = r.seconds > 0 ? r.aversions / f.minutes : 0.0;
  f.focus = detail::describe(r.focus_bouts);
  f.aversion = detail::describe(r.aversion_bouts);
  for (int i = 0; i < 2; ++i) f.share_above[i] = r.eye_frames ? double(r.eye_above[i]) / double(r.eye_frames) : 0.0;
  f.longest_at_limit_s = r.longest_at_limit_s;
  f.saccade_amp = detail::describe(r.saccade_amp_deg);
  f.saccade_peak = detail::describe(r.saccade_peak_deg_s);
  f.has_energy = r.has_energy;
  std::vector<motion::head_stats> t = r.talking, l = r.listening;
  f.n_talking = t.size();
  f.n_listening = l.size();
  if (!t.empty()) motion::median_head_stats(t, f.talking);
  if (!l.empty()) motion::median_head_stats(l, f.listening);
  f.long_pauses = r.long_pauses;
  f.nods = r.nods;
  f.nod_share = r.long_pauses ? double(r.nods) / double(r.long_pauses) : 0.0;
  if (r.lid_n > 1) {
    const double vx = r.lid_sxx - r.lid_sx * r.lid_sx / r.lid_n, vy = r.lid_syy - r.lid_sy * r.lid_sy / r.lid_n;
    const double cxy = r.lid_sxy - r.lid_sx * r.lid_sy / r.lid_n;
    f.lid_pitch_r = vx > 1e-12 * r.lid_sxx && vy > 1e-12 * r.lid_syy ? cxy / std::sqrt(vx * vy) : 0.0;
  }
  for (int i = 0; i < 3; ++i) {
    f.lid_frames[i] = static_cast<std::size_t>(r.lid_count[i]);
    f.lid_mean[i] = r.lid_count[i] > 0 ? r.lid_sum[i] / r.lid_count[i] : 0.0;
  }
  return f;
}

}  // namespace s3gaze::training
