// SPDX-License-Identifier: MIT
// Shared helpers for tests/audio (data loading).
#pragma once

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <s3gaze/audio/features.hpp>
#include <s3gaze/io/wav.hpp>

namespace audio_test {

inline std::string data(const std::string& name) {
  return std::string(S3GAZE_TEST_DATA_DIR) + "/audio/" + name;
}

inline std::vector<float> load_wav(const std::string& name) {
  auto r = s3gaze::io::read_wav(data(name));
  if (!r) return {};
  return r->samples;
}

inline nlohmann::json load_json(const std::string& name) {
  std::ifstream f(data(name));
  if (!f) return nlohmann::json();
  std::stringstream ss;
  ss << f.rdbuf();
  return nlohmann::json::parse(ss.str(), nullptr, false);
}

template <class P = s3gaze::audio::default_features>
inline std::vector<s3gaze::audio::feature_frame> extract(const std::vector<float>& x) {
  static s3gaze::audio::feature_extractor<P> fx;  // large object: keep it off the stack
  std::vector<s3gaze::audio::feature_frame> out(fx.frame_count(x.size()));
  const std::size_t n = fx.run(s3gaze::span<const float>(x), s3gaze::span<s3gaze::audio::feature_frame>(out));
  out.resize(n);
  return out;
}

struct grid_row {
  double t;
  double f0;
  bool voiced;
  double intensity;  // NaN when undefined
};
inline std::vector<grid_row> load_grid(const std::string& name) {
  std::ifstream f(data(name));
  std::vector<grid_row> rows;
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'k') continue;
    std::stringstream ss(line);
    std::string k, t, f0, v, in;
    std::getline(ss, k, ',');
    std::getline(ss, t, ',');
    std::getline(ss, f0, ',');
    std::getline(ss, v, ',');
    std::getline(ss, in, ',');
    grid_row r;
    r.t = std::stod(t);
    r.f0 = std::stod(f0);
    r.voiced = v == "1";
    r.intensity = (in == "nan" || in.empty()) ? std::nan("") : std::stod(in);
    rows.push_back(r);
  }
  return rows;
}

struct turn {
  char speaker;
  double start_s, end_s;
};
inline std::vector<turn> load_turns() {
  std::ifstream f(data("dialogue_turns.csv"));
  std::vector<turn> t;
  std::string line;
  std::getline(f, line);
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string s, a, b;
    std::getline(ss, s, ',');
    std::getline(ss, a, ',');
    std::getline(ss, b, ',');
    t.push_back(turn{s[0], std::stod(a), std::stod(b)});
  }
  return t;
}

}  // namespace audio_test
