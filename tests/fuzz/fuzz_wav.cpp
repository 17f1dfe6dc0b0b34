// SPDX-License-Identifier: MIT
// libFuzzer target: the WAV reader (io::parse_wav), all channel options. Any input must give
// audio with finite samples or an error with a message; never a crash or UB.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <s3gaze/io/wav.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  for (int ch : {-1, 0, 1}) {
    s3gaze::io::wav_options opt;
    opt.channel = ch;
    auto r = s3gaze::io::parse_wav(bytes, "fuzz.wav", opt);
    if (!r) {
      if (r.err().message().empty()) std::abort();
      continue;
    }
    for (float s : r->samples)
      if (!std::isfinite(s)) std::abort();
  }
  return 0;
}
