// audio/fft.hpp: a real-input FFT of compile-time size N (power of two, >= 16).
//
// real_fft<N>::forward(x, re, im) computes X[k] = sum_n x[n] e^{-2 pi i k n / N} for
// k = 0..N/2 (N/2 + 1 bins). It packs the real input into a complex sequence of N/2 points
// z[n] = x[2n] + i x[2n+1], runs an iterative radix-2 decimation-in-time complex FFT on
// split (re[], im[]) arrays whose butterflies over contiguous runs vectorise, then splits
// the result with X[k] = (Z[k] + Z*[N/2-k])/2 - i/2 e^{-2 pi i k/N} (Z[k] - Z*[N/2-k]).
// Twiddles and the bit-reversal table are computed once in the constructor (in double,
// rounded to float) and stored inside the object: no allocation, ever.
//
// Accuracy: float32 throughout; error ~ 1e-7 x max|X| (measured against a float64 DFT in
// tests/audio). Deterministic: the same input gives the same bits in any context (no
// reassociation: the build uses -ffp-contract=off and no -ffast-math).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "../core/span.hpp"

namespace s3gaze::audio {

template <int N>
class real_fft {
  static_assert(N >= 16 && (N & (N - 1)) == 0, "real_fft size must be a power of two >= 16");

 public:
  static constexpr int k_size = N;
  static constexpr int k_bins = N / 2 + 1;
  static constexpr int k_half = N / 2;

  real_fft() noexcept {
    // Complex twiddles for each stage: for half-size m, tw[m + j] = e^{-2 pi i j / (2m)}.
    for (int m = 1; m < k_half; m *= 2) {
      for (int j = 0; j < m; ++j) {
        const double a = -3.14159265358979323846 * j / m;
        m_tw_re[m + j] = static_cast<float>(std::cos(a));
        m_tw_im[m + j] = static_cast<float>(std::sin(a));
      }
    }
    // Split twiddles e^{-2 pi i k / N}, k = 0..N/2.
    for (int k = 0; k <= k_half; ++k) {
      const double a = -2.0 * 3.14159265358979323846 * k / N;
      m_sp_re[k] = static_cast<float>(std::cos(a));
      m_sp_im[k] = static_cast<float>(std::sin(a));
    }
    int bits = 0;
    while ((1 << bits) < k_half) ++bits;
    for (int i = 0; i < k_half; ++i) {
      int r = 0;
      for (int b = 0; b < bits; ++b)
        if (i & (1 << b)) r |= 1 << (bits - 1 - b);
      m_rev[i] = static_cast<std::uint16_t>(r);
    }
  }

  /// x: N real samples; re, im: N/2 + 1 outputs each.
  void forward(const float* S3GAZE_RESTRICT x, float* S3GAZE_RESTRICT re,
               float* S3GAZE_RESTRICT im) noexcept {
    float* S3GAZE_RESTRICT zr = m_zr;
    float* S3GAZE_RESTRICT zi = m_zi;
    // Bit-reversed load (z[m] = x[2 rev(m)] + i x[2 rev(m) + 1]; rev is an involution)
    // fused with stages m = 1 and 2 as radix-4 (exact: twiddles are 1 and -i).
    for (int g = 0; g < k_half; g += 4) {
      const float* S3GAZE_RESTRICT x0 = x + 2 * m_rev[g];
      const float* S3GAZE_RESTRICT x1 = x + 2 * m_rev[g + 1];
      const float* S3GAZE_RESTRICT x2 = x + 2 * m_rev[g + 2];
      const float* S3GAZE_RESTRICT x3 = x + 2 * m_rev[g + 3];
      const float a0r = x0[0] + x1[0], a0i = x0[1] + x1[1];
      const float a1r = x0[0] - x1[0], a1i = x0[1] - x1[1];
      const float b0r = x2[0] + x3[0], b0i = x2[1] + x3[1];
      const float b1r = x2[0] - x3[0], b1i = x2[1] - x3[1];
      zr[g] = a0r + b0r;
      zi[g] = a0i + b0i;
      zr[g + 2] = a0r - b0r;
      zi[g + 2] = a0i - b0i;
      // b1 * (-i) = (b1i, -b1r)
      zr[g + 1] = a1r + b1i;
      zi[g + 1] = a1i - b1r;
      zr[g + 3] = a1r - b1i;
      zi[g + 3] = a1i + b1r;
    }
    for (int m = 4; m < k_half; m *= 2) {
      const float* S3GAZE_RESTRICT wr = m_tw_re + m;
      const float* S3GAZE_RESTRICT wi = m_tw_im + m;
      for (int g = 0; g < k_half; g += 2 * m) {
        float* S3GAZE_RESTRICT ar = zr + g;
        float* S3GAZE_RESTRICT ai = zi + g;
        float* S3GAZE_RESTRICT br = zr + g + m;
        float* S3GAZE_RESTRICT bi = zi + g + m;
        // The four halves never overlap; GCC 12 does not vectorise this loop on its own
        // (too many run-time alias checks), and the pragma changes no result bits: each
        // element's operations stay the same and in the same order.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep
#endif
        for (int j = 0; j < m; ++j) {
          const float tr = br[j] * wr[j] - bi[j] * wi[j];
          const float ti = br[j] * wi[j] + bi[j] * wr[j];
          const float xr = ar[j], xi = ai[j];
          ar[j] = xr + tr;
          ai[j] = xi + ti;
          br[j] = xr - tr;
          bi[j] = xi - ti;
        }
      }
    }
    // Split into the spectrum of the real sequence.
    re[0] = zr[0] + zi[0];
    im[0] = 0.0f;
    re[k_half] = zr[0] - zi[0];
    im[k_half] = 0.0f;
    for (int k = 1; k < k_half; ++k) {
      const float pr = zr[k], pi = zi[k];
      const float qr = zr[k_half - k], qi = -zi[k_half - k];  // conj(Z[N/2-k])
      const float er = 0.5f * (pr + qr), ei = 0.5f * (pi + qi);
      const float dr = 0.5f * (pr - qr), di = 0.5f * (pi - qi);
      // odd part: -i * w * d
      const float wdr = m_sp_re[k] * dr - m_sp_im[k] * di;
      const float wdi = m_sp_re[k] * di + m_sp_im[k] * dr;
      re[k] = er + wdi;
      im[k] = ei - wdr;
    }
  }

  /// Power spectrum: out[k] = (re^2 + im^2) * scale for k = 0..N/2.
  void power(const float* S3GAZE_RESTRICT x, float* S3GAZE_RESTRICT out, float scale) noexcept {
    forward(x, m_re, m_im);
    for (int k = 0; k < k_bins; ++k) out[k] = (m_re[k] * m_re[k] + m_im[k] * m_im[k]) * scale;
  }

 private:
  alignas(64) float m_zr[k_half];
  alignas(64) float m_zi[k_half];
  alignas(64) float m_re[k_bins];
  alignas(64) float m_im[k_bins];
  alignas(64) float m_tw_re[k_half];
  alignas(64) float m_tw_im[k_half];
  float m_sp_re[k_half + 1];
  float m_sp_im[k_half + 1];
  std::uint16_t m_rev[k_half];
};

}  // namespace s3gaze::audio
