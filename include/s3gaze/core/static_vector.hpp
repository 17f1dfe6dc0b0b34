// SPDX-License-Identifier: MIT
// core/static_vector.hpp: a vector with a compile-time capacity and no heap allocation.
#pragma once

#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>

#include "../config.hpp"

namespace s3gaze {

/// A contiguous sequence of at most N elements stored inline. Operations that would exceed
/// the capacity return false (never throw, never allocate). Elements are constructed in
/// place and destroyed on removal.
template <class T, std::size_t N>
class static_vector {
  static_assert(N > 0, "static_vector capacity must be positive");

 public:
  using value_type = T;
  using size_type = std::size_t;
  using iterator = T*;
  using const_iterator = const T*;

  static_vector() noexcept = default;
  static_vector(const static_vector& o) noexcept(std::is_nothrow_copy_constructible_v<T>) {
    for (const T& v : o) emplace_back(v);
  }
  static_vector(static_vector&& o) noexcept(std::is_nothrow_move_constructible_v<T>) {
    for (T& v : o) emplace_back(std::move(v));
  }
  static_vector& operator=(const static_vector& o) noexcept(std::is_nothrow_copy_constructible_v<T>) {
    if (this != &o) {
      clear();
      for (const T& v : o) emplace_back(v);
    }
    return *this;
  }
  static_vector& operator=(static_vector&& o) noexcept(std::is_nothrow_move_constructible_v<T>) {
    if (this != &o) {
      clear();
      for (T& v : o) emplace_back(std::move(v));
    }
    return *this;
  }
  ~static_vector() { clear(); }

  static constexpr std::size_t capacity() noexcept { return N; }
  std::size_t size() const noexcept { return m_size; }
  bool empty() const noexcept { return m_size == 0; }
  bool full() const noexcept { return m_size == N; }

  T* data() noexcept { return std::launder(reinterpret_cast<T*>(m_storage)); }
  const T* data() const noexcept { return std::launder(reinterpret_cast<const T*>(m_storage)); }
  T* begin() noexcept { return data(); }
  T* end() noexcept { return data() + m_size; }
  const T* begin() const noexcept { return data(); }
  const T* end() const noexcept { return data() + m_size; }

  T& operator[](std::size_t i) noexcept {
    S3GAZE_ASSERT(i < m_size, "static_vector index out of range");
    return data()[i];
  }
  const T& operator[](std::size_t i) const noexcept {
    S3GAZE_ASSERT(i < m_size, "static_vector index out of range");
    return data()[i];
  }
  T& front() noexcept { return (*this)[0]; }
  const T& front() const noexcept { return (*this)[0]; }
  T& back() noexcept { return (*this)[m_size - 1]; }
  const T& back() const noexcept { return (*this)[m_size - 1]; }

  /// Appends v; returns false (and changes nothing) when full.
  bool push_back(const T& v) noexcept(std::is_nothrow_copy_constructible_v<T>) {
    return emplace_back(v);
  }
  bool push_back(T&& v) noexcept(std::is_nothrow_move_constructible_v<T>) {
    return emplace_back(std::move(v));
  }
  template <class... A>
  bool emplace_back(A&&... a) noexcept(std::is_nothrow_constructible_v<T, A...>) {
    if (m_size == N) return false;
    ::new (static_cast<void*>(m_storage + m_size * sizeof(T))) T(std::forward<A>(a)...);
    ++m_size;
    return true;
  }
  void pop_back() noexcept {
    S3GAZE_ASSERT(m_size > 0, "pop_back on empty static_vector");
    data()[--m_size].~T();
  }
  /// Resizes to n elements (value-initialising new ones); false when n > capacity.
  bool resize(std::size_t n) noexcept(std::is_nothrow_default_constructible_v<T>) {
    if (n > N) return false;
    while (m_size > n) pop_back();
    while (m_size < n) emplace_back();
    return true;
  }
  /// Removes the element at i, shifting the rest down.
  void erase(std::size_t i) noexcept(std::is_nothrow_move_assignable_v<T>) {
    S3GAZE_ASSERT(i < m_size, "erase index out of range");
    for (std::size_t k = i + 1; k < m_size; ++k) data()[k - 1] = std::move(data()[k]);
    pop_back();
  }
  void clear() noexcept {
    if constexpr (!std::is_trivially_destructible_v<T>) {
      for (std::size_t i = 0; i < m_size; ++i) data()[i].~T();
    }
    m_size = 0;
  }

 private:
  alignas(T) unsigned char m_storage[N * sizeof(T)];
  std::size_t m_size = 0;
};

}  // namespace s3gaze
