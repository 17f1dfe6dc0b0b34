// SPDX-License-Identifier: MIT
// core/allocator.hpp: the allocator interface set-up code allocates through.
//
// As in ACL, the library never calls the global heap on its own initiative: code that needs
// memory at set-up (resampler filter tables, run-time-loaded weights, large scratch buffers)
// takes an `allocator&`. The streaming hot path allocates nothing at all.
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>

namespace s3gaze {

/// Abstract allocator. Implementations return nullptr on failure (never throw).
class allocator {
 public:
  virtual ~allocator() = default;
  virtual void* allocate(std::size_t bytes, std::size_t align) noexcept = 0;
  virtual void deallocate(void* p, std::size_t bytes, std::size_t align) noexcept = 0;
};

/// The global heap, through aligned nothrow operator new.
class default_allocator final : public allocator {
 public:
  void* allocate(std::size_t bytes, std::size_t align) noexcept override {
    return ::operator new(bytes, std::align_val_t(align), std::nothrow);
  }
  void deallocate(void* p, std::size_t, std::size_t align) noexcept override {
    ::operator delete(p, std::align_val_t(align));
  }
  static default_allocator& instance() noexcept {
    static default_allocator a;
    return a;
  }
};

/// A bump allocator over a caller-owned buffer (e.g. a static array on an embedded target).
/// deallocate() is a no-op; reset() frees everything at once.
class arena final : public allocator {
 public:
  arena(void* buffer, std::size_t bytes) noexcept
      : m_begin(static_cast<unsigned char*>(buffer)), m_size(bytes) {}
  void* allocate(std::size_t bytes, std::size_t align) noexcept override {
    const std::uintptr_t base = reinterpret_cast<std::uintptr_t>(m_begin);
    std::uintptr_t p = base + m_used;
    p = (p + (align - 1)) & ~static_cast<std::uintptr_t>(align - 1);
    const std::size_t off = static_cast<std::size_t>(p - base);
    if (off > m_size || bytes > m_size - off) return nullptr;
    m_used = off + bytes;
    return m_begin + off;
  }
  void deallocate(void*, std::size_t, std::size_t) noexcept override {}
  void reset() noexcept { m_used = 0; }
  std::size_t used() const noexcept { return m_used; }
  std::size_t capacity() const noexcept { return m_size; }

 private:
  unsigned char* m_begin;
  std::size_t m_size;
  std::size_t m_used = 0;
};

}  // namespace s3gaze
