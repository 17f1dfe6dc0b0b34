// SPDX-License-Identifier: MIT
// net/simd/dispatch.hpp: run-time instruction-set dispatch of the numeric kernels (the net
// runtime and the audio front end's FFTs).
//
// A header-only build compiles every kernel for the instruction set the compiler is told about
// (-march=native, -mavx2 -mfma, aarch64 NEON, or plain x86-64 = SSE2). A program built for
// plain x86-64 that should still use AVX2 or AVX-512 where the CPU has them defines
// S3GAZE_DISPATCH=1 and links the compiled library s3gaze::dispatch (CMake: the option
// S3GAZE_DISPATCH, ON by default for the project's own programs when neither S3GAZE_NATIVE nor
// S3GAZE_SIMD_FLAGS is set). That library compiles the same kernel sources once per
// instruction set, each translation unit with its own -m flags and its own namespace
// (s3gaze_isa_<name>, by renaming the library's top namespace with a macro), so no inline
// function compiled for a wide instruction set can be picked by the linker for code that runs
// on an older CPU. The first kernel call picks, once, the widest table the CPU runs:
//   x86-64:  avx512bf16 (AVX-512 F/BW/DQ/VL + BF16: the bf16dot kernels too), avx512, avx2
//            (AVX2 + FMA + F16C), sse2
//   aarch64: NEON is the baseline; the library has the one table (neon).
// The kernels of a table are those a -march build for that instruction set runs (the same
// source, the same operations in the same order), so a dispatched build gives the native
// build's bits on the same CPU.
//
// Forcing a path (tests, comparisons): the environment variable S3GAZE_ISA=sse2|avx2|avx512|
// avx512bf16|neon, read at the first kernel call, or s3gaze::dispatch::force_isa(). A request
// the CPU cannot run is refused (the best table stays; force_isa returns false and the
// environment variable is reported once on stderr).
//
// This header is self-contained on purpose (no other s3gaze header): the per-ISA translation
// units include it before renaming the namespace.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

namespace s3gaze::dispatch {

enum class isa : std::uint8_t { none = 0, sse2, avx2, avx512, avx512bf16, neon };

inline const char* isa_name(isa i) noexcept {
  switch (i) {
    case isa::sse2: return "sse2";
    case isa::avx2: return "avx2";
    case isa::avx512: return "avx512";
    case isa::avx512bf16: return "avx512bf16";
    case isa::neon: return "neon";
    default: return "none";
  }
}

// Signatures: weights are passed as void* (fp32 float, fp16/bf16 uint16); sizes at run time.
using gemv_fn = void (*)(std::size_t rows, float* y, const float* init, const void* w1,
                         const float* x1, std::size_t n1, const void* w2, const float* x2,
                         std::size_t n2);
using gemm_fn = void (*)(std::size_t rows, float* y, const float* b, const void* w,
                         const float* x, std::size_t xs, std::size_t in, std::size_t frames);
using lstm_cell_fn = void (*)(const float* g, float* c, float* h, std::size_t hp);
using gru_cell_fn = void (*)(const float* gx, const float* gh, const float* bhn, float* h,
                             std::size_t hp);
using activate_fn = void (*)(float* y, std::size_t n);
using attend_fn = bool (*)(const float* q, const float* kt, const float* ring,
                           const float* valid, float* sc, float* o, std::size_t heads,
                           std::size_t hd, std::size_t wp, std::size_t window, std::size_t rows,
                           std::size_t dp);
// self: the audio::real_fft<N> object (its data members do not depend on the instruction set).
using fft_power_fn = void (*)(void* self, const float* even, const float* odd, float* power,
                              float scale);
using fft_forward_fn = void (*)(void* self, const float* even, const float* odd, float* re,
                                float* im);

using features_compute_fn = void (*)(void* self, std::int64_t frame);

struct kernel_table {
  isa id;
  const char* name;        ///< isa_name(id)
  const char* xsimd_arch;  ///< the xsimd architecture the net kernels were compiled for
  // [storage: 0 fp32, 1 fp16, 2 bf16][rev]
  gemv_fn gemv[3][2];
  gemm_fn gemm[3];
  // AVX-512 BF16 dot-product kernels for bf16 tables (null when the table has none)
  gemv_fn gemv_bf16dot[2];
  gemm_fn gemm_bf16dot;
  // [math: 0 exact, 1 fast]
  lstm_cell_fn lstm_cell[2];
  gru_cell_fn gru_cell[2];
  // [math][activation: identity, relu, sigmoid, tanh]
  activate_fn activate[2][4];
  attend_fn attend;
  // audio::real_fft<N>::power_eo / forward_eo for N = 256, 512 (index 0: 256, 1: 512)
  fft_power_fn fft_power_eo[2];
  fft_forward_fn fft_forward_eo[2];
  // audio::feature_extractor<P>::compute_local for P = features_defaults (0), default_features
  // (1), with sizeof(feature_extractor<P>) as compiled in the table (a check, see features.hpp)
  features_compute_fn features_compute[2];
  std::size_t features_size[2];
};

/// The best instruction set this CPU runs among those the library was built with.
isa best_isa() noexcept;
/// True when this CPU can run table i and the library holds it.
bool isa_supported(isa i) noexcept;
/// Makes table i the active one (false, and no change, when !isa_supported(i)). Call it before
/// any kernel runs or between runs: a recurrent layer keeps its state in plain floats, but
/// switching in the middle of a stream mixes the rounding of two paths.
bool force_isa(isa i) noexcept;
/// Parses "sse2", "avx2", ... (isa::none for anything else).
isa parse_isa(const char* s) noexcept;

namespace detail {
extern std::atomic<const kernel_table*> g_active;
const kernel_table* select_table() noexcept;  // first use: the CPU's best (or S3GAZE_ISA)
}  // namespace detail

/// The active table (chosen on first use).
inline const kernel_table& table() noexcept {
  const kernel_table* t = detail::g_active.load(std::memory_order_acquire);
  return t ? *t : *detail::select_table();
}
inline isa active_isa() noexcept { return table().id; }

}  // namespace s3gaze::dispatch
