// audio/dsp.hpp: small deterministic DSP building blocks used by the feature extractor.
//
// - det_logf(x): natural log in float, a branch-free port of Cephes logf (S. Moshier):
//   x = m 2^e with m in [sqrt(1/2), sqrt(2)), ln x = e ln 2 + ln(1 + f) by a degree-9
//   polynomial. Max error ~2 ulp for normal positive x; the same bits on every platform
//   (no libm call), and it vectorises over arrays. Not defined for x <= 0, NaN or denormals.
// - sparse_filterbank<NF, NB>: NF triangular filters over NB spectrum bins stored as
//   (first bin, weights) runs.
// - psf_filterbank(): python_speech_features' get_filterbanks(26, 512, 16000, 0, 8000):
//   28 points evenly spaced in mel = 2595 log10(1 + f/700), bin = floor(513 f / 16000);
//   filter j rises (i - b_j)/(b_{j+1} - b_j) on [b_j, b_{j+1}) and falls
//   (b_{j+2} - i)/(b_{j+2} - b_{j+1}) on [b_{j+1}, b_{j+2}).
// - mel_filterbank(): NF triangles on the same mel scale with continuous edges (no bin
//   rounding), 0..fmax Hz, weight of bin f_k = k fs/nfft in filter m:
//   max(0, min((f_k - f_{m-1})/(f_m - f_{m-1}), (f_{m+1} - f_k)/(f_{m+1} - f_m))),
//   f_m = mel^-1(m mel(fmax)/(NF+1)), m = 0..NF+1 (unnormalised, HTK style).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "../config.hpp"

namespace s3gaze::audio {

inline float det_logf(float x) noexcept {
  std::uint32_t bits;
  std::memcpy(&bits, &x, 4);
  int e = static_cast<int>((bits >> 23) & 0xffu) - 126;
  bits = (bits & 0x007fffffu) | 0x3f000000u;  // mantissa in [0.5, 1)
  float m;
  std::memcpy(&m, &bits, 4);
  const bool small = m < 0.707106781186547524f;
  e -= small ? 1 : 0;
  m = small ? (m + m - 1.0f) : (m - 1.0f);
  const float z = m * m;
  float y = 7.0376836292e-2f;
  y = y * m - 1.1514610310e-1f;
  y = y * m + 1.1676998740e-1f;
  y = y * m - 1.2420140846e-1f;
  y = y * m + 1.4249322787e-1f;
  y = y * m - 1.6668057665e-1f;
  y = y * m + 2.0000714765e-1f;
  y = y * m - 2.4999993993e-1f;
  y = y * m + 3.3333331174e-1f;
  y = y * m * z;
  const float fe = static_cast<float>(e);
  y += -2.12194440e-4f * fe;
  y += -0.5f * z;
  float r = m + y;
  r += 0.693359375f * fe;
  return r;
}

/// NF triangular filters over NB bins, stored sparsely. apply(): out[j] = sum_k w_jk p[k].
template <int NF, int NB>
struct sparse_filterbank {
  static constexpr int k_filters = NF;
  static constexpr int k_bins = NB;
  int first[NF] = {};
  int count[NF] = {};
  int offset[NF] = {};
  float weight[2 * NB] = {};  // each bin lies in at most two adjacent triangles
  int n_weights = 0;

  /// Builds the runs from a dense weight function w(j, k).
  template <class W>
  void build(W&& w) noexcept {
    n_weights = 0;
    for (int j = 0; j < NF; ++j) {
      int lo = -1, hi = -1;
      for (int k = 0; k < NB; ++k) {
        if (w(j, k) != 0.0) {
          if (lo < 0) lo = k;
          hi = k;
        }
      }
      if (lo < 0) lo = hi = 0;
      first[j] = lo;
      count[j] = hi - lo + 1;
      offset[j] = n_weights;
      for (int k = lo; k <= hi && n_weights < 2 * NB; ++k) weight[n_weights++] = static_cast<float>(w(j, k));
    }
  }
  void apply(const float* S3GAZE_RESTRICT p, float* S3GAZE_RESTRICT out) const noexcept {
    for (int j = 0; j < NF; ++j) {
      const float* S3GAZE_RESTRICT wj = weight + offset[j];
      const float* S3GAZE_RESTRICT pj = p + first[j];
      float s = 0.0f;
      for (int k = 0; k < count[j]; ++k) s += wj[k] * pj[k];
      out[j] = s;
    }
  }
};

inline double hz_to_mel(double hz) noexcept { return 2595.0 * std::log10(1.0 + hz / 700.0); }
inline double mel_to_hz(double mel) noexcept { return 700.0 * (std::pow(10.0, mel / 2595.0) - 1.0); }

/// python_speech_features get_filterbanks bin edges (NF + 2 of them).
template <int NF>
inline void psf_bins(int nfft, double sample_rate, double lowfreq, double highfreq, int* bins) noexcept {
  const double lo = hz_to_mel(lowfreq), hi = hz_to_mel(highfreq);
  for (int i = 0; i < NF + 2; ++i) {
    // numpy.linspace(lo, hi, NF + 2)
    const double m = (i == NF + 1) ? hi : lo + (hi - lo) * i / (NF + 1);
    bins[i] = static_cast<int>(std::floor((nfft + 1) * mel_to_hz(m) / sample_rate));
  }
}

template <int NF, int NB>
inline void psf_filterbank(sparse_filterbank<NF, NB>& fb, int nfft, double sample_rate,
                           double lowfreq, double highfreq) noexcept {
  int b[NF + 2];
  psf_bins<NF>(nfft, sample_rate, lowfreq, highfreq, b);
  fb.build([&](int j, int i) -> double {
    if (i >= b[j] && i < b[j + 1]) return double(i - b[j]) / double(b[j + 1] - b[j]);
    if (i >= b[j + 1] && i < b[j + 2]) return double(b[j + 2] - i) / double(b[j + 2] - b[j + 1]);
    return 0.0;
  });
}

template <int NF, int NB>
inline void mel_filterbank(sparse_filterbank<NF, NB>& fb, int nfft, double sample_rate,
                           double fmax) noexcept {
  double edge[NF + 2];
  const double top = hz_to_mel(fmax);
  for (int m = 0; m < NF + 2; ++m) edge[m] = mel_to_hz(top * m / (NF + 1));
  fb.build([&](int j, int k) -> double {
    const double f = k * sample_rate / nfft;
    const double up = (f - edge[j]) / (edge[j + 1] - edge[j]);
    const double down = (edge[j + 2] - f) / (edge[j + 2] - edge[j + 1]);
    const double w = up < down ? up : down;
    return w > 0.0 ? w : 0.0;
  });
}

}  // namespace s3gaze::audio
