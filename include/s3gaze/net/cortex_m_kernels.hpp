// SPDX-License-Identifier: MIT
// net/cortex_m_kernels.hpp: net::cortex_m_kernels, a kernel policy for single-issue FPUs
// without SIMD (Cortex-M4F/M7: FPv4-SP/FPv5), the embedded configuration's default
// (pipeline/embedded_config.hpp).
//
// scalar_kernels' mat-vec walks the columns and updates every row in memory (load, multiply,
// add, store per weight). Here the rows are taken 16 at a time and their sums live in FPU
// registers (Cortex-M7 FPv5-D16: 32 single-precision registers) across the whole column loop,
// so a weight costs one load, one multiply, one add, and y is written once. The additions per
// row run in exactly scalar_kernels' order (init, then columns 0..n1-1 of W1, then 0..n2-1 of
// W2; one multiply and one add each, nothing fused under -ffp-contract=off), so the results are
// bit-identical to scalar_kernels on every target (tests/embedded/test_embedded_config.cpp
// checks it). Everything else (cells, activations) is scalar_kernels'. Plain C++, portable: it
// runs on hosts too. There, net::attention's streaming path vectorises with xsimd for any
// kernels but scalar_kernels; a host build with S3GAZE_NET_NO_SIMD computes exactly what the
// Cortex-M7 computes (up to the C maths library), which the image's host reference uses.
#pragma once

#include <cstddef>

#include "../config.hpp"
#include "simd/kernels.hpp"

namespace s3gaze::net {

struct cortex_m_kernels : scalar_kernels {
  static constexpr const char* k_name = "cortex_m";
  /// Rows summed in registers at once (Rows is always a multiple of k_pad = 16).
  static constexpr std::size_t k_block = 16;

  template <class S, std::size_t Rows, bool Rev = false>
  static void gemv2(float* y, const float* init, const typename S::type* w1, const float* x1,
                    std::size_t n1, const typename S::type* w2, const float* x2,
                    std::size_t n2) noexcept {
    static_assert(Rows % k_block == 0, "weight rows are padded to a multiple of 16");
    for (std::size_t r0 = 0; r0 < Rows; r0 += k_block) {
      float a[k_block];
      for (std::size_t k = 0; k < k_block; ++k) a[k] = init ? init[r0 + k] : 0.0f;
      columns<S, Rows>(a, w1 + r0, x1, n1);
      columns<S, Rows>(a, w2 + r0, x2, n2);
      for (std::size_t k = 0; k < k_block; ++k) y[r0 + k] = a[k];
    }
  }

  /// As scalar_kernels::gemm (frame by frame), through this gemv2.
  template <class S, std::size_t Rows>
  static void gemm(float* y, const float* b, const typename S::type* w, const float* x,
                   std::size_t xs, std::size_t in, std::size_t frames) noexcept {
    for (std::size_t f = 0; f < frames; ++f)
      gemv2<S, Rows>(y + f * Rows, b, w, x + f * xs, in, nullptr, nullptr, 0);
  }

 private:
  // a[k] += W[j * Rows + k] x[j] for j < n, k < 16 (w points at the block's first row).
  template <class S, std::size_t Rows>
  static S3GAZE_FORCE_INLINE void columns(float* a, const typename S::type* w, const float* x,
                                          std::size_t n) noexcept {
    float a0 = a[0], a1 = a[1], a2 = a[2], a3 = a[3], a4 = a[4], a5 = a[5], a6 = a[6], a7 = a[7];
    float a8 = a[8], a9 = a[9], a10 = a[10], a11 = a[11], a12 = a[12], a13 = a[13], a14 = a[14], a15 = a[15];
    for (std::size_t j = 0; j < n; ++j, w += Rows) {
      const float xj = x[j];
      a0 += widen<S>(w, 0) * xj;
      a1 += widen<S>(w, 1) * xj;
      a2 += widen<S>(w, 2) * xj;
      a3 += widen<S>(w, 3) * xj;
      a4 += widen<S>(w, 4) * xj;
      a5 += widen<S>(w, 5) * xj;
      a6 += widen<S>(w, 6) * xj;
      a7 += widen<S>(w, 7) * xj;
      a8 += widen<S>(w, 8) * xj;
      a9 += widen<S>(w, 9) * xj;
      a10 += widen<S>(w, 10) * xj;
      a11 += widen<S>(w, 11) * xj;
      a12 += widen<S>(w, 12) * xj;
      a13 += widen<S>(w, 13) * xj;
      a14 += widen<S>(w, 14) * xj;
      a15 += widen<S>(w, 15) * xj;
    }
    a[0] = a0; a[1] = a1; a[2] = a2; a[3] = a3; a[4] = a4; a[5] = a5; a[6] = a6; a[7] = a7;
    a[8] = a8; a[9] = a9; a[10] = a10; a[11] = a11; a[12] = a12; a[13] = a13; a[14] = a14; a[15] = a15;
  }
};

}  // namespace s3gaze::net
