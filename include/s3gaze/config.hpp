// SPDX-License-Identifier: MIT
// config.hpp: configuration macros and S3GAZE_ASSERT.
//
// S3GAZE_ASSERT(cond, msg) checks an internal precondition. Its behaviour is chosen at
// compile time by S3GAZE_ASSERT_MODE:
//   S3GAZE_ASSERT_MODE_NONE    (0) compiled out; the condition is not evaluated
//   S3GAZE_ASSERT_MODE_ABORT   (1) print file:line and message to stderr, then std::abort()
//   S3GAZE_ASSERT_MODE_THROW   (2) throw s3gaze::assert_failure (for tests; needs exceptions)
//   S3GAZE_ASSERT_MODE_HANDLER (3) call the handler installed with s3gaze::set_assert_handler;
//                                 if the handler returns, abort.
// Default: ABORT without NDEBUG, NONE with it. Asserts guard programming errors only; bad
// input is reported through s3gaze::status values, never through asserts.
#pragma once

#include <cstdio>
#include <cstdlib>

#define S3GAZE_ASSERT_MODE_NONE 0
#define S3GAZE_ASSERT_MODE_ABORT 1
#define S3GAZE_ASSERT_MODE_THROW 2
#define S3GAZE_ASSERT_MODE_HANDLER 3

#ifndef S3GAZE_ASSERT_MODE
#ifdef NDEBUG
#define S3GAZE_ASSERT_MODE S3GAZE_ASSERT_MODE_NONE
#else
#define S3GAZE_ASSERT_MODE S3GAZE_ASSERT_MODE_ABORT
#endif
#endif

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS) || defined(_CPPUNWIND)
#define S3GAZE_HAS_EXCEPTIONS 1
#else
#define S3GAZE_HAS_EXCEPTIONS 0
#endif

#if defined(__GNUC__) || defined(__clang__)
#define S3GAZE_FORCE_INLINE inline __attribute__((always_inline))
#define S3GAZE_RESTRICT __restrict__
#define S3GAZE_LIKELY(x) __builtin_expect(!!(x), 1)
#define S3GAZE_UNLIKELY(x) __builtin_expect(!!(x), 0)
#elif defined(_MSC_VER)
#define S3GAZE_FORCE_INLINE __forceinline
#define S3GAZE_RESTRICT __restrict
#define S3GAZE_LIKELY(x) (x)
#define S3GAZE_UNLIKELY(x) (x)
#else
#define S3GAZE_FORCE_INLINE inline
#define S3GAZE_RESTRICT
#define S3GAZE_LIKELY(x) (x)
#define S3GAZE_UNLIKELY(x) (x)
#endif

#if S3GAZE_ASSERT_MODE == S3GAZE_ASSERT_MODE_THROW
#if !S3GAZE_HAS_EXCEPTIONS
#error "S3GAZE_ASSERT_MODE_THROW needs exceptions"
#endif
#include <stdexcept>
#include <string>
#endif

namespace s3gaze {

/// Signature of a user assert handler: condition text, message, file, line.
using assert_handler_fn = void (*)(const char* cond, const char* msg, const char* file, int line);

namespace detail {
inline assert_handler_fn& assert_handler_slot() noexcept {
  static assert_handler_fn h = nullptr;
  return h;
}
}  // namespace detail

/// Installs the handler used in S3GAZE_ASSERT_MODE_HANDLER; returns the previous one.
inline assert_handler_fn set_assert_handler(assert_handler_fn h) noexcept {
  assert_handler_fn old = detail::assert_handler_slot();
  detail::assert_handler_slot() = h;
  return old;
}

#if S3GAZE_ASSERT_MODE == S3GAZE_ASSERT_MODE_THROW
/// Thrown by S3GAZE_ASSERT in S3GAZE_ASSERT_MODE_THROW.
struct assert_failure : std::logic_error {
  using std::logic_error::logic_error;
};
#endif

namespace detail {
[[noreturn]] inline void assert_abort(const char* cond, const char* msg, const char* file,
                                      int line) noexcept {
  std::fprintf(stderr, "s3gaze: assertion failed: %s (%s) at %s:%d\n", cond, msg, file, line);
  std::abort();
}
#if S3GAZE_ASSERT_MODE == S3GAZE_ASSERT_MODE_THROW
[[noreturn]] inline void assert_throw(const char* cond, const char* msg, const char* file,
                                      int line) {
  throw assert_failure(std::string("s3gaze: assertion failed: ") + cond + " (" + msg + ") at " +
                       file + ":" + std::to_string(line));
}
#endif
inline void assert_call_handler(const char* cond, const char* msg, const char* file,
                                int line) noexcept {
  if (assert_handler_fn h = assert_handler_slot()) h(cond, msg, file, line);
  assert_abort(cond, msg, file, line);
}
}  // namespace detail
}  // namespace s3gaze

#if S3GAZE_ASSERT_MODE == S3GAZE_ASSERT_MODE_NONE
#define S3GAZE_ASSERT(cond, msg) ((void)0)
#elif S3GAZE_ASSERT_MODE == S3GAZE_ASSERT_MODE_ABORT
#define S3GAZE_ASSERT(cond, msg) \
  (S3GAZE_LIKELY(cond) ? (void)0 : ::s3gaze::detail::assert_abort(#cond, msg, __FILE__, __LINE__))
#elif S3GAZE_ASSERT_MODE == S3GAZE_ASSERT_MODE_THROW
#define S3GAZE_ASSERT(cond, msg) \
  (S3GAZE_LIKELY(cond) ? (void)0 : ::s3gaze::detail::assert_throw(#cond, msg, __FILE__, __LINE__))
#elif S3GAZE_ASSERT_MODE == S3GAZE_ASSERT_MODE_HANDLER
#define S3GAZE_ASSERT(cond, msg)                                                       \
  (S3GAZE_LIKELY(cond) ? (void)0                                                       \
                       : ::s3gaze::detail::assert_call_handler(#cond, msg, __FILE__, __LINE__))
#else
#error "unknown S3GAZE_ASSERT_MODE"
#endif
