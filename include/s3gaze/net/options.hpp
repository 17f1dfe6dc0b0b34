// SPDX-License-Identifier: MIT
// net/options.hpp: compile-time options of a net::basic_model, and the layer protocol.
//
// Options is a policy struct; derive from default_options and override what you need:
//   struct my_opts : net::default_options { using storage = net::bf16; using math = net::fast_math; };
//   using m = net::basic_model<my_opts, 65, 1, net::lstm<65, 64>, net::dense<64, 1, net::sigmoid>>;
// Members:
//   value_type  float (the only supported arithmetic type)
//   storage     fp32 | fp16 | bf16: how weight matrices are stored (biases are always fp32)
//   math        exact_math | fast_math (activations/sigmoid/tanh in cells)
//   kernels     simd_kernels (the compile-time architecture) | scalar_kernels (reference) |
//               bf16dot_kernels (only where S3GAZE_NET_HAS_BF16DOT, i.e. compiled for AVX-512
//               BF16: bf16 tables through vdpbf16ps, inputs rounded to bf16 too; ~2x faster
//               offline, own tolerance, see simd/kernels.hpp)
//   k_chunk     frames per block in offline forward_sequence (input projections are computed
//               for a block at once; the buffers live in the layer objects)
//
// Layer protocol (each layer descriptor L, e.g. net::lstm<65, 64>, has `template <class O> class
// impl`, the object that holds state; users do not call it directly):
//   k_in, k_out              input/output widths (floats per frame)
//   k_latency                frames of delay in streaming use (0 except lookahead layers)
//   k_causal                 output of frame t depends only on frames <= t + k_latency and the
//                            offline pass can run block by block (false for full bidirectional
//                            and for attention with lookahead: they need the whole sequence)
//   k_tensors                number of weight tensors; tensor_size(i) elements each;
//                            tensor_is_matrix(i): stored in `storage` (else fp32)
//   bind(const void* const*) point at tensors (never copies)
//   reset()                  clear the recurrent state
//   step(x, y) -> bool       streaming, one frame; false while the lookahead fills
//   drain(y) -> bool         end of stream: emits the oldest output still held by the
//                            lookahead; false when none is left (always false without lookahead)
//   sequence(x, n, y, scratch)  offline over n frames (scratch: scratch_floats(n) floats,
//                            64-byte aligned; only non-causal layers use it)
#pragma once

#include <cstddef>

#include "activations.hpp"
#include "simd/arch.hpp"
#include "simd/kernels.hpp"

namespace s3gaze::net {

struct default_options {
  using value_type = float;
  using storage = fp32;
  using math = exact_math;
  using kernels = default_kernels;
  static constexpr std::size_t k_chunk = 32;
};

/// Shorthand: options<bf16, fast_math> etc.
template <class Storage = fp32, class Math = exact_math, class Kernels = default_kernels>
struct options : default_options {
  using storage = Storage;
  using math = Math;
  using kernels = Kernels;
};

/// What a layer is, for run-time weight loading and checks (io::load_net_weights).
enum class layer_kind : unsigned char { dense, lstm, gru, bilstm, bigru, attention };

struct layer_info {
  layer_kind kind;
  std::size_t in;      ///< input width
  std::size_t out;     ///< output width
  std::size_t hidden;  ///< hidden size per direction (lstm/gru), 0 otherwise
  std::size_t window;  ///< attention window, 0 otherwise
  std::size_t heads;   ///< attention heads, 0 otherwise
  activation_kind activation;  ///< dense activation
};

namespace detail {
/// 64-byte aligned storage helper.
template <std::size_t N>
struct alignas(64) fbuf {
  float v[N > 0 ? N : 1];
};
}  // namespace detail

}  // namespace s3gaze::net
