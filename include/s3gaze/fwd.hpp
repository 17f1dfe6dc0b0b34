// SPDX-License-Identifier: MIT
// fwd.hpp: forward declarations of the core types.
#pragma once
#include <cstddef>
#include <cstdint>
namespace s3gaze {
enum class status : std::uint8_t;
template <class T> class span;
template <class T, std::size_t N> class static_vector;
template <class T, std::size_t N> class ring_buffer;
class rng;
class allocator;
}  // namespace s3gaze
