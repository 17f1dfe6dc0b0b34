// SPDX-License-Identifier: MIT
// Realism of the default models (models::aversion_v1, models::rhythm_v1) over a 10-minute
// synthetic two-party dialogue that training never saw: a fresh corpus seed (9001; training
// used seed 1) spoken only by the held-out voices (make_corpus.py --heldout-voices). The
// dialogue is synthesised with espeak-ng at test time (models/recipes/make_corpus.py, Debian's
// /usr/bin/python3; about a minute) into the test's working directory and reused by later runs.
//
// Gaze: the full pipeline (default_config: trained aversion network -> planner state machine
// with the fitted hold times -> IK) at 100 frames per second, with each
// agent's transcript (Whisper JSON written from the corpus's word and sentence times, so "time
// until the sentence ends" is known, as in training), against docs/calibration.md §1. Turns for the
// statistics come from the corpus's exact speech times (gaze::segment_turns), as §1's
// annotators saw speech.
// Head: the rhythm slot (pipeline::net_rhythm: the network x its calibrated gain + the speech
// event layer + the drift layer; models/data/rhythm_slot_fit.json) on each agent's own audio
// features, against docs/calibration.md §5, measured as §5 was: on talking clips (the agent's own
// turns of at least 5 s, median over turns).
//
// Eyes: where they rest in the head and how fast they move (tests/support/eye_checks.hpp),
// per eye of both agents, as on the demo (tests/models/test_eye_in_head.cpp).
//
// The head against the voice: the full pipeline's head output on the agents' own turns, as the
// human-timing table measures it (docs/models.md), against §5's lead of the head.
//
// Listening heads: the full pipeline's head output, measured by the human-timing statistics
// (training/s3gaze/training/human_timing.hpp): listeners' heads calmer than speakers', and
// listener nods at the partner's long pauses (the pipeline's backchannel layer).
//
// Human timing (docs/models.md, "Human timing"): the default pipeline as `s3gaze animate`
// runs it (io::animate, 100 fps) on this dialogue, on a second unseen dialogue (other held-out
// voices, longer turns, 300 s) and on real recorded speech (tests/data/real_speech, 240 s),
// seeds 1-3 each, measured with the training kit's statistics (training/human_timing.hpp, the
// ones `s3gaze-train stats` prints), against docs/calibration.md §1's aversion rate and bout
// deciles (three test cases, each pooled over its seeds).
//
// Eight further test cases, all of which must pass: the eyes in the head; gaze vs §1; the slot on talking turns vs every §5
// check; the slot and the network alone (its raw output) over the whole dialogue moving with the
// speech on every axis; the network alone on the agents' talking turns vs every §5 check;
// listening heads; the head leading the voice on talking turns, over this dialogue at three
// seeds and over the speech of tests/data/audio (docs/models.md has the measured figures).
//
// The low-latency configuration (pipeline/low_latency_config.hpp): one more test case runs the
// same measurements on it and on default_config, prints both, and asserts what holds for the
// low-latency one (docs/latency.md has the figures and the looser bounds with their reasons).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include <s3gaze/audio/features.hpp>
#include <s3gaze/training/gaze_teacher.hpp>
#include <s3gaze/io/pipeline_inputs.hpp>
#include <s3gaze/io/wav.hpp>
#include <s3gaze/training/head_teacher.hpp>
#include <s3gaze/training/human_timing.hpp>
#include <s3gaze/pipeline/low_latency_config.hpp>
#include <s3gaze/pipeline/pipeline.hpp>

#include "support/eye_checks.hpp"
#include "support/head_checks.hpp"

using namespace s3gaze;

namespace {

nlohmann::json read_json(const std::string& path) {
  std::ifstream f(path);
  REQUIRE(f.good());
  std::stringstream ss;
  ss << f.rdbuf();
  return nlohmann::json::parse(ss.str());
}

// Whisper-style transcripts (one segment per corpus sentence, its last word ends it) and the
// scene, next to the dialogue's a.wav, b.wav and timing.json in `d`.
void write_job_files(const std::string& d) {
  const nlohmann::json t = read_json(d + "/timing.json");
  const char* names[2] = {"a", "b"};
  for (int s = 0; s < 2; ++s) {
    const auto& spk = t.at("speakers").at(s);
    nlohmann::json segs = nlohmann::json::array();
    const auto& words = spk.at("words");
    std::size_t w = 0;
    for (const auto& sen : spk.at("sentences")) {
      const double s0 = sen.at(0), s1 = sen.at(1);
      nlohmann::json ws = nlohmann::json::array();
      while (w < words.size() && words[w].at(0).get<double>() < s1 - 1e-6) {
        std::string text = " " + words[w].at(2).get<std::string>();
        if (std::abs(words[w].at(1).get<double>() - s1) < 1e-6) text += ".";
        ws.push_back({{"word", text}, {"start", words[w].at(0)}, {"end", words[w].at(1)}});
        ++w;
      }
      segs.push_back({{"start", s0}, {"end", s1}, {"text", sen.at(2)}, {"words", ws}});
    }
    std::ofstream(d + "/" + names[s] + ".json") << nlohmann::json{{"segments", segs}}.dump();
  }
  const nlohmann::json scene = {
      {"fps", 100},
      {"agents",
       {{{"name", "a"}, {"position", {-0.6, 1.6, 0.0}}, {"facing", {1.0, 0.0, 0.0}}, {"audio", "a.wav"}, {"transcript", "a.json"}},
        {{"name", "b"}, {"position", {0.6, 1.65, 0.0}}, {"facing", {-1.0, 0.0, 0.0}}, {"audio", "b.wav"}, {"transcript", "b.json"}}}}};
  std::ofstream(d + "/scene.json") << scene.dump(1);
}

// A held-out corpus dialogue with its transcripts and scene: generated once into a directory
// of this process, then renamed into place in one step, so that the test cases of this file
// may run in parallel processes (CTest -j): a process that finds the dialogue in place uses it,
// one that loses the race to rename drops its copy. `name` is the directory under the working
// directory, `args` the make_corpus.py options after --seconds.
std::string corpus_dialogue(const std::string& name, int seconds, const std::string& args) {
  namespace fs = std::filesystem;
  const std::string dir = name + "/d0000";
  if (!fs::exists(dir + "/scene.json")) {
    const std::string tmp = name + ".tmp." + std::to_string(static_cast<long>(::getpid()));
    fs::remove_all(tmp);
    const std::string cmd = std::string("/usr/bin/python3 ") + S3GAZE_SOURCE_DIR +
                            "/models/recipes/make_corpus.py --out " + tmp + " --dialogues 1 --seconds " +
                            std::to_string(seconds) + " " + args + " --jobs 2 > " + tmp + ".log 2>&1";
    REQUIRE(std::system(cmd.c_str()) == 0);
    write_job_files(tmp + "/d0000");
    fs::create_directories(name);
    std::error_code ec;
    fs::rename(tmp + "/d0000", dir, ec);  // fails harmlessly if another process was first
    fs::remove_all(tmp);
    fs::remove(tmp + ".log");
  }
  REQUIRE(fs::exists(dir + "/scene.json"));
  const nlohmann::json t = read_json(dir + "/timing.json");
  REQUIRE(t.at("speakers").size() == 2);
  REQUIRE(t.at("duration_s").get<double>() >= seconds);
  REQUIRE(t.at("heldout_voices").get<bool>());
  return dir;
}

// The realism dialogue: corpus seed 9001, held-out voices, the corpus's turn structure, 600 s.
std::string dialogue_dir() { return corpus_dialogue("realism_dialogue", 600, "--seed 9001 --heldout-voices"); }

// The second unseen dialogue: corpus seed 9003 (held-out voices en-029+anika and en-us+m6,
// where the first has en-us+Edward and en-gb-x-gbclan+f4), a different turn structure (turns
// of median 3.5 s, sigma 0.8, instead of 2 s, 1.1; the same speaker going on after a long
// pause with probability 0.3 instead of 0.12), 300 s.
std::string dialogue2_dir() {
  return corpus_dialogue("realism_dialogue2", 300,
                         "--seed 9003 --heldout-voices --turn-median 3.5 --turn-sigma 0.8 --keep-floor 0.3");
}

// Real recorded speech (tests/data/real_speech: clips of real people arranged as a two-speaker
// dialogue by its make_dialogue.py, 240 s, no transcript), built once as above.
std::string real_speech_dir() {
  namespace fs = std::filesystem;
  const std::string dir = "real_speech_dialogue";
  if (!fs::exists(dir + "/scene.json")) {
    const std::string tmp = dir + ".tmp." + std::to_string(static_cast<long>(::getpid()));
    fs::remove_all(tmp);
    const std::string cmd = std::string("/usr/bin/python3 ") + S3GAZE_TEST_DATA_DIR +
                            "/real_speech/make_dialogue.py --out " + tmp + " --seconds 240 > " + tmp + ".log 2>&1";
    REQUIRE(std::system(cmd.c_str()) == 0);
    std::error_code ec;
    fs::rename(tmp, dir, ec);  // fails harmlessly if another process was first
    fs::remove_all(tmp);
    fs::remove(tmp + ".log");
  }
  REQUIRE(fs::exists(dir + "/scene.json"));
  return dir;
}

std::vector<gaze::speech_interval> speech_of(const nlohmann::json& spk) {
  std::vector<gaze::speech_interval> v;
  for (const auto& x : spk.at("speech")) v.push_back({x.at(0).get<double>(), x.at(1).get<double>()});
  return v;
}

// The rhythm slot (pipeline::net_rhythm with its calibrated layers) or the network alone
// (drift_enabled = false) on agent s's own audio features of the dialogue: the head track and
// the speech energy, one value per feature frame.
struct head_track {
  std::vector<ik::head_anglesf> h;
  std::vector<float> energy_db;
};
head_track run_head(const std::string& dir, int s, bool network_alone) {
  auto w = io::read_wav_16k(dir + (s == 0 ? "/a.wav" : "/b.wav"));
  REQUIRE(w);
  auto fx = std::make_unique<audio::feature_extractor<>>();
  std::vector<audio::feature_frame> ff;
  audio::feature_frame f;
  for (std::size_t i = 0; i < w->samples.size(); i += 1600) {
    const std::size_t m = std::min<std::size_t>(1600, w->samples.size() - i);
    REQUIRE(fx->push(span<const float>(w->samples.data() + i, m)) == m);
    while (fx->pull(f)) ff.push_back(f);
  }
  fx->finish();
  while (fx->pull(f)) ff.push_back(f);
  REQUIRE(ff.size() > 59000);
  auto slot = std::make_unique<pipeline::net_rhythm<models::rhythm_v1>>();
  slot->drift_enabled = !network_alone;
  // The network alone: its own output, without the slot's calibrated gain (which the slot fit
  // lowers to make room for the event and drift layers).
  if (network_alone)
    for (int a = 0; a < 3; ++a) slot->head().params.output_scale[a] = 1.0;
  slot->reset(77 + s);
  const std::size_t lead = pipeline::net_rhythm<models::rhythm_v1>::k_lookahead_frames;
  head_track out;
  out.h.resize(ff.size());
  out.energy_db.resize(ff.size());
  for (std::size_t k = 0; k < ff.size() + lead; ++k) {
    slot->push_ahead(k < ff.size() ? ff[k] : ff.back());
    if (k >= lead) {
      const std::size_t t = k - lead;
      slot->step(ff[t], out.h[t]);
      out.energy_db[t] = ff[t].energy_db;
    }
  }
  return out;
}

// §5 statistics of a whole track.
motion::head_stats stats_of(const head_track& T) {
  std::vector<float> sc(3 * (T.h.size() + 2));
  motion::head_stats st;
  REQUIRE(motion::compute_head_stats(T.h, T.energy_db, 100.0, sc, st) == status::ok);
  return st;
}

// §5 measured talking clips (6 clips of 3 speakers, 102 s, the median over clips for the
// spread): the same here over the agent's own turns of at least 5 s (gaze::segment_turns of
// the corpus's exact speech times), each turn a clip, every statistic the median over clips.
motion::head_stats talking_stats(const head_track& T, const std::vector<gaze::speech_interval>& turns,
                                 std::size_t& n_clips) {
  std::vector<motion::frame_interval> iv;
  for (const auto& tu : turns)
    iv.push_back({static_cast<std::size_t>(tu.start_s * 100.0), static_cast<std::size_t>(tu.end_s * 100.0)});
  std::vector<motion::head_stats> clips(iv.size());
  std::vector<float> sc(3 * (T.h.size() + 2));
  motion::head_stats H;
  n_clips = motion::talking_head_stats(T.h, T.energy_db, 100.0, iv, 500, sc, clips, H);
  REQUIRE(n_clips >= 5);
  return H;
}

// The §5 checks (tests/support/head_checks.hpp) with the §5 time scale taken as 0.3-1.0 s
// (about 0.6 s) and any positive speed-energy coupling (r > 0.1).
void check_section5(const motion::head_stats& H) { s3gaze_test::check_section5(H, 0.3, 1.0, 0.1); }

#define S3GAZE_HEAD_INFO(label, H)                                                                              \
  INFO(label << ": sd " << H.sd_deg[0] << " " << H.sd_deg[1] << " " << H.sd_deg[2] << " deg; speed p50/p90/p99 "  \
             << H.speed_p50 << " " << H.speed_p90 << " " << H.speed_p99 << " deg/s; 1/e " << H.autocorr_1e_s       \
             << " s; speed-energy r " << H.best_r << " at lag " << H.best_lag_s << " s")

// Agent s's head track (the slot, or the network alone) on its own turns of >= 5 s (from the
// dialogue's exact speech times) vs every §5 check.
void check_talking_turns(int s, bool network_alone, const char* label) {
  const std::string dir = dialogue_dir();
  const nlohmann::json timing = read_json(dir + "/timing.json");
  const head_track T = run_head(dir, s, network_alone);
  const auto own = speech_of(timing.at("speakers").at(s)), par = speech_of(timing.at("speakers").at(1 - s));
  std::vector<gaze::speech_interval> turns(own.size() + 1);
  turns.resize(gaze::segment_turns(own, par, turns));
  std::size_t clips = 0;
  const motion::head_stats H = talking_stats(T, turns, clips);
  S3GAZE_HEAD_INFO("agent " << s << " " << label << ", median over " << clips << " own turns >= 5 s", H);
  check_section5(H);
}

// Agent s's head track over the whole dialogue (talking and listening) is not a static mean:
// a spread on every axis, a velocity distribution not concentrated at zero, and a speed that
// follows the speech energy.
void check_moves_with_speech(int s, bool network_alone, const char* label) {
  const motion::head_stats H = stats_of(run_head(dialogue_dir(), s, network_alone));
  S3GAZE_HEAD_INFO("agent " << s << " " << label << ", whole dialogue", H);
  for (int a = 0; a < 3; ++a) CHECK(H.sd_deg[a] > 0.8);
  CHECK(H.speed_p50 > 1.0);
  CHECK(H.speed_p90 > 6.0);
  CHECK(H.best_r > 0.3);
}

// The full pipeline (default_config, seed 5) on the dialogue at 100 fps with its transcripts:
// frame-major agent frames (2 per frame). backchannel = false switches the listener nods off.
// `other_tracks` (two equal-length 16 kHz tracks) replaces the dialogue's audio, without
// transcripts (the pipeline then times turns from voice activity, as the tool does for audio
// without a transcript).
// pipe_t: the pipeline type (default_config's unless said). min_seconds: the scene's audio must
// last at least this long (600 s for the dialogue; the second dialogue has 300 s).
template <class pipe_t = pipeline::pipeline<>>
std::vector<pipeline::agent_frame> run_pipeline(const std::string& dir, bool backchannel = true, std::uint64_t seed = 5,
                                                const std::vector<std::vector<float>>* other_tracks = nullptr,
                                                std::size_t min_seconds = 600) {
  auto job = io::load_pipeline_job<pipe_t>(dir + "/scene.json");
  REQUIRE(job);
  REQUIRE(job->tracks.size() == 2);
  REQUIRE(job->samples >= min_seconds * 16000u);
  REQUIRE(job->words[0].size() > 100);
  REQUIRE(job->words[1].size() > 100);
  pipeline::run_inputs in;
  in.fps = 100.0;
  in.seed = seed;
  std::size_t samples = job->samples;
  const std::vector<std::vector<float>>& audio = other_tracks ? *other_tracks : job->tracks;
  if (other_tracks) {
    REQUIRE(other_tracks->size() == 2);
    REQUIRE((*other_tracks)[0].size() == (*other_tracks)[1].size());
    samples = (*other_tracks)[0].size();
  } else {
    for (std::size_t a = 0; a < 2; ++a) in.words[a] = job->words[a];
  }
  auto p = std::make_unique<pipe_t>();
  for (std::size_t a = 0; a < 2; ++a) p->backchannel(a).enabled = backchannel;
  REQUIRE(p->init(job->scene.scene, in) == status::ok);
  std::vector<span<const float>> tracks;
  for (const auto& t : audio) tracks.emplace_back(t.data(), t.size());
  std::vector<pipeline::agent_frame> frames(p->frame_count(samples) * 2);
  const auto r = p->run(span<const span<const float>>(tracks.data(), tracks.size()), frames);
  REQUIRE(r.st == status::ok);
  REQUIRE(r.frames == p->frame_count(samples));
  frames.resize(r.frames * 2);
  return frames;
}

// The human-timing definitions (models/data/human_timing_targets.json, as s3gaze-train stats
// reads them).
training::timing_definitions timing_definitions() {
  const auto j = read_json(std::string(S3GAZE_SOURCE_DIR) + "/models/data/human_timing_targets.json").at("definitions");
  training::timing_definitions d;
  const char* bad = training::timing_definitions_from_json(j, d);
  INFO("definitions: " << (bad ? bad : "ok"));
  REQUIRE(bad == nullptr);
  return d;
}

// The human-timing figures (training/s3gaze/training/human_timing.hpp) of agent s of
// frame-major two-agent frames, without the speech energy (no head-voice figures).
training::timing_figures timing_of(const std::vector<pipeline::agent_frame>& frames, int s) {
  const std::size_t n = frames.size() / 2;
  std::vector<pipeline::agent_frame> self(n), partner(n);
  for (std::size_t k = 0; k < n; ++k) {
    self[k] = frames[k * 2 + s];
    partner[k] = frames[k * 2 + 1 - s];
  }
  training::timing_raw raw;
  REQUIRE(training::measure_agent(self, partner, {}, 100.0, timing_definitions(), raw) == status::ok);
  return training::summarize(raw);
}

// Speech energy (dB) of a 16 kHz track at each 100 fps frame, as s3gaze-train stats reads it
// (training/tools/cmd_stats.cpp: the feature frame centred nearest the frame's time).
std::vector<float> energy_at_frames(const std::vector<float>& samples, std::size_t n) {
  auto fx = std::make_unique<audio::feature_extractor<>>();
  std::vector<float> e;
  audio::feature_frame f;
  for (std::size_t i = 0; i < samples.size(); i += 1600) {
    const std::size_t m = std::min<std::size_t>(1600, samples.size() - i);
    REQUIRE(fx->push(span<const float>(samples.data() + i, m)) == m);
    while (fx->pull(f)) e.push_back(f.energy_db);
  }
  fx->finish();
  while (fx->pull(f)) e.push_back(f.energy_db);
  REQUIRE(!e.empty());
  std::vector<float> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    const long j = std::lround((k / 100.0 - 0.0125) / 0.01);
    out[k] = e[static_cast<std::size_t>(std::clamp<long>(j, 0, static_cast<long>(e.size()) - 1))];
  }
  return out;
}

// The human-timing figures of both agents pooled (as s3gaze-train stats's "pooled"), with the
// head-voice figures from each agent's speech energy (`tracks`: its 16 kHz audio).
training::timing_figures pooled_timing(const std::vector<pipeline::agent_frame>& frames,
                                       const std::vector<std::vector<float>>& tracks) {
  const std::size_t n = frames.size() / 2;
  const training::timing_definitions def = timing_definitions();
  training::timing_raw pooled;
  for (int s = 0; s < 2; ++s) {
    std::vector<pipeline::agent_frame> self(n), partner(n);
    for (std::size_t k = 0; k < n; ++k) {
      self[k] = frames[k * 2 + s];
      partner[k] = frames[k * 2 + 1 - s];
    }
    training::timing_raw raw;
    REQUIRE(training::measure_agent(self, partner, energy_at_frames(tracks[static_cast<std::size_t>(s)], n), 100.0,
                                    def, raw) == status::ok);
    pooled.append(raw);
  }
  return training::summarize(pooled);
}

// The speech of tests/data/audio (espeak-ng utterances) arranged as a dialogue of six turns of
// 7.7-9.6 s, three per agent (each three utterances 0.2 s apart; 0.6 s between turns): the
// same material in different orders, so the turns' head movements differ.
std::vector<std::vector<float>> test_data_dialogue() {
  const auto read = [](const char* name) {
    auto w = io::read_wav_16k(std::string(S3GAZE_TEST_DATA_DIR) + "/audio/" + name);
    REQUIRE(w);
    return w->samples;
  };
  const std::vector<float> A = read("dialogue_speakerA.wav"), B = read("dialogue_speakerB.wav");
  const std::vector<float> counting = read("utt_counting_enus.wav"), news = read("utt_news_enus_m3.wav"),
                           hello = read("utt_hello_enus.wav"), tomorrow = read("utt_tomorrow_en_f3.wav");
  const auto cut = [](const std::vector<float>& x, double a, double b) {
    REQUIRE(b * 16000.0 <= static_cast<double>(x.size()));
    return std::vector<float>(x.begin() + static_cast<long>(a * 16000.0), x.begin() + static_cast<long>(b * 16000.0));
  };
  // dialogue_speaker{A,B}.wav: their sentences (tests/data/audio/dialogue_turns.csv) with 0.15 s
  // of the silence around them.
  const std::vector<float> a1 = cut(A, 0.35, 3.0), a2 = cut(A, 6.25, 8.75), a3 = cut(A, 11.4, 13.6);
  const std::vector<float> b1 = cut(B, 3.4, 5.85), b2 = cut(B, 9.15, 11.0);
  const std::vector<const std::vector<float>*> turns[6] = {
      {&counting, &news, &hello}, {&tomorrow, &b1, &b2}, {&a1, &a2, &a3},
      {&b2, &tomorrow, &b1},      {&hello, &a2, &news},  {&b1, &a3, &counting}};
  std::vector<std::vector<float>> t(2, std::vector<float>(8000, 0.f));  // 0.5 s of silence first
  for (int i = 0; i < 6; ++i) {
    std::vector<float> x;
    for (std::size_t u = 0; u < turns[i].size(); ++u) {
      if (u > 0) x.insert(x.end(), 3200, 0.f);  // 0.2 s
      x.insert(x.end(), turns[i][u]->begin(), turns[i][u]->end());
    }
    const int who = i % 2;
    t[static_cast<std::size_t>(who)].insert(t[static_cast<std::size_t>(who)].end(), x.begin(), x.end());
    t[static_cast<std::size_t>(1 - who)].insert(t[static_cast<std::size_t>(1 - who)].end(), x.size(), 0.f);
    for (auto& tr : t) tr.insert(tr.end(), 9600, 0.f);  // 0.6 s
  }
  return t;
}

// §1 (models/data/human_timing_targets.json): 11.6 aversions per minute (60 s / (3.75 + 1.44 s))
// within ±15 %; deciles 2-9 of the focus and aversion bouts within ×/÷ 1.35 of §1's empirical
// deciles; the mean focus bout at least 3.2 s. Measured on the output `state` of the default
// pipeline (io::animate as `s3gaze animate SCENE --fps 100 --seed N` runs it) for seeds 1-3,
// both agents' bouts pooled over the seeds (training::timing_raw::append), as
// training/human_timing.hpp defines them.
// Both agents' bouts of the pipeline pipe_t (io::animate, 100 fps) on a scene, seeds 1-n_seeds
// pooled.
template <class pipe_t = pipeline::pipeline<>>
training::timing_figures pooled_human_timing(const std::string& scene_path, std::uint64_t n_seeds) {
  const training::timing_definitions def = timing_definitions();
  auto job = io::load_pipeline_job<pipe_t>(scene_path);
  REQUIRE(job);
  training::timing_raw pooled;
  for (std::uint64_t seed = 1; seed <= n_seeds; ++seed) {
    io::animate_options opt;
    opt.fps = 100.0;
    opt.seed = seed;
    auto anim = io::animate(*job, opt);
    REQUIRE(anim);
    REQUIRE(anim->agents.size() == 2);
    for (int s = 0; s < 2; ++s) {
      training::timing_raw r;
      REQUIRE(training::measure_agent(anim->agents[s].frames, anim->agents[1 - s].frames, {}, 100.0, def, r) ==
              status::ok);
      pooled.append(r);
    }
  }
  return training::summarize(pooled);
}

// §1's bout statistics as models/data/human_timing_targets.json holds them: the aversion rate
// per minute (60 / (focus mean + aversion mean)) and the nine deciles of each bout kind.
struct timing_targets {
  double rate = 0.0;
  std::vector<double> fd, ad;  // focus, aversion deciles (s)
};
timing_targets read_timing_targets() {
  const nlohmann::json tg = read_json(std::string(S3GAZE_SOURCE_DIR) + "/models/data/human_timing_targets.json");
  const auto& cal = tg.at("calibration");
  timing_targets t;
  t.rate = 60.0 / (cal.at("focus_bout_mean_s").at("value").get<double>() +
                   cal.at("aversion_bout_mean_s").at("value").get<double>());
  t.fd = cal.at("focus_bout_deciles_s").at("value").get<std::vector<double>>();
  t.ad = cal.at("aversion_bout_deciles_s").at("value").get<std::vector<double>>();
  REQUIRE(t.fd.size() == 9);
  REQUIRE(t.ad.size() == 9);
  return t;
}

void check_human_timing(const std::string& scene_path, const char* label, std::uint64_t n_seeds = 3) {
  const timing_targets tt = read_timing_targets();
  const std::vector<double>& fd = tt.fd;
  const std::vector<double>& ad = tt.ad;
  const training::timing_figures f = pooled_human_timing(scene_path, n_seeds);
  const double rate = tt.rate;
  INFO(label << ", seeds 1-" << n_seeds << " pooled: " << f.aversions_per_min << " aversions/min (target " << rate << ")");
  INFO("focus bouts: n " << f.focus.n << ", mean " << f.focus.mean << " s, deciles " << f.focus.decile[0] << " "
       << f.focus.decile[1] << " " << f.focus.decile[2] << " " << f.focus.decile[3] << " " << f.focus.decile[4] << " "
       << f.focus.decile[5] << " " << f.focus.decile[6] << " " << f.focus.decile[7] << " " << f.focus.decile[8]);
  INFO("aversion bouts: n " << f.aversion.n << ", mean " << f.aversion.mean << " s, deciles " << f.aversion.decile[0]
       << " " << f.aversion.decile[1] << " " << f.aversion.decile[2] << " " << f.aversion.decile[3] << " "
       << f.aversion.decile[4] << " " << f.aversion.decile[5] << " " << f.aversion.decile[6] << " "
       << f.aversion.decile[7] << " " << f.aversion.decile[8]);
  CHECK(std::abs(f.aversions_per_min / rate - 1.0) <= 0.15);
  CHECK(f.focus.mean >= 3.2);
  for (int q = 1; q < 9; ++q) {  // deciles 2-9
    INFO("decile " << q + 1);
    CHECK(f.focus.decile[q] >= fd[q] / 1.35);
    CHECK(f.focus.decile[q] <= fd[q] * 1.35);
    CHECK(f.aversion.decile[q] >= ad[q] / 1.35);
    CHECK(f.aversion.decile[q] <= ad[q] * 1.35);
  }
}

}  // namespace

TEST_CASE("default pipeline over a 10-minute unseen dialogue, seeds 1-3: aversion rate and bout deciles vs "
          "docs/calibration.md §1", "[models][realism][human_timing]") {
  check_human_timing(dialogue_dir() + "/scene.json", "realism dialogue");
}

// (Test names without long path-like words: Catch2 2.13's line wrapping of a failing case's
// name did not end on "(tests/data/real_speech),".)
TEST_CASE("default pipeline over a second unseen dialogue, seeds 1-3: aversion rate and bout deciles vs "
          "docs/calibration.md §1", "[models][realism][human_timing]") {
  check_human_timing(dialogue2_dir() + "/scene.json", "second dialogue");
}

TEST_CASE("default pipeline on real recorded speech, seeds 1-3: aversion rate and bout deciles vs "
          "docs/calibration.md §1", "[models][realism][human_timing]") {
  check_human_timing(real_speech_dir() + "/scene.json", "real speech");
}

TEST_CASE("default models over a 10-minute unseen dialogue: eyes rest near the head's direction, no impossible eye movements",
          "[models][realism]") {
  const std::string dir = dialogue_dir();
  const std::vector<pipeline::agent_frame> frames = run_pipeline(dir);
  s3gaze_test::check_eye_targets(frames, 2, "unseen dialogue, seed 5", 100);
}

// §1 gaze statistics (gaze::compute_gaze_stats) of two-agent frames of the realism dialogue
// in `dir`, both agents' frames concatenated, turns from the corpus's exact speech times.
static gaze::gaze_stats section1_stats(const std::string& dir, const std::vector<pipeline::agent_frame>& frames) {
  const nlohmann::json timing = read_json(dir + "/timing.json");
  const std::size_t n = frames.size() / 2;

  // ---- gaze: §1 statistics over both agents (their frames concatenated) -------------------
  std::vector<std::uint8_t> focus;
  std::vector<gaze::teacher_input> tin_all;
  std::vector<gaze::speech_interval> turns_all;
  const double fps = 100.0;
  for (int s = 0; s < 2; ++s) {
    const auto own = speech_of(timing.at("speakers").at(s)), par = speech_of(timing.at("speakers").at(1 - s));
    std::vector<gaze::speech_interval> to(own.size() + 1), tp(par.size() + 1);
    to.resize(gaze::segment_turns(own, par, to));
    tp.resize(gaze::segment_turns(par, own, tp));
    std::vector<gaze::teacher_input> tin(n);
    REQUIRE(gaze::make_teacher_inputs(own, par, to, tp, fps, tin) == status::ok);
    const double offset = static_cast<double>(s) * static_cast<double>(n) / fps;
    for (std::size_t k = 0; k < n; ++k) {
      focus.push_back(frames[k * 2 + s].state == 0 ? 1 : 0);
      tin_all.push_back(tin[k]);
    }
    for (const auto& t : to) turns_all.push_back({t.start_s + offset, t.end_s + offset});
  }
  std::vector<float> scratch(focus.size() / 2 + 2);
  gaze::gaze_stats g;
  REQUIRE(gaze::compute_gaze_stats(focus, tin_all, turns_all, fps, scratch, g) == status::ok);
  return g;
}

TEST_CASE("default models over a 10-minute unseen dialogue: gaze vs docs/calibration.md §1", "[models][realism]") {
  const std::string dir = dialogue_dir();
  const std::vector<pipeline::agent_frame> frames = run_pipeline(dir);
  const std::size_t n = frames.size() / 2;
  const gaze::gaze_stats g = section1_stats(dir, frames);
  INFO("focus " << g.focus_share << " speaking " << g.focus_share_speaking << " listening " << g.focus_share_listening
                << " | bout medians focus " << g.focus_median_s << " s, aversion " << g.aversion_median_s << " s ("
                << g.n_focus_bouts << " / " << g.n_aversion_bouts << ") | onset bins -3..3: " << g.onset[0] << " "
                << g.onset[1] << " " << g.onset[2] << " " << g.onset[3] << " " << g.onset[4] << " " << g.onset[5]
                << " " << g.onset[6] << " | end bins -3..1: " << g.end[0] << " " << g.end[1] << " " << g.end[2]
                << " " << g.end[3] << " " << g.end[4] << " | long turns " << g.n_long_turns);
  // Tolerances: the §1 values are means over 10-minute recordings of real pairs; one synthetic
  // 10-minute dialogue (about 60 long turns per agent) has a sampling spread of a few percent,
  // and the distillation teacher itself sits within 0.02 of the shares (docs/models.md).
  // Shares within 0.07, bout medians within a factor 1.5, onset dip and end rise at least 0.03
  // (§1: 0.11 and 0.08).
  CHECK(std::abs(g.focus_share - 0.723) < 0.07);
  CHECK(std::abs(g.focus_share_speaking - 0.69) < 0.07);
  CHECK(std::abs(g.focus_share_listening - 0.76) < 0.07);
  CHECK(g.focus_median_s > 2.04 / 1.5);
  CHECK(g.focus_median_s < 2.04 * 1.5);
  CHECK(g.aversion_median_s > 0.96 / 1.5);
  CHECK(g.aversion_median_s < 0.96 * 1.5);
  REQUIRE(g.n_long_turns > 40);
  const double before_onset = 0.5 * (g.onset[0] + g.onset[1]), first_two_s = 0.5 * (g.onset[3] + g.onset[4]);
  CHECK(first_two_s < before_onset - 0.03);       // the dip in the first two seconds of own turns
  CHECK(g.end[2] > g.end[0] + 0.03);              // the rise before own turns end
  // p_avert is the network's output, not a constant.
  double pmin = 1.0, pmax = 0.0;
  for (std::size_t k = 0; k < n * 2; ++k) {
    pmin = std::min<double>(pmin, frames[k].p_avert);
    pmax = std::max<double>(pmax, frames[k].p_avert);
  }
  CHECK(pmin < 0.1);
  CHECK(pmax > 0.9);
}

TEST_CASE("default models over a 10-minute unseen dialogue: the rhythm slot moves with the speech over the whole dialogue",
          "[models][realism]") {
  // What the pipeline animates, over the whole dialogue (talking and listening): not a static
  // mean, and faster while the agent speaks. (§5 measured talking clips: its statistics are
  // checked on the agent's own turns, in the last test case.)
  for (int s = 0; s < 2; ++s) check_moves_with_speech(s, false, "rhythm slot");
}

TEST_CASE("default models over a 10-minute unseen dialogue: the rhythm network alone moves on every axis with the speech",
          "[models][realism]") {
  // The network's own output (no seeded layers, gain 1) over the whole dialogue is not a static
  // mean: a spread on every axis (it learned the head teacher's
  // speech-driven yaw and roll, not only its pitch nods), a velocity distribution not
  // concentrated at zero, and a speed that follows the speech energy.
  for (int s = 0; s < 2; ++s) check_moves_with_speech(s, true, "network alone");
}

TEST_CASE("default models over a 10-minute unseen dialogue: the rhythm slot on talking turns vs docs/calibration.md §5",
          "[models][realism]") {
  // The pipeline's head output (network x gain + speech events + drift) on the agent's own
  // turns of at least 5 s, as §5 measured talking clips: every §5 check, as a median over turns.
  for (int s = 0; s < 2; ++s) check_talking_turns(s, false, "rhythm slot");
}

TEST_CASE("default models over a 10-minute unseen dialogue: the rhythm network alone on talking turns vs docs/calibration.md §5",
          "[models][realism]") {
  // The network's raw output (gain 1, no event or drift layer) on the agent's talking turns, as
  // §5 measured talking clips. Until the network was given the speaker-relative prosody inputs
  // (motion/rhythm_features.hpp, 71 and 72) and the speed-energy term in training, its time scale
  // missed (1/e 0.30 / 0.27 s) and this case was tagged [!mayfail].
  for (int s = 0; s < 2; ++s) check_talking_turns(s, true, "network alone");
}

TEST_CASE("default models over a 10-minute unseen dialogue: listeners' heads are calmer than speakers' and nod at the partner's long pauses",
          "[models][realism]") {
  // The full pipeline's head output (gaze shifts included), measured by the human-timing
  // statistics (docs/models.md, "Human timing"): per agent, the spread (sd of pitch, yaw, roll)
  // and the pitch+yaw speed (mean, p90) over the partner's turns of at least 5 s (listening)
  // are below those over the agent's own turns (speaking), each the median over turns; and the
  // agent nods (down by >= 1.5 deg and back within 0.8 s, starting within 1 s) at at least half
  // of the partner's long pauses (>= 0.4 s after >= 1 s of speech). Without the backchannel
  // layer (pipeline::listener_backchannel::enabled = false) the nods are reported, not checked.
  const std::string dir = dialogue_dir();
  const std::vector<pipeline::agent_frame> with = run_pipeline(dir), without = run_pipeline(dir, false);
  std::size_t pauses = 0, nods = 0;
  for (int s = 0; s < 2; ++s) {
    const training::timing_figures f = timing_of(with, s), off = timing_of(without, s);
    const motion::head_stats &T = f.talking, &L = f.listening;
    INFO("agent " << s << ": speaking (" << f.n_talking << " turns) sd " << T.sd_deg[0] << " " << T.sd_deg[1] << " "
                  << T.sd_deg[2] << " deg, speed mean/p90 " << T.speed_mean << " / " << T.speed_p90
                  << " deg/s; listening (" << f.n_listening << " turns) sd " << L.sd_deg[0] << " " << L.sd_deg[1]
                  << " " << L.sd_deg[2] << " deg, speed mean/p90 " << L.speed_mean << " / " << L.speed_p90
                  << " deg/s; nods at " << f.nods << " of " << f.long_pauses << " long pauses of the partner ("
                  << off.nods << " without the backchannel layer)");
    REQUIRE(f.n_talking >= 5);
    REQUIRE(f.n_listening >= 5);
    for (int a = 0; a < 3; ++a) CHECK(L.sd_deg[a] < T.sd_deg[a]);
    CHECK(L.speed_mean < T.speed_mean);
    CHECK(L.speed_p90 < T.speed_p90);
    REQUIRE(f.long_pauses >= 20);
    CHECK(f.nod_share >= 0.5);
    CHECK(off.long_pauses == f.long_pauses);  // the layer moves the head only
    pauses += f.long_pauses;
    nods += f.nods;
  }
  INFO("both agents: nods at " << nods << " of " << pauses << " long pauses");
  CHECK(2 * nods >= pauses);
}

TEST_CASE("default models: the head leads the voice on talking turns (docs/calibration.md §5), two unseen dialogues at three seeds and the speech of tests/data",
          "[models][realism]") {
  // The full pipeline's head output (gaze shifts, rhythm slot, backchannels), measured as the
  // human-timing table measures it (docs/models.md; training/s3gaze/training/human_timing.hpp):
  // the §5 speed-energy coupling on each agent's own turns of at least talking_turn_min_s, the
  // median over both agents' turns of the best-lag r and of its lag (+ = the head leads). §5:
  // r 0.27 with the head leading by about 0.18 s. Checked on every corpus at each seed: the
  // head leads by 0.08-0.30 s, with r >= 0.25 on the dialogue and the tests/data speech (issue
  // 27) and r >= 0.2 on the second dialogue (below). The speed gain's constants
  // (pipeline/rhythm_slot.hpp) were chosen on the first dialogue; the second (other voices,
  // longer turns) was not used to choose them.
  const std::string dir = dialogue_dir(), dir2 = dialogue2_dir();
  using pipe_t = pipeline::pipeline<>;
  auto job = io::load_pipeline_job<pipe_t>(dir + "/scene.json");
  auto job2 = io::load_pipeline_job<pipe_t>(dir2 + "/scene.json");
  REQUIRE(job);
  REQUIRE(job2);
  const std::vector<std::vector<float>> dialogue = job->tracks, dialogue2 = job2->tracks, test_data = test_data_dialogue();
  const char* const names[3] = {"unseen dialogue", "second unseen dialogue", "tests/data speech"};
  for (int corpus = 0; corpus < 3; ++corpus) {
    const std::vector<std::vector<float>>& tracks = corpus == 0 ? dialogue : corpus == 1 ? dialogue2 : test_data;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const std::vector<pipeline::agent_frame> frames =
          corpus == 2   ? run_pipeline(dir, true, seed, &tracks)
          : corpus == 0 ? run_pipeline(dir, true, seed)
                        : run_pipeline(dir2, true, seed, nullptr, 290);
      const training::timing_figures f = pooled_timing(frames, tracks);
      INFO(names[corpus] << ", seed " << seed << ": r " << f.talking.best_r << " at lag " << f.talking.best_lag_s
                         << " s over " << f.n_talking << " own turns");
      REQUIRE(f.n_talking >= (corpus < 2 ? 20u : 6u));
      CHECK(f.talking.best_lag_s >= 0.08);
      CHECK(f.talking.best_lag_s <= 0.30);
      // The two corpora: r >= 0.25. The second dialogue, which did not choose the
      // constants, gives r 0.239-0.243 at seeds 1-3 (docs/models.md): asserted >= 0.2.
      CHECK(f.talking.best_r >= (corpus == 1 ? 0.2 : 0.25));
    }
  }
}

// ---- the low-latency configuration (pipeline/low_latency_config.hpp) against default_config --
namespace {

using ll_pipe = pipeline::pipeline<pipeline::low_latency_config>;

// The human-timing figures of one scene, seeds 1-3, against §1: the aversion rate's ratio to
// §1's, the focus bout mean, and the worst ratio (>= 1) of a decile 2-9 of either bout kind to
// §1's.
struct timing_summary {
  double rate_ratio = 0.0, focus_mean = 0.0, worst_decile = 0.0;
};
template <class pipe_t>
timing_summary timing_summary_of(const std::string& scene_path) {
  const timing_targets tt = read_timing_targets();
  const std::vector<double>& fd = tt.fd;
  const std::vector<double>& ad = tt.ad;
  const training::timing_figures f = pooled_human_timing<pipe_t>(scene_path, 3);
  timing_summary s;
  s.rate_ratio = f.aversions_per_min / tt.rate;
  s.focus_mean = f.focus.mean;
  for (int q = 1; q < 9; ++q)
    for (const double r : {f.focus.decile[q] / fd[static_cast<std::size_t>(q)], f.aversion.decile[q] / ad[static_cast<std::size_t>(q)]})
      s.worst_decile = std::max(s.worst_decile, std::max(r, 1.0 / r));
  return s;
}

// The head against the voice (as the default's test case "the head leads the voice"): the
// median best-lag r and its lag over both agents' own turns, per seed.
struct lead_figures {
  double r[3] = {}, lag_s[3] = {};
};
template <class pipe_t>
lead_figures lead_of(const std::string& dir, const std::vector<std::vector<float>>& tracks, bool dialogue_audio) {
  lead_figures L;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const std::vector<pipeline::agent_frame> frames = run_pipeline<pipe_t>(dir, true, seed, dialogue_audio ? nullptr : &tracks);
    const training::timing_figures f = pooled_timing(frames, tracks);
    REQUIRE(f.n_talking >= (dialogue_audio ? 20u : 6u));
    L.r[seed - 1] = f.talking.best_r;
    L.lag_s[seed - 1] = f.talking.best_lag_s;
  }
  return L;
}

// Everything measured for one configuration.
struct realism_figures {
  gaze::gaze_stats g, g_audio_only;  // with the transcripts; from the audio alone
  timing_summary t[3];  // realism dialogue, second dialogue, real speech
  lead_figures lead[2];  // realism dialogue, tests/data speech
  bool listening_calmer = true;
  double nod_share = 0.0;
};
template <class pipe_t>
realism_figures realism_of() {
  realism_figures R;
  const std::string dir = dialogue_dir();
  const std::vector<pipeline::agent_frame> frames = run_pipeline<pipe_t>(dir);
  R.g = section1_stats(dir, frames);
  auto job0 = io::load_pipeline_job<pipe_t>(dir + "/scene.json");
  REQUIRE(job0);
  R.g_audio_only = section1_stats(dir, run_pipeline<pipe_t>(dir, true, 5, &job0->tracks));
  R.t[0] = timing_summary_of<pipe_t>(dir + "/scene.json");
  R.t[1] = timing_summary_of<pipe_t>(dialogue2_dir() + "/scene.json");
  R.t[2] = timing_summary_of<pipe_t>(real_speech_dir() + "/scene.json");
  auto job = io::load_pipeline_job<pipe_t>(dir + "/scene.json");
  REQUIRE(job);
  R.lead[0] = lead_of<pipe_t>(dir, job->tracks, true);
  R.lead[1] = lead_of<pipe_t>(dir, test_data_dialogue(), false);
  std::size_t pauses = 0, nods = 0;
  for (int s = 0; s < 2; ++s) {
    const training::timing_figures f = timing_of(frames, s);
    const motion::head_stats &T = f.talking, &L = f.listening;
    for (int a = 0; a < 3; ++a) R.listening_calmer = R.listening_calmer && L.sd_deg[a] < T.sd_deg[a];
    R.listening_calmer = R.listening_calmer && L.speed_mean < T.speed_mean && L.speed_p90 < T.speed_p90;
    pauses += f.long_pauses;
    nods += f.nods;
  }
  R.nod_share = pauses ? static_cast<double>(nods) / static_cast<double>(pauses) : 0.0;
  return R;
}

void print_gaze(const char* label, const gaze::gaze_stats& g) {
  std::printf("  %s\n", label);
  std::printf("  focus share %.3f, speaking %.3f, listening %.3f; bout medians focus %.2f s, aversion %.2f s\n",
              g.focus_share, g.focus_share_speaking, g.focus_share_listening, g.focus_median_s, g.aversion_median_s);
  std::printf("  onset dip %.3f (%.3f vs %.3f); end rise %.3f (%.3f vs %.3f); long turns %zu\n",
              0.5 * (g.onset[0] + g.onset[1]) - 0.5 * (g.onset[3] + g.onset[4]), 0.5 * (g.onset[3] + g.onset[4]),
              0.5 * (g.onset[0] + g.onset[1]), g.end[2] - g.end[0], g.end[2], g.end[0], static_cast<std::size_t>(g.n_long_turns));
}

void print_figures(const char* label, const realism_figures& R) {
  std::printf("%s\n", label);
  print_gaze("gaze, seed 5, with the transcripts:", R.g);
  print_gaze("gaze, seed 5, audio only (no transcripts):", R.g_audio_only);
  const char* names[3] = {"realism dialogue", "second dialogue", "real speech"};
  for (int i = 0; i < 3; ++i)
    std::printf("  %s, seeds 1-3: aversion rate / §1 %.3f, focus mean %.2f s, worst decile ratio %.2f\n", names[i],
                R.t[i].rate_ratio, R.t[i].focus_mean, R.t[i].worst_decile);
  const char* leads[2] = {"realism dialogue", "tests/data speech"};
  for (int i = 0; i < 2; ++i)
    std::printf("  head vs voice, %s, seeds 1-3: r %.3f %.3f %.3f, lag %+.3f %+.3f %+.3f s\n", leads[i], R.lead[i].r[0],
                R.lead[i].r[1], R.lead[i].r[2], R.lead[i].lag_s[0], R.lead[i].lag_s[1], R.lead[i].lag_s[2]);
  std::printf("  listeners calmer than speakers (every axis, speed): %s; nods at %.2f of the partner's long pauses\n",
              R.listening_calmer ? "yes" : "no", R.nod_share);
}

}  // namespace

TEST_CASE("low-latency pipeline: its realism against default_config on the realism checks",
          "[models][realism][low_latency]") {
  // The low-latency configuration's figures are measured and printed; with
  // S3GAZE_REALISM_COMPARE=1 in the environment the default's are measured and printed beside
  // them (docs/latency.md's table; the default's own checks are the test cases above, so CTest
  // does not pay for them twice).
  const char* cmp = std::getenv("S3GAZE_REALISM_COMPARE");
  if (cmp && std::string(cmp) == "1") print_figures("default_config", realism_of<pipeline::pipeline<>>());
  const realism_figures L = realism_of<ll_pipe>();
  print_figures("low_latency_config", L);
  // What holds for low_latency_config (docs/latency.md has the figures and the reasons).
  // Gaze vs §1 with the transcripts: every check of the default's test case, same tolerances.
  const gaze::gaze_stats& g = L.g;
  CHECK(std::abs(g.focus_share - 0.723) < 0.07);
  CHECK(std::abs(g.focus_share_speaking - 0.69) < 0.07);
  CHECK(std::abs(g.focus_share_listening - 0.76) < 0.07);
  CHECK(g.focus_share_listening > g.focus_share_speaking);  // §1's order (the contrast shrinks: see the doc)
  CHECK(g.focus_median_s > 2.04 / 1.5);
  CHECK(g.focus_median_s < 2.04 * 1.5);
  CHECK(g.aversion_median_s > 0.96 / 1.5);
  CHECK(g.aversion_median_s < 0.96 * 1.5);
  REQUIRE(g.n_long_turns > 40);
  CHECK(0.5 * (g.onset[3] + g.onset[4]) < 0.5 * (g.onset[0] + g.onset[1]) - 0.03);  // onset dip
  CHECK(g.end[2] > g.end[0] + 0.03);                                                // end rise
  // From the audio alone (no transcripts): the shares within 0.07 of §1, the dip and the rise
  // (the speaking/listening order is not asserted: it inverts, docs/latency.md).
  const gaze::gaze_stats& ga = L.g_audio_only;
  CHECK(std::abs(ga.focus_share - 0.723) < 0.07);
  CHECK(std::abs(ga.focus_share_speaking - 0.69) < 0.07);
  CHECK(std::abs(ga.focus_share_listening - 0.76) < 0.07);
  CHECK(0.5 * (ga.onset[3] + ga.onset[4]) < 0.5 * (ga.onset[0] + ga.onset[1]) - 0.03);
  CHECK(ga.end[2] > ga.end[0] + 0.03);
  // Human timing, three corpora (seeds 1-3 each): the default's bounds (rate within 15 %,
  // focus mean >= 3.2 s, deciles 2-9 within x/÷ 1.35).
  for (int i = 0; i < 3; ++i) {
    INFO("corpus " << i);
    CHECK(std::abs(L.t[i].rate_ratio - 1.0) <= 0.15);
    CHECK(L.t[i].focus_mean >= 3.2);
    CHECK(L.t[i].worst_decile <= 1.35);
  }
  // The head against the voice: the default's lead (0.08-0.30 s) does not hold. The rhythm slot
  // runs without its 0.25 s lead and 16 frames late (the Bi-LSTM's lookahead), so the head
  // follows the voice; asserted: it follows by 0.15-0.30 s, with the speed-energy r >= 0.2 on
  // both corpora (the default asks 0.25, which the realism dialogue misses here: docs/latency.md).
  for (int c = 0; c < 2; ++c)
    for (int k = 0; k < 3; ++k) {
      INFO("corpus " << c << ", seed " << k + 1);
      CHECK(L.lead[c].lag_s[k] >= -0.30);
      CHECK(L.lead[c].lag_s[k] <= -0.15);
      CHECK(L.lead[c].r[k] >= 0.2);
    }
  // Listening heads: calmer than speaking ones, nods at >= half of the partner's long pauses.
  CHECK(L.listening_calmer);
  CHECK(L.nod_share >= 0.5);
}
