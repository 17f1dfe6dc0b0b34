// SPDX-License-Identifier: MIT
// libFuzzer target: the scene JSON parser (io::parse_scene). Any input must give either a
// scene or an error with a non-empty message; never a crash, a hang or UB.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <s3gaze/io/scene.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto r = s3gaze::io::parse_scene<>(text, "fuzz.json");
  if (!r && r.err().message().empty()) std::abort();
  return 0;
}
