// SPDX-License-Identifier: MIT
// audio/fft.hpp: a real-input FFT of compile-time size N (power of two, >= 128).
//
// real_fft<N>::forward(x, re, im) computes X[k] = sum_n x[n] e^{-2 pi i k n / N} for
// k = 0..N/2 (N/2 + 1 bins). It packs the real input into a complex sequence of M = N/2
// points z[n] = x[2n] + i x[2n+1] (forward_eo() takes the even and odd samples directly, so
// callers that build their input can skip the deinterleave), runs an iterative radix-2
// decimation-in-time complex FFT on split (re[], im[]) arrays, then splits the result with
// X[k] = (Z[k] + Z*[M-k])/2 - i/2 e^{-2 pi i k/N} (Z[k] - Z*[M-k]).
// Vectorisation (detail::f8 of dsp.hpp, 8 lanes): the bit-reversed load and the first three
// stages run as one radix-8 pass vectorised over the bit-reversed index (the scatter back is
// an 8x8 transpose on AVX, scalar stores elsewhere); the later stages run two per pass
// over the data (stage m then 2m on each group of 4m points) and, like the split, 8 bins at
// a time; power() squares straight out of the split. Each output element sees exactly the operations of the scalar radix-2
// algorithm in the same order, so the bits do not depend on the target (checked: x86
// AVX-512, SSE2 and aarch64 give identical output).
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
#include "dsp.hpp"
#if defined(S3GAZE_DISPATCH) && S3GAZE_DISPATCH
#include "../net/simd/dispatch.hpp"
#endif

namespace s3gaze::audio {

template <int N>
class real_fft {
  static_assert(N >= 128 && (N & (N - 1)) == 0, "real_fft size must be a power of two >= 128");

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
    for (int n = 0; n < k_half; ++n) {
      m_xe[n] = x[2 * n];
      m_xo[n] = x[2 * n + 1];
    }
    forward_eo(m_xe, m_xo, re, im);
  }

  /// The same transform with the input given as its even and odd samples:
  /// xe[n] = x[2n], xo[n] = x[2n + 1], n = 0..N/2 - 1 (N/2 floats each; xe, xo may be the
  /// object's own buffers only through forward()).
  void forward_eo(const float* S3GAZE_RESTRICT xe, const float* S3GAZE_RESTRICT xo,
                  float* S3GAZE_RESTRICT re, float* S3GAZE_RESTRICT im) noexcept {
#if defined(S3GAZE_DISPATCH) && S3GAZE_DISPATCH
    if constexpr (N == 256 || N == 512) {
      // The active table's copy of this code compiled for the CPU's instruction set: it runs
      // on this object (the same data members in every table) and gives the same bits.
      dispatch::table().fft_forward_eo[N == 512](this, xe, xo, re, im);
      return;
    }
#endif
    forward_eo_local(xe, xo, re, im);
  }
  /// forward_eo() compiled for this translation unit's instruction set (no dispatch).
  void forward_eo_local(const float* S3GAZE_RESTRICT xe, const float* S3GAZE_RESTRICT xo,
                        float* S3GAZE_RESTRICT re, float* S3GAZE_RESTRICT im) noexcept {
    first_stages(xe, xo);
    stages<8>(m_zr, m_zi);
    split<false>(re, im, 1.0f);
  }

 private:
  // Bit-reversed load fused with the first three radix-2 stages, into m_zr/m_zi.
  S3GAZE_FORCE_INLINE void first_stages(const float* S3GAZE_RESTRICT xe, const float* S3GAZE_RESTRICT xo) noexcept {
    float* S3GAZE_RESTRICT zr = m_zr;
    float* S3GAZE_RESTRICT zi = m_zi;
    // Bit-reversed load (z[m] = xe[rev(m)] + i xo[rev(m)]) fused with the first three
    // stages (m = 1, 2: radix-4 with twiddles 1 and -i; m = 4: twiddles e^{-2 pi i j/8}).
    // With M = N/2 complex points, group G = 8 q of the first radix-8 pass reads z at
    // rev(G + r) = n0 + rev(r) M/8 for n0 = rev(G) = 0..M/8 - 1, r = 0..7; n0 runs
    // contiguously, so the arithmetic is vectorised over n0 and the results are scattered
    // to G = rev(n0) (rev is an involution). Per element the operations are exactly those
    // of the scalar radix-2 stages (same order, same twiddles), so the bits are unchanged.
    using detail::f8;
    using detail::f8_load;
    using detail::f8_store;
    constexpr int q8 = k_half / 8;  // M/8
    const float w1r = m_tw_re[5], w1i = m_tw_im[5];  // e^{-i pi/4}
    const float w2r = m_tw_re[6], w2i = m_tw_im[6];  // e^{-i pi/2} (cos rounds to ~-4e-8)
    const float w3r = m_tw_re[7], w3i = m_tw_im[7];  // e^{-3i pi/4}
    for (int n0 = 0; n0 < q8; n0 += 8) {
      // Radix-4 on the quadruple at offsets (0, 4 q8, 2 q8, 6 q8) -> a0..a3 (z[G..G+3]) and at
      // (q8, 5 q8, 3 q8, 7 q8) -> b0..b3 (z[G+4..G+7]).
      f8 r[2][4][2];  // [quad][output j][re, im]
      for (int h = 0; h < 2; ++h) {
        const int o = h * q8 + n0;
        const f8 Ar = f8_load(xe + o), Ai = f8_load(xo + o);
        const f8 Br = f8_load(xe + o + 4 * q8), Bi = f8_load(xo + o + 4 * q8);
        const f8 Cr = f8_load(xe + o + 2 * q8), Ci = f8_load(xo + o + 2 * q8);
        const f8 Dr = f8_load(xe + o + 6 * q8), Di = f8_load(xo + o + 6 * q8);
        const f8 a0r = Ar + Br, a0i = Ai + Bi;
        const f8 a1r = Ar - Br, a1i = Ai - Bi;
        const f8 b0r = Cr + Dr, b0i = Ci + Di;
        const f8 b1r = Cr - Dr, b1i = Ci - Di;
        r[h][0][0] = a0r + b0r;
        r[h][0][1] = a0i + b0i;
        r[h][2][0] = a0r - b0r;
        r[h][2][1] = a0i - b0i;
        // b1 * (-i) = (b1i, -b1r)
        r[h][1][0] = a1r + b1i;
        r[h][1][1] = a1i - b1r;
        r[h][3][0] = a1r - b1i;
        r[h][3][1] = a1i + b1r;
      }
      // Stage m = 4: z[G + j] = a_j + w_j b_j, z[G + 4 + j] = a_j - w_j b_j.
      f8 tre[8], tim[8];  // [j][lane = n0 offset]
      const float wr_[4] = {m_tw_re[4], w1r, w2r, w3r};
      const float wi_[4] = {m_tw_im[4], w1i, w2i, w3i};
      for (int j = 0; j < 4; ++j) {
        const f8 br = r[1][j][0], bi = r[1][j][1];
        const f8 tr = br * wr_[j] - bi * wi_[j];
        const f8 ti = br * wi_[j] + bi * wr_[j];
        const f8 xr = r[0][j][0], xi = r[0][j][1];
        tre[j] = xr + tr;
        tim[j] = xi + ti;
        tre[4 + j] = xr - tr;
        tim[4 + j] = xi - ti;
      }
      int g[8];
      for (int l = 0; l < 8; ++l) g[l] = m_rev[n0 + l];
      detail::transpose8_store(tre, zr, g);  // zr[g_l + j] = tre[j][l]
      detail::transpose8_store(tim, zi, g);
    }
  }

 public:
  /// Power spectrum: out[k] = (re^2 + im^2) * scale for k = 0..N/2.
  void power(const float* S3GAZE_RESTRICT x, float* S3GAZE_RESTRICT out, float scale) noexcept {
    for (int n = 0; n < k_half; ++n) {
      m_xe[n] = x[2 * n];
      m_xo[n] = x[2 * n + 1];
    }
    power_eo(m_xe, m_xo, out, scale);
  }
  /// power() with the input as even/odd samples (see forward_eo).
  void power_eo(const float* S3GAZE_RESTRICT xe, const float* S3GAZE_RESTRICT xo,
                float* S3GAZE_RESTRICT out, float scale) noexcept {
#if defined(S3GAZE_DISPATCH) && S3GAZE_DISPATCH
    if constexpr (N == 256 || N == 512) {
      dispatch::table().fft_power_eo[N == 512](this, xe, xo, out, scale);
      return;
    }
#endif
    power_eo_local(xe, xo, out, scale);
  }
  /// power_eo() compiled for this translation unit's instruction set (no dispatch).
  void power_eo_local(const float* S3GAZE_RESTRICT xe, const float* S3GAZE_RESTRICT xo,
                      float* S3GAZE_RESTRICT out, float scale) noexcept {
    first_stages(xe, xo);
    stages<8>(m_zr, m_zi);
    split<true>(out, nullptr, scale);  // (re^2 + im^2) * scale straight from the split
  }

 private:
#if S3GAZE_AUDIO_VECTOR_EXT && defined(__AVX512F__)
  typedef float f16 __attribute__((vector_size(64)));
  static constexpr int k_wide = 16;
#else
  typedef detail::f8 f16;  // unused
  static constexpr int k_wide = 8;
#endif
  template <int L, int = 0>
  struct lanes {
    using type = detail::f8;
  };
  template <int D>
  struct lanes<16, D> {
    using type = f16;
  };
  // Lanes p[L-1], ..., p[0].
  template <class V>
  static S3GAZE_FORCE_INLINE V load_rev(const float* p) noexcept {
#if S3GAZE_AUDIO_VECTOR_EXT && defined(__AVX512F__)
    if constexpr (sizeof(V) == 64) {
      V v;
      std::memcpy(&v, p, sizeof v);
      return __builtin_shufflevector(v, v, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
    } else
#endif
    {
      return detail::f8_load_rev(p);
    }
  }
  // The radix-2 stages m = M, 2M, ... < N/2, two at a time: one pass over each group of 4M
  // points does stage M on its two halves and then stage 2M on the results (the operations
  // of the two separate passes, per element, in the same order; half the loads and stores).
  template <int M>
  S3GAZE_FORCE_INLINE void stages(float* S3GAZE_RESTRICT zr, float* S3GAZE_RESTRICT zi) noexcept {
    // Lanes per operation: 16 on AVX-512 where the stage allows it (the same operations
    // per element, so the same bits as 8 lanes), else 8.
    constexpr int L = (M % k_wide == 0) ? k_wide : 8;
    using V = typename lanes<L>::type;
    auto ld = [](const float* p) noexcept { V v; std::memcpy(&v, p, sizeof v); return v; };
    auto st = [](float* p, const V& v) noexcept { std::memcpy(p, &v, sizeof v); };
    if constexpr (2 * M < k_half) {
      const float* S3GAZE_RESTRICT w1r = m_tw_re + M;
      const float* S3GAZE_RESTRICT w1i = m_tw_im + M;
      const float* S3GAZE_RESTRICT w2r = m_tw_re + 2 * M;
      const float* S3GAZE_RESTRICT w2i = m_tw_im + 2 * M;
      for (int g = 0; g < k_half; g += 4 * M) {
        for (int j = 0; j < M; j += L) {
          const int a = g + j, b = a + M, c = a + 2 * M, d = a + 3 * M;
          const V wR = ld(w1r + j), wI = ld(w1i + j);
          // stage M: (a, b) and (c, d) with twiddle w1[j]
          V Ar, Ai, Br, Bi, Cr, Ci, Dr, Di;
          {
            const V bR = ld(zr + b), bI = ld(zi + b);
            const V tr = bR * wR - bI * wI;
            const V ti = bR * wI + bI * wR;
            const V xr = ld(zr + a), xi = ld(zi + a);
            Ar = xr + tr;
            Ai = xi + ti;
            Br = xr - tr;
            Bi = xi - ti;
          }
          {
            const V bR = ld(zr + d), bI = ld(zi + d);
            const V tr = bR * wR - bI * wI;
            const V ti = bR * wI + bI * wR;
            const V xr = ld(zr + c), xi = ld(zi + c);
            Cr = xr + tr;
            Ci = xi + ti;
            Dr = xr - tr;
            Di = xi - ti;
          }
          // stage 2M: (a, c) with twiddle w2[j], (b, d) with w2[M + j]
          {
            const V vR = ld(w2r + j), vI = ld(w2i + j);
            const V tr = Cr * vR - Ci * vI;
            const V ti = Cr * vI + Ci * vR;
            st(zr + a, Ar + tr);
            st(zi + a, Ai + ti);
            st(zr + c, Ar - tr);
            st(zi + c, Ai - ti);
          }
          {
            const V vR = ld(w2r + M + j), vI = ld(w2i + M + j);
            const V tr = Dr * vR - Di * vI;
            const V ti = Dr * vI + Di * vR;
            st(zr + b, Br + tr);
            st(zi + b, Bi + ti);
            st(zr + d, Br - tr);
            st(zi + d, Bi - ti);
          }
        }
      }
      stages<4 * M>(zr, zi);
    } else if constexpr (M < k_half) {
      const float* S3GAZE_RESTRICT wr = m_tw_re + M;
      const float* S3GAZE_RESTRICT wi = m_tw_im + M;
      for (int g = 0; g < k_half; g += 2 * M) {
        float* S3GAZE_RESTRICT ar = zr + g;
        float* S3GAZE_RESTRICT ai = zi + g;
        float* S3GAZE_RESTRICT br = zr + g + M;
        float* S3GAZE_RESTRICT bi = zi + g + M;
        for (int j = 0; j < M; j += L) {
          const V bR = ld(br + j), bI = ld(bi + j);
          const V wR = ld(wr + j), wI = ld(wi + j);
          const V tr = bR * wR - bI * wI;
          const V ti = bR * wI + bI * wR;
          const V xr = ld(ar + j), xi = ld(ai + j);
          st(ar + j, xr + tr);
          st(ai + j, xi + ti);
          st(br + j, xr - tr);
          st(bi + j, xi - ti);
        }
      }
    }
  }

  // Split into the spectrum of the real sequence: re/im (o0, o1), or with Power the power
  // spectrum (re^2 + im^2) * scale into o0.
  template <bool Power>
  S3GAZE_FORCE_INLINE void split(float* S3GAZE_RESTRICT o0, float* S3GAZE_RESTRICT o1, float scale) noexcept {
    using detail::f8;
    using detail::f8_load;
    using detail::f8_store;
    const float* S3GAZE_RESTRICT zr = m_zr;
    const float* S3GAZE_RESTRICT zi = m_zi;
    auto put = [&](int k, float re, float im) {
      if constexpr (Power) {
        o0[k] = (re * re + im * im) * scale;
      } else {
        o0[k] = re;
        o1[k] = im;
      }
    };
    put(0, zr[0] + zi[0], 0.0f);
    put(k_half, zr[0] - zi[0], 0.0f);
    int k = 1;
    // The scalar loop below, L bins at once (same operations): 16 on AVX-512, then 8.
    auto block = [&](auto lanes_tag, int k0) {
      using V = typename decltype(lanes_tag)::type;
      constexpr int L = sizeof(V) / sizeof(float);
      auto ld = [](const float* p) noexcept { V v; std::memcpy(&v, p, sizeof v); return v; };
      auto st = [](float* p, const V& v) noexcept { std::memcpy(p, &v, sizeof v); };
      const V pr = ld(zr + k0), pi = ld(zi + k0);
      const V qr = load_rev<V>(zr + k_half - k0 - (L - 1));
      const V qi = load_rev<V>(zi + k_half - k0 - (L - 1)) * -1.0f;  // exact negation
      const V er = 0.5f * (pr + qr), ei = 0.5f * (pi + qi);
      const V dr = 0.5f * (pr - qr), di = 0.5f * (pi - qi);
      const V sr = ld(m_sp_re + k0), si = ld(m_sp_im + k0);
      const V wdr = sr * dr - si * di;
      const V wdi = sr * di + si * dr;
      const V re = er + wdi, im = ei - wdr;
      if constexpr (Power) {
        st(o0 + k0, (re * re + im * im) * scale);
      } else {
        st(o0 + k0, re);
        st(o1 + k0, im);
      }
    };
    if constexpr (k_wide == 16)
      for (; k + 16 <= k_half; k += 16) block(lanes<16>{}, k);
    for (; k + 8 <= k_half; k += 8) block(lanes<8>{}, k);
    for (; k < k_half; ++k) {
      const float pr = zr[k], pi = zi[k];
      const float qr = zr[k_half - k], qi = -zi[k_half - k];  // conj(Z[N/2-k])
      const float er = 0.5f * (pr + qr), ei = 0.5f * (pi + qi);
      const float dr = 0.5f * (pr - qr), di = 0.5f * (pi - qi);
      // odd part: -i * w * d
      const float wdr = m_sp_re[k] * dr - m_sp_im[k] * di;
      const float wdi = m_sp_re[k] * di + m_sp_im[k] * dr;
      put(k, er + wdi, ei - wdr);
    }
  }

  alignas(64) float m_xe[k_half];
  alignas(64) float m_xo[k_half];
  alignas(64) float m_zr[k_half];
  alignas(64) float m_zi[k_half];
  alignas(64) float m_tw_re[k_half];
  alignas(64) float m_tw_im[k_half];
  float m_sp_re[k_half + 1];
  float m_sp_im[k_half + 1];
  std::uint16_t m_rev[k_half];
};

}  // namespace s3gaze::audio
