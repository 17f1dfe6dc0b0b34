// SPDX-License-Identifier: MIT
// bench_memory: read bandwidth of one core for buffers that live in L1, L2 or beyond, with the
// vector width the net kernels use (xsimd default architecture: AVX-512 in a -march=native
// build on this machine). Each iteration sums the whole buffer with 8 independent
// accumulators (no dependency chain limits the loads); counter bytes_per_second.
//   BM_read/<KB>          buffer of KB kilobytes, read sequentially, repeatedly
// The figure for 132 KB (LSTM(65->64)+Dense's fp32 weights per streaming frame) is the floor the
// net's streaming time is compared with in bench/README.md.
#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include <xsimd/xsimd.hpp>

namespace {

using batch = xsimd::batch<float, xsimd::default_arch>;
constexpr std::size_t W = batch::size;

void BM_read(benchmark::State& state) {
  const std::size_t bytes = static_cast<std::size_t>(state.range(0)) * 1024;
  const std::size_t n = bytes / sizeof(float) / (8 * W) * (8 * W);
  std::vector<float> raw(n + 64, 1.0f);
  float* p = raw.data();
  while (reinterpret_cast<std::uintptr_t>(p) % 64 != 0) ++p;
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<float>(i % 7) * 1e-3f;
  batch acc[8];
  for (auto& a : acc) a = batch(0.0f);
  for (auto _ : state) {
    for (std::size_t i = 0; i < n; i += 8 * W) {
#pragma GCC unroll 8
      for (std::size_t k = 0; k < 8; ++k) acc[k] += batch::load_aligned(p + i + k * W);
    }
    benchmark::ClobberMemory();
  }
  batch s = acc[0];
  for (std::size_t k = 1; k < 8; ++k) s += acc[k];
  float out = xsimd::hadd(s);
  benchmark::DoNotOptimize(out);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(n * sizeof(float)));
  state.counters["arch"] = static_cast<double>(W);
}

}  // namespace

BENCHMARK(BM_read)->Arg(16)->Arg(32)->Arg(64)->Arg(132)->Arg(256)->Arg(512)->Arg(768)->Arg(4096);
BENCHMARK_MAIN();
