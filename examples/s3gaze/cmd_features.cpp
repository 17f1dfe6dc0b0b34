// SPDX-License-Identifier: MIT
// `s3gaze features IN.wav -o OUT.json`: the audio front end's features at 100 frames/s.
// The same extractor (audio::feature_extractor<>) feeds the pipeline and the trainers.
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <s3gaze/audio/features.hpp>
#include <s3gaze/io/file.hpp>
#include <s3gaze/io/wav.hpp>

#include "command.hpp"

namespace {

template <class P>
std::vector<s3gaze::audio::feature_frame> extract(const std::vector<float>& x) {
  static s3gaze::audio::feature_extractor<P> fx;
  std::vector<s3gaze::audio::feature_frame> out(fx.frame_count(x.size()));
  out.resize(fx.run(s3gaze::span<const float>(x), s3gaze::span<s3gaze::audio::feature_frame>(out)));
  return out;
}

template <std::size_t N>
nlohmann::json rows(const std::vector<s3gaze::audio::feature_frame>& fr, float const (s3gaze::audio::feature_frame::*m)[N]) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& f : fr) {
    nlohmann::json r = nlohmann::json::array();
    for (std::size_t i = 0; i < N; ++i) r.push_back((f.*m)[i]);
    a.push_back(std::move(r));
  }
  return a;
}

int run_features(s3gaze::cli::args& a) {
  std::string err;
  if (!a.parse({"-o", "--output", "--channel"}, {"--float-scale", "--help"}, err)) return s3gaze::cli::bad_input(err);
  if (a.has("--help")) {
    std::printf("%s\n", s3gaze::cli::registry()["features"].usage);
    return 0;
  }
  if (a.positional().size() != 1) return s3gaze::cli::bad_input("features: expected one input WAV (see s3gaze features --help)");
  const std::string out_path = a.has("-o") ? a.get("-o") : a.get("--output");
  if (out_path.empty()) return s3gaze::cli::bad_input("features: missing -o OUT.json");
  s3gaze::io::wav_options opt;
  if (a.has("--channel")) {
    try {
      opt.channel = std::stoi(a.get("--channel"));
    } catch (...) {
      return s3gaze::cli::bad_input("features: --channel needs a number");
    }
  }
  const std::string in = a.positional()[0];
  auto w = s3gaze::io::read_wav_16k(in, opt);
  if (!w) return s3gaze::cli::bad_input(w.err().message());
  const auto& x = w->samples;
  const auto fr = a.has("--float-scale") ? extract<s3gaze::audio::float_scale_features>(x)
                                         : extract<s3gaze::audio::default_features>(x);
  using ff = s3gaze::audio::feature_frame;
  nlohmann::json j;
  j["source"] = in;
  j["frame_rate"] = 100;
  j["frame_length_s"] = 0.025;
  j["first_frame_centre_s"] = 0.0125;
  j["num_frames"] = fr.size();
  j["input_sample_rate"] = w->sample_rate;
  j["input_scale"] = a.has("--float-scale") ? 1.0 : 32768.0;
  j["mfcc"] = rows(fr, &ff::mfcc);
  j["logfbank"] = rows(fr, &ff::logfbank);
  j["ssc"] = rows(fr, &ff::ssc);
  j["mel"] = rows(fr, &ff::mel);
  nlohmann::json e = nlohmann::json::array(), f0 = nlohmann::json::array(), v = nlohmann::json::array(),
                 s = nlohmann::json::array();
  for (const auto& f : fr) {
    e.push_back(f.energy_db);
    f0.push_back(f.f0_hz);
    v.push_back(f.voiced);
    s.push_back(f.speech);
  }
  j["energy_db"] = std::move(e);
  j["f0_hz"] = std::move(f0);
  j["voiced"] = std::move(v);
  j["speech"] = std::move(s);
  auto r = s3gaze::io::atomic_write_file(out_path, j.dump());
  if (!r) {
    std::fprintf(stderr, "s3gaze: error: %s\n", r.err().message().c_str());
    return s3gaze::cli::k_exit_failure;
  }
  return 0;
}

}  // namespace

S3GAZE_REGISTER_COMMAND(features, "extract speech features (100 frames/s) to JSON",
                        "usage: s3gaze features IN.wav -o OUT.json [--channel N] [--float-scale]\n"
                        "  Reads a WAV (PCM 8/16/24/32, float 32/64, any rate: resampled to 16 kHz;\n"
                        "  all channels averaged unless --channel N, 0-based: 0 is the first channel)\n"
                        "  and writes frame_rate, mfcc [F][13],\n"
                        "  logfbank [F][26], ssc [F][26], mel [F][64], energy_db, f0_hz, voiced, speech.\n"
                        "  --float-scale: psf features of samples in [-1, 1] instead of int16 scale.\n"
                        "  Exit codes: 0 ok, 2 bad input (message names file, place, problem), 1 failure.",
                        run_features);
