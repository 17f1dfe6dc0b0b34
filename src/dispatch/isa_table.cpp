// SPDX-License-Identifier: MIT
// One kernel table of the run-time dispatch (include/s3gaze/net/simd/dispatch.hpp), compiled
// once per instruction set with that set's -m flags (CMakeLists.txt, S3GAZE_DISPATCH):
//   S3GAZE_ISA_NAME  sse2 | avx2 | avx512 | avx512bf16 | neon
// The library headers are included with their top namespace renamed to s3gaze_isa_<name>, so
// every inline function and template instantiation of this file has names of its own: the
// linker can never hand code compiled with, say, AVX-512 to a caller on an SSE2-only CPU.
// Everything here that is not renamed is a standard-library, xsimd (templated on the
// architecture) or compiler intrinsic entity; the ctest "dispatch: symbols" checks that no
// weak symbol of this object outside s3gaze_isa_<name> and xsimd's architecture templates can
// be chosen instead of a baseline copy.
#if defined(S3GAZE_DISPATCH)
#undef S3GAZE_DISPATCH  // this file is one table: its kernels are the compile-time ones
#endif

#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include <xsimd/xsimd.hpp>

#include <s3gaze/net/simd/dispatch.hpp>

#define S3GAZE_ISA_CAT2(a, b) a##b
#define S3GAZE_ISA_CAT(a, b) S3GAZE_ISA_CAT2(a, b)
#define S3GAZE_ISA_NS S3GAZE_ISA_CAT(s3gaze_isa_, S3GAZE_ISA_NAME)

#define s3gaze S3GAZE_ISA_NS
#include <s3gaze/audio/features.hpp>
#include <s3gaze/audio/fft.hpp>
#include <s3gaze/net/simd/kernels.hpp>
#undef s3gaze

namespace {

namespace K = S3GAZE_ISA_NS::net;
using SK = K::simd_kernels;
using K::bf16;
using K::fp16;
using K::fp32;

template <class S, bool Rev>
void gemv(std::size_t rows, float* y, const float* init, const void* w1, const float* x1,
          std::size_t n1, const void* w2, const float* x2, std::size_t n2) noexcept {
  using T = typename S::type;
  SK::gemv2_rt<S, Rev>(rows, y, init, static_cast<const T*>(w1), x1, n1,
                       static_cast<const T*>(w2), x2, n2);
}
template <class S>
void gemm(std::size_t rows, float* y, const float* b, const void* w, const float* x,
          std::size_t xs, std::size_t in, std::size_t frames) noexcept {
  SK::gemm_rt<S>(rows, y, b, static_cast<const typename S::type*>(w), x, xs, in, frames);
}
template <class M>
void lstm_cell(const float* g, float* c, float* h, std::size_t hp) noexcept {
  SK::lstm_cell_rt<M>(g, c, h, hp);
}
template <class M>
void gru_cell(const float* gx, const float* gh, const float* bhn, float* h, std::size_t hp) noexcept {
  SK::gru_cell_rt<M>(gx, gh, bhn, h, hp);
}
template <class A, class M>
void activate(float* y, std::size_t n) noexcept {
  SK::activate_rt<A, M>(y, n);
}
bool attend(const float* q, const float* kt, const float* ring, const float* valid, float* sc,
            float* o, std::size_t heads, std::size_t hd, std::size_t wp, std::size_t window,
            std::size_t rows, std::size_t dp) noexcept {
  return SK::attend_window_rt(q, kt, ring, valid, sc, o, heads, hd, wp, window, rows, dp);
}

#if S3GAZE_NET_HAS_BF16DOT
template <bool Rev>
void gemv_dot(std::size_t rows, float* y, const float* init, const void* w1, const float* x1,
              std::size_t n1, const void* w2, const float* x2, std::size_t n2) noexcept {
  K::bf16dot_kernels::gemv2_bf16_rt<Rev>(rows, y, init, static_cast<const std::uint16_t*>(w1), x1,
                                         n1, static_cast<const std::uint16_t*>(w2), x2, n2);
}
void gemm_dot(std::size_t rows, float* y, const float* b, const void* w, const float* x,
              std::size_t xs, std::size_t in, std::size_t frames) noexcept {
  K::bf16dot_kernels::gemm_bf16_rt(rows, y, b, static_cast<const std::uint16_t*>(w), x, xs, in, frames);
}
#define S3GAZE_ISA_DOT {&gemv_dot<false>, &gemv_dot<true>}, &gemm_dot
#else
#define S3GAZE_ISA_DOT {nullptr, nullptr}, nullptr
#endif

template <int N>
void fft_power(void* self, const float* e, const float* o, float* p, float scale) noexcept {
  static_cast<S3GAZE_ISA_NS::audio::real_fft<N>*>(self)->power_eo_local(e, o, p, scale);
}
template <int N>
void fft_forward(void* self, const float* e, const float* o, float* re, float* im) noexcept {
  static_cast<S3GAZE_ISA_NS::audio::real_fft<N>*>(self)->forward_eo_local(e, o, re, im);
}

template <class P>
void features_compute(void* self, std::int64_t k) noexcept {
  static_cast<S3GAZE_ISA_NS::audio::feature_extractor<P>*>(self)->compute_local(k);
}
namespace A = S3GAZE_ISA_NS::audio;

using K::exact_math;
using K::fast_math;

}  // namespace

#define S3GAZE_ISA_STR2(x) #x
#define S3GAZE_ISA_STR(x) S3GAZE_ISA_STR2(x)

namespace s3gaze::dispatch::tables {
extern const kernel_table S3GAZE_ISA_NAME;
const kernel_table S3GAZE_ISA_NAME = {
    isa::S3GAZE_ISA_NAME,
    S3GAZE_ISA_STR(S3GAZE_ISA_NAME),
    xsimd::default_arch::name(),
    {{&gemv<fp32, false>, &gemv<fp32, true>},
     {&gemv<fp16, false>, &gemv<fp16, true>},
     {&gemv<bf16, false>, &gemv<bf16, true>}},
    {&gemm<fp32>, &gemm<fp16>, &gemm<bf16>},
    S3GAZE_ISA_DOT,
    {&lstm_cell<exact_math>, &lstm_cell<fast_math>},
    {&gru_cell<exact_math>, &gru_cell<fast_math>},
    {{&activate<K::identity, exact_math>, &activate<K::relu, exact_math>,
      &activate<K::sigmoid, exact_math>, &activate<K::tanh, exact_math>},
     {&activate<K::identity, fast_math>, &activate<K::relu, fast_math>,
      &activate<K::sigmoid, fast_math>, &activate<K::tanh, fast_math>}},
    &attend,
    {&fft_power<256>, &fft_power<512>},
    {&fft_forward<256>, &fft_forward<512>},
    {&features_compute<A::features_defaults>, &features_compute<A::default_features>},
    {sizeof(A::feature_extractor<A::features_defaults>), sizeof(A::feature_extractor<A::default_features>)},
};
}  // namespace s3gaze::dispatch::tables
