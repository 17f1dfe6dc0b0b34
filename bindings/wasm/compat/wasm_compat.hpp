// SPDX-License-Identifier: MIT
// wasm_compat.hpp: force-included (-include) by bindings/wasm/build.sh.
// emscripten 3.1.6's libc++ has no floating-point std::to_chars; io/animation.hpp uses the
// fixed-precision form (and checks ec, falling back to snprintf itself). This overload gives
// the same digits as glibc's printf "%.*f" (the native fallback path) for finite values.
#pragma once
#if defined(__EMSCRIPTEN__) && defined(__cplusplus)
#include <charconv>
#include <cstdio>
#include <system_error>
namespace std {
inline to_chars_result to_chars(char* first, char* last, double v, chars_format, int precision) {
  const int n = std::snprintf(first, static_cast<size_t>(last - first), "%.*f", precision, v);
  if (n < 0 || n >= last - first) return {last, errc::value_too_large};
  return {first + n, errc()};
}
}  // namespace std
#endif
