// SPDX-License-Identifier: MIT
// libFuzzer target: the tagged-script parser and the aligner. The input is the script text;
// it is parsed against a fixed two-agent scene with a hotspot, then aligned both to a fixed
// timed transcript and (no transcript) to voice-activity segments.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <s3gaze/io/scene.hpp>
#include <s3gaze/io/script.hpp>

namespace {
const char* k_scene = R"({"agents": [
  {"name": "alice", "position": [-0.6, 1.6, 0], "facing": [1, 0, 0]},
  {"name": "bob", "position": [0.6, 1.7, 0], "facing": [-1, 0, 0]}],
 "hotspots": [{"name": "poster", "keys": [{"t": 0, "position": [0, 2, 1], "salience": 0.3}]}]})";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static auto scene = s3gaze::io::parse_scene<>(k_scene, "scene.json");
  if (!scene) std::abort();  // the fixed scene must parse: the target is broken otherwise
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto ps = s3gaze::io::parse_script(text, scene->scene, "fuzz.txt");
  if (!ps) {
    if (ps.err().message().empty()) std::abort();
    return 0;
  }
  std::vector<s3gaze::io::agent_speech> timed(2), vad(2);
  const char* words[] = {"hello", "there", "how", "are", "you", "today", "fine", "thanks"};
  double t = 0.2;
  for (int i = 0; i < 8; ++i, t += 0.4) {
    timed[static_cast<std::size_t>(i % 2)].words.push_back({words[i], t, t + 0.3, true});
  }
  vad[0].vad.push_back({0.2, 1.5});
  vad[1].vad.push_back({1.8, 3.0});
  for (auto* sp : {&timed, &vad}) {
    auto tags = s3gaze::io::align_script(*ps, *sp);
    if (!tags && tags.err().message().empty()) std::abort();
  }
  return 0;
}
