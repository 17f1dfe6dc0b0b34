// SPDX-License-Identifier: MIT
// What a new user meets in the first hour (issue 23): own speech without a transcript,
// batch into missing folders, warnings for valid-but-probably-wrong input, the viewer page
// for any output. Run as a user would: the built tool in a scratch directory.
#include <catch2/catch.hpp>

#include <cstring>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"

using namespace s3gaze_cli_test;

namespace {

// The shipped demo dialogue copied into the fixture's directory, with `scene.json` rewritten by
// `edit` (e.g. dropping the transcripts).
template <class Edit>
void copy_demo(const fixture& f, Edit edit) {
  for (const char* name : {"alice.wav", "bob.wav", "alice.json", "bob.json", "script.txt", "mix.wav", "mix.rttm"})
    fs::copy_file(demo_dir() + "/" + name, f.dir / name, fs::copy_options::overwrite_existing);
  auto j = nlohmann::json::parse(slurp(demo_dir() + "/scene.json"));
  edit(j);
  write_text(f.dir / "scene.json", j.dump(1));
}

}  // namespace

TEST_CASE("per-agent audio, a script and no transcript: lines placed on each agent's voice activity",
          "[cli][first-hour][vad]") {
  fixture f;
  copy_demo(f, [](nlohmann::json& j) {
    for (auto& a : j["agents"]) a.erase("transcript");
  });
  const auto r = run("animate " + f.p("scene.json") + " -o " + f.p("out.json"));
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(nlohmann::json::parse(slurp(f.dir / "out.json"))["frame_count"].get<int>() > 800);
  // A silent agent with script lines: the error names the agent by its scene name, the script
  // file, and the line and column of its first scripted word.
  {
    // bob.wav: alice's file with its samples zeroed (same length, 44-byte header)
    std::string d = slurp(f.dir / "alice.wav");
    std::memset(&d[44], 0, d.size() - 44);
    write_text(f.dir / "bob.wav", d);
  }
  const auto e = run("animate " + f.p("scene.json") + " -o " + f.p("out2.json"));
  INFO(e.out);
  CHECK(e.code == 2);
  CHECK(contains(e.out, "script.txt: line 2, column 6"));
  CHECK(contains(e.out, "agent 'bob'"));
  CHECK(!contains(e.out, "agent 1"));
  CHECK(!fs::exists(f.dir / "out2.json"));
}

TEST_CASE("batch: missing output folders are created, one line per job off a terminal, exit 1 on a failed job",
          "[cli][first-hour][batch]") {
  fixture f;
  write_text(f.dir / "broken.json", "{ \"agents\": [ }");
  write_text(f.dir / "manifest.txt",
             "scene.json out/new/deep/a.json\n"
             "broken.json out/b.json\n"
             "scene.json \"out/with space/c.csv\"\n");
  // run_tool pipes stdout: not a terminal, so one line per finished job
  const auto r = run("batch " + f.p("manifest.txt") + " -j 2");
  INFO(r.out);
  CHECK(r.code == 1);
  CHECK(fs::exists(f.dir / "out/new/deep/a.json"));
  CHECK(fs::exists(f.dir / "out/with space/c.csv"));
  CHECK(!fs::exists(f.dir / "out/b.json"));
  CHECK(contains(r.out, "ok 1 "));
  CHECK(contains(r.out, "ok 3 "));
  CHECK(contains(r.out, "FAILED 2 "));
  CHECK(contains(r.out, "3 job(s), 2 ok, 1 failed"));
  // -q: no per-job lines
  write_text(f.dir / "good.txt", "scene.json out2/x.json\n");
  const auto q = run("batch " + f.p("good.txt") + " -q");
  CHECK(q.code == 0);
  CHECK(!contains(q.out, "ok 1 "));
  CHECK(fs::exists(f.dir / "out2/x.json"));
  // an output folder that cannot be created (a file is in the way) fails its job before the work
  write_text(f.dir / "blocker", "a file");
  write_text(f.dir / "blocked.txt", "scene.json blocker/x.json\nscene.json ok.json\n");
  const auto b = run("batch " + f.p("blocked.txt"));
  INFO(b.out);
  CHECK(b.code == 1);
  CHECK(contains(b.out, "cannot create the output folder"));
  CHECK(fs::exists(f.dir / "ok.json"));
  // a bad manifest: 2
  write_text(f.dir / "bad.txt", "scene.json\n");
  CHECK(run("batch " + f.p("bad.txt")).code == 2);
  CHECK(contains(run("help batch").out, "are created before the work starts"));
}

TEST_CASE("warnings for valid but probably wrong input, --strict makes them errors", "[cli][first-hour][warnings]") {
  fixture f;
  const std::string anim = "animate " + f.p("scene.json") + " -o " + f.p("o.json");
  // a clean scene: no warning
  auto r = run(anim);
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(!contains(r.out, "warning"));
  SECTION("script words that do not match the transcript") {
    write_text(f.dir / "script.txt", "a: Completely <avert-up>different words</avert-up> spoken now today.\n");
    r = run(anim);
    INFO(r.out);
    CHECK(r.code == 0);
    CHECK(contains(r.out, "warning"));
    CHECK(contains(r.out, "script.txt: line 1, column 4"));
    CHECK(contains(r.out, "only 0 of agent 'a''s 6 script words found a match"));
    const auto s = run(anim + " --strict");
    CHECK(s.code == 2);
    CHECK(contains(s.out, "--strict"));
  }
  SECTION("agents closer than 0.2 m") {
    std::string sc = fixture::scene_text();
    sc.replace(sc.find("[0.6, 1.6, 0.0]"), 15, "[-0.5, 1.6, 0.0]");
    write_text(f.dir / "scene.json", sc);
    r = run(anim);
    INFO(r.out);
    CHECK(r.code == 0);
    CHECK(contains(r.out, "/agents/1/position"));
    CHECK(contains(r.out, "0.100 m apart"));
    CHECK(run(anim + " --strict").code == 2);
  }
  SECTION("RTTM: empty, not an RTTM, names no segment of an agent") {
    write_wav(f.dir / "mix.wav", 3.0, 0.2, 2.8);
    std::string sc = fixture::scene_text(R"(, "rttm_speaker": "S0")", R"("mix": "mix.wav", "rttm": "mix.rttm",)");
    for (const char* key : {R"(, "audio": "a.wav")", R"(, "audio": "b.wav")"}) sc.erase(sc.find(key), std::strlen(key));
    sc.replace(sc.find(R"("name": "b",)"), 12, R"("name": "b", "rttm_speaker": "S1",)");
    write_text(f.dir / "scene.json", sc);
    write_text(f.dir / "mix.rttm", "SPEAKER mix 1 0.20 1.20 <NA> <NA> S0 <NA> <NA>\n");
    r = run(anim);
    INFO(r.out);
    CHECK(r.code == 0);
    CHECK(contains(r.out, "mix.rttm: names no segment of agent 'b'"));
    write_text(f.dir / "mix.rttm", "");
    r = run(anim);
    CHECK(r.code == 0);
    CHECK(contains(r.out, "the RTTM is empty"));
    write_text(f.dir / "mix.rttm", "0.2 1.4 S0\n1.7 2.8 S1\n");
    r = run(anim);
    CHECK(r.code == 0);
    CHECK(contains(r.out, "mix.rttm: line 1: not an RTTM"));
    CHECK(run(anim + " --strict").code == 2);
  }
}
