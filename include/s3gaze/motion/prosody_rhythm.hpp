// motion/prosody_rhythm.hpp: a non-network fallback for the rhythmic head (no weights needed).
//
// For targets without an ML runtime or before trained weights exist. Streaming, zero latency,
// one step per feature frame (100 frames per second by default). Two layers, per axis
// (pitch, yaw, roll), radians:
//  1. drift: white noise through two cascaded one-pole low-passes (a critically damped
//     second-order filter, time constant tau_s = 0.3 s; CALIBRATION.md §5: head autocorrelation
//     falls below 1/e after about 0.6 s), normalised to unit variance, times a spread that
//     follows the agent's own speech (speaking / listening, smoothed over gain_tau_s);
//  2. onset nods: when the agent speaks and the frame energy rises by at least onset_db over the
//     last 100 ms (a stressed syllable onset), a sin² pitch nod of amplitude N(2°, 0.7°)
//     clamped to [0.5°, 5°] lasting 0.35 s, at most one per refractory_s.
// Default spreads put the speaking output inside the per-clip ranges of CALIBRATION.md §5
// (pitch 1.1–2.9°, yaw 1.3–8.3°, roll 1.5–7.2°; tests/motion/test_rhythm.cpp measures them on
// synthetic speech). Output clamped to ±max_abs.
// Not guaranteed: the speech–head coupling of a trained model (the head leading the energy by
// ~0.18 s needs lookahead; this fallback reacts to onsets, so it lags them).
#pragma once

#include <cmath>
#include <cstdint>

#include "../core/math.hpp"
#include "../core/ring_buffer.hpp"
#include "../core/rng.hpp"
#include "../ik/angles.hpp"

namespace s3gaze {
namespace motion {

struct prosody_rhythm_params {
  double sd_speaking[3] = {deg2rad(1.2), deg2rad(2.6), deg2rad(2.2)};  ///< pitch, yaw, roll
  double sd_listening[3] = {deg2rad(0.5), deg2rad(1.1), deg2rad(0.9)};
  double tau_s = 0.3;
  double gain_tau_s = 0.4;
  double onset_db = 6.0;
  double nod_mean = deg2rad(2.0), nod_sd = deg2rad(0.7);
  double nod_min = deg2rad(0.5), nod_max = deg2rad(5.0);
  double nod_duration_s = 0.35;
  double refractory_s = 0.3;
  double max_abs[3] = {deg2rad(15.0), deg2rad(20.0), deg2rad(15.0)};
};

class prosody_rhythm {
 public:
  static constexpr int k_onset_frames = 10;  ///< 100 ms at 100 frames per second

  void reset(std::uint64_t seed, double fps = 100.0, const prosody_rhythm_params& p = prosody_rhythm_params{}) noexcept {
    m_p = p;
    m_rng = rng(seed);
    m_dt = 1.0 / fps;
    m_a = m_dt / p.tau_s;
    if (m_a > 1.0) m_a = 1.0;
    m_ga = m_dt / p.gain_tau_s;
    if (m_ga > 1.0) m_ga = 1.0;
    // unit-variance normalisation of the cascade: sum of the squared impulse response
    double x1 = 1.0, x2 = 0.0, ss = 0.0;
    for (int k = 0; k < 20000; ++k) {
      x2 += m_a * (x1 - x2);
      ss += x2 * x2;
      x1 -= m_a * x1;
    }
    m_norm = ss > 0.0 ? 1.0 / std::sqrt(ss) : 0.0;
    for (int i = 0; i < 3; ++i) m_x1[i] = m_x2[i] = 0.0;
    m_gain = 0.0;
    m_frame = 0;
    m_energy.clear();
    m_nod_t0 = -1e9;
    m_nod_amp = 0.0;
    m_nods = 0;
  }

  /// One frame: the agent's frame energy (dB) and voice activity. Returns Δθ (pitch, yaw, roll).
  ik::head_angles step(double energy_db, bool speech) noexcept {
    const double t = static_cast<double>(m_frame) * m_dt;
    ++m_frame;
    if (!(energy_db == energy_db) || energy_db < -200.0) energy_db = -200.0;
    if (energy_db > 200.0) energy_db = 200.0;
    m_gain += m_ga * ((speech ? 1.0 : 0.0) - m_gain);
    double v[3];
    for (int i = 0; i < 3; ++i) {
      m_x1[i] += m_a * (m_rng.normal() - m_x1[i]);
      m_x2[i] += m_a * (m_x1[i] - m_x2[i]);
      const double sd = m_p.sd_listening[i] + m_gain * (m_p.sd_speaking[i] - m_p.sd_listening[i]);
      v[i] = sd * m_norm * m_x2[i] / m_a;  // m_a rescales the one-pole gain to unit DC gain
    }
    if (speech && m_energy.full()) {
      double lo = m_energy[0];
      for (std::size_t k = 1; k < m_energy.size(); ++k) lo = m_energy[k] < lo ? m_energy[k] : lo;
      if (energy_db - lo >= m_p.onset_db && t - m_nod_t0 >= m_p.refractory_s) {
        m_nod_t0 = t;
        m_nod_amp = clamp(m_rng.normal(m_p.nod_mean, m_p.nod_sd), m_p.nod_min, m_p.nod_max);
        ++m_nods;
      }
    }
    m_energy.push_overwrite(energy_db);
    const double tau = (t - m_nod_t0) / m_p.nod_duration_s;
    if (tau > 0.0 && tau < 1.0) {
      const double s = std::sin(k_pi * tau);
      v[0] += m_nod_amp * s * s;
    }
    return ik::head_angles{clamp(v[0], -m_p.max_abs[0], m_p.max_abs[0]), clamp(v[1], -m_p.max_abs[1], m_p.max_abs[1]),
                           clamp(v[2], -m_p.max_abs[2], m_p.max_abs[2])};
  }
  /// Any frame type with energy_db and speech (audio::feature_frame).
  template <class Frame>
  ik::head_angles step_frame(const Frame& f) noexcept {
    return step(static_cast<double>(f.energy_db), static_cast<bool>(f.speech));
  }
  long long nods() const noexcept { return m_nods; }

 private:
  prosody_rhythm_params m_p{};
  rng m_rng{};
  double m_dt = 0.01, m_a = 1.0, m_ga = 1.0, m_norm = 1.0, m_gain = 0.0;
  double m_x1[3] = {}, m_x2[3] = {};
  std::uint64_t m_frame = 0;
  ring_buffer<double, k_onset_frames> m_energy;
  double m_nod_t0 = -1e9, m_nod_amp = 0.0;
  long long m_nods = 0;
};

}  // namespace motion
}  // namespace s3gaze
