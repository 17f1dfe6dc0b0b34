// SPDX-License-Identifier: MIT
// motion/speech_cues.hpp: the speech cues of head motion, shared by the runtime and the training
// kit. The rhythm slot (pipeline/rhythm_slot.hpp) runs them causally on the live audio; the
// head teacher (training/s3gaze/training/head_teacher.hpp, not installed) runs them offline to
// label a corpus. Each cue constant lives here once:
//   * prosody_frame: one agent's per-frame prosody (head rotation offsets are
//     ik::head_anglesf, ik/angles.hpp);
//   * drift_params + drift_process: the slow drift (critically damped filtered noise per axis,
//     sd following a smoothed speaking flag);
//   * speech_cue_params: the cue law of the speech-locked movements (prominent energy peaks of
//     own speech -> nods, ends of speech runs -> phrase-final movements) and its constants;
//   * min_jerk, test_energy_peak, cue_strength: the pulse profile, the energy-peak test and a
//     peak's strength (prominence, raised by an f0 accent).
// noexcept, allocation-free, no exceptions or RTTI needed.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "../core/math.hpp"
#include "../core/rng.hpp"
#include "../ik/angles.hpp"
#include "f0_reference.hpp"

namespace s3gaze::motion {

/// Per-frame prosody of one agent (from audio::feature_frame: energy_db, f0_hz, voiced,
/// speech) plus the partner's speech flag.
struct prosody_frame {
  float energy_db = -80.f;
  float f0_hz = 0.f;
  bool voiced = false;
  bool speaking = false;
  bool partner_speaking = false;
};

// ---- cue constants --------------------------------------------------------------------
/// Half width of the energy-peak window: a peak is the highest frame within +-this.
inline constexpr double k_peak_window_s = 0.15;
/// A peak's strength (prominence / (2 * min prominence)) is capped here ...
inline constexpr double k_max_peak_strength = 2.0;
/// ... and an f0 accent raises it by at most this factor minus one.
inline constexpr double k_max_accent_boost = 1.5;
/// Cap of a nod's probability (p_nod * strength).
inline constexpr double k_max_nod_probability = 0.95;
/// A phrase-final movement starts this long before the end of the speech run ...
inline constexpr double k_phrase_final_lead_s = 0.25;
/// ... holds this long at its top ...
inline constexpr double k_phrase_final_hold_s = 0.1;
/// ... with pitch this share of its amplitude (down), yaw and roll random with this sd.
inline constexpr double k_phrase_final_pitch_share = 0.4;
inline constexpr double k_phrase_final_yaw_roll_sd = 0.8;

/// The drift (the head teacher's layer 1, the rhythm slot's drift layer): sd per axis
/// (degrees) while speaking / listening, filter time constant, smoothing of the speaking flag.
struct drift_params {
  double drift_tau_s = 0.36;
  double drift_sd_speaking_deg[3] = {0.8, 3.1, 2.7};  // pitch, yaw, roll
  double drift_sd_listening_deg[3] = {0.6, 1.9, 1.7};
  double gain_smoothing_s = 0.5;
};

/// The cue law of the speech-locked movements (the head teacher's layer 2, the rhythm slot's
/// event layer).
struct speech_cue_params {
  // Energy-peak nods.
  double peak_min_prominence_db = 4.0;  ///< energy above the local minimum within +-k_peak_window_s
  double peak_min_separation_s = 0.22;
  double p_nod = 0.55;                  ///< per prominent peak, scaled by its strength
  double nod_amp_deg = 1.5;             ///< median pitch amplitude of a nod
  double nod_amp_sigma = 0.45;          ///< log-normal spread of the amplitude
  double nod_yaw_roll_fraction = 0.35;  ///< sd of yaw/roll components relative to pitch
  double nod_down_s = 0.22, nod_up_s = 0.35, nod_hold_s = 0.05;
  double lead_s = 0.18;                 ///< the nod's fastest point precedes the peak by this
  double accent_semitones = 2.0;        ///< f0 this far above the running median doubles p
  // Phrase-final movement at the end of a speech run of at least min_phrase_s.
  double p_phrase_final = 0.6, min_phrase_s = 0.8;
  double phrase_final_amp_deg = 1.6, phrase_final_s = 0.6;
};

/// Minimum-jerk position profile 10u^3 - 15u^4 + 6u^5 on [0, 1].
inline double min_jerk(double u) noexcept {
  if (u <= 0.0) return 0.0;
  if (u >= 1.0) return 1.0;
  const double u3 = u * u * u;
  return u3 * (10.0 + u * (-15.0 + 6.0 * u));
}
/// A pulse's shape at time t: rise over `rise` s from t0, hold, fall back over `fall` s.
inline double pulse_shape(double t, double t0, double rise, double hold, double fall) noexcept {
  return min_jerk((t - t0) / rise) - min_jerk((t - t0 - rise - hold) / fall);
}
/// The energy-peak test of the speech cues: frame c is a peak of energy(i) over the window
/// i = first ... last (it contains c; the caller clips it to the frames that exist) if it is
/// above every earlier frame of the window and not below any later one. Also gives the lowest
/// energy of the window and of its part before c (both energy(c) if there is none); they are
/// meaningful only for a peak.
struct energy_peak {
  bool is_peak = true;
  float lo = 0.f, lo_before = 0.f;
};
template <class Energy>
energy_peak test_energy_peak(const Energy& energy, long c, long first, long last) noexcept {
  energy_peak r;
  const float ec = energy(c);
  r.lo = r.lo_before = ec;
  for (long i = first; i <= last; ++i) {
    if (i == c) continue;
    const float e = energy(i);
    if (e > ec || (e == ec && i < c)) {
      r.is_peak = false;
      return r;
    }
    r.lo = std::min(r.lo, e);
    if (i < c) r.lo_before = std::min(r.lo_before, e);
  }
  return r;
}
/// The strength of a prominent peak of frame f (prominence `prom_db` above the window's
/// lowest energy): prom / (2 min prominence), capped, raised by an f0 accent above the
/// speaker's running reference.
inline double cue_strength(double prom_db, const prosody_frame& f, const f0_reference& ref,
                           const speech_cue_params& p) noexcept {
  double strength = prom_db / (2.0 * p.peak_min_prominence_db);
  if (strength > k_max_peak_strength) strength = k_max_peak_strength;
  if (f.voiced && f.f0_hz > k_min_f0_hz && ref.ready()) {
    const double st = ref.semitones(f.f0_hz);
    strength *= 1.0 + clamp(st / p.accent_semitones, 0.0, k_max_accent_boost);
  }
  return strength;
}
/// The energy-peak window's half width in frames at `fps` (at least 1).
inline long peak_window_frames(double fps) noexcept {
  return std::max(1L, static_cast<long>(std::lround(k_peak_window_s * fps)));
}

/// The drift as a causal process, one step per frame: critically damped filtered noise per
/// axis whose sd follows a smoothed speaking flag. The head teacher runs it over a track, the
/// rhythm slot adds it to the network's speech-locked output.
class drift_process {
 public:
  /// Constants for `fps` frames per second from p (drift_tau_s, gain_smoothing_s, the sds).
  void reset(const drift_params& p, double fps) noexcept {
    m_phi = det_exp(-1.0 / (fps * p.drift_tau_s));
    m_innov = std::sqrt((1.0 - m_phi * m_phi) * (1.0 - m_phi * m_phi) * (1.0 - m_phi * m_phi) /
                        (1.0 + m_phi * m_phi));
    m_ga = 1.0 - det_exp(-1.0 / (fps * p.gain_smoothing_s));
    for (int a = 0; a < 3; ++a) {
      m_sd_speaking[a] = p.drift_sd_speaking_deg[a];
      m_sd_listening[a] = p.drift_sd_listening_deg[a];
      m_y1[a] = m_y2[a] = 0.0;
    }
    m_gain = 0.0;
  }
  /// One frame: three normal draws from r (pitch, yaw, roll), radians out.
  ik::head_anglesf step(bool speaking, rng& r) noexcept {
    m_gain += m_ga * ((speaking ? 1.0 : 0.0) - m_gain);
    double v[3];
    for (int a = 0; a < 3; ++a) {
      m_y1[a] = m_phi * m_y1[a] + m_innov * r.normal();
      m_y2[a] = m_phi * m_y2[a] + m_y1[a];
      const double sd = m_gain * m_sd_speaking[a] + (1.0 - m_gain) * m_sd_listening[a];
      v[a] = deg2rad(sd) * m_y2[a];
    }
    ik::head_anglesf o;
    o.pitch = static_cast<float>(v[0]);
    o.yaw = static_cast<float>(v[1]);
    o.roll = static_cast<float>(v[2]);
    return o;
  }

 private:
  double m_phi = 0.0, m_innov = 0.0, m_ga = 0.0, m_gain = 0.0;
  double m_sd_speaking[3] = {0, 0, 0}, m_sd_listening[3] = {0, 0, 0};
  double m_y1[3] = {0, 0, 0}, m_y2[3] = {0, 0, 0};
};

}  // namespace s3gaze::motion
