// SPDX-License-Identifier: MIT
// s3gaze-train dump_features: the training inputs and teacher labels of one two-party dialogue.
//
// Runs the library's own audio front end (audio::feature_extractor), turn tracker and
// aversion-feature assembler (gaze/aversion_features.hpp) and rhythm-feature builder
// (motion/rhythm_features.hpp) over both tracks, so the trainer sees exactly what the
// pipeline feeds the networks at inference; and runs the statistical teachers
// (training/gaze_teacher.hpp on the dialogue's speech timing: by default the deterministic
// cue_gaze_teacher, `--teacher statistical` for statistical_gaze_teacher; on the speech
// activity the network sees, the extractor's VAD, by default, `--labels-from timing` for the
// corpus's exact speech times; training/head_teacher.hpp on the
// extracted prosody) for the labels. Writes NumPy .npy files per agent (x = a, b):
//   x_aversion.npy  float32 [N, 134]   aversion-network input per 10 ms frame
//   x_avert.npy     uint8   [N]        teacher label (1 = averted)
//   x_kind.npy      uint8   [N]        teacher kind (0 focus, 1 cognitive, 2 regulating)
//   x_turn.npy      uint8   [N]        1 inside own teacher turn, 2 inside partner's turn
//   x_rhythm.npy    float32 [N, 73]    rhythmic-head input (un-normalised)
//   x_head.npy      float32 [N, 3]     head-teacher offsets (pitch, yaw, roll), radians
//   x_head_events.npy float32 [N, 3]   the same without the teacher's drift layer (the
//                                      speech-locked nods and phrase-final movements)
// Input: the corpus layout of models/recipes/make_corpus.py (a.wav, b.wav, timing.json).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "s3gaze/audio/features.hpp"
#include "s3gaze/gaze/aversion_features.hpp"
#include "s3gaze/io/file.hpp"
#include "s3gaze/io/wav.hpp"
#include "s3gaze/motion/rhythm_features.hpp"
#include "s3gaze/training/gaze_teacher.hpp"
#include "s3gaze/training/head_teacher.hpp"

namespace {

using namespace s3gaze;

std::string npy_header(const char* descr, const std::vector<std::size_t>& shape) {
  std::string sh = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    sh += std::to_string(shape[i]);
    sh += (shape.size() == 1 || i + 1 < shape.size()) ? "," : "";
    if (i + 1 < shape.size()) sh += " ";
  }
  sh += ")";
  std::string d = std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': " + sh + ", }";
  std::size_t total = 10 + d.size() + 1;
  std::size_t pad = (64 - total % 64) % 64;
  d += std::string(pad, ' ');
  d += "\n";
  std::string h = "\x93NUMPY";
  h += char(1);
  h += char(0);
  const std::uint16_t len = static_cast<std::uint16_t>(d.size());
  h += char(len & 0xff);
  h += char(len >> 8);
  return h + d;
}

template <class T>
bool write_npy(const std::string& path, const char* descr, const std::vector<std::size_t>& shape,
               const std::vector<T>& v, std::string& err) {
  std::string data = npy_header(descr, shape);
  data.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  auto r = io::atomic_write_file(path, data);
  if (!r) {
    err = r.err().message();
    return false;
  }
  return true;
}

struct track {
  std::vector<audio::feature_frame> frames;
  std::vector<gaze::speech_interval> speech;
  std::vector<gaze::interval> sentences;
  struct word {
    double s, e;
    std::size_t sentence;
    std::size_t index_in_sentence, n_in_sentence;
  };
  std::vector<word> words;
};

bool load_track(const nlohmann::json& spk, const std::string& wav, track& t, std::string& err) {
  auto w = io::read_wav_16k(wav);
  if (!w) {
    err = w.err().message();
    return false;
  }
  auto fx = std::make_unique<audio::feature_extractor<>>();
  t.frames.resize(audio::feature_extractor<>::frame_count(w->samples.size()));
  const std::size_t n = fx->run(span<const float>(w->samples), span<audio::feature_frame>(t.frames));
  t.frames.resize(n);
  for (auto& s : spk.at("speech")) t.speech.push_back({s.at(0).get<double>(), s.at(1).get<double>()});
  for (auto& s : spk.at("sentences")) t.sentences.push_back({s.at(0).get<double>(), s.at(1).get<double>()});
  // Words: attach each to its sentence (for the sentence-position cue).
  std::size_t si = 0;
  for (auto& wd : spk.at("words")) {
    track::word x{wd.at(0).get<double>(), wd.at(1).get<double>(), 0, 0, 0};
    while (si + 1 < t.sentences.size() && t.sentences[si].end_s <= x.s) ++si;
    x.sentence = si;
    t.words.push_back(x);
  }
  for (std::size_t i = 0; i < t.words.size();) {
    std::size_t j = i;
    while (j < t.words.size() && t.words[j].sentence == t.words[i].sentence) ++j;
    for (std::size_t k = i; k < j; ++k) {
      t.words[k].index_in_sentence = k - i;
      t.words[k].n_in_sentence = j - i;
    }
    i = j;
  }
  return true;
}

int run_dump(cli::args& a) {
  std::string err;
  if (!a.parse({"--out", "--seed", "--prefix", "--teacher", "--labels-from"}, {"--no-sentences", "--help"}, err)) return cli::bad_input(err);
  if (a.has("--help") || a.positional().size() != 1 || !a.has("--out"))
    return cli::bad_input("usage: s3gaze dump-features DIALOGUE_DIR --out DIR [--seed N] [--teacher cue|statistical] [--labels-from vad|timing] [--no-sentences]");
  const std::string dir = a.positional()[0], out = a.get("--out");
  const std::string prefix = a.get("--prefix", "");
  const std::uint64_t seed = std::strtoull(a.get("--seed", "1").c_str(), nullptr, 10);
  const std::string teacher_name = a.get("--teacher", "cue");
  if (teacher_name != "cue" && teacher_name != "statistical")
    return cli::bad_input("--teacher: expected cue or statistical, got '" + teacher_name + "'");
  const bool cue_teacher = teacher_name == "cue";
  const std::string labels_from = a.get("--labels-from", "vad");
  if (labels_from != "vad" && labels_from != "timing")
    return cli::bad_input("--labels-from: expected vad or timing, got '" + labels_from + "'");
  auto txt = io::read_file(dir + "/timing.json");
  if (!txt) return cli::bad_input(txt.err().message());
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(*txt);
  } catch (const std::exception& e) {
    return cli::bad_input(dir + "/timing.json: " + e.what());
  }
  track tr[2];
  try {
    const char* names[2] = {"a", "b"};
    for (int s = 0; s < 2; ++s)
      if (!load_track(meta.at("speakers").at(s), dir + "/" + names[s] + ".wav", tr[s], err))
        return cli::bad_input(err);
  } catch (const std::exception& e) {
    return cli::bad_input(dir + "/timing.json: " + e.what());
  }
  const std::size_t n = std::min(tr[0].frames.size(), tr[1].frames.size());
  if (n == 0) return cli::bad_input(dir + ": no audio frames");
  const double fps = gaze::k_feature_rate_hz;
  const double centre0 = 0.0125;  // frame k centre: 0.0125 + 0.01 k (audio/features.hpp)

  // Teacher turns from the exact speech timing.
  std::vector<gaze::speech_interval> turns[2];
  for (int s = 0; s < 2; ++s) {
    turns[s].resize(tr[s].speech.size() + 1);
    status st;
    turns[s].resize(gaze::segment_turns(tr[s].speech, tr[1 - s].speech, turns[s], &st));
    if (st != status::ok) return cli::bad_input("turn segmentation failed");
  }
  std::vector<std::uint8_t> vad[2];
  for (int s = 0; s < 2; ++s) {
    vad[s].resize(n);
    for (std::size_t k = 0; k < n; ++k) vad[s][k] = tr[s].frames[k].speech ? 1 : 0;
  }
  // The same, from the extractor's voice activity: run [k0, k1) of speech frames -> interval
  // [k0, k1) / fps on the teacher's frame grid (frame k sampled at (k + 0.5) / fps).
  std::vector<gaze::speech_interval> vad_speech[2], vad_turns[2];
  for (int s = 0; s < 2; ++s) {
    for (std::size_t k = 0; k < n;) {
      if (!vad[s][k]) { ++k; continue; }
      std::size_t j = k;
      while (j < n && vad[s][j]) ++j;
      vad_speech[s].push_back({static_cast<double>(k) / fps, static_cast<double>(j) / fps});
      k = j;
    }
  }
  for (int s = 0; s < 2; ++s) {
    vad_turns[s].resize(vad_speech[s].size() + 1);
    status st;
    vad_turns[s].resize(gaze::segment_turns(vad_speech[s], vad_speech[1 - s], vad_turns[s], &st));
    if (st != status::ok) return cli::bad_input("turn segmentation failed");
  }
  const char* names[2] = {"a", "b"};
  for (int s = 0; s < 2; ++s) {
    const int o = 1 - s;
    // ---- aversion-network input, exactly as the pipeline assembles it -----------------
    std::vector<gaze::turn_timing> tt(n);
    span<const gaze::interval> sents;
    if (!a.has("--no-sentences")) sents = span<const gaze::interval>(tr[s].sentences);
    if (gaze::compute_turn_timing(span<const std::uint8_t>(vad[s]), span<const std::uint8_t>(vad[o]), sents,
                                  span<gaze::turn_timing>(tt)) != status::ok)
      return cli::bad_input("turn timing failed");
    std::vector<float> xa(n * gaze::k_aversion_feature_count);
    for (std::size_t k = 0; k < n; ++k)
      gaze::assemble_aversion_features(tr[s].frames[k], tr[o].frames[k], tt[k],
                                       xa.data() + k * gaze::k_aversion_feature_count);
    // ---- gaze teacher labels from the exact timing -------------------------------------
    auto shift = [&](const std::vector<gaze::speech_interval>& v) {
      std::vector<gaze::speech_interval> r = v;
      for (auto& x : r) {  // frame k of make_teacher_inputs is sampled at (k + 0.5)/fps
        x.start_s -= centre0 - 0.5 / fps;
        x.end_s -= centre0 - 0.5 / fps;
      }
      return r;
    };
    auto own_sp = shift(tr[s].speech), par_sp = shift(tr[o].speech), own_t = shift(turns[s]), par_t = shift(turns[o]);
    if (labels_from == "vad") {  // the speech activity the network sees (the extractor's VAD)
      own_sp = vad_speech[s];
      par_sp = vad_speech[o];
      own_t = vad_turns[s];
      par_t = vad_turns[o];
    }
    std::vector<gaze::teacher_input> tin(n);
    gaze::make_teacher_inputs(own_sp, par_sp, own_t, par_t, fps, tin);
    gaze::add_network_timing(tt, tin);  // the cue teacher's cognitive rule reads the network's [133]
    gaze::statistical_gaze_teacher teacher(seed * 2 + static_cast<std::uint64_t>(s));
    gaze::cue_gaze_teacher cue;
    std::vector<std::uint8_t> avert(n), kind(n), turn(n);
    for (std::size_t k = 0; k < n; ++k) {
      const gaze::teacher_output to = cue_teacher ? cue.step(tin[k], 1.0 / fps) : teacher.step(tin[k], 1.0 / fps);
      avert[k] = to.averted ? 1 : 0;
      kind[k] = static_cast<std::uint8_t>(to.kind);
      turn[k] = tin[k].own_turn ? 1 : (tin[k].partner_turn ? 2 : 0);
    }
    // ---- rhythm input and head teacher -------------------------------------------------
    std::vector<float> xr(n * motion::k_rhythm_features);
    motion::rhythm_norm identity;
    motion::rhythm_feature_state fstate;  // this track's running references
    std::size_t wi = 0;
    const auto& words = tr[s].words;
    for (std::size_t k = 0; k < n; ++k) {
      const double t0 = centre0 + k / fps - 0.005, t1 = t0 + 0.01;
      motion::transcript_cues c;
      while (wi < words.size() && words[wi].e <= t0) ++wi;
      for (std::size_t j = wi; j < words.size() && words[j].s < t1; ++j)
        if (words[j].s >= t0) c.word_onset = 1.f;
      if (wi < words.size() && words[wi].s <= t1) {
        const auto& w = words[wi];
        c.sentence_position = w.n_in_sentence > 1 ? float(w.index_in_sentence) / float(w.n_in_sentence - 1) : 0.f;
      }
      int cnt = 0;
      for (std::size_t j = wi; j-- > 0;) {
        if (words[j].s < t1 - 2.0) break;
        ++cnt;
      }
      c.words_per_s = cnt / 2.0f;
      motion::build_rhythm_features(tr[s].frames[k], c, identity, fstate, xr.data() + k * motion::k_rhythm_features);
    }
    std::vector<motion::prosody_frame> pr(n);
    for (std::size_t k = 0; k < n; ++k) {
      const auto& f = tr[s].frames[k];
      pr[k].energy_db = f.energy_db;
      pr[k].f0_hz = f.f0_hz;
      pr[k].voiced = f.voiced;
      pr[k].speaking = f.speech;
      pr[k].partner_speaking = tr[o].frames[k].speech;
    }
    std::vector<ik::head_anglesf> head(n);
    if (motion::run_head_teacher(pr, fps, seed * 2 + 1000 + static_cast<std::uint64_t>(s), head) != status::ok)
      return cli::bad_input("head teacher failed");
    // The speech-locked layers alone (the drift layer off; the event stream of the teacher is
    // a separate fork of its seed, so these are the same nods and phrase-final movements).
    motion::head_teacher_params no_drift;
    for (int ax = 0; ax < 3; ++ax) no_drift.drift_sd_speaking_deg[ax] = no_drift.drift_sd_listening_deg[ax] = 0.0;
    std::vector<ik::head_anglesf> events(n);
    if (motion::run_head_teacher(pr, fps, seed * 2 + 1000 + static_cast<std::uint64_t>(s), events, no_drift) !=
        status::ok)
      return cli::bad_input("head teacher failed");
    std::vector<float> hv(n * 3), he(n * 3);
    for (std::size_t k = 0; k < n; ++k) {
      hv[3 * k] = head[k].pitch;
      hv[3 * k + 1] = head[k].yaw;
      hv[3 * k + 2] = head[k].roll;
      he[3 * k] = events[k].pitch;
      he[3 * k + 1] = events[k].yaw;
      he[3 * k + 2] = events[k].roll;
    }
    const std::string base = out + "/" + prefix + names[s] + "_";
    if (!write_npy(base + "aversion.npy", "<f4", {n, gaze::k_aversion_feature_count}, xa, err) ||
        !write_npy(base + "avert.npy", "|u1", {n}, avert, err) ||
        !write_npy(base + "kind.npy", "|u1", {n}, kind, err) ||
        !write_npy(base + "turn.npy", "|u1", {n}, turn, err) ||
        !write_npy(base + "rhythm.npy", "<f4", {n, motion::k_rhythm_features}, xr, err) ||
        !write_npy(base + "head_events.npy", "<f4", {n, 3}, he, err) ||
        !write_npy(base + "head.npy", "<f4", {n, 3}, hv, err)) {
      std::fprintf(stderr, "s3gaze: error: %s\n", err.c_str());
      return cli::k_exit_failure;
    }
  }
  std::printf("%zu frames per agent written to %s\n", n, out.c_str());
  return cli::k_exit_ok;
}

}  // namespace

S3GAZE_REGISTER_COMMAND(dump_features, "write aversion/rhythm network inputs and teacher labels of a dialogue",
                        "s3gaze-train dump_features DIALOGUE_DIR --out DIR [--seed N] [--teacher cue|statistical] [--labels-from vad|timing] [--no-sentences] [--prefix P]",
                        run_dump);
