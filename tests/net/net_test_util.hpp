// SPDX-License-Identifier: MIT
// Shared helpers of the net tests: reading reference JSON, comparing sequences.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <s3gaze/io/file.hpp>

namespace net_test {

inline std::string data_path(const std::string& name) {
  return std::string(S3GAZE_TEST_DATA_DIR) + "/net/" + name;
}

/// Parses tests/data/net/<name>; an empty object when missing or malformed (tests REQUIRE).
inline nlohmann::json load_ref(const std::string& name) {
  auto text = s3gaze::io::read_file(data_path(name));
  if (!text) return nlohmann::json::object();
  auto j = nlohmann::json::parse(*text, nullptr, false);
  return j.is_discarded() ? nlohmann::json::object() : j;
}

/// [T][W] JSON array -> row-major floats; sets rows/cols.
inline std::vector<float> flat(const nlohmann::json& j, std::size_t& rows, std::size_t& cols) {
  std::vector<float> v;
  rows = cols = 0;
  if (!j.is_array() || j.empty() || !j[0].is_array()) return v;
  rows = j.size();
  cols = j[0].size();
  v.reserve(rows * cols);
  for (const auto& r : j) {
    if (r.size() != cols) return {};
    for (const auto& x : r) v.push_back(x.get<float>());
  }
  return v;
}

/// max |a[i] - b[i]| over the first n elements.
inline double max_abs_diff(const float* a, const float* b, std::size_t n) {
  double m = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = std::fabs(static_cast<double>(a[i]) - static_cast<double>(b[i]));
    if (!(d <= m)) m = std::isnan(d) ? 1e30 : d;
  }
  return m;
}

/// A float buffer aligned to 64 bytes (for workspaces).
struct aligned_buffer {
  std::vector<float> raw;
  float* p = nullptr;
  std::size_t n = 0;
  explicit aligned_buffer(std::size_t count) : raw(count + 16), n(count) {
    p = raw.data();
    while (reinterpret_cast<std::uintptr_t>(p) % 64 != 0) ++p;
  }
};

}  // namespace net_test
