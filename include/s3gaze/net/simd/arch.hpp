// SPDX-License-Identifier: MIT
// net/simd/arch.hpp: the SIMD architecture the net kernels compile for, weight storage types
// and the loads that widen 16-bit weights to float.
//
// The architecture is chosen at compile time: xsimd::default_arch is the best instruction set
// the compiler was told about (-march=native, -mavx2 -mfma, aarch64 NEON, ...). Weight tables are
// laid out for the widest vector any target uses: every row/column of a weight matrix is padded
// with zeros to a multiple of k_pad = 16 floats (64 bytes, one AVX-512 register, two AVX
// registers, four NEON registers), so one generated header serves every target.
//
// Storage policies (net::fp32, net::fp16, net::bf16) say how weight matrices are stored; biases and
// normalisation arrays are always fp32. 16-bit tables are widened to float on load (F16C /
// AVX-512 / NEON conversion instructions when available, an exact bit-level conversion
// otherwise). All arithmetic is float.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include <xsimd/xsimd.hpp>

#include "../../config.hpp"

#if !defined(XSIMD_NO_SUPPORTED_ARCHITECTURE) && !defined(S3GAZE_NET_NO_SIMD)
#define S3GAZE_NET_HAS_SIMD 1
#else
#define S3GAZE_NET_HAS_SIMD 0
#endif

#if S3GAZE_NET_HAS_SIMD && (defined(__x86_64__) || defined(_M_X64) || defined(__i386__))
#include <immintrin.h>
#endif
#if S3GAZE_NET_HAS_SIMD && (defined(__ARM_NEON) || defined(__aarch64__))
#include <arm_neon.h>
#endif

namespace s3gaze::net {

/// Rows of every weight table are padded to a multiple of this many elements.
inline constexpr std::size_t k_pad = 16;
/// n rounded up to a multiple of k_pad.
constexpr std::size_t pad_to(std::size_t n) noexcept { return (n + k_pad - 1) / k_pad * k_pad; }

enum class storage_kind : std::uint8_t { fp32, fp16, bf16 };

/// Weights stored as float (exact).
struct fp32 {
  using type = float;
  static constexpr storage_kind k_kind = storage_kind::fp32;
  static constexpr const char* k_name = "fp32";
};
/// Weights stored as IEEE binary16 (10-bit mantissa, relative rounding error <= 2^-11).
struct fp16 {
  using type = std::uint16_t;
  static constexpr storage_kind k_kind = storage_kind::fp16;
  static constexpr const char* k_name = "fp16";
};
/// Weights stored as bfloat16 (7-bit mantissa, relative rounding error <= 2^-8).
struct bf16 {
  using type = std::uint16_t;
  static constexpr storage_kind k_kind = storage_kind::bf16;
  static constexpr const char* k_name = "bf16";
};

inline const char* storage_kind_name(storage_kind k) noexcept {
  return k == storage_kind::fp32 ? "fp32" : (k == storage_kind::fp16 ? "fp16" : "bf16");
}

namespace detail {

inline float bits_to_float(std::uint32_t u) noexcept {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}
inline std::uint32_t float_to_bits(float f) noexcept {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

/// bfloat16 -> float (exact).
inline float bf16_to_float(std::uint16_t b) noexcept {
  return bits_to_float(static_cast<std::uint32_t>(b) << 16);
}
/// float -> bfloat16, round to nearest even (NaN stays NaN).
inline std::uint16_t float_to_bf16(float f) noexcept {
  std::uint32_t u = float_to_bits(f);
  if ((u & 0x7fffffffu) > 0x7f800000u) return static_cast<std::uint16_t>((u >> 16) | 0x40u);
  u += 0x7fffu + ((u >> 16) & 1u);
  return static_cast<std::uint16_t>(u >> 16);
}
/// IEEE half -> float (exact, handles subnormals, inf, NaN).
inline float half_to_float(std::uint16_t h) noexcept {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
  std::uint32_t exp = (h >> 10) & 0x1fu;
  std::uint32_t man = h & 0x3ffu;
  if (exp == 0) {
    if (man == 0) return bits_to_float(sign);
    // subnormal: normalise
    int e = -1;
    do {
      ++e;
      man <<= 1;
    } while ((man & 0x400u) == 0);
    man &= 0x3ffu;
    return bits_to_float(sign | (static_cast<std::uint32_t>(127 - 15 - e) << 23) | (man << 13));
  }
  if (exp == 31) return bits_to_float(sign | 0x7f800000u | (man << 13));
  return bits_to_float(sign | ((exp + 127 - 15) << 23) | (man << 13));
}
/// float -> IEEE half, round to nearest even, overflow to inf.
inline std::uint16_t float_to_half(float f) noexcept {
  const std::uint32_t u = float_to_bits(f);
  const std::uint16_t sign = static_cast<std::uint16_t>((u >> 16) & 0x8000u);
  const std::uint32_t a = u & 0x7fffffffu;
  if (a > 0x7f800000u) return static_cast<std::uint16_t>(sign | 0x7e00u);
  if (a >= 0x477ff000u) return static_cast<std::uint16_t>(sign | 0x7c00u);  // >= 65520 -> inf
  if (a < 0x38800000u) {                                                     // subnormal half
    if (a < 0x33000000u) return sign;                                        // < 2^-25 -> 0
    const std::uint32_t e = a >> 23;
    const std::uint32_t m = (a & 0x7fffffu) | 0x800000u;
    const std::uint32_t shift = 126u - e;  // 14 + (113 - e) ... places the value at 2^-24 units
    const std::uint32_t q = m >> shift;
    const std::uint32_t rem = m & ((1u << shift) - 1u);
    const std::uint32_t half = 1u << (shift - 1u);
    std::uint32_t r = q + ((rem > half || (rem == half && (q & 1u))) ? 1u : 0u);
    return static_cast<std::uint16_t>(sign | r);
  }
  std::uint32_t r = a + 0xfffu + ((a >> 13) & 1u);  // round mantissa to 10 bits
  r -= 0x38000000u;                                   // rebias 127 -> 15
  return static_cast<std::uint16_t>(sign | (r >> 13));
}

}  // namespace detail

/// Element i of a weight table in storage S, widened to float.
template <class S>
inline float widen(const typename S::type* p, std::size_t i) noexcept {
  if constexpr (S::k_kind == storage_kind::fp32) {
    return p[i];
  } else if constexpr (S::k_kind == storage_kind::bf16) {
    return detail::bf16_to_float(p[i]);
  } else {
    return detail::half_to_float(p[i]);
  }
}

/// Converts a float to storage S (round to nearest even).
template <class S>
inline typename S::type narrow(float v) noexcept {
  if constexpr (S::k_kind == storage_kind::fp32) {
    return v;
  } else if constexpr (S::k_kind == storage_kind::bf16) {
    return detail::float_to_bf16(v);
  } else {
    return detail::float_to_half(v);
  }
}

#if S3GAZE_NET_HAS_SIMD
// GCC 12 flags the _mm512_undefined_* idiom inside the conversion intrinsics once inlined.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
namespace simd {

using arch = xsimd::default_arch;
using batch = xsimd::batch<float, arch>;
/// Floats per vector register on this target (4 SSE/NEON, 8 AVX2, 16 AVX-512).
inline constexpr std::size_t k_width = batch::size;
static_assert(k_pad % k_width == 0, "k_pad must be a multiple of the vector width");
/// Accumulator registers a kernel may keep live (the rest hold weights and broadcasts).
#if defined(__AVX512F__) || defined(__aarch64__)
inline constexpr std::size_t k_max_acc = 16;  // 32 architectural vector registers
#else
inline constexpr std::size_t k_max_acc = 8;  // 16 registers
#endif

inline const char* arch_name() noexcept { return arch::name(); }

/// a * b + c with one rounding. xsimd 8.1 has fused multiply-adds for FMA3/FMA4/NEON but not
/// for AVX-512 (its generic fallback computes a * b, then + c, which -ffp-contract=off keeps
/// as two instructions), so the AVX-512 path calls the intrinsic itself.
S3GAZE_FORCE_INLINE batch fma(const batch& a, const batch& b, const batch& c) noexcept {
#if XSIMD_WITH_AVX512F
  return batch(_mm512_fmadd_ps(a, b, c));
#else
  return xsimd::fma(a, b, c);
#endif
}

/// Loads k_width weights from 64-byte-aligned (vector-aligned) storage and widens them.
template <class S>
S3GAZE_FORCE_INLINE batch load(const typename S::type* p) noexcept {
  if constexpr (S::k_kind == storage_kind::fp32) {
    return batch::load_aligned(p);
  } else {
#if XSIMD_WITH_AVX512F
    static_assert(k_width == 16, "");
    const __m256i raw = _mm256_load_si256(reinterpret_cast<const __m256i*>(p));
    if constexpr (S::k_kind == storage_kind::bf16) {
      return batch(_mm512_castsi512_ps(_mm512_slli_epi32(_mm512_cvtepu16_epi32(raw), 16)));
    } else {
      return batch(_mm512_cvtph_ps(raw));
    }
#elif XSIMD_WITH_AVX2
    static_assert(k_width == 8, "");
    const __m128i raw = _mm_load_si128(reinterpret_cast<const __m128i*>(p));
    if constexpr (S::k_kind == storage_kind::bf16) {
      return batch(_mm256_castsi256_ps(_mm256_slli_epi32(_mm256_cvtepu16_epi32(raw), 16)));
    }
#if defined(__F16C__)
    if constexpr (S::k_kind == storage_kind::fp16) return batch(_mm256_cvtph_ps(raw));
#endif
#elif XSIMD_WITH_NEON64
    static_assert(k_width == 4, "");
    const uint16x4_t raw = vld1_u16(p);
    if constexpr (S::k_kind == storage_kind::bf16) {
      return batch(vreinterpretq_f32_u32(vshll_n_u16(raw, 16)));
    } else {
      return batch(vcvt_f32_f16(vreinterpret_f16_u16(raw)));
    }
#endif
    // Portable fallback: exact bit-level widening through an aligned buffer.
    alignas(64) float tmp[k_width];
    for (std::size_t i = 0; i < k_width; ++i) tmp[i] = widen<S>(p, i);
    return batch::load_aligned(tmp);
  }
}

}  // namespace simd
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif

}  // namespace s3gaze::net
