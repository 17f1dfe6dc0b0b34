// SPDX-License-Identifier: MIT
// Inputs found by the libFuzzer targets (tests/fuzz/) that once misbehaved. Each stays here
// as a regression test.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include <s3gaze/io/file.hpp>
#include <s3gaze/io/rttm.hpp>
#include <s3gaze/io/wav.hpp>

namespace {
std::string data_path(const char* name) { return std::string(S3GAZE_TEST_DATA_DIR) + "/robustness/" + name; }
}  // namespace

// fuzz_wav: a float64 WAV whose samples are finite doubles far beyond float range (1e246)
// used to load "successfully" with infinite float samples that then poisoned the features.
TEST_CASE("float WAV with out-of-range samples is rejected or sanitised", "[robustness][wav][fuzz]") {
  const std::string path = data_path("fuzz_wav_float64_out_of_range.wav");
  auto bytes = s3gaze::io::read_file(path);
  REQUIRE(bytes);
  REQUIRE(bytes->size() > 44);
  auto r = s3gaze::io::read_wav(path);
  REQUIRE_FALSE(r);
  CHECK_THAT(r.err().message(), Catch::Contains("out of range") || Catch::Contains("NaN") || Catch::Contains("infinite"));
  CHECK_THAT(r.err().message(), Catch::Contains("fuzz_wav_float64_out_of_range.wav"));
  s3gaze::io::wav_options opt;
  opt.allow_non_finite = true;
  auto s = s3gaze::io::read_wav(path, opt);
  REQUIRE(s);
  REQUIRE_FALSE(s->samples.empty());
  for (float x : s->samples) {
    REQUIRE(std::isfinite(x));
    REQUIRE(std::fabs(x) <= 65536.0f);
  }
}

// fuzz_rttm: a 95-digit channel number overflowed the int conversion (UB).
TEST_CASE("RTTM with an absurd channel number is a clear error", "[robustness][rttm][fuzz]") {
  const std::string path = data_path("fuzz_rttm_huge_channel.rttm");
  auto bytes = s3gaze::io::read_file(path);
  REQUIRE(bytes);
  REQUIRE_FALSE(bytes->empty());
  auto r = s3gaze::io::read_rttm(path);
  REQUIRE_FALSE(r);
  CHECK_THAT(r.err().message(), Catch::Contains("fuzz_rttm_huge_channel.rttm"));
  CHECK_THAT(r.err().message(), Catch::Contains("line 3, field 3 (chnl)"));
  CHECK_THAT(r.err().message(), Catch::Contains("channel must be an integer"));
}
