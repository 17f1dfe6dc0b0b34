// SPDX-License-Identifier: MIT
// core/span.hpp: a minimal C++17 stand-in for std::span (dynamic extent only).
#pragma once

#include <array>
#include <cstddef>
#include <type_traits>

#include "../config.hpp"

namespace s3gaze {

/// A non-owning view of `size()` contiguous objects of type T. Bounds are checked with
/// S3GAZE_ASSERT only.
template <class T>
class span {
 public:
  using element_type = T;
  using value_type = std::remove_cv_t<T>;
  using size_type = std::size_t;
  using pointer = T*;
  using reference = T&;
  using iterator = T*;

  constexpr span() noexcept = default;
  constexpr span(T* data, std::size_t size) noexcept : m_data(data), m_size(size) {}
  template <std::size_t N>
  constexpr span(T (&arr)[N]) noexcept : m_data(arr), m_size(N) {}
  template <class U, std::size_t N,
            class = std::enable_if_t<std::is_convertible_v<U (*)[], T (*)[]>>>
  constexpr span(std::array<U, N>& arr) noexcept : m_data(arr.data()), m_size(N) {}
  template <class U, std::size_t N,
            class = std::enable_if_t<std::is_convertible_v<const U (*)[], T (*)[]>>>
  constexpr span(const std::array<U, N>& arr) noexcept : m_data(arr.data()), m_size(N) {}
  /// From any contiguous container with data() and size() (std::vector, static_vector, ...).
  template <class C,
            class = std::enable_if_t<
                !std::is_array_v<std::remove_reference_t<C>> &&
                std::is_convertible_v<std::remove_pointer_t<decltype(std::declval<C&>().data())> (*)[],
                                      T (*)[]>>,
            class = decltype(std::declval<C&>().size())>
  constexpr span(C& c) noexcept : m_data(c.data()), m_size(static_cast<std::size_t>(c.size())) {}
  /// span<const T> from span<T>.
  template <class U, class = std::enable_if_t<std::is_convertible_v<U (*)[], T (*)[]> &&
                                              !std::is_same_v<U, T>>>
  constexpr span(const span<U>& s) noexcept : m_data(s.data()), m_size(s.size()) {}

  constexpr T* data() const noexcept { return m_data; }
  constexpr std::size_t size() const noexcept { return m_size; }
  constexpr std::size_t size_bytes() const noexcept { return m_size * sizeof(T); }
  constexpr bool empty() const noexcept { return m_size == 0; }
  constexpr T* begin() const noexcept { return m_data; }
  constexpr T* end() const noexcept { return m_data + m_size; }
  constexpr T& operator[](std::size_t i) const noexcept {
    S3GAZE_ASSERT(i < m_size, "span index out of range");
    return m_data[i];
  }
  constexpr T& front() const noexcept { return (*this)[0]; }
  constexpr T& back() const noexcept { return (*this)[m_size - 1]; }
  constexpr span subspan(std::size_t offset, std::size_t count) const noexcept {
    S3GAZE_ASSERT(offset <= m_size && count <= m_size - offset, "subspan out of range");
    return span(m_data + offset, count);
  }
  constexpr span subspan(std::size_t offset) const noexcept {
    S3GAZE_ASSERT(offset <= m_size, "subspan out of range");
    return span(m_data + offset, m_size - offset);
  }
  constexpr span first(std::size_t n) const noexcept { return subspan(0, n); }
  constexpr span last(std::size_t n) const noexcept { return subspan(m_size - n, n); }

 private:
  T* m_data = nullptr;
  std::size_t m_size = 0;
};

template <class T, std::size_t N>
span(T (&)[N]) -> span<T>;
template <class T, std::size_t N>
span(std::array<T, N>&) -> span<T>;
template <class T, std::size_t N>
span(const std::array<T, N>&) -> span<const T>;

}  // namespace s3gaze
