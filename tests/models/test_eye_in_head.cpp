// SPDX-License-Identifier: MIT
// Where the eyes rest in the head and how fast they move (issue 27): the full default pipeline
// at 100 frames per second over the demo (examples/data/demo/scene.json) and over the demo's
// voices with a hotspot circling agent "alice" (low and high, in front and behind; written by
// the test), for three seeds each. Per eye (tests/support/eye_checks.hpp has the definitions):
// eye-in-head eccentricity above 30° in at most 1 % of frames and above 25° in at most 3 %;
// never at the motor limit for more than 0.2 s at a time; no eye-in-head saccade above 40°;
// peak eye-in-head speed at most 700°/s. The unseen realism dialogue has the same checks
// (tests/models/test_realism.cpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <s3gaze/io/pipeline_inputs.hpp>
#include <s3gaze/pipeline/pipeline.hpp>

#include "support/eye_checks.hpp"

using namespace s3gaze;

namespace {

std::vector<pipeline::agent_frame> run_scene(const std::string& scene_path, std::uint64_t seed, std::size_t& agents) {
  using pipe_t = pipeline::pipeline<>;
  auto job = io::load_pipeline_job<pipe_t>(scene_path);
  REQUIRE(job);
  pipeline::run_inputs in;
  in.fps = 100.0;
  in.seed = seed;
  in.mode = job->mode;
  in.speech = job->speech;
  in.tags = job->tags;  // the demo script's tags
  for (std::size_t a = 0; a < job->words.size() && a < 2; ++a) in.words[a] = job->words[a];
  auto p = std::make_unique<pipe_t>();
  REQUIRE(p->init(job->scene.scene, in) == status::ok);
  std::vector<span<const float>> tracks;
  for (const auto& t : job->tracks) tracks.emplace_back(t.data(), t.size());
  agents = job->tracks.size();
  std::vector<pipeline::agent_frame> frames(p->frame_count(job->samples) * agents);
  const auto r = p->run(span<const span<const float>>(tracks.data(), tracks.size()), frames);
  REQUIRE(r.st == status::ok);
  frames.resize(r.frames * agents);
  return frames;
}

void check_eyes(const std::string& scene_path, const std::string& label) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    std::size_t agents = 0;
    const auto frames = run_scene(scene_path, seed, agents);
    REQUIRE(agents >= 1);
    REQUIRE(frames.size() >= agents * 2000);
    s3gaze_test::check_eye_targets(frames, agents, label + ", seed " + std::to_string(seed), 10);
  }
}

}  // namespace

TEST_CASE("the demo at 100 fps: eyes rest near the head's direction, no impossible eye movements", "[models][eyes]") {
  check_eyes(std::string(S3GAZE_SOURCE_DIR) + "/examples/data/demo/scene.json", "demo");
}

TEST_CASE("a hotspot circling an agent at 100 fps: the head takes over, the eyes stay in range", "[models][eyes]") {
  const std::string demo = std::string(S3GAZE_SOURCE_DIR) + "/examples/data/demo/";
  std::ifstream f(demo + "scene.json");
  REQUIRE(f.good());
  nlohmann::json scene = nlohmann::json::parse(f);
  scene.erase("script");
  for (auto& ag : scene.at("agents")) {
    ag["audio"] = demo + ag.at("audio").get<std::string>();
    ag["transcript"] = demo + ag.at("transcript").get<std::string>();
  }
  // Two full turns round alice (at (-0.6, 1.6, 0), facing +x) at 1.5 m in 30 s (24°/s, a
  // pursuit speed), bobbing between 0.9 m and 2.3 m high; salient enough to be looked at.
  nlohmann::json keys = nlohmann::json::array();
  const double pi = 3.14159265358979323846;
  for (int k = 0; k <= 60; ++k) {
    const double t = 0.5 * k, ang = 2.0 * pi * t / 15.0;
    const double y = 1.6 + 0.7 * std::sin(2.0 * pi * t / 7.0);
    keys.push_back({{"t", t}, {"position", {-0.6 + 1.5 * std::cos(ang), y, 1.5 * std::sin(ang)}}, {"salience", 0.9}});
  }
  scene["hotspots"] = nlohmann::json::array({{{"name", "drone"}, {"keys", keys}}});
  const std::string path = "eye_in_head_orbit_scene.json";
  std::ofstream(path) << scene.dump(1);
  check_eyes(path, "hotspot circling alice");
}
