// SPDX-License-Identifier: MIT
// libFuzzer target: the Whisper transcript JSON parser (io::parse_whisper) and word spreading.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <s3gaze/io/whisper.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto r = s3gaze::io::parse_whisper(text, "fuzz.json");
  if (!r) {
    if (r.err().message().empty()) std::abort();
    return 0;
  }
  auto words = r->words();
  for (auto& w : words) (void)w;
  return 0;
}
