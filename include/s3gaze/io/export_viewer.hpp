// SPDX-License-Identifier: MIT
// io/export_viewer.hpp: the web viewer page (viewer/: three.js bundled into one HTML file)
// with an animation, and its audio, inside.
//
// The page itself is not part of the library's headers: viewer/build.mjs bundles viewer/src
// into viewer/dist/viewer.html (committed), and a program that writes pages embeds that file
// through its build (the s3gaze tool: cmake/viewer_page.cmake generates s3gaze_viewer_page.hpp
// into the build tree, no node needed). These functions take the page text:
//
//   io::write_viewer_html("out.html", page, &anim);   // page + animation + audio (see below)
//
// With an animation the page opens straight into it (the JSON is embedded in a
// <script type="application/json" id="s3gaze-animation"> element); its file pickers and a
// query string (?anim=URL&audio=URL, over http only: browsers block fetches from file://)
// replace it. Audio named in the animation (animation::audio or agent_track::audio, paths
// relative to the page) is embedded as data: URIs when all of it together is at most
// viewer_options::embed_audio_max_bytes (16 MiB by default: about 8 minutes of 16 kHz 16-bit
// mono); beyond that the page links the files by their relative paths, so keep them beside it.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "animation.hpp"
#include "file.hpp"

namespace s3gaze::io {

struct viewer_options {
  /// Largest total size of the audio files embedded in the page (bytes); larger audio is linked.
  std::size_t embed_audio_max_bytes = std::size_t{16} << 20;
};

/// What write_viewer_html did with the animation's audio.
struct viewer_written {
  std::vector<std::string> embedded;  ///< audio files embedded as data: URIs
  std::vector<std::string> linked;    ///< audio files the page links (relative paths; keep them beside it)
};

namespace detail::viewer {
inline const char* audio_mime(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  if (ext == ".mp3") return "audio/mpeg";
  if (ext == ".flac") return "audio/flac";
  if (ext == ".ogg" || ext == ".oga" || ext == ".opus") return "audio/ogg";
  return "audio/wav";
}
}  // namespace detail::viewer

/// `page` with `animation_json` (an s3gaze animation JSON text) embedded; the page must hold
/// the <!--S3GAZE_ANIMATION--> placeholder (viewer/src/index.html has it), else it is returned as is.
inline std::string viewer_page_with_json(const std::string& page, const std::string& animation_json) {
  // "</" cannot end the script element early: inside JSON strings "<\/" means the same.
  std::string safe;
  safe.reserve(animation_json.size() + 16);
  for (std::size_t i = 0; i < animation_json.size(); ++i) {
    if (animation_json[i] == '<' && i + 1 < animation_json.size() &&
        (animation_json[i + 1] == '/' || animation_json[i + 1] == '!')) {
      safe += "\\u003c";
    } else {
      safe += animation_json[i];
    }
  }
  const std::string marker = "<!--S3GAZE_ANIMATION-->";
  const std::size_t at = page.find(marker);
  if (at == std::string::npos) return page;
  std::string out = page;
  return out.replace(at, marker.size(),
                     "<script type=\"application/json\" id=\"s3gaze-animation\">" + safe + "</script>");
}

/// Writes `page` to `path` atomically, with `embed` and its audio inside when given (see the
/// file comment). Audio paths are resolved against the page's directory; a missing audio file
/// is an error naming it.
inline result<viewer_written> write_viewer_html(const std::string& path, const std::string& page,
                                                const animation* embed = nullptr, const viewer_options& opt = {}) {
  viewer_written info;
  if (!embed) {
    if (auto w = atomic_write_file(path, page); !w) return w.err();
    return info;
  }
  animation a = *embed;
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(path).parent_path();
  std::vector<std::string*> refs;
  if (!a.audio.empty()) refs.push_back(&a.audio);
  for (auto& t : a.agents)
    if (!t.audio.empty()) refs.push_back(&t.audio);
  std::size_t total = 0;
  std::vector<std::string> bytes;
  for (std::string* r : refs) {
    const fs::path p = fs::path(*r).is_absolute() ? fs::path(*r) : dir / *r;
    std::error_code ec;
    const auto size = fs::file_size(p, ec);
    if (ec) return make_error(p.string(), "", "cannot read the audio the animation names: " + ec.message());
    total += static_cast<std::size_t>(size);
  }
  if (total <= opt.embed_audio_max_bytes) {
    for (std::string* r : refs) {
      const fs::path p = fs::path(*r).is_absolute() ? fs::path(*r) : dir / *r;
      auto b = read_file(p.string());
      if (!b) return b.err();
      info.embedded.push_back(*r);
      *r = std::string("data:") + detail::viewer::audio_mime(*r) + ";base64," + detail::exp::base64(*b);
    }
  } else {
    for (std::string* r : refs) info.linked.push_back(*r);
  }
  auto j = encode_json(a);
  if (!j) {
    error e = j.err();
    e.file = path;
    return e;
  }
  if (auto w = atomic_write_file(path, viewer_page_with_json(page, *j)); !w) return w.err();
  return info;
}

}  // namespace s3gaze::io
