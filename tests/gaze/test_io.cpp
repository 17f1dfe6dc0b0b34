// Scene / transcript / script readers and the script aligner.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "s3gaze/core/rng.hpp"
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
  // counts disagree: character share over concatenated speech time
  sp[0].vad = {{1.0, 2.0}, {5.0, 5.5}, {7.0, 7.5}};
  tags = io::align_script(*ps, sp);
  REQUIRE(tags.ok());
  const double total_chars = 4 + 4 + 6 + 5;  // "one " "two " "three " "four "
  const double f0 = 8.0 / total_chars, f1 = 14.0 / total_chars;  // of 2 s of speech
  auto at = [](double f) {
    double w = f * 2.0;
    if (w <= 1.0) return 1.0 + w;
    w -= 1.0;
    if (w <= 0.5) return 5.0 + w;
    return 7.0 + (w - 0.5);
  };
  REQUIRE((*tags)[0].start_s == Approx(at(f0)));
  REQUIRE((*tags)[0].end_s == Approx(at(f1)));
}
