// SPDX-License-Identifier: MIT
// net/activations.hpp: activation functions (layer tags) and the math policy that evaluates them.
//
// Activation tags, used as template arguments of layers (net::dense<64, 1, net::sigmoid>):
//   identity  y = x
//   relu      y = max(x, 0)
//   sigmoid   y = 1 / (1 + exp(-x))
//   tanh      y = tanh(x)
//
// Math policies (the Math member of the model options) evaluate sigmoid and tanh, both inside
// the recurrent cells and in dense layers:
//   exact_math  scalar: std::exp / std::tanh; SIMD: xsimd::exp / xsimd::tanh (about 1-2 ulp).
//               This is the policy the PyTorch parity tests run with.
//   fast_math   a [13/6] rational approximation of tanh (the one Eigen uses), clamped to
//               |x| <= 7.90531; sigmoid(x) = 0.5 + 0.5 tanh(x / 2). No exp, no branch.
//               Measured maximum absolute error over x in [-20, 20] (step 1e-4, against double
//               precision; test "fast math error bound" in tests/net/test_kernels.cpp):
//               tanh 3.3e-7, sigmoid 2.3e-7. It does not guarantee monotonicity in the last ulp.
#pragma once

#include <cmath>
#include <cstddef>

#include "simd/arch.hpp"

// GCC 12 reports -Wuninitialized inside xsimd's AVX-512 exp/round intrinsics (the
// _mm512_undefined_ps idiom) once they are inlined here; the values are fully defined.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace s3gaze::net {

enum class activation_kind : unsigned char { identity, relu, sigmoid, tanh };

struct identity {
  static constexpr activation_kind k_kind = activation_kind::identity;
  static constexpr const char* k_name = "identity";
};
struct relu {
  static constexpr activation_kind k_kind = activation_kind::relu;
  static constexpr const char* k_name = "relu";
};
struct sigmoid {
  static constexpr activation_kind k_kind = activation_kind::sigmoid;
  static constexpr const char* k_name = "sigmoid";
};
struct tanh {
  static constexpr activation_kind k_kind = activation_kind::tanh;
  static constexpr const char* k_name = "tanh";
};

/// Exact math: library exp/tanh.
struct exact_math {
  static constexpr const char* k_name = "exact";
  static float sigmoid(float x) noexcept { return 1.0f / (1.0f + std::exp(-x)); }
  static float tanh(float x) noexcept { return std::tanh(x); }
#if S3GAZE_NET_HAS_SIMD
  static S3GAZE_FORCE_INLINE simd::batch sigmoid(simd::batch x) noexcept {
    const simd::batch one(1.0f);
    return one / (one + xsimd::exp(-x));
  }
  static S3GAZE_FORCE_INLINE simd::batch tanh(simd::batch x) noexcept { return xsimd::tanh(x); }
#endif
};

namespace detail {
// Eigen 3.4's generic_fast_tanh_float coefficients ([13/6] rational minimax on [-7.9, 7.9]).
inline constexpr float k_tanh_clamp = 7.90531110763549805f;
inline constexpr float k_ta1 = 4.89352455891786e-03f, k_ta3 = 6.37261928875436e-04f,
                       k_ta5 = 1.48572235717979e-05f, k_ta7 = 5.12229709037114e-08f,
                       k_ta9 = -8.60467152213735e-11f, k_ta11 = 2.00018790482477e-13f,
                       k_ta13 = -2.76076847742355e-16f;
inline constexpr float k_tb0 = 4.89352518554385e-03f, k_tb2 = 2.26843463243900e-03f,
                       k_tb4 = 1.18534705686654e-04f, k_tb6 = 1.19825839466702e-06f;
}  // namespace detail

/// Fast math: rational tanh, sigmoid through tanh. Maximum absolute error measured on this
/// machine (AMD EPYC, AVX-512 and scalar paths, x in [-20, 20] step 1e-4, vs double):
/// tanh 3.3e-7, sigmoid 2.3e-7, identical on the scalar and AVX-512 paths (the test asserts
/// <= 1e-6 for both). exact_math measured 9.3e-8 (tanh) and 8.9e-8 (sigmoid).
struct fast_math {
  static constexpr const char* k_name = "fast";
  static float tanh(float a) noexcept {
    using namespace detail;
    const float x = a > k_tanh_clamp ? k_tanh_clamp : (a < -k_tanh_clamp ? -k_tanh_clamp : a);
    const float x2 = x * x;
    float p = x2 * k_ta13 + k_ta11;
    p = x2 * p + k_ta9;
    p = x2 * p + k_ta7;
    p = x2 * p + k_ta5;
    p = x2 * p + k_ta3;
    p = x2 * p + k_ta1;
    p = x * p;
    float q = x2 * k_tb6 + k_tb4;
    q = x2 * q + k_tb2;
    q = x2 * q + k_tb0;
    return p / q;
  }
  static float sigmoid(float x) noexcept { return 0.5f + 0.5f * tanh(0.5f * x); }
#if S3GAZE_NET_HAS_SIMD
  static S3GAZE_FORCE_INLINE simd::batch tanh(simd::batch a) noexcept {
    using namespace detail;
    using b = simd::batch;
    const b x = xsimd::min(xsimd::max(a, b(-k_tanh_clamp)), b(k_tanh_clamp));
    const b x2 = x * x;
    b p = simd::fma(x2, b(k_ta13), b(k_ta11));
    p = simd::fma(x2, p, b(k_ta9));
    p = simd::fma(x2, p, b(k_ta7));
    p = simd::fma(x2, p, b(k_ta5));
    p = simd::fma(x2, p, b(k_ta3));
    p = simd::fma(x2, p, b(k_ta1));
    p = x * p;
    b q = simd::fma(x2, b(k_tb6), b(k_tb4));
    q = simd::fma(x2, q, b(k_tb2));
    q = simd::fma(x2, q, b(k_tb0));
    return p / q;
  }
  static S3GAZE_FORCE_INLINE simd::batch sigmoid(simd::batch x) noexcept {
    const simd::batch h(0.5f);
    return simd::fma(h, tanh(h * x), h);
  }
#endif
};

/// Applies activation A with math policy M to one float.
template <class A, class M>
inline float activate(float x) noexcept {
  if constexpr (A::k_kind == activation_kind::identity) {
    return x;
  } else if constexpr (A::k_kind == activation_kind::relu) {
    return x > 0.0f ? x : 0.0f;
  } else if constexpr (A::k_kind == activation_kind::sigmoid) {
    return M::sigmoid(x);
  } else {
    return M::tanh(x);
  }
}

#if S3GAZE_NET_HAS_SIMD
template <class A, class M>
S3GAZE_FORCE_INLINE simd::batch activate(simd::batch x) noexcept {
  if constexpr (A::k_kind == activation_kind::identity) {
    return x;
  } else if constexpr (A::k_kind == activation_kind::relu) {
    return xsimd::max(x, simd::batch(0.0f));
  } else if constexpr (A::k_kind == activation_kind::sigmoid) {
    return M::sigmoid(x);
  } else {
    return M::tanh(x);
  }
}
#endif

}  // namespace s3gaze::net

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
