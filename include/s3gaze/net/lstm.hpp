// SPDX-License-Identifier: MIT
// net/lstm.hpp: LSTM layer, PyTorch semantics (torch.nn.LSTM, one layer, one direction).
//
//   i = sigma(W_ii x + b_ii + W_hi h + b_hi)      f = sigma(W_if x + b_if + W_hf h + b_hf)
//   g = tanh (W_ig x + b_ig + W_hg h + b_hg)      o = sigma(W_io x + b_io + W_ho h + b_ho)
//   c' = f c + i g                                h' = o tanh(c')
// Gate order i, f, g, o as in torch's weight_ih_l0 / weight_hh_l0 (rows 0..H-1 are i, ...).
// Initial state h = c = 0 (reset()). Output per frame: h' (Hidden floats).
//
// Tensors (kernel layout, see simd/kernels.hpp), Hp = pad_to(Hidden):
//   0  w_x  [In][4][Hp]     column-major W_ih, gate blocks padded      (storage)
//   1  w_h  [Hidden][4][Hp] column-major W_hh                          (storage)
//   2  b    [4][Hp]         b_ih + b_hh                                (fp32)
// Streaming: one fused pass b + W_x x + W_h h per frame. Offline: W_x X + b for a block of
// k_chunk frames at once (each weight loaded once per 4 frames), then the recurrence W_h h.
// Both give the same numbers within float rounding (the sums are associated differently).
// Every other recurrent step runs its mat-vec over the columns in the opposite order, so the
// weights the previous step read last (still in L1) are read first: W_hh of a 64-unit LSTM
// (64 KB in fp32) then mostly comes from L1 instead of L2. The order depends only on the
// number of steps since reset(), so results stay deterministic.
#pragma once

#include <cstddef>

#include "../config.hpp"
#include "options.hpp"

namespace s3gaze::net {

template <std::size_t In, std::size_t Hidden>
struct lstm {
  static_assert(In > 0 && Hidden > 0, "lstm sizes must be positive");
  static constexpr std::size_t k_in = In, k_out = Hidden, k_hidden = Hidden;
  static constexpr std::size_t k_hp = pad_to(Hidden), k_rows = 4 * k_hp;
  static constexpr layer_kind k_kind = layer_kind::lstm;

  template <class O>
  class impl {
   public:
    using storage = typename O::storage;
    using wtype = typename storage::type;
    using kernels = typename O::kernels;
    using math = typename O::math;
    static constexpr std::size_t k_in = In, k_out = Hidden, k_latency = 0;
    static constexpr bool k_causal = true;
    static constexpr std::size_t k_hp = lstm::k_hp, k_rows = lstm::k_rows;
    static constexpr std::size_t k_tensors = 3;
    static constexpr std::size_t k_chunk = O::k_chunk;
    static constexpr std::size_t tensor_size(std::size_t i) noexcept {
      return i == 0 ? In * k_rows : (i == 1 ? Hidden * k_rows : k_rows);
    }
    static constexpr bool tensor_is_matrix(std::size_t i) noexcept { return i < 2; }
    static constexpr layer_info info() noexcept {
      return {layer_kind::lstm, In, Hidden, Hidden, 0, 0, activation_kind::identity};
    }
    static constexpr std::size_t scratch_floats(std::size_t) noexcept { return 0; }

    impl() noexcept { reset(); }
    void bind(const void* const* t) noexcept {
      m_wx = static_cast<const wtype*>(t[0]);
      m_wh = static_cast<const wtype*>(t[1]);
      m_b = static_cast<const float*>(t[2]);
    }
    void reset() noexcept {
      for (std::size_t k = 0; k < k_hp; ++k) m_h.v[k] = m_c.v[k] = 0.0f;
      m_flip = false;
    }
    const float* hidden() const noexcept { return m_h.v; }
    const float* cell() const noexcept { return m_c.v; }

    /// proj (k_rows floats, aligned) = b + W_x x for `frames` frames (stride In), row stride k_rows.
    /// One frame takes the mat-vec kernel (partial sums over interleaved inputs: a shorter
    /// dependency chain than the block kernel's one accumulator per row vector).
    void project(const float* x, std::size_t xs, std::size_t frames, float* proj) const noexcept {
      if (frames == 1)
        kernels::template gemv2<storage, k_rows>(proj, m_b, m_wx, x, In, nullptr, nullptr, 0);
      else
        kernels::template gemm<storage, k_rows>(proj, m_b, m_wx, x, xs, In, frames);
    }
    /// One recurrent step from a precomputed projection.
    void step_projected(const float* proj) noexcept {
      if (m_flip)
        kernels::template gemv2<storage, k_rows, true>(m_g.v, proj, m_wh, m_h.v, Hidden, nullptr, nullptr, 0);
      else
        kernels::template gemv2<storage, k_rows, false>(m_g.v, proj, m_wh, m_h.v, Hidden, nullptr, nullptr, 0);
      m_flip = !m_flip;
      kernels::template lstm_cell<math, k_hp>(m_g.v, m_c.v, m_h.v);
    }

    /// reset() followed by step_projected(proj), without the mat-vec: from the zero state
    /// W_h h is exactly zero, so the pre-activations are proj itself and c' = i g (the same
    /// numbers up to the sign of zero sums). Used by the streaming bidirectional layer, which
    /// restarts its backward pass from zero every frame.
    void start_projected(const float* proj) noexcept {
      for (std::size_t k = 0; k < k_hp; ++k) m_c.v[k] = 0.0f;
      kernels::template lstm_cell<math, k_hp>(proj, m_c.v, m_h.v);
      m_flip = true;  // as after reset() and one step
    }

    /// No lookahead: nothing is ever held back (drain() is part of the layer protocol).
    bool drain(float*) noexcept { return false; }
    bool step(const float* x, float* y) noexcept {
      if (m_flip)
        kernels::template gemv2<storage, k_rows, true>(m_g.v, m_b, m_wx, x, In, m_wh, m_h.v, Hidden);
      else
        kernels::template gemv2<storage, k_rows, false>(m_g.v, m_b, m_wx, x, In, m_wh, m_h.v, Hidden);
      m_flip = !m_flip;
      kernels::template lstm_cell<math, k_hp>(m_g.v, m_c.v, m_h.v);
      for (std::size_t k = 0; k < Hidden; ++k) y[k] = m_h.v[k];
      return true;
    }

    /// Offline: y[t*ys + k] = h_t[k]. reverse = run from the last frame to the first.
    void run(const float* x, std::size_t xs, std::size_t n, float* y, std::size_t ys,
             bool reverse) noexcept {
      for (std::size_t done = 0; done < n;) {
        const std::size_t m = (n - done) < k_chunk ? (n - done) : k_chunk;
        const std::size_t first = reverse ? n - done - m : done;
        project(x + first * xs, xs, m, m_proj.v);
        for (std::size_t q = 0; q < m; ++q) {
          const std::size_t local = reverse ? m - 1 - q : q;
          step_projected(m_proj.v + local * k_rows);
          float* yt = y + (first + local) * ys;
          for (std::size_t k = 0; k < Hidden; ++k) yt[k] = m_h.v[k];
        }
        done += m;
      }
    }
    void sequence(const float* x, std::size_t n, float* y, float*) noexcept {
      run(x, In, n, y, Hidden, false);
    }

   private:
    const wtype* m_wx = nullptr;
    const wtype* m_wh = nullptr;
    const float* m_b = nullptr;
    bool m_flip = false;  // this step's mat-vec runs the columns backwards
    detail::fbuf<k_hp> m_h, m_c;
    detail::fbuf<k_rows> m_g;
    detail::fbuf<k_chunk * k_rows> m_proj;
  };
};

}  // namespace s3gaze::net
