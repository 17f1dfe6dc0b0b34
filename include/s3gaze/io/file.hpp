// io/file.hpp: reading whole files and writing them atomically.
//
// atomic_write_file writes to "<path>.tmp.<pid>.<n>" in the same directory, flushes and
// closes it, then renames it over <path>. A crash or a failed write never leaves a
// half-written output: either the old file (or none) or the complete new one is there.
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

/// Writes `data` to `path` atomically (temporary file in the same directory, then rename).
inline result<void> atomic_write_file(const std::string& path, std::string_view data) {
  static std::atomic<unsigned> counter{0};
  namespace fs = std::filesystem;
  const std::string tmp = path + ".tmp." + std::to_string(static_cast<long>(::getpid())) + "." +
                          std::to_string(counter.fetch_add(1));
  {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) return make_error(path, "", std::string("cannot create file: ") + std::strerror(errno));
    const bool wrote = data.empty() || std::fwrite(data.data(), 1, data.size(), f) == data.size();
    const bool flushed = std::fflush(f) == 0;
    const bool synced = ::fsync(::fileno(f)) == 0 || errno == EINVAL;
    const bool closed = std::fclose(f) == 0;
    if (!(wrote && flushed && synced && closed)) {
      std::error_code ec;
      fs::remove(tmp, ec);
      return make_error(path, "", "write failed (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return make_error(path, "", "cannot rename temporary file into place: " + ec.message());
  }
  return {};
}

/// Resolves `p` relative to the directory of `base_file` unless it is absolute.
inline std::string resolve_relative(const std::string& base_file, const std::string& p) {
  namespace fs = std::filesystem;
  fs::path pp(p);
  if (pp.is_absolute()) return p;
  return (fs::path(base_file).parent_path() / pp).lexically_normal().string();
}

}  // namespace s3gaze::io
