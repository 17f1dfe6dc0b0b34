// SPDX-License-Identifier: MIT
// net/model.hpp: a network assembled at compile time from layer descriptors.
//
//   using aversion = net::model<float, 134, 1, net::lstm<134, 64>, net::dense<64, 1, net::sigmoid>>;
//   aversion m;
//   m.bind<s3gaze::models::aversion_v1>();       // embedded generated header, read in place
//   bool ready = m.forward(frame_in, &p);        // streaming: one frame, noexcept, no allocation
//   m.forward_sequence(x, frames, y);            // offline: batched input projections
//
// net::model<T, In, Out, Layers...> = basic_model<default_options, In, Out, Layers...> (T must be
// float). basic_model<Options, ...> takes an options struct (net/options.hpp: storage, math
// policy, kernels, block size). Layer widths are checked at compile time: In == first layer's
// input, each layer's output == the next one's input, last output == Out.
//
// Weights are bound, never copied:
//  - bind<W>() with a generated weight struct (models/tools/export_weights.py): the tensor count,
//    every tensor size, the storage type and the input/output widths are checked by
//    static_assert, so a header for another architecture does not compile;
//  - bind(const weight_table&) with tables loaded at run time (io::load_net_weights, into a
//    caller-owned buffer); the same checks at run time, returning status::invalid_argument.
// The tables must outlive the model's use of them.
//
// Input normalisation: when the bound weights carry input_mean / input_std (both In floats),
// every input frame is replaced by (x - mean) / std before the first layer.
//
// Streaming: forward(in, out) pushes one input frame. It returns true when `out` received an
// output frame: the output of input frame t - k_latency, where k_latency is the sum of the
// layers' lookaheads (0 for LSTM/GRU/dense models, which always return true).
// End of stream: after the last frame, `while (m.flush(out)) use(out);` emits the k_latency
// outputs still held by the lookahead layers (bidirectional, attention), oldest first; their
// context is cut at the last pushed frame, as the offline pass cuts it at the sequence end.
// Streaming + flush gives one output per input frame. reset() before streaming again.
//
// Offline:
//  - forward_sequence(in, frames, out): for models whose layers are all block-wise (k_causal:
//    LSTM, GRU, dense). Processes k_chunk frames at a time through all layers; all buffers live
//    in the model object. Resets the state first; leaves the state after the last frame.
//  - forward_sequence(in, frames, out, workspace): any model, including full bidirectional
//    layers and attention with lookahead; layer by layer over the whole sequence.
//    workspace_floats(frames) floats, 64-byte aligned. Returns invalid_argument otherwise.
//  Offline output has one frame per input frame (no latency): the bidirectional layers see the
//  whole sequence, as in PyTorch.
// Not guaranteed: bit-identity between streaming and offline (the sums associate differently;
// the difference is float rounding, ~1e-7, tested <= 1e-5), or between SIMD architectures.
#pragma once

#include <cstddef>
#include <cstdint>
#include <tuple>
#include <type_traits>
#include <utility>

#include "../config.hpp"
#include "../core/span.hpp"
#include "../core/status.hpp"
#include "options.hpp"

namespace s3gaze::net {

/// Weight tensors bound at run time (io::load_net_weights fills one).
struct weight_table {
  static constexpr std::size_t k_max_tensors = 64;
  const void* tensors[k_max_tensors] = {};
  std::size_t sizes[k_max_tensors] = {};
  std::size_t count = 0;
  storage_kind storage = storage_kind::fp32;
  const float* input_mean = nullptr;  ///< null: no normalisation
  const float* input_std = nullptr;
  std::size_t input_size = 0;
};

namespace detail {
template <std::size_t N>
struct tensor_meta {
  std::size_t size[N > 0 ? N : 1] = {};
  bool matrix[N > 0 ? N : 1] = {};
};
constexpr std::size_t cmax(std::size_t a, std::size_t b) noexcept { return a > b ? a : b; }
template <std::size_t In, std::size_t Out, class... L>
constexpr bool widths_chain() noexcept {
  constexpr std::size_t ins[] = {L::k_in...};
  constexpr std::size_t outs[] = {L::k_out...};
  constexpr std::size_t n = sizeof...(L);
  if (ins[0] != In || outs[n - 1] != Out) return false;
  for (std::size_t i = 0; i + 1 < n; ++i)
    if (outs[i] != ins[i + 1]) return false;
  return true;
}
template <std::size_t N, class... L>
constexpr tensor_meta<N> make_tensor_meta() noexcept {
  tensor_meta<N> m{};
  std::size_t i = 0;
  auto add = [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    for (std::size_t k = 0; k < T::k_tensors; ++k, ++i) {
      m.size[i] = T::tensor_size(k);
      m.matrix[i] = T::tensor_is_matrix(k);
    }
  };
  (add(static_cast<L*>(nullptr)), ...);
  return m;
}
template <class T>
struct options_for {
  static_assert(std::is_same_v<T, float>, "net::model supports float only");
  using type = default_options;
};
}  // namespace detail

template <class Options, std::size_t In, std::size_t Out, class... Layers>
class basic_model {
  static_assert(sizeof...(Layers) > 0, "a model needs at least one layer");
  using layers_tuple = std::tuple<typename Layers::template impl<Options>...>;
  template <std::size_t I>
  using layer_t = std::tuple_element_t<I, layers_tuple>;

  static_assert(detail::widths_chain<In, Out, Layers...>(),
                "layer widths do not chain: model In must equal the first layer's input, each "
                "layer's output the next layer's input, and the last output Out");

 public:
  using options_type = Options;
  using value_type = float;
  using storage = typename Options::storage;
  using kernels = typename Options::kernels;
  static constexpr std::size_t k_in = In, k_out = Out, k_layers = sizeof...(Layers);
  static constexpr std::size_t k_chunk = Options::k_chunk;
  static constexpr std::size_t k_latency = (std::size_t{0} + ... + Layers::template impl<Options>::k_latency);
  static constexpr bool k_causal = (true && ... && Layers::template impl<Options>::k_causal);
  static constexpr std::size_t k_tensors = (std::size_t{0} + ... + Layers::template impl<Options>::k_tensors);
  static constexpr std::size_t k_max_width = detail::cmax(In, (std::size_t{0} + ... + Layers::k_out));

 private:
  static constexpr detail::tensor_meta<k_tensors> k_meta =
      detail::make_tensor_meta<k_tensors, typename Layers::template impl<Options>...>();
  static constexpr std::size_t k_first_tensor[] = {Layers::template impl<Options>::k_tensors...};

  template <class W>
  static constexpr bool sizes_match() noexcept {
    if (sizeof(W::k_tensor_sizes) / sizeof(W::k_tensor_sizes[0]) != k_tensors) return false;
    for (std::size_t i = 0; i < k_tensors; ++i)
      if (W::k_tensor_sizes[i] != k_meta.size[i]) return false;
    return true;
  }

 public:
  /// Elements of tensor i in kernel layout (what a generated header / loader must provide).
  static constexpr std::size_t tensor_size(std::size_t i) noexcept { return k_meta.size[i]; }
  /// True when tensor i is a weight matrix (stored in `storage`), false for fp32 vectors.
  static constexpr bool tensor_is_matrix(std::size_t i) noexcept { return k_meta.matrix[i]; }
  /// Description of layer i (for loaders and diagnostics).
  static constexpr layer_info layer(std::size_t i) noexcept {
    constexpr layer_info infos[] = {Layers::template impl<Options>::info()...};
    return infos[i];
  }
  /// Floats a caller-owned buffer needs to hold every tensor of this model in kernel layout
  /// (16-bit tensors take half), plus the normalisation arrays and 64 bytes of alignment slack.
  static constexpr std::size_t weight_buffer_floats() noexcept {
    std::size_t n = k_pad;  // alignment slack
    for (std::size_t i = 0; i < k_tensors; ++i) {
      const std::size_t elems = k_meta.size[i];
      const std::size_t f = (tensor_is_matrix(i) && sizeof(typename storage::type) == 2) ? (elems + 1) / 2 : elems;
      n += pad_to(f);
    }
    return n + 2 * pad_to(In);
  }

  basic_model() noexcept = default;

  /// Binds an embedded weight struct (generated header); checked at compile time.
  template <class W>
  void bind() noexcept {
    static_assert(W::k_input_size == In, "weights were made for another input width");
    static_assert(W::k_output_size == Out, "weights were made for another output width");
    static_assert(std::is_same_v<typename W::storage, storage>,
                  "weights storage (fp32/fp16/bf16) differs from the model options' storage");
    static_assert(sizeof(W::k_tensor_sizes) / sizeof(W::k_tensor_sizes[0]) == k_tensors,
                  "weights have a different number of tensors than this model's layers");
    static_assert(sizes_match<W>(), "weight tensor sizes differ from this model's layers");
    bind_tensors(W::k_tensors);
    if constexpr (W::k_has_normalization) {
      m_mean = W::input_mean;
      m_std = W::input_std;
    } else {
      m_mean = m_std = nullptr;
    }
    m_bound = true;
    reset();
  }

  /// Binds run-time tables; invalid_argument if count, sizes, storage or widths differ.
  status bind(const weight_table& t) noexcept {
    if (t.count != k_tensors || t.storage != storage::k_kind) return status::invalid_argument;
    for (std::size_t i = 0; i < k_tensors; ++i)
      if (t.sizes[i] != k_meta.size[i] || t.tensors[i] == nullptr) return status::invalid_argument;
    if ((t.input_mean != nullptr) != (t.input_std != nullptr)) return status::invalid_argument;
    if (t.input_mean && t.input_size != In) return status::invalid_argument;
    bind_tensors(t.tensors);
    m_mean = t.input_mean;
    m_std = t.input_std;
    m_bound = true;
    reset();
    return status::ok;
  }

  bool bound() const noexcept { return m_bound; }
  bool normalizes_input() const noexcept { return m_mean != nullptr; }

  /// Clears all recurrent state and lookahead buffers.
  void reset() noexcept {
    std::apply([](auto&... l) { (l.reset(), ...); }, m_layers);
  }

  /// Streaming: pushes one frame (In floats), writes Out floats when it returns true.
  bool forward(const float* in, float* out) noexcept {
    S3GAZE_ASSERT(m_bound, "net::model used before bind()");
    const float* x = in;
    if (m_mean) {
      for (std::size_t k = 0; k < In; ++k) m_norm.v[k] = (in[k] - m_mean[k]) / m_std[k];
      x = m_norm.v;
    }
    return step_from<0>(x, out);
  }

  /// End of stream: writes the oldest output still held by the lookahead layers and returns
  /// true; false when none is left (at most k_latency outputs; always false when k_latency is 0).
  bool flush(float* out) noexcept {
    S3GAZE_ASSERT(m_bound, "net::model used before bind()");
    return flush_from<0>(out);
  }

  /// Offline over `frames` frames (block-wise models only; see the header comment).
  void forward_sequence(const float* in, std::size_t frames, float* out) noexcept {
    static_assert(k_causal,
                  "this model has non-block-wise layers (bidirectional/attention lookahead): use "
                  "forward_sequence(in, frames, out, workspace) with workspace_floats(frames)");
    S3GAZE_ASSERT(m_bound, "net::model used before bind()");
    reset();
    for (std::size_t done = 0; done < frames;) {
      const std::size_t m = (frames - done) < k_chunk ? (frames - done) : k_chunk;
      const float* x = in + done * In;
      if (m_mean) {
        for (std::size_t f = 0; f < m; ++f)
          for (std::size_t k = 0; k < In; ++k)
            m_cnorm.v[f * In + k] = (x[f * In + k] - m_mean[k]) / m_std[k];
        x = m_cnorm.v;
      }
      chunk_from<0>(x, m, out + done * Out);
      done += m;
    }
  }

  /// Workspace (floats) forward_sequence(in, frames, out, workspace) needs.
  static constexpr std::size_t workspace_floats(std::size_t frames) noexcept {
    std::size_t scratch = 0;
    ((scratch = detail::cmax(scratch, Layers::template impl<Options>::scratch_floats(frames))), ...);
    return pad_to(frames * In) + 2 * pad_to(frames * k_max_width) + pad_to(scratch);
  }

  /// Offline over the whole sequence, any model (workspace: workspace_floats(frames) floats,
  /// 64-byte aligned).
  status forward_sequence(const float* in, std::size_t frames, float* out,
                          span<float> workspace) noexcept {
    S3GAZE_ASSERT(m_bound, "net::model used before bind()");
    if (workspace.size() < workspace_floats(frames) ||
        (reinterpret_cast<std::uintptr_t>(workspace.data()) % 64) != 0)
      return status::invalid_argument;
    reset();
    if (frames == 0) return status::ok;
    float* ws = workspace.data();
    float* norm = ws;
    float* a = norm + pad_to(frames * In);
    float* b = a + pad_to(frames * k_max_width);
    float* scratch = b + pad_to(frames * k_max_width);
    const float* x = in;
    if (m_mean) {
      for (std::size_t f = 0; f < frames; ++f)
        for (std::size_t k = 0; k < In; ++k)
          norm[f * In + k] = (in[f * In + k] - m_mean[k]) / m_std[k];
      x = norm;
    }
    whole_from<0>(x, frames, out, a, b, scratch);
    return status::ok;
  }

  /// Layer I's state object (tests and diagnostics).
  template <std::size_t I>
  const layer_t<I>& layer_state() const noexcept {
    return std::get<I>(m_layers);
  }

 private:
  void bind_tensors(const void* const* t) noexcept {
    bind_layers(t, std::make_index_sequence<sizeof...(Layers)>{});
  }
  template <std::size_t... I>
  void bind_layers(const void* const* t, std::index_sequence<I...>) noexcept {
    std::size_t off = 0;
    ((std::get<I>(m_layers).bind(t + off), off += k_first_tensor[I]), ...);
  }

  template <std::size_t I>
  bool step_from(const float* x, float* out) noexcept {
    auto& l = std::get<I>(m_layers);
    if constexpr (I + 1 == sizeof...(Layers)) {
      return l.step(x, out);
    } else {
      float* tmp = m_sbuf[I % 2].v;
      if (!l.step(x, tmp)) return false;
      return step_from<I + 1>(tmp, out);
    }
  }
  // Layers before I have nothing left: drains layer I, pushing what it emits through the rest
  // of the model, until one output comes out the end; then moves on to layer I + 1.
  template <std::size_t I>
  bool flush_from(float* out) noexcept {
    auto& l = std::get<I>(m_layers);
    if constexpr (I + 1 == sizeof...(Layers)) {
      return l.drain(out);
    } else {
      float* tmp = m_sbuf[I % 2].v;
      while (l.drain(tmp))
        if (step_from<I + 1>(tmp, out)) return true;
      return flush_from<I + 1>(out);
    }
  }
  template <std::size_t I>
  void chunk_from(const float* x, std::size_t m, float* out) noexcept {
    auto& l = std::get<I>(m_layers);
    if constexpr (I + 1 == sizeof...(Layers)) {
      l.sequence(x, m, out, nullptr);
    } else {
      float* tmp = m_cbuf[I % 2].v;
      l.sequence(x, m, tmp, nullptr);
      chunk_from<I + 1>(tmp, m, out);
    }
  }
  template <std::size_t I>
  void whole_from(const float* x, std::size_t n, float* out, float* a, float* b,
                  float* scratch) noexcept {
    auto& l = std::get<I>(m_layers);
    if constexpr (I + 1 == sizeof...(Layers)) {
      l.sequence(x, n, out, scratch);
    } else {
      l.sequence(x, n, a, scratch);
      whole_from<I + 1>(a, n, out, b, a, scratch);
    }
  }

  layers_tuple m_layers;
  const float* m_mean = nullptr;
  const float* m_std = nullptr;
  bool m_bound = false;
  detail::fbuf<pad_to(In)> m_norm;
  detail::fbuf<pad_to(k_max_width)> m_sbuf[2];
  detail::fbuf<k_causal ? k_chunk * In : 1> m_cnorm;
  detail::fbuf<k_causal ? k_chunk * k_max_width : 1> m_cbuf[2];
};

/// net::model<float, In, Out, Layers...>: default options (fp32 weights, exact math, SIMD).
template <class T, std::size_t In, std::size_t Out, class... Layers>
using model = basic_model<typename detail::options_for<T>::type, In, Out, Layers...>;

}  // namespace s3gaze::net
