// SPDX-License-Identifier: MIT
// audio/pitch.hpp: F0 by autocorrelation in the manner of Boersma (1993), "Accurate
// short-term analysis of the fundamental frequency and the harmonics-to-noise ratio of a
// sampled sound" (the algorithm of Praat's To Pitch (ac)), made streaming.
//
// Per 10 ms frame (pitch_analyzer, on the signal decimated to 8 kHz):
//   1. a window of 3 periods of the pitch floor (40 ms at 75 Hz) centred on the frame centre;
//      the local mean is subtracted and localPeak = max |s - mean| is kept;
//   2. Hann window, autocorrelation r_a by FFT (|FFT_512|^2, then its cosine transform by one
//      256-point real FFT), and the
//      normalised r(tau) = r_a(tau) / r_a(0) / r_w(tau), r_w the window's own autocorrelation;
//   3. voiced candidates: local maxima of r over lags 1/ceiling .. 1/floor with r > vt/2,
//      refined by parabolic interpolation; strength R + octave_cost log2(F / floor);
//   4. the unvoiced candidate: strength vt + max(0, 2 - (localPeak/globalPeak) /
//      (silence_threshold / (1 + vt))). globalPeak is a running peak (Praat uses the whole
//      file's peak; a stream cannot, so it decays with a 30 s half-life).
// pitch_tracker then chooses a path through the candidates with Praat's costs
// (octave_jump_cost |log2(F1/F2)| between voiced frames, voiced_unvoiced_cost at a voicing
// change) by Viterbi, with a fixed lag: a frame's decision is taken `Lag` frames later by
// tracing back from the best current state (Praat traces back from the end of the file).
//
// Not guaranteed: identical decisions to Praat (decimation, parabolic instead of sinc
// interpolation, fixed-lag Viterbi, running global peak). Measured agreement on the
// reference speech is in tests/audio/test_prosody.cpp and bench/README.md.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "dsp.hpp"
#include "fft.hpp"

namespace s3gaze::audio {

struct pitch_params {
  float floor_hz = 75.0f;
  float ceiling_hz = 600.0f;
  float silence_threshold = 0.03f;
  float voicing_threshold = 0.45f;
  float octave_cost = 0.01f;
  float octave_jump_cost = 0.35f;
  float voiced_unvoiced_cost = 0.14f;
};

/// Candidates of one frame; index 0 is the unvoiced candidate (f_hz = 0).
struct pitch_candidates {
  static constexpr int k_max = 15;
  int n = 0;
  float f_hz[k_max] = {};
  float strength[k_max] = {};
  float periodicity = 0.0f;  ///< highest interpolated normalised autocorrelation (0 if none)
};

/// Candidate analysis at 8 kHz with a 320-sample (40 ms) window.
class pitch_analyzer {
 public:
  static constexpr int k_rate = 8000;
  static constexpr int k_window = 320;
  static constexpr int k_nfft = 512;
  static constexpr int k_bins = k_nfft / 2 + 1;

  void init(const pitch_params& p) noexcept {
    m_p = p;
    for (int i = 0; i < k_window; ++i)
      m_win[i] = static_cast<float>(0.5 - 0.5 * std::cos(2.0 * 3.14159265358979323846 * (i + 0.5) / k_window));
    m_min_lag = static_cast<int>(std::floor(k_rate / p.ceiling_hz));
    if (m_min_lag < 2) m_min_lag = 2;
    m_max_lag = static_cast<int>(std::ceil(k_rate / p.floor_hz));
    if (m_max_lag > k_window / 2) m_max_lag = k_window / 2;
    double r0 = 0;
    for (int i = 0; i < k_window; ++i) r0 += double(m_win[i]) * m_win[i];
    for (int t = 0; t <= m_max_lag + 1; ++t) {
      double s = 0;
      for (int i = 0; i + t < k_window; ++i) s += double(m_win[i]) * m_win[i + t];
      m_inv_rw[t] = static_cast<float>(r0 / s);
    }
    for (int i = 0; i < k_window; ++i) m_buf[i] = 0.0f;
    for (int j = 0; j < k_nfft / 4; ++j) {
      m_cs_sin[j] = static_cast<float>(std::sin(3.14159265358979323846 * j / (k_nfft / 2)));
      m_cs_cos[j] = j == 0 ? 0.0f : static_cast<float>(std::cos(3.14159265358979323846 * j / (k_nfft / 2)));
    }
    for (int i = 0; i < k_nfft / 2; ++i) m_be[i] = m_bo[i] = 0.0f;
  }

  /// seg: k_window decimated samples; global_peak is updated (running peak).
  void analyse(const float* seg, float& global_peak, pitch_candidates& out) noexcept {
    static_assert(k_window % 8 == 0, "window in 8-lane blocks");
    const float mean = sum8(seg, k_window) * (1.0f / k_window);
    detail::f8 mx = detail::f8_zero();
    for (int i = 0; i < k_window; i += 8) {
      const detail::f8 v = detail::f8_load(seg + i) - mean;
      mx = detail::f8_max(mx, detail::f8_max(v, detail::f8_zero() - v));
      detail::f8_store(m_buf + i, v * detail::f8_load(m_win + i));
    }
    for (int i = 0; i < k_window / 2; ++i) {  // even/odd samples for the FFT
      m_be[i] = m_buf[2 * i];
      m_bo[i] = m_buf[2 * i + 1];
    }
    float lp = 0.0f;  // max is exact in any order
    for (int l = 0; l < 8; ++l) lp = mx[l] > lp ? mx[l] : lp;

    global_peak *= 0.99977f;  // half-life 3000 frames = 30 s
    if (lp > global_peak) global_peak = lp;
    const float vt = m_p.voicing_threshold;
    out.n = 1;
    out.f_hz[0] = 0.0f;
    out.periodicity = 0.0f;
    const float rel = global_peak > 0.0f ? lp / global_peak : 0.0f;
    float us = 2.0f - rel / (m_p.silence_threshold / (1.0f + vt));
    out.strength[0] = vt + (us > 0.0f ? us : 0.0f);
    if (!(lp > 0.0f)) return;
    m_fft.power_eo(m_be, m_bo, m_pow, 1.0f);
    // Autocorrelation = DFT of the (even) power spectrum, a cosine transform of P:
    //   r_a(t) ~ c_t = (P_0 + (-1)^t P_M)/2 + sum_{j=1}^{M-1} P_j cos(pi j t / M),  M = N/2,
    // computed with one real FFT of M points (Numerical Recipes' cosft1): u_0 = (P_0 + P_M)/2,
    // u_j = y1 - sin(pi j/M) y2, u_{M-j} = y1 + sin(pi j/M) y2 with y1 = (P_j + P_{M-j})/2,
    // y2 = P_j - P_{M-j} (j = 1..M/2 - 1), u_{M/2} = P_{M/2}; then c_{2k} = Re U_k and
    // c_{2k+1} = c_{2k-1} - Im U_k (our FFT's sign), c_1 = (P_0 - P_M)/2 + sum_j cos(pi j/M) y2.
    // The scale (2/N) cancels in the normalisation by r_a(0).
    constexpr int M = k_nfft / 2, H = M / 2;
    float y2[H];
    y2[0] = 0.0f;
    m_u[0] = 0.5f * (m_pow[0] + m_pow[M]);
    m_u[H] = m_pow[H];
    for (int j = 1; j < H; ++j) {
      const float a = m_pow[j], b = m_pow[M - j];
      const float p = 0.5f * (a + b), q = a - b;
      y2[j] = q;
      m_u[j] = p - m_cs_sin[j] * q;
      m_u[M - j] = p + m_cs_sin[j] * q;
    }
    for (int n = 0; n < H; ++n) {
      m_ae[n] = m_u[2 * n];
      m_ao[n] = m_u[2 * n + 1];
    }
    m_fft_half.forward_eo(m_ae, m_ao, m_ac_re, m_ac_im);
    const float r0 = m_ac_re[0];
    if (!(r0 > 0.0f)) return;
    const float inv_r0 = 1.0f / r0;
    // r(t) for t = 0..m_max_lag + 1 (one more odd lag may be written: the arrays have room).
    float r[k_window / 2 + 4];
    float odd = 0.5f * (m_pow[0] - m_pow[M]) + dot8(m_cs_cos, y2, H);  // c_1
    const int last = m_max_lag + 1;
    r[0] = m_ac_re[0] * inv_r0 * m_inv_rw[0];
    r[1] = odd * inv_r0 * m_inv_rw[1];
    for (int i = 1; 2 * i <= last; ++i) {
      r[2 * i] = m_ac_re[i] * inv_r0 * m_inv_rw[2 * i];
      odd -= m_ac_im[i];  // c_{2i+1} = c_{2i-1} - Im U_i
      r[2 * i + 1] = odd * inv_r0 * m_inv_rw[2 * i + 1];
    }
    // Local maxima above vt/2, flagged in one branch-free (vectorisable) pass.
    const float half_vt = 0.5f * vt;
    unsigned char peak[k_window / 2 + 12];
    for (int t = m_min_lag; t <= m_max_lag; ++t)
      peak[t] = static_cast<unsigned char>((r[t] > r[t - 1]) & (r[t] >= r[t + 1]) & (r[t] > half_vt));
    std::memset(peak + m_max_lag + 1, 0, 8);
    const float log2_floor = std::log2(m_p.floor_hz);
    for (int t = m_min_lag; t <= m_max_lag; ++t) {
      if ((t - m_min_lag) % 8 == 0) {  // skip 8 lags without a peak at once (peaks are few)
        std::uint64_t any;
        std::memcpy(&any, peak + t, 8);
        if (!any) {
          t += 7;
          continue;
        }
      }
      if (!peak[t]) continue;
      const float a = r[t - 1], b = r[t], c = r[t + 1];
      const float den = a - 2.0f * b + c;
      float d = den < 0.0f ? 0.5f * (a - c) / den : 0.0f;
      float rv = b - 0.25f * (a - c) * d;
      if (rv > 1.0f) rv = 1.0f / rv;
      const float f = k_rate / (t + d);
      if (f < m_p.floor_hz || f > m_p.ceiling_hz) continue;
      if (rv > out.periodicity) out.periodicity = rv;
      const float s = rv + m_p.octave_cost * (std::log2(f) - log2_floor);
      if (out.n < pitch_candidates::k_max) {
        out.f_hz[out.n] = f;
        out.strength[out.n] = s;
        ++out.n;
      } else {  // replace the weakest voiced candidate
        int w = 1;
        for (int i = 2; i < out.n; ++i)
          if (out.strength[i] < out.strength[w]) w = i;
        if (s > out.strength[w]) {
          out.f_hz[w] = f;
          out.strength[w] = s;
        }
      }
    }
  }

 private:
  pitch_params m_p{};
  real_fft<k_nfft> m_fft;
  real_fft<k_nfft / 2> m_fft_half;  // the cosine transform of the power spectrum
  int m_min_lag = 13, m_max_lag = 107;
  alignas(64) float m_win[k_window] = {};
  alignas(64) float m_buf[k_window] = {};
  alignas(64) float m_be[k_nfft / 2] = {};  // windowed segment, even samples (zero padded)
  alignas(64) float m_bo[k_nfft / 2] = {};  // odd samples
  alignas(64) float m_u[k_nfft / 2] = {};   // cosine-transform input (see analyse)
  alignas(64) float m_ae[k_nfft / 4] = {};  // its even samples
  alignas(64) float m_ao[k_nfft / 4] = {};  // odd samples
  alignas(64) float m_cs_sin[k_nfft / 4] = {};  // sin(pi j / M)
  alignas(64) float m_cs_cos[k_nfft / 4] = {};  // cos(pi j / M), j >= 1 (0 at j = 0)
  alignas(64) float m_pow[k_bins] = {};
  alignas(64) float m_ac_re[k_bins] = {};
  alignas(64) float m_ac_im[k_bins] = {};
  float m_inv_rw[k_window / 2 + 4] = {};
};

/// Fixed-lag Viterbi over pitch candidates (Praat's path costs). Lag frames of look-ahead.
template <int Lag>
class pitch_tracker {
  static_assert(Lag >= 0, "lag must be >= 0");

 public:
  static constexpr int k_cols = Lag + 1;

  void init(const pitch_params& p) noexcept {
    m_p = p;
    reset();
  }
  void reset() noexcept { m_count = 0; }

  /// Adds frame t = count() - 1's candidates.
  void push(const pitch_candidates& c) noexcept {
    const int col = static_cast<int>(m_count % k_cols);
    column& cur = m_cols[col];
    cur.c = c;
    for (int i = 0; i < c.n; ++i) cur.log2f[i] = c.f_hz[i] > 0.0f ? std::log2(c.f_hz[i]) : 0.0f;
    if (m_count == 0) {
      for (int i = 0; i < c.n; ++i) {
        cur.delta[i] = c.strength[i];
        cur.back[i] = 0;
      }
    } else {
      const column& prev = m_cols[(m_count - 1) % k_cols];
      float best_all = -1e30f;
      for (int i = 0; i < c.n; ++i) {
        const float fi = c.f_hz[i];
        float best = -1e30f;
        int arg = 0;
        for (int j = 0; j < prev.c.n; ++j) {
          const float fj = prev.c.f_hz[j];
          float cost;
          if (fi > 0.0f && fj > 0.0f) {
            const float l = cur.log2f[i] - prev.log2f[j];
            cost = m_p.octave_jump_cost * (l < 0 ? -l : l);
          } else if (fi > 0.0f || fj > 0.0f) {
            cost = m_p.voiced_unvoiced_cost;
          } else {
            cost = 0.0f;
          }
          const float v = prev.delta[j] - cost;
          if (v > best) {
            best = v;
            arg = j;
          }
        }
        cur.delta[i] = best + c.strength[i];
        cur.back[i] = static_cast<std::uint8_t>(arg);
        if (cur.delta[i] > best_all) best_all = cur.delta[i];
      }
      for (int i = 0; i < c.n; ++i) cur.delta[i] -= best_all;  // keep the numbers small
    }
    ++m_count;
  }

  std::int64_t count() const noexcept { return m_count; }

  /// F0 (0 = unvoiced) of frame count() - 1 - lag, lag in [0, min(Lag, count() - 1)],
  /// traced back from the best state of the newest frame.
  float decide(int lag) const noexcept {
    int col = static_cast<int>((m_count - 1) % k_cols);
    const column* c = &m_cols[col];
    int best = 0;
    for (int i = 1; i < c->c.n; ++i)
      if (c->delta[i] > c->delta[best]) best = i;
    for (int l = 0; l < lag; ++l) {
      best = c->back[best];
      col = col == 0 ? k_cols - 1 : col - 1;  // the previous frame's column
      c = &m_cols[col];
    }
    return c->c.f_hz[best];
  }

 private:
  struct column {
    pitch_candidates c;
    float delta[pitch_candidates::k_max];
    float log2f[pitch_candidates::k_max];
    std::uint8_t back[pitch_candidates::k_max];
  };
  pitch_params m_p{};
  column m_cols[k_cols];
  std::int64_t m_count = 0;
};

}  // namespace s3gaze::audio
