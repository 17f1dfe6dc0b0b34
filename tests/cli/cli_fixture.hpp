// SPDX-License-Identifier: MIT
// Helpers shared by the tests of the s3gaze tool (tests/cli/): a scratch directory with a
// small two-agent scene, WAV writing, file reading and the tool runner.
#pragma once

#include "support/run_tool.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace s3gaze_cli_test {

namespace fs = std::filesystem;


using run_result = s3gaze_test::tool_result;
inline s3gaze_test::tool_result run(const std::string& args) { return s3gaze_test::run_tool(args); }

inline std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

inline void write_text(const fs::path& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary);
  f << s;
}

// 16 kHz mono 16-bit PCM: a 180 Hz tone with a syllable envelope in [on_s, off_s).
inline void write_wav(const fs::path& p, double seconds, double on_s, double off_s) {
  const std::uint32_t n = static_cast<std::uint32_t>(seconds * 16000);
  std::string d;
  auto u32 = [&](std::uint32_t v) { for (int i = 0; i < 4; ++i) d.push_back(static_cast<char>((v >> (8 * i)) & 255)); };
  auto u16 = [&](std::uint16_t v) { d.push_back(static_cast<char>(v & 255)); d.push_back(static_cast<char>(v >> 8)); };
  d += "RIFF";
  u32(36 + 2 * n);
  d += "WAVEfmt ";
  u32(16);
  u16(1);
  u16(1);
  u32(16000);
  u32(32000);
  u16(2);
  u16(16);
  d += "data";
  u32(2 * n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const double t = i / 16000.0;
    const double env = (t >= on_s && t < off_s) ? 0.5 + 0.5 * std::sin(2 * 3.14159265 * 4 * t) : 0.0;
    u16(static_cast<std::uint16_t>(static_cast<std::int16_t>(6000 * env * std::sin(2 * 3.14159265 * 180 * t))));
  }
  write_text(p, d);
}

// A scratch directory with a small two-agent scene (3 s) and its media.
struct fixture {
  fs::path dir;
  fixture() {
    dir = fs::temp_directory_path() / ("s3gaze_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter()++));
    fs::remove_all(dir);
    fs::create_directories(dir);
    write_wav(dir / "a.wav", 3.0, 0.2, 1.4);
    write_wav(dir / "b.wav", 3.0, 1.7, 2.8);
    write_text(dir / "a.json", R"({"segments":[{"start":0.2,"end":1.4,"text":" Hello there my friend.","words":[
      {"word":" Hello","start":0.2,"end":0.5},{"word":" there","start":0.55,"end":0.8},
      {"word":" my","start":0.85,"end":1.0},{"word":" friend.","start":1.05,"end":1.4}]}]})");
    write_text(dir / "script.txt", "a: Hello <avert-up>there my</avert-up> friend.\n");
    write_text(dir / "scene.json", scene_text());
  }
  ~fixture() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  static int& counter() {
    static int c = 0;
    return c;
  }
  static std::string scene_text(const std::string& extra_agent_a = "", const std::string& top = "") {
    return R"({ "fps": 30, "script": "script.txt", )" + top + R"(
  "agents": [
    { "name": "a", "position": [-0.6, 1.6, 0.0], "facing": [1, 0, 0], "audio": "a.wav", "transcript": "a.json")" +
           extra_agent_a + R"( },
    { "name": "b", "position": [0.6, 1.6, 0.0], "facing": [-1, 0, 0], "audio": "b.wav" }
  ],
  "hotspots": [ { "name": "lamp", "position": [0.0, 2.2, 1.5], "salience": 0.4 } ]
})";
  }
  std::string p(const std::string& name) const { return "'" + (dir / name).string() + "'"; }
};

inline bool contains(const std::string& s, const std::string& sub) { return s.find(sub) != std::string::npos; }

inline std::string demo_dir() { return std::string(S3GAZE_SOURCE_DIR) + "/examples/data/demo"; }

}  // namespace s3gaze_cli_test
