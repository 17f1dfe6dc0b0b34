// libFuzzer target: the labels / focus-interval CSV reader of `s3gaze evaluate`.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include <s3gaze/io/labels_csv.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto r = s3gaze::io::parse_labels_or_intervals_csv(text, "fuzz.csv");
  if (!r && r.err().message().empty()) std::abort();
  return 0;
}
