// SPDX-License-Identifier: MIT
// embedded/clip_run.hpp: what the Cortex-M7 image and its host reference both run, so the two
// differ only in the compiler, the C library and the CPU: pipeline<embedded_config> over a
// two-agent scene (the character and its conversational partner, facing each other 1.2 m
// apart, one hotspot), fed one 10 ms hop (160 samples per agent) per process() call, its frames
// serialised as k_record_floats little-endian floats per agent per frame.
//
// The input stream is int16 samples at 16 kHz, the two agents' tracks interleaved (A, B, A, B,
// ...); each sample becomes x / 32768 in [-1, 1).
#pragma once

#include <cstddef>
#include <cstdint>

#include <s3gaze/pipeline/embedded_config.hpp>

namespace s3gaze::embedded_run {

#if defined(S3GAZE_CM7_SCALAR_KERNELS)
// Measurement variant (scripts/build-embedded.sh with S3GAZE_CM7_KERNELS=scalar): the networks
// on the scalar reference kernels instead of net::cortex_m_kernels (the same bits, slower).
struct scalar_net_options : pipeline::embedded::net_options {
  using kernels = net::scalar_kernels;
};
struct config : pipeline::embedded_config {
  using aversion = gaze::net_aversion_policy<pipeline::embedded::weights<models::aversion_v1, scalar_net_options>>;
  using rhythm = pipeline::net_rhythm<pipeline::embedded::weights<models::rhythm_v1, scalar_net_options>>;
};
#else
using config = pipeline::embedded_config;
#endif
using pipeline_type = pipeline::pipeline<config>;
using scene_type = pipeline_type::scene_type;

inline constexpr std::size_t k_agents = 2;
inline constexpr std::size_t k_hop = 160;
inline constexpr double k_fps = 30.0;
inline constexpr std::uint64_t k_seed = 7;
/// Words and tags a caller may push while streaming (room reserved by init() in the arena).
inline constexpr std::size_t k_stream_words = 32;
inline constexpr std::size_t k_stream_tags = 8;
/// Fields of one agent_frame as written: head[3], eye_left[2], eye_right[2], look_at[3], state,
/// p_avert, blink, target, speech.
inline constexpr std::size_t k_record_floats = 15;
/// Largest frames one hop can release (max_frames(160) at 30 fps is 2).
inline constexpr std::size_t k_max_frames_per_hop = 4;

inline scene_type make_scene() noexcept {
  scene_type sc;
  gaze::agent a, b;
  a.name = "robot";
  a.position = vec3(-0.6f, 1.6f, 0.f);
  a.facing = vec3(1.f, 0.f, 0.f);
  b.name = "partner";
  b.position = vec3(0.6f, 1.7f, 0.f);
  b.facing = vec3(-1.f, 0.f, 0.f);
  sc.agents.push_back(a);
  sc.agents.push_back(b);
  scene_type::hotspot_type h;
  h.name = "poster";
  h.keys.push_back({0.0, vec3(0.f, 1.9f, 2.2f), 0.4f});
  sc.hotspots.push_back(h);
  return sc;
}

inline status start(pipeline_type& p, allocator& arena) noexcept {
  pipeline::run_inputs in;
  in.fps = k_fps;
  in.seed = k_seed;
  in.stream_word_capacity = k_stream_words;
  in.stream_tag_capacity = k_stream_tags;
  return p.init(make_scene(), in, arena);
}

/// De-interleaves one hop of int16 pairs into the two agents' float blocks.
inline void to_float(const std::int16_t* pcm, std::size_t n, float* a, float* b) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = static_cast<float>(pcm[2 * i]) * (1.0f / 32768.0f);
    b[i] = static_cast<float>(pcm[2 * i + 1]) * (1.0f / 32768.0f);
  }
}

inline void to_record(const pipeline::agent_frame& f, float* r) noexcept {
  r[0] = f.head[0];
  r[1] = f.head[1];
  r[2] = f.head[2];
  r[3] = f.eye_left[0];
  r[4] = f.eye_left[1];
  r[5] = f.eye_right[0];
  r[6] = f.eye_right[1];
  r[7] = f.look_at[0];
  r[8] = f.look_at[1];
  r[9] = f.look_at[2];
  r[10] = static_cast<float>(f.state);
  r[11] = f.p_avert;
  r[12] = f.blink;
  r[13] = static_cast<float>(f.target);
  r[14] = f.speech;
}

}  // namespace s3gaze::embedded_run
