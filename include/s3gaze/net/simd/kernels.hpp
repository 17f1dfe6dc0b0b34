// SPDX-License-Identifier: MIT
// net/simd/kernels.hpp: the numeric kernels of the net runtime, as two interchangeable policies.
//
//   scalar_kernels  plain C++ loops, one multiply and one add per weight (the project builds with
//                   -ffp-contract=off, so nothing is fused). The reference every SIMD path is
//                   tested against.
//   simd_kernels    hand-written xsimd 8.1 code for the compile-time architecture
//                   (simd::arch: AVX-512, AVX2+FMA, NEON, or SSE), explicit fused multiply-adds
//                   (simd::fma: the intrinsic on AVX-512, where xsimd 8.1 has none).
//   bf16dot_kernels AVX-512 BF16 only (S3GAZE_NET_HAS_BF16DOT): bf16 tables through vdpbf16ps,
//                   the mat-vec inputs rounded to bf16 as well (see its comment).
//
// gemv2<S, Rows, Rev>: Rev = true runs the columns (and row blocks) in exactly the opposite
// order. The recurrent layers alternate it every step, so a step starts with the weights the
// previous step read last, which are still in L1 (a 64 KB W_hh then mostly hits L1).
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

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "../activations.hpp"
#include "arch.hpp"
#if defined(S3GAZE_DISPATCH) && S3GAZE_DISPATCH
#include "dispatch.hpp"
#endif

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
  /// Rev: the SIMD kernels run the columns in the opposite order (a cache-friendlier order on
  /// alternate frames); the reference sums in one order always (the difference is rounding).
  template <class S, std::size_t Rows, bool Rev = false>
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
  // for the whole pass over the inputs. Narrow blocks (e.g. a dense layer with one output, or
  // the 4 gate vectors of a 16-unit LSTM) would be one dependent FMA chain per register, bound
  // by FMA latency; they keep P partial sums over interleaved inputs instead (as many as the
  // accumulator budget k_max_acc allows, at most 4) and add them at the end.
  template <class S, std::size_t NB, bool Rev>
  static S3GAZE_FORCE_INLINE void gemv_block(std::size_t Rows, std::size_t v0, float* y, const float* init,
                                             const typename S::type* w1, const float* x1,
                                             std::size_t n1, const typename S::type* w2,
                                             const float* x2, std::size_t n2) noexcept {
    constexpr std::size_t P0 = simd::k_max_acc / NB;
    constexpr std::size_t P = P0 < 1 ? 1 : (P0 > 4 ? 4 : P0);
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
            acc[p][k] = simd::fma(simd::load<S>(col + p * Rows + k * W), xj, acc[p][k]);
        }
      }
      for (; j < n; ++j, col += Rows) {
        const batch xj(x[j]);
#pragma GCC unroll 16
        for (std::size_t k = 0; k < NB; ++k) acc[0][k] = simd::fma(simd::load<S>(col + k * W), xj, acc[0][k]);
      }
    };
    // The same sums with the columns in the opposite order (last input first).
    auto pass_rev = [&](const typename S::type* w, const float* x, std::size_t n) {
      std::size_t j = n;
      for (; j >= P; j -= P) {
        const typename S::type* col = w + v0 * W + (j - P) * Rows;
#pragma GCC unroll 4
        for (std::size_t q = 0; q < P; ++q) {
          const std::size_t p = P - 1 - q;
          const batch xj(x[j - P + p]);
#pragma GCC unroll 16
          for (std::size_t k = 0; k < NB; ++k)
            acc[p][k] = simd::fma(simd::load<S>(col + p * Rows + k * W), xj, acc[p][k]);
        }
      }
      for (; j > 0; --j) {
        const typename S::type* col = w + v0 * W + (j - 1) * Rows;
        const batch xj(x[j - 1]);
#pragma GCC unroll 16
        for (std::size_t k = 0; k < NB; ++k) acc[0][k] = simd::fma(simd::load<S>(col + k * W), xj, acc[0][k]);
      }
    };
    if constexpr (Rev) {
      if (n2) pass_rev(w2, x2, n2);
      pass_rev(w1, x1, n1);
    } else {
      pass(w1, x1, n1);
      if (n2) pass(w2, x2, n2);
    }
#pragma GCC unroll 16
    for (std::size_t k = 0; k < NB; ++k) {
      batch r = acc[0][k];
#pragma GCC unroll 4
      for (std::size_t p = 1; p < P; ++p) r += acc[p][k];
      r.store_aligned(y + (v0 + k) * W);
    }
  }

  // F frames x NB output vectors: each weight vector loaded once is used for F frames.
  template <class S, std::size_t F, std::size_t NB>
  static S3GAZE_FORCE_INLINE void gemm_block(std::size_t Rows, std::size_t v0, float* y, const float* b,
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
        for (std::size_t k = 0; k < NB; ++k) acc[f][k] = simd::fma(wk[k], xf, acc[f][k]);
      }
    }
#pragma GCC unroll 8
    for (std::size_t f = 0; f < F; ++f)
#pragma GCC unroll 16
      for (std::size_t k = 0; k < NB; ++k) acc[f][k].store_aligned(y + f * Rows + (v0 + k) * W);
  }

 public:
  template <class S, std::size_t Rows, bool Rev = false>
  static void gemv2(float* y, const float* init, const typename S::type* w1, const float* x1,
                    std::size_t n1, const typename S::type* w2, const float* x2,
                    std::size_t n2) noexcept {
    static_assert(Rows % W == 0, "rows must be padded to the vector width");
    constexpr std::size_t V = Rows / W;
    constexpr std::size_t NB = simd::k_max_acc < V ? simd::k_max_acc : V;
    constexpr std::size_t R = V % NB, VF = V - R;
    if constexpr (Rev) {
      // exactly the reverse access order: tail block first, then the blocks backwards
      if constexpr (R != 0) gemv_block<S, R, true>(Rows, VF, y, init, w1, x1, n1, w2, x2, n2);
      for (std::size_t v0 = VF; v0 >= NB; v0 -= NB)
        gemv_block<S, NB, true>(Rows, v0 - NB, y, init, w1, x1, n1, w2, x2, n2);
    } else {
      std::size_t v0 = 0;
      for (; v0 + NB <= V; v0 += NB) gemv_block<S, NB, false>(Rows, v0, y, init, w1, x1, n1, w2, x2, n2);
      if constexpr (R != 0) gemv_block<S, R, false>(Rows, v0, y, init, w1, x1, n1, w2, x2, n2);
    }
  }

  template <class S, std::size_t Rows>
  static void gemm(float* y, const float* b, const typename S::type* w, const float* x,
                   std::size_t xs, std::size_t in, std::size_t frames) noexcept {
    // Row blocks outside, frames inside: one block of NB output vectors (NB * W * in weights,
    // 16.6 KB for LSTM(65, 64) in fp32) stays in L1 while it is applied to every frame, so the
    // weights come from L2 once per call instead of once per F frames. Each output is the same
    // sum in the same order as with the loops the other way round.
    constexpr std::size_t F = 4;
    constexpr std::size_t V = Rows / W;
    constexpr std::size_t NB0 = simd::k_max_acc / F;
    constexpr std::size_t NB = NB0 < V ? NB0 : V;
    constexpr std::size_t R = V % NB;
    std::size_t v0 = 0;
    for (; v0 + NB <= V; v0 += NB) {
      std::size_t f = 0;
      for (; f + F <= frames; f += F) gemm_block<S, F, NB>(Rows, v0, y + f * Rows, b, w, x + f * xs, xs, in);
      for (; f < frames; ++f) gemm_block<S, 1, NB>(Rows, v0, y + f * Rows, b, w, x + f * xs, xs, in);
    }
    if constexpr (R != 0) {
      std::size_t f = 0;
      for (; f + F <= frames; f += F) gemm_block<S, F, R>(Rows, v0, y + f * Rows, b, w, x + f * xs, xs, in);
      for (; f < frames; ++f) gemm_block<S, 1, R>(Rows, v0, y + f * Rows, b, w, x + f * xs, xs, in);
    }
  }

  // ---- the same kernels with run-time sizes (what the run-time dispatch tables call, see
  // dispatch.hpp). Each runs exactly the operations of its compile-time twin above in the same
  // order (the same blocks, the same tail), so both give the same bits.
 private:
  template <std::size_t Max, class Fn>
  static S3GAZE_FORCE_INLINE void with_count(std::size_t r, Fn&& fn) noexcept {
    if constexpr (Max > 0) {
      if (r == Max) fn(std::integral_constant<std::size_t, Max>{});
      else with_count<Max - 1>(r, fn);
    }
  }

 public:
  template <class S, bool Rev>
  static void gemv2_rt(std::size_t Rows, float* y, const float* init, const typename S::type* w1,
                       const float* x1, std::size_t n1, const typename S::type* w2,
                       const float* x2, std::size_t n2) noexcept {
    constexpr std::size_t NB = simd::k_max_acc;
    const std::size_t V = Rows / W;
    const std::size_t R = V % NB, VF = V - R;
    auto tail = [&](auto r) { gemv_block<S, decltype(r)::value, Rev>(Rows, VF, y, init, w1, x1, n1, w2, x2, n2); };
    if constexpr (Rev) {
      with_count<NB - 1>(R, tail);
      for (std::size_t v0 = VF; v0 >= NB; v0 -= NB)
        gemv_block<S, NB, true>(Rows, v0 - NB, y, init, w1, x1, n1, w2, x2, n2);
    } else {
      for (std::size_t v0 = 0; v0 + NB <= V; v0 += NB)
        gemv_block<S, NB, false>(Rows, v0, y, init, w1, x1, n1, w2, x2, n2);
      with_count<NB - 1>(R, tail);
    }
  }

  template <class S>
  static void gemm_rt(std::size_t Rows, float* y, const float* b, const typename S::type* w,
                      const float* x, std::size_t xs, std::size_t in, std::size_t frames) noexcept {
    constexpr std::size_t F = 4;
    constexpr std::size_t NB = simd::k_max_acc / F;
    const std::size_t V = Rows / W;
    const std::size_t R = V % NB;
    std::size_t v0 = 0;
    for (; v0 + NB <= V; v0 += NB) {
      std::size_t f = 0;
      for (; f + F <= frames; f += F) gemm_block<S, F, NB>(Rows, v0, y + f * Rows, b, w, x + f * xs, xs, in);
      for (; f < frames; ++f) gemm_block<S, 1, NB>(Rows, v0, y + f * Rows, b, w, x + f * xs, xs, in);
    }
    with_count<NB - 1>(R, [&](auto r) {
      constexpr std::size_t RB = decltype(r)::value;
      std::size_t f = 0;
      for (; f + F <= frames; f += F) gemm_block<S, F, RB>(Rows, v0, y + f * Rows, b, w, x + f * xs, xs, in);
      for (; f < frames; ++f) gemm_block<S, 1, RB>(Rows, v0, y + f * Rows, b, w, x + f * xs, xs, in);
    });
  }

  template <class M>
  static void lstm_cell_rt(const float* g, float* c, float* h, std::size_t Hp) noexcept {
    for (std::size_t k = 0; k < Hp; k += W) {
      const batch i = M::sigmoid(batch::load_aligned(g + k));
      const batch f = M::sigmoid(batch::load_aligned(g + Hp + k));
      const batch gg = M::tanh(batch::load_aligned(g + 2 * Hp + k));
      const batch o = M::sigmoid(batch::load_aligned(g + 3 * Hp + k));
      const batch cn = simd::fma(f, batch::load_aligned(c + k), i * gg);
      cn.store_aligned(c + k);
      (o * M::tanh(cn)).store_aligned(h + k);
    }
  }

  template <class M>
  static void gru_cell_rt(const float* gx, const float* gh, const float* bhn, float* h,
                          std::size_t Hp) noexcept {
    const batch one(1.0f);
    for (std::size_t k = 0; k < Hp; k += W) {
      const batch r = M::sigmoid(batch::load_aligned(gx + k) + batch::load_aligned(gh + k));
      const batch z =
          M::sigmoid(batch::load_aligned(gx + Hp + k) + batch::load_aligned(gh + Hp + k));
      const batch n = M::tanh(simd::fma(
          r, batch::load_aligned(gh + 2 * Hp + k) + batch::load_aligned(bhn + k),
          batch::load_aligned(gx + 2 * Hp + k)));
      const batch hk = batch::load_aligned(h + k);
      simd::fma(one - z, n, z * hk).store_aligned(h + k);
    }
  }

  template <class A, class M>
  static void activate_rt(float* y, std::size_t N) noexcept {
    for (std::size_t k = 0; k < N; k += W)
      net::activate<A, M>(batch::load_aligned(y + k)).store_aligned(y + k);
  }

  /// Streaming attention of one query over a window ring (net::attention's vectorised path,
  /// see attention.hpp): kt = keys transposed [dim][wp], ring = Window rows of `rows` floats
  /// (q | k | v, each dp long), valid[slot] = 1 for the slots in use. Writes o[0..dim).
  /// Returns false (nothing written) when hd is not a multiple of this target's vector width
  /// or a size exceeds the fixed register budget; the caller then runs its scalar form.
  static constexpr std::size_t k_att_max_wp = 256, k_att_max_hd = 256;
  static bool attend_window_rt(const float* q, const float* kt, const float* ring,
                               const float* valid, float* sc_out, float* o, std::size_t heads,
                               std::size_t hd, std::size_t wp, std::size_t window,
                               std::size_t rows, std::size_t dp) noexcept {
    if (hd % W != 0 || wp % W != 0 || wp > k_att_max_wp || hd > k_att_max_hd) return false;
    using b = batch;
    const std::size_t NV = wp / W, NH = hd / W;
    const float scale = 1.0f / std::sqrt(static_cast<float>(hd));
    for (std::size_t h = 0; h < heads; ++h) {
      const std::size_t d0 = h * hd;
      b sc[k_att_max_wp / W];
      for (std::size_t v = 0; v < NV; ++v) sc[v] = b(0.0f);
      for (std::size_t d = 0; d < hd; ++d) {
        const b qd(q[d0 + d] * scale);
        const float* kd = kt + (d0 + d) * wp;
        for (std::size_t v = 0; v < NV; ++v) sc[v] = simd::fma(qd, b::load_aligned(kd + v * W), sc[v]);
      }
      b mxv(-3.0e38f);
      for (std::size_t v = 0; v < NV; ++v) {
        const auto ok = b::load_aligned(valid + v * W) != b(0.0f);
        sc[v] = xsimd::select(ok, sc[v], b(-3.0e38f));
        mxv = xsimd::max(mxv, sc[v]);
      }
      alignas(64) float mxa[W];
      mxv.store_aligned(mxa);
      float mxs = mxa[0];
      for (std::size_t l = 1; l < W; ++l) mxs = mxa[l] > mxs ? mxa[l] : mxs;
      const b mx(mxs);
      b sumv(0.0f);
      for (std::size_t v = 0; v < NV; ++v) {
        const b e = xsimd::exp(sc[v] - mx) * b::load_aligned(valid + v * W);
        e.store_aligned(sc_out + v * W);
        sumv += e;
      }
      const float inv = 1.0f / xsimd::hadd(sumv);
      b acc[2][k_att_max_hd / W];
      for (std::size_t c = 0; c < NH; ++c) acc[0][c] = acc[1][c] = b(0.0f);
      std::size_t par = 0;
      for (std::size_t j = 0; j < window; ++j) {
        if (valid[j] == 0.0f) continue;
        const b a(sc_out[j] * inv);
        const float* vs = ring + j * rows + 2 * dp + d0;
        for (std::size_t c = 0; c < NH; ++c) acc[par][c] = simd::fma(a, b::load_unaligned(vs + c * W), acc[par][c]);
        par ^= 1;
      }
      for (std::size_t c = 0; c < NH; ++c) (acc[0][c] + acc[1][c]).store_unaligned(o + d0 + c * W);
    }
    return true;
  }

  template <class M, std::size_t Hp>
  static void lstm_cell(const float* g, float* c, float* h) noexcept {
    for (std::size_t k = 0; k < Hp; k += W) {
      const batch i = M::sigmoid(batch::load_aligned(g + k));
      const batch f = M::sigmoid(batch::load_aligned(g + Hp + k));
      const batch gg = M::tanh(batch::load_aligned(g + 2 * Hp + k));
      const batch o = M::sigmoid(batch::load_aligned(g + 3 * Hp + k));
      const batch cn = simd::fma(f, batch::load_aligned(c + k), i * gg);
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
      const batch n = M::tanh(simd::fma(
          r, batch::load_aligned(gh + 2 * Hp + k) + batch::load_aligned(bhn + k),
          batch::load_aligned(gx + 2 * Hp + k)));
      const batch hk = batch::load_aligned(h + k);
      simd::fma(one - z, n, z * hk).store_aligned(h + k);
    }
  }

  template <class A, class M, std::size_t N>
  static void activate_inplace(float* y) noexcept {
    for (std::size_t k = 0; k < N; k += W)
      net::activate<A, M>(batch::load_aligned(y + k)).store_aligned(y + k);
  }
};

#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512VL__) && defined(__AVX512BF16__)
#define S3GAZE_NET_HAS_BF16DOT 1
/// bf16 tables through AVX-512 BF16 dot products (vdpbf16ps): the inputs of each mat-vec are
/// rounded to bf16 too, and one instruction does 32 multiply-adds (two inputs per lane) instead
/// of 16. The weight layout is the ordinary bf16 one (columns j, j+1 are interleaved in
/// registers with one unpack each, so the same generated headers and run-time tables work);
/// rows come out in a fixed lane order that is undone once per mat-vec. Only bf16 storage
/// takes this path (fp32/fp16 fall back to simd_kernels); the cells and activations are
/// simd_kernels' (float). Numerics: products of bf16 x bf16 summed in float (the instruction
/// flushes denormals), so the error against torch is larger than with bf16 storage alone:
/// tests/net/test_parity.cpp states and checks the tolerance.
struct bf16dot_kernels : simd_kernels {
  static constexpr const char* k_name = "simd-bf16dot";
  /// Mat-vecs with more inputs than this use simd_kernels (the rounded inputs live on the stack).
  static constexpr std::size_t k_max_in = 1024;

 private:
  static constexpr std::size_t k_pstride = k_max_in / 2 + 8;  // u32 pairs per frame buffer

  // p[k] = bf16(x[2k]) | bf16(x[2k+1]) << 16 (round to nearest even), zero-padded to a
  // multiple of 8 pairs.
  static S3GAZE_FORCE_INLINE void to_pairs(const float* x, std::size_t n, std::uint32_t* p) noexcept {
    for (std::size_t j = 0; j < n; j += 16) {
      const std::size_t m = n - j < 16 ? n - j : 16;
      const __mmask16 k = static_cast<__mmask16>((1u << m) - 1u);
      const __m256bh b = _mm512_cvtneps_pbh(_mm512_maskz_loadu_ps(k, x + j));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(p + j / 2), reinterpret_cast<const __m256i&>(b));
    }
  }

  // F frames x (CB chunks of 32 rows + HALF a chunk of 16 rows) starting at row r0. The pair
  // (W[j][r], W[j+1][r]) of chunk c is lane r of unpack{lo,hi}(col j, col j+1): lane l of the
  // "lo" accumulator holds rows 8l + 0..3, of "hi" rows 8l + 4..7 (undone in the store).
  template <std::size_t F, std::size_t CB, bool HALF, bool Rev = false>
  static S3GAZE_FORCE_INLINE void dot_block(std::size_t Rows, std::size_t r0, float* y, std::size_t ys,
                                            const float* init, const std::uint16_t* w1,
                                            const std::uint32_t* p1, std::size_t n1,
                                            const std::uint16_t* w2, const std::uint32_t* p2,
                                            std::size_t n2) noexcept {
    constexpr std::size_t C = CB > 0 ? CB : 1;
    __m512 lo[F][C], hi[F][C];
    __m256 hlo[F], hhi[F];
#pragma GCC unroll 8
    for (std::size_t f = 0; f < F; ++f) {
#pragma GCC unroll 16
      for (std::size_t c = 0; c < C; ++c) lo[f][c] = hi[f][c] = _mm512_setzero_ps();
      hlo[f] = hhi[f] = _mm256_setzero_ps();
    }
    auto pass = [&](const std::uint16_t* w, const std::uint32_t* p, std::size_t n) {
      const std::uint16_t* col = w + r0;
      auto pair = [&](std::size_t j, const std::uint16_t* a, const std::uint16_t* b) {
        __m512i ul[C], uh[C];
        __m256i vl = _mm256_setzero_si256(), vh = _mm256_setzero_si256();
        if constexpr (CB > 0) {
#pragma GCC unroll 16
          for (std::size_t c = 0; c < CB; ++c) {
            const __m512i A = _mm512_loadu_si512(a + 32 * c);
            const __m512i B = b ? _mm512_loadu_si512(b + 32 * c) : _mm512_setzero_si512();
            ul[c] = _mm512_unpacklo_epi16(A, B);
            uh[c] = _mm512_unpackhi_epi16(A, B);
          }
        }
        if constexpr (HALF) {
          const __m256i A = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + 32 * CB));
          const __m256i B = b ? _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + 32 * CB))
                              : _mm256_setzero_si256();
          vl = _mm256_unpacklo_epi16(A, B);
          vh = _mm256_unpackhi_epi16(A, B);
        }
#pragma GCC unroll 8
        for (std::size_t f = 0; f < F; ++f) {
          const __m512i xb = _mm512_set1_epi32(static_cast<int>(p[f * k_pstride + j / 2]));
          if constexpr (CB > 0) {
#pragma GCC unroll 16
            for (std::size_t c = 0; c < CB; ++c) {
              lo[f][c] = _mm512_dpbf16_ps(lo[f][c], reinterpret_cast<const __m512bh&>(ul[c]),
                                          reinterpret_cast<const __m512bh&>(xb));
              hi[f][c] = _mm512_dpbf16_ps(hi[f][c], reinterpret_cast<const __m512bh&>(uh[c]),
                                          reinterpret_cast<const __m512bh&>(xb));
            }
          }
          if constexpr (HALF) {
            const __m256i xh = _mm512_castsi512_si256(xb);
            hlo[f] = _mm256_dpbf16_ps(hlo[f], reinterpret_cast<const __m256bh&>(vl),
                                      reinterpret_cast<const __m256bh&>(xh));
            hhi[f] = _mm256_dpbf16_ps(hhi[f], reinterpret_cast<const __m256bh&>(vh),
                                      reinterpret_cast<const __m256bh&>(xh));
          }
        }
      };
      if constexpr (Rev) {  // the same pairs, last first
        std::size_t j = n & ~std::size_t{1};
        if (j < n) pair(j, col + j * Rows, nullptr);
        for (; j >= 2; j -= 2) pair(j - 2, col + (j - 2) * Rows, col + (j - 1) * Rows);
      } else {
        std::size_t j = 0;
        for (; j + 2 <= n; j += 2, col += 2 * Rows) pair(j, col, col + Rows);
        if (j < n) pair(j, col, nullptr);  // odd last column: its partner is zero
      }
    };
    if constexpr (Rev) {
      if (n2) pass(w2, p2, n2);
      pass(w1, p1, n1);
    } else {
      pass(w1, p1, n1);
      if (n2) pass(w2, p2, n2);
    }
    const __m512i idx0 = _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 4, 5, 6, 7, 20, 21, 22, 23);
    const __m512i idx1 = _mm512_setr_epi32(8, 9, 10, 11, 24, 25, 26, 27, 12, 13, 14, 15, 28, 29, 30, 31);
#pragma GCC unroll 8
    for (std::size_t f = 0; f < F; ++f) {
      float* yf = y + f * ys + r0;
      if constexpr (CB > 0) {
#pragma GCC unroll 16
        for (std::size_t c = 0; c < CB; ++c) {
          __m512 o0 = _mm512_permutex2var_ps(lo[f][c], idx0, hi[f][c]);
          __m512 o1 = _mm512_permutex2var_ps(lo[f][c], idx1, hi[f][c]);
          if (init) {
            o0 = _mm512_add_ps(o0, _mm512_load_ps(init + r0 + 32 * c));
            o1 = _mm512_add_ps(o1, _mm512_load_ps(init + r0 + 32 * c + 16));
          }
          _mm512_store_ps(yf + 32 * c, o0);
          _mm512_store_ps(yf + 32 * c + 16, o1);
        }
      }
      if constexpr (HALF) {
        __m256 o0 = _mm256_permute2f128_ps(hlo[f], hhi[f], 0x20);
        __m256 o1 = _mm256_permute2f128_ps(hlo[f], hhi[f], 0x31);
        if (init) {
          o0 = _mm256_add_ps(o0, _mm256_load_ps(init + r0 + 32 * CB));
          o1 = _mm256_add_ps(o1, _mm256_load_ps(init + r0 + 32 * CB + 8));
        }
        _mm256_store_ps(yf + 32 * CB, o0);
        _mm256_store_ps(yf + 32 * CB + 8, o1);
      }
    }
  }

  // All rows for F frames, CB chunks per block (accumulators: 2 F CB + 2 F).
  template <std::size_t Rows, std::size_t F, std::size_t CB, bool Rev = false>
  static S3GAZE_FORCE_INLINE void dot_rows(float* y, std::size_t ys, const float* init,
                                           const std::uint16_t* w1, const std::uint32_t* p1,
                                           std::size_t n1, const std::uint16_t* w2,
                                           const std::uint32_t* p2, std::size_t n2) noexcept {
    constexpr std::size_t C = Rows / 32, R = C % CB;
    constexpr bool H = (Rows % 32) != 0;
    constexpr std::size_t CF = C - R;
    if constexpr (Rev) {
      if constexpr (R > 0 || H) dot_block<F, R, H, true>(Rows, 32 * CF, y, ys, init, w1, p1, n1, w2, p2, n2);
      for (std::size_t c0 = CF; c0 >= CB; c0 -= CB)
        dot_block<F, CB, false, true>(Rows, 32 * (c0 - CB), y, ys, init, w1, p1, n1, w2, p2, n2);
    } else {
      std::size_t c0 = 0;
      for (; c0 + CB <= C; c0 += CB)
        dot_block<F, CB, false>(Rows, 32 * c0, y, ys, init, w1, p1, n1, w2, p2, n2);
      if constexpr (R > 0 || H) dot_block<F, R, H>(Rows, 32 * c0, y, ys, init, w1, p1, n1, w2, p2, n2);
    }
  }

  // dot_rows with run-time Rows: the same blocks and tail as the compile-time form.
  template <std::size_t F, std::size_t CB, bool Rev = false>
  static S3GAZE_FORCE_INLINE void dot_rows_rt(std::size_t Rows, float* y, std::size_t ys, const float* init,
                                              const std::uint16_t* w1, const std::uint32_t* p1,
                                              std::size_t n1, const std::uint16_t* w2,
                                              const std::uint32_t* p2, std::size_t n2) noexcept {
    const std::size_t C = Rows / 32, R = C % CB;
    const bool H = (Rows % 32) != 0;
    const std::size_t CF = C - R;
    auto tail = [&](auto r, auto h) {
      dot_block<F, decltype(r)::value, decltype(h)::value, Rev>(Rows, 32 * CF, y, ys, init, w1, p1, n1, w2, p2, n2);
    };
    auto tails = [&] {
      if (R == 0 && !H) return;
      with_count_dot<CB - 1>(R, [&](auto r) {
        if (H) tail(r, std::true_type{});
        else tail(r, std::false_type{});
      });
    };
    if constexpr (Rev) {
      tails();
      for (std::size_t c0 = CF; c0 >= CB; c0 -= CB)
        dot_block<F, CB, false, true>(Rows, 32 * (c0 - CB), y, ys, init, w1, p1, n1, w2, p2, n2);
    } else {
      std::size_t c0 = 0;
      for (; c0 + CB <= C; c0 += CB)
        dot_block<F, CB, false>(Rows, 32 * c0, y, ys, init, w1, p1, n1, w2, p2, n2);
      tails();
    }
  }
  // r in 0..Max (0 included: a half chunk alone).
  template <std::size_t Max, class Fn>
  static S3GAZE_FORCE_INLINE void with_count_dot(std::size_t r, Fn&& fn) noexcept {
    if (r == Max) fn(std::integral_constant<std::size_t, Max>{});
    else if constexpr (Max > 0) with_count_dot<Max - 1>(r, fn);
  }

 public:
  template <bool Rev>
  static void gemv2_bf16_rt(std::size_t Rows, float* y, const float* init, const std::uint16_t* w1,
                            const float* x1, std::size_t n1, const std::uint16_t* w2,
                            const float* x2, std::size_t n2) noexcept {
    if (n1 > k_max_in || n2 > k_max_in) {
      simd_kernels::gemv2_rt<bf16, Rev>(Rows, y, init, w1, x1, n1, w2, x2, n2);
      return;
    }
    alignas(64) std::uint32_t p1[k_pstride], p2[k_pstride];
    to_pairs(x1, n1, p1);
    if (n2) to_pairs(x2, n2, p2);
    dot_rows_rt<1, 8, Rev>(Rows, y, Rows, init, w1, p1, n1, w2, p2, n2);
  }
  static void gemm_bf16_rt(std::size_t Rows, float* y, const float* b, const std::uint16_t* w,
                           const float* x, std::size_t xs, std::size_t in, std::size_t frames) noexcept {
    if (in > k_max_in) {
      simd_kernels::gemm_rt<bf16>(Rows, y, b, w, x, xs, in, frames);
      return;
    }
    constexpr std::size_t F = 4;
    alignas(64) std::uint32_t p[F * k_pstride];
    std::size_t f = 0;
    for (; f + F <= frames; f += F) {
      for (std::size_t q = 0; q < F; ++q) to_pairs(x + (f + q) * xs, in, p + q * k_pstride);
      dot_rows_rt<F, 2>(Rows, y + f * Rows, Rows, b, w, p, in, nullptr, nullptr, 0);
    }
    for (; f < frames; ++f) {
      to_pairs(x + f * xs, in, p);
      dot_rows_rt<1, 8>(Rows, y + f * Rows, Rows, b, w, p, in, nullptr, nullptr, 0);
    }
  }

 public:
  template <class S, std::size_t Rows, bool Rev = false>
  static void gemv2(float* y, const float* init, const typename S::type* w1, const float* x1,
                    std::size_t n1, const typename S::type* w2, const float* x2,
                    std::size_t n2) noexcept {
    static_assert(Rows % 16 == 0, "rows must be padded to 16");
    if constexpr (S::k_kind != storage_kind::bf16) {
      simd_kernels::gemv2<S, Rows, Rev>(y, init, w1, x1, n1, w2, x2, n2);
    } else {
      if (n1 > k_max_in || n2 > k_max_in) {
        simd_kernels::gemv2<S, Rows, Rev>(y, init, w1, x1, n1, w2, x2, n2);
        return;
      }
      alignas(64) std::uint32_t p1[k_pstride], p2[k_pstride];
      to_pairs(x1, n1, p1);
      if (n2) to_pairs(x2, n2, p2);
      dot_rows<Rows, 1, 8, Rev>(y, Rows, init, w1, p1, n1, w2, p2, n2);
    }
  }

  template <class S, std::size_t Rows>
  static void gemm(float* y, const float* b, const typename S::type* w, const float* x,
                   std::size_t xs, std::size_t in, std::size_t frames) noexcept {
    if constexpr (S::k_kind != storage_kind::bf16) {
      simd_kernels::gemm<S, Rows>(y, b, w, x, xs, in, frames);
    } else {
      if (in > k_max_in) {
        simd_kernels::gemm<S, Rows>(y, b, w, x, xs, in, frames);
        return;
      }
      constexpr std::size_t F = 4;
      alignas(64) std::uint32_t p[F * k_pstride];
      std::size_t f = 0;
      for (; f + F <= frames; f += F) {
        for (std::size_t q = 0; q < F; ++q) to_pairs(x + (f + q) * xs, in, p + q * k_pstride);
        dot_rows<Rows, F, 2>(y + f * Rows, Rows, b, w, p, in, nullptr, nullptr, 0);
      }
      for (; f < frames; ++f) {
        to_pairs(x + f * xs, in, p);
        dot_rows<Rows, 1, 8>(y + f * Rows, Rows, b, w, p, in, nullptr, nullptr, 0);
      }
    }
  }
};
#endif

#if defined(S3GAZE_DISPATCH) && S3GAZE_DISPATCH
/// Run-time dispatch (simd/dispatch.hpp): each call goes through the active kernel table,
/// whose entries are simd_kernels' (and bf16dot_kernels') run-time-size forms compiled for the
/// best instruction set of this CPU. UseDot: bf16 tables through the AVX-512 BF16 kernels where
/// the table has them (else the ordinary bf16 kernels, as a native build without BF16 would).
template <bool UseDot>
struct basic_dispatch_kernels {
  static constexpr const char* k_name = UseDot ? "dispatch-bf16dot" : "dispatch";

 private:
  template <class S>
  static constexpr int storage_index() noexcept {
    return S::k_kind == storage_kind::fp32 ? 0 : (S::k_kind == storage_kind::fp16 ? 1 : 2);
  }
  template <class M>
  static constexpr int math_index() noexcept {
    return std::is_same_v<M, fast_math> ? 1 : 0;
  }

 public:
  template <class S, std::size_t Rows, bool Rev = false>
  static void gemv2(float* y, const float* init, const typename S::type* w1, const float* x1,
                    std::size_t n1, const typename S::type* w2, const float* x2,
                    std::size_t n2) noexcept {
    static_assert(Rows % k_pad == 0, "rows must be padded to k_pad");
    const dispatch::kernel_table& t = dispatch::table();
    if constexpr (UseDot && S::k_kind == storage_kind::bf16) {
      if (t.gemv_bf16dot[Rev ? 1 : 0]) {
        t.gemv_bf16dot[Rev ? 1 : 0](Rows, y, init, w1, x1, n1, w2, x2, n2);
        return;
      }
    }
    t.gemv[storage_index<S>()][Rev ? 1 : 0](Rows, y, init, w1, x1, n1, w2, x2, n2);
  }
  template <class S, std::size_t Rows>
  static void gemm(float* y, const float* b, const typename S::type* w, const float* x,
                   std::size_t xs, std::size_t in, std::size_t frames) noexcept {
    const dispatch::kernel_table& t = dispatch::table();
    if constexpr (UseDot && S::k_kind == storage_kind::bf16) {
      if (t.gemm_bf16dot) {
        t.gemm_bf16dot(Rows, y, b, w, x, xs, in, frames);
        return;
      }
    }
    t.gemm[storage_index<S>()](Rows, y, b, w, x, xs, in, frames);
  }
  template <class M, std::size_t Hp>
  static void lstm_cell(const float* g, float* c, float* h) noexcept {
    dispatch::table().lstm_cell[math_index<M>()](g, c, h, Hp);
  }
  template <class M, std::size_t Hp>
  static void gru_cell(const float* gx, const float* gh, const float* bhn, float* h) noexcept {
    dispatch::table().gru_cell[math_index<M>()](gx, gh, bhn, h, Hp);
  }
  template <class A, class M, std::size_t N>
  static void activate_inplace(float* y) noexcept {
    dispatch::table().activate[math_index<M>()][static_cast<int>(A::k_kind)](y, N);
  }
  static bool attend_window_rt(const float* q, const float* kt, const float* ring,
                               const float* valid, float* sc, float* o, std::size_t heads,
                               std::size_t hd, std::size_t wp, std::size_t window,
                               std::size_t rows, std::size_t dp) noexcept {
    return dispatch::table().attend(q, kt, ring, valid, sc, o, heads, hd, wp, window, rows, dp);
  }
};
using dispatch_kernels = basic_dispatch_kernels<false>;
#if !defined(S3GAZE_NET_HAS_BF16DOT)
#define S3GAZE_NET_HAS_BF16DOT 1
/// In a dispatched build: the AVX-512 BF16 kernels where the CPU has them, else simd's.
using bf16dot_kernels = basic_dispatch_kernels<true>;
#endif
using default_kernels = dispatch_kernels;
#else
using default_kernels = simd_kernels;
#endif
#else
using default_kernels = scalar_kernels;
#endif

/// The instruction set the default kernels run: the active dispatch table's name in a
/// dispatched build, else the compile-time xsimd architecture ("scalar" without SIMD).
inline const char* active_isa_name() noexcept {
#if defined(S3GAZE_DISPATCH) && S3GAZE_DISPATCH
  return dispatch::table().name;
#elif S3GAZE_NET_HAS_SIMD
  return simd::arch_name();
#else
  return "scalar";
#endif
}

}  // namespace s3gaze::net

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
