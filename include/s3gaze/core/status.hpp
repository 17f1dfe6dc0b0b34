// SPDX-License-Identifier: MIT
// core/status.hpp: small result codes returned by every fallible core function.
#pragma once

#include <cstdint>

namespace s3gaze {

/// Result of a fallible core operation. The core never throws; it returns one of these.
enum class status : std::uint8_t {
  ok = 0,
  invalid_argument,   ///< a parameter is out of its documented domain
  capacity_exceeded,  ///< a compile-time capacity (agents, hotspots, tags, frames) is too small
  not_initialized,    ///< init() was not called or failed
  out_of_range,       ///< an index or time lies outside the valid range
  non_finite,         ///< a NaN or infinity was found where a finite number is required
  parse_error,        ///< malformed text input
  io_error,           ///< a file could not be read or written
  unsupported,        ///< a valid but unsupported format or option
  internal            ///< a bug: please report
};

constexpr bool ok(status s) noexcept { return s == status::ok; }

constexpr const char* to_string(status s) noexcept {
  switch (s) {
    case status::ok: return "ok";
    case status::invalid_argument: return "invalid argument";
    case status::capacity_exceeded: return "capacity exceeded";
    case status::not_initialized: return "not initialized";
    case status::out_of_range: return "out of range";
    case status::non_finite: return "non-finite value";
    case status::parse_error: return "parse error";
    case status::io_error: return "i/o error";
    case status::unsupported: return "unsupported";
    case status::internal: return "internal error";
  }
  return "unknown status";
}

}  // namespace s3gaze
