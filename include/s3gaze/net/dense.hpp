// SPDX-License-Identifier: MIT
// net/dense.hpp: fully connected layer, y = A(W x + b) (torch.nn.Linear followed by A).
//
// Tensors, Op = pad_to(Out):
//   0  w  [In][Op]  column-major Linear.weight (storage)
//   1  b  [Op]      Linear.bias (fp32)
#pragma once

#include <cstddef>

#include "../config.hpp"
#include "options.hpp"

namespace s3gaze::net {

template <std::size_t In, std::size_t Out, class Activation = identity>
struct dense {
  static_assert(In > 0 && Out > 0, "dense sizes must be positive");
  static constexpr std::size_t k_in = In, k_out = Out;
  static constexpr std::size_t k_op = pad_to(Out);
  static constexpr layer_kind k_kind = layer_kind::dense;
  using activation = Activation;

  template <class O>
  class impl {
   public:
    using storage = typename O::storage;
    using wtype = typename storage::type;
    using kernels = typename O::kernels;
    using math = typename O::math;
    static constexpr std::size_t k_in = In, k_out = Out, k_latency = 0;
    static constexpr bool k_causal = true;
    static constexpr std::size_t k_op = dense::k_op;
    static constexpr std::size_t k_tensors = 2;
    static constexpr std::size_t k_chunk = O::k_chunk;
    static constexpr std::size_t tensor_size(std::size_t i) noexcept {
      return i == 0 ? In * k_op : k_op;
    }
    static constexpr bool tensor_is_matrix(std::size_t i) noexcept { return i == 0; }
    static constexpr layer_info info() noexcept {
      return {layer_kind::dense, In, Out, 0, 0, 0, Activation::k_kind};
    }
    static constexpr std::size_t scratch_floats(std::size_t) noexcept { return 0; }

    void bind(const void* const* t) noexcept {
      m_w = static_cast<const wtype*>(t[0]);
      m_b = static_cast<const float*>(t[1]);
    }
    void reset() noexcept {}
    /// No lookahead: nothing is ever held back (drain() is part of the layer protocol).
    bool drain(float*) noexcept { return false; }
    bool step(const float* x, float* y) noexcept {
      kernels::template gemv2<storage, k_op>(m_y.v, m_b, m_w, x, In, nullptr, nullptr, 0);
      kernels::template activate_inplace<Activation, math, k_op>(m_y.v);
      for (std::size_t k = 0; k < Out; ++k) y[k] = m_y.v[k];
      return true;
    }
    void sequence(const float* x, std::size_t n, float* y, float*) noexcept {
      for (std::size_t done = 0; done < n;) {
        const std::size_t m = (n - done) < k_chunk ? (n - done) : k_chunk;
        kernels::template gemm<storage, k_op>(m_blk.v, m_b, m_w, x + done * In, In, In, m);
        for (std::size_t q = 0; q < m; ++q) {
          float* row = m_blk.v + q * k_op;
          kernels::template activate_inplace<Activation, math, k_op>(row);
          float* yt = y + (done + q) * Out;
          for (std::size_t k = 0; k < Out; ++k) yt[k] = row[k];
        }
        done += m;
      }
    }

   private:
    const wtype* m_w = nullptr;
    const float* m_b = nullptr;
    detail::fbuf<k_op> m_y;
    detail::fbuf<k_chunk * k_op> m_blk;
  };
};

}  // namespace s3gaze::net
