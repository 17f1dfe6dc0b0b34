// SPDX-License-Identifier: MIT
// Scene / transcript / script readers, the script aligner, and the one-call io::animate.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "s3gaze/core/rng.hpp"
#include "s3gaze/io/pipeline_inputs.hpp"
#include "s3gaze/io/scene.hpp"
#include "s3gaze/io/script.hpp"
#include "s3gaze/io/whisper.hpp"

using namespace s3gaze;

namespace {
const std::string k_dir = std::string(S3GAZE_TEST_DATA_DIR) + "/gaze/";
using scene_t = gaze::scene<>;

bool contains(const std::string& s, const std::string& sub) { return s.find(sub) != std::string::npos; }

io::error scene_error(const std::string& json) {
  auto r = io::parse_scene<scene_t>(json, "s.json");
  REQUIRE_FALSE(r.ok());
  return r.err();
}

const char* k_two = R"({"agents": [{"name": "alice", "position": [0, 1.6, 0]},
                                   {"name": "bob", "position": [0, 1.6, 1.2], "facing": [0, 0, -1]}],
                       "hotspots": [{"name": "lamp", "position": [1, 2, 0.6]}]})";
}  // namespace

TEST_CASE("scene file loads with media paths resolved", "[gaze][io][scene]") {
  auto r = io::load_scene<scene_t>(k_dir + "scene_ok.json");
  INFO((r ? std::string() : r.err().message()));
  REQUIRE(r.ok());
  const auto& sc = r->scene;
  REQUIRE(sc.agents.size() == 2);
  REQUIRE(sc.hotspots.size() == 2);
  REQUIRE(std::string(sc.agents[0].name.c_str()) == "alice");
  REQUIRE(sc.agents[0].facing.z() == Approx(1.0f));  // normalised
  REQUIRE(sc.agents[0].rig.interocular_m == Approx(0.06f));
  REQUIRE(sc.agents[0].style.aversion_frequency == Approx(0.5f));
  REQUIRE(sc.agents[0].initial_partner == 1);
  REQUIRE(r->fps == 25.0);
  REQUIRE(r->has_fps);
  REQUIRE(r->media.size() == 2);
  REQUIRE(r->media[0].audio == k_dir + "alice.wav");
  REQUIRE(r->media[0].transcript == k_dir + "alice.json");
  REQUIRE(r->media[0].rttm_speaker == "SPK_0");
  REQUIRE(r->media[1].audio == "/abs/bob.wav");
  REQUIRE(r->media[1].transcript.empty());
  REQUIRE(r->script == k_dir + "dialogue.txt");
  REQUIRE(r->mix == k_dir + "mix.wav");
  REQUIRE(r->rttm.empty());
  REQUIRE(r->document["extensions"]["viewer"]["camera"][1] == 2);
  // hotspots: static default, keyed with repeated values and a step at t = 4
  const auto& ball = sc.hotspots[1];
  REQUIRE(ball.keys.size() == 4);
  REQUIRE(ball.salience_at(2.0) == Approx(0.1f));
  REQUIRE(ball.salience_at(4.5) == Approx(0.9f));
  REQUIRE(ball.position_at(5.0).x() == Approx(0.0f).margin(1e-6));  // halfway 1.5 -> -1.5
  REQUIRE(ball.position_at(9.0).x() == Approx(-1.5f));
  REQUIRE(sc.hotspots[0].salience_at(0.0) == Approx(0.3f));
}

TEST_CASE("scene errors name file and place", "[gaze][io][scene][errors]") {
  {  // bad JSON: line and column
    auto r = io::load_scene<scene_t>(k_dir + "scene_bad_json.json");
    REQUIRE_FALSE(r.ok());
    INFO(r.err().message());
    REQUIRE(r.err().file == k_dir + "scene_bad_json.json");
    // nlohmann reports the last character read: the end of the offending token "position"
    REQUIRE(r.err().where == "line 4, column 30");
    REQUIRE(contains(r.err().message(), "scene_bad_json.json: line 4, column 30: "));
  }
  {  // missing file
    auto r = io::load_scene<scene_t>(k_dir + "does_not_exist.json");
    REQUIRE_FALSE(r.ok());
    REQUIRE(contains(r.err().problem, "cannot open"));
  }
  // non-finite number: 1e999 overflows; located by line and column
  auto e = scene_error("{\"agents\": [{\"name\": \"a\",\n \"position\": [0, 1e999, 0]}]}");
  REQUIRE(e.where == "line 2, column 18");
  REQUIRE(contains(e.problem, "not finite"));
  // salience outside [0, 1]
  e = scene_error(R"({"agents": [{"name": "a", "position": [0, 1, 0]}],
                      "hotspots": [{"name": "h", "position": [0, 0, 1], "salience": 1.5}]})");
  REQUIRE(e.where == "/hotspots/0/salience");
  REQUIRE(contains(e.problem, "outside [0, 1]"));
  e = scene_error(R"({"agents": [{"name": "a", "position": [0, 1, 0]}],
                      "hotspots": [{"name": "h", "keys": [{"t": 0, "position": [0, 0, 1], "salience": -0.1}]}]})");
  REQUIRE(e.where == "/hotspots/0/keys/0/salience");
  // time going backwards
  e = scene_error(R"({"agents": [{"name": "a", "position": [0, 1, 0]}],
                      "hotspots": [{"name": "h", "keys": [{"t": 0, "position": [0, 0, 1]},
                                                          {"t": 3}, {"t": 2}]}]})");
  REQUIRE(e.where == "/hotspots/0/keys/2/t");
  REQUIRE(contains(e.problem, "goes backwards"));
  // unknown names
  e = scene_error(R"({"agents": [{"name": "a", "position": [0, 1, 0], "partner": "carol"}]})");
  REQUIRE(e.where == "/agents/0/partner");
  REQUIRE(contains(e.problem, "unknown agent 'carol'"));
  e = scene_error(R"({"agents": [{"name": "a", "postion": [0, 1, 0]}]})");
  REQUIRE(e.where == "/agents/0/postion");
  REQUIRE(contains(e.problem, "unknown field"));
  // duplicates, types, capacity
  e = scene_error(R"({"agents": [{"name": "a", "position": [0, 1, 0]}, {"name": "a", "position": [0, 1, 1]}]})");
  REQUIRE(e.where == "/agents/1/name");
  e = scene_error(R"({"agents": [{"name": "a", "position": [0, "x", 0]}]})");
  REQUIRE(e.where == "/agents/0/position/1");
  e = scene_error(R"({"agents": []})");
  REQUIRE(e.where == "/agents");
  auto small = io::parse_scene<gaze::scene<1, 1>>(k_two, "s.json");
  REQUIRE_FALSE(small.ok());
  REQUIRE(small.err().where == "/agents");
  REQUIRE(contains(small.err().problem, "at most 1"));
  e = scene_error(R"({"agents": [{"name": "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa", "position": [0, 1, 0]}]})");
  REQUIRE(contains(e.problem, "longer than 31"));
}

TEST_CASE("moving agents: keys load, interpolate and are checked", "[gaze][io][scene]") {
  auto r = io::parse_scene<scene_t>(R"({"agents": [
      {"name": "a", "keys": [{"t": 0, "position": [0, 1.6, 0], "facing": [2, 0, 0]},
                             {"t": 2, "position": [1, 1.6, 0]}, {"t": 3, "facing": [0, 0, 1]}]},
      {"name": "b", "position": [0, 1.6, 1.2], "facing": [0, 0, -1]}]})", "s.json");
  REQUIRE(r.ok());
  const scene_t& sc = r.value().scene;
  REQUIRE(sc.agent_keys[0].size() == 3);
  REQUIRE(sc.agent_keys[1].empty());
  CHECK(sc.agents[0].position.isApprox(vec3(0, 1.6f, 0)));           // the first key's
  CHECK(sc.agent_keys[0][0].facing.isApprox(vec3(1, 0, 0)));          // normalised
  CHECK(sc.agent_keys[0][1].facing.isApprox(vec3(1, 0, 0)));          // the previous key's
  CHECK(sc.agent_keys[0][2].position.isApprox(vec3(1, 1.6f, 0)));     // the previous key's
  CHECK(sc.agent_at(0, 1.0).position.isApprox(vec3(0.5f, 1.6f, 0)));  // linear
  CHECK(sc.agent_at(0, -1.0).position.isApprox(vec3(0, 1.6f, 0)));    // held before the first
  CHECK(sc.agent_at(0, 2.5).facing.isApprox(vec3(1, 0, 1).normalized()));  // normalised lerp
  CHECK(sc.agent_at(0, 9.0).facing.isApprox(vec3(0, 0, 1)));          // held after the last
  CHECK(sc.agent_at(1, 1.0).position.isApprox(vec3(0, 1.6f, 1.2f)));  // static
  io::error e = scene_error(R"({"agents": [{"name": "a", "position": [0, 1, 0], "keys": [{"t": 0, "position": [0, 1, 0]}]}]})");
  CHECK(e.where == "/agents/0/keys");
  CHECK(contains(e.problem, "not beside them"));
  e = scene_error(R"({"agents": [{"name": "a", "keys": [{"t": 0, "position": [0, 1, 0]}, {"t": 3}, {"t": 2}]}]})");
  CHECK(e.where == "/agents/0/keys/2/t");
  CHECK(contains(e.problem, "goes backwards"));
  e = scene_error(R"({"agents": [{"name": "a", "keys": [{"t": 0}]}]})");
  CHECK(e.where == "/agents/0/keys/0/position");
  e = scene_error(R"({"agents": [{"name": "a", "keys": [{"t": 0, "position": [0, 1, 0], "facing": [0, 0, 0]}]}]})");
  CHECK(e.where == "/agents/0/keys/0/facing");
  e = scene_error(R"({"agents": [{"name": "a", "keys": [{"t": 0, "position": [0, 1, 0], "salience": 1}]}]})");
  CHECK(e.where == "/agents/0/keys/0/salience");
  e = scene_error(R"({"agents": [{"name": "a", "keys": []}]})");
  CHECK(e.where == "/agents/0/keys");
  e = scene_error(R"({"agents": [{"name": "a"}]})");
  CHECK(e.where == "/agents/0/position");
}

TEST_CASE("whisper transcripts: openai and whisper.cpp forms", "[gaze][io][whisper]") {
  auto r = io::load_whisper(k_dir + "whisper_openai.json");
  INFO((r ? std::string() : r.err().message()));
  REQUIRE(r.ok());
  REQUIRE(r->segments.size() == 2);
  REQUIRE(r->has_word_times);
  const auto w = r->words();
  REQUIRE(w.size() == 5);
  REQUIRE(w[0].text == " Hello");
  REQUIRE(w[1].end_s == Approx(1.4));
  REQUIRE_FALSE(w[3].timed);  // " are" had no times: placed between its neighbours
  REQUIRE(w[3].start_s == Approx(2.3));
  REQUIRE(w[3].end_s == Approx(2.6));
  auto c = io::load_whisper(k_dir + "whisper_cpp.json");
  REQUIRE(c.ok());
  REQUIRE(c->segments.size() == 2);
  REQUIRE_FALSE(c->has_word_times);
  REQUIRE(c->segments[1].start_s == Approx(2.0));
  const auto cw = c->words();
  REQUIRE(cw.size() == 5);
  REQUIRE(cw[2].start_s == Approx(2.0));
  REQUIRE(cw[4].end_s == Approx(3.0));
  auto bad = io::parse_whisper(R"({"segments": [{"start": 1, "end": 0.5}]})", "w.json");
  REQUIRE_FALSE(bad.ok());
  REQUIRE(bad.err().where == "/segments/0/end");
  bad = io::parse_whisper("{\"segments\": [\n{\"start\": 1,, }]}", "w.json");
  REQUIRE_FALSE(bad.ok());
  REQUIRE(bad.err().where == "line 2, column 13");  // the second comma
}

TEST_CASE("script: tags, attributes, multi-line spans", "[gaze][io][script]") {
  auto sc = io::parse_scene<scene_t>(k_two, "s.json");
  REQUIRE(sc.ok());
  auto r = io::load_script(k_dir + "dialogue.txt", sc->scene);
  INFO((r ? std::string() : r.err().message()));
  REQUIRE(r.ok());
  REQUIRE(r->words[0].size() == 8);  // Well I was thinking about that lamp there.
  REQUIRE(r->words[1].size() == 9);  // Really? Yes I see what you mean. Go on
  REQUIRE(r->lines.size() == 3);
  REQUIRE(r->tags.size() == 6);
  const auto& up = r->tags[0];
  REQUIRE(up.kind == gaze::tag_kind::avert_up);
  REQUIRE(up.agent == 0);
  REQUIRE(up.first_word == 1);
  REQUIRE(up.end_word == 4);
  REQUIRE(up.line == 2);
  REQUIRE(up.column == 13);
  REQUIRE(r->tags[1].kind == gaze::tag_kind::look_at);
  REQUIRE(r->tags[1].target_hotspot == 0);
  const auto& nod = r->tags[3];
  REQUIRE(nod.kind == gaze::tag_kind::nod);
  REQUIRE(nod.attributes.size() == 2);
  REQUIRE(std::string(nod.attributes[0].key.c_str()) == "amp");
  REQUIRE(nod.attributes[0].value == 10.0f);
  REQUIRE(nod.attributes[1].value == Approx(0.6f));
  const auto& av = r->tags[4];  // spans two lines of bob
  REQUIRE(av.kind == gaze::tag_kind::aversion);
  REQUIRE(av.first_word == 2);
  REQUIRE(av.end_word == 7);
  REQUIRE(r->tags[5].target_agent == 0);  // look-at:alice
}

TEST_CASE("script errors carry line and column", "[gaze][io][script][errors]") {
  auto sc = io::parse_scene<scene_t>(k_two, "s.json");
  REQUIRE(sc.ok());
  auto fails = [&](const std::string& text) {
    auto r = io::parse_script(text, sc->scene, "d.txt");
    REQUIRE_FALSE(r.ok());
    REQUIRE(r.err().file == "d.txt");
    return r.err();
  };
  auto e = fails("alice: hello\nbob: so <avert-sideways>there</avert-sideways>\n");
  REQUIRE(e.where == "line 2, column 9");
  REQUIRE(contains(e.problem, "unknown tag 'avert-sideways'"));
  e = fails("alice: hello <no-aversion>there\nbob: yes\n");
  REQUIRE(e.where == "line 1, column 14");
  REQUIRE(contains(e.problem, "unclosed tag <no-aversion>"));
  e = fails("alice: look <look-at:sofa>there</look-at>\n");
  REQUIRE(e.where == "line 1, column 22");
  REQUIRE(contains(e.problem, "unknown name 'sofa'"));
  e = fails("\n\ncarol: hi\n");
  REQUIRE(e.where == "line 3, column 1");
  REQUIRE(contains(e.problem, "unknown speaker 'carol'"));
  e = fails("alice: hi </aversion>\n");
  REQUIRE(e.where == "line 1, column 11");
  e = fails("alice: <avert-up amp=3>hi</avert-up>\n");
  REQUIRE(contains(e.problem, "takes no attributes"));
  e = fails("alice: <nod amp=loud>hi</nod>\n");
  REQUIRE(contains(e.problem, "finite number"));
  e = fails("just text without a speaker\n");
  REQUIRE(e.where == "line 1, column 1");
  // a tag closed by the other speaker is not closed
  e = fails("alice: <aversion>hi\nbob: there</aversion>\n");
  REQUIRE(e.where == "line 2, column 11");
}

TEST_CASE("alignment: exact transcript gives the words' times", "[gaze][io][align]") {
  auto sc = io::parse_scene<scene_t>(k_two, "s.json");
  REQUIRE(sc.ok());
  auto ps = io::parse_script("alice: Hello <avert-left>there. How</avert-left> are <nod>you?</nod>\n", sc->scene, "d.txt");
  REQUIRE(ps.ok());
  auto tr = io::load_whisper(k_dir + "whisper_openai.json");
  REQUIRE(tr.ok());
  std::vector<io::agent_speech> sp(2);
  sp[0] = io::speech_from_transcript(*tr);
  auto tags = io::align_script(*ps, sp);
  INFO((tags ? std::string() : tags.err().message()));
  REQUIRE(tags.ok());
  REQUIRE(tags->size() == 2);
  REQUIRE((*tags)[0].kind == gaze::tag_kind::avert_left);
  REQUIRE((*tags)[0].start_s == Approx(0.9));
  REQUIRE((*tags)[0].end_s == Approx(2.3));
  REQUIRE((*tags)[1].start_s == Approx(2.6));
  REQUIRE((*tags)[1].end_s == Approx(3.0));
  // no transcript and no voice activity for an agent that has lines: error
  std::vector<io::agent_speech> none(2);
  REQUIRE_FALSE(io::align_script(*ps, none).ok());
}

TEST_CASE("alignment recovers tag times within one word at 10% corruption", "[gaze][io][align]") {
  auto sc = io::parse_scene<scene_t>(k_two, "s.json");
  REQUIRE(sc.ok());
  const char* vocab[] = {"the", "quick", "brown", "fox", "jumps", "over", "lazy", "dog", "and", "then",
                         "we", "talked", "about", "weather", "today", "really", "nice", "morning", "coffee",
                         "table", "window", "garden", "music", "people", "think", "maybe", "never", "always",
                         "because", "simple", "question", "answer", "little", "house", "street", "yesterday"};
  const std::size_t V = sizeof(vocab) / sizeof(vocab[0]);
  const double word_s = 0.4;
  int total_tags = 0, within = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    rng r(seed);
    const std::size_t n = 300;
    std::vector<std::string> words(n);
    for (auto& w : words) w = vocab[r.uniform_int(V)];
    // tags over random spans of 2-6 words, non-overlapping
    std::string script = "alice:";
    std::vector<std::pair<std::size_t, std::size_t>> spans;
    std::size_t i = 0;
    while (i < n) {
      if (r.bernoulli(0.15) && i + 6 < n) {
        const std::size_t len = 2 + r.uniform_int(5);
        spans.push_back({i, i + len});
        script += " <aversion>";
        for (std::size_t k = i; k < i + len; ++k) script += " " + words[k];
        script += " <aversion/>";
        i += len;
        continue;
      }
      script += " " + words[i];
      ++i;
    }
    script += "\n";
    // transcript: word k spoken at [k*0.4, k*0.4 + 0.3); 10% corrupted
    io::agent_speech sp;
    int corrupted = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double t0 = static_cast<double>(k) * word_s;
      const double u = r.uniform();
      if (u < 0.033) {  // deleted
        ++corrupted;
        continue;
      }
      std::string w = words[k];
      if (u < 0.066) {  // misspelt: one letter changed
        w[r.uniform_int(w.size())] = 'x';
        ++corrupted;
      }
      sp.words.push_back({" " + w + (r.bernoulli(0.1) ? "," : ""), t0, t0 + 0.3, true});
      if (u >= 0.066 && u < 0.1) {  // an inserted word after it
        sp.words.push_back({" um", t0 + 0.3, t0 + 0.39, true});
        ++corrupted;
      }
    }
    REQUIRE(corrupted > 15);  // about 10% of 300
    auto ps = io::parse_script(script, sc->scene, "gen.txt");
    REQUIRE(ps.ok());
    REQUIRE(ps->tags.size() == spans.size());
    std::vector<io::agent_speech> all(2);
    all[0] = sp;
    auto tags = io::align_script(*ps, all);
    REQUIRE(tags.ok());
    REQUIRE(tags->size() == spans.size());
    for (std::size_t k = 0; k < spans.size(); ++k) {
      const double true_start = static_cast<double>(spans[k].first) * word_s;
      const double true_end = static_cast<double>(spans[k].second - 1) * word_s + 0.3;
      ++total_tags;
      // within one word: the error is at most one word's slot (0.4 s)
      const bool ok = std::fabs((*tags)[k].start_s - true_start) <= word_s + 1e-9 &&
                      std::fabs((*tags)[k].end_s - true_end) <= word_s + 1e-9;
      within += ok;
      INFO("seed " << seed << " tag " << k << " start " << (*tags)[k].start_s << " vs " << true_start
                   << " end " << (*tags)[k].end_s << " vs " << true_end);
      CHECK(ok);
    }
  }
  REQUIRE(total_tags > 30);
  REQUIRE(within == total_tags);
}

TEST_CASE("alignment without a transcript uses voice-activity segments", "[gaze][io][align]") {
  auto sc = io::parse_scene<scene_t>(k_two, "s.json");
  REQUIRE(sc.ok());
  auto ps = io::parse_script("alice: one two\nbob: hm\nalice: <look-up>three</look-up> four\n", sc->scene, "d.txt");
  REQUIRE(ps.ok());
  std::vector<io::agent_speech> sp(2);
  sp[0].vad = {{1.0, 2.0}, {5.0, 6.0}};
  sp[1].vad = {{3.0, 3.5}};
  auto tags = io::align_script(*ps, sp);
  REQUIRE(tags.ok());
  REQUIRE(tags->size() == 1);
  // line 2 of alice on segment 2: "three four" spread by length (6 and 5 characters)
  REQUIRE((*tags)[0].start_s == Approx(5.0));
  REQUIRE((*tags)[0].end_s == Approx(5.0 + 6.0 / 11.0));
  // more segments than lines: the shortest pause (5.5 .. 7.0) is bridged, line 2 on 5.0 .. 7.5
  sp[0].vad = {{1.0, 2.0}, {5.0, 5.5}, {7.0, 7.5}};
  tags = io::align_script(*ps, sp);
  REQUIRE(tags.ok());
  REQUIRE((*tags)[0].start_s == Approx(5.0));
  REQUIRE((*tags)[0].end_s == Approx(5.0 + 2.5 * 6.0 / 11.0));
  // fewer segments than lines: character share over the concatenated speech time
  sp[0].vad = {{1.0, 2.0}};
  tags = io::align_script(*ps, sp);
  REQUIRE(tags.ok());
  const double total_chars = 4 + 4 + 6 + 5;  // "one " "two " "three " "four "
  REQUIRE((*tags)[0].start_s == Approx(1.0 + 8.0 / total_chars));
  REQUIRE((*tags)[0].end_s == Approx(1.0 + 14.0 / total_chars));
}

TEST_CASE("<tag/> with no open tag: an instantaneous gesture at the next word", "[gaze][io][script]") {
  auto sc = io::parse_scene<scene_t>(k_two, "s.json");
  REQUIRE(sc.ok());
  auto ps = io::parse_script("alice: yes <nod/>indeed, <nod>quite</nod> <shake amp=5/>no\n", sc->scene, "d.txt");
  INFO((ps ? std::string() : ps.err().message()));
  REQUIRE(ps.ok());
  REQUIRE(ps->tags.size() == 3);
  CHECK(ps->tags[0].kind == gaze::tag_kind::nod);
  CHECK(ps->tags[0].first_word == 1);  // at "indeed,"
  CHECK(ps->tags[0].end_word == 1);    // encloses no word: a point
  CHECK(ps->tags[1].first_word == 2);
  CHECK(ps->tags[1].end_word == 3);
  CHECK(ps->tags[2].kind == gaze::tag_kind::shake);
  REQUIRE(ps->tags[2].attributes.size() == 1);
  CHECK(ps->tags[2].first_word == 3);
  CHECK(ps->tags[2].end_word == 3);
  // <tag/> still closes an open <tag> of the speaker
  ps = io::parse_script("alice: <nod>yes indeed<nod/> so\n", sc->scene, "d.txt");
  REQUIRE(ps.ok());
  REQUIRE(ps->tags.size() == 1);
  CHECK(ps->tags[0].end_word == 2);
  // a gaze tag's <tag/> with nothing open is still an error naming the speaker
  ps = io::parse_script("alice: yes <avert-up/>indeed\n", sc->scene, "d.txt");
  REQUIRE_FALSE(ps.ok());
  CHECK(ps.err().where == "line 1, column 12");
  CHECK(contains(ps.err().problem, "of alice"));
  // timed: the point sits at the start of its word
  std::vector<io::agent_speech> sp(2);
  sp[0].words = {{"yes", 1.0, 1.2}, {"indeed", 1.3, 1.8}, {"quite", 2.0, 2.4}, {"no", 2.6, 2.9}};
  auto ps2 = io::parse_script("alice: yes <nod/>indeed quite no\n", sc->scene, "d.txt");
  REQUIRE(ps2.ok());
  auto tags = io::align_script(*ps2, sp);
  REQUIRE(tags.ok());
  REQUIRE(tags->size() == 1);
  CHECK((*tags)[0].start_s == Approx(1.3));
  CHECK((*tags)[0].end_s == Approx(1.3));
}

TEST_CASE("no transcript: the script is laid on each agent's own voice activity", "[gaze][io][align][vad]") {
  namespace fs = std::filesystem;
  using pipe_t = pipeline::pipeline<>;
  const std::string demo = std::string(S3GAZE_SOURCE_DIR) + "/examples/data/demo/";
  auto with = io::load_pipeline_job<pipe_t>(demo + "scene.json");
  INFO((with ? std::string() : with.err().message()));
  REQUIRE(with.ok());
  REQUIRE(with->tags.size() == 4);
  // The same scene without transcripts, written beside the demo's media (absolute paths).
  auto j = nlohmann::json::parse(std::ifstream(demo + "scene.json"));
  j["script"] = demo + "script.txt";
  for (auto& a : j["agents"]) {
    a.erase("transcript");
    a["audio"] = demo + a["audio"].get<std::string>();
  }
  const fs::path dir = fs::temp_directory_path() / ("s3gaze_io_vad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "scene.json") << j.dump();
  auto without = io::load_pipeline_job<pipe_t>((dir / "scene.json").string());
  fs::remove_all(dir);
  INFO((without ? std::string() : without.err().message()));
  REQUIRE(without.ok());
  REQUIRE(without->tags.size() == 4);
  // Each agent's voice activity: the front end's VAD over its track, 4 and 5 script lines.
  const auto va = io::voice_activity_segments<pipe_t>(without->tracks[0]);
  const auto vb = io::voice_activity_segments<pipe_t>(without->tracks[1]);
  CHECK(va.size() >= 3);
  CHECK(vb.size() >= 3);
  for (std::size_t i = 0; i < 4; ++i) {
    CAPTURE(i, (*with).tags[i].start_s, (*without).tags[i].start_s);
    const auto& t = without->tags[i];
    const auto& vad = t.agent == 0 ? va : vb;
    bool inside = false;
    for (const auto& s : vad) inside = inside || (t.start_s >= s.start_s - 1e-9 && t.start_s <= s.end_s + 1e-9);
    CHECK(inside);  // placed on the agent's own speech
    // and close to where the transcript puts it (lines match VAD segments or share speech time)
    CHECK(std::fabs(t.start_s - with->tags[i].start_s) < 1.5);
    CHECK(t.agent == with->tags[i].agent);
  }
}

TEST_CASE("io::animate(scene path) in one call, init()/run() say what is wrong", "[gaze][io][api]") {
  using pipe_t = pipeline::pipeline<>;
  const std::string demo = std::string(S3GAZE_SOURCE_DIR) + "/examples/data/demo/";
  auto anim = io::animate(demo + "scene_mix.json");
  INFO((anim ? std::string() : anim.err().message()));
  REQUIRE(anim.ok());
  CHECK(anim->agents.size() == 2);
  CHECK(anim->frame_count == 906);
  CHECK_FALSE(io::animate(demo + "no_such_scene.json").ok());
  // The README's old snippet: a mixed job run without in.mode and in.speech.
  auto job = io::load_pipeline_job<pipe_t>(demo + "scene_mix.json");
  REQUIRE(job.ok());
  REQUIRE(job->mode == pipeline::audio_mode::mixed);
  auto p = std::make_unique<pipe_t>();
  pipeline::run_inputs in;
  in.fps = 30;
  REQUIRE(p->init(job->scene.scene, in) == status::ok);
  CHECK(std::string(p->problem()).empty());
  std::vector<span<const float>> one{span<const float>(job->tracks[0].data(), job->samples)};
  std::vector<pipeline::agent_frame> frames(p->frame_count(job->samples) * 2);
  auto r = p->run(span<const span<const float>>(one.data(), 1), frames);
  CHECK(r.st == status::invalid_argument);
  CHECK(std::string(p->problem()) ==
        "run(): expected 2 tracks, one per agent (run_inputs::mode is per_agent), got 1 (a mix needs in.mode = "
        "audio_mode::mixed and in.speech)");
  // mixed mode with two tracks
  in.mode = job->mode;
  in.speech = job->speech;
  REQUIRE(p->init(job->scene.scene, in) == status::ok);
  std::vector<span<const float>> two{one[0], one[0]};
  r = p->run(span<const span<const float>>(two.data(), 2), frames);
  CHECK(r.st == status::invalid_argument);
  CHECK(std::string(p->problem()) == "run(): expected 1 mixed track (run_inputs::mode is mixed), got 2");
  // a bad fps at init
  in.fps = 0;
  CHECK(p->init(job->scene.scene, in) == status::invalid_argument);
  CHECK(contains(p->problem(), "run_inputs::fps"));
  // and the mixed run as documented succeeds
  in.fps = 30;
  REQUIRE(p->init(job->scene.scene, in) == status::ok);
  r = p->run(span<const span<const float>>(one.data(), 1), frames);
  CHECK(r.st == status::ok);
  CHECK(r.frames == 906);
}
