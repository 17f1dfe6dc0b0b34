// SPDX-License-Identifier: MIT
// net/gru.hpp: GRU layer, PyTorch semantics (torch.nn.GRU, one layer, one direction).
//
//   r = sigma(W_ir x + b_ir + W_hr h + b_hr)
//   z = sigma(W_iz x + b_iz + W_hz h + b_hz)
//   n = tanh (W_in x + b_in + r * (W_hn h + b_hn))     <- PyTorch's n-gate: r multiplies the
//   h' = (1 - z) n + z h                                  whole recurrent term including b_hn
// Gate order r, z, n as in torch's weight_ih_l0. Initial state h = 0.
//
// Tensors, Hp = pad_to(Hidden):
//   0  w_x   [In][3][Hp]      column-major W_ih                    (storage)
//   1  w_h   [Hidden][3][Hp]  column-major W_hh                    (storage)
//   2  b_x   [3][Hp]          [b_ir + b_hr | b_iz + b_hz | b_in]   (fp32)
//   3  b_hn  [Hp]                                                  (fp32)
#pragma once

#include <cstddef>

#include "../config.hpp"
#include "options.hpp"

namespace s3gaze::net {

template <std::size_t In, std::size_t Hidden>
struct gru {
  static_assert(In > 0 && Hidden > 0, "gru sizes must be positive");
  static constexpr std::size_t k_in = In, k_out = Hidden, k_hidden = Hidden;
  static constexpr std::size_t k_hp = pad_to(Hidden), k_rows = 3 * k_hp;
  static constexpr layer_kind k_kind = layer_kind::gru;

  template <class O>
  class impl {
   public:
    using storage = typename O::storage;
    using wtype = typename storage::type;
    using kernels = typename O::kernels;
    using math = typename O::math;
    static constexpr std::size_t k_in = In, k_out = Hidden, k_latency = 0;
    static constexpr bool k_causal = true;
    static constexpr std::size_t k_hp = gru::k_hp, k_rows = gru::k_rows;
    static constexpr std::size_t k_tensors = 4;
    static constexpr std::size_t k_chunk = O::k_chunk;
    static constexpr std::size_t tensor_size(std::size_t i) noexcept {
      return i == 0 ? In * k_rows : (i == 1 ? Hidden * k_rows : (i == 2 ? k_rows : k_hp));
    }
    static constexpr bool tensor_is_matrix(std::size_t i) noexcept { return i < 2; }
    static constexpr layer_info info() noexcept {
      return {layer_kind::gru, In, Hidden, Hidden, 0, 0, activation_kind::identity};
    }
    static constexpr std::size_t scratch_floats(std::size_t) noexcept { return 0; }

    impl() noexcept { reset(); }
    void bind(const void* const* t) noexcept {
      m_wx = static_cast<const wtype*>(t[0]);
      m_wh = static_cast<const wtype*>(t[1]);
      m_bx = static_cast<const float*>(t[2]);
      m_bhn = static_cast<const float*>(t[3]);
    }
    void reset() noexcept {
      for (std::size_t k = 0; k < k_hp; ++k) m_h.v[k] = 0.0f;
      m_flip = false;
    }
    const float* hidden() const noexcept { return m_h.v; }

    void project(const float* x, std::size_t xs, std::size_t frames, float* proj) const noexcept {
      kernels::template gemm<storage, k_rows>(proj, m_bx, m_wx, x, xs, In, frames);
    }
    // Every other step runs the recurrent mat-vec backwards (cache reuse, see lstm.hpp).
    void step_projected(const float* proj) noexcept {
      if (m_flip)
        kernels::template gemv2<storage, k_rows, true>(m_gh.v, nullptr, m_wh, m_h.v, Hidden, nullptr, nullptr, 0);
      else
        kernels::template gemv2<storage, k_rows, false>(m_gh.v, nullptr, m_wh, m_h.v, Hidden, nullptr, nullptr, 0);
      m_flip = !m_flip;
      kernels::template gru_cell<math, k_hp>(proj, m_gh.v, m_bhn, m_h.v);
    }
    /// No lookahead: nothing is ever held back (drain() is part of the layer protocol).
    bool drain(float*) noexcept { return false; }
    bool step(const float* x, float* y) noexcept {
      kernels::template gemv2<storage, k_rows>(m_gx.v, m_bx, m_wx, x, In, nullptr, nullptr, 0);
      step_projected(m_gx.v);
      for (std::size_t k = 0; k < Hidden; ++k) y[k] = m_h.v[k];
      return true;
    }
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
    const float* m_bx = nullptr;
    const float* m_bhn = nullptr;
    bool m_flip = false;
    detail::fbuf<k_hp> m_h;
    detail::fbuf<k_rows> m_gx, m_gh;
    detail::fbuf<k_chunk * k_rows> m_proj;
  };
};

}  // namespace s3gaze::net
