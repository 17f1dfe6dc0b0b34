// SPDX-License-Identifier: MIT
// Run-time dispatch: which kernel table this CPU runs (include/s3gaze/net/simd/dispatch.hpp).
// Compiled for the baseline instruction set (no -m flags).
#include <s3gaze/net/simd/dispatch.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>

namespace s3gaze::dispatch {

namespace tables {
#if defined(__x86_64__) || defined(_M_X64)
extern const kernel_table sse2, avx2, avx512, avx512bf16;
#elif defined(__aarch64__)
extern const kernel_table neon;
#endif
}  // namespace tables

namespace detail {
std::atomic<const kernel_table*> g_active{nullptr};
}

namespace {
const kernel_table* lookup(isa i) noexcept {
  switch (i) {
#if defined(__x86_64__) || defined(_M_X64)
    case isa::sse2: return &tables::sse2;
    case isa::avx2: return &tables::avx2;
    case isa::avx512: return &tables::avx512;
    case isa::avx512bf16: return &tables::avx512bf16;
#elif defined(__aarch64__)
    case isa::neon: return &tables::neon;
#endif
    default: return nullptr;
  }
}
}  // namespace

bool isa_supported(isa i) noexcept {
#if defined(__x86_64__) || defined(_M_X64)
  // __builtin_cpu_supports also checks that the OS saves the AVX / AVX-512 register state.
  __builtin_cpu_init();
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
                    __builtin_cpu_supports("avx");
  const bool avx512 = avx2 && __builtin_cpu_supports("avx512f") &&
                      __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
                      __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512cd");
  switch (i) {
    case isa::sse2: return true;
    case isa::avx2: return avx2;
    case isa::avx512: return avx512;
    case isa::avx512bf16: return avx512 && __builtin_cpu_supports("avx512bf16");
    default: return false;
  }
#elif defined(__aarch64__)
  return i == isa::neon;
#else
  (void)i;
  return false;
#endif
}

isa best_isa() noexcept {
  for (isa i : {isa::avx512bf16, isa::avx512, isa::avx2, isa::sse2, isa::neon})
    if (isa_supported(i) && lookup(i)) return i;
  return isa::none;
}

isa parse_isa(const char* s) noexcept {
  if (!s) return isa::none;
  for (isa i : {isa::sse2, isa::avx2, isa::avx512, isa::avx512bf16, isa::neon})
    if (std::strcmp(s, isa_name(i)) == 0) return i;
  return isa::none;
}

bool force_isa(isa i) noexcept {
  if (!isa_supported(i) || !lookup(i)) return false;
  detail::g_active.store(lookup(i), std::memory_order_release);
  return true;
}

const kernel_table* detail::select_table() noexcept {
  isa want = best_isa();
  if (const char* e = std::getenv("S3GAZE_ISA"); e && *e) {
    const isa r = parse_isa(e);
    if (r != isa::none && isa_supported(r) && lookup(r)) {
      want = r;
    } else {
      std::fprintf(stderr, "s3gaze: S3GAZE_ISA=%s: not an instruction set this CPU and build run "
                           "(sse2, avx2, avx512, avx512bf16, neon); using %s\n", e, isa_name(want));
    }
  }
  const kernel_table* t = lookup(want);
  const kernel_table* expected = nullptr;
  g_active.compare_exchange_strong(expected, t, std::memory_order_acq_rel);
  return g_active.load(std::memory_order_acquire);
}

}  // namespace s3gaze::dispatch
