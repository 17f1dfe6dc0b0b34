// SPDX-License-Identifier: MIT
// tests/embedded/test_embedded_config.cpp: pipeline<embedded_config> (the Cortex-M7
// configuration, docs/embedded.md) is the default pipeline with smaller capacities only: on the
// two dialogue tracks it gives the same frames, bit for bit, as default_config. Built with
// S3GAZE_NET_NO_SIMD so that default_config's networks run the scalar kernels, which the
// embedded configuration's net::cortex_m_kernels reproduce bit for bit (checked below; the SIMD
// kernels differ from them by rounding).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <type_traits>
#include <vector>

#include <s3gaze/core/rng.hpp>

#include <s3gaze/io/wav.hpp>
#include <s3gaze/pipeline/embedded_config.hpp>

#include "../../embedded/clip_run.hpp"

namespace sp = s3gaze::pipeline;

namespace {

template <class Scene>
Scene scene_like_image() {
  const auto e = s3gaze::embedded_run::make_scene();
  Scene sc;
  for (const auto& a : e.agents) sc.agents.push_back(a);
  for (const auto& h : e.hotspots) {
    typename Scene::hotspot_type g;
    g.name = h.name;
    for (const auto& k : h.keys) g.keys.push_back(k);
    sc.hotspots.push_back(g);
  }
  return sc;
}

bool same_bits(const sp::agent_frame& x, const sp::agent_frame& y) {
  return std::memcmp(x.head, y.head, sizeof x.head) == 0 &&
         std::memcmp(x.eye_left, y.eye_left, sizeof x.eye_left) == 0 &&
         std::memcmp(x.eye_right, y.eye_right, sizeof x.eye_right) == 0 &&
         std::memcmp(x.look_at, y.look_at, sizeof x.look_at) == 0 && x.state == y.state &&
         std::memcmp(&x.p_avert, &y.p_avert, 4) == 0 && std::memcmp(&x.blink, &y.blink, 4) == 0 &&
         x.target == y.target && std::memcmp(&x.speech, &y.speech, 4) == 0 &&
         std::memcmp(x.lid, y.lid, sizeof x.lid) == 0;
}

// Streams the tracks in hops of 160 samples (as the image does) and then finishes.
template <class Config>
std::vector<sp::agent_frame> stream(const std::vector<float>& a, const std::vector<float>& b) {
  using P = sp::pipeline<Config>;
  auto p = std::make_unique<P>();
  sp::run_inputs in;
  in.fps = s3gaze::embedded_run::k_fps;
  in.seed = s3gaze::embedded_run::k_seed;
  REQUIRE(p->init(scene_like_image<typename P::scene_type>(), in) == s3gaze::status::ok);
  std::vector<sp::agent_frame> all, buf(p->max_frames(160) * 2);
  for (std::size_t off = 0; off + 160 <= a.size(); off += 160) {
    const s3gaze::span<const float> tr[2] = {s3gaze::span<const float>(a.data() + off, 160),
                                             s3gaze::span<const float>(b.data() + off, 160)};
    const auto r = p->process(s3gaze::span<const s3gaze::span<const float>>(tr, 2), buf);
    REQUIRE(r.st == s3gaze::status::ok);
    all.insert(all.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.frames * 2));
  }
  buf.resize(p->frames_left() * 2);
  const auto r = p->finish(buf);
  REQUIRE(r.st == s3gaze::status::ok);
  all.insert(all.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.frames * 2));
  return all;
}

}  // namespace

TEST_CASE("embedded_config gives default_config's frames bit for bit on the dialogue tracks") {
  auto a = s3gaze::io::read_wav_16k(S3GAZE_TEST_DATA_DIR "/audio/dialogue_speakerA.wav");
  auto b = s3gaze::io::read_wav_16k(S3GAZE_TEST_DATA_DIR "/audio/dialogue_speakerB.wav");
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  const std::size_t n = std::min(a->samples.size(), b->samples.size()) / 160 * 160;
  REQUIRE(n >= 10 * 16000);
  a->samples.resize(n);
  b->samples.resize(n);
  const auto emb = stream<sp::embedded_config>(a->samples, b->samples);
  const auto def = stream<sp::default_config>(a->samples, b->samples);
  REQUIRE(emb.size() == def.size());
  REQUIRE(emb.size() == 2 * static_cast<std::size_t>(std::ceil(n * 30.0 / 16000.0)));
  std::size_t differ = 0, averted = 0, speaking = 0;
  for (std::size_t i = 0; i < emb.size(); ++i) {
    differ += same_bits(emb[i], def[i]) ? 0 : 1;
    averted += emb[i].state == 1 ? 1 : 0;
    speaking += emb[i].speech > 0.5f ? 1 : 0;
  }
  CHECK(differ == 0);
  // The clip exercises the models: both gaze states and speech occur.
  CHECK(averted > 0);
  CHECK(averted < emb.size());
  CHECK(speaking > 0);
}

TEST_CASE("embedded_config is sized for one or two agents") {
  using E = sp::pipeline<sp::embedded_config>;
  using D = sp::pipeline<>;
  STATIC_REQUIRE(E::k_max_agents == 2);
  // The host object size (64-bit) is a loose check; the Cortex-M7 link enforces 512 KB.
  CHECK(sizeof(E) < 420u * 1024u);
  CHECK(sizeof(E) * 4 < sizeof(D));
}

// ---- net::cortex_m_kernels: bit-identical to the scalar reference ----

namespace {

template <class S, std::size_t Rows>
void check_gemv2_bits(std::size_t n1, std::size_t n2, bool with_init) {
  s3gaze::rng g(Rows * 131 + n1 * 7 + n2);
  std::vector<typename S::type> w1(Rows * n1 + 1), w2(Rows * n2 + 1);
  std::vector<float> x1(n1 + 1), x2(n2 + 1), init(Rows), ys(Rows), yc(Rows);
  for (auto& v : w1) v = s3gaze::net::narrow<S>(static_cast<float>(g.uniform(-0.3, 0.3)));
  for (auto& v : w2) v = s3gaze::net::narrow<S>(static_cast<float>(g.uniform(-0.3, 0.3)));
  for (auto& v : x1) v = static_cast<float>(g.normal(0.0, 1.0));
  for (auto& v : x2) v = static_cast<float>(g.normal(0.0, 1.0));
  for (auto& v : init) v = static_cast<float>(g.normal(0.0, 1.0));
  const float* in = with_init ? init.data() : nullptr;
  s3gaze::net::scalar_kernels::gemv2<S, Rows>(ys.data(), in, w1.data(), x1.data(), n1, w2.data(), x2.data(), n2);
  s3gaze::net::cortex_m_kernels::gemv2<S, Rows>(yc.data(), in, w1.data(), x1.data(), n1, w2.data(), x2.data(), n2);
  double mag = 0;
  for (float v : ys) mag = std::max(mag, static_cast<double>(std::fabs(v)));
  CHECK(mag > 0.1);  // the sums are not trivially zero
  CHECK(std::memcmp(ys.data(), yc.data(), Rows * sizeof(float)) == 0);
  // The reversed-column variant the recurrent layers alternate with: the same sums too.
  s3gaze::net::cortex_m_kernels::gemv2<S, Rows, true>(yc.data(), in, w1.data(), x1.data(), n1, w2.data(), x2.data(), n2);
  CHECK(std::memcmp(ys.data(), yc.data(), Rows * sizeof(float)) == 0);
}

// Streams `frames` frames of deterministic inputs through a generated model with the scalar
// and with the Cortex-M kernels; returns the number of outputs compared (all must be equal).
struct scalar_opts : sp::embedded::net_options {
  using kernels = s3gaze::net::scalar_kernels;
};

template <class Weights>
std::size_t compare_models(std::size_t frames) {
  using MS = typename sp::embedded::weights<Weights, scalar_opts>::model;
  using MC = typename sp::embedded::weights<Weights>::model;
  STATIC_REQUIRE(std::is_same<typename MC::options_type::kernels, s3gaze::net::cortex_m_kernels>::value);
  auto ms = std::make_unique<MS>();
  auto mc = std::make_unique<MC>();
  ms->template bind<sp::embedded::weights<Weights, scalar_opts>>();
  mc->template bind<sp::embedded::weights<Weights>>();
  s3gaze::rng g(5);
  std::vector<float> x(Weights::k_input_size);
  float ys[Weights::k_output_size], yc[Weights::k_output_size];
  std::size_t compared = 0;
  for (std::size_t t = 0; t < frames; ++t) {
    for (std::size_t k = 0; k < x.size(); ++k)
      x[k] = Weights::input_mean[k] + Weights::input_std[k] * static_cast<float>(g.normal(0.0, 1.0));
    const bool a = ms->forward(x.data(), ys);
    const bool b = mc->forward(x.data(), yc);
    REQUIRE(a == b);
    if (!a) continue;
    ++compared;
    if (std::memcmp(ys, yc, sizeof ys) != 0) return 0;
  }
  return compared;
}

}  // namespace

TEST_CASE("cortex_m_kernels' mat-vec is bit-identical to scalar_kernels (fp32, bf16, fp16)", "[net]") {
  check_gemv2_bits<s3gaze::net::fp32, 128>(134, 32, true);   // aversion_v1's LSTM step
  check_gemv2_bits<s3gaze::net::fp32, 64>(73, 0, false);
  check_gemv2_bits<s3gaze::net::fp32, 16>(1, 1, true);
  check_gemv2_bits<s3gaze::net::bf16, 128>(65, 31, true);
  check_gemv2_bits<s3gaze::net::fp16, 48>(33, 17, false);
}

TEST_CASE("the default networks give the same bits with cortex_m_kernels as with scalar_kernels", "[net]") {
  CHECK(compare_models<s3gaze::models::aversion_v1>(400) == 400);
  // rhythm_v1 has an 16-frame lookahead (bidirectional + attention): the first frames emit nothing.
  CHECK(compare_models<s3gaze::models::rhythm_v1>(400) == 400 - 16);
}
