// SPDX-License-Identifier: MIT
// Tests of the s3gaze tool's animate / batch / demo commands: the contract (formats, options,
// help), streaming == offline byte for byte, and bad input (exit code 2, file + place +
// problem), run as a user would: the binary at S3GAZE_TOOL_PATH in a scratch directory.
#include <catch2/catch.hpp>

#include "support/run_tool.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "s3gaze/core/math.hpp"
#include "s3gaze/io/animation.hpp"
#include "s3gaze/io/pipeline_inputs.hpp"
#include "s3gaze/pipeline/low_latency_config.hpp"
#include "s3gaze/motion/eyelid.hpp"

#include "cli_fixture.hpp"

using namespace s3gaze_cli_test;

TEST_CASE("the tool documents itself: --version, --help, help animate", "[cli][help]") {
  const auto v = run("--version");
  CHECK(v.code == 0);
  CHECK(contains(v.out, "s3gaze "));
  const auto h = run("--help");
  CHECK(h.code == 0);
  CHECK(contains(h.out, "animate"));
  CHECK(contains(h.out, "batch"));
  CHECK(contains(h.out, "demo"));
  const auto a = run("help animate");
  REQUIRE(a.code == 0);
  for (const char* opt : {"-o", "--format", "--fps", "--seed", "--stream", "--pad", "json", "csv", "bvh", "gltf", "glb",
                          "livelink", "arkit", "anim", "svg", "exit codes"}) {
    CAPTURE(opt);
    CHECK(contains(a.out, opt));
  }
  CHECK(run("animate --help").out == a.out);
  const auto b = run("help batch");
  CHECK(b.code == 0);
  CHECK(contains(b.out, "-j"));
  CHECK(contains(b.out, "parallel"));
  CHECK(run("help demo").code == 0);
}

TEST_CASE("animate writes the documented JSON", "[cli][animate]") {
  fixture f;
  const auto r = run("animate " + f.p("scene.json") + " -o " + f.p("out.json"));
  INFO(r.out);
  REQUIRE(r.code == 0);
  const std::string text = slurp(f.dir / "out.json");
  REQUIRE(!text.empty());
  const auto j = nlohmann::json::parse(text);
  CHECK(j["fps"].get<double>() == 30.0);
  REQUIRE(j["frame_count"].get<int>() == 90);  // 3 s at 30 fps
  REQUIRE(j["agents"].size() == 2);
  const auto& a = j["agents"][0];
  CHECK(a["name"] == "a");
  for (const char* k : {"head", "eye_left", "eye_right", "look_at", "state", "p_avert", "blink", "target"}) {
    CAPTURE(k);
    REQUIRE(a.contains(k));
    CHECK(a[k].size() == 90);
  }
  CHECK(a["head"][0].size() == 3);
  CHECK(a["eye_left"][0].size() == 2);
  // --fps on the command line wins over the scene's.
  REQUIRE(run("animate " + f.p("scene.json") + " -o " + f.p("out60.json") + " --fps 60").code == 0);
  CHECK(nlohmann::json::parse(slurp(f.dir / "out60.json"))["frame_count"].get<int>() == 180);
  // The seed changes the output; the same seed repeats it.
  REQUIRE(run("animate " + f.p("scene.json") + " -o " + f.p("s2.json") + " --seed 2").code == 0);
  REQUIRE(run("animate " + f.p("scene.json") + " -o " + f.p("s2b.json") + " --seed 2").code == 0);
  CHECK(slurp(f.dir / "s2.json") == slurp(f.dir / "s2b.json"));
  CHECK(slurp(f.dir / "s2.json") != text);
}

TEST_CASE("every format, from the extension or --format", "[cli][formats]") {
  fixture f;
  for (const char* ext : {"json", "csv", "bvh", "gltf", "glb", "arkit.csv", "anim", "svg"}) {
    CAPTURE(ext);
    const std::string out = std::string("o.") + ext;
    const auto r = run("animate " + f.p("scene.json") + " -o " + f.p(out) + " -q");
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(fs::file_size(f.dir / out) > 100);
  }
  CHECK(fs::exists(f.dir / "o.bin"));  // the .gltf's buffer
  // Live Link Face is one face per file: one file per agent.
  REQUIRE(run("animate " + f.p("scene.json") + " -o " + f.p("o.livelink.csv") + " -q").code == 0);
  CHECK(fs::exists(f.dir / "o_a.livelink.csv"));
  CHECK(fs::exists(f.dir / "o_b.livelink.csv"));
  // --format overrides the extension.
  REQUIRE(run("animate " + f.p("scene.json") + " -o " + f.p("x.txt") + " --format csv -q").code == 0);
  CHECK(slurp(f.dir / "x.txt") == slurp(f.dir / "o.csv"));
  // No format and an unknown extension: usage error naming the file.
  const auto r = run("animate " + f.p("scene.json") + " -o " + f.p("x.unknown"));
  CHECK(r.code == 2);
  CHECK(contains(r.out, "x.unknown"));
  CHECK(run("animate " + f.p("scene.json") + " -o " + f.p("y.json") + " --format fbx").code == 2);
}

TEST_CASE("animate --stream BLOCK gives byte-identical output to the offline run", "[cli][stream]") {
  const std::string scene = "'" + demo_dir() + "/scene.json'";
  fixture f;
  for (const char* ext : {"json", "glb"}) {
    CAPTURE(ext);
    REQUIRE(run("animate " + scene + " -o " + f.p(std::string("off.") + ext) + " -q").code == 0);
    const std::string ref = slurp(f.dir / (std::string("off.") + ext));
    REQUIRE(ref.size() > 1000);
    for (int block : {160, 480, 1024}) {
      CAPTURE(block);
      const std::string out = "s" + std::to_string(block) + "." + ext;
      REQUIRE(run("animate " + scene + " -o " + f.p(out) + " -q --stream " + std::to_string(block)).code == 0);
      CHECK(slurp(f.dir / out) == ref);
    }
  }
  // The mixed-track + RTTM form of the same dialogue runs too, and streams identically.
  const std::string mix = "'" + demo_dir() + "/scene_mix.json'";
  REQUIRE(run("animate " + mix + " -o " + f.p("mix.json") + " -q").code == 0);
  REQUIRE(run("animate " + mix + " -o " + f.p("mix160.json") + " -q --stream 160").code == 0);
  CHECK(slurp(f.dir / "mix.json") == slurp(f.dir / "mix160.json"));
}

TEST_CASE("face scanning is the default, --no-face-scan holds the partner's eye midpoint", "[cli][face_scan]") {
  const std::string scene = "'" + demo_dir() + "/scene.json'";
  const float eyes[2][3] = {{-0.6f, 1.6f, 0.0f}, {0.6f, 1.7f, 0.0f}};  // the demo scene's agents (static)
  fixture f;
  // 100 fps: one frame per decision tick (at other rates a frame can blend two ticks' points)
  REQUIRE(run("animate " + scene + " -o " + f.p("on.json") + " -q --fps 100").code == 0);
  REQUIRE(run("animate " + scene + " -o " + f.p("off.json") + " -q --fps 100 --no-face-scan").code == 0);
  REQUIRE(run("animate " + scene + " -o " + f.p("alias.json") + " -q --fps 100 --face-scan").code == 0);
  CHECK(slurp(f.dir / "alias.json") == slurp(f.dir / "on.json"));  // --face-scan: the default
  const auto on = nlohmann::json::parse(slurp(f.dir / "on.json"));
  const auto off = nlohmann::json::parse(slurp(f.dir / "off.json"));
  REQUIRE(on["agents"].size() == 2);
  REQUIRE(off["agents"].size() == 2);
  for (int a = 0; a < 2; ++a) {
    CAPTURE(a);
    const int partner = 1 - a;
    // distance of each focus frame's look-at point from the partner's eye midpoint
    auto distances = [&](const nlohmann::json& j) {
      std::vector<double> d;
      const auto& ag = j["agents"][a];
      for (std::size_t k = 0; k < ag["state"].size(); ++k) {
        if (ag["state"][k].get<int>() != 0 || ag["target"][k].get<int>() != partner) continue;
        double s = 0;
        for (int c = 0; c < 3; ++c) {
          const double e = ag["look_at"][k][c].get<double>() - eyes[partner][c];
          s += e * e;
        }
        d.push_back(std::sqrt(s));
      }
      return d;
    };
    const auto d_off = distances(off), d_on = distances(on);
    REQUIRE(d_off.size() > 100);
    REQUIRE(d_on.size() > 100);
    CHECK(*std::max_element(d_off.begin(), d_off.end()) < 1e-4);  // a stare at the eye midpoint
    std::size_t away = 0;
    for (double d : d_on) away += d > 2e-3 ? 1 : 0;
    CHECK(away > d_on.size() / 2);                                 // the fixations move about the face
    CHECK(*std::max_element(d_on.begin(), d_on.end()) < 0.12);    // and stay on it
  }
  const auto both = run("animate " + scene + " -o " + f.p("both.json") + " --face-scan --no-face-scan");
  CHECK(both.code == 2);
  CHECK(contains(both.out, "--no-face-scan"));
  CHECK_FALSE(fs::exists(f.dir / "both.json"));
  CHECK(contains(run("help animate").out, "--no-face-scan"));
}

TEST_CASE("animate --low-latency runs pipeline<low_latency_config>, streams identically, differs from the default",
          "[cli][low_latency]") {
  const std::string scene = "'" + demo_dir() + "/scene.json'";
  fixture f;
  REQUIRE(run("animate " + scene + " -o " + f.p("def.json") + " -q").code == 0);
  REQUIRE(run("animate " + scene + " -o " + f.p("tool.json") + " -q --low-latency").code == 0);
  REQUIRE(run("animate " + scene + " -o " + f.p("s160.json") + " -q --low-latency --stream 160").code == 0);
  REQUIRE(run("animate " + scene + " -o " + f.p("s1000.json") + " -q --low-latency --stream 1000").code == 0);
  const std::string tool = slurp(f.dir / "tool.json");
  CHECK(slurp(f.dir / "s160.json") == tool);
  CHECK(slurp(f.dir / "s1000.json") == tool);
  CHECK(slurp(f.dir / "def.json") != tool);
  // The library's pipeline<low_latency_config> through io::animate, written to the same name.
  namespace fs = std::filesystem;
  fs::rename(f.dir / "tool.json", f.dir / "tool_copy.json");
  using ll_t = s3gaze::pipeline::pipeline<s3gaze::pipeline::low_latency_config>;
  auto job = s3gaze::io::load_pipeline_job<ll_t>(demo_dir() + "/scene.json");
  REQUIRE(job);
  auto anim = s3gaze::io::animate(*job, s3gaze::io::animate_options{}, (f.dir / "tool.json").string());
  REQUIRE(anim);
  REQUIRE(s3gaze::io::write_animation(*anim, (f.dir / "tool.json").string()));
  CHECK(slurp(f.dir / "tool.json") == tool);
  CHECK(contains(run("help animate").out, "--low-latency"));
}

TEST_CASE("bad input: exit code 2 and file, place and problem", "[cli][errors]") {
  fixture f;
  const std::string anim = "animate ";
  SECTION("malformed JSON: line and column") {
    write_text(f.dir / "bad.json", "{\n  \"fps\": 30,\n  \"agents\": [ { \"name\": \"a\", }\n]}\n");
    const auto r = run(anim + f.p("bad.json") + " -o " + f.p("o.json"));
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(contains(r.out, "bad.json"));
    CHECK(contains(r.out, "line 3, column"));
    CHECK(!fs::exists(f.dir / "o.json"));
  }
  SECTION("missing scene file and missing WAV") {
    auto r = run(anim + f.p("nope.json") + " -o " + f.p("o.json"));
    CHECK(r.code == 2);
    CHECK(contains(r.out, "nope.json"));
    fs::remove(f.dir / "b.wav");
    r = run(anim + f.p("scene.json") + " -o " + f.p("o.json"));
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(contains(r.out, "b.wav"));
    CHECK(contains(r.out, "cannot open"));
  }
  SECTION("WAV problems: truncated header, not a WAV") {
    write_text(f.dir / "b.wav", std::string("RIFF\x24\x00\x00\x00WAVEfmt ", 16));
    auto r = run(anim + f.p("scene.json") + " -o " + f.p("o.json"));
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(contains(r.out, "b.wav"));
    write_text(f.dir / "b.wav", "this is not audio at all, just text");
    r = run(anim + f.p("scene.json") + " -o " + f.p("o.json"));
    CHECK(r.code == 2);
    CHECK(contains(r.out, "b.wav"));
  }
  SECTION("unknown tag in the script: line and column") {
    write_text(f.dir / "script.txt", "a: Hello there\na: my <glance-left>friend.</glance-left>\n");
    const auto r = run(anim + f.p("scene.json") + " -o " + f.p("o.json"));
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(contains(r.out, "script.txt"));
    CHECK(contains(r.out, "line 2"));
    CHECK(contains(r.out, "glance-left"));
  }
  SECTION("look-at a name that is not in the scene") {
    write_text(f.dir / "script.txt", "a: Hello <look-at:moon>there</look-at:moon> my friend.\n");
    const auto r = run(anim + f.p("scene.json") + " -o " + f.p("o.json"));
    CHECK(r.code == 2);
    CHECK(contains(r.out, "moon"));
  }
  SECTION("non-finite numbers") {
    write_text(f.dir / "scene.json", fixture::scene_text().replace(fixture::scene_text().find("[-0.6"), 5, "[1e999"));
    const auto r = run(anim + f.p("scene.json") + " -o " + f.p("o.json"));
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(contains(r.out, "scene.json"));
    CHECK(contains(r.out, "finite"));
  }
  SECTION("RTTM speaker not in the scene: RTTM file and line") {
    write_wav(f.dir / "mix.wav", 3.0, 0.2, 2.8);
    write_text(f.dir / "mix.rttm",
               "SPEAKER mix 1 0.20 1.20 <NA> <NA> S0 <NA> <NA>\nSPEAKER mix 1 1.70 1.10 <NA> <NA> S9 <NA> <NA>\n");
    std::string sc = fixture::scene_text(R"(, "rttm_speaker": "S0")", R"("mix": "mix.wav", "rttm": "mix.rttm",)");
    // Mixed mode: no per-agent audio.
    for (const char* key : {R"(, "audio": "a.wav")", R"(, "audio": "b.wav")"}) sc.erase(sc.find(key), std::strlen(key));
    write_text(f.dir / "mix_scene.json", sc);
    const auto r = run(anim + f.p("mix_scene.json") + " -o " + f.p("o.json"));
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(contains(r.out, "mix.rttm"));
    CHECK(contains(r.out, "line 2"));
    CHECK(contains(r.out, "S9"));
  }
  SECTION("tracks of different lengths: an error, or padded with --pad") {
    write_wav(f.dir / "b.wav", 2.5, 1.7, 2.4);
    auto r = run(anim + f.p("scene.json") + " -o " + f.p("o.json"));
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(contains(r.out, "b.wav"));
    CHECK(contains(r.out, "a.wav"));
    CHECK(contains(r.out, "same length"));
    CHECK(!fs::exists(f.dir / "o.json"));
    r = run(anim + f.p("scene.json") + " -o " + f.p("o.json") + " --pad");
    CHECK(r.code == 0);
    CHECK(nlohmann::json::parse(slurp(f.dir / "o.json"))["frame_count"].get<int>() == 90);
  }
  SECTION("bad options") {
    for (const char* opt : {"--fps 0", "--fps -3", "--fps abc", "--seed -1", "--seed x", "--stream 0", "--bogus"}) {
      CAPTURE(opt);
      const auto r = run(anim + f.p("scene.json") + " -o " + f.p("o.json") + " " + opt);
      CHECK(r.code == 2);
    }
    CHECK(run(anim + f.p("scene.json")).code == 2);  // no -o
    CHECK(run("animate -o " + f.p("o.json")).code == 2);  // no scene
  }
}

TEST_CASE("outputs are written atomically", "[cli][atomic]") {
  fixture f;
  write_text(f.dir / "o.json", "previous content");
  // A failing run leaves the previous file untouched ...
  write_text(f.dir / "script.txt", "a: <unknown-tag>Hello</unknown-tag>\n");
  CHECK(run("animate " + f.p("scene.json") + " -o " + f.p("o.json")).code == 2);
  CHECK(slurp(f.dir / "o.json") == "previous content");
  // ... an output directory that does not exist is an error with no file left anywhere ...
  write_text(f.dir / "script.txt", "a: Hello there my friend.\n");
  const auto r = run("animate " + f.p("scene.json") + " -o " + f.p("no/such/dir/o.json"));
  CHECK(r.code == 2);
  CHECK(contains(r.out, "no/such/dir/o.json"));
  // ... and a successful run replaces it whole, leaving no temporary file behind.
  REQUIRE(run("animate " + f.p("scene.json") + " -o " + f.p("o.json")).code == 0);
  CHECK(nlohmann::json::parse(slurp(f.dir / "o.json"))["frame_count"].get<int>() == 90);
  for (const auto& e : fs::directory_iterator(f.dir)) CHECK(!contains(e.path().filename().string(), ".tmp."));
}

TEST_CASE("batch: N threads, a bad scene does not stop the rest, failures summarised", "[cli][batch]") {
  fixture f;
  write_text(f.dir / "broken.json", "{ \"agents\": [ }");
  write_text(f.dir / "manifest.txt",
             "# scene output\n"
             "scene.json out1.json\n"
             "\n"
             "broken.json out2.json\n"
             "scene.json \"out 3.csv\"\n"
             "missing.json out4.json\n"
             "scene.json out5.bvh\n");
  const auto r = run("batch " + f.p("manifest.txt") + " -j 2");
  INFO(r.out);
  CHECK(r.code == 1);  // jobs failed (2 is for a bad manifest)
  CHECK(fs::exists(f.dir / "out1.json"));
  CHECK(fs::exists(f.dir / "out 3.csv"));
  CHECK(fs::exists(f.dir / "out5.bvh"));
  CHECK(!fs::exists(f.dir / "out2.json"));
  CHECK(contains(r.out, "5 job(s), 3 ok, 2 failed"));
  CHECK(contains(r.out, "line 4"));
  CHECK(contains(r.out, "broken.json"));
  CHECK(contains(r.out, "line 6"));
  CHECK(contains(r.out, "missing.json"));
  // Same outputs as animate would write, whatever the thread count.
  REQUIRE(run("animate " + f.p("scene.json") + " -o " + f.p("ref.json") + " -q").code == 0);
  CHECK(slurp(f.dir / "out1.json") == slurp(f.dir / "ref.json"));
  // All good: exit 0.
  write_text(f.dir / "good.txt", "scene.json g1.json\nscene.json g2.svg\n");
  CHECK(run("batch " + f.p("good.txt") + " -j 3 -q").code == 0);
  CHECK(fs::exists(f.dir / "g2.svg"));
  // A malformed manifest line is a usage error naming the line.
  write_text(f.dir / "bad.txt", "scene.json\n");
  const auto b = run("batch " + f.p("bad.txt"));
  CHECK(b.code == 2);
  CHECK(contains(b.out, "line 1"));
  CHECK(run("batch " + f.p("good.txt") + " -j 0").code == 2);
}

TEST_CASE("demo writes every format from the shipped dialogue", "[cli][demo]") {
  fixture f;
  const auto r = run("demo -o " + f.p("demo") + " --data '" + demo_dir() + "'");
  INFO(r.out);
  REQUIRE(r.code == 0);
  for (const char* name : {"demo.json", "demo.csv", "demo.bvh", "demo.gltf", "demo.bin", "demo.glb",
                           "demo_alice.livelink.csv", "demo_bob.livelink.csv", "demo.arkit.csv", "demo.anim",
                           "demo.svg", "alice.wav", "bob.wav"}) {
    CAPTURE(name);
    REQUIRE(fs::exists(f.dir / "demo" / name));
    CHECK(fs::file_size(f.dir / "demo" / name) > 100);
  }
  const auto j = nlohmann::json::parse(slurp(f.dir / "demo" / "demo.json"));
  CHECK(j["agents"].size() == 2);
  // 16-bit mono with a 44-byte header (make_demo.py writes it with Python's wave module).
  const double samples = (static_cast<double>(fs::file_size(demo_dir() + "/alice.wav")) - 44) / 2;
  CHECK(j["frame_count"].get<int>() == static_cast<int>(std::ceil(samples * 30.0 / 16000)));
  // The audio the JSON names sits beside it.
  CHECK(j["agents"][0]["audio"] == "alice.wav");
  CHECK(run("demo -o " + f.p("d2") + " --data " + f.p("nowhere")).code == 2);

  // The lids follow the eyes' pitch over the whole demo (both agents, both eyes; frames without
  // a blink): the Pearson r of lid closure and eye pitch, the lid lower when looking down
  // (> 10 deg) than level (within 5 deg), higher when looking up (< -10 deg). On every frame
  // each lid is the law of its eye's pitch and the blink (motion/eyelid.hpp) within the file's
  // rounding, at least the blink when the eye looks down (the blink partly hidden), and closed
  // by a full blink.
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, m = 0, sum[3] = {0, 0, 0}, cnt[3] = {0, 0, 0}, worst = 0;
  for (const auto& ag : j["agents"])
    for (std::size_t k = 0; k < ag["lid"].size(); ++k)
      for (int e = 0; e < 2; ++e) {
        const double p = ag[e ? "eye_right" : "eye_left"][k][0].get<double>(), y = ag["lid"][k][e].get<double>();
        const float law = s3gaze::motion::upper_lid_closure(static_cast<float>(s3gaze::deg2rad(p)), ag["blink"][k].get<float>());
        worst = std::max(worst, std::fabs(y - law));
        const double b = ag["blink"][k].get<double>();
        if (p > 0) CHECK(y >= b - 1e-4);
        if (b >= 0.9999) CHECK(y >= 0.9998);
        if (b != 0) continue;
        sx += p, sy += y, sxx += p * p, syy += y * y, sxy += p * y, m += 1;
        const int bin = std::fabs(p) <= 5 ? 0 : p > 10 ? 1 : p < -10 ? 2 : -1;
        if (bin >= 0) sum[bin] += y, cnt[bin] += 1;
      }
  REQUIRE(m > 1000);
  const double lid_r = (sxy - sx * sy / m) / std::sqrt((sxx - sx * sx / m) * (syy - sy * sy / m));
  const double level = sum[0] / cnt[0], down = cnt[1] ? sum[1] / cnt[1] : 0, up = cnt[2] ? sum[2] / cnt[2] : 0;
  std::printf("demo lids: r %.3f over %.0f eye frames; mean closure level %.3f (%.0f), down %.3f (%.0f), up %.3f (%.0f); "
              "largest difference from the law %.2g\n", lid_r, m, level, cnt[0], down, cnt[1], up, cnt[2], worst);
  CHECK(worst < 2e-4);
  CHECK(lid_r > 0.95);
  REQUIRE(cnt[1] > 20);
  REQUIRE(cnt[2] > 20);
  CHECK(down > level + 0.15);
  CHECK(up < level - 0.1);
}
