# SPDX-License-Identifier: MIT
# cmake -DIN=viewer/dist/viewer.html -DOUT=.../s3gaze_viewer_page.hpp -P embed_viewer_page.cmake
# Turns the bundled viewer page into a C++ header of raw-string chunks (12000 characters
# each, under every compiler's string-literal limit) for programs that write viewer pages.
file(READ "${IN}" page)
string(LENGTH "${page}" n)
if(n EQUAL 0)
  message(FATAL_ERROR "${IN} is empty: run scripts/deps.sh (npm ci) and node viewer/build.mjs")
endif()
string(FIND "${page}" ")s3v\"" bad)
if(NOT bad EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw-string delimiter )s3v\"")
endif()
file(SHA256 "${IN}" sha)
set(body "")
set(count 0)
set(pos 0)
while(pos LESS n)
  string(SUBSTRING "${page}" ${pos} 12000 chunk)
  if(count GREATER 0)
    string(APPEND body ",\n")
  endif()
  string(APPEND body "R\"s3v(${chunk})s3v\"")
  math(EXPR pos "${pos} + 12000")
  math(EXPR count "${count} + 1")
endwhile()
file(WRITE "${OUT}.tmp" "// GENERATED at build time by cmake/embed_viewer_page.cmake from viewer/dist/viewer.html
// (${n} bytes, sha256 ${sha}) - do not edit. The s3gaze web viewer page: three.js is MIT
// licensed, its notice is at the end of the page's script.
#pragma once

#include <cstddef>
#include <string>

namespace s3gaze_viewer_page {

inline constexpr std::size_t k_size = ${n};
inline constexpr const char* k_chunks[] = {
${body}};
inline constexpr std::size_t k_chunk_count = ${count};

/// The page (with its <!--S3GAZE_ANIMATION--> placeholder), for io::write_viewer_html.
inline std::string page() {
  std::string s;
  s.reserve(k_size);
  for (std::size_t i = 0; i < k_chunk_count; ++i) s += k_chunks[i];
  return s;
}

}  // namespace s3gaze_viewer_page
")
file(RENAME "${OUT}.tmp" "${OUT}")
