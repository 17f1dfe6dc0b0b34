// SPDX-License-Identifier: MIT
// net/bidirectional.hpp: bidirectional recurrent layer (torch.nn.LSTM/GRU with
// bidirectional=True, one layer). Output per frame: [h_forward(t) | h_backward(t)], 2*Hidden.
//
// Offline (forward_sequence): the backward direction runs from the last frame of the whole
// sequence to the first, exactly as PyTorch does.
//
// Streaming (forward/step) with a fixed lookahead of L = Lookahead frames: after frame t has
// been pushed, the layer emits the output of frame t - L, whose backward half is a backward
// pass from a zero state over frames t, t-1, ..., t-L only (the future beyond L frames is
// cut off). Latency: L frames (L * hop seconds; 10 ms hop -> 10 L ms). Cost per frame: one
// forward step plus L + 1 backward recurrent steps (the backward input projections of the
// last L + 1 frames are kept in a ring, so only the W_hh part is repeated). step() returns
// false for the first L frames. The streamed output therefore equals the offline output
// only when the backward context is truncated the same way; tests compare it against a
// PyTorch reference computed with that truncation (models/reference/make_references.py).
//
// End of stream: after the last frame T-1 has been pushed, the outputs of frames T-L .. T-1
// (all frames if T <= L) are still held. drain(y) emits them one per call, oldest first, and
// returns false when none is left (pending() says how many). Drained frame t's backward half
// runs from a zero state over frames T-1, ..., t: the sequence end truncates the context, so
// these frames equal the offline (whole-sequence) output exactly as PyTorch computes it, up to
// float rounding. Streaming + drain therefore gives one output per input frame. Push no more
// frames after drain() without reset() (drain() leaves the frames it drained consumed).
//
// Tensors: the forward direction's tensors, then the reverse direction's (torch's *_reverse).
#pragma once

#include <cstddef>

#include "../config.hpp"
#include "gru.hpp"
#include "lstm.hpp"
#include "options.hpp"

namespace s3gaze::net {

template <class Rnn, std::size_t Lookahead = 0>
struct bidirectional {
  static constexpr std::size_t k_in = Rnn::k_in, k_hidden = Rnn::k_hidden, k_out = 2 * Rnn::k_hidden;
  static constexpr std::size_t k_lookahead = Lookahead;
  static constexpr layer_kind k_kind =
      Rnn::k_kind == layer_kind::lstm ? layer_kind::bilstm : layer_kind::bigru;
  static_assert(Rnn::k_kind == layer_kind::lstm || Rnn::k_kind == layer_kind::gru,
                "bidirectional wraps net::lstm or net::gru");

  template <class O>
  class impl {
    using rnn = typename Rnn::template impl<O>;

   public:
    static constexpr std::size_t k_in = Rnn::k_in, k_out = 2 * Rnn::k_hidden;
    static constexpr std::size_t k_latency = Lookahead;
    static constexpr bool k_causal = false;
    static constexpr std::size_t k_tensors = 2 * rnn::k_tensors;
    static constexpr std::size_t H = Rnn::k_hidden, k_rows = rnn::k_rows, k_ring = Lookahead + 1;
    static constexpr std::size_t tensor_size(std::size_t i) noexcept {
      return rnn::tensor_size(i % rnn::k_tensors);
    }
    static constexpr bool tensor_is_matrix(std::size_t i) noexcept {
      return rnn::tensor_is_matrix(i % rnn::k_tensors);
    }
    static constexpr layer_info info() noexcept {
      return {bidirectional::k_kind, k_in, k_out, H, 0, 0, activation_kind::identity};
    }
    static constexpr std::size_t scratch_floats(std::size_t) noexcept { return 0; }

    void bind(const void* const* t) noexcept {
      m_fwd.bind(t);
      m_bwd.bind(t + rnn::k_tensors);
    }
    void reset() noexcept {
      m_fwd.reset();
      m_bwd.reset();
      m_t = 0;
      m_out = 0;
    }

    /// Outputs still held by the lookahead (frames pushed but not emitted).
    std::size_t pending() const noexcept { return m_t - m_out; }

    bool step(const float* x, float* y) noexcept {
      const std::size_t slot = m_t % k_ring;
      m_bwd.project(x, k_in, 1, m_pb.v + slot * k_rows);
      ++m_t;
      if (m_t < k_ring) {
        m_fwd.step(x, m_hf.v + slot * H);
        return false;
      }
      // frame t - L, backward over t .. t - L. The forward step (independent of the backward
      // chain, and writing another ring slot than frame t - L's) is issued after the first
      // backward step, so the CPU overlaps it with the latency-bound backward recurrence.
      emit(m_t - k_ring, y, x, m_hf.v + slot * H);
      return true;
    }

    /// End of stream: emits the oldest held output (see the header comment); false when none.
    bool drain(float* y) noexcept {
      if (m_out >= m_t) return false;
      emit(m_out, y);  // backward over T-1 .. m_out (fewer than L + 1 frames)
      return true;
    }

    void sequence(const float* x, std::size_t n, float* y, float*) noexcept {
      m_fwd.run(x, k_in, n, y, k_out, false);
      m_bwd.reset();
      m_bwd.run(x, k_in, n, y + H, k_out, true);
    }

   private:
    // Output of frame tau (m_t - k_ring <= tau < m_t): forward half from the ring, backward
    // half from a zero state over frames m_t - 1, ..., tau (their projections are in the ring).
    // fx, fy: when not null, the forward direction's step for the newest frame runs after the
    // first backward step (see step()).
    void emit(std::size_t tau, float* y, const float* fx = nullptr, float* fy = nullptr) noexcept {
      std::size_t frame = m_t - 1;  // >= tau
      if constexpr (Rnn::k_kind == layer_kind::lstm) {
        m_bwd.start_projected(m_pb.v + (frame % k_ring) * k_rows);
      } else {
        m_bwd.reset();
        m_bwd.step_projected(m_pb.v + (frame % k_ring) * k_rows);
      }
      if (fx) m_fwd.step(fx, fy);
      while (frame-- > tau) m_bwd.step_projected(m_pb.v + (frame % k_ring) * k_rows);
      const float* hf = m_hf.v + (tau % k_ring) * H;
      const float* hb = m_bwd.hidden();
      for (std::size_t k = 0; k < H; ++k) {
        y[k] = hf[k];
        y[H + k] = hb[k];
      }
      m_out = tau + 1;
    }

    rnn m_fwd, m_bwd;
    std::size_t m_t = 0, m_out = 0;
    detail::fbuf<k_ring * H> m_hf;
    detail::fbuf<k_ring * k_rows> m_pb;
  };
};

}  // namespace s3gaze::net
