// SPDX-License-Identifier: MIT
// training/head_teacher.hpp (training kit, not installed): a statistical, prosody-driven
// head-motion teacher, and the realism statistics of head tracks (docs/calibration.md §5).
//
// What it is. Head rotation offsets (pitch, yaw, roll; radians; conventions.md signs) made
// of four layers, each a superposition of minimum-jerk sub-movements or smooth noise:
//   1. a slow drift per axis (motion::drift_process of motion/speech_cues.hpp: a critically
//      damped second-order filtered noise, time constant drift_tau_s) with a larger spread
//      while speaking than while listening;
//   2. speech-locked movements (the cue law of motion/speech_cues.hpp, which the runtime's
//      rhythm slot runs causally): at prominent energy peaks (syllable nuclei; prominence from
//      the local energy contrast and the pitch above the speaker's running median) a nod
//      (pitch down, then back) with small yaw/roll components, leading the energy peak by
//      lead_s (docs/calibration.md §5: the head leads the energy by about 0.18 s);
//      phrase-final movements (a slower tilt/turn) at the end of a speech run;
//   3. listener nods at the partner's phrase ends;
//   4. visual prosody, as accent steps: at each pitch accent of the agent's own speech (a
//      prominent voiced energy peak whose f0 is at least 1 semitone off the speaker's running
//      reference) the head moves, by one minimum-jerk step, to a pose set by that accent: up
//      and turned left for a high accent, down and right for a low one, tilted with intonation
//      and loudness; it holds the pose (relaxing slowly) until the next accent and returns to
//      neutral where the speech run ends. Head motion tracks f0 and amplitude in real talkers
//      (Yehia, Kuratate and Vatikiotis-Bateson 2002; Munhall et al. 2004), and moves in bursts
//      separated by holds (§5's speed p99 is 6x its median). The layer is a deterministic
//      function of the audio up to 0.15 s after the frame (inside the rhythm network's 0.16 s
//      lookahead), so a network can learn it; the signs of the yaw/roll parts of layer 2 are
//      random and cannot be learnt.
// Parameters are set so that the output over long synthetic dialogues lands inside §5
// (per-axis sd pitch 1.5 / yaw 2.8 / roll 2.5 deg within the clip ranges, pitch+yaw speed
// p50 6.8, p90 18.3, p99 41.6 deg/s, autocorrelation 1/e after ~0.6 s, speed-energy
// correlation positive with the head leading: layer 2's nods lead the energy peak by lead_s,
// layer 4's steps are centred near it); models/recipes/head_eval.cpp measures it and
// tests/models checks it. Layers 2-4 alone (the rhythm network's target) also land inside §5
// on the agents' own talking turns of the synthetic TTS corpus (docs/models.md).
//
// Offline (the teacher labels a corpus; it looks ahead in the prosody track by up to
// lead_s + 0.3 s). Deterministic for a seed; noexcept; no allocation (the caller gives the
// output span).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <s3gaze/core/math.hpp>
#include <s3gaze/core/rng.hpp>
#include <s3gaze/core/span.hpp>
#include <s3gaze/core/status.hpp>
#include <s3gaze/motion/f0_reference.hpp>
#include <s3gaze/motion/speech_cues.hpp>

namespace s3gaze::motion {

/// The teacher's parameters: the drift (layer 1) and the speech cues (layer 2) of
/// motion/speech_cues.hpp, plus the layers only the teacher has.
struct head_teacher_params : drift_params, speech_cue_params {
  // Listener nods at the partner's phrase ends.
  double p_listener_nod = 0.35, listener_nod_amp_deg = 2.0;
  // Visual prosody (layer 4): accent steps. At each pitch accent of the agent's own speech (a
  // voiced energy peak at least accent_min_prominence_db above the lowest energy of the 0.15 s
  // before it, the highest from then to accent_confirm_s after it, its f0 at least
  // accent_min_semitones away from the speaker's running reference, and accent_min_separation_s
  // after the last accent step) the head moves, by a minimum-jerk step of accent_step_s that
  // starts accent_lead_s before the peak, to a pose set by that accent: pitch -accent_pitch *
  // st (up for a high accent), yaw accent_yaw * st, roll accent_roll * st + accent_roll_db * dB
  // (st: semitones above the reference, clipped to +-accent_st_clip; dB: energy above the
  // running speech level, clipped to +-accent_db_clip). It holds that pose, relaxing towards
  // neutral with time constant accent_relax_s, and steps back to neutral over accent_return_s
  // where the speech run ends. Deterministic in the audio, and it uses audio up to
  // accent_lead_s + accent_confirm_s (0.15 s) after the frame, inside the rhythm network's
  // 0.16 s lookahead, so a network can learn it.
  double accent_min_prominence_db = 4.0;
  double accent_confirm_s = 0.05, accent_lead_s = 0.10;
  double accent_min_semitones = 1.0, accent_min_separation_s = 0.5;
  double accent_pitch_deg_per_st = 1.1, accent_yaw_deg_per_st = 2.0;
  double accent_roll_deg_per_st = 1.8, accent_roll_deg_per_db = 0.3;
  double accent_st_clip = 4.0, accent_db_clip = 12.0;
  double accent_level_rate = 0.005;   ///< EMA rate (per speech frame at 100 fps) of the level
  double accent_step_s = 0.28, accent_return_s = 0.5, accent_relax_s = 8.0;
};

namespace detail {
/// A pulse: rise over `up` s from t0, hold, fall back over `down` s. Cost O(pulse length).
inline void add_pulse(span<ik::head_anglesf> out, double fps, double t0, double rise, double hold,
                      double fall, double dp, double dy, double dr) noexcept {
  const long n = static_cast<long>(out.size());
  const double t_end = t0 + rise + hold + fall;
  long k = static_cast<long>(std::ceil(t0 * fps));
  if (k < 0) k = 0;
  for (; k < n; ++k) {
    const double t = k / fps;
    if (t >= t_end) break;
    const double s = pulse_shape(t, t0, rise, hold, fall);
    out[static_cast<std::size_t>(k)].pitch += static_cast<float>(dp * s);
    out[static_cast<std::size_t>(k)].yaw += static_cast<float>(dy * s);
    out[static_cast<std::size_t>(k)].roll += static_cast<float>(dr * s);
  }
}
}  // namespace detail

namespace detail {
/// Layer 1: the drift, one step per frame.
inline void teacher_drift(span<const prosody_frame> in, double fps, const head_teacher_params& p, rng& r,
                          span<ik::head_anglesf> out) noexcept {
  drift_process drift;
  drift.reset(p, fps);
  for (std::size_t k = 0; k < in.size(); ++k) out[k] = drift.step(in[k].speaking, r);
}

/// Layers 2 and 3: the speech-locked movements of own speech (energy-peak nods, phrase-final
/// movements) and the listener nods at the partner's phrase ends, added to `out`. One pass over
/// the track; the random draws come from `r` in frame order.
class teacher_speech_events {
 public:
  teacher_speech_events(span<const prosody_frame> in, double fps, const head_teacher_params& p, rng& r,
                        span<ik::head_anglesf> out) noexcept
      : m_in(in), m_fps(fps), m_p(p), m_r(r), m_out(out) {
    m_half = peak_window_frames(fps);
    m_sep = static_cast<long>(std::lround(p.peak_min_separation_s * fps));
    m_f0_ref.reset(fps);
  }

  void run() noexcept {
    for (std::size_t kk = 0; kk < m_in.size(); ++kk) {
      const long k = static_cast<long>(kk);
      const prosody_frame& f = m_in[kk];
      m_f0_ref.update(f.voiced, f.f0_hz);
      const bool prev_speaking = kk > 0 && m_in[kk - 1].speaking;
      phrase_final(k, f, prev_speaking);
      listener_nod(k, f);
      energy_peak_nod(k, f);
    }
  }

 private:
  // Speech runs: a phrase-final movement where one of at least min_phrase_s ends.
  void phrase_final(long k, const prosody_frame& f, bool prev_speaking) noexcept {
    if (f.speaking && !prev_speaking) m_run_start = k;
    if (f.speaking || !prev_speaking || m_run_start < 0) return;
    const double len = (k - m_run_start) / m_fps;
    const double u = m_r.uniform();
    const double dy = m_r.normal(0.0, 1.0), dr = m_r.normal(0.0, 1.0);
    if (len >= m_p.min_phrase_s && u < m_p.p_phrase_final) {
      const double a = deg2rad(m_p.phrase_final_amp_deg);
      add_pulse(m_out, m_fps, k / m_fps - k_phrase_final_lead_s, m_p.phrase_final_s * 0.5, k_phrase_final_hold_s,
                m_p.phrase_final_s, k_phrase_final_pitch_share * a, a * dy * k_phrase_final_yaw_roll_sd,
                a * dr * k_phrase_final_yaw_roll_sd);
    }
    m_run_start = -1;
  }
  // Listener nods at the partner's phrase ends.
  void listener_nod(long k, const prosody_frame& f) noexcept {
    if (f.partner_speaking && !m_partner_prev) m_partner_run_start = k;
    if (!f.partner_speaking && m_partner_prev && !f.speaking && m_partner_run_start >= 0) {
      const double len = (k - m_partner_run_start) / m_fps;
      const double u = m_r.uniform();
      const double amp = deg2rad(m_p.listener_nod_amp_deg) * m_r.lognormal(0.0, 0.4);
      if (len >= m_p.min_phrase_s && u < m_p.p_listener_nod)
        add_pulse(m_out, m_fps, k / m_fps + 0.1, m_p.nod_down_s, m_p.nod_hold_s, m_p.nod_up_s, amp,
                  0.2 * amp * m_r.normal(), 0.2 * amp * m_r.normal());
    }
    m_partner_prev = f.partner_speaking;
  }
  // Energy peaks in own speech: a nod whose down stroke's fastest point leads the peak by lead_s.
  void energy_peak_nod(long k, const prosody_frame& f) noexcept {
    if (!f.speaking || k - m_last_peak < m_sep) return;
    const long n = static_cast<long>(m_in.size());
    const auto energy = [this](long i) { return m_in[static_cast<std::size_t>(i)].energy_db; };
    const energy_peak pk = test_energy_peak(energy, k, std::max(0L, k - m_half), std::min(n - 1, k + m_half));
    if (!pk.is_peak) return;
    const double prom = static_cast<double>(f.energy_db - pk.lo);
    if (prom < m_p.peak_min_prominence_db) return;
    m_last_peak = k;
    const double strength = cue_strength(prom, f, m_f0_ref, m_p);
    const double u = m_r.uniform();
    const double amp = deg2rad(m_p.nod_amp_deg) * m_r.lognormal(0.0, m_p.nod_amp_sigma) * std::sqrt(strength);
    const double dy = m_r.normal(0.0, m_p.nod_yaw_roll_fraction);
    const double dr = m_r.normal(0.0, m_p.nod_yaw_roll_fraction);
    if (u < clamp(m_p.p_nod * strength, 0.0, k_max_nod_probability)) {
      const double t0 = k / m_fps - m_p.lead_s - 0.5 * m_p.nod_down_s;
      add_pulse(m_out, m_fps, t0, m_p.nod_down_s, m_p.nod_hold_s, m_p.nod_up_s, amp, amp * dy, amp * dr);
    }
  }

  span<const prosody_frame> m_in;
  double m_fps;
  const head_teacher_params& m_p;
  rng& m_r;
  span<ik::head_anglesf> m_out;
  long m_half = 1, m_sep = 0;
  f0_reference m_f0_ref;  // the speaker's running pitch reference (accents are above it)
  long m_last_peak = -1000000, m_run_start = -1, m_partner_run_start = -1;
  bool m_partner_prev = false;
};

/// Layer 4: visual prosody as accent steps (see head_teacher_params), added to `out`. Frame k
/// is read while output frame j = k - adv is written (adv = confirm + lead frames).
class teacher_accent_steps {
 public:
  teacher_accent_steps(span<const prosody_frame> in, double fps, const head_teacher_params& p,
                       span<ik::head_anglesf> out) noexcept
      : m_in(in), m_p(p), m_out(out) {
    m_confirm = std::max(1L, static_cast<long>(std::lround(p.accent_confirm_s * fps)));
    const long lead = std::max(0L, static_cast<long>(std::lround(p.accent_lead_s * fps)));
    m_back = peak_window_frames(fps);
    m_adv = m_confirm + lead;
    m_sep = static_cast<long>(std::lround(p.accent_min_separation_s * fps));
    m_step_frames = std::max(1.0, p.accent_step_s * fps);
    m_return_frames = std::max(1.0, p.accent_return_s * fps);
    m_relax = det_exp(-1.0 / (fps * p.accent_relax_s));
    m_level_rate = 1.0 - det_exp(-p.accent_level_rate * 100.0 / fps);
    m_dur = m_step_frames;
    m_ref.reset(fps);
  }

  void run() noexcept {
    const long nn = static_cast<long>(m_in.size());
    for (long k = 0; k < nn + m_adv; ++k) {
      const long j = k - m_adv;
      if (k < nn) track_reference(m_in[static_cast<std::size_t>(k)]);
      const long c = k - m_confirm;  // the accent candidate, confirmed by frames up to k
      if (c >= 0 && c < nn) decide(c, j, k);
      for (int a = 0; a < 3; ++a) {
        m_from[a] *= m_relax;
        m_to[a] *= m_relax;
      }
      if (j >= 0) {
        ik::head_anglesf& o = m_out[static_cast<std::size_t>(j)];
        o.pitch += static_cast<float>(deg2rad(pose(j, 0)));
        o.yaw += static_cast<float>(deg2rad(pose(j, 1)));
        o.roll += static_cast<float>(deg2rad(pose(j, 2)));
      }
    }
  }

 private:
  double pose(long j, int a) const noexcept {
    return m_from[a] + (m_to[a] - m_from[a]) * min_jerk((j - m_t0) / m_dur);
  }
  // The speaker's running f0 reference and speech level.
  void track_reference(const prosody_frame& f) noexcept {
    m_ref.update(f.voiced, f.f0_hz);
    if (f.speaking) {
      const double e = static_cast<double>(f.energy_db);
      m_level = m_have_level ? m_level + m_level_rate * (e - m_level) : e;
      m_have_level = true;
    }
  }
  // Candidate c (read up to frame k): a step to its accent's pose, or back to neutral where
  // the speech run ends.
  void decide(long c, long j, long k) noexcept {
    const long nn = static_cast<long>(m_in.size());
    const prosody_frame& f = m_in[static_cast<std::size_t>(c)];
    bool step = f.speaking && f.voiced && f.f0_hz > k_min_f0_hz && c - m_last >= m_sep;
    float lo = f.energy_db;
    if (step) {
      const auto energy = [this](long i) { return m_in[static_cast<std::size_t>(i)].energy_db; };
      const energy_peak pk = test_energy_peak(energy, c, std::max(0L, c - m_back), std::min(k, nn - 1));
      step = pk.is_peak;
      lo = pk.lo_before;
    }
    double st = 0.0;
    if (step) {
      st = clamp(m_ref.semitones(f.f0_hz), -m_p.accent_st_clip, m_p.accent_st_clip);
      step = static_cast<double>(f.energy_db - lo) >= m_p.accent_min_prominence_db &&
             std::fabs(st) >= m_p.accent_min_semitones;
    }
    if (step) {
      const double de = clamp(static_cast<double>(f.energy_db) - m_level, -m_p.accent_db_clip, m_p.accent_db_clip);
      const double target[3] = {-m_p.accent_pitch_deg_per_st * st, m_p.accent_yaw_deg_per_st * st,
                                m_p.accent_roll_deg_per_st * st + m_p.accent_roll_deg_per_db * de};
      move_to(j, target, m_step_frames);
      m_last = c;
    } else if (!f.speaking && c > 0 && m_in[static_cast<std::size_t>(c - 1)].speaking) {
      const double neutral[3] = {0.0, 0.0, 0.0};
      move_to(j, neutral, m_return_frames);
    }
  }
  void move_to(long j, const double (&target)[3], double frames) noexcept {
    for (int a = 0; a < 3; ++a) {
      m_from[a] = pose(j, a);
      m_to[a] = target[a];
    }
    m_t0 = static_cast<double>(j);
    m_dur = frames;
  }

  span<const prosody_frame> m_in;
  const head_teacher_params& m_p;
  span<ik::head_anglesf> m_out;
  long m_confirm = 1, m_back = 1, m_adv = 1, m_sep = 0;
  double m_step_frames = 1.0, m_return_frames = 1.0, m_relax = 1.0, m_level_rate = 0.0;
  f0_reference m_ref;
  double m_level = 0.0;
  bool m_have_level = false;
  double m_from[3] = {0, 0, 0}, m_to[3] = {0, 0, 0};  // degrees: the current step
  double m_t0 = -1e9, m_dur = 1.0;                    // its start (output frame) and length
  long m_last = -1000000;
};
}  // namespace detail

/// Runs the head teacher over a whole prosody track sampled at `fps`; writes one offset per
/// frame into out (out.size() == in.size()).
inline status run_head_teacher(span<const prosody_frame> in, double fps, std::uint64_t seed,
                               span<ik::head_anglesf> out, const head_teacher_params& p = {}) noexcept {
  if (!(fps > 0.0) || out.size() != in.size()) return status::invalid_argument;
  rng r_drift(seed), r_event = rng(seed).fork(1);
  detail::teacher_drift(in, fps, p, r_drift, out);                       // layer 1
  detail::teacher_speech_events(in, fps, p, r_event, out).run();         // layers 2 and 3
  detail::teacher_accent_steps(in, fps, p, out).run();                   // layer 4
  return status::ok;
}

/// §5 statistics of a head track, computed like the calibration: resampled to 30 fps by
/// nearest frame, 5-frame moving average, then statistics.
struct head_stats {
  double sd_deg[3] = {0, 0, 0};      ///< pitch, yaw, roll
  double speed_p50 = 0, speed_p90 = 0, speed_p99 = 0;  ///< pitch+yaw angular speed, deg/s
  double speed_mean = 0;             ///< its mean, deg/s
  double autocorr_1e_s = 0;          ///< mean over pitch and yaw of the first lag below 1/e
  double best_r = 0, best_lag_s = 0; ///< speed vs energy (dB): max r over lags; lag > 0 = head leads
};

/// Computes head_stats. `energy_db` (same length as `track`, may be empty) is the speech
/// energy used for the coupling. `scratch` needs 3 * (track.size() * 30 / fps + 2) floats.
inline status compute_head_stats(span<const ik::head_anglesf> track, span<const float> energy_db,
                                 double fps, span<float> scratch, head_stats& out) noexcept {
  out = head_stats{};
  if (!(fps > 0.0) || track.size() < 4) return status::invalid_argument;
  const std::size_t m = static_cast<std::size_t>(track.size() * 30.0 / fps);
  if (m < 40 || scratch.size() < 3 * (m + 2)) return status::invalid_argument;
  float* ang = scratch.data();         // m x 2 (pitch, yaw) smoothed, then m roll
  float* spd = scratch.data() + 2 * m;  // m speeds
  float* tmp = scratch.data() + 3 * m;  // unused tail
  (void)tmp;
  auto sample = [&](std::size_t i, int axis) -> double {
    std::size_t k = static_cast<std::size_t>(i * fps / 30.0);
    if (k >= track.size()) k = track.size() - 1;
    const ik::head_anglesf& h = track[k];
    return rad2deg(static_cast<double>(axis == 0 ? h.pitch : axis == 1 ? h.yaw : h.roll));
  };
  auto smooth = [&](std::size_t i, int axis) -> double {
    double s = 0;
    int c = 0;
    for (long j = static_cast<long>(i) - 2; j <= static_cast<long>(i) + 2; ++j) {
      if (j < 0 || j >= static_cast<long>(m)) continue;
      s += sample(static_cast<std::size_t>(j), axis);
      ++c;
    }
    return s / c;
  };
  double mean[3] = {0, 0, 0}, var[3] = {0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    for (std::size_t i = 0; i < m; ++i) mean[a] += smooth(i, a);
    mean[a] /= m;
    for (std::size_t i = 0; i < m; ++i) {
      const double d = smooth(i, a) - mean[a];
      var[a] += d * d;
    }
    var[a] /= m;
    out.sd_deg[a] = std::sqrt(var[a]);
  }
  // Autocorrelation time of pitch and yaw.
  for (int a = 0; a < 2; ++a) {
    for (std::size_t i = 0; i < m; ++i) ang[i + a * m] = static_cast<float>(smooth(i, a) - mean[a]);
  }
  double t1e = 0;
  for (int a = 0; a < 2; ++a) {
    const float* x = ang + a * m;
    std::size_t lag = 1;
    for (; lag < m / 2 && lag < 300; ++lag) {
      double c = 0;
      for (std::size_t i = 0; i + lag < m; ++i) c += static_cast<double>(x[i]) * x[i + lag];
      c /= (m - lag);
      if (var[a] > 0 && c / var[a] < 0.36787944117144233) break;
    }
    t1e += lag / 30.0;
  }
  out.autocorr_1e_s = t1e / 2.0;
  // Speed of pitch+yaw (central differences).
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t i0 = i == 0 ? 0 : i - 1, i1 = i + 1 < m ? i + 1 : m - 1;
    const double dt = (i1 - i0) / 30.0;
    const double vp = (ang[i1] - ang[i0]) / dt, vy = (ang[m + i1] - ang[m + i0]) / dt;
    spd[i] = static_cast<float>(std::sqrt(vp * vp + vy * vy));
  }
  // Coupling with energy (before the speeds are sorted).
  if (energy_db.size() == track.size()) {
    double best = -2.0, best_lag = 0.0;
    for (int lag = -15; lag <= 15; ++lag) {  // +-0.5 s at 30 fps; lag > 0: speed at i, energy at i+lag
      double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
      double cnt = 0;
      for (std::size_t i = 0; i < m; ++i) {
        const long j = static_cast<long>(i) + lag;
        if (j < 0 || j >= static_cast<long>(m)) continue;
        std::size_t k = static_cast<std::size_t>(j * fps / 30.0);
        if (k >= energy_db.size()) k = energy_db.size() - 1;
        const double x = spd[i], y = energy_db[k];
        sx += x; sy += y; sxx += x * x; syy += y * y; sxy += x * y; cnt += 1;
      }
      const double cov = sxy / cnt - sx / cnt * sy / cnt;
      const double vx = sxx / cnt - sx / cnt * sx / cnt, vy = syy / cnt - sy / cnt * sy / cnt;
      const double rr = (vx > 0 && vy > 0) ? cov / std::sqrt(vx * vy) : 0.0;
      if (rr > best) {
        best = rr;
        best_lag = lag / 30.0;
      }
    }
    out.best_r = best;
    out.best_lag_s = best_lag;
  }
  double speed_sum = 0;
  for (std::size_t i = 0; i < m; ++i) speed_sum += spd[i];
  out.speed_mean = speed_sum / static_cast<double>(m);
  std::sort(spd, spd + m);
  out.speed_p50 = spd[m / 2];
  out.speed_p90 = spd[m * 9 / 10];
  out.speed_p99 = spd[m * 99 / 100];
  return status::ok;
}

/// The field-wise median (upper median for an even count) of per-clip statistics, as §5
/// reports its per-clip statistics. Reorders `clips`. invalid_argument if it is empty.
inline status median_head_stats(span<head_stats> clips, head_stats& out) noexcept {
  out = head_stats{};
  if (clips.empty()) return status::invalid_argument;
  const std::size_t mid = clips.size() / 2;
  auto med = [&](auto field) {
    std::nth_element(clips.begin(), clips.begin() + static_cast<std::ptrdiff_t>(mid), clips.end(),
                     [&](const head_stats& x, const head_stats& y) { return field(x) < field(y); });
    return field(clips[mid]);
  };
  for (int a = 0; a < 3; ++a) out.sd_deg[a] = med([a](const head_stats& c) { return c.sd_deg[a]; });
  out.speed_p50 = med([](const head_stats& c) { return c.speed_p50; });
  out.speed_p90 = med([](const head_stats& c) { return c.speed_p90; });
  out.speed_p99 = med([](const head_stats& c) { return c.speed_p99; });
  out.speed_mean = med([](const head_stats& c) { return c.speed_mean; });
  out.autocorr_1e_s = med([](const head_stats& c) { return c.autocorr_1e_s; });
  out.best_r = med([](const head_stats& c) { return c.best_r; });
  out.best_lag_s = med([](const head_stats& c) { return c.best_lag_s; });
  return status::ok;
}

/// A clip of a track: frames [begin, end).
struct frame_interval {
  std::size_t begin = 0, end = 0;
};

/// §5 statistics on talking clips, measured as §5 was (its clips are people talking): each
/// interval of at least min_frames frames (for example an agent's own turns of >= 5 s) is a
/// clip; `per_clip` receives compute_head_stats of each (at most per_clip.size()), and `median`
/// their field-wise median. `scratch` as compute_head_stats for the longest clip. Returns the
/// number of clips; 0 (median all zero) if none qualifies.
inline std::size_t talking_head_stats(span<const ik::head_anglesf> track, span<const float> energy_db, double fps,
                                      span<const frame_interval> clips, std::size_t min_frames,
                                      span<float> scratch, span<head_stats> per_clip, head_stats& median) noexcept {
  std::size_t n = 0;
  for (const frame_interval& c : clips) {
    const std::size_t end = std::min(c.end, track.size());
    if (c.begin >= end || end - c.begin < min_frames || n == per_clip.size()) continue;
    const span<const float> e = energy_db.size() == track.size() ? energy_db.subspan(c.begin, end - c.begin)
                                                                  : span<const float>();
    if (compute_head_stats(track.subspan(c.begin, end - c.begin), e, fps, scratch, per_clip[n]) == status::ok) ++n;
  }
  if (n == 0 || median_head_stats(per_clip.first(n), median) != status::ok) median = head_stats{};
  return n;
}

/// docs/calibration.md §5 as ranges: the per-axis spread inside the clip ranges (pitch 1.1-2.9, yaw
/// 1.3-8.3, roll 1.5-7.2 deg); the pitch+yaw speed percentiles within a factor 1.5 of 6.8 /
/// 18.3 / 41.6 deg/s (speakers differ by about 3x); the autocorrelation below 1/e after
/// t1e_lo..t1e_hi s (§5: about 0.6 s); the speed-energy r above r_lo (§5: 0.27, positive).
/// The tests (tests/support/head_checks.hpp) and the slot calibration use these.
struct section5_result {
  static constexpr int k_checks = 8;
  static constexpr const char* k_names[k_checks] = {"sd pitch", "sd yaw", "sd roll", "speed p50",
                                                    "speed p90", "speed p99", "1/e time", "speed-energy r"};
  bool pass[k_checks] = {};
  bool all() const noexcept {
    for (bool b : pass)
      if (!b) return false;
    return true;
  }
};
inline section5_result check_section5(const head_stats& h, double t1e_lo, double t1e_hi, double r_lo) noexcept {
  auto in = [](double v, double lo, double hi) { return v > lo && v < hi; };
  section5_result r;
  r.pass[0] = in(h.sd_deg[0], 1.1, 2.9);
  r.pass[1] = in(h.sd_deg[1], 1.3, 8.3);
  r.pass[2] = in(h.sd_deg[2], 1.5, 7.2);
  r.pass[3] = in(h.speed_p50, 6.8 / 1.5, 6.8 * 1.5);
  r.pass[4] = in(h.speed_p90, 18.3 / 1.5, 18.3 * 1.5);
  r.pass[5] = in(h.speed_p99, 41.6 / 1.5, 41.6 * 1.5);
  r.pass[6] = in(h.autocorr_1e_s, t1e_lo, t1e_hi);
  r.pass[7] = h.best_r > r_lo;
  return r;
}

/// A synthetic prosody track for tests and fitting: inside the given own speech intervals,
/// syllables at ~4.5 Hz (jittered) with random stress; energy in dB, f0 with accents.
/// `own`/`partner` are [start, end) pairs in seconds, sorted; `out` gets one frame per 1/fps.
template <class Interval>
inline void make_synthetic_prosody(span<const Interval> own, span<const Interval> partner, double fps,
                                   std::uint64_t seed, span<prosody_frame> out) noexcept {
  rng r(seed);
  const double base_f0 = r.uniform(95.0, 230.0);
  std::size_t io = 0, ip = 0;
  double next_syll = 0.0, syll_t = -1.0, syll_amp = 0.0, syll_dur = 0.2, accent = 0.0;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double t = k / fps;
    while (io < own.size() && own[io].end_s <= t) ++io;
    while (ip < partner.size() && partner[ip].end_s <= t) ++ip;
    prosody_frame f;
    f.speaking = io < own.size() && own[io].start_s <= t;
    f.partner_speaking = ip < partner.size() && partner[ip].start_s <= t;
    f.energy_db = static_cast<float>(-60.0 + r.normal(0.0, 1.0));
    if (f.speaking) {
      if (t >= next_syll) {
        syll_t = t;
        syll_dur = r.uniform(0.12, 0.28);
        const bool stressed = r.bernoulli(0.3);
        syll_amp = stressed ? r.uniform(14.0, 22.0) : r.uniform(6.0, 13.0);
        accent = stressed && r.bernoulli(0.6) ? r.uniform(1.0, 4.0) : 0.0;
        next_syll = t + r.uniform(0.16, 0.30);
      }
      const double u = (t - syll_t) / syll_dur;
      const double env = (u >= 0.0 && u <= 1.0) ? std::sin(k_pi * u) : 0.0;
      f.energy_db = static_cast<float>(-35.0 + syll_amp * env + r.normal(0.0, 0.7));
      f.voiced = env > 0.3;
      if (f.voiced)
        f.f0_hz = static_cast<float>(base_f0 * det_exp(0.05776 * accent * env + r.normal(0.0, 0.01)));
    } else {
      next_syll = t;
    }
    out[k] = f;
  }
}

}  // namespace s3gaze::motion
