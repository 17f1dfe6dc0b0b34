// SPDX-License-Identifier: MIT
// core/math.hpp: vector types, angle helpers and deterministic elementary functions.
//
// det_log and det_exp are ports of fdlibm's e_log.c / e_exp.c (Sun Microsystems, 1993,
// freely redistributable): pure double arithmetic on explicit operations, accurate to
// < 1 ulp. Unlike std::log/std::exp, whose last bit differs between libm versions and
// platforms, they give the same bits everywhere as long as the compiler does not fuse
// multiply-adds; the s3gaze CMake target adds -ffp-contract=off for that reason. The
// random generator uses them so a seed gives the same animation on x86-64 and ARM.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace s3gaze {

using vec2 = Eigen::Vector2f;
using vec3 = Eigen::Vector3f;
using vec4 = Eigen::Vector4f;
using mat3 = Eigen::Matrix3f;
using quat = Eigen::Quaternionf;
using vec3d = Eigen::Vector3d;

inline constexpr double k_pi = 3.14159265358979323846;
inline constexpr double k_two_pi = 6.28318530717958647692;
inline constexpr double k_deg_per_rad = 57.29577951308232087680;
inline constexpr double k_rad_per_deg = 0.01745329251994329577;

template <class T>
constexpr T deg2rad(T deg) noexcept {
  return deg * static_cast<T>(k_rad_per_deg);
}
template <class T>
constexpr T rad2deg(T rad) noexcept {
  return rad * static_cast<T>(k_deg_per_rad);
}
template <class T>
constexpr T clamp(T v, T lo, T hi) noexcept {
  return v < lo ? lo : (hi < v ? hi : v);
}
/// Hermite smoothstep on [e0, e1].
template <class T>
constexpr T smoothstep(T e0, T e1, T x) noexcept {
  T t = clamp((x - e0) / (e1 - e0), T(0), T(1));
  return t * t * (T(3) - T(2) * t);
}

namespace detail {
inline std::uint32_t hi_word(double x) noexcept {
  std::uint64_t b;
  std::memcpy(&b, &x, 8);
  return static_cast<std::uint32_t>(b >> 32);
}
inline std::uint32_t lo_word(double x) noexcept {
  std::uint64_t b;
  std::memcpy(&b, &x, 8);
  return static_cast<std::uint32_t>(b);
}
inline double with_hi_word(double x, std::uint32_t hi) noexcept {
  std::uint64_t b;
  std::memcpy(&b, &x, 8);
  b = (b & 0xffffffffull) | (static_cast<std::uint64_t>(hi) << 32);
  std::memcpy(&x, &b, 8);
  return x;
}
}  // namespace detail

/// Natural logarithm, deterministic across platforms (fdlibm e_log.c).
inline double det_log(double x) noexcept {
  constexpr double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10,
                   two54 = 1.80143985094819840000e+16, Lg1 = 6.666666666666735130e-01,
                   Lg2 = 3.999999999940941908e-01, Lg3 = 2.857142874366239149e-01,
                   Lg4 = 2.222219843214978396e-01, Lg5 = 1.818357216161805012e-01,
                   Lg6 = 1.531383769920937332e-01, Lg7 = 1.479819860511658591e-01;
  std::int32_t hx = static_cast<std::int32_t>(detail::hi_word(x));
  std::uint32_t lx = detail::lo_word(x);
  std::int32_t k = 0;
  if (hx < 0x00100000) {
    if (((hx & 0x7fffffff) | static_cast<std::int32_t>(lx)) == 0)
      return -std::numeric_limits<double>::infinity();
    if (hx < 0) return std::numeric_limits<double>::quiet_NaN();
    k -= 54;
    x *= two54;
    hx = static_cast<std::int32_t>(detail::hi_word(x));
  }
  if (hx >= 0x7ff00000) return x + x;
  k += (hx >> 20) - 1023;
  hx &= 0x000fffff;
  std::int32_t i = (hx + 0x95f64) & 0x100000;
  x = detail::with_hi_word(x, static_cast<std::uint32_t>(hx | (i ^ 0x3ff00000)));
  k += (i >> 20);
  const double f = x - 1.0;
  if ((0x000fffff & (2 + hx)) < 3) {
    if (f == 0.0) {
      if (k == 0) return 0.0;
      const double dk = static_cast<double>(k);
      return dk * ln2_hi + dk * ln2_lo;
    }
    const double R = f * f * (0.5 - 0.33333333333333333 * f);
    if (k == 0) return f - R;
    const double dk = static_cast<double>(k);
    return dk * ln2_hi - ((R - dk * ln2_lo) - f);
  }
  const double s = f / (2.0 + f);
  const double dk = static_cast<double>(k);
  const double z = s * s;
  i = hx - 0x6147a;
  const double w = z * z;
  const std::int32_t j = 0x6b851 - hx;
  const double t1 = w * (Lg2 + w * (Lg4 + w * Lg6));
  const double t2 = z * (Lg1 + w * (Lg3 + w * (Lg5 + w * Lg7)));
  i |= j;
  const double R = t2 + t1;
  if (i > 0) {
    const double hfsq = 0.5 * f * f;
    if (k == 0) return f - (hfsq - s * (hfsq + R));
    return dk * ln2_hi - ((hfsq - (s * (hfsq + R) + dk * ln2_lo)) - f);
  }
  if (k == 0) return f - s * (f - R);
  return dk * ln2_hi - ((s * (f - R) - dk * ln2_lo) - f);
}

/// Exponential, deterministic across platforms (fdlibm e_exp.c).
inline double det_exp(double x) noexcept {
  constexpr double halF[2] = {0.5, -0.5}, o_threshold = 7.09782712893383973096e+02,
                   u_threshold = -7.45133219101941108420e+02,
                   ln2HI[2] = {6.93147180369123816490e-01, -6.93147180369123816490e-01},
                   ln2LO[2] = {1.90821492927058770002e-10, -1.90821492927058770002e-10},
                   invln2 = 1.44269504088896338700e+00, P1 = 1.66666666666666019037e-01,
                   P2 = -2.77777777770155933842e-03, P3 = 6.61375632143793436117e-05,
                   P4 = -1.65339022054652515390e-06, P5 = 4.13813679705723846039e-08,
                   twom1000 = 9.33263618503218878990e-302;
  std::uint32_t hxu = detail::hi_word(x);
  const int xsb = static_cast<int>((hxu >> 31) & 1u);
  hxu &= 0x7fffffffu;
  double hi = 0.0, lo = 0.0;
  int k = 0;
  if (hxu >= 0x40862E42u) {
    if (hxu >= 0x7ff00000u) {
      if (((hxu & 0xfffffu) | detail::lo_word(x)) != 0) return x + x;
      return xsb == 0 ? x : 0.0;
    }
    if (x > o_threshold) return std::numeric_limits<double>::infinity();
    if (x < u_threshold) return 0.0;
  }
  if (hxu > 0x3fd62e42u) {
    if (hxu < 0x3FF0A2B2u) {
      hi = x - ln2HI[xsb];
      lo = ln2LO[xsb];
      k = 1 - xsb - xsb;
    } else {
      k = static_cast<int>(invln2 * x + halF[xsb]);
      const double t = k;
      hi = x - t * ln2HI[0];
      lo = t * ln2LO[0];
    }
    x = hi - lo;
  } else if (hxu < 0x3e300000u) {
    return 1.0 + x;
  }
  const double t = x * x;
  const double c = x - t * (P1 + t * (P2 + t * (P3 + t * (P4 + t * P5))));
  if (k == 0) return 1.0 - ((x * c) / (c - 2.0) - x);
  double y = 1.0 - ((lo - (x * c) / (2.0 - c)) - hi);
  if (k >= -1021) {
    return detail::with_hi_word(
        y, static_cast<std::uint32_t>(static_cast<std::int32_t>(detail::hi_word(y)) + k * 1048576));
  }
  y = detail::with_hi_word(y, static_cast<std::uint32_t>(
                                  static_cast<std::int32_t>(detail::hi_word(y)) + (k + 1000) * 1048576));
  return y * twom1000;
}

/// x^y for x > 0, deterministic (exp(y ln x)); a few ulp.
inline double det_pow(double x, double y) noexcept { return det_exp(y * det_log(x)); }

}  // namespace s3gaze
