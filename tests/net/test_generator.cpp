// SPDX-License-Identifier: MIT
// The generated test headers are reproducible: re-running models/tools/export_weights.py (through
// models/reference/regen_headers.sh) on the committed sources gives byte-identical headers.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <s3gaze/io/file.hpp>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {
bool have_python() { return ::access("/usr/bin/python3", X_OK) == 0; }
int run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return rc == -1 ? -1 : WEXITSTATUS(rc);
}
}  // namespace

TEST_CASE("re-running the weight generator reproduces the committed headers", "[net][generator]") {
  INFO("needs Debian's /usr/bin/python3 with numpy (the generator is run from the test)");
  REQUIRE(have_python());
  const std::string src = S3GAZE_SOURCE_DIR;
  const fs::path tmp = fs::temp_directory_path() / ("s3gaze_net_gen_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const std::string cmd = "cd '" + src + "' && sh models/reference/regen_headers.sh '" + tmp.string() + "'";
  REQUIRE(run(cmd) == 0);
  std::size_t compared = 0;
  for (const auto& e : fs::directory_iterator(tmp)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() != ".hpp") continue;
    auto fresh = s3gaze::io::read_file(e.path().string());
    auto committed = s3gaze::io::read_file(src + "/tests/support/weights/s3gaze/models/" + name);
    INFO(name);
    REQUIRE(fresh);
    REQUIRE(committed);
    REQUIRE(fresh->size() > 1000);
    CHECK(*fresh == *committed);
    ++compared;
  }
  fs::remove_all(tmp);
  CHECK(compared == 13);
}

TEST_CASE("the generator rejects a bad architecture or a missing key", "[net][generator]") {
  REQUIRE(have_python());
  const std::string src = S3GAZE_SOURCE_DIR;
  const std::string out = (fs::temp_directory_path() / ("s3gaze_net_bad_" + std::to_string(::getpid()) + ".hpp")).string();
  const std::string g = "cd '" + src + "' && /usr/bin/python3 models/tools/export_weights.py --state-dict tests/data/net/gru.json --name x --out '" + out + "' ";
  CHECK(run(g + "--arch 'gru:gru(16,24)' 2>/dev/null") == 0);
  CHECK(run(g + "--arch 'gru:gru(16,25)' 2>/dev/null") != 0);            // shape mismatch
  CHECK(run(g + "--arch 'rnn:gru(16,24)' 2>/dev/null") != 0);            // missing key
  CHECK(run(g + "--arch 'gru:gru(16,24) | d:dense(23,1)' 2>/dev/null") != 0);  // widths
  CHECK(run(g + "--arch 'gru:blah(16,24)' 2>/dev/null") != 0);           // unknown type
  CHECK(run(g + "--arch 'gru:gru(16,24)' --input-mean 1,2 --input-std 1,2 2>/dev/null") != 0);  // norm size
  std::remove(out.c_str());
}
