// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <string>

#include <s3gaze/core/core.hpp>

#include "support/alloc_counter.hpp"

TEST_CASE("static_vector stays within capacity and never allocates", "[core][static_vector]") {
  s3gaze_test::alloc_guard g;
  s3gaze::static_vector<int, 3> v;
  REQUIRE(v.empty());
  REQUIRE(v.push_back(1));
  REQUIRE(v.push_back(2));
  REQUIRE(v.emplace_back(3));
  REQUIRE(v.full());
  REQUIRE_FALSE(v.push_back(4));
  REQUIRE(v.size() == 3);
  REQUIRE(v[0] == 1);
  REQUIRE(v.back() == 3);
  v.erase(0);
  REQUIRE(v.size() == 2);
  REQUIRE(v[0] == 2);
  REQUIRE(v.resize(3));
  REQUIRE(v[2] == 0);
  REQUIRE_FALSE(v.resize(4));
  int sum = 0;
  for (int x : v) sum += x;
  REQUIRE(sum == 5);
  REQUIRE(g.count() == 0);
}

TEST_CASE("static_vector destroys non-trivial elements", "[core][static_vector]") {
  s3gaze::static_vector<std::string, 2> v;
  v.push_back(std::string(100, 'x'));
  auto w = v;
  REQUIRE(w[0].size() == 100);
  v.clear();
  REQUIRE(v.empty());
  REQUIRE(w.size() == 1);
}

TEST_CASE("ring_buffer is a FIFO with oldest at index 0", "[core][ring_buffer]") {
  s3gaze::ring_buffer<int, 4> r;
  for (int i = 0; i < 4; ++i) REQUIRE(r.push(i));
  REQUIRE_FALSE(r.push(9));
  REQUIRE(r.front() == 0);
  REQUIRE(r.pop() == 0);
  REQUIRE(r.push(4));
  REQUIRE(r[0] == 1);
  REQUIRE(r[3] == 4);
  r.push_overwrite(5);
  REQUIRE(r.size() == 4);
  REQUIRE(r[0] == 2);
  REQUIRE(r.back() == 5);
  r.discard(2);
  REQUIRE(r.size() == 2);
  REQUIRE(r.front() == 4);
}

TEST_CASE("span views and subspans", "[core][span]") {
  int a[5] = {1, 2, 3, 4, 5};
  s3gaze::span<int> s(a);
  REQUIRE(s.size() == 5);
  REQUIRE(s.subspan(1, 3)[0] == 2);
  REQUIRE(s.last(2)[1] == 5);
  s3gaze::span<const int> c = s;
  REQUIRE(c.first(2).size() == 2);
  std::array<float, 3> arr{1, 2, 3};
  s3gaze::span<const float> sa(arr);
  REQUIRE(sa[2] == 3.f);
  s3gaze::static_vector<double, 4> sv;
  sv.push_back(1.5);
  s3gaze::span<double> ss(sv);
  REQUIRE(ss.size() == 1);
}

TEST_CASE("status codes have names", "[core][status]") {
  REQUIRE(s3gaze::ok(s3gaze::status::ok));
  REQUIRE_FALSE(s3gaze::ok(s3gaze::status::parse_error));
  REQUIRE(std::string(s3gaze::to_string(s3gaze::status::capacity_exceeded)) == "capacity exceeded");
}

// Tests build with S3GAZE_ASSERT_MODE_THROW. (Inside noexcept library functions a throwing
// assert terminates, which is still a loud failure; here we exercise the macro directly.)
static int checked_div(int a, int b) {
  S3GAZE_ASSERT(b != 0, "division by zero");
  return a / b;
}
TEST_CASE("S3GAZE_ASSERT throws in test mode", "[core][assert]") {
  REQUIRE(checked_div(6, 3) == 2);
  REQUIRE_THROWS_AS(checked_div(1, 0), s3gaze::assert_failure);
  REQUIRE_THROWS_WITH(checked_div(1, 0), Catch::Contains("division by zero"));
}

TEST_CASE("arena allocator bumps and aligns", "[core][allocator]") {
  alignas(64) unsigned char buf[256];
  s3gaze::arena a(buf, sizeof buf);
  void* p = a.allocate(10, 16);
  void* q = a.allocate(10, 64);
  REQUIRE(p != nullptr);
  REQUIRE(q != nullptr);
  REQUIRE(reinterpret_cast<std::uintptr_t>(q) % 64 == 0);
  REQUIRE(a.allocate(1000, 8) == nullptr);
  a.reset();
  REQUIRE(a.used() == 0);
}
