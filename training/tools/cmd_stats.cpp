// SPDX-License-Identifier: MIT
// s3gaze-train stats: the human-timing statistics (training/s3gaze/training/human_timing.hpp)
// of an s3gaze animation JSON, per agent and pooled, beside the calibration values of
// models/data/human_timing_targets.json (which also holds the thresholds of the definitions).
// Each agent's speech energy comes from its `audio` file (relative to the JSON's directory, as
// `s3gaze animate` writes it); without it the head-voice figures are n/a.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "s3gaze/audio/features.hpp"
#include "s3gaze/io/animation.hpp"
#include "s3gaze/io/audio_file.hpp"
#include "s3gaze/io/file.hpp"
#include "s3gaze/training/human_timing.hpp"

#ifndef S3GAZE_HUMAN_TIMING_TARGETS
#define S3GAZE_HUMAN_TIMING_TARGETS "models/data/human_timing_targets.json"
#endif

namespace {

using namespace s3gaze;
using nlohmann::json;

const char* k_stats_usage =
    "usage: s3gaze-train stats ANIMATION.json [--targets FILE] [--json OUT] [--no-audio]\n"
    "\n"
    "Human-timing statistics of an s3gaze animation JSON (s3gaze animate ... -o X.json), per agent\n"
    "and pooled, beside the calibration values (docs/calibration.md) and with the thresholds of\n"
    "the definitions, both from --targets (default: " S3GAZE_HUMAN_TIMING_TARGETS ").\n"
    "\n"
    "  --targets FILE   calibration values and definitions (JSON)\n"
    "  --json OUT       also write the figures as JSON (atomically)\n"
    "  --no-audio       do not read the agents' audio (head-voice figures n/a)\n"
    "\n"
    "Definitions: training/s3gaze/training/human_timing.hpp and docs/models.md (\"Human timing\").\n"
    "exit codes: 0 ok, 1 internal failure, 2 bad input (the message names the file and the problem)";

bool load_definitions(const json& j, training::timing_definitions& d, std::string& err) {
  const auto x = j.find("definitions");
  if (x == j.end() || !x->is_object()) {
    err = "definitions: no \"definitions\" object";
    return false;
  }
  if (const char* bad = training::timing_definitions_from_json(*x, d)) {
    err = std::string("definitions: ") + bad +
          (bad == training::k_definitions_out_of_range ? "" : ": missing or not a number (or a pair of numbers)");
    return false;
  }
  return true;
}

// Speech energy (dB) of a 16 kHz track at each of n animation frames (frame k at k / fps).
std::vector<float> energy_at_frames(const std::vector<float>& samples, std::size_t n, double fps) {
  auto fx = std::make_unique<audio::feature_extractor<>>();
  std::vector<float> e;
  audio::feature_frame f;
  for (std::size_t i = 0; i < samples.size(); i += 1600) {
    const std::size_t m = std::min<std::size_t>(1600, samples.size() - i);
    fx->push(span<const float>(samples.data() + i, m));
    while (fx->pull(f)) e.push_back(f.energy_db);
  }
  fx->finish();
  while (fx->pull(f)) e.push_back(f.energy_db);
  std::vector<float> out(n, e.empty() ? -100.f : e.back());
  if (e.empty()) return out;
  for (std::size_t k = 0; k < n; ++k) {
    const long j = std::lround((k / fps - 0.0125) / 0.01);  // feature frame j centred at 0.0125 + 0.01 j
    out[k] = e[static_cast<std::size_t>(std::clamp<long>(j, 0, static_cast<long>(e.size()) - 1))];
  }
  return out;
}

json dist_json(const training::distribution& d) {
  return {{"n", d.n}, {"mean", d.mean}, {"deciles", std::vector<double>(d.decile, d.decile + 9)}, {"p99", d.p99}, {"max", d.max}};
}
json head_json(const motion::head_stats& h, std::size_t clips) {
  return {{"clips", clips},
          {"sd_deg", {h.sd_deg[0], h.sd_deg[1], h.sd_deg[2]}},
          {"speed_mean", h.speed_mean},
          {"speed_p50", h.speed_p50},
          {"speed_p90", h.speed_p90}};
}
json figures_json(const training::timing_figures& f) {
  json j = {{"minutes", f.minutes},
            {"aversions_per_min", f.aversions_per_min},
            {"focus_bouts_s", dist_json(f.focus)},
            {"aversion_bouts_s", dist_json(f.aversion)},
            {"eye_share_above", {f.share_above[0], f.share_above[1]}},
            {"eye_longest_at_limit_s", f.longest_at_limit_s},
            {"saccade_amplitude_deg", dist_json(f.saccade_amp)},
            {"saccade_peak_deg_s", dist_json(f.saccade_peak)},
            {"listening", head_json(f.listening, f.n_listening)},
            {"long_pauses", f.long_pauses},
            {"nods", f.nods},
            {"nod_share", f.nod_share},
            {"lid", {{"pitch_r", f.lid_pitch_r},
                     {"mean_level", f.lid_mean[0]},
                     {"mean_down", f.lid_mean[1]},
                     {"mean_up", f.lid_mean[2]},
                     {"frames", {f.lid_frames[0], f.lid_frames[1], f.lid_frames[2]}}}}};
  j["talking"] = head_json(f.talking, f.n_talking);
  j["head_voice"] = f.has_energy ? json{{"best_r", f.talking.best_r}, {"best_lag_s", f.talking.best_lag_s}} : json(nullptr);
  return j;
}

std::string deciles(const training::distribution& d) {
  std::string s;
  char b[32];
  for (int i = 0; i < 9; ++i) {
    std::snprintf(b, sizeof b, i ? " %.2f" : "%.2f", d.decile[i]);
    s += b;
  }
  return s;
}

// "  [calibration.md §N: V]" for the pooled block (cal != nullptr), "" otherwise.
std::string cal_note(const json* cal, std::initializer_list<const char*> keys, const char* prefix = "") {
  if (!cal) return "";
  std::string s, src;
  for (const char* k : keys) {
    if (!cal->contains(k)) continue;
    const json& v = cal->at(k);
    std::string val;
    if (v.at("value").is_array()) {
      for (const auto& x : v.at("value")) {
        char b[32];
        std::snprintf(b, sizeof b, "%s%g", val.empty() ? "" : " ", x.get<double>());
        val += b;
      }
    } else {
      char b[32];
      std::snprintf(b, sizeof b, "%g", v.at("value").get<double>());
      val = b;
    }
    s += (s.empty() ? "" : "; ") + std::string(k) + " " + val;
    src = v.at("source").get<std::string>();
  }
  return s.empty() ? "" : std::string("   [calibration.md ") + src + ": " + prefix + s + "]";
}

void print_figures(const char* who, const training::timing_figures& f, const training::timing_definitions& d,
                   const json* cal) {
  std::printf("%s (%.2f min)\n", who, f.minutes);
  std::string rate;
  if (cal && cal->contains("focus_bout_mean_s") && cal->contains("aversion_bout_mean_s")) {
    char b[96];
    std::snprintf(b, sizeof b, "   [calibration.md %s: 60 s / (focus + aversion bout mean) = %.1f]",
                  cal->at("focus_bout_mean_s").at("source").get<std::string>().c_str(),
                  60.0 / (cal->at("focus_bout_mean_s").at("value").get<double>() +
                          cal->at("aversion_bout_mean_s").at("value").get<double>()));
    rate = b;
  }
  std::printf("  aversions per minute            %.2f%s\n", f.aversions_per_min, rate.c_str());
  std::printf("  focus bouts: n %zu, mean %.2f s, deciles %s s%s\n", f.focus.n, f.focus.mean, deciles(f.focus).c_str(),
              cal_note(cal, {"focus_bout_mean_s", "focus_bout_deciles_s"}).c_str());
  std::printf("  aversion bouts: n %zu, mean %.2f s, deciles %s s%s\n", f.aversion.n, f.aversion.mean,
              deciles(f.aversion).c_str(), cal_note(cal, {"aversion_bout_mean_s", "aversion_bout_deciles_s"}).c_str());
  std::printf("  eye-in-head eccentricity > %g deg / > %g deg: %.4f / %.4f of eye frames%s\n", d.eccentricity_deg[0],
              d.eccentricity_deg[1], f.share_above[0], f.share_above[1],
              cal_note(cal, {"customary_eye_range_deg"}).c_str());
  std::printf("  longest run at the motor limit  %.2f s\n", f.longest_at_limit_s);
  std::printf("  saccades (> %g deg/s): n %zu, amplitude p99 %.1f max %.1f deg, peak speed p99 %.0f max %.0f deg/s%s\n",
              d.saccade_speed_deg_s, f.saccade_amp.n, f.saccade_amp.p99, f.saccade_amp.max, f.saccade_peak.p99,
              f.saccade_peak.max, cal_note(cal, {"eye_amplitude_saturation_deg", "saccade_peak_velocity_deg_s"}).c_str());
  if (f.has_energy)
    std::printf("  head vs voice, own turns >= %g s (%zu): r %.3f at lag %+.3f s (+ = head leads)%s\n",
                d.talking_turn_min_s, f.n_talking, f.talking.best_r, f.talking.best_lag_s,
                cal_note(cal, {"head_speed_energy_r", "head_lead_s"}).c_str());
  else
    std::printf("  head vs voice: n/a (no audio)\n");
  std::printf("  head sd pitch/yaw/roll, speed mean/p50/p90: speaking (%zu turns) %.2f/%.2f/%.2f deg, %.1f/%.1f/%.1f deg/s;"
              " listening (%zu turns) %.2f/%.2f/%.2f deg, %.1f/%.1f/%.1f deg/s\n",
              f.n_talking, f.talking.sd_deg[0], f.talking.sd_deg[1], f.talking.sd_deg[2], f.talking.speed_mean,
              f.talking.speed_p50, f.talking.speed_p90, f.n_listening, f.listening.sd_deg[0], f.listening.sd_deg[1],
              f.listening.sd_deg[2], f.listening.speed_mean, f.listening.speed_p50, f.listening.speed_p90);
  std::printf("  nods at the partner's long pauses: %zu of %zu (%.2f)\n", f.nods, f.long_pauses, f.nod_share);
  std::printf("  lid closure vs eye pitch: r %.3f; mean %.3f level (|pitch| <= %g deg, %zu eye frames), %.3f down"
              " (> %g deg, %zu), %.3f up (< -%g deg, %zu)%s\n",
              f.lid_pitch_r, f.lid_mean[0], d.lid_level_deg, f.lid_frames[0], f.lid_mean[1], d.lid_down_deg,
              f.lid_frames[1], f.lid_mean[2], d.lid_down_deg, f.lid_frames[2],
              cal_note(cal, {"lid_gaze_gain_down", "lid_gaze_gain_up"}).c_str());
}

int run_stats(cli::args& a) {
  std::string err;
  if (!a.parse({"--targets", "--json"}, {"--no-audio"}, err)) return cli::bad_input(err);
  if (a.positional().size() != 1) return cli::bad_input("stats needs one ANIMATION.json (see --help)");
  const std::string path = a.positional()[0];
  const std::string tpath = a.get("--targets", S3GAZE_HUMAN_TIMING_TARGETS);
  auto ttext = io::read_file(tpath);
  if (!ttext) return cli::bad_input(ttext.err().message());
  json targets = json::parse(*ttext, nullptr, false);
  if (targets.is_discarded()) return cli::bad_input(tpath + ": not valid JSON");
  training::timing_definitions def;
  if (!load_definitions(targets, def, err)) return cli::bad_input(tpath + ": " + err);
  if (!targets.contains("calibration") || !targets["calibration"].is_object())
    return cli::bad_input(tpath + ": /calibration: missing or not an object");

  auto anim = io::read_animation_json(path);
  if (!anim) return cli::bad_input(anim.err().message());
  if (anim->agents.size() != 2)
    return cli::bad_input(path + ": /agents: the statistics need a two-party dialogue (2 agents), found " +
                          std::to_string(anim->agents.size()));
  const double fps = anim->fps;
  const std::filesystem::path base = std::filesystem::path(path).parent_path();
  training::timing_raw pooled;
  json out = {{"animation", path}, {"fps", fps}, {"agents", json::array()}};
  std::vector<training::timing_figures> figs;
  for (std::size_t s = 0; s < 2; ++s) {
    const auto& ag = anim->agents[s];
    std::vector<float> energy;
    if (!a.has("--no-audio") && !ag.audio.empty()) {
      const std::string apath = (base / ag.audio).string();
      auto w = io::read_audio_16k(apath);
      if (!w) return cli::bad_input(w.err().message());
      energy = energy_at_frames(w->samples, ag.frames.size(), fps);
    }
    training::timing_raw raw;
    if (training::measure_agent(ag.frames, anim->agents[1 - s].frames, energy, fps, def, raw) != status::ok)
      return cli::bad_input(path + ": agent '" + ag.name + "': too few frames for the statistics");
    pooled.append(raw);
    figs.push_back(training::summarize(raw));
    json j = figures_json(figs.back());
    j["name"] = ag.name;
    out["agents"].push_back(j);
  }
  const training::timing_figures pf = training::summarize(pooled);
  out["pooled"] = figures_json(pf);
  out["definitions"] = targets.at("definitions");
  const ik::eye_limits lim = motion::controller_params{}.eye_limits;  // the motor range the limit runs use
  out["eye_motor_range_deg"] = {{"yaw", rad2deg(lim.yaw_max)}, {"pitch_up", rad2deg(lim.pitch_up)},
                                {"pitch_down", rad2deg(lim.pitch_down)}};
  const json& cal = targets.at("calibration");
  for (std::size_t s = 0; s < 2; ++s) print_figures(("agent " + anim->agents[s].name).c_str(), figs[s], def, nullptr);
  print_figures("pooled, beside the calibration values", pf, def, &cal);
  std::printf("eye motor range (motion::controller_params): yaw +-%g deg, pitch %g up / %g down; at the limit = within %g deg\n",
              rad2deg(lim.yaw_max), rad2deg(lim.pitch_up), rad2deg(lim.pitch_down), def.at_limit_within_deg);
  if (a.has("--json")) {
    auto r = io::atomic_write_file(a.get("--json"), out.dump(1) + "\n");
    if (!r) {
      std::fprintf(stderr, "s3gaze-train: error: %s\n", r.err().message().c_str());
      return cli::k_exit_failure;
    }
  }
  return cli::k_exit_ok;
}

}  // namespace

S3GAZE_REGISTER_COMMAND(stats, "human-timing statistics of an animation JSON beside the calibration values",
                        k_stats_usage, run_stats);
