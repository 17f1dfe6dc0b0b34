// net/simd/kernels.hpp: the numeric kernels of the net runtime, as two interchangeable policies.
//
//   scalar_kernels  plain C++ loops, one multiply and one add per weight (the project builds with
//                   -ffp-contract=off, so nothing is fused). The reference every SIMD path is
//                   tested against.
//   simd_kernels    hand-written xsimd 8.1 code for the compile-time architecture
//                   (simd::arch: AVX-512, AVX2+FMA, NEON, or SSE), explicit fused multiply-adds.
//
// Weight layout (what export_weights.py writes and io::load_net_weights packs): a matrix with
// Rows outputs (Rows a multiple of k_pad, gate blocks each padded) and N inputs is stored
// column-major, W[j * Rows + r] = weight from input j to output r. A mat-vec is then a sequence
// of "broadcast x[j], multiply-add one contiguous column": no horizontal sums, the accumulators
// stay in registers, and padded rows (zero weights) give exact zeros.
//
// The two policies agree within float rounding (the tests allow 2e-6 absolute on outputs of
// magnitude <= 1 after 500 recurrent frames; measured values are in tests/net/test_kernels.cpp).
#pragma once

#include <cstddef>

#include "../activations.hpp"
#include "arch.hpp"

// GCC 12 reports -Wuninitialized inside xsimd's AVX-512 exp/round intrinsics (the
// _mm512_undefined_ps idiom) once they are inlined here; the values are fully defined.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// gemm's frame loop is bounded by k_chunk at every call site; GCC cannot see that and warns
// about iterations that would run past the layer's block buffer.
#pragma GCC diagnostic ignored "-Waggressive-loop-optimizations"
#endif

namespace s3gaze::net {

struct scalar_kernels {
  static constexpr const char* k_name = "scalar";

  /// y[r] = init[r] + sum_j W1[j*Rows + r] x1[j] + sum_j W2[j*Rows + r] x2[j] for r < Rows.
  /// init may be null (zeros); n2 may be 0.
  template <class S, std::size_t Rows>
  static void gemv2(float* y, const float* init, const typename S::type* w1, const float* x1,
                    std::size_t n1, const typename S::type* w2, const float* x2,
                    std::size_t n2) noexcept {
    for (std::size_t r = 0; r < Rows; ++r) y[r] = init ? init[r] : 0.0f;
    for (std::size_t j = 0; j < n1; ++j) {
      const float xj = x1[j];
      for (std::size_t r = 0; r < Rows; ++r) y[r] += widen<S>(w1, j * Rows + r) * xj;
    }
    for (std::size_t j = 0; j < n2; ++j) {
      const float xj = x2[j];
      for (std::size_t r = 0; r < Rows; ++r) y[r] += widen<S>(w2, j * Rows + r) * xj;
    }
  }

  /// Y[f*Rows + r] = b[r] + sum_j W[j*Rows + r] X[f*xs + j], for f < frames (b may be null).
  template <class S, std::size_t Rows>
  static void gemm(float* y, const float* b, const typename S::type* w, const float* x,
                   std::size_t xs, std::size_t in, std::size_t frames) noexcept {
    for (std::size_t f = 0; f < frames; ++f)
      gemv2<S, Rows>(y + f * Rows, b, w, x + f * xs, in, nullptr, nullptr, 0);
  }

  /// LSTM cell on Hp lanes. g holds the pre-activations [i | f | g | o], each Hp long.
  /// c' = sigma(f) c + sigma(i) tanh(g);  h' = sigma(o) tanh(c').
  template <class M, std::size_t Hp>
  static void lstm_cell(const float* g, float* c, float* h) noexcept {
    for (std::size_t k = 0; k < Hp; ++k) {
      const float i = M::sigmoid(g[k]);
      const float f = M::sigmoid(g[Hp + k]);
      const float gg = M::tanh(g[2 * Hp + k]);
      const float o = M::sigmoid(g[3 * Hp + k]);
      c[k] = f * c[k] + i * gg;
      h[k] = o * M::tanh(c[k]);
    }
  }

  /// GRU cell on Hp lanes (PyTorch convention). gx = [r | z | n] input part with the r and z
  /// biases of both sides and b_in folded in; gh = W_h h without bias; bhn = b_hn.
  /// r = sigma(gx_r + gh_r), z = sigma(gx_z + gh_z), n = tanh(gx_n + r (gh_n + b_hn)),
  /// h' = (1 - z) n + z h.
  template <class M, std::size_t Hp>
  static void gru_cell(const float* gx, const float* gh, const float* bhn, float* h) noexcept {
    for (std::size_t k = 0; k < Hp; ++k) {
      const float r = M::sigmoid(gx[k] + gh[k]);
      const float z = M::sigmoid(gx[Hp + k] + gh[Hp + k]);
      const float n = M::tanh(gx[2 * Hp + k] + r * (gh[2 * Hp + k] + bhn[k]));
      h[k] = (1.0f - z) * n + z * h[k];
    }
  }

  /// y[k] = A(y[k]) for k < N (N a multiple of k_pad, y 64-byte aligned).
  template <class A, class M, std::size_t N>
  static void activate_inplace(float* y) noexcept {
    for (std::size_t k = 0; k < N; ++k) y[k] = net::activate<A, M>(y[k]);
  }
};

#if S3GAZE_NET_HAS_SIMD
struct simd_kernels {
  static constexpr const char* k_name = "simd";
  using batch = simd::batch;
  static constexpr std::size_t W = simd::k_width;

 private:
  // One block of NB output vectors starting at vector v0: the accumulators live in registers
  // for the whole pass over the inputs. Narrow blocks (NB <= 4, e.g. a dense layer with one
  // output) would be one dependent FMA chain per register, bound by FMA latency; they keep P
  // partial sums over interleaved inputs instead and add them at the end.
  template <class S, std::size_t Rows, std::size_t NB>
  static S3GAZE_FORCE_INLINE void gemv_block(std::size_t v0, float* y, const float* init,
                                             const typename S::type* w1, const float* x1,
                                             std::size_t n1, const typename S::type* w2,
                                             const float* x2, std::size_t n2) noexcept {
    constexpr std::size_t P = NB <= 2 ? 4 : (NB <= 4 ? 2 : 1);
    batch acc[P][NB];
#pragma GCC unroll 16
    for (std::size_t k = 0; k < NB; ++k) {
      acc[0][k] = init ? batch::load_aligned(init + (v0 + k) * W) : batch(0.0f);
#pragma GCC unroll 4
      for (std::size_t p = 1; p < P; ++p) acc[p][k] = batch(0.0f);
    }
    auto pass = [&](const typename S::type* w, const float* x, std::size_t n) {
      const typename S::type* col = w + v0 * W;
      std::size_t j = 0;
      for (; j + P <= n; j += P, col += P * Rows) {
#pragma GCC unroll 4
        for (std::size_t p = 0; p < P; ++p) {
          const batch xj(x[j + p]);
#pragma GCC unroll 16
          for (std::size_t k = 0; k < NB; ++k)
            acc[p][k] = xsimd::fma(simd::load<S>(col + p * Rows + k * W), xj, acc[p][k]);
        }
      }
      for (; j < n; ++j, col += Rows) {
        const batch xj(x[j]);
#pragma GCC unroll 16
        for (std::size_t k = 0; k < NB; ++k) acc[0][k] = xsimd::fma(simd::load<S>(col + k * W), xj, acc[0][k]);
      }
    };
    pass(w1, x1, n1);
    if (n2) pass(w2, x2, n2);
#pragma GCC unroll 16
    for (std::size_t k = 0; k < NB; ++k) {
      batch r = acc[0][k];
#pragma GCC unroll 4
      for (std::size_t p = 1; p < P; ++p) r += acc[p][k];
      r.store_aligned(y + (v0 + k) * W);
    }
  }

  // F frames x NB output vectors: each weight vector loaded once is used for F frames.
  template <class S, std::size_t Rows, std::size_t F, std::size_t NB>
  static S3GAZE_FORCE_INLINE void gemm_block(std::size_t v0, float* y, const float* b,
                                             const typename S::type* w, const float* x,
                                             std::size_t xs, std::size_t in) noexcept {
    batch acc[F][NB];
#pragma GCC unroll 16
    for (std::size_t k = 0; k < NB; ++k) {
      const batch bk = b ? batch::load_aligned(b + (v0 + k) * W) : batch(0.0f);
#pragma GCC unroll 8
      for (std::size_t f = 0; f < F; ++f) acc[f][k] = bk;
    }
    const typename S::type* col = w + v0 * W;
    for (std::size_t j = 0; j < in; ++j, col += Rows) {
      batch wk[NB];
#pragma GCC unroll 16
      for (std::size_t k = 0; k < NB; ++k) wk[k] = simd::load<S>(col + k * W);
#pragma GCC unroll 8
      for (std::size_t f = 0; f < F; ++f) {
        const batch xf(x[f * xs + j]);
#pragma GCC unroll 16
        for (std::size_t k = 0; k < NB; ++k) acc[f][k] = xsimd::fma(wk[k], xf, acc[f][k]);
      }
    }
#pragma GCC unroll 8
    for (std::size_t f = 0; f < F; ++f)
#pragma GCC unroll 16
      for (std::size_t k = 0; k < NB; ++k) acc[f][k].store_aligned(y + f * Rows + (v0 + k) * W);
  }

  template <class S, std::size_t Rows, std::size_t F>
  static S3GAZE_FORCE_INLINE void gemm_frames(float* y, const float* b, const typename S::type* w,
                                              const float* x, std::size_t xs,
                                              std::size_t in) noexcept {
    constexpr std::size_t V = Rows / W;
    constexpr std::size_t NB0 = simd::k_max_acc / F;
    constexpr std::size_t NB = NB0 < V ? NB0 : V;
    std::size_t v0 = 0;
    for (; v0 + NB <= V; v0 += NB) gemm_block<S, Rows, F, NB>(v0, y, b, w, x, xs, in);
    constexpr std::size_t R = V % NB;
    if constexpr (R != 0) gemm_block<S, Rows, F, R>(v0, y, b, w, x, xs, in);
  }

 public:
  template <class S, std::size_t Rows>
  static void gemv2(float* y, const float* init, const typename S::type* w1, const float* x1,
                    std::size_t n1, const typename S::type* w2, const float* x2,
                    std::size_t n2) noexcept {
    static_assert(Rows % W == 0, "rows must be padded to the vector width");
    constexpr std::size_t V = Rows / W;
    constexpr std::size_t NB = simd::k_max_acc < V ? simd::k_max_acc : V;
    std::size_t v0 = 0;
    for (; v0 + NB <= V; v0 += NB) gemv_block<S, Rows, NB>(v0, y, init, w1, x1, n1, w2, x2, n2);
    constexpr std::size_t R = V % NB;
    if constexpr (R != 0) gemv_block<S, Rows, R>(v0, y, init, w1, x1, n1, w2, x2, n2);
  }

  template <class S, std::size_t Rows>
  static void gemm(float* y, const float* b, const typename S::type* w, const float* x,
                   std::size_t xs, std::size_t in, std::size_t frames) noexcept {
    constexpr std::size_t F = 4;
    std::size_t f = 0;
    for (; f + F <= frames; f += F) gemm_frames<S, Rows, F>(y + f * Rows, b, w, x + f * xs, xs, in);
    for (; f < frames; ++f) gemm_frames<S, Rows, 1>(y + f * Rows, b, w, x + f * xs, xs, in);
  }

  template <class M, std::size_t Hp>
  static void lstm_cell(const float* g, float* c, float* h) noexcept {
    for (std::size_t k = 0; k < Hp; k += W) {
      const batch i = M::sigmoid(batch::load_aligned(g + k));
      const batch f = M::sigmoid(batch::load_aligned(g + Hp + k));
      const batch gg = M::tanh(batch::load_aligned(g + 2 * Hp + k));
      const batch o = M::sigmoid(batch::load_aligned(g + 3 * Hp + k));
      const batch cn = xsimd::fma(f, batch::load_aligned(c + k), i * gg);
      cn.store_aligned(c + k);
      (o * M::tanh(cn)).store_aligned(h + k);
    }
  }

  template <class M, std::size_t Hp>
  static void gru_cell(const float* gx, const float* gh, const float* bhn, float* h) noexcept {
    const batch one(1.0f);
    for (std::size_t k = 0; k < Hp; k += W) {
      const batch r = M::sigmoid(batch::load_aligned(gx + k) + batch::load_aligned(gh + k));
      const batch z =
          M::sigmoid(batch::load_aligned(gx + Hp + k) + batch::load_aligned(gh + Hp + k));
      const batch n = M::tanh(xsimd::fma(
          r, batch::load_aligned(gh + 2 * Hp + k) + batch::load_aligned(bhn + k),
          batch::load_aligned(gx + 2 * Hp + k)));
      const batch hk = batch::load_aligned(h + k);
      xsimd::fma(one - z, n, z * hk).store_aligned(h + k);
    }
  }

  template <class A, class M, std::size_t N>
  static void activate_inplace(float* y) noexcept {
    for (std::size_t k = 0; k < N; k += W)
      net::activate<A, M>(batch::load_aligned(y + k)).store_aligned(y + k);
  }
};
using default_kernels = simd_kernels;
#else
using default_kernels = scalar_kernels;
#endif

}  // namespace s3gaze::net

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
