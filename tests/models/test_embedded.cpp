// SPDX-License-Identifier: MIT
// The embedded default models (models/s3gaze/models/aversion_v1.hpp, rhythm_v1.hpp) compute
// the trained PyTorch networks: a held-out input sequence of the corpus (raw features as
// `s3gaze-train dump_features` wrote them) and PyTorch's outputs on it are in
// tests/data/models/*_check.json (models/recipes/make_check.py).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#if __has_include(<s3gaze/models/aversion_v1.hpp>)
#include <s3gaze/models/aversion_v1.hpp>
#define S3GAZE_HAVE_AVERSION_V1 1
#endif
#if __has_include(<s3gaze/models/rhythm_v1.hpp>)
#include <s3gaze/models/rhythm_v1.hpp>
#define S3GAZE_HAVE_RHYTHM_V1 1
#endif

namespace {

nlohmann::json load_check(const std::string& name) {
  std::ifstream f(std::string(S3GAZE_TEST_DATA_DIR) + "/models/" + name);
  REQUIRE(f.good());
  std::stringstream ss;
  ss << f.rdbuf();
  nlohmann::json j = nlohmann::json::parse(ss.str());
  REQUIRE(j.at("input").size() > 100);
  REQUIRE(j.at("input").size() == j.at("output").size());
  return j;
}

struct aligned_floats {
  float* p = nullptr;
  explicit aligned_floats(std::size_t n) {
    p = static_cast<float*>(std::aligned_alloc(64, ((n * sizeof(float) + 63) / 64) * 64));
  }
  ~aligned_floats() { std::free(p); }
};

}  // namespace

#ifdef S3GAZE_HAVE_AVERSION_V1
TEST_CASE("aversion_v1 header reproduces the trained PyTorch network", "[models][embedded]") {
  using W = s3gaze::models::aversion_v1;
  const nlohmann::json j = load_check("aversion_v1_check.json");
  auto m = std::make_unique<W::model>();
  m->bind<W>();
  m->reset();
  const std::size_t n = j["input"].size();
  double max_err = 0;
  std::size_t agree = 0;
  for (std::size_t t = 0; t < n; ++t) {
    std::vector<float> x = j["input"][t].get<std::vector<float>>();
    REQUIRE(x.size() == 134);
    float p = -1.f;
    REQUIRE(m->forward(x.data(), &p));
    const double ref = j["output"][t].get<double>();
    max_err = std::max(max_err, std::abs(double(p) - ref));
    agree += (p > 0.5f) == (j["teacher"][t].get<int>() == 1);
  }
  INFO("max |C++ - torch| = " << max_err << ", agreement with the teacher " << double(agree) / n);
  // float32 LSTM over 300 steps, different summation order than torch's MKL: 1e-4 on a
  // probability is far below any decision-relevant difference and far above float noise.
  REQUIRE(max_err < 1e-4);
  REQUIRE(std::string(W::k_metrics).find("frame_accuracy") != std::string::npos);
}
#endif

#ifdef S3GAZE_HAVE_RHYTHM_V1
TEST_CASE("rhythm_v1 header reproduces the trained PyTorch network (streaming form)", "[models][embedded]") {
  // The network runs in its streaming form (backward pass over 8 frames of lookahead,
  // attention window 23 back / 8 ahead), which is what train_rhythm.py trains and make_check.py
  // evaluates. Frames whose context reaches past the end of the check sequence (the last
  // k_latency) are handled differently at the very end (torch: the sequence ends; C++: the
  // stream is still open) and are not compared.
  using W = s3gaze::models::rhythm_v1;
  using M = W::model;
  const nlohmann::json j = load_check("rhythm_v1_check.json");
  const std::size_t n = j["input"].size();
  REQUIRE(n > M::k_latency + 100);
  auto m = std::make_unique<M>();
  m->bind<W>();
  std::vector<float> y;
  float out[3];
  for (auto& row : j["input"]) {
    REQUIRE(row.size() == M::k_in);
    float x[M::k_in];
    for (std::size_t i = 0; i < M::k_in; ++i) x[i] = row[i].get<float>();
    if (m->forward(x, out)) y.insert(y.end(), out, out + 3);
  }
  REQUIRE(y.size() == 3 * (n - M::k_latency));
  double max_err = 0, max_ref = 0;
  for (std::size_t t = 0; t + M::k_latency < n; ++t)
    for (int a = 0; a < 3; ++a) {
      const double ref = j["output"][t][a].get<double>();
      max_err = std::max(max_err, std::abs(double(y[t * 3 + a]) - ref));
      max_ref = std::max(max_ref, std::abs(ref));
    }
  INFO("max |C++ - torch| = " << max_err << " rad, max |output| " << max_ref);
  REQUIRE(max_ref > 1e-3);      // the reference is not all zeros
  REQUIRE(max_err < 1e-5);      // radians: 1e-5 rad = 0.0006 deg
}
#endif

#if defined(S3GAZE_HAVE_AVERSION_V1) && defined(S3GAZE_HAVE_RHYTHM_V1)
TEST_CASE("the default model headers are a regeneration of the committed sources", "[models][embedded]") {
  // models/recipes/export_models.sh (export_weights.py and export_fits.py on models/data/*.json)
  // into the build tree, byte-compared with models/s3gaze/models/{aversion_v1,rhythm_v1,
  // rhythm_slot_fit,dwell_fit}.hpp and training/s3gaze/training/{teacher_fit,cue_teacher_fit}.hpp.
  namespace fs = std::filesystem;
  const std::string out = fs::absolute("regenerated_models").string();
  fs::remove_all(out);
  fs::create_directories(out);
  const std::string cmd = "OUT_DIR='" + out + "' sh " + std::string(S3GAZE_SOURCE_DIR) +
                          "/models/recipes/export_models.sh > regenerated_models.log 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  auto slurp = [](const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    REQUIRE(f.good());
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  };
  struct generated {
    const char* fresh;      // under `out`
    const char* committed;  // under the source tree
    std::size_t min_size;
  };
  const generated headers[] = {
      {"aversion_v1.hpp", "models/s3gaze/models/aversion_v1.hpp", 10000},
      {"rhythm_v1.hpp", "models/s3gaze/models/rhythm_v1.hpp", 10000},
      {"rhythm_slot_fit.hpp", "models/s3gaze/models/rhythm_slot_fit.hpp", 1000},
      {"dwell_fit.hpp", "models/s3gaze/models/dwell_fit.hpp", 500},
      {"training/teacher_fit.hpp", "training/s3gaze/training/teacher_fit.hpp", 1000},
      {"training/cue_teacher_fit.hpp", "training/s3gaze/training/cue_teacher_fit.hpp", 1000},
  };
  for (const generated& h : headers) {
    const std::string a = slurp(out + "/" + h.fresh);
    const std::string b = slurp(std::string(S3GAZE_SOURCE_DIR) + "/" + h.committed);
    INFO(h.committed);
    REQUIRE(a.size() > h.min_size);
    REQUIRE(a == b);
  }
}
#endif
