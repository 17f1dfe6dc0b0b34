// SPDX-License-Identifier: MIT
// net/attention.hpp: multi-head self-attention over a fixed window of frames.
//
// attention<Dim, Window, Heads = 1, Lookahead = 0> computes, for every frame t of a sequence of
// Dim-wide vectors x_0..x_{T-1} (P = Window - 1 - Lookahead frames of past context):
//   q_t = W_q x_t + b_q,  k_s = W_k x_s + b_k,  v_s = W_v x_s + b_v      (in_proj of torch MHA)
//   for each head h (d = Dim / Heads lanes [h d, (h+1) d)):
//     a_ts = softmax_s( (q_t^h / sqrt(d)) . k_s^h )  over s in [max(0, t-P), min(T-1, t+Lookahead)]
//     o_t^h = sum_s a_ts v_s^h
//   y_t = W_o o_t + b_o                                                    (out_proj)
// which is exactly torch.nn.MultiheadAttention(Dim, Heads, batch_first=True)(x, x, x,
// attn_mask=M) with the boolean band mask M[t, s] = not (t - P <= s <= t + Lookahead)
// (models/reference/make_references.py builds that reference). Output width Dim.
//
// Streaming: the q/k/v projections of the last Window frames are kept in a ring; after frame t
// is pushed the layer emits y_{t-Lookahead} (latency Lookahead frames; step() returns false
// while it fills). The streamed output equals the offline one for every frame whose window
// does not reach past the end of the sequence. End of stream: drain(y) emits the Lookahead
// held frames one per call (false when none is left), their windows cut at the last pushed
// frame exactly as the offline pass cuts them at the sequence end. Offline needs the whole sequence (scratch:
// frames * 3 * pad_to(Dim) floats), so it is not a block-wise ("causal") layer.
//
// Tensors, Dp = pad_to(Dim):
//   0  w_qkv [Dim][3][Dp]  column-major in_proj_weight (q rows, k rows, v rows)  (storage)
//   1  b_qkv [3][Dp]       in_proj_bias                                          (fp32)
//   2  w_o   [Dim][Dp]     column-major out_proj.weight                          (storage)
//   3  b_o   [Dp]          out_proj.bias                                         (fp32)
#pragma once

#include <cmath>
#include <cstddef>
#include <type_traits>

#include "../config.hpp"
#include "options.hpp"

// GCC 12 reports -Wuninitialized inside xsimd's AVX-512 exp intrinsics (the
// _mm512_undefined_ps idiom) once they are inlined here; the values are fully defined.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace s3gaze::net {

template <std::size_t Dim, std::size_t Window, std::size_t Heads = 1, std::size_t Lookahead = 0>
struct attention {
  static_assert(Dim > 0 && Heads > 0 && Dim % Heads == 0, "Dim must be a multiple of Heads");
  static_assert(Window > Lookahead, "the window must include the current frame");
  static constexpr std::size_t k_in = Dim, k_out = Dim, k_window = Window, k_heads = Heads;
  static constexpr std::size_t k_lookahead = Lookahead;
  static constexpr layer_kind k_kind = layer_kind::attention;

  template <class O>
  class impl {
   public:
    using storage = typename O::storage;
    using wtype = typename storage::type;
    using kernels = typename O::kernels;
    static constexpr std::size_t k_in = Dim, k_out = Dim, k_latency = Lookahead;
    static constexpr bool k_causal = false;
    static constexpr std::size_t k_dp = pad_to(Dim), k_rows = 3 * k_dp;
    static constexpr std::size_t k_past = Window - 1 - Lookahead, k_hd = Dim / Heads;
    static constexpr std::size_t k_tensors = 4;
    static constexpr std::size_t tensor_size(std::size_t i) noexcept {
      return i == 0 ? Dim * k_rows : (i == 1 ? k_rows : (i == 2 ? Dim * k_dp : k_dp));
    }
    static constexpr bool tensor_is_matrix(std::size_t i) noexcept { return i == 0 || i == 2; }
    static constexpr layer_info info() noexcept {
      return {layer_kind::attention, Dim, Dim, 0, Window, Heads, activation_kind::identity};
    }
    static constexpr std::size_t scratch_floats(std::size_t n) noexcept { return n * k_rows; }

    void bind(const void* const* t) noexcept {
      m_wqkv = static_cast<const wtype*>(t[0]);
      m_bqkv = static_cast<const float*>(t[1]);
      m_wo = static_cast<const wtype*>(t[2]);
      m_bo = static_cast<const float*>(t[3]);
    }
    void reset() noexcept { m_t = m_out = 0; }
    std::size_t pending() const noexcept { return m_t - m_out; }

    bool step(const float* x, float* y) noexcept {
      const std::size_t slot = m_t % Window;
      float* row = m_ring.v + slot * k_rows;
      kernels::template gemv2<storage, k_rows>(row, m_bqkv, m_wqkv, x, Dim, nullptr, nullptr, 0);
      if constexpr (k_vec)
        for (std::size_t d = 0; d < Dim; ++d) m_kt.v[d * k_wp + slot] = row[k_dp + d];
      ++m_t;
      if (m_t <= Lookahead) return false;
      const std::size_t tau = m_t - 1 - Lookahead;
      const std::size_t lo = tau >= k_past ? tau - k_past : 0;
      attend_ring(tau, lo, m_t - 1);
      output(y);
      m_out = tau + 1;
      return true;
    }
    /// End of stream: emits the oldest held frame, its window ending at the last pushed frame.
    bool drain(float* y) noexcept {
      if (m_out >= m_t) return false;
      const std::size_t tau = m_out;
      attend_ring(tau, tau >= k_past ? tau - k_past : 0, m_t - 1);
      output(y);
      m_out = tau + 1;
      return true;
    }

    void sequence(const float* x, std::size_t n, float* y, float* scratch) noexcept {
      kernels::template gemm<storage, k_rows>(scratch, m_bqkv, m_wqkv, x, Dim, Dim, n);
      for (std::size_t tau = 0; tau < n; ++tau) {
        const std::size_t lo = tau >= k_past ? tau - k_past : 0;
        const std::size_t hi = (tau + Lookahead < n) ? tau + Lookahead : n - 1;
        attend(scratch + tau * k_rows, scratch, k_rows, lo, hi);
        output(y + tau * Dim);
      }
    }

   private:
    // m_o = attention output for query q; rows s in [lo, hi] at base + s * stride.
    void attend(const float* q, const float* base, std::size_t stride, std::size_t lo,
                std::size_t hi) noexcept {
      attend_impl(q, [&](std::size_t s) { return base + s * stride; }, lo, hi);
    }
    void attend_ring(std::size_t tau, std::size_t lo, std::size_t hi) noexcept {
      const float* q = m_ring.v + (tau % Window) * k_rows;
      if constexpr (k_vec) {
        attend_vec(q, lo, hi);
      } else {
        attend_impl(q, [&](std::size_t s) { return m_ring.v + (s % Window) * k_rows; }, lo, hi);
      }
    }
#if S3GAZE_NET_HAS_SIMD
    // Streaming attention over the ring, vectorised over the window: the keys are also kept
    // transposed (m_kt[d][slot]), so the scores of all slots are k_wp / W vectors of FMAs,
    // the softmax runs on those vectors (xsimd::exp, ~1 ulp like std::exp), and the values
    // are accumulated W lanes at a time. Slots that hold no frame of [lo, hi] are masked out.
    // The sums run in slot order (a fixed function of m_t): deterministic, and within float
    // rounding of the offline pass.
    S3GAZE_FORCE_INLINE void attend_vec(const float* q, std::size_t lo, std::size_t hi) noexcept {
      alignas(64) float valid[k_wp];
      for (std::size_t j = 0; j < k_wp; ++j) valid[j] = 0.0f;
      for (std::size_t s = lo; s <= hi; ++s) valid[s % Window] = 1.0f;
      if (!kernels::attend_window_rt(q, m_kt.v, m_ring.v, valid, m_sc, m_o.v, Heads, k_hd, k_wp,
                                     Window, k_rows, k_dp))
        attend_impl(q, [&](std::size_t s) { return m_ring.v + (s % Window) * k_rows; }, lo, hi);
    }
#else
    void attend_vec(const float*, std::size_t, std::size_t) noexcept {}
#endif
    template <class Row>
    void attend_impl(const float* q, Row row, std::size_t lo, std::size_t hi) noexcept {
      const float scale = 1.0f / std::sqrt(static_cast<float>(k_hd));
      for (std::size_t k = 0; k < k_dp; ++k) m_o.v[k] = 0.0f;
      for (std::size_t h = 0; h < Heads; ++h) {
        const std::size_t d0 = h * k_hd;
        float mx = -3.0e38f;
        for (std::size_t s = lo; s <= hi; ++s) {
          const float* ks = row(s) + k_dp;
          float acc = 0.0f;
          for (std::size_t d = 0; d < k_hd; ++d) acc += (q[d0 + d] * scale) * ks[d0 + d];
          m_sc[s - lo] = acc;
          mx = acc > mx ? acc : mx;
        }
        float sum = 0.0f;
        for (std::size_t s = lo; s <= hi; ++s) {
          const float e = std::exp(m_sc[s - lo] - mx);
          m_sc[s - lo] = e;
          sum += e;
        }
        const float inv = 1.0f / sum;
        for (std::size_t s = lo; s <= hi; ++s) {
          const float a = m_sc[s - lo] * inv;
          const float* vs = row(s) + 2 * k_dp;
          for (std::size_t d = 0; d < k_hd; ++d) m_o.v[d0 + d] += a * vs[d0 + d];
        }
      }
    }
    void output(float* y) noexcept {
      kernels::template gemv2<storage, k_dp>(m_y.v, m_bo, m_wo, m_o.v, Dim, nullptr, nullptr, 0);
      for (std::size_t k = 0; k < Dim; ++k) y[k] = m_y.v[k];
    }

#if S3GAZE_NET_HAS_SIMD
    static constexpr bool k_vec = !std::is_same_v<kernels, scalar_kernels> && k_hd % simd::k_width == 0;
#else
    static constexpr bool k_vec = false;
#endif
    static constexpr std::size_t k_wp = pad_to(Window);
    const wtype* m_wqkv = nullptr;
    const float* m_bqkv = nullptr;
    const wtype* m_wo = nullptr;
    const float* m_bo = nullptr;
    std::size_t m_t = 0, m_out = 0;
    alignas(64) float m_sc[k_wp];
    detail::fbuf<k_vec ? Dim * k_wp : 1> m_kt;  // keys, transposed: m_kt[d * k_wp + slot]
    detail::fbuf<Window * k_rows> m_ring;
    detail::fbuf<k_dp> m_o, m_y;
  };
};

}  // namespace s3gaze::net

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
