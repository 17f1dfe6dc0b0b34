// SPDX-License-Identifier: MIT
// io/error.hpp: how the I/O layer reports bad input.
//
// Every reader returns io::result<T>: either a value or an io::error naming the file, the
// place in it (line:column, a JSON pointer, a byte offset, a chunk name) and the problem.
// The I/O layer may use exceptions internally (nlohmann::json does) but never lets one
// escape a public function: callers test the result. error::message() is what the tool
// prints: "FILE:PLACE: PROBLEM".
#pragma once

#include <optional>
#include <string>
#include <utility>

namespace s3gaze::io {

struct error {
  std::string file;     ///< path as given by the user (may be empty for in-memory input)
  std::string where;    ///< place inside the file: "line 3, column 7", "/agents/0/position", "byte 44"
  std::string problem;  ///< what is wrong, in words

  std::string message() const {
    std::string m = file.empty() ? std::string("<input>") : file;
    if (!where.empty()) m += ": " + where;
    m += ": " + problem;
    return m;
  }
};

/// A value or an error. `if (!r) print(r.err().message());`
template <class T>
class result {
 public:
  result(T v) : m_value(std::move(v)) {}                      // NOLINT(implicit)
  result(error e) : m_error(std::move(e)) {}                  // NOLINT(implicit)
  explicit operator bool() const noexcept { return m_value.has_value(); }
  bool ok() const noexcept { return m_value.has_value(); }
  T& value() & { return *m_value; }
  const T& value() const& { return *m_value; }
  T&& value() && { return std::move(*m_value); }
  T* operator->() { return &*m_value; }
  const T* operator->() const { return &*m_value; }
  T& operator*() & { return *m_value; }
  const T& operator*() const& { return *m_value; }
  const error& err() const noexcept { return m_error; }

 private:
  std::optional<T> m_value;
  error m_error;
};

/// result<void>
template <>
class result<void> {
 public:
  result() = default;
  result(error e) : m_failed(true), m_error(std::move(e)) {}  // NOLINT(implicit)
  explicit operator bool() const noexcept { return !m_failed; }
  bool ok() const noexcept { return !m_failed; }
  const error& err() const noexcept { return m_error; }

 private:
  bool m_failed = false;
  error m_error;
};

inline error make_error(std::string file, std::string where, std::string problem) {
  return error{std::move(file), std::move(where), std::move(problem)};
}

/// "line L, column C" for a byte offset into text (1-based line and column).
inline std::string line_column(const std::string& text, std::size_t offset) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

}  // namespace s3gaze::io
