// The embedded default models (models/s3gaze/models/aversion_v1.hpp, rhythm_v1.hpp) compute
// the trained PyTorch networks: a held-out input sequence of the corpus (raw features as
// `s3gaze dump_features` wrote them) and PyTorch's outputs on it are in
// tests/data/models/*_check.json (models/recipes/make_check.py).
#include <catch2/catch.hpp>

#include <cmath>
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
TEST_CASE("rhythm_v1 header reproduces the trained PyTorch network (offline)", "[models][embedded]") {
  using W = s3gaze::models::rhythm_v1;
  using M = W::model;
  const nlohmann::json j = load_check("rhythm_v1_check.json");
  const std::size_t n = j["input"].size();
  std::vector<float> x;
  for (auto& row : j["input"]) {
    REQUIRE(row.size() == 71);
    for (auto& v : row) x.push_back(v.get<float>());
  }
  auto m = std::make_unique<M>();
  m->bind<W>();
  aligned_floats ws(M::workspace_floats(n));
  std::vector<float> y(n * 3);
  REQUIRE(m->forward_sequence(x.data(), n, y.data(), s3gaze::span<float>(ws.p, M::workspace_floats(n))) ==
          s3gaze::status::ok);
  double max_err = 0, max_ref = 0;
  for (std::size_t t = 0; t < n; ++t)
    for (int a = 0; a < 3; ++a) {
      const double ref = j["output"][t][a].get<double>();
      max_err = std::max(max_err, std::abs(double(y[t * 3 + a]) - ref));
      max_ref = std::max(max_ref, std::abs(ref));
    }
  INFO("max |C++ - torch| = " << max_err << " rad, max |output| " << max_ref);
  REQUIRE(max_ref > 1e-3);      // the reference is not all zeros (about 0.06 deg)
  REQUIRE(max_err < 1e-5);      // radians: 1e-5 rad = 0.0006 deg
}
#endif
