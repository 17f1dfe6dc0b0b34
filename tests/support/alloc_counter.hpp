// SPDX-License-Identifier: MIT
// Counts global operator new calls made while an alloc_guard is alive (any thread).
//   s3gaze_test::alloc_guard g;  pipeline.process(...);  REQUIRE(g.count() == 0);
// The replacement operators (tests/support/catch_main.cpp) sit on malloc/free, so they also
// work under AddressSanitizer.
#pragma once
#include <atomic>

namespace s3gaze_test {
namespace detail {
extern std::atomic<long long> g_alloc_count;
extern std::atomic<int> g_alloc_tracking;
}  // namespace detail

class alloc_guard {
 public:
  alloc_guard() noexcept : m_start(detail::g_alloc_count.load()) { ++detail::g_alloc_tracking; }
  ~alloc_guard() { --detail::g_alloc_tracking; }
  alloc_guard(const alloc_guard&) = delete;
  alloc_guard& operator=(const alloc_guard&) = delete;
  long long count() const noexcept { return detail::g_alloc_count.load() - m_start; }

 private:
  long long m_start;
};
}  // namespace s3gaze_test
