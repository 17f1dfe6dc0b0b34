// SPDX-License-Identifier: MIT
// embedded/semihost.hpp: the few ARM semihosting calls the image uses (open, read, write,
// file length, close, console text, exit), issued directly with BKPT 0xAB so that no C library
// stdio (which would allocate its FILE buffers with malloc) is linked.
#pragma once

#include <cstddef>
#include <cstdint>

namespace semihost {

inline int call(int op, const void* arg) noexcept {
  register int r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

inline std::size_t length(const char* s) noexcept {
  std::size_t n = 0;
  while (s[n]) ++n;
  return n;
}

/// mode: 1 = "rb", 5 = "wb" (the semihosting open modes). Returns a handle, -1 on error.
inline int open(const char* path, int mode) noexcept {
  const std::uintptr_t a[3] = {reinterpret_cast<std::uintptr_t>(path), static_cast<std::uintptr_t>(mode),
                               length(path)};
  return call(0x01, a);
}
inline int close(int h) noexcept {
  const std::uintptr_t a[1] = {static_cast<std::uintptr_t>(h)};
  return call(0x02, a);
}
/// Returns the number of bytes NOT written (0 = all).
inline int write(int h, const void* p, std::size_t n) noexcept {
  const std::uintptr_t a[3] = {static_cast<std::uintptr_t>(h), reinterpret_cast<std::uintptr_t>(p), n};
  return call(0x05, a);
}
/// Returns the number of bytes NOT read (0 = all).
inline int read(int h, void* p, std::size_t n) noexcept {
  const std::uintptr_t a[3] = {static_cast<std::uintptr_t>(h), reinterpret_cast<std::uintptr_t>(p), n};
  return call(0x06, a);
}
inline int flen(int h) noexcept {
  const std::uintptr_t a[1] = {static_cast<std::uintptr_t>(h)};
  return call(0x0C, a);
}
inline void puts(const char* s) noexcept { call(0x04, s); }
[[noreturn]] inline void exit(int code) noexcept {
  // ADP_Stopped_ApplicationExit (0x20026) with a status: SYS_EXIT_EXTENDED-style block.
  const std::uintptr_t a[2] = {0x20026u, static_cast<std::uintptr_t>(code)};
  call(0x20, a);
  for (;;) {
  }
}

/// Console output of text and unsigned numbers without printf.
class line {
 public:
  line& operator<<(const char* s) noexcept {
    while (*s && m_n + 1 < sizeof(m_buf)) m_buf[m_n++] = *s++;
    return *this;
  }
  line& operator<<(unsigned long long v) noexcept {
    char d[24];
    int k = 0;
    do {
      d[k++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v);
    while (k && m_n + 1 < sizeof(m_buf)) m_buf[m_n++] = d[--k];
    return *this;
  }
  ~line() {
    m_buf[m_n++] = '\n';
    m_buf[m_n] = 0;
    puts(m_buf);
  }

 private:
  char m_buf[200];
  std::size_t m_n = 0;
};

}  // namespace semihost
