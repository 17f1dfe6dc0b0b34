// core/units.hpp: unit literals for configuration (cycfi/q style).
//   using namespace s3gaze::literals;  auto hop = 10_ms;  auto a = 15_deg;  auto g = -20_dB;
// Time literals give seconds (double), angles give radians, _dB gives decibels unchanged and
// _hz hertz. Inside the library: seconds, radians, metres.
#pragma once

#include "math.hpp"

namespace s3gaze {
inline namespace literals {
constexpr double operator""_s(long double v) noexcept { return static_cast<double>(v); }
constexpr double operator""_s(unsigned long long v) noexcept { return static_cast<double>(v); }
constexpr double operator""_ms(long double v) noexcept { return static_cast<double>(v) * 1e-3; }
constexpr double operator""_ms(unsigned long long v) noexcept { return static_cast<double>(v) * 1e-3; }
constexpr double operator""_deg(long double v) noexcept { return static_cast<double>(v) * k_rad_per_deg; }
constexpr double operator""_deg(unsigned long long v) noexcept { return static_cast<double>(v) * k_rad_per_deg; }
constexpr double operator""_hz(long double v) noexcept { return static_cast<double>(v); }
constexpr double operator""_hz(unsigned long long v) noexcept { return static_cast<double>(v); }
constexpr double operator""_dB(long double v) noexcept { return static_cast<double>(v); }
constexpr double operator""_dB(unsigned long long v) noexcept { return static_cast<double>(v); }
constexpr double operator""_m(long double v) noexcept { return static_cast<double>(v); }
constexpr double operator""_m(unsigned long long v) noexcept { return static_cast<double>(v); }
}  // namespace literals
}  // namespace s3gaze
