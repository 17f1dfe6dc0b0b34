// example_custom_policy: specialising the pipeline at compile time: a custom aversion policy
// (a shy character who looks away whenever it listens) and the simple animator with
// different IK weights (head takes more of each gaze shift).
//   example_custom_policy examples/data/demo/scene.json out.json
#include <cstdio>
#include <memory>
#include <vector>

#include <s3gaze/io/animation.hpp>
#include <s3gaze/io/pipeline_inputs.hpp>
#include <s3gaze/pipeline/pipeline.hpp>

// An aversion policy: reset(seed) and operator()(134 features) -> p_avert
// (layout in gaze/aversion_features.hpp).
struct shy_aversion {
  void reset(std::uint64_t) noexcept { m_p = 0.f; }
  float operator()(const float* x) noexcept {
    const bool speaking = x[s3gaze::gaze::aversion_feature::k_own_speaking] > 0.5f;
    const bool partner = x[s3gaze::gaze::aversion_feature::k_partner_speaking] > 0.5f;
    const float target = (!speaking && partner) ? 0.9f : 0.1f;
    m_p += 0.05f * (target - m_p);  // smooth, so the state machine sees clear crossings
    return m_p;
  }
  float m_p = 0.f;
};

// Different IK weights: the placeholder animator's head share, raised from 45% / 30%.
struct head_heavy_ik : s3gaze::pipeline::placeholder::ik_weights_defaults {
  static constexpr float head_yaw_share = 0.8f;
  static constexpr float head_pitch_share = 0.6f;
};

struct my_config : s3gaze::pipeline::default_config {
  static constexpr std::size_t max_agents = 2;
  using aversion = shy_aversion;
  using animator = s3gaze::pipeline::placeholder::simple_animator_t<head_heavy_ik>;
};

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: example_custom_policy SCENE.json OUT\n");
    return 2;
  }
  using pipe_t = s3gaze::pipeline::pipeline<my_config>;
  auto job = s3gaze::io::load_pipeline_job<pipe_t>(argv[1]);
  if (!job) {
    std::fprintf(stderr, "%s\n", job.err().message().c_str());
    return 2;
  }
  auto anim = s3gaze::io::animate(*job, s3gaze::io::animate_options{}, argv[2]);
  if (!anim) {
    std::fprintf(stderr, "%s\n", anim.err().message().c_str());
    return 1;
  }
  std::size_t averted = 0;
  for (const auto& f : anim->agents[0].frames) averted += f.state;
  std::printf("%s averted in %zu of %zu frames\n", anim->agents[0].name.c_str(), averted, anim->frame_count);
  if (auto w = s3gaze::io::write_animation(*anim, argv[2]); !w) {
    std::fprintf(stderr, "%s\n", w.err().message().c_str());
    return 2;
  }
  return 0;
}
