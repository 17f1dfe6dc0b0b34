// pipeline/components.hpp: adapters that plug the real components of the other areas into
// the pipeline's slots (pipeline/slots.hpp), so default_config uses them.
//
//   audio_features<Policy>  audio::feature_extractor<Policy> (MFCC/logfbank/SSC as
//                           python_speech_features, mel, Praat-style intensity, pitch, VAD)
//   s3_planner<Scene>       gaze::planner (state machine, target walk, overrides, capture,
//                           mutual gaze, N-party partners), 100 Hz, lookahead 0
// The aversion slot takes a gaze aversion policy directly (reset(seed), operator()(const
// float* features134)); the turn-timing slot a gaze::turn_tracker<L>.
#pragma once

#include <cstddef>
#include <cstdint>

#include "../audio/features.hpp"
#include "../gaze/planner.hpp"
#include "slots.hpp"

namespace s3gaze::pipeline {

/// The audio front end as a features slot.
template <class Policy = audio::features_defaults>
class audio_features {
 public:
  using frame_type = audio::feature_frame;
  using extractor_type = audio::feature_extractor<Policy>;
  /// Samples after a frame's first sample before pull() releases it.
  static constexpr int k_lookahead_samples = static_cast<int>(extractor_type::k_latency_samples);

  void reset() noexcept { m_fx.reset(); }
  /// The pipeline pushes at most one hop (160 samples) between pulls: always taken whole.
  void push(const float* x, std::size_t n) noexcept { (void)m_fx.push(span<const float>(x, n)); }
  bool pull(frame_type& f) noexcept { return m_fx.pull(f); }

 private:
  extractor_type m_fx;
};

/// gaze::planner as the planner slot.
template <class Scene>
class s3_planner {
 public:
  struct planner_config : gaze::planner_defaults {
    static constexpr std::size_t max_agents = Scene::k_max_agents;
    static constexpr std::size_t max_hotspots = Scene::k_max_hotspots;
    static constexpr std::size_t max_keys = Scene::k_max_keys;
  };
  using planner_type = gaze::planner<planner_config>;
  static_assert(std::is_same<typename planner_type::scene_type, Scene>::value, "scene types must match");
  static constexpr std::size_t k_max_agents = Scene::k_max_agents;
  static constexpr int k_lookahead_ticks = static_cast<int>(planner_type::k_lookahead_frames);

  status reset(const Scene& scene, span<const tag_span> tags, std::uint64_t seed) noexcept {
    m_n = scene.agents.size();
    return m_planner.init(scene, tags, seed);
  }
  void step(const planner_input<k_max_agents>& in, gaze_decision* out) noexcept {
    typename planner_type::input pin;
    for (std::size_t a = 0; a < m_n; ++a) {
      pin.p_avert[a] = in.p_avert[a];
      pin.speaking[a] = in.speaking[a] ? 1 : 0;
    }
    if (m_planner.step(pin, m_out) != status::ok) {
      // Cannot happen after a successful init with matching agent counts; hold the gaze.
      for (std::size_t a = 0; a < m_n; ++a) out[a].shift = false;
      return;
    }
    for (std::size_t a = 0; a < m_n; ++a) {
      const gaze::agent_frame& g = m_out.agents[a];
      gaze_decision& d = out[a];
      d.look_at = g.point;
      d.state = g.state;
      d.shift = g.new_target;
      d.partner = g.partner;
      if (g.target_agent >= 0) d.target = static_cast<std::int16_t>(g.target_agent);
      else if (g.target_hotspot >= 0) d.target = static_cast<std::int16_t>(m_n + static_cast<std::size_t>(g.target_hotspot));
      else d.target = -1;
    }
  }

 private:
  planner_type m_planner;
  typename planner_type::output m_out;
  std::size_t m_n = 0;
};

}  // namespace s3gaze::pipeline
