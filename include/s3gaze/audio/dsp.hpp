// SPDX-License-Identifier: MIT
// audio/dsp.hpp: small deterministic DSP building blocks used by the feature extractor.
//
// - det_logf(x): natural log in float, a branch-free port of Cephes logf (S. Moshier):
//   x = m 2^e with m in [sqrt(1/2), sqrt(2)), ln x = e ln 2 + ln(1 + f) by a degree-9
//   polynomial. Max error ~2 ulp for normal positive x; the same bits on every platform
//   (no libm call), and it vectorises over arrays. Not defined for x <= 0, NaN or denormals.
// - detail::f8, sum8(), dot8(): eight-lane float arithmetic (GCC/Clang vector extensions,
//   one AVX or two SSE/NEON registers, plain arrays elsewhere) for reductions that vectorise
//   without -ffast-math: lane l accumulates elements l, l + 8, ..., then a fixed tree adds
//   the lanes. Same bits on every target.
// - sparse_filterbank<NF, NB>: NF triangular filters over NB spectrum bins stored as
//   (first bin, weights) runs, padded to whole 8-lane blocks; apply3() sums three spectra
//   over the same weights in one pass.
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

// S3GAZE_AUDIO_SCALAR forces the plain-array f8 (no vector extensions, no intrinsics).
#if (defined(__GNUC__) || defined(__clang__)) && !defined(S3GAZE_AUDIO_SCALAR)
#define S3GAZE_AUDIO_VECTOR_EXT 1
#else
#define S3GAZE_AUDIO_VECTOR_EXT 0
#endif
#if S3GAZE_AUDIO_VECTOR_EXT && defined(__AVX__)
#include <immintrin.h>
#endif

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

/// out[i] = det_logf(x[i] > lo ? x[i] : floor) for i < n: the same operations as det_logf
/// lane by lane (8 at a time with GCC/Clang vector extensions), so the same bits.
inline void det_logf_clamped(const float* S3GAZE_RESTRICT x, float lo, float floor, float* S3GAZE_RESTRICT out,
                             int n) noexcept {
  int i = 0;
#if S3GAZE_AUDIO_VECTOR_EXT
  typedef float v8f __attribute__((vector_size(32)));
  typedef std::int32_t v8i __attribute__((vector_size(32)));
  for (; i + 8 <= n; i += 8) {
    v8f v;
    std::memcpy(&v, x + i, sizeof v);
    const v8f fl = v8f{} + floor;
    v = v > lo ? v : fl;
    v8i bits;
    std::memcpy(&bits, &v, sizeof bits);
    v8i e = ((bits >> 23) & 0xff) - 126;
    bits = (bits & 0x007fffff) | 0x3f000000;  // mantissa in [0.5, 1)
    v8f m;
    std::memcpy(&m, &bits, sizeof m);
    const v8i small = m < 0.707106781186547524f;  // -1 where true
    e = e + small;
    m = small ? (m + m - 1.0f) : (m - 1.0f);
    const v8f z = m * m;
    v8f y = v8f{} + 7.0376836292e-2f;
    y = y * m - 1.1514610310e-1f;
    y = y * m + 1.1676998740e-1f;
    y = y * m - 1.2420140846e-1f;
    y = y * m + 1.4249322787e-1f;
    y = y * m - 1.6668057665e-1f;
    y = y * m + 2.0000714765e-1f;
    y = y * m - 2.4999993993e-1f;
    y = y * m + 3.3333331174e-1f;
    y = y * m * z;
    const v8f fe = __builtin_convertvector(e, v8f);
    y += -2.12194440e-4f * fe;
    y += -0.5f * z;
    v8f r = m + y;
    r += 0.693359375f * fe;
    std::memcpy(out + i, &r, sizeof r);
  }
#endif
  for (; i < n; ++i) out[i] = det_logf(x[i] > lo ? x[i] : floor);
}

namespace detail {
// f8: eight floats operated on lane by lane: one AVX register (GCC/Clang vector extension)
// when AVX is enabled, two SSE/NEON registers otherwise, a plain array on targets without a
// vector unit (or other compilers). Every lane does the same IEEE operations in the same
// order on every target, so results are bit-identical across platforms (the build has
// -ffp-contract=off). Only operator+, -, * (with f8 or a float) and read-only [] are used.
#if S3GAZE_AUDIO_VECTOR_EXT && defined(__AVX__)
typedef float f8 __attribute__((vector_size(32)));
S3GAZE_FORCE_INLINE f8 f8_max(f8 a, f8 b) noexcept { return a > b ? a : b; }
#elif S3GAZE_AUDIO_VECTOR_EXT && (defined(__SSE2__) || defined(__ARM_NEON) || defined(__aarch64__))
typedef float f4_ __attribute__((vector_size(16)));
struct f8 {
  f4_ lo, hi;
  float operator[](int i) const noexcept { return i < 4 ? lo[i] : hi[i - 4]; }
  friend S3GAZE_FORCE_INLINE f8 operator+(f8 a, f8 b) noexcept { return {a.lo + b.lo, a.hi + b.hi}; }
  friend S3GAZE_FORCE_INLINE f8 operator-(f8 a, f8 b) noexcept { return {a.lo - b.lo, a.hi - b.hi}; }
  friend S3GAZE_FORCE_INLINE f8 operator*(f8 a, f8 b) noexcept { return {a.lo * b.lo, a.hi * b.hi}; }
  friend S3GAZE_FORCE_INLINE f8 operator-(f8 a, float b) noexcept { return {a.lo - b, a.hi - b}; }
  friend S3GAZE_FORCE_INLINE f8 operator*(f8 a, float b) noexcept { return {a.lo * b, a.hi * b}; }
  friend S3GAZE_FORCE_INLINE f8 operator*(float b, f8 a) noexcept { return {b * a.lo, b * a.hi}; }
};
S3GAZE_FORCE_INLINE f8 f8_max(f8 a, f8 b) noexcept {
  return {a.lo > b.lo ? a.lo : b.lo, a.hi > b.hi ? a.hi : b.hi};
}
#else
struct f8 {
  float v[8];
  float operator[](int i) const noexcept { return v[i]; }
  friend f8 operator+(f8 a, const f8& b) noexcept { for (int i = 0; i < 8; ++i) a.v[i] += b.v[i]; return a; }
  friend f8 operator-(f8 a, const f8& b) noexcept { for (int i = 0; i < 8; ++i) a.v[i] -= b.v[i]; return a; }
  friend f8 operator*(f8 a, const f8& b) noexcept { for (int i = 0; i < 8; ++i) a.v[i] *= b.v[i]; return a; }
  friend f8 operator-(f8 a, float b) noexcept { for (int i = 0; i < 8; ++i) a.v[i] -= b; return a; }
  friend f8 operator*(f8 a, float b) noexcept { for (int i = 0; i < 8; ++i) a.v[i] *= b; return a; }
  friend f8 operator*(float b, f8 a) noexcept { for (int i = 0; i < 8; ++i) a.v[i] = b * a.v[i]; return a; }
};
inline f8 f8_max(f8 a, const f8& b) noexcept {
  for (int i = 0; i < 8; ++i) a.v[i] = a.v[i] > b.v[i] ? a.v[i] : b.v[i];
  return a;
}
#endif
S3GAZE_FORCE_INLINE f8 f8_load(const float* p) noexcept {
  f8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
S3GAZE_FORCE_INLINE void f8_store(float* p, const f8& v) noexcept { std::memcpy(p, &v, sizeof v); }
S3GAZE_FORCE_INLINE f8 f8_zero() noexcept {
  f8 v;
  std::memset(&v, 0, sizeof v);
  return v;
}
/// Lanes p[7], p[6], ..., p[0].
S3GAZE_FORCE_INLINE f8 f8_load_rev(const float* p) noexcept {
  f8 v;
#if S3GAZE_AUDIO_VECTOR_EXT && defined(__AVX__)
  __m256 x = _mm256_permute_ps(_mm256_loadu_ps(p), 0x1B);  // reverse within 128-bit halves
  x = _mm256_permute2f128_ps(x, x, 0x01);                  // swap the halves
  std::memcpy(&v, &x, sizeof v);
#else
  float t[8];
  for (int l = 0; l < 8; ++l) t[l] = p[7 - l];
  std::memcpy(&v, t, sizeof v);
#endif
  return v;
}

/// Sum of the 8 lanes in a fixed tree order: ((a0 + a4) + (a2 + a6)) + ((a1 + a5) + (a3 + a7)).
S3GAZE_FORCE_INLINE float hsum8(const f8& a) noexcept {
#if S3GAZE_AUDIO_VECTOR_EXT && defined(__AVX__)
  __m256 v;
  std::memcpy(&v, &a, sizeof v);
  const __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));  // a_i + a_{i+4}
  const __m128 t = _mm_add_ps(s, _mm_movehl_ps(s, s));  // (s0 + s2, s1 + s3)
  return _mm_cvtss_f32(_mm_add_ss(t, _mm_shuffle_ps(t, t, 1)));
#else
  return ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]));
#endif
}

/// Transposes 8 rows of 8 floats: out[l][j] = in[j][l] (rows of out written to out + l * stride).
S3GAZE_FORCE_INLINE void transpose8_store(const f8* in, float* out0, const int* offsets) noexcept {
#if S3GAZE_AUDIO_VECTOR_EXT && defined(__AVX__)
  __m256 r[8];
  std::memcpy(r, in, sizeof r);
  const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
  const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
  const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
  const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
  const __m256 u0 = _mm256_shuffle_ps(t0, t2, 0x44), u1 = _mm256_shuffle_ps(t0, t2, 0xEE);
  const __m256 u2 = _mm256_shuffle_ps(t1, t3, 0x44), u3 = _mm256_shuffle_ps(t1, t3, 0xEE);
  const __m256 u4 = _mm256_shuffle_ps(t4, t6, 0x44), u5 = _mm256_shuffle_ps(t4, t6, 0xEE);
  const __m256 u6 = _mm256_shuffle_ps(t5, t7, 0x44), u7 = _mm256_shuffle_ps(t5, t7, 0xEE);
  _mm256_storeu_ps(out0 + offsets[0], _mm256_permute2f128_ps(u0, u4, 0x20));
  _mm256_storeu_ps(out0 + offsets[1], _mm256_permute2f128_ps(u1, u5, 0x20));
  _mm256_storeu_ps(out0 + offsets[2], _mm256_permute2f128_ps(u2, u6, 0x20));
  _mm256_storeu_ps(out0 + offsets[3], _mm256_permute2f128_ps(u3, u7, 0x20));
  _mm256_storeu_ps(out0 + offsets[4], _mm256_permute2f128_ps(u0, u4, 0x31));
  _mm256_storeu_ps(out0 + offsets[5], _mm256_permute2f128_ps(u1, u5, 0x31));
  _mm256_storeu_ps(out0 + offsets[6], _mm256_permute2f128_ps(u2, u6, 0x31));
  _mm256_storeu_ps(out0 + offsets[7], _mm256_permute2f128_ps(u3, u7, 0x31));
#else
  for (int l = 0; l < 8; ++l)
    for (int j = 0; j < 8; ++j) out0[offsets[l] + j] = in[j][l];
#endif
}
}  // namespace detail

/// sum_i x[i] over n floats, accumulated in 8 interleaved lanes (lane l takes i = l mod 8)
/// then summed by hsum8: vectorised without -ffast-math, deterministic.
inline float sum8(const float* S3GAZE_RESTRICT x, int n) noexcept {
  detail::f8 acc = detail::f8_zero();
  int i = 0;
  for (; i + 8 <= n; i += 8) acc = acc + detail::f8_load(x + i);
  if (i < n) {
    float t[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    for (int l = 0; i + l < n; ++l) t[l] = x[i + l];
    acc = acc + detail::f8_load(t);
  }
  return detail::hsum8(acc);
}

/// sum_i a[i] b[i] over n floats, the same lane order as sum8.
inline float dot8(const float* S3GAZE_RESTRICT a, const float* S3GAZE_RESTRICT b, int n) noexcept {
  detail::f8 acc = detail::f8_zero();
  int i = 0;
  for (; i + 8 <= n; i += 8) acc = acc + detail::f8_load(a + i) * detail::f8_load(b + i);
  if (i < n) {
    float t[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    for (int l = 0; i + l < n; ++l) t[l] = a[i + l] * b[i + l];
    acc = acc + detail::f8_load(t);
  }
  return detail::hsum8(acc);
}

/// NF triangular filters over NB bins, stored sparsely. apply(): out[j] = sum_k w_jk p[k].
/// Each filter's run of weights is padded with zero weights to a multiple of 8 bins (extended
/// downwards when it would pass bin NB - 1), so the sums run in whole 8-lane blocks: lane l
/// of filter j accumulates the bins first_j + l + 8i, and the lanes are summed by hsum8.
/// Zero weights add exact zeros: the result depends only on the order, which is fixed.
template <int NF, int NB>
struct sparse_filterbank {
  static_assert(NB >= 8, "sparse_filterbank needs at least 8 bins");
  static constexpr int k_filters = NF;
  static constexpr int k_bins = NB;
  int first[NF] = {};
  int count[NF] = {};   ///< padded run length (multiple of 8)
  int offset[NF] = {};
  alignas(32) float weight[2 * NB + 8 * NF] = {};  // each bin lies in at most two adjacent triangles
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
      int n = (hi - lo + 1 + 7) / 8 * 8;
      if (n > NB) n = NB / 8 * 8;
      if (lo + n > NB) lo = NB - n;
      first[j] = lo;
      count[j] = n;
      offset[j] = n_weights;
      for (int k = lo; k < lo + n && n_weights < 2 * NB + 8 * NF; ++k) {
        const double v = w(j, k);
        weight[n_weights++] = static_cast<float>(v > 0.0 || v < 0.0 ? v : 0.0);
      }
    }
  }
  void apply(const float* S3GAZE_RESTRICT p, float* S3GAZE_RESTRICT out) const noexcept {
    for (int j = 0; j < NF; ++j) {
      const float* S3GAZE_RESTRICT wj = weight + offset[j];
      const float* S3GAZE_RESTRICT pj = p + first[j];
      detail::f8 acc = detail::f8_zero();
      for (int k = 0; k < count[j]; k += 8) acc = acc + detail::f8_load(wj + k) * detail::f8_load(pj + k);
      out[j] = detail::hsum8(acc);
    }
  }
  /// Three filterbank sums over the same weights in one pass (same order as apply()).
  void apply3(const float* S3GAZE_RESTRICT p, const float* S3GAZE_RESTRICT q,
              const float* S3GAZE_RESTRICT r, float* S3GAZE_RESTRICT op,
              float* S3GAZE_RESTRICT oq, float* S3GAZE_RESTRICT orr) const noexcept {
    for (int j = 0; j < NF; ++j) {
      const float* S3GAZE_RESTRICT wj = weight + offset[j];
      const int f = first[j];
      detail::f8 a = detail::f8_zero(), b = a, c = a;
      for (int k = 0; k < count[j]; k += 8) {
        const detail::f8 w = detail::f8_load(wj + k);
        a = a + w * detail::f8_load(p + f + k);
        b = b + w * detail::f8_load(q + f + k);
        c = c + w * detail::f8_load(r + f + k);
      }
      op[j] = detail::hsum8(a);
      oq[j] = detail::hsum8(b);
      orr[j] = detail::hsum8(c);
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
