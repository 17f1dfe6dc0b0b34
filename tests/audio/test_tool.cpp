// SPDX-License-Identifier: MIT
// `s3gaze features` on good and bad WAV files (runs the built tool, S3GAZE_TOOL_PATH).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

#include "audio_test_util.hpp"

using namespace s3gaze;
namespace fs = std::filesystem;

namespace {

void put16(std::string& s, unsigned v) {
  s.push_back(char(v & 0xff));
  s.push_back(char((v >> 8) & 0xff));
}
void put32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(char((v >> (8 * i)) & 0xff));
}
std::string make_wav(unsigned tag, unsigned channels, unsigned rate, unsigned bits, const std::string& payload,
                     std::int64_t data_len_override = -1) {
  std::string w = "RIFF";
  put32(w, static_cast<std::uint32_t>(36 + payload.size()));
  w += "WAVEfmt ";
  put32(w, 16);
  put16(w, tag);
  put16(w, channels);
  put32(w, rate);
  put32(w, rate * channels * bits / 8);
  put16(w, channels * bits / 8);
  put16(w, bits);
  w += "data";
  put32(w, static_cast<std::uint32_t>(data_len_override >= 0 ? std::uint64_t(data_len_override) : payload.size()));
  w += payload;
  return w;
}
std::string tmp_dir() {
  const fs::path p = fs::temp_directory_path() / ("s3gaze_audio_tool_test_" + std::to_string(::getpid()));
  fs::create_directories(p);
  return p.string();
}
void write_bytes(const std::string& path, const std::string& b) {
  std::ofstream f(path, std::ios::binary);
  f << b;
}
std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
int run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  if (rc == -1) return -1;
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

#ifdef S3GAZE_TOOL_PATH
TEST_CASE("s3gaze features writes the documented JSON", "[audio][tool]") {
  const std::string dir = tmp_dir();
  const std::string out = dir + "/f.json";
  const std::string cmd = std::string("'") + S3GAZE_TOOL_PATH + "' features '" + audio_test::data("utt_hello_enus.wav") + "' -o '" + out + "'";
  REQUIRE(run(cmd) == 0);
  const auto j = nlohmann::json::parse(read_text(out), nullptr, false);
  REQUIRE(j.is_object());
  const auto x = audio_test::load_wav("utt_hello_enus.wav");
  const std::size_t nf = audio::feature_extractor<>::frame_count(x.size());
  CHECK(j["frame_rate"] == 100);
  for (const char* k : {"mfcc", "logfbank", "ssc", "mel", "energy_db", "f0_hz", "voiced", "speech"}) {
    INFO(k);
    REQUIRE(j.contains(k));
    CHECK(j[k].size() == nf);
  }
  CHECK(j["mfcc"][0].size() == 13);
  CHECK(j["logfbank"][0].size() == 26);
  CHECK(j["ssc"][0].size() == 26);
  CHECK(j["mel"][0].size() == 64);
  // Same numbers as the library (float -> JSON -> double round trip is exact).
  const auto fr = audio_test::extract<>(x);
  for (std::size_t k = 0; k < nf; k += 17) {
    CHECK(j["mfcc"][k][3].get<float>() == fr[k].mfcc[3]);
    CHECK(j["speech"][k].get<bool>() == fr[k].speech);
  }
  fs::remove_all(dir);
}

TEST_CASE("s3gaze features rejects bad WAV files with exit code 2", "[audio][tool]") {
  const std::string dir = tmp_dir();
  std::string pcm(64, '\0');
  std::string nan_pay;
  const float vals[2] = {0.1f, std::nanf("")};
  nan_pay.append(reinterpret_cast<const char*>(vals), 8);
  const std::string good = make_wav(1, 1, 16000, 16, pcm);
  struct bad {
    const char* name;
    std::string bytes;
    const char* expect;
  };
  const bad cases[] = {
      {"trunc_header.wav", good.substr(0, 20), "truncated header"},
      {"long_data.wav", make_wav(1, 1, 16000, 16, pcm, 100000), "data chunk longer than the file"},
      {"zero_channels.wav", make_wav(1, 0, 16000, 16, pcm), "zero channels"},
      {"mp3.wav", make_wav(0x55, 1, 16000, 16, pcm), "unsupported codec"},
      {"nan.wav", make_wav(3, 1, 16000, 32, nan_pay), "NaN sample"},
  };
  for (const auto& c : cases) {
    const std::string in = dir + "/" + c.name, out = dir + "/out.json", err = dir + "/err.txt";
    write_bytes(in, c.bytes);
    const int rc = run(std::string("'") + S3GAZE_TOOL_PATH + "' features '" + in + "' -o '" + out + "' 2> '" + err + "'");
    const std::string msg = read_text(err);
    INFO(c.name << ": " << msg);
    CHECK(rc == 2);
    CHECK(msg.find(in) != std::string::npos);
    CHECK(msg.find(c.expect) != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
  // Missing file and missing -o are bad input too.
  CHECK(run(std::string("'") + S3GAZE_TOOL_PATH + "' features '" + dir + "/none.wav' -o '" + dir + "/o.json' 2>/dev/null") == 2);
  CHECK(run(std::string("'") + S3GAZE_TOOL_PATH + "' features '" + audio_test::data("utt_hello_enus.wav") + "' 2>/dev/null") == 2);
  fs::remove_all(dir);
}
#else
TEST_CASE("s3gaze features tool tests", "[audio][tool]") {
  FAIL("S3GAZE_TOOL_PATH is not defined: configure with S3GAZE_BUILD_EXAMPLES=ON to test `s3gaze features`");
}
#endif
