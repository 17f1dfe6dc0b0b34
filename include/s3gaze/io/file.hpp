// SPDX-License-Identifier: MIT
// io/file.hpp: reading whole files and writing them atomically.
//
// atomic_write_file writes to "<path>.tmp.<pid>.<n>" in the same directory, flushes and
// closes it, then renames it over <path>. A crash or a failed write never leaves a
// half-written output: either the old file (or none) or the complete new one is there.
// atomic_file_writer does the same for a file written in pieces.
#pragma once

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>

#include <unistd.h>

#include "error.hpp"

namespace s3gaze::io {

/// Reads a whole file as bytes.
inline result<std::string> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    return make_error(path, "", std::string("cannot open file: ") + std::strerror(errno));
  }
  std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) return make_error(path, "", "read error");
  return data;
}

/// Writes a file atomically in pieces: open() creates "<path>.tmp.<pid>.<n>" beside `path`,
/// write() appends (buffered), commit() flushes, syncs, closes and renames it over `path`.
/// Destroyed or abort()ed before commit(), it removes the temporary file: `path` is never
/// half-written. Lets a writer stream a large output without holding it in memory.
class atomic_file_writer {
 public:
  atomic_file_writer() = default;
  atomic_file_writer(const atomic_file_writer&) = delete;
  atomic_file_writer& operator=(const atomic_file_writer&) = delete;
  ~atomic_file_writer() { abort(); }

  result<void> open(const std::string& path) {
    static std::atomic<unsigned> counter{0};
    abort();
    m_path = path;
    m_tmp = path + ".tmp." + std::to_string(static_cast<long>(::getpid())) + "." +
            std::to_string(counter.fetch_add(1));
    m_f = std::fopen(m_tmp.c_str(), "wb");
    if (!m_f) return make_error(path, "", std::string("cannot create file: ") + std::strerror(errno));
    m_ok = true;
    return {};
  }
  /// Appends bytes; false once a write has failed (commit() then reports it).
  bool write(std::string_view data) {
    if (!m_f || !m_ok) return false;
    if (!data.empty() && std::fwrite(data.data(), 1, data.size(), m_f) != data.size()) m_ok = false;
    return m_ok;
  }
  /// Finishes the file and renames it into place.
  result<void> commit() {
    namespace fs = std::filesystem;
    if (!m_f) return make_error(m_path, "", "write failed (file not open)");
    const bool flushed = std::fflush(m_f) == 0;
    const bool synced = ::fsync(::fileno(m_f)) == 0 || errno == EINVAL;
    const bool closed = std::fclose(m_f) == 0;
    m_f = nullptr;
    std::error_code ec;
    if (!(m_ok && flushed && synced && closed)) {
      fs::remove(m_tmp, ec);
      m_tmp.clear();
      return make_error(m_path, "", "write failed (disk full?)");
    }
    fs::rename(m_tmp, m_path, ec);
    if (ec) {
      std::error_code ec2;
      fs::remove(m_tmp, ec2);
      m_tmp.clear();
      return make_error(m_path, "", "cannot rename temporary file into place: " + ec.message());
    }
    m_tmp.clear();
    return {};
  }
  /// Drops the temporary file (no-op after commit()).
  void abort() noexcept {
    if (m_f) std::fclose(m_f);
    m_f = nullptr;
    if (!m_tmp.empty()) {
      std::error_code ec;
      std::filesystem::remove(m_tmp, ec);
      m_tmp.clear();
    }
  }
  const std::string& path() const noexcept { return m_path; }

 private:
  std::string m_path, m_tmp;
  std::FILE* m_f = nullptr;
  bool m_ok = false;
};

/// Writes `data` to `path` atomically (temporary file in the same directory, then rename).
inline result<void> atomic_write_file(const std::string& path, std::string_view data) {
  atomic_file_writer w;
  if (auto o = w.open(path); !o) return o;
  w.write(data);
  return w.commit();
}

/// Resolves `p` relative to the directory of `base_file` unless it is absolute.
inline std::string resolve_relative(const std::string& base_file, const std::string& p) {
  namespace fs = std::filesystem;
  fs::path pp(p);
  if (pp.is_absolute()) return p;
  return (fs::path(base_file).parent_path() / pp).lexically_normal().string();
}

}  // namespace s3gaze::io
