// SPDX-License-Identifier: MIT
// pipeline/components.hpp: adapters that plug the real components of the other areas into
// the pipeline's slots (pipeline/slots.hpp), so default_config uses them.
//
//   audio_features<Policy>  audio::feature_extractor<Policy> (MFCC/logfbank/SSC as
//                           python_speech_features, mel, Praat-style intensity, pitch, VAD)
//   s3_planner<Scene>       gaze::planner (state machine, target walk, overrides, capture,
//                           mutual gaze, N-party partners), 100 Hz, lookahead 0
//   s3_animator<Settings>   motion::gaze_controller (minimum-jerk eye and head sub-movements,
//                           head contribution IK, vergence, VOR, microsaccades, blinks,
//                           gestures from nod/shake/tilt/eye-roll/look-up tags)
// The aversion slot takes a gaze aversion policy directly (gaze::net_aversion_policy), the
// turn-timing slot a gaze::turn_tracker<L>. What every slot must provide: pipeline/contract.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "../audio/features.hpp"
#include "../gaze/planner.hpp"
#include "../motion/gaze_controller.hpp"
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

/// gaze::planner as the planner slot; StateMachine is its focus/aversion state machine
/// (gaze/state_machine.hpp; the paper's by default).
template <class Scene, class StateMachine = gaze::s3_state_machine>
class s3_planner {
 public:
  struct planner_config : gaze::planner_defaults {
    static constexpr std::size_t max_agents = Scene::k_max_agents;
    static constexpr std::size_t max_hotspots = Scene::k_max_hotspots;
    static constexpr std::size_t max_keys = Scene::k_max_keys;
    using state_machine = StateMachine;
  };
  using planner_type = gaze::planner<planner_config>;
  static_assert(std::is_same<typename planner_type::scene_type, Scene>::value, "scene types must match");
  static constexpr std::size_t k_max_agents = Scene::k_max_agents;
  static constexpr int k_lookahead_ticks = static_cast<int>(planner_type::k_lookahead_frames);

  status reset(const Scene& scene, span<const tag_span> tags, std::uint64_t seed) noexcept {
    m_n = scene.agents.size();
    return m_planner.init(scene, tags, seed);
  }
  /// Streaming tags (pipeline::push_tag): `all` is the whole list (init's tags first, the
  /// same storage grown in place), all[first_new..] are new. The planner reads the tags in
  /// force at each frame's time only, so a tag starting after the frames decided so far acts
  /// exactly as if it had been given to reset().
  status append_tags(span<const tag_span> all, std::size_t first_new) noexcept {
    (void)first_new;
    return m_planner.set_tags(all);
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
      const gaze::agent_gaze& g = m_out.agents[a];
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

namespace detail {
template <class S, class = void>
struct settings_params {
  static motion::controller_params get() noexcept { return motion::controller_params{}; }
};
template <class S>
struct settings_params<S, std::void_t<decltype(S::params())>> {
  static motion::controller_params get() noexcept { return S::params(); }
};
}  // namespace detail

/// motion::gaze_controller as the animator slot: a gaze command at every planner shift,
/// pursuit of moving targets in between, script gestures queued at reset(). Settings
/// (motion::controller_defaults) chooses the head solver (head_ik / head_policy), the
/// sub-movement shape (velocity_profile) and the starting run-time parameters (params()).
template <class Settings = motion::controller_defaults>
class s3_animator {
 public:
  using settings = Settings;
  using controller_type = motion::gaze_controller<Settings>;
  using head_ik_type = typename controller_type::head_ik_type;
  /// Run-time parameters handed to the controller at reset(): Settings::params() to start
  /// with (change before init(), e.g. through pipeline::animator_slot(a)).
  motion::controller_params params = detail::settings_params<Settings>::get();
  /// The head-contribution solver (weights, policy parameters, eye reach): kept across
  /// reset(), which only sets its head range from params.
  head_ik_type& head_ik() noexcept { return m_ctl.head_ik; }
  const head_ik_type& head_ik() const noexcept { return m_ctl.head_ik; }
  const controller_type& controller() const noexcept { return m_ctl; }

  status reset(const gaze::agent& agent, std::size_t index, span<const tag_span> tags, std::uint64_t seed) noexcept {
    m_eyes.center_offset = -agent.rig.pivot_from_eyes.template cast<double>();
    m_eyes.interocular_m = agent.rig.interocular_m;
    m_position = agent.position;
    m_facing = agent.facing;
    const motion::agent_rig rig =
        motion::agent_rig::from_eyes(agent.eye_midpoint().template cast<double>(), agent.facing.template cast<double>(), m_eyes);
    if (status s = m_ctl.init(params, rig, seed); !ok(s)) return s;
    // Gestures of this agent, in time order (the controller keeps them sorted by start, equal
    // starts in list order).
    m_index = static_cast<int>(index);
    std::size_t n = 0;
    for (const tag_span& t : tags) {
      if (t.agent != m_index || !is_gesture(t.kind)) continue;
      if (n++ == Settings::max_gestures) return status::capacity_exceeded;
      if (!m_ctl.push_gesture(gesture_from(t))) return status::invalid_argument;
    }
    m_first = true;
    return status::ok;
  }
  /// Streaming tags (pipeline::push_tag): all[first_new..] are new; this agent's gestures
  /// among them join the controller's queue in start order, as at reset(), so a gesture that
  /// starts after the last step's time gives the frames it would have given from reset().
  /// capacity_exceeded (nothing queued) when the queue of pending gestures is full.
  status append_tags(span<const tag_span> all, std::size_t first_new) noexcept {
    for (std::size_t i = first_new; i < all.size(); ++i) {
      const tag_span& t = all[i];
      if (t.agent != m_index || !is_gesture(t.kind)) continue;
      if (m_ctl.gestures_pending() >= Settings::max_gestures) return status::capacity_exceeded;
      if (!m_ctl.push_gesture(gesture_from(t))) return status::invalid_argument;
    }
    return status::ok;
  }

  void step(const animator_input& in, agent_pose& out) noexcept {
    if (in.agent && (in.agent->position != m_position || in.agent->facing != m_facing)) {
      // A moving agent: the body follows its pose; the gaze follows by pursuit (below).
      m_position = in.agent->position;
      m_facing = in.agent->facing;
      m_ctl.set_rig(motion::agent_rig::from_eyes(m_position.template cast<double>(), m_facing.template cast<double>(), m_eyes));
    }
    const gaze_decision& d = in.decision;
    const vec3d p = d.look_at.template cast<double>();
    if (d.shift || m_first) {
      motion::gaze_command c;
      c.t_s = in.t_s;
      c.point_world = p;
      c.kind = d.state == 0 ? ik::gaze_kind::focus : (d.target >= 0 ? ik::gaze_kind::look_at : ik::gaze_kind::avert);
      (void)m_ctl.push_target(c);
      m_first = false;
    } else {
      m_ctl.update_target_point(p);  // pursuit of a moving partner or hotspot
    }
    const motion::frame_pose pose = m_ctl.step(in.t_s, ik::head_angles_cast<double>(in.head_offset));
    out.head[0] = static_cast<float>(pose.head.pitch);
    out.head[1] = static_cast<float>(pose.head.yaw);
    out.head[2] = static_cast<float>(pose.head.roll);
    out.eye_left[0] = static_cast<float>(pose.eye_left.pitch);
    out.eye_left[1] = static_cast<float>(pose.eye_left.yaw);
    out.eye_right[0] = static_cast<float>(pose.eye_right.pitch);
    out.eye_right[1] = static_cast<float>(pose.eye_right.yaw);
    out.blink = pose.blink;
  }

 private:
  static bool is_gesture(tag_kind k) noexcept {
    return k == tag_kind::nod || k == tag_kind::shake || k == tag_kind::tilt || k == tag_kind::eye_roll ||
           k == tag_kind::look_up;
  }
  static motion::gesture_span gesture_from(const tag_span& t) noexcept {
    motion::gesture_span g;
    g.t0_s = t.start_s;
    g.t1_s = t.end_s;
    g.kind = gesture_of(t.kind);
    for (const auto& at : t.attributes) {
      if (at.key == gaze::fixed_name("amp")) g.amplitude_deg = at.value;
      else if (at.key == gaze::fixed_name("dur")) g.duration_s = at.value;
      else if (at.key == gaze::fixed_name("cycles")) g.cycles = static_cast<int>(at.value);
    }
    return g;
  }
  static motion::gesture_kind gesture_of(tag_kind k) noexcept {
    switch (k) {
      case tag_kind::shake: return motion::gesture_kind::shake;
      case tag_kind::tilt: return motion::gesture_kind::tilt;
      case tag_kind::eye_roll: return motion::gesture_kind::eye_roll;
      case tag_kind::look_up: return motion::gesture_kind::look_up;
      default: return motion::gesture_kind::nod;
    }
  }
  controller_type m_ctl;
  ik::eye_rig m_eyes{};
  vec3 m_position{0.0f, 0.0f, 0.0f}, m_facing{0.0f, 0.0f, 1.0f};
  int m_index = 0;
  bool m_first = true;
};

}  // namespace s3gaze::pipeline
