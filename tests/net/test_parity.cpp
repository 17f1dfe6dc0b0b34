// SPDX-License-Identifier: MIT
// PyTorch 1.13 parity: every layer type against references made by torch (tests/data/net/,
// models/reference/make_references.py), through the embedded generated headers and the run-time
// JSON loader, streaming and offline.
//
// Tolerance 1e-5 absolute (the requirement). Float32 torch itself differs from a
// float64 evaluation of the same LSTM by 5.8e-8 over these 500 frames (measured when
// tests/data/net/lstm_h64.json was made), and our sums associate differently from torch's, so a correct float32 runtime
// lands around 1e-7; 1e-5 leaves room for 500 frames of recurrence while catching any wrong
// gate order, bias or convention (those give errors of 1e-2 or more).
#include <catch2/catch.hpp>

#include <s3gaze/io/net_weights.hpp>
#include <s3gaze/models/test_attention.hpp>
#include <s3gaze/models/test_bigru.hpp>
#include <s3gaze/models/test_bilstm.hpp>
#include <s3gaze/models/test_dense_identity.hpp>
#include <s3gaze/models/test_dense_relu.hpp>
#include <s3gaze/models/test_dense_sigmoid.hpp>
#include <s3gaze/models/test_dense_tanh.hpp>
#include <s3gaze/models/test_gru.hpp>
#include <s3gaze/models/test_lstm_h64.hpp>
#include <s3gaze/models/test_lstm_h64_bf16.hpp>
#include <s3gaze/models/test_lstm_h64_fp16.hpp>
#include <s3gaze/models/test_rhythm.hpp>
#include <s3gaze/models/test_stack2.hpp>
#include <s3gaze/net/net.hpp>

#include <memory>

#include "net_test_util.hpp"
#include "support/alloc_counter.hpp"

using namespace s3gaze;
using net_test::flat;
using net_test::max_abs_diff;

namespace {

struct reference {
  nlohmann::json doc;
  std::vector<float> input, output, output_stream;
  std::size_t frames = 0, in_w = 0, out_w = 0, stream_frames = 0;
  double tol = 0.0;
};

reference load(const std::string& file, const char* out_key = "output") {
  reference r;
  r.doc = net_test::load_ref(file);
  std::size_t rows = 0, cols = 0;
  if (r.doc.contains("input")) r.input = flat(r.doc["input"], r.frames, r.in_w);
  if (r.doc.contains(out_key)) r.output = flat(r.doc[out_key], rows, r.out_w);
  if (rows != r.frames) r.output.clear();
  if (r.doc.contains("output_stream")) r.output_stream = flat(r.doc["output_stream"], r.stream_frames, cols);
  if (r.doc.contains("tolerance")) r.tol = r.doc["tolerance"].get<double>();
  return r;
}

// Streams every frame; compares the emitted frames (delayed by M::k_latency) with `ref`
// (rows = frames of the reference). Returns the max abs error; counts compared frames.
template <class M>
double stream_error(M& m, const reference& r, const std::vector<float>& ref, std::size_t ref_rows,
                    std::size_t& compared) {
  m.reset();
  std::vector<float> y(M::k_out);
  double err = 0.0;
  compared = 0;
  std::size_t emitted = 0;
  for (std::size_t t = 0; t < r.frames; ++t) {
    if (!m.forward(r.input.data() + t * M::k_in, y.data())) {
      CHECK(t < M::k_latency);
      continue;
    }
    CHECK(t - emitted == M::k_latency);  // output frame = input frame - latency
    if (emitted < ref_rows) {
      err = std::max(err, max_abs_diff(y.data(), ref.data() + emitted * M::k_out, M::k_out));
      ++compared;
    }
    ++emitted;
  }
  return err;
}

template <class M>
double offline_error(M& m, const reference& r) {
  std::vector<float> y(r.frames * M::k_out, -99.0f);
  if constexpr (M::k_causal) {
    m.forward_sequence(r.input.data(), r.frames, y.data());
  } else {
    net_test::aligned_buffer ws(M::workspace_floats(r.frames));
    REQUIRE(m.forward_sequence(r.input.data(), r.frames, y.data(), span<float>(ws.p, ws.n)) ==
            status::ok);
  }
  return max_abs_diff(y.data(), r.output.data(), r.frames * M::k_out);
}

template <class M>
void require_ref(const reference& r) {
  REQUIRE(r.frames >= 500);
  REQUIRE(r.in_w == M::k_in);
  REQUIRE(r.out_w == M::k_out);
  REQUIRE(r.output.size() == r.frames * M::k_out);
  REQUIRE(r.tol == Approx(1e-5));
}

// Runs the four combinations (embedded/run-time x streaming/offline) for a model whose
// streaming output equals the offline one up to its latency.
template <class W>
void check_all(const std::string& file, const std::string& arch = "",
               const char* out_key = "output", bool stream_uses_output_stream = false) {
  using M = typename W::model;
  const reference r = load(file, out_key);
  require_ref<M>(r);
  const std::vector<float>& sref = stream_uses_output_stream ? r.output_stream : r.output;
  const std::size_t srows = stream_uses_output_stream ? r.stream_frames : r.frames;
  REQUIRE(sref.size() == srows * M::k_out);

  auto emb = std::make_unique<M>();
  emb->template bind<W>();
  auto run = std::make_unique<M>();
  std::vector<float> buf(M::weight_buffer_floats());
  auto table = io::load_net_weights<M>(net_test::data_path(file), buf, arch);
  INFO((table ? std::string("loaded") : table.err().message()));
  REQUIRE(table);
  REQUIRE(run->bind(*table) == status::ok);

  std::size_t n1 = 0, n2 = 0;
  const double e_emb_stream = stream_error(*emb, r, sref, srows, n1);
  const double e_run_stream = stream_error(*run, r, sref, srows, n2);
  const double e_emb_off = offline_error(*emb, r);
  const double e_run_off = offline_error(*run, r);
  INFO(file << ": embedded stream " << e_emb_stream << ", run-time stream " << e_run_stream
            << ", embedded offline " << e_emb_off << ", run-time offline " << e_run_off
            << " (frames compared streaming: " << n1 << ")");
  WARN(file << " [" << out_key << "] max abs error vs torch: embedded stream " << e_emb_stream
             << ", run-time stream " << e_run_stream << ", embedded offline " << e_emb_off
             << ", run-time offline " << e_run_off << " (" << n1 << " streamed frames)");
  CHECK(n1 == std::min(srows, r.frames - M::k_latency));
  CHECK(n1 >= 490);
  CHECK(n2 == n1);
  CHECK(e_emb_stream <= r.tol);
  CHECK(e_run_stream <= r.tol);
  CHECK(e_emb_off <= r.tol);
  CHECK(e_run_off <= r.tol);
}

}  // namespace

TEST_CASE("lstm(65,64)+dense(sigmoid) matches torch (shared reference)", "[net][lstm][parity]") {
  check_all<models::test_lstm_h64>("lstm_h64.json");
}

TEST_CASE("lstm hidden state matches torch frame by frame", "[net][lstm][parity]") {
  using W = models::test_lstm_h64;
  using M = W::model;
  const reference r = load("lstm_h64.json");
  require_ref<M>(r);
  std::size_t rows = 0, cols = 0;
  const std::vector<float> hidden = flat(r.doc["hidden"], rows, cols);
  REQUIRE(rows == r.frames);
  REQUIRE(cols == 64);
  auto m = std::make_unique<M>();
  m->bind<W>();
  float y = 0.0f;
  double err = 0.0;
  for (std::size_t t = 0; t < r.frames; ++t) {
    REQUIRE(m->forward(r.input.data() + t * 65, &y));
    err = std::max(err, max_abs_diff(m->layer_state<0>().hidden(), hidden.data() + t * 64, 64));
  }
  INFO("max hidden error " << err);
  CHECK(err <= r.tol);
}

TEST_CASE("gru matches torch", "[net][gru][parity]") { check_all<models::test_gru>("gru.json"); }

TEST_CASE("2-layer lstm stack with input normalisation matches torch", "[net][lstm][parity]") {
  static_assert(models::test_stack2::k_has_normalization, "stack2 reference carries mean/std");
  check_all<models::test_stack2>("stack2.json");
}

TEST_CASE("bidirectional lstm: offline = torch, streaming = torch with lookahead 4",
          "[net][bidirectional][parity]") {
  static_assert(models::test_bilstm::model::k_latency == 4, "lookahead 4");
  check_all<models::test_bilstm>("bilstm.json", "", "output", true);
}

TEST_CASE("bidirectional gru: offline = torch, streaming = torch with lookahead 3",
          "[net][bidirectional][gru][parity]") {
  static_assert(models::test_bigru::model::k_latency == 3, "lookahead 3");
  check_all<models::test_bigru>("bigru.json", "", "output", true);
}

namespace {
// Streams every frame, then flushes: one output per input frame, compared with the reference's
// "output_stream_full" (torch with the backward context cut at t + L and at the sequence end,
// make_references.py). Embedded and run-time-loaded weights; no allocation in push or flush.
template <class W>
void check_flush(const std::string& file) {
  using M = typename W::model;
  const reference r = load(file);
  require_ref<M>(r);
  std::size_t rows = 0, cols = 0;
  const std::vector<float> full = flat(r.doc["output_stream_full"], rows, cols);
  REQUIRE(rows == r.frames);
  REQUIRE(cols == M::k_out);
  auto emb = std::make_unique<M>();
  emb->template bind<W>();
  auto run = std::make_unique<M>();
  std::vector<float> buf(M::weight_buffer_floats());
  auto table = io::load_net_weights<M>(net_test::data_path(file), buf);
  REQUIRE(table);
  REQUIRE(run->bind(*table) == status::ok);
  for (M* m : {emb.get(), run.get()}) {
    m->reset();
    std::vector<float> y(r.frames * M::k_out, -99.0f);
    std::size_t emitted = 0, flushed = 0;
    bool again = true;
    {
      s3gaze_test::alloc_guard g;
      for (std::size_t t = 0; t < r.frames; ++t)
        if (m->forward(r.input.data() + t * M::k_in, y.data() + emitted * M::k_out)) ++emitted;
      while (emitted + flushed < r.frames && m->flush(y.data() + (emitted + flushed) * M::k_out)) ++flushed;
      float spare[M::k_out];
      again = m->flush(spare);  // nothing left
      CHECK(g.count() == 0);
    }
    const double err = max_abs_diff(y.data(), full.data(), r.frames * M::k_out);
    const double err_tail = max_abs_diff(y.data() + emitted * M::k_out, full.data() + emitted * M::k_out, flushed * M::k_out);
    WARN(file << " streaming + flush vs torch (truncated context), all " << r.frames
              << " frames: max abs error " << err << " (flushed tail: " << err_tail << ")");
    CHECK(emitted == r.frames - M::k_latency);
    CHECK(flushed == M::k_latency);
    CHECK_FALSE(again);
    CHECK(err <= r.tol);
  }
  // the flushed tail of a bidirectional layer is the offline output (the sequence end cuts the
  // backward context the same way), so the reference itself must say so for the last frame
  REQUIRE(r.output.size() == full.size());
  if constexpr (M::k_layers == 1)
    CHECK(max_abs_diff(full.data() + (r.frames - 1) * M::k_out, r.output.data() + (r.frames - 1) * M::k_out, M::k_out) == 0.0);
}
}  // namespace

TEST_CASE("streaming + flush gives every frame: bidirectional lstm/gru and bi-lstm -> attention",
          "[net][bidirectional][flush][parity]") {
  check_flush<models::test_bilstm>("bilstm.json");
  check_flush<models::test_bigru>("bigru.json");
  check_flush<models::test_rhythm>("rhythm.json");
}

TEST_CASE("flush on short streams and on models without lookahead", "[net][bidirectional][flush]") {
  // fewer frames than the lookahead: nothing streams out, flush gives them all, and they equal
  // the offline pass over the same short sequence
  using B = models::test_bilstm::model;  // lookahead 4
  auto b = std::make_unique<B>();
  b->bind<models::test_bilstm>();
  const reference r = load("bilstm.json");
  REQUIRE(r.frames >= 3);
  std::vector<float> y(3 * B::k_out), off(3 * B::k_out);
  for (std::size_t t = 0; t < 3; ++t) CHECK_FALSE(b->forward(r.input.data() + t * B::k_in, y.data()));
  std::size_t n = 0;
  while (n < 3 && b->flush(y.data() + n * B::k_out)) ++n;
  CHECK(n == 3);
  CHECK_FALSE(b->flush(off.data()));
  net_test::aligned_buffer ws(B::workspace_floats(3));
  REQUIRE(b->forward_sequence(r.input.data(), 3, off.data(), span<float>(ws.p, ws.n)) == status::ok);
  CHECK(max_abs_diff(y.data(), off.data(), 3 * B::k_out) <= 1e-6);
  // without lookahead there is never anything to flush
  using M = models::test_lstm_h64::model;
  auto m = std::make_unique<M>();
  m->bind<models::test_lstm_h64>();
  float out = 0.0f;
  std::vector<float> x(65, 0.1f);
  CHECK(m->forward(x.data(), &out));
  CHECK_FALSE(m->flush(&out));
}

TEST_CASE("windowed multi-head attention matches torch MultiheadAttention",
          "[net][attention][parity]") {
  // streaming equals offline for every frame whose window ends inside the sequence
  check_all<models::test_attention>("attention.json");
}

TEST_CASE("bi-lstm -> attention -> dense (rhythmic-head shape) matches torch",
          "[net][attention][bidirectional][parity]") {
  static_assert(models::test_rhythm::model::k_latency == 6, "bidirectional 3 + attention 3");
  check_all<models::test_rhythm>("rhythm.json", "", "output", true);
}

TEST_CASE("dense with each activation matches torch (65 -> 37)", "[net][dense][parity]") {
  check_all<models::test_dense_identity>("dense_acts.json", "dense:dense(65,37,identity)", "output_identity");
  check_all<models::test_dense_relu>("dense_acts.json", "dense:dense(65,37,relu)", "output_relu");
  check_all<models::test_dense_sigmoid>("dense_acts.json", "dense:dense(65,37,sigmoid)", "output_sigmoid");
  check_all<models::test_dense_tanh>("dense_acts.json", "dense:dense(65,37,tanh)", "output_tanh");
}

TEST_CASE("16-bit weight storage stays within its stated tolerance of torch", "[net][storage][parity]") {
  // The reference network's weights are rounded to 16 bits (relative error <= 2^-11 for fp16,
  // 2^-8 for bf16), so outputs move away from the fp32 torch reference. Tolerances on the
  // sigmoid output (values in (0, 1)), set about 3x above what this test measured on AVX-512
  // (printed as warnings): fp16 1.8e-5 -> 6e-5, bf16 1.55e-4 -> 5e-4.
  const reference r = load("lstm_h64.json");
  using M32 = models::test_lstm_h64::model;
  require_ref<M32>(r);
  auto check = [&](auto* tag, double tol) {
    using W = std::remove_pointer_t<decltype(tag)>;
    using M = typename W::model;
    auto m = std::make_unique<M>();
    m->template bind<W>();
    std::size_t n = 0;
    const double e_stream = stream_error(*m, r, r.output, r.frames, n);
    const double e_off = offline_error(*m, r);
    // run-time loading converts to the same 16-bit values as the generator
    auto m2 = std::make_unique<M>();
    std::vector<float> buf(M::weight_buffer_floats());
    auto t = io::load_net_weights<M>(net_test::data_path("lstm_h64.json"), buf);
    REQUIRE(t);
    REQUIRE(m2->bind(*t) == status::ok);
    const double e_run = offline_error(*m2, r);
    INFO(net::storage_kind_name(M::storage::k_kind) << ": stream " << e_stream << ", offline " << e_off << ", run-time " << e_run);
    WARN(net::storage_kind_name(M::storage::k_kind) << " storage, max abs error vs fp32 torch: stream " << e_stream << ", offline " << e_off);
    CHECK(n == r.frames);
    CHECK(e_stream <= tol);
    CHECK(e_off <= tol);
    CHECK(e_run == e_off);  // bit-identical tables -> identical outputs
    CHECK(e_off > 1e-7);    // the storage really is 16-bit
  };
  check(static_cast<models::test_lstm_h64_fp16*>(nullptr), 6e-5);
  check(static_cast<models::test_lstm_h64_bf16*>(nullptr), 5e-4);
}

#if S3GAZE_NET_HAS_BF16DOT
TEST_CASE("bf16 dot-product kernels stay within their stated tolerance of torch", "[net][bf16dot][parity]") {
  // bf16dot_kernels (AVX-512 BF16) read the same bf16 tables and also round every mat-vec
  // input (x and the recurrent h) to bf16, relative error <= 2^-9. Tolerance on the sigmoid
  // output (values in (0, 1)): 1e-3, 4x what this test measured on Zen 4 (2.46e-4; the bf16
  // tables with float inputs: 1.55e-4; printed as a warning). Embedded header and run-time tables, streaming and offline; both tables are the
  // same bits, so both paths give identical outputs.
  const reference r = load("lstm_h64.json");
  using W = models::test_lstm_h64_bf16;
  using M = net::basic_model<net::options<net::bf16, net::exact_math, net::bf16dot_kernels>, 65, 1,
                             net::lstm<65, 64>, net::dense<64, 1, net::sigmoid>>;
  require_ref<M>(r);
  auto emb = std::make_unique<M>();
  emb->bind<W>();
  auto run = std::make_unique<M>();
  std::vector<float> buf(M::weight_buffer_floats());
  auto t = io::load_net_weights<M>(net_test::data_path("lstm_h64.json"), buf);
  REQUIRE(t);
  REQUIRE(run->bind(*t) == status::ok);
  std::size_t n1 = 0, n2 = 0;
  const double e_emb_stream = stream_error(*emb, r, r.output, r.frames, n1);
  const double e_run_stream = stream_error(*run, r, r.output, r.frames, n2);
  const double e_emb_off = offline_error(*emb, r);
  const double e_run_off = offline_error(*run, r);
  // the same model with the widening bf16 kernels: the extra error is the input rounding
  auto wide = std::make_unique<W::model>();
  wide->bind<W>();
  const double e_wide = offline_error(*wide, r);
  WARN("bf16dot kernels, max abs error vs fp32 torch: embedded stream " << e_emb_stream << ", run-time stream "
       << e_run_stream << ", embedded offline " << e_emb_off << ", run-time offline " << e_run_off
       << " (bf16 tables with float inputs: " << e_wide << ")");
  CHECK(n1 == r.frames);
  CHECK(n2 == r.frames);
  CHECK(e_emb_stream <= 1e-3);
  CHECK(e_emb_off <= 1e-3);
  CHECK(e_run_stream == e_emb_stream);
  CHECK(e_run_off == e_emb_off);
  CHECK(e_emb_off > 1e-7);
}
#endif

TEST_CASE("run-time loader reports bad input with file and place", "[net][io]") {
  using M = models::test_lstm_h64::model;
  std::vector<float> buf(M::weight_buffer_floats());
  auto missing = io::load_net_weights<M>(net_test::data_path("no_such_file.json"), buf);
  CHECK_FALSE(missing);
  auto wrong_arch = io::load_net_weights<M>(net_test::data_path("lstm_h64.json"), buf,
                                            "lstm:lstm(65,32) | dense:dense(32,1,sigmoid)");
  REQUIRE_FALSE(wrong_arch);
  CHECK(wrong_arch.err().message().find("lstm_h64.json") != std::string::npos);
  auto wrong_act = io::load_net_weights<M>(net_test::data_path("lstm_h64.json"), buf,
                                           "lstm:lstm(65,64) | dense:dense(64,1,tanh)");
  REQUIRE_FALSE(wrong_act);
  CHECK(wrong_act.err().message().find("activation") != std::string::npos);
  auto wrong_prefix = io::load_net_weights<M>(net_test::data_path("lstm_h64.json"), buf,
                                              "rnn:lstm(65,64) | dense:dense(64,1,sigmoid)");
  REQUIRE_FALSE(wrong_prefix);
  CHECK(wrong_prefix.err().message().find("rnn.weight_ih_l0") != std::string::npos);
  std::vector<float> small(100);
  CHECK_FALSE(io::load_net_weights<M>(net_test::data_path("lstm_h64.json"), small));
  auto bad = io::parse_net_weights<M>("{\"state_dict\": [1,2", "x.json", buf, "lstm:lstm(65,64) | dense:dense(64,1,sigmoid)");
  CHECK_FALSE(bad);
  // a table for another model is refused by bind()
  using G = models::test_gru::model;
  std::vector<float> gbuf(G::weight_buffer_floats());
  auto g = io::load_net_weights<G>(net_test::data_path("gru.json"), gbuf);
  REQUIRE(g);
  auto m = std::make_unique<M>();
  CHECK(m->bind(*g) == status::invalid_argument);
  CHECK_FALSE(m->bound());
}
