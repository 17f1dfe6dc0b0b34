// SPDX-License-Identifier: MIT
// libFuzzer target: the OpenFace / plain tracker CSV reader (io::parse_tracker_csv).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include <s3gaze/io/tracker_csv.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto r = s3gaze::io::parse_tracker_csv(text, "fuzz.csv");
  if (!r && r.err().message().empty()) std::abort();
  return 0;
}
