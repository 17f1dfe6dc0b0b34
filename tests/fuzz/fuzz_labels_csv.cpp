// SPDX-License-Identifier: MIT
// libFuzzer target: the labels / focus-interval CSV reader (io::parse_labels_or_intervals_csv)
// and the label writer round trip.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include <s3gaze/io/labels_csv.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto r = s3gaze::io::parse_labels_or_intervals_csv(text, "fuzz.csv");
  if (!r) {
    if (r.err().message().empty()) std::abort();
    return 0;
  }
  if (r->is_intervals) {
    for (std::size_t i = 1; i < r->intervals.size(); ++i)
      if (r->intervals[i].start_s < r->intervals[i - 1].start_s) std::abort();  // sorted
    return 0;
  }
  // What we read, we can write and read back identically (states; times to 1 us).
  const std::string out = s3gaze::io::format_labels_csv(r->labels, {"fuzz"});
  auto back = s3gaze::io::parse_labels_or_intervals_csv(out, "back.csv");
  if (!back) {
    // times closer than the writer's 1 us resolution may collide: that is the only allowed failure
    if (back.err().problem.find("time must increase") == std::string::npos) std::abort();
    return 0;
  }
  if (back->labels.state != r->labels.state) std::abort();
  return 0;
}
