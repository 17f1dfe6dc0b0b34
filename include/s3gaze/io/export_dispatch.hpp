// SPDX-License-Identifier: MIT
// io/export_dispatch.hpp: write_animation / write_animation_files (declared in io/animation.hpp).
#pragma once

#include <string>
#include <vector>

#include "animation.hpp"
#include "file.hpp"

namespace s3gaze::io {
namespace detail::exp {

/// Splits "dir/out.livelink.csv" into {"dir/out", ".livelink.csv"}; "dir/x.bvh" -> {"dir/x", ".bvh"}.
inline std::pair<std::string, std::string> split_ext(const std::string& path) {
  const std::size_t slash = path.find_last_of("/\\");
  const std::size_t base = slash == std::string::npos ? 0 : slash + 1;
  for (const char* dbl : {".livelink.csv", ".arkit.csv"}) {
    const std::string d(dbl);
    if (path.size() >= base + d.size()) {
      std::string tail = path.substr(path.size() - d.size());
      for (char& c : tail)
        if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
      if (tail == d) return {path.substr(0, path.size() - d.size()), path.substr(path.size() - d.size())};
    }
  }
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || dot < base) return {path, ""};
  return {path.substr(0, dot), path.substr(dot)};
}

}  // namespace detail::exp

inline result<std::vector<std::string>> write_animation_files(const animation& a, const std::string& path,
                                                              format f, const export_options& opt) {
  using namespace detail::exp;
  if (f == format::automatic) {
    auto ff = format_from_path(path);
    if (!ff) return ff.err();
    f = *ff;
  }
  if (auto v = validate(a, path); !v) return v.err();
  std::vector<std::string> written;
  auto put = [&](const std::string& p, const result<std::string>& data) -> result<void> {
    if (!data) {
      error e = data.err();
      e.file = p;
      return e;
    }
    if (auto w = atomic_write_file(p, *data); !w) return w.err();
    written.push_back(p);
    return {};
  };
  // JSON, CSV and BVH go to the file in pieces of about k_flush_bytes (the same bytes as
  // encode_json/csv/bvh, without the whole text in memory).
  auto put_streamed = [&](const std::string& p, auto&& emit) -> result<void> {
    atomic_file_writer w;
    if (auto o = w.open(p); !o) return o;
    std::string buf;
    auto flush = [&](std::string& o) {
      const bool ok = w.write(o);
      o.clear();
      return ok;
    };
    emit(buf, flush);
    if (auto c = w.commit(); !c) return c;
    written.push_back(p);
    return {};
  };
  result<void> r;
  switch (f) {
    case format::json:
      r = put_streamed(path, [&](std::string& o, auto& fl) { emit_json(a, o, fl); });
      break;
    case format::csv:
      r = put_streamed(path, [&](std::string& o, auto& fl) { emit_csv(a, o, fl); });
      break;
    case format::bvh:
      r = put_streamed(path, [&](std::string& o, auto& fl) { emit_bvh(a, o, fl, false); });
      break;
    case format::glb: r = put(path, encode_glb(a, opt)); break;
    case format::arkit: r = put(path, encode_arkit(a, opt)); break;
    case format::anim: r = put(path, encode_anim(a, opt)); break;
    case format::svg: r = put(path, encode_svg(a, opt)); break;
    case format::gltf: {
      const auto se = split_ext(path);
      const std::string bin_path = se.first + ".bin";
      const std::size_t slash = bin_path.find_last_of("/\\");
      const std::string bin_uri = slash == std::string::npos ? bin_path : bin_path.substr(slash + 1);
      auto g = encode_gltf(a, bin_uri, opt);
      if (!g) {
        error e = g.err();
        e.file = path;
        return e;
      }
      if (!opt.gltf_embed_buffer) {
        r = put(bin_path, std::move(g->bin));
        if (!r) break;
      }
      r = put(path, std::move(g->json));
      break;
    }
    case format::livelink: {
      if (a.agents.size() == 1) {
        r = put(path, encode_livelink(a, 0, opt));
        break;
      }
      const auto se = split_ext(path);
      for (std::size_t i = 0; i < a.agents.size() && r; ++i)
        r = put(se.first + "_" + sanitize(a.agents[i].name) + se.second, encode_livelink(a, i, opt));
      break;
    }
    case format::automatic: return make_error(path, "", "no output format");
  }
  if (!r) return r.err();
  return written;
}

inline result<void> write_animation(const animation& a, const std::string& path, format f,
                                    const export_options& opt) {
  auto r = write_animation_files(a, path, f, opt);
  if (!r) return r.err();
  return {};
}

}  // namespace s3gaze::io
