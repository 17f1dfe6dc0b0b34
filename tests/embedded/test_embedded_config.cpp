// tests/embedded/test_embedded_config.cpp: pipeline<embedded_config> (the Cortex-M7
// configuration, docs/embedded.md) is the default pipeline with smaller capacities only: on the
// two dialogue tracks it gives the same frames, bit for bit, as default_config. Built with
// S3GAZE_NET_NO_SIMD so that default_config's networks run the scalar kernels the embedded
// configuration names (the SIMD kernels differ from them by rounding).
#include <catch2/catch.hpp>

#include <cstring>
#include <memory>
#include <vector>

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
         x.target == y.target && std::memcmp(&x.speech, &y.speech, 4) == 0;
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
