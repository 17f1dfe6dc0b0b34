// SPDX-License-Identifier: MIT
// core/ring_buffer.hpp: a fixed-capacity FIFO queue stored inline.
#pragma once

#include <cstddef>
#include <type_traits>

#include "../config.hpp"

namespace s3gaze {

/// FIFO of at most N elements, no allocation. Index 0 is the oldest element.
/// T must be default-constructible and copy/move-assignable (slots are reused).
template <class T, std::size_t N>
class ring_buffer {
  static_assert(N > 0, "ring_buffer capacity must be positive");
  static_assert(std::is_default_constructible_v<T>, "ring_buffer needs default-constructible T");

 public:
  using value_type = T;

  static constexpr std::size_t capacity() noexcept { return N; }
  std::size_t size() const noexcept { return m_size; }
  bool empty() const noexcept { return m_size == 0; }
  bool full() const noexcept { return m_size == N; }
  void clear() noexcept {
    m_head = 0;
    m_size = 0;
  }

  /// Appends v at the back; returns false (and changes nothing) when full.
  bool push(const T& v) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    if (m_size == N) return false;
    m_data[wrap(m_head + m_size)] = v;
    ++m_size;
    return true;
  }
  /// Appends v, dropping the oldest element when full.
  void push_overwrite(const T& v) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    if (m_size == N) {
      m_data[m_head] = v;
      m_head = wrap(m_head + 1);
    } else {
      m_data[wrap(m_head + m_size)] = v;
      ++m_size;
    }
  }
  /// Removes and returns the oldest element.
  T pop() noexcept(std::is_nothrow_move_constructible_v<T>) {
    S3GAZE_ASSERT(m_size > 0, "pop on empty ring_buffer");
    T v = static_cast<T&&>(m_data[m_head]);
    m_head = wrap(m_head + 1);
    --m_size;
    return v;
  }
  /// Drops the n oldest elements (n <= size()).
  void discard(std::size_t n) noexcept {
    S3GAZE_ASSERT(n <= m_size, "discard more than size");
    m_head = wrap(m_head + n);
    m_size -= n;
  }
  T& operator[](std::size_t i) noexcept {
    S3GAZE_ASSERT(i < m_size, "ring_buffer index out of range");
    return m_data[wrap(m_head + i)];
  }
  const T& operator[](std::size_t i) const noexcept {
    S3GAZE_ASSERT(i < m_size, "ring_buffer index out of range");
    return m_data[wrap(m_head + i)];
  }
  T& front() noexcept { return (*this)[0]; }
  const T& front() const noexcept { return (*this)[0]; }
  T& back() noexcept { return (*this)[m_size - 1]; }
  const T& back() const noexcept { return (*this)[m_size - 1]; }

 private:
  static constexpr std::size_t wrap(std::size_t i) noexcept { return i % N; }
  T m_data[N]{};
  std::size_t m_head = 0;
  std::size_t m_size = 0;
};

}  // namespace s3gaze
