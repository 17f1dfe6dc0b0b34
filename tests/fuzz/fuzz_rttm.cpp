// SPDX-License-Identifier: MIT
// libFuzzer target: the RTTM diarization reader (io::parse_rttm) and per-speaker activity.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <s3gaze/io/rttm.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto r = s3gaze::io::parse_rttm(text, "fuzz.rttm");
  if (!r) {
    if (r.err().message().empty()) std::abort();
    return 0;
  }
  for (const auto& spk : r->speakers) {
    auto act = s3gaze::io::speaker_activity(*r, spk, 2000);
    if (act.size() != 2000) std::abort();
  }
  return 0;
}
