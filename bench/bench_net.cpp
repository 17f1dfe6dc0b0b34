// SPDX-License-Identifier: MIT
// bench_net: the recurrent net runtime, streaming vs offline, scalar vs SIMD, fp32 vs 16-bit.
// ns/frame = reported time per iteration / 6000 (each iteration runs 6000 frames; the
// "ns_per_frame" counter shows it directly).
//   cmake ... -DS3GAZE_BUILD_BENCH=ON -DS3GAZE_NATIVE=ON && cmake --build B --target bench_net
//   B/bin/bench_net
// The label names the kernels, the storage and the instruction set (xsimd's arch name, e.g.
// avx512bw). bf16dot entries (only when compiled for AVX-512 BF16, e.g. -march=native on Zen 4/5)
// run the bf16 tables through vdpbf16ps with the inputs rounded to bf16 (own tolerance,
// tests/net/test_parity.cpp).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>
#include <vector>

#include <s3gaze/core/rng.hpp>
#include <s3gaze/models/test_lstm_h64.hpp>
#include <s3gaze/models/test_lstm_h64_bf16.hpp>
#include <s3gaze/net/net.hpp>

// The pipeline's default networks (generated headers); skipped when they are not present.
#if __has_include(<s3gaze/models/rhythm_v1.hpp>) && __has_include(<s3gaze/models/aversion_v1.hpp>)
#include <s3gaze/models/aversion_v1.hpp>
#include <s3gaze/models/rhythm_v1.hpp>
#define S3GAZE_BENCH_DEFAULT_MODELS 1
#endif

using namespace s3gaze;

namespace {

constexpr std::size_t k_frames = 6000;

template <class Storage, class Kernels, class Math = net::exact_math>
using opts = net::options<Storage, Math, Kernels>;

template <class O>
using small_t = net::basic_model<O, 65, 1, net::lstm<65, 64>, net::dense<64, 1, net::sigmoid>>;
template <class O>
using big_t = net::basic_model<O, 134, 128, net::lstm<134, 128>>;

// Random weights (torch default init scale) in a run-time table.
template <class M>
struct random_weights {
  std::vector<float> raw;
  net::weight_table table;
  random_weights() : raw(M::weight_buffer_floats() + 16) {
    using S = typename M::storage;
    rng g(11);
    float* p = raw.data();
    while (reinterpret_cast<std::uintptr_t>(p) % 64 != 0) ++p;
    table.count = M::k_tensors;
    table.storage = S::k_kind;
    for (std::size_t i = 0; i < M::k_tensors; ++i) {
      const std::size_t n = M::tensor_size(i);
      table.tensors[i] = p;
      table.sizes[i] = n;
      if (M::tensor_is_matrix(i) && sizeof(typename S::type) == 2) {
        auto* q = reinterpret_cast<std::uint16_t*>(p);
        for (std::size_t k = 0; k < n; ++k)
          q[k] = static_cast<std::uint16_t>(net::narrow<S>(static_cast<float>(g.uniform(-0.09, 0.09))));
        p += net::pad_to((n + 1) / 2);
      } else {
        for (std::size_t k = 0; k < n; ++k) p[k] = static_cast<float>(g.uniform(-0.09, 0.09));
        p += net::pad_to(n);
      }
    }
  }
};

std::vector<float> input(std::size_t n) {
  rng g(12);
  std::vector<float> v(n);
  for (auto& x : v) x = static_cast<float>(g.normal(0.0, 1.0));
  return v;
}

template <class M>
std::unique_ptr<M> make_model(random_weights<M>& w) {
  auto m = std::make_unique<M>();
  if (m->bind(w.table) != status::ok) return nullptr;
  return m;
}

template <class M>
void report(benchmark::State& st) {
  st.counters["ns_per_frame"] = benchmark::Counter(
      static_cast<double>(k_frames) * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
#if S3GAZE_NET_HAS_SIMD
  st.SetLabel(std::string(M::kernels::k_name) + " " + M::storage::k_name + " " + net::active_isa_name());
#else
  st.SetLabel(std::string(M::kernels::k_name) + " " + M::storage::k_name);
#endif
}

template <class M>
void bm_stream(benchmark::State& st) {
  random_weights<M> w;
  auto m = make_model<M>(w);
  const auto x = input(k_frames * M::k_in);
  std::vector<float> y(M::k_out);
  for (auto _ : st) {
    m->reset();
    for (std::size_t t = 0; t < k_frames; ++t) m->forward(x.data() + t * M::k_in, y.data());
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  report<M>(st);
}

template <class M>
void bm_offline(benchmark::State& st) {
  random_weights<M> w;
  auto m = make_model<M>(w);
  const auto x = input(k_frames * M::k_in);
  std::vector<float> y(k_frames * M::k_out);
  for (auto _ : st) {
    m->forward_sequence(x.data(), k_frames, y.data());
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  report<M>(st);
}

// The embedded generated header (tables read in place, no repacking).
template <class W>
void bm_stream_embedded(benchmark::State& st) {
  using M = typename W::model;
  auto m = std::make_unique<M>();
  m->template bind<W>();
  const auto x = input(k_frames * M::k_in);
  float y = 0.0f;
  for (auto _ : st) {
    m->reset();
    for (std::size_t t = 0; t < k_frames; ++t) m->forward(x.data() + t * M::k_in, &y);
    benchmark::DoNotOptimize(y);
  }
  report<M>(st);
}

#if S3GAZE_BENCH_DEFAULT_MODELS
// The pipeline's default networks as the pipeline streams them: one forward() per 10 ms frame,
// 6000 frames. Plausible input: each feature drawn as mean + std * N(0, 1) from the model's
// own normalisation statistics (so the normalised input the layers see is ~N(0, 1)).
template <class W>
void bm_stream_default(benchmark::State& st) {
  using M = typename W::model;
  auto m = std::make_unique<M>();
  m->template bind<W>();
  auto x = input(k_frames * M::k_in);
  for (std::size_t t = 0; t < k_frames; ++t)
    for (std::size_t k = 0; k < M::k_in; ++k)
      x[t * M::k_in + k] = W::input_mean[k] + W::input_std[k] * x[t * M::k_in + k];
  float y[M::k_out] = {};
  for (auto _ : st) {
    m->reset();
    for (std::size_t t = 0; t < k_frames; ++t) m->forward(x.data() + t * M::k_in, y);
    benchmark::DoNotOptimize(y);
    benchmark::ClobberMemory();
  }
  report<M>(st);
}
#endif

using small_simd = small_t<opts<net::fp32, net::default_kernels>>;
using small_scalar = small_t<opts<net::fp32, net::scalar_kernels>>;
using small_bf16 = small_t<opts<net::bf16, net::default_kernels>>;
using small_fp16 = small_t<opts<net::fp16, net::default_kernels>>;
using small_fast = small_t<opts<net::fp32, net::default_kernels, net::fast_math>>;
using big_simd = big_t<opts<net::fp32, net::default_kernels>>;
using big_scalar = big_t<opts<net::fp32, net::scalar_kernels>>;
using big_bf16 = big_t<opts<net::bf16, net::default_kernels>>;
#if S3GAZE_NET_HAS_BF16DOT
using small_bf16dot = small_t<opts<net::bf16, net::bf16dot_kernels>>;
using big_bf16dot = big_t<opts<net::bf16, net::bf16dot_kernels>>;
#endif

}  // namespace

BENCHMARK_TEMPLATE(bm_stream, small_simd)->Name("lstm65x64+dense/stream/simd/fp32")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_offline, small_simd)->Name("lstm65x64+dense/offline/simd/fp32")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_stream, small_scalar)->Name("lstm65x64+dense/stream/scalar/fp32")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_offline, small_scalar)->Name("lstm65x64+dense/offline/scalar/fp32")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_stream, small_bf16)->Name("lstm65x64+dense/stream/simd/bf16")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_offline, small_bf16)->Name("lstm65x64+dense/offline/simd/bf16")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_stream, small_fp16)->Name("lstm65x64+dense/stream/simd/fp16")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_stream, small_fast)->Name("lstm65x64+dense/stream/simd/fp32-fastmath")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_stream_embedded, models::test_lstm_h64)->Name("lstm65x64+dense/stream/simd/fp32-embedded")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_stream_embedded, models::test_lstm_h64_bf16)->Name("lstm65x64+dense/stream/simd/bf16-embedded")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_stream, big_simd)->Name("lstm134x128/stream/simd/fp32")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_offline, big_simd)->Name("lstm134x128/offline/simd/fp32")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_stream, big_scalar)->Name("lstm134x128/stream/scalar/fp32")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_offline, big_scalar)->Name("lstm134x128/offline/scalar/fp32")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_stream, big_bf16)->Name("lstm134x128/stream/simd/bf16")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_offline, big_bf16)->Name("lstm134x128/offline/simd/bf16")->Unit(benchmark::kMicrosecond);

#if S3GAZE_BENCH_DEFAULT_MODELS
// models::rhythm_v1 (Bi-LSTM(73,16,L8) -> attention(32,32,2,8) -> dense(32,3)) and
// models::aversion_v1 (LSTM(134,32) -> dense(32,1,sigmoid)), fp32, normalisation baked in.
BENCHMARK_TEMPLATE(bm_stream_default, models::rhythm_v1)->Name("rhythm_v1/stream")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_stream_default, models::aversion_v1)->Name("aversion_v1/stream")->Unit(benchmark::kMicrosecond);
#endif

#if S3GAZE_NET_HAS_BF16DOT
// bf16 tables through AVX-512 BF16 dot products (inputs rounded to bf16 too; own tolerance).
BENCHMARK_TEMPLATE(bm_stream, small_bf16dot)->Name("lstm65x64+dense/stream/simd/bf16dot")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_offline, small_bf16dot)->Name("lstm65x64+dense/offline/simd/bf16dot")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_stream, big_bf16dot)->Name("lstm134x128/stream/simd/bf16dot")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(bm_offline, big_bf16dot)->Name("lstm134x128/offline/simd/bf16dot")->Unit(benchmark::kMicrosecond);
#endif

BENCHMARK_MAIN();
