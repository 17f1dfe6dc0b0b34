// SPDX-License-Identifier: MIT
// Audio files as users have them: WAVs written to a pipe (placeholder sizes), one speaker per
// channel of a stereo file, FLAC/MP3/Ogg Vorbis/Opus through libsndfile, the block reader, and
// the tool's disk-streaming path (io::animate_to_file) giving the bytes of the in-memory one.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "audio_test_util.hpp"
#include <s3gaze/io/animate_stream.hpp>
#include <s3gaze/io/audio_file.hpp>
#include <s3gaze/io/file.hpp>
#include <s3gaze/io/pipeline_inputs.hpp>
#include <s3gaze/pipeline/pipeline.hpp>

using namespace s3gaze;
namespace fs = std::filesystem;

namespace {

using pipe_t = pipeline::pipeline<>;

int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  if (rc == -1) return -1;
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void spit(const std::string& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary);
  f << s;
}

struct tmpdir {
  std::string path;
  explicit tmpdir(const char* tag) {
    path = (fs::temp_directory_path() / ("s3gaze_" + std::string(tag) + "_" + std::to_string(::getpid()))).string();
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~tmpdir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string operator/(const std::string& f) const { return path + "/" + f; }
};

// Reads a file through audio_reader in odd-sized blocks.
std::vector<float> read_blocks(const std::string& path, const io::wav_options& o, std::size_t block, std::string* note = nullptr) {
  io::audio_reader r;
  auto op = r.open(path, o);
  INFO((op ? std::string() : op.err().message()));
  REQUIRE(op.ok());
  if (note) *note = r.note();
  std::vector<float> out, b(block);
  while (true) {
    auto n = r.read(b.data(), b.size());
    REQUIRE(n.ok());
    if (*n == 0) break;
    out.insert(out.end(), b.begin(), b.begin() + static_cast<std::ptrdiff_t>(*n));
  }
  CHECK(out.size() == r.frames());
  return out;
}

// A two-agent scene over the shipped 14 s dialogue; `agent_a`/`agent_b` are the JSON members
// after "name" of each agent (audio, channel...).
std::string scene_json(const std::string& agent_a, const std::string& agent_b) {
  return "{\"fps\": 30, \"agents\": [\n"
         " {\"name\": \"alice\", \"position\": [-0.6, 1.6, 0], \"facing\": [1, 0, 0], " + agent_a + "},\n"
         " {\"name\": \"bob\", \"position\": [0.6, 1.7, 0], \"facing\": [-1, 0, 0], " + agent_b + "}],\n"
         " \"hotspots\": [{\"name\": \"poster\", \"keys\": [{\"t\": 0, \"position\": [0, 1.9, 2.2], \"salience\": 0.6}]},\n"
         "   {\"name\": \"passerby\", \"keys\": [{\"t\": 0, \"position\": [2.5, 1.7, -2.5], \"salience\": 0.2},\n"
         "     {\"t\": 10, \"position\": [2.5, 1.7, 2.5], \"salience\": 0.4}]}]}\n";
}

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

}  // namespace

TEST_CASE("WAV from a pipe: placeholder sizes are read to the end of the file", "[audio][wav][pipe]") {
  // pipe_ffmpeg.wav / pipe_sox.wav: `ffmpeg ... -f wav - | cat` and `sox ... -t wav - | cat`
  // of the first 0.8 s of utt_hello_enus.wav (tests/data/audio/make_pipe_wavs.sh).
  const auto ref = audio_test::load_wav("utt_hello_enus.wav");
  REQUIRE(ref.size() > 12800);
  struct pipe_file {
    const char* name;
    const char* placeholder;
  };
  for (const pipe_file p : {pipe_file{"pipe_ffmpeg.wav", "0xFFFFFFFF"}, pipe_file{"pipe_sox.wav", "0x7FFFF000"}}) {
    INFO(p.name);
    const std::string path = audio_test::data(p.name);
    const std::string bytes = slurp(path);
    REQUIRE(bytes.size() > 25000);
    auto w = io::parse_wav(bytes, path);
    INFO((w ? std::string() : w.err().message()));
    REQUIRE(w.ok());
    CHECK(w->samples.size() == 12800);
    CHECK(std::equal(w->samples.begin(), w->samples.end(), ref.begin()));
    INFO(w->note);
    CHECK(w->note.find(p.placeholder) != std::string::npos);
    CHECK(w->note.find("placeholder") != std::string::npos);
    CHECK(w->note.find(path) == 0);
    // The block reader reads the same samples and says the same.
    std::string note;
    const auto b = read_blocks(path, {}, 1000, &note);
    CHECK(b == w->samples);
    CHECK(note == w->note);
  }
  // A data size of 0 (writers that fill in neither size) with samples following: the same.
  // No tool at hand writes it, so the ffmpeg file's sizes are set to 0 here.
  {
    std::string bytes = slurp(audio_test::data("pipe_ffmpeg.wav"));
    const std::size_t d = bytes.find("data");
    REQUIRE(d != std::string::npos);
    std::memset(&bytes[4], 0, 4);
    std::memset(&bytes[d + 4], 0, 4);
    auto w = io::parse_wav(bytes, "zero.wav");
    REQUIRE(w.ok());
    CHECK(w->samples.size() == 12800);
    CHECK(w->note.find("0x00000000") != std::string::npos);
  }
  // A regular file that really is truncated (its sizes are real) is still an error.
  {
    const std::string bytes = slurp(audio_test::data("utt_hello_enus.wav"));
    REQUIRE(bytes.size() > 1000);
    const std::string cut = bytes.substr(0, bytes.size() / 2);
    auto w = io::parse_wav(cut, "cut.wav");
    REQUIRE_FALSE(w.ok());
    CHECK(w.err().message().find("cut.wav: data chunk at byte") == 0);
    CHECK(w.err().problem.find("truncated") != std::string::npos);
    tmpdir t("pipe");
    spit(t / "cut.wav", cut);
    io::audio_reader r;
    auto o = r.open(t / "cut.wav");
    REQUIRE_FALSE(o.ok());
    CHECK(o.err().problem.find("data chunk longer than the file") != std::string::npos);
  }
}

#ifdef S3GAZE_TOOL_PATH  // native builds with the tool (not the aarch64 cross build)
TEST_CASE("WAV from a pipe through the tool: a note on stderr, exit 0", "[audio][wav][pipe][tool]") {
  tmpdir t("pipe_tool");
  // Two agents, both the 0.8 s pipe files (same length, 12800 samples).
  spit(t / "scene.json", scene_json("\"audio\": " + quoted(audio_test::data("pipe_ffmpeg.wav")),
                                    "\"audio\": " + quoted(audio_test::data("pipe_sox.wav"))));
  const std::string cmd = std::string(S3GAZE_TOOL_PATH) + " animate '" + (t / "scene.json") + "' -o '" + (t / "o.csv") +
                          "' -q 2> '" + (t / "err.txt") + "'";
  REQUIRE(sh(cmd) == 0);
  const std::string err = slurp(t / "err.txt");
  INFO(err);
  CHECK(err.find("s3gaze: note: ") != std::string::npos);
  CHECK(err.find("pipe_ffmpeg.wav") != std::string::npos);
  CHECK(err.find("pipe_sox.wav") != std::string::npos);
  CHECK(fs::file_size(t / "o.csv") > 1000);
}

#endif

TEST_CASE("Block reader: WAV blocks equal parse_wav, the 16 kHz reader equals read_wav_16k", "[audio][wav][reader]") {
  const std::string a = audio_test::data("dialogue_speakerA.wav");
  auto whole = io::read_wav(a);
  REQUIRE(whole.ok());
  REQUIRE(whole->samples.size() > 200000);
  for (std::size_t block : {std::size_t(1), std::size_t(997), std::size_t(65536)}) {
    if (block == 1) {
      // One frame at a time over the first 5000 frames only (keeps the test fast).
      io::audio_reader r;
      REQUIRE(r.open(a).ok());
      float v = 0;
      bool same = true;
      for (std::size_t i = 0; i < 5000; ++i) {
        auto n = r.read(&v, 1);
        REQUIRE(n.ok());
        REQUIRE(*n == 1);
        same = same && v == whole->samples[i];
      }
      CHECK(same);
      continue;
    }
    CHECK(read_blocks(a, {}, block) == whole->samples);
  }
  // Resampled: sox makes 44.1 kHz 16-bit stereo and 22.05 kHz float copies.
  REQUIRE(sh("sox --version > /dev/null 2>&1") == 0);
  tmpdir t("reader");
  REQUIRE(sh("sox -D '" + a + "' -c 2 -b 16 '" + (t / "a44.wav") + "' rate 44100 2>/dev/null") == 0);
  REQUIRE(sh("sox -D '" + a + "' -e floating-point -b 32 '" + (t / "a22.wav") + "' rate 22050 2>/dev/null") == 0);
  for (const char* f : {"a44.wav", "a22.wav"}) {
    INFO(f);
    auto ref = io::read_wav_16k(t / f);
    REQUIRE(ref.ok());
    auto got = io::read_audio_16k(t / f);
    REQUIRE(got.ok());
    REQUIRE(got->samples.size() == ref->samples.size());
    CHECK(std::memcmp(got->samples.data(), ref->samples.data(), ref->samples.size() * sizeof(float)) == 0);
    io::audio_reader_16k r;
    REQUIRE(r.open(t / f).ok());
    CHECK(r.samples() == ref->samples.size());
  }
  // One channel of a stereo file.
  REQUIRE(sh("sox -M '" + a + "' '" + audio_test::data("dialogue_speakerB.wav") + "' '" + (t / "ab.wav") + "'") == 0);
  io::wav_options c1;
  c1.channel = 1;
  const auto b = io::read_wav(audio_test::data("dialogue_speakerB.wav"));
  REQUIRE(b.ok());
  CHECK(read_blocks(t / "ab.wav", c1, 4096) == b->samples);
  io::wav_options c2;
  c2.channel = 2;
  io::audio_reader r;
  auto o = r.open(t / "ab.wav", c2);
  REQUIRE_FALSE(o.ok());
  CHECK(o.err().problem == "channel 2 requested, file has 2");
}

#ifdef S3GAZE_TOOL_PATH  // native builds with the tool and libsndfile (not the aarch64 cross build)
TEST_CASE("One speaker per channel: agent 'channel' picks it from a stereo file", "[audio][channel][tool]") {
  REQUIRE(sh("sox --version > /dev/null 2>&1") == 0);
  tmpdir t("channel");
  const std::string a = audio_test::data("dialogue_speakerA.wav"), b = audio_test::data("dialogue_speakerB.wav");
  REQUIRE(sh("sox -M '" + a + "' '" + b + "' '" + (t / "both.wav") + "'") == 0);
  spit(t / "separate.json", scene_json("\"audio\": " + quoted(a), "\"audio\": " + quoted(b)));
  spit(t / "stereo.json", scene_json("\"audio\": \"both.wav\", \"channel\": 0", "\"audio\": \"both.wav\", \"channel\": 1"));
  const std::string tool = S3GAZE_TOOL_PATH;
  REQUIRE(sh(tool + " animate '" + (t / "separate.json") + "' -o '" + (t / "sep.csv") + "' -q") == 0);
  REQUIRE(sh(tool + " animate '" + (t / "stereo.json") + "' -o '" + (t / "st.csv") + "' -q") == 0);
  const std::string sep = slurp(t / "sep.csv"), st = slurp(t / "st.csv");
  REQUIRE(sep.size() > 10000);
  CHECK(sep == st);  // CSV has no audio paths: the same voices give the same bytes
  // Without 'channel' the two agents would hear the average of both voices: different output.
  spit(t / "mono.json", scene_json("\"audio\": \"both.wav\"", "\"audio\": \"both.wav\""));
  REQUIRE(sh(tool + " animate '" + (t / "mono.json") + "' -o '" + (t / "mono.csv") + "' -q") == 0);
  CHECK(slurp(t / "mono.csv") != sep);
  // Bad channels: exit 2 with the file and the problem.
  spit(t / "c2.json", scene_json("\"audio\": \"both.wav\", \"channel\": 2", "\"audio\": \"both.wav\", \"channel\": 1"));
  REQUIRE(sh(tool + " animate '" + (t / "c2.json") + "' -o '" + (t / "x.csv") + "' 2> '" + (t / "err.txt") + "'") == 2);
  CHECK(slurp(t / "err.txt").find("both.wav: channel 2 requested, file has 2") != std::string::npos);
  CHECK_FALSE(fs::exists(t / "x.csv"));
  for (const char* bad : {"-1", "1.5", "\"1\""}) {
    INFO(bad);
    spit(t / "cb.json", scene_json("\"audio\": \"both.wav\", \"channel\": " + std::string(bad), "\"audio\": \"both.wav\""));
    auto j = io::load_pipeline_job<pipe_t>(t / "cb.json");
    REQUIRE_FALSE(j.ok());
    CHECK(j.err().where == "/agents/0/channel");
  }
}

namespace {

// Per-format comparison of a pipeline run against the WAV run.
struct run_diff {
  std::size_t frames = 0, state_diff = 0, speech_diff = 0;
  double max_head_deg = 0, max_eye_deg = 0, p99_head_deg = 0;
  // over the frames where both runs look at the same target in focus
  std::size_t focus_frames = 0;
  double focus_head_p50_deg = 0, focus_eye_p50_deg = 0;
  double averted_share_diff = 0;  // largest |share of averted frames - the WAV's| of an agent
  std::size_t speech_run_count_diff = 0;
  std::size_t max_speech_edge_shift = 0;  // frames, speech-run edges matched in order
  std::size_t state_run_count_diff = 0;   // largest |number of state changes - the WAV's| of an agent
  std::size_t max_state_edge_shift = 0;   // frames, state changes matched in order
};

io::animation run_scene(const std::string& scene) {
  io::pipeline_load_options lo;
  lo.pad_tracks = true;
  auto job = io::load_pipeline_job<pipe_t>(scene, lo);
  INFO((job ? std::string() : job.err().message()));
  REQUIRE(job.ok());
  auto a = io::animate(*job, {});
  REQUIRE(a.ok());
  return *a;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Two runs' change frames (a field's edges, in order) matched one to one: raises `count_diff`
// to |number of edges - the WAV's| and `max_shift` to the largest shift of a matched edge.
void match_edges(const std::vector<std::size_t>& ref, const std::vector<std::size_t>& got, std::size_t& count_diff,
                 std::size_t& max_shift) {
  const auto absdiff = [](std::size_t a, std::size_t b) { return a > b ? a - b : b - a; };
  count_diff = std::max(count_diff, absdiff(ref.size(), got.size()));
  for (std::size_t j = 0; j < std::min(ref.size(), got.size()); ++j) max_shift = std::max(max_shift, absdiff(ref[j], got[j]));
}

run_diff compare(const io::animation& ref, const io::animation& got) {
  run_diff d;
  const double deg = 57.29577951308232;
  std::vector<double> head, fh, fe;
  for (std::size_t i = 0; i < ref.agents.size(); ++i) {
    const std::size_t n = std::min(ref.agents[i].frames.size(), got.agents[i].frames.size());
    std::size_t av_ref = 0, av_got = 0;
    std::vector<std::size_t> edges_ref, edges_got, sedges_ref, sedges_got;
    for (std::size_t k = 0; k < n; ++k) {
      const auto& x = ref.agents[i].frames[k];
      const auto& y = got.agents[i].frames[k];
      ++d.frames;
      d.state_diff += x.state != y.state;
      d.speech_diff += x.speech != y.speech;
      av_ref += x.state != 0;
      av_got += y.state != 0;
      if (k > 0 && x.speech != ref.agents[i].frames[k - 1].speech) edges_ref.push_back(k);
      if (k > 0 && y.speech != got.agents[i].frames[k - 1].speech) edges_got.push_back(k);
      if (k > 0 && x.state != ref.agents[i].frames[k - 1].state) sedges_ref.push_back(k);
      if (k > 0 && y.state != got.agents[i].frames[k - 1].state) sedges_got.push_back(k);
      double h = 0, e = 0;
      for (int j = 0; j < 3; ++j) h = std::max(h, std::abs(double(x.head[j]) - y.head[j]) * deg);
      for (int j = 0; j < 2; ++j) e = std::max({e, std::abs(double(x.eye_left[j]) - y.eye_left[j]) * deg,
                                                std::abs(double(x.eye_right[j]) - y.eye_right[j]) * deg});
      head.push_back(h);
      d.max_head_deg = std::max(d.max_head_deg, h);
      d.max_eye_deg = std::max(d.max_eye_deg, e);
      if (x.state == 0 && y.state == 0 && x.target == y.target) {
        fh.push_back(h);
        fe.push_back(e);
      }
    }
    if (n > 0)
      d.averted_share_diff = std::max(d.averted_share_diff, std::abs(double(av_ref) - double(av_got)) / double(n));
    match_edges(edges_ref, edges_got, d.speech_run_count_diff, d.max_speech_edge_shift);
    match_edges(sedges_ref, sedges_got, d.state_run_count_diff, d.max_state_edge_shift);
  }
  std::sort(head.begin(), head.end());
  if (!head.empty()) d.p99_head_deg = head[head.size() * 99 / 100];
  d.focus_frames = fh.size();
  d.focus_head_p50_deg = median(fh);
  d.focus_eye_p50_deg = median(fe);
  return d;
}

// Decoded samples against the WAV's: the lag (-max_lag..max_lag) of the largest normalised
// cross-correlation over the loudest 2 s of the WAV, and the signal-to-error ratio over the
// whole track at lag 0, dB.
void alignment(const std::vector<float>& ref, const std::vector<float>& got, int max_lag, int& best_lag, double& snr_db) {
  const std::size_t n = std::min(ref.size(), got.size());
  const std::size_t win = 32000, lag = static_cast<std::size_t>(max_lag);
  REQUIRE(n > win + 2 * lag);
  std::size_t from = lag;
  double loudest = -1;
  for (std::size_t s0 = lag; s0 + win + lag <= n; s0 += 8000) {
    double en = 0;
    for (std::size_t i = s0; i < s0 + win; ++i) en += double(ref[i]) * ref[i];
    if (en > loudest) {
      loudest = en;
      from = s0;
    }
  }
  double best = -2.0;
  best_lag = 0;
  for (int l = -max_lag; l <= max_lag; ++l) {
    double xy = 0, xx = 0, yy = 0;
    for (std::size_t i = from; i < from + win; ++i) {
      const double x = ref[i], y = got[static_cast<std::size_t>(static_cast<long>(i) + l)];
      xy += x * y;
      xx += x * x;
      yy += y * y;
    }
    const double c = xy / std::sqrt(xx * yy + 1e-300);
    if (c > best) {
      best = c;
      best_lag = l;
    }
  }
  double s = 0, e = 0;
  for (std::size_t i = 0; i < n; ++i) {
    s += double(ref[i]) * ref[i];
    e += (double(got[i]) - ref[i]) * (double(got[i]) - ref[i]);
  }
  snr_db = e > 0 ? 10.0 * std::log10(s / e) : 1e9;
}

}  // namespace

TEST_CASE("FLAC, MP3, Ogg Vorbis and Opus (libsndfile) animate like the WAV", "[audio][codec][sndfile]") {
  if (!io::k_has_sndfile) FAIL("this build has no libsndfile (apt-get install libsndfile1-dev, then reconfigure)");
  REQUIRE(sh("ffmpeg -version > /dev/null 2>&1") == 0);
  tmpdir t("codec");
  const std::string a = audio_test::data("dialogue_speakerA.wav"), b = audio_test::data("dialogue_speakerB.wav");
  spit(t / "wav.json", scene_json("\"audio\": " + quoted(a), "\"audio\": " + quoted(b)));
  const io::animation ref = run_scene(t / "wav.json");
  REQUIRE(ref.frame_count > 400);
  struct codec {
    const char* ext;
    const char* args;  // ffmpeg encoder arguments
    const char* format;  // what sniff_audio_format says
    bool lossless;
  };
  const codec codecs[] = {
      {"flac", "-c:a flac", "FLAC", true},
      {"mp3", "-c:a libmp3lame -b:a 64k", "MP3", false},
      {"ogg", "-c:a libvorbis -q:a 4", "Ogg Vorbis", false},
      {"opus", "-c:a libopus -b:a 48k", "Ogg Opus", false},
  };
  for (const codec& c : codecs) {
    INFO(c.format);
    for (const char* who : {"A", "B"}) {
      const std::string src = who[0] == 'A' ? a : b;
      const std::string out = t / (std::string(who) + "." + c.ext);
      REQUIRE(sh("ffmpeg -v error -y -i '" + src + "' " + c.args + " '" + out + "'") == 0);
      io::audio_reader r;
      REQUIRE(r.open(out).ok());
      CHECK(r.format() == c.format);
      // Decoded at 16 kHz, the samples line up with the WAV's (no codec delay or padding
      // left at the start: the cross-correlation peaks at lag 0) and differ by the codec's
      // coding error only.
      const auto w = io::read_wav_16k(src);
      const auto d = io::read_audio_16k(out);
      REQUIRE(w.ok());
      REQUIRE(d.ok());
      int lag = 0;
      double snr = 0;
      alignment(w->samples, d->samples, 1200, lag, snr);  // codec delays: MP3 1105, Opus 104 samples at 16 kHz
      INFO(who << ": lag " << lag << " samples, SNR " << snr << " dB");
      CHECK(lag == 0);
      if (c.lossless) CHECK(d->samples == w->samples);
      else CHECK(snr > 18.0);  // measured 20.4-24.7 dB at these rates
    }
    const std::string scene = t / (std::string(c.ext) + ".json");
    spit(scene, scene_json("\"audio\": \"A." + std::string(c.ext) + "\"", "\"audio\": \"B." + std::string(c.ext) + "\""));
    const io::animation got = run_scene(scene);
    const run_diff d = compare(ref, got);
    INFO("frames " << d.frames << " (WAV " << ref.frame_count * 2 << "), state differs " << d.state_diff
                   << ", averted share differs by up to " << d.averted_share_diff << ", speech-run edges moved up to "
                   << d.max_speech_edge_shift << " frames, head max " << d.max_head_deg << " p99 " << d.p99_head_deg
                   << " deg, eyes max " << d.max_eye_deg << " deg; in " << d.focus_frames
                   << " frames of the same focus target head median " << d.focus_head_p50_deg << " eyes median "
                   << d.focus_eye_p50_deg << " deg");
    // Lengths: within 2 frames of the WAV's (codec padding; the shorter track is padded).
    CHECK(got.frame_count + 2 >= ref.frame_count);
    CHECK(got.frame_count <= ref.frame_count + 2);
    if (c.lossless) {
      CHECK(d.state_diff == 0);
      CHECK(d.max_head_deg == 0.0);
      CHECK(d.max_eye_deg == 0.0);
    } else {
      // Lossy: the same voice activity (the same speech runs, each edge within 2 frames) and
      // the same states: the same state changes in the same order, each within 1.5 s of the
      // WAV's, and at least 90 % of frames in the WAV's state. The coding error (20-25 dB SNR;
      // Opus also fills the shipped speech's digital silence with a 1-2 LSB noise floor) moves
      // the aversion network's p a little; the hold state machine's bouts are drawn holds that p
      // may end only within [cue_fraction, 1] of them, so a moved p moves a bout's end within
      // that span and no bout is added or lost. Measured: no state change more or fewer, moved
      // by 23-36 frames (0.8-1.2 s) at most, 95.4-96.3 % of frames in the WAV's state; where
      // both runs look at the same focus target (61 % of frames) the head and eyes agree within
      // 0.21 deg (median); elsewhere they part with the states.
      CHECK(d.speech_run_count_diff == 0);
      CHECK(d.max_speech_edge_shift <= 2);
      CHECK(d.speech_diff * 100 <= d.frames);
      CHECK(d.state_run_count_diff == 0);
      CHECK(d.max_state_edge_shift <= 45);  // 1.5 s at 30 fps
      CHECK(d.state_diff * 100 <= d.frames * 10);  // at least 90 % of frames in the WAV's state
      CHECK(d.averted_share_diff <= 0.05);
      CHECK(d.focus_frames * 10 >= d.frames * 5);
      CHECK(d.focus_head_p50_deg <= 0.5);
      CHECK(d.focus_eye_p50_deg <= 0.5);
    }
    WARN(c.format << ": state changes " << d.state_run_count_diff << " more or fewer, moved up to " << d.max_state_edge_shift
                  << " frames; state differs in " << d.state_diff << " of " << d.frames << " frames (averted share by up to "
                  << d.averted_share_diff << "), speech in " << d.speech_diff << " (edges moved up to "
                  << d.max_speech_edge_shift << " frames), head max " << d.max_head_deg << " p99 " << d.p99_head_deg
                  << " deg, eyes max " << d.max_eye_deg << " deg; same focus target in " << d.focus_frames
                  << " frames: head median " << d.focus_head_p50_deg << ", eyes median " << d.focus_eye_p50_deg << " deg");
  }
}

#endif

TEST_CASE("A format this build cannot read names itself and how to convert it", "[audio][codec]") {
  // sniff_audio_format on the magic bytes of each container.
  auto sniff = [](const std::string& s) {
    return io::sniff_audio_format(reinterpret_cast<const unsigned char*>(s.data()), s.size());
  };
  CHECK(sniff("fLaC\0\0\0\"") == "FLAC");
  CHECK(sniff("ID3\x04") == "MP3");
  CHECK(sniff(std::string("\xFF\xFB\x90\x00", 4)) == "MP3");
  CHECK(sniff(std::string("FORM\0\0\0\0AIFF", 12)) == "AIFF");
  CHECK(sniff(std::string("\0\0\0\x20" "ftypM4A ", 12)) == "MP4/M4A (AAC)");
  CHECK(sniff("hello world") == "");
  const std::string opus_page = std::string("OggS") + std::string(22, '\0') + std::string(1, '\x01') + "\x13" + "OpusHead";
  CHECK(sniff(opus_page) == "Ogg Opus");
  const std::string hint = io::audio_convert_hint("dir/a.opus", "Ogg Opus");
  CHECK(hint == "convert it to WAV: ffmpeg -i 'dir/a.opus' 'dir/a.wav'");
  CHECK(io::audio_convert_hint("x.flac", "FLAC").find("sox 'x.flac' 'x.wav'") != std::string::npos);
#if defined(S3GAZE_NOSNDFILE_PROBE)
  // A build without libsndfile (tests/support/nosndfile_probe.cpp: the same reader compiled
  // without S3GAZE_HAS_SNDFILE) refuses a FLAC file with that message, exit 2.
  REQUIRE(sh("ffmpeg -version > /dev/null 2>&1") == 0);
  tmpdir t("nosnd");
  REQUIRE(sh("ffmpeg -v error -y -i '" + audio_test::data("utt_hello_enus.wav") + "' '" + (t / "h.flac") + "'") == 0);
  REQUIRE(sh(std::string(S3GAZE_NOSNDFILE_PROBE) + " '" + (t / "h.flac") + "' 2> '" + (t / "err.txt") + "'") == 2);
  const std::string err = slurp(t / "err.txt");
  INFO(err);
  CHECK(err.find(t / "h.flac") == 0);
  CHECK(err.find("this looks like FLAC") != std::string::npos);
  CHECK(err.find("sox '" + (t / "h.flac") + "' '" + (t / "h.wav") + "'") != std::string::npos);
  // ... and still reads WAV.
  CHECK(sh(std::string(S3GAZE_NOSNDFILE_PROBE) + " '" + audio_test::data("utt_hello_enus.wav") + "'") == 0);
#endif
}

TEST_CASE("Streaming from disk gives the bytes of the in-memory run in every format", "[audio][stream][export]") {
  REQUIRE(sh("sox --version > /dev/null 2>&1") == 0);
  tmpdir t("stream");
  const std::string a = audio_test::data("dialogue_speakerA.wav");
  // bob's track at 44.1 kHz and 0.3 s shorter (resampled and padded while streaming).
  REQUIRE(sh("sox -D '" + audio_test::data("dialogue_speakerB.wav") + "' -b 16 '" + (t / "b44.wav") +
             "' rate 44100 trim 0 13.6 2>/dev/null") == 0);
  spit(t / "scene.json", scene_json("\"audio\": " + quoted(a), "\"audio\": \"b44.wav\""));
  io::pipeline_load_options mem_lo;
  mem_lo.pad_tracks = true;
  auto mem = io::load_pipeline_job<pipe_t>(t / "scene.json", mem_lo);
  REQUIRE(mem.ok());
  REQUIRE_FALSE(mem->tracks.empty());
  io::pipeline_load_options disk_lo = mem_lo;
  disk_lo.stream_audio = true;
  auto disk = io::load_pipeline_job<pipe_t>(t / "scene.json", disk_lo);
  REQUIRE(disk.ok());
  CHECK(disk->tracks.empty());
  REQUIRE(disk->samples == mem->samples);
  io::animate_options ao;
  ao.fps = 100;
  auto anim = io::animate(*mem, ao, t / "ref.json");
  REQUIRE(anim.ok());
  for (const char* ext : {"json", "csv", "bvh", "gltf", "glb", "arkit.csv", "anim", "svg"}) {
    INFO(ext);
    const std::string ref = t / (std::string("ref.") + ext);
    const auto w = io::write_animation_files(*anim, ref);
    REQUIRE(w.ok());
    // io::write_animation_files streams JSON/CSV/BVH in pieces: still encode_*'s bytes.
    if (std::string(ext) == "json") CHECK(slurp(ref) == *io::encode_json(*anim));
    if (std::string(ext) == "csv") CHECK(slurp(ref) == *io::encode_csv(*anim));
    if (std::string(ext) == "bvh") CHECK(slurp(ref) == *io::encode_bvh(*anim));
    for (std::size_t block : {std::size_t(0), std::size_t(777)}) {
      const std::string out = t / ("out" + std::to_string(block) + "." + ext);
      io::animate_options so = ao;
      so.stream_block = block;
      auto got = io::animate_to_file(*disk, so, out);
      INFO((got ? std::string() : got.err().message()));
      REQUIRE(got.ok());
      REQUIRE(got->size() == w->size());
      for (std::size_t i = 0; i < w->size(); ++i) {
        if ((*got)[i].size() > 5 && (*got)[i].compare((*got)[i].size() - 5, 5, ".gltf") == 0) {
          // the .bin's name differs (ref.bin / out0.bin); everything else is the same
          std::string x = slurp((*got)[i]);
          const std::string from = "out" + std::to_string(block) + ".bin";
          x.replace(x.find(from), from.size(), "ref.bin");
          CHECK(x == slurp((*w)[i]));
          continue;
        }
        CHECK(slurp((*got)[i]) == slurp((*w)[i]));
      }
    }
  }
  // A file that goes away between load and run: an error naming it, no output.
  fs::remove(t / "b44.wav");
  auto gone = io::animate_to_file(*disk, ao, t / "gone.csv");
  REQUIRE_FALSE(gone.ok());
  CHECK(gone.err().file == t / "b44.wav");
  CHECK_FALSE(fs::exists(t / "gone.csv"));
}

TEST_CASE("Streaming from disk: an agent without a transcript gets its voice activity in blocks", "[audio][stream][vad]") {
  // The demo scene without transcripts (its script laid on each agent's own voice activity),
  // bob's track at 44.1 kHz and 0.5 s shorter: the streamed load reads each track in blocks
  // for its VAD (padded with silence like the in-memory track) and gives the same tags and
  // the same output bytes as the in-memory load.
  REQUIRE(sh("sox --version > /dev/null 2>&1") == 0);
  tmpdir t("stream_vad");
  const std::string demo = std::string(S3GAZE_SOURCE_DIR) + "/examples/data/demo/";
  REQUIRE(sh("sox -D '" + demo + "bob.wav' -b 16 '" + (t / "b44.wav") + "' rate 44100 trim 0 29.7 2>/dev/null") == 0);
  auto j = nlohmann::json::parse(slurp(demo + "scene.json"));
  j["script"] = demo + "script.txt";
  for (auto& ag : j["agents"]) {
    ag.erase("transcript");
    ag["audio"] = ag["name"] == "bob" ? "b44.wav" : demo + ag["audio"].get<std::string>();
  }
  spit(t / "scene.json", j.dump());
  io::pipeline_load_options mem_lo;
  mem_lo.pad_tracks = true;
  auto mem = io::load_pipeline_job<pipe_t>(t / "scene.json", mem_lo);
  INFO((mem ? std::string() : mem.err().message()));
  REQUIRE(mem.ok());
  REQUIRE(mem->words[0].empty());
  REQUIRE(mem->tags.size() >= 4);
  io::pipeline_load_options disk_lo = mem_lo;
  disk_lo.stream_audio = true;
  auto disk = io::load_pipeline_job<pipe_t>(t / "scene.json", disk_lo);
  INFO((disk ? std::string() : disk.err().message()));
  REQUIRE(disk.ok());
  CHECK(disk->tracks.empty());
  REQUIRE(disk->tags.size() == mem->tags.size());
  for (std::size_t i = 0; i < mem->tags.size(); ++i) {
    CAPTURE(i);
    CHECK(disk->tags[i].agent == mem->tags[i].agent);
    CHECK(disk->tags[i].start_s == mem->tags[i].start_s);
    CHECK(disk->tags[i].end_s == mem->tags[i].end_s);
  }
  // The block reader's VAD in odd blocks equals the whole track's (bob's, padded).
  const auto whole = io::voice_activity_segments<pipe_t>(mem->tracks[1]);
  REQUIRE(whole.size() >= 3);
  for (std::size_t block : {std::size_t(1), std::size_t(777), std::size_t(1 << 20)}) {
    CAPTURE(block);
    std::size_t at = 0;
    const std::vector<float>& tr = mem->tracks[1];
    auto v = io::voice_activity_segments_read<pipe_t>(tr.size() + 1234, [&](float* out, std::size_t max) -> io::result<std::size_t> {
      const std::size_t m = std::min({max, block, tr.size() - at});
      std::copy(tr.begin() + static_cast<std::ptrdiff_t>(at), tr.begin() + static_cast<std::ptrdiff_t>(at + m), out);
      at += m;
      return m;
    });
    REQUIRE(v.ok());
    std::vector<float> padded = tr;
    padded.resize(tr.size() + 1234, 0.f);
    const auto ref = io::voice_activity_segments<pipe_t>(padded);
    REQUIRE(v->size() == ref.size());
    bool same = true;
    for (std::size_t i = 0; i < ref.size(); ++i) same = same && (*v)[i].start_s == ref[i].start_s && (*v)[i].end_s == ref[i].end_s;
    CHECK(same);
  }
  // The output: the bytes of the in-memory run.
  auto anim = io::animate(*mem, {}, t / "ref.csv");
  REQUIRE(anim.ok());
  auto got = io::animate_to_file(*disk, {}, t / "disk.csv");
  INFO((got ? std::string() : got.err().message()));
  REQUIRE(got.ok());
  CHECK(slurp(t / "disk.csv") == *io::encode_csv(*anim));
}
