// SPDX-License-Identifier: MIT
// calibrate_rhythm_slot: the evaluator behind models/recipes/calibrate_rhythm_slot.py (which
// builds and drives it). Three modes:
//
//   cache CORPUS_DIR OUT_DIR
//       For every dialogue dNNNN of the corpus (make_corpus.py layout) and agent a / b: the
//       library's audio front end over the WAV (100 frames per second, as the pipeline and
//       the realism test feed the slot), then the rhythm slot's network alone
//       (pipeline::net_rhythm<models::rhythm_v1> with the seeded layers off and gain 1),
//       streamed with the slot's lookahead. Writes OUT_DIR/dNNNN_x.npy, float32 [N, 7]:
//       network pitch, yaw, roll (radians), energy_db, f0_hz, voiced, speech.
//   eval OUT_DIR SPLIT
//       Reads parameter lines from stdin ("key=value ..."; keys below) and prints one JSON
//       line of docs/calibration.md §5 statistics per line. §5 measured talking clips, so each
//       track's statistics are the median of motion::compute_head_stats over the agent's own
//       turns of at least 5 s (OUT_DIR/dNNNN_x.turn: one byte per frame, 1 inside the agent's
//       turn, from dump_features' x_turn.npy; the recipe writes them), as
//       tests/models/test_realism.cpp measures the slot; the line has the median and mean
//       over tracks. The slot's output is rebuilt from the cached network output
//       with exactly the slot's arithmetic (gain in double, clamp, float; + speech events and
//       drift in double; the speed gain of the energy ahead), so the statistics are the
//       slot's. SPLIT: train (dialogue index % 10 != 9), held (the training corpus's held-out
//       10%) or all.
//   slot CORPUS_DIR OUT_DIR SPLIT key=value ...
//       The real pipeline::net_rhythm with the given parameters end to end from the WAVs
//       (as tests/models/test_realism.cpp runs it); prints the same JSON line. The recipe
//       checks that it equals `eval` (the emulation is exact).
//
// Keys: gain_pitch gain_yaw gain_roll (network output gain), drift_tau_s, drift_sd_speaking_{p,y,r},
// drift_sd_listening_{p,y,r} (degrees), gain_smoothing_s, ev_nod_amp_deg, ev_nod_{p,y,r}
// (nod_axis_sd), ev_pf_amp_deg, ev_pf_{p,y,r} (phrase_final_axis_sd), ev_p_nod,
// ev_p_phrase_final, events (0/1), seed (slot seed base; track i gets seed + i).
// Build: calibrate_rhythm_slot.py builds it (common.build: -std=c++17 -O3 -ffp-contract=off
// -march=native, the include/, models/ and training/ folders, Eigen through pkg-config), the
// flags of the test build with S3GAZE_NATIVE=ON, so the network gives the same bits.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "s3gaze/audio/features.hpp"
#include "s3gaze/io/wav.hpp"
#include "s3gaze/models/rhythm_v1.hpp"
#include "s3gaze/training/head_teacher.hpp"
#include "s3gaze/pipeline/rhythm_slot.hpp"

using namespace s3gaze;
namespace fs = std::filesystem;
using slot_t = pipeline::net_rhythm<models::rhythm_v1>;

namespace {

struct settings {
  double gain[3] = {pipeline::k_rhythm_slot_gain[0], pipeline::k_rhythm_slot_gain[1], pipeline::k_rhythm_slot_gain[2]};
  motion::drift_params drift = pipeline::rhythm_slot_drift();
  pipeline::rhythm_event_params ev = pipeline::rhythm_slot_events();
  bool events = true;
  std::uint64_t seed = 77;
};

bool set_key(settings& s, const std::string& k, double v) {
  static const char* ax = "pyr";
  for (int a = 0; a < 3; ++a) {
    const std::string c(1, ax[a]);
    if (k == std::string("gain_") + (a == 0 ? "pitch" : a == 1 ? "yaw" : "roll")) return s.gain[a] = v, true;
    if (k == "drift_sd_speaking_" + c) return s.drift.drift_sd_speaking_deg[a] = v, true;
    if (k == "drift_sd_listening_" + c) return s.drift.drift_sd_listening_deg[a] = v, true;
    if (k == "ev_nod_" + c) return s.ev.nod_axis_sd[a] = v, true;
    if (k == "ev_pf_" + c) return s.ev.phrase_final_axis_sd[a] = v, true;
  }
  if (k == "drift_tau_s") return s.drift.drift_tau_s = v, true;
  if (k == "gain_smoothing_s") return s.drift.gain_smoothing_s = v, true;
  if (k == "ev_nod_amp_deg") return s.ev.nod_amp_deg = v, true;
  if (k == "ev_pf_amp_deg") return s.ev.phrase_final_amp_deg = v, true;
  if (k == "ev_p_nod") return s.ev.p_nod = v, true;
  if (k == "ev_p_phrase_final") return s.ev.p_phrase_final = v, true;
  if (k == "events") return s.events = v != 0.0, true;
  if (k == "seed") return s.seed = static_cast<std::uint64_t>(v), true;
  return false;
}

bool parse(settings& s, const std::vector<std::string>& toks) {
  for (const std::string& t : toks) {
    const auto eq = t.find('=');
    if (eq == std::string::npos || !set_key(s, t.substr(0, eq), std::atof(t.c_str() + eq + 1))) {
      std::fprintf(stderr, "calibrate_rhythm_slot: unknown setting '%s'\n", t.c_str());
      return false;
    }
  }
  return true;
}

std::string npy_header(std::size_t rows, std::size_t cols) {
  std::string d = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(rows) + ", " +
                  std::to_string(cols) + "), }";
  const std::size_t total = 10 + d.size() + 1;
  d += std::string((64 - total % 64) % 64, ' ');
  d += "\n";
  std::string h = "\x93NUMPY";
  h += char(1);
  h += char(0);
  h += char(d.size() & 0xff);
  h += char(d.size() >> 8);
  return h + d;
}

bool read_npy7(const std::string& path, std::vector<float>& v) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  char magic[10];
  in.read(magic, 10);
  const std::size_t hl = static_cast<unsigned char>(magic[8]) | (static_cast<unsigned char>(magic[9]) << 8);
  std::string h(hl, ' ');
  in.read(&h[0], static_cast<std::streamsize>(hl));
  const auto p = h.find("'shape': (");
  if (p == std::string::npos) return false;
  const std::size_t rows = std::strtoull(h.c_str() + p + 10, nullptr, 10);
  v.resize(rows * 7);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(float)));
  return static_cast<bool>(in);
}

std::vector<std::string> dialogues(const std::string& dir, const std::string& split, const char* want_file) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (!e.is_directory() || n.size() != 5 || n[0] != 'd') continue;
    if (!fs::exists(e.path() / want_file)) continue;
    const int idx = std::atoi(n.c_str() + 1);
    const bool held = idx % 10 == 9;
    if ((split == "train" && held) || (split == "held" && !held)) continue;
    out.push_back(n);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<audio::feature_frame> features_of(const std::string& wav) {
  auto w = io::read_wav_16k(wav);
  if (!w) {
    std::fprintf(stderr, "calibrate_rhythm_slot: %s\n", w.err().message().c_str());
    std::exit(2);
  }
  auto fx = std::make_unique<audio::feature_extractor<>>();
  std::vector<audio::feature_frame> ff;
  audio::feature_frame f;
  for (std::size_t i = 0; i < w->samples.size(); i += 1600) {
    const std::size_t m = std::min<std::size_t>(1600, w->samples.size() - i);
    fx->push(span<const float>(w->samples.data() + i, m));
    while (fx->pull(f)) ff.push_back(f);
  }
  fx->finish();
  while (fx->pull(f)) ff.push_back(f);
  return ff;
}

// The slot over a feature track as the realism test drives it (lookahead = k_lookahead_frames).
void run_slot(slot_t& slot, const std::vector<audio::feature_frame>& ff, std::vector<ik::head_anglesf>& h) {
  const std::size_t lead = slot_t::k_lookahead_frames;
  h.assign(ff.size(), ik::head_anglesf{});
  for (std::size_t k = 0; k < ff.size() + lead; ++k) {
    slot.push_ahead(k < ff.size() ? ff[k] : ff.back());
    if (k >= lead) {
      const std::size_t t = k - lead;
      slot.step(ff[t], h[t]);  // h[t] starts at zero
    }
  }
}

// The agent's own-turn mask of a cached track (one byte per frame).
bool read_turns(const std::string& path, std::size_t n, std::vector<std::uint8_t>& t) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  t.resize(n);
  in.read(reinterpret_cast<char*>(t.data()), static_cast<std::streamsize>(n));
  return static_cast<bool>(in) && in.peek() == std::char_traits<char>::eof();
}

struct stats_acc {
  std::vector<double> col[9];
  /// One track: the median over its own turns of >= 5 s (runs of turn == 1 longer than 500 frames).
  void add(const std::vector<ik::head_anglesf>& h, const std::vector<float>& e, const std::vector<std::uint8_t>& turn) {
    std::vector<motion::frame_interval> runs;
    for (std::size_t k0 = 0; k0 < h.size();) {
      if (turn[k0] != 1) {
        ++k0;
        continue;
      }
      std::size_t k1 = k0;
      while (k1 < h.size() && turn[k1] == 1) ++k1;
      runs.push_back({k0, k1});
      k0 = k1;
    }
    std::vector<float> sc(3 * (h.size() + 2));
    std::vector<motion::head_stats> clips(runs.size());
    motion::head_stats s;
    if (motion::talking_head_stats(h, e, 100.0, runs, 500, sc, clips, s) == 0) return;
    const double v[9] = {s.sd_deg[0], s.sd_deg[1], s.sd_deg[2], s.speed_p50, s.speed_p90, s.speed_p99,
                         s.autocorr_1e_s, s.best_r, s.best_lag_s};
    for (int i = 0; i < 9; ++i) col[i].push_back(v[i]);
    // The ranges tests/models/test_realism.cpp checks: 1/e in 0.3-1.0 s, r > 0.1.
    const motion::section5_result r = motion::check_section5(s, 0.3, 1.0, 0.1);
    pass_flags.push_back(r.all() ? 1 : 0);
    for (int i = 0; i < 8; ++i) misses[i] += r.pass[i] ? 0 : 1;
  }
  std::vector<int> pass_flags;
  int misses[8] = {0, 0, 0, 0, 0, 0, 0, 0};  ///< tracks outside each range: sd p/y/r, p50, p90, p99, 1/e, r
  void print() {
    double med[9] = {}, lo[9] = {}, hi[9] = {}, mean[9] = {};
    for (int i = 0; i < 9; ++i) {
      std::vector<double>& c = col[i];
      if (c.empty()) continue;
      for (double x : c) mean[i] += x / static_cast<double>(c.size());
      std::sort(c.begin(), c.end());
      med[i] = c[c.size() / 2];
      lo[i] = c[c.size() / 10];
      hi[i] = c[c.size() * 9 / 10];
    }
    // Share of tracks inside the ranges tests/models/test_realism.cpp checks (§5 clip ranges of
    // the sd; speeds within a factor 1.5; 1/e in 0.3-1.0 s; speed-energy r > 0.1), all at once.
    std::size_t pass = 0;
    for (std::size_t t = 0; t < col[0].size(); ++t) pass += pass_flags[t];
    std::printf("{\"pass_share\": %.4f, \"misses\": [%d, %d, %d, %d, %d, %d, %d, %d], ",
                col[0].empty() ? 0.0 : static_cast<double>(pass) / col[0].size(), misses[0], misses[1], misses[2],
                misses[3], misses[4], misses[5], misses[6], misses[7]);
    std::printf("\"tracks\": %zu, \"sd\": [%.4f, %.4f, %.4f], \"p50\": %.4f, \"p90\": %.4f, \"p99\": %.4f, "
                "\"t1e\": %.4f, \"r\": %.4f, \"lag\": %.4f, \"p10\": [%.3f, %.3f, %.3f, %.3f, %.3f, %.3f, %.3f, %.3f], "
                "\"p90_of_tracks\": [%.3f, %.3f, %.3f, %.3f, %.3f, %.3f, %.3f, %.3f], "
                "\"mean\": [%.4f, %.4f, %.4f, %.4f, %.4f, %.4f, %.4f, %.4f]}\n",
                col[0].size(), med[0], med[1], med[2], med[3], med[4], med[5], med[6], med[7], med[8], lo[0], lo[1],
                lo[2], lo[3], lo[4], lo[5], lo[6], lo[7], hi[0], hi[1], hi[2], hi[3], hi[4], hi[5], hi[6], hi[7], mean[0], mean[1], mean[2], mean[3], mean[4],
                mean[5], mean[6], mean[7]);
    std::fflush(stdout);
  }
};

int do_cache(const std::string& corpus, const std::string& out) {
  fs::create_directories(out);
  auto slot = std::make_unique<slot_t>();
  slot->drift_enabled = false;
  for (int a = 0; a < 3; ++a) slot->head().params.output_scale[a] = 1.0;
  for (const std::string& d : dialogues(corpus, "all", "a.wav")) {
    for (int s = 0; s < 2; ++s) {
      const std::vector<audio::feature_frame> ff = features_of(corpus + "/" + d + (s == 0 ? "/a.wav" : "/b.wav"));
      slot->reset(1);
      std::vector<ik::head_anglesf> h;
      run_slot(*slot, ff, h);
      std::vector<float> v(ff.size() * 7);
      for (std::size_t k = 0; k < ff.size(); ++k) {
        float* r = v.data() + 7 * k;
        r[0] = h[k].pitch;
        r[1] = h[k].yaw;
        r[2] = h[k].roll;
        r[3] = ff[k].energy_db;
        r[4] = ff[k].f0_hz;
        r[5] = ff[k].voiced ? 1.f : 0.f;
        r[6] = ff[k].speech ? 1.f : 0.f;
      }
      std::ofstream o(out + "/" + d + (s == 0 ? "_a.npy" : "_b.npy"), std::ios::binary);
      const std::string hd = npy_header(ff.size(), 7);
      o.write(hd.data(), static_cast<std::streamsize>(hd.size()));
      o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(float)));
      if (!o) {
        std::fprintf(stderr, "calibrate_rhythm_slot: cannot write %s\n", out.c_str());
        return 1;
      }
    }
    std::fprintf(stderr, "%s\n", d.c_str());
  }
  return 0;
}

// Emulation of net_rhythm::step over a cached track: identical arithmetic and order.
void emulate(const settings& st, const std::vector<float>& v, std::uint64_t seed, std::vector<ik::head_anglesf>& h,
             std::vector<float>& e) {
  const std::size_t n = v.size() / 7;
  h.assign(n, ik::head_anglesf{});
  e.resize(n);
  rng r(seed);
  motion::drift_process drift;
  drift.reset(st.drift, motion::k_rhythm_frame_rate);
  pipeline::rhythm_events ev;
  const long lead = static_cast<long>(slot_t::k_lookahead_frames);
  ev.reset(st.ev, motion::k_rhythm_frame_rate, lead, rng(seed).fork(2).next_u64());
  std::vector<ik::head_anglesf> evo(n);
  // The speed gain's energy (net_rhythm::push_ahead): dB above the running speech level, of
  // every pushed frame; step k reads that of push k + k_rhythm_energy_lead_frames.
  constexpr double clip = motion::rhythm_feature_state::k_db_clip;
  const double level_rate = 1.0 / (motion::rhythm_feature_state::k_level_time_constant_s * motion::k_rhythm_frame_rate);
  std::vector<float> erel(n + static_cast<std::size_t>(lead));
  double level = 0.0;
  bool have_level = false;
  // The event layer sees frames 0 .. n-1 and then the slot's drain (the last frame repeated).
  for (std::size_t k = 0; k < n + static_cast<std::size_t>(lead); ++k) {
    const float* row = v.data() + 7 * std::min(k, n - 1);
    motion::prosody_frame pf;
    pf.energy_db = row[3];
    pf.f0_hz = row[4];
    pf.voiced = row[5] != 0.f;
    pf.speaking = row[6] != 0.f;
    ik::head_anglesf o;
    if (ev.push(pf, o)) evo[k - static_cast<std::size_t>(lead)] = o;
    double er = -clip;
    const double edb = static_cast<double>(row[3]);
    if (edb == edb && edb < 1e30 && edb > -1e30) {
      if (pf.speaking) {
        level = have_level ? level + level_rate * (edb - level) : edb;
        have_level = true;
      }
      if (have_level) er = clamp(edb - level, -clip, clip);
    }
    erel[k] = static_cast<float>(er);
  }
  const double envelope_rate =
      1.0 - det_exp(-1.0 / (motion::k_rhythm_frame_rate * pipeline::k_rhythm_energy_smoothing_s));
  const double return_rate = 1.0 / (motion::k_rhythm_frame_rate * pipeline::k_rhythm_speed_return_s);
  double envelope = -clip, sum[3] = {0, 0, 0}, pose[3] = {0, 0, 0};
  const double maxabs[3] = {motion::rhythmic_head_params{}.max_abs[0], motion::rhythmic_head_params{}.max_abs[1],
                            motion::rhythmic_head_params{}.max_abs[2]};
  for (std::size_t k = 0; k < n; ++k) {
    const float* row = v.data() + 7 * k;
    double o[3] = {0, 0, 0};
    for (int a = 0; a < 3; ++a) {
      const double x = static_cast<double>(row[a]) * st.gain[a];
      o[a] = static_cast<double>(static_cast<float>(x == x ? clamp(x, -maxabs[a], maxabs[a]) : 0.0));
    }
    if (st.events) {
      o[0] += static_cast<double>(evo[k].pitch);
      o[1] += static_cast<double>(evo[k].yaw);
      o[2] += static_cast<double>(evo[k].roll);
    }
    const ik::head_anglesf d = drift.step(row[6] != 0.f, r);
    o[0] += static_cast<double>(d.pitch);
    o[1] += static_cast<double>(d.yaw);
    o[2] += static_cast<double>(d.roll);
    // The speed gain (net_rhythm::step).
    envelope += envelope_rate * (static_cast<double>(erel[k + pipeline::k_rhythm_energy_lead_frames]) - envelope);
    const double g = 1.0 + pipeline::k_rhythm_speed_gain_per_db * (envelope - pipeline::k_rhythm_energy_reference_db);
    for (int a = 0; a < 3; ++a) {
      if (k > 0)
        pose[a] += g * (o[a] - sum[a]) + return_rate * (o[a] - pose[a]);
      else
        pose[a] = o[a];
      sum[a] = o[a];
    }
    h[k] = {static_cast<float>(pose[0]), static_cast<float>(pose[1]), static_cast<float>(pose[2])};
    e[k] = row[3];
  }
}

int do_eval(const std::string& cache, const std::string& split) {
  std::vector<std::vector<float>> tracks;
  std::vector<std::vector<std::uint8_t>> turns;
  std::vector<std::string> names;
  std::vector<std::string> ds;
  for (const auto& e : fs::directory_iterator(cache)) {
    const std::string n = e.path().filename().string();
    if (n.size() == 11 && n[0] == 'd' && n.substr(7) == ".npy") ds.push_back(n);
  }
  std::sort(ds.begin(), ds.end());
  for (const std::string& n : ds) {
    const int idx = std::atoi(n.c_str() + 1);
    const bool held = idx % 10 == 9;
    if ((split == "train" && held) || (split == "held" && !held)) continue;
    std::vector<float> v;
    if (!read_npy7(cache + "/" + n, v) || v.size() < 7 * 100) {
      std::fprintf(stderr, "calibrate_rhythm_slot: cannot read %s\n", n.c_str());
      return 2;
    }
    std::vector<std::uint8_t> t;
    if (!read_turns(cache + "/" + n.substr(0, 7) + ".turn", v.size() / 7, t)) {
      std::fprintf(stderr, "calibrate_rhythm_slot: no turn mask of %s frames for %s\n", std::to_string(v.size() / 7).c_str(),
                   n.c_str());
      return 2;
    }
    tracks.push_back(std::move(v));
    turns.push_back(std::move(t));
    names.push_back(n);
  }
  if (tracks.empty()) return 2;
  std::string line;
  while (std::getline(std::cin, line)) {
    std::istringstream is(line);
    std::vector<std::string> toks;
    for (std::string t; is >> t;) toks.push_back(t);
    settings st;
    if (!parse(st, toks)) return 2;
    stats_acc acc;
    std::vector<ik::head_anglesf> h;
    std::vector<float> e;
    for (std::size_t i = 0; i < tracks.size(); ++i) {
      emulate(st, tracks[i], st.seed + i, h, e);
      acc.add(h, e, turns[i]);
    }
    acc.print();
  }
  return 0;
}

int do_slot(const std::string& corpus, const std::string& cache, const std::string& split,
            const std::vector<std::string>& toks) {
  settings st;
  if (!parse(st, toks)) return 2;
  auto slot = std::make_unique<slot_t>();
  slot->drift = st.drift;
  slot->events = st.ev;
  slot->events_enabled = st.events;
  for (int a = 0; a < 3; ++a) slot->head().params.output_scale[a] = st.gain[a];
  stats_acc acc;
  std::uint64_t i = 0;
  for (const std::string& d : dialogues(corpus, split, "a.wav")) {
    for (int s = 0; s < 2; ++s, ++i) {
      const std::vector<audio::feature_frame> ff = features_of(corpus + "/" + d + (s == 0 ? "/a.wav" : "/b.wav"));
      slot->reset(st.seed + i);
      std::vector<ik::head_anglesf> h;
      run_slot(*slot, ff, h);
      std::vector<float> e(ff.size());
      for (std::size_t k = 0; k < ff.size(); ++k) e[k] = ff[k].energy_db;
      std::vector<std::uint8_t> t;
      const std::string tn = cache + "/" + d + (s == 0 ? "_a.turn" : "_b.turn");
      if (!read_turns(tn, ff.size(), t)) {
        std::fprintf(stderr, "calibrate_rhythm_slot: no turn mask of %zu frames in %s\n", ff.size(), tn.c_str());
        return 2;
      }
      acc.add(h, e, t);
    }
  }
  acc.print();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 4 && std::strcmp(argv[1], "cache") == 0) return do_cache(argv[2], argv[3]);
  if (argc >= 4 && std::strcmp(argv[1], "eval") == 0) return do_eval(argv[2], argv[3]);
  if (argc >= 5 && std::strcmp(argv[1], "slot") == 0)
    return do_slot(argv[2], argv[3], argv[4], std::vector<std::string>(argv + 5, argv + argc));
  std::fprintf(stderr,
               "usage: calibrate_rhythm_slot cache CORPUS OUT | eval OUT SPLIT < params | slot CORPUS OUT SPLIT k=v ...\n");
  return 2;
}
