// SPDX-License-Identifier: MIT
// pipeline/contract.hpp: the configuration contract of pipeline<Config> - what each slot must
// provide, checked at compile time - and the checked way to compose a configuration.
// This is the one place the contract is written down; pipeline<Config> checks it with
// static_asserts (check_config below) whose messages repeat the expected signature.
//
// Composing (the documented way): start from default_config and replace slots by name.
//
//   using my_config = s3gaze::pipeline::default_config::with<
//       s3gaze::pipeline::slot::max_agents<2>,
//       s3gaze::pipeline::slot::aversion<my_policy>,          // the aversion network/policy
//       s3gaze::pipeline::slot::state_machine<my_machine>,    // the planner's state machine
//       s3gaze::pipeline::slot::head_ik<my_head_ik>>;         // the animator's head contribution
//   s3gaze::pipeline::pipeline<my_config> p;
//
// A misspelled slot name (slot::aversoin<...>) does not name anything and does not compile; an
// entry that is not a slot::NAME<...> fails with "configure<Base, Slots...>: every entry must be
// a slot::NAME<...>"; the same slot given twice fails too. my_config::with<...> composes further.
// configure<Base, Slots...> composes from any configuration (e.g. one derived from
// default_config). Deriving from default_config and shadowing members (struct c :
// default_config { using aversion = p; };) still works, but a misspelled member there is a new
// name that nothing reads: the default silently stays. Prefer with<>.
//
// The slots (every call is noexcept: the streaming hot path throws nothing and allocates
// nothing; one instance per agent unless said otherwise; seeds are forked from the run's seed
// with a fixed stream id per slot, pipeline::stream_id):
//
//   max_agents, max_hotspots, max_hotspot_keys   static constexpr std::size_t; 1 <= max_agents
//                 <= k_agent_limit (8). The scene type is gaze::scene<max_agents, max_hotspots,
//                 max_hotspot_keys>.
//   features      using frame_type = ...;   (with float mfcc[13], logfbank[26], ssc[26] - read
//                                            by gaze::assemble_aversion_features - and bool speech)
//                 static constexpr int k_lookahead_samples;
//                 void reset() noexcept;
//                 void push(const float* x, std::size_t n) noexcept;   (n <= 160 samples)
//                 bool pull(frame_type& f) noexcept;                   (true: a frame is ready)
//                 default: audio_features<> (audio::feature_extractor)
//   turn_tracker  static constexpr std::size_t k_lookahead_frames;
//                 void reset() noexcept;
//                 void set_sentences(span<const gaze::interval> sentences) noexcept;
//                 bool push(bool own, bool partner, gaze::turn_timing& out) noexcept;
//                 default: gaze::turn_tracker<100>
//   aversion      void reset(std::uint64_t seed) noexcept;
//                 float operator()(const float* x) noexcept;   x: the 134 inputs of
//                 gaze/aversion_features.hpp; returns p_avert in [0, 1]
//                 default: gaze::net_aversion_policy<models::aversion_v1>
//   planner       template <class Scene> using planner = ...;  one instance for all agents:
//                 static constexpr int k_lookahead_ticks;
//                 status reset(const Scene& scene, span<const tag_span> tags, std::uint64_t seed) noexcept;
//                 void step(const planner_input<max_agents>& in, gaze_decision* out) noexcept;
//                 default: s3_planner<Scene, StateMachine> (gaze::planner)
//   state_machine (inside s3_planner; slot::state_machine<M> sets planner = s3_planner<Scene, M>)
//                 void reset() noexcept;  bool step(float p) noexcept;  (true = averted)
//                 void force(bool averted, float p) noexcept;  bool averted() const noexcept;
//                 default: gaze::hold_state_machine<models::dwell_fit> (gaze/state_machine.hpp)
//   animator      status reset(const gaze::agent& agent, std::size_t index,
//                              span<const tag_span> tags, std::uint64_t seed) noexcept;
//                 void step(const animator_input& in, agent_pose& out) noexcept;
//                 default: s3_animator<> (motion::gaze_controller: IK, sub-movements, VOR,
//                 microsaccades, blinks, gestures)
//   head_ik       (inside s3_animator; slot::head_ik<H> swaps it in the animator in place)
//                 ik::yaw_pitch solve(const ik::head_query& q) const noexcept;
//                 members ik::eye_limits eye_reach; ik::head_limits limits;  (limits is set
//                 from the controller's params at reset)
//                 default: ik::head_contribution<ik::default_head_policy> (paper 5.4; its
//                 weights and policy parameters are members, default-initialised)
//   velocity_profile (inside s3_animator; slot::velocity_profile<V>) the shape of every
//                 sub-movement (eye, head, microsaccade):
//                 static double position(double tau) noexcept;      s(tau), s(0) = 0, s(1) = 1
//                 static double velocity(double t0, double tf, double t) noexcept;  ds/dt
//                 static constexpr double k_peak_velocity;  max of ds/dtau (1.875 for minimum jerk)
//                 default: motion::minimum_jerk
//   rhythm        either (no lookahead) void reset() noexcept;
//                 or (with one)  static constexpr std::size_t k_lookahead_frames, k_queue_frames;
//                                void reset(std::uint64_t seed) noexcept;
//                                void push_ahead(const frame_type& f) noexcept;   (as each
//                                feature frame arrives, up to the turn tracker's lookahead ahead)
//                 and in both:   void step(const frame_type& f, ik::head_anglesf& head_offset) noexcept;
//                                (adds its pitch, yaw, roll in radians to head_offset)
//                 default: net_rhythm<models::rhythm_v1>
// Optional, on planner and animator, for pipeline::push_tag:
//   status append_tags(span<const tag_span> all, std::size_t first_new) noexcept;
// (the tag list grew in place, all[first_new..] are new; without it push_tag returns
// status::unsupported).
//
// Run-time parameters: slot objects keep theirs as public members read by reset(), so set them
// through pipeline::animator_slot(a) / aversion_slot(a) / rhythm_slot(a) / planner_slot() before
// init() (init() resets every slot and keeps what was set). The animator's defaults come from
// its settings: s3_animator<S> starts from S::params() (motion::controller_params: motor limits,
// sub-movement durations, gains) and a default-constructed S::head_ik (weights, policy
// parameters, eye reach), so a settings type fixes them in the configuration.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "../core/span.hpp"
#include "../core/status.hpp"
#include "../gaze/aversion_features.hpp"
#include "../gaze/scene.hpp"
#include "components.hpp"
#include "inputs.hpp"
#include "slots.hpp"

namespace s3gaze::pipeline {

/// Slot names for configure<> / default_config::with<>: each carries its new value.
namespace slot {
template <std::size_t N> struct max_agents {};
template <std::size_t N> struct max_hotspots {};
template <std::size_t N> struct max_hotspot_keys {};
template <class T> struct features {};
template <class T> struct turn_tracker {};
template <class T> struct aversion {};
template <template <class Scene> class P> struct planner {};
template <class M> struct state_machine {};
template <class T> struct animator {};
template <class H> struct head_ik {};
template <class V> struct velocity_profile {};
template <class T> struct rhythm {};
}  // namespace slot

namespace detail {

template <class, template <class...> class Op, class... A>
struct detector : std::false_type {};
template <template <class...> class Op, class... A>
struct detector<std::void_t<Op<A...>>, Op, A...> : std::true_type {};
template <template <class...> class Op, class... A>
inline constexpr bool detected = detector<void, Op, A...>::value;
template <class...>
inline constexpr bool always_false = false;

// --- the configuration's members ---
template <class C> using max_agents_m = decltype(C::max_agents);
template <class C> using max_hotspots_m = decltype(C::max_hotspots);
template <class C> using max_keys_m = decltype(C::max_hotspot_keys);
template <class C> using features_m = typename C::features;
template <class C> using turn_tracker_m = typename C::turn_tracker;
template <class C> using aversion_m = typename C::aversion;
template <class C, class Scene> using planner_m = typename C::template planner<Scene>;
template <class C> using animator_m = typename C::animator;
template <class C> using rhythm_m = typename C::rhythm;

// --- slot operations ---
template <class T> using reset0_op = decltype(std::declval<T&>().reset());
template <class T> using reset_seed_op = decltype(std::declval<T&>().reset(std::uint64_t{}));
template <class T> using frame_type_m = typename T::frame_type;
template <class T> using lookahead_samples_m = decltype(T::k_lookahead_samples);
template <class T> using push_samples_op = decltype(std::declval<T&>().push(std::declval<const float*>(), std::size_t{}));
template <class T> using pull_op = decltype(std::declval<T&>().pull(std::declval<typename T::frame_type&>()));
template <class Fr> using frame_fields_op =
    decltype(std::declval<Fr&>().mfcc[12], std::declval<Fr&>().logfbank[25], std::declval<Fr&>().ssc[25],
             std::declval<Fr&>().speech = true);
template <class T> using lookahead_frames_m = decltype(T::k_lookahead_frames);
template <class T> using set_sentences_op = decltype(std::declval<T&>().set_sentences(std::declval<span<const gaze::interval>>()));
template <class T> using track_op = decltype(std::declval<T&>().push(true, true, std::declval<gaze::turn_timing&>()));
template <class T> using avert_op = decltype(std::declval<T&>()(std::declval<const float*>()));
template <class T> using lookahead_ticks_m = decltype(T::k_lookahead_ticks);
template <class T, class Scene> using planner_reset_op =
    decltype(std::declval<T&>().reset(std::declval<const Scene&>(), std::declval<span<const tag_span>>(), std::uint64_t{}));
template <class T, class In> using planner_step_op =
    decltype(std::declval<T&>().step(std::declval<const In&>(), std::declval<gaze_decision*>()));
template <class T> using animator_reset_op =
    decltype(std::declval<T&>().reset(std::declval<const gaze::agent&>(), std::size_t{}, std::declval<span<const tag_span>>(),
                                      std::uint64_t{}));
template <class T> using animator_step_op =
    decltype(std::declval<T&>().step(std::declval<const animator_input&>(), std::declval<agent_pose&>()));
template <class T> using queue_frames_m = decltype(T::k_queue_frames);
template <class T, class Fr> using push_ahead_op = decltype(std::declval<T&>().push_ahead(std::declval<const Fr&>()));
template <class T, class Fr> using rhythm_step_op = decltype(std::declval<T&>().step(std::declval<const Fr&>(), std::declval<ik::head_anglesf&>()));

template <class T>
constexpr bool check_features() {
  if constexpr (!detected<frame_type_m, T> || !detected<lookahead_samples_m, T>) {
    static_assert(always_false<T>, "s3gaze config, slot `features`: needs `using frame_type = ...;` and "
                                   "`static constexpr int k_lookahead_samples`");
    return false;
  } else if constexpr (!detected<frame_fields_op, typename T::frame_type>) {
    static_assert(always_false<T>, "s3gaze config, slot `features`: frame_type needs `float mfcc[13], logfbank[26], "
                                   "ssc[26]` (read by gaze::assemble_aversion_features) and `bool speech`");
    return false;
  } else if constexpr (!detected<reset0_op, T> || !detected<push_samples_op, T> || !detected<pull_op, T>) {
    static_assert(always_false<T>, "s3gaze config, slot `features`: needs `void reset() noexcept`, "
                                   "`void push(const float* x, std::size_t n) noexcept` and "
                                   "`bool pull(frame_type& f) noexcept`");
    return false;
  } else {
    static_assert(std::is_convertible<pull_op<T>, bool>::value,
                  "s3gaze config, slot `features`: `bool pull(frame_type& f) noexcept` must return bool");
    static_assert(noexcept(std::declval<T&>().reset()) &&
                      noexcept(std::declval<T&>().push(std::declval<const float*>(), std::size_t{})) &&
                      noexcept(std::declval<T&>().pull(std::declval<typename T::frame_type&>())),
                  "s3gaze config, slot `features`: reset, push and pull must be noexcept");
    return true;
  }
}

template <class T>
constexpr bool check_turn_tracker() {
  if constexpr (!detected<lookahead_frames_m, T> || !detected<reset0_op, T> || !detected<set_sentences_op, T> ||
                !detected<track_op, T>) {
    static_assert(always_false<T>,
                  "s3gaze config, slot `turn_tracker`: needs `static constexpr std::size_t k_lookahead_frames`, "
                  "`void reset() noexcept`, `void set_sentences(span<const gaze::interval>) noexcept` and "
                  "`bool push(bool own, bool partner, gaze::turn_timing& out) noexcept`");
    return false;
  } else {
    static_assert(noexcept(std::declval<T&>().reset()) &&
                      noexcept(std::declval<T&>().push(true, true, std::declval<gaze::turn_timing&>())),
                  "s3gaze config, slot `turn_tracker`: reset and push must be noexcept");
    return true;
  }
}

template <class T>
constexpr bool check_aversion() {
  if constexpr (!detected<reset_seed_op, T>) {
    static_assert(always_false<T>, "s3gaze config, slot `aversion`: needs `void reset(std::uint64_t seed) noexcept`");
    return false;
  } else if constexpr (!detected<avert_op, T>) {
    static_assert(always_false<T>, "s3gaze config, slot `aversion`: needs `float operator()(const float* x) noexcept` "
                                   "(x: the 134 inputs of gaze/aversion_features.hpp; returns p_avert in [0, 1])");
    return false;
  } else {
    static_assert(std::is_convertible<avert_op<T>, float>::value,
                  "s3gaze config, slot `aversion`: `float operator()(const float* x) noexcept` must return p_avert (float)");
    static_assert(noexcept(std::declval<T&>().reset(std::uint64_t{})) &&
                      noexcept(std::declval<T&>()(std::declval<const float*>())),
                  "s3gaze config, slot `aversion`: reset and operator() must be noexcept");
    return true;
  }
}

template <class T, class Scene, std::size_t MaxAgents>
constexpr bool check_planner() {
  if constexpr (!detected<lookahead_ticks_m, T> || !detected<planner_reset_op, T, Scene> ||
                !detected<planner_step_op, T, planner_input<MaxAgents>>) {
    static_assert(always_false<T>,
                  "s3gaze config, slot `planner`: needs `template <class Scene> using planner = P<Scene>` with "
                  "`static constexpr int k_lookahead_ticks`, "
                  "`status reset(const Scene&, span<const tag_span> tags, std::uint64_t seed) noexcept` and "
                  "`void step(const planner_input<max_agents>& in, gaze_decision* out) noexcept`");
    return false;
  } else {
    static_assert(std::is_same<planner_reset_op<T, Scene>, status>::value,
                  "s3gaze config, slot `planner`: reset(scene, tags, seed) must return s3gaze::status");
    static_assert(noexcept(std::declval<T&>().step(std::declval<const planner_input<MaxAgents>&>(),
                                                   std::declval<gaze_decision*>())),
                  "s3gaze config, slot `planner`: step must be noexcept");
    return true;
  }
}

template <class T>
constexpr bool check_animator() {
  if constexpr (!detected<animator_reset_op, T> || !detected<animator_step_op, T>) {
    static_assert(always_false<T>,
                  "s3gaze config, slot `animator`: needs `status reset(const gaze::agent& agent, std::size_t index, "
                  "span<const tag_span> tags, std::uint64_t seed) noexcept` and "
                  "`void step(const animator_input& in, agent_pose& out) noexcept`");
    return false;
  } else {
    static_assert(std::is_same<animator_reset_op<T>, status>::value,
                  "s3gaze config, slot `animator`: reset(agent, index, tags, seed) must return s3gaze::status");
    static_assert(noexcept(std::declval<T&>().step(std::declval<const animator_input&>(), std::declval<agent_pose&>())),
                  "s3gaze config, slot `animator`: step must be noexcept");
    return true;
  }
}

template <class T, class Fr>
constexpr bool check_rhythm() {
  if constexpr (!detected<rhythm_step_op, T, Fr>) {
    static_assert(always_false<T>, "s3gaze config, slot `rhythm`: needs "
                                   "`void step(const frame_type& f, ik::head_anglesf& head_offset) noexcept` "
                                   "(frame_type: the features slot's; adds its pitch, yaw, roll to head_offset)");
    return false;
  } else if constexpr (detected<lookahead_frames_m, T>) {
    static_assert(detected<queue_frames_m, T> && detected<reset_seed_op, T> && detected<push_ahead_op, T, Fr>,
                  "s3gaze config, slot `rhythm` with k_lookahead_frames: needs `static constexpr std::size_t "
                  "k_queue_frames`, `void reset(std::uint64_t seed) noexcept` and "
                  "`void push_ahead(const frame_type& f) noexcept`");
    return true;
  } else {
    static_assert(detected<reset0_op, T>, "s3gaze config, slot `rhythm` without k_lookahead_frames: needs "
                                          "`void reset() noexcept` (or declare k_lookahead_frames and take "
                                          "reset(std::uint64_t seed) and push_ahead(frame))");
    return true;
  }
}

}  // namespace detail

/// Checks Config against the contract above (every slot's members and signatures); true when
/// it holds, else a static_assert names the slot and the expected signature. pipeline<Config>
/// calls it first.
template <class Config>
constexpr bool check_config() {
  using namespace detail;
  if constexpr (!detected<max_agents_m, Config> || !detected<max_hotspots_m, Config> || !detected<max_keys_m, Config>) {
    static_assert(always_false<Config>, "s3gaze config: needs `static constexpr std::size_t max_agents, "
                                        "max_hotspots, max_hotspot_keys` (use default_config::with<...>)");
    return false;
  } else {
    static_assert(Config::max_agents >= 1 && Config::max_agents <= k_agent_limit,
                  "s3gaze config: max_agents must be in [1, k_agent_limit = 8]");
    using Scene = gaze::scene<Config::max_agents, Config::max_hotspots, Config::max_hotspot_keys>;
    if constexpr (!detected<features_m, Config> || !detected<turn_tracker_m, Config> ||
                  !detected<aversion_m, Config> || !detected<planner_m, Config, Scene> ||
                  !detected<animator_m, Config> || !detected<rhythm_m, Config>) {
      static_assert(always_false<Config>,
                    "s3gaze config: needs the slots features, turn_tracker, aversion, planner (template <class Scene>), "
                    "animator, rhythm (use default_config::with<slot::NAME<...>...>)");
      return false;
    } else {
      return check_features<typename Config::features>() && check_turn_tracker<typename Config::turn_tracker>() &&
             check_aversion<typename Config::aversion>() &&
             check_planner<typename Config::template planner<Scene>, Scene, Config::max_agents>() &&
             check_animator<typename Config::animator>() &&
             check_rhythm<typename Config::rhythm, typename Config::features::frame_type>();
    }
  }
}

/// pipeline<Config> derives from this first, so a broken configuration is reported by the
/// contract's messages before anything else.
template <class Config>
struct checked_config {
  static_assert(check_config<Config>(), "s3gaze config: the configuration breaks the contract (pipeline/contract.hpp)");
};

// --- composition ---

template <class Base, class... Slots>
struct configure;

namespace detail {

// slot::state_machine and slot::head_ik / velocity_profile replace a part of the default
// planner / animator in place: the planner must be s3_planner, the animator s3_animator.
template <class P, class M>
struct planner_with_state_machine {
  static_assert(always_false<P, M>, "slot::state_machine<M>: the planner slot must be s3_planner<Scene, ...> "
                                    "(a custom planner has no state machine to replace)");
  using type = P;
};
template <class Scene, class Old, class M>
struct planner_with_state_machine<s3_planner<Scene, Old>, M> {
  using type = s3_planner<Scene, M>;
};

template <class S, class H>
struct settings_with_head_ik : S {
  using head_ik = H;
};
template <class S, class V>
struct settings_with_velocity_profile : S {
  using velocity_profile = V;
};
template <class A, class X, template <class, class> class With>
struct animator_with {
  static_assert(always_false<A, X>, "slot::head_ik / slot::velocity_profile: the animator slot must be "
                                    "s3_animator<Settings> (a custom animator has no head IK / sub-movements to replace)");
  using type = A;
};
template <class S, class X, template <class, class> class With>
struct animator_with<s3_animator<S>, X, With> {
  using type = s3_animator<With<S, X>>;
};

template <class Base, class Slot>
struct apply_slot {
  static_assert(always_false<Slot>, "configure<Base, Slots...> / with<Slots...>: every entry must be a slot::NAME<...> "
                                    "(max_agents, max_hotspots, max_hotspot_keys, features, turn_tracker, aversion, "
                                    "planner, state_machine, animator, head_ik, velocity_profile, rhythm)");
  using type = Base;
};
template <class B, std::size_t N>
struct apply_slot<B, slot::max_agents<N>> {
  struct type : B { static constexpr std::size_t max_agents = N; };
};
template <class B, std::size_t N>
struct apply_slot<B, slot::max_hotspots<N>> {
  struct type : B { static constexpr std::size_t max_hotspots = N; };
};
template <class B, std::size_t N>
struct apply_slot<B, slot::max_hotspot_keys<N>> {
  struct type : B { static constexpr std::size_t max_hotspot_keys = N; };
};
template <class B, class T>
struct apply_slot<B, slot::features<T>> {
  struct type : B { using features = T; };
};
template <class B, class T>
struct apply_slot<B, slot::turn_tracker<T>> {
  struct type : B { using turn_tracker = T; };
};
template <class B, class T>
struct apply_slot<B, slot::aversion<T>> {
  struct type : B { using aversion = T; };
};
template <class B, template <class> class P>
struct apply_slot<B, slot::planner<P>> {
  struct type : B {
    template <class Scene>
    using planner = P<Scene>;
  };
};
template <class B, class M>
struct apply_slot<B, slot::state_machine<M>> {
  struct type : B {
    template <class Scene>
    using planner = typename planner_with_state_machine<typename B::template planner<Scene>, M>::type;
  };
};
template <class B, class T>
struct apply_slot<B, slot::animator<T>> {
  struct type : B { using animator = T; };
};
template <class B, class H>
struct apply_slot<B, slot::head_ik<H>> {
  struct type : B { using animator = typename animator_with<typename B::animator, H, settings_with_head_ik>::type; };
};
template <class B, class V>
struct apply_slot<B, slot::velocity_profile<V>> {
  struct type : B {
    using animator = typename animator_with<typename B::animator, V, settings_with_velocity_profile>::type;
  };
};
template <class B, class T>
struct apply_slot<B, slot::rhythm<T>> {
  struct type : B { using rhythm = T; };
};

// The slot's name, to refuse the same slot twice.
template <class S> struct slot_id { static constexpr int value = -1; };
template <std::size_t N> struct slot_id<slot::max_agents<N>> { static constexpr int value = 0; };
template <std::size_t N> struct slot_id<slot::max_hotspots<N>> { static constexpr int value = 1; };
template <std::size_t N> struct slot_id<slot::max_hotspot_keys<N>> { static constexpr int value = 2; };
template <class T> struct slot_id<slot::features<T>> { static constexpr int value = 3; };
template <class T> struct slot_id<slot::turn_tracker<T>> { static constexpr int value = 4; };
template <class T> struct slot_id<slot::aversion<T>> { static constexpr int value = 5; };
template <template <class> class P> struct slot_id<slot::planner<P>> { static constexpr int value = 6; };
template <class T> struct slot_id<slot::state_machine<T>> { static constexpr int value = 7; };
template <class T> struct slot_id<slot::animator<T>> { static constexpr int value = 8; };
template <class T> struct slot_id<slot::head_ik<T>> { static constexpr int value = 9; };
template <class T> struct slot_id<slot::velocity_profile<T>> { static constexpr int value = 10; };
template <class T> struct slot_id<slot::rhythm<T>> { static constexpr int value = 11; };

template <class... S>
constexpr bool distinct_slots() {
  constexpr int ids[] = {-2, slot_id<S>::value...};
  constexpr std::size_t n = sizeof...(S) + 1;
  for (std::size_t i = 1; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (ids[i] >= 0 && ids[i] == ids[j]) return false;
  return true;
}

template <class Base, class... S>
struct fold_slots {
  using type = Base;
};
template <class Base, class S, class... Rest>
struct fold_slots<Base, S, Rest...> {
  using type = typename fold_slots<typename apply_slot<Base, S>::type, Rest...>::type;
};

}  // namespace detail

/// Base with the named slots replaced, in order (checked: see the file comment). The result
/// composes further with ::with<...>.
template <class Base, class... Slots>
struct configure : detail::fold_slots<Base, Slots...>::type {
  static_assert(detail::distinct_slots<Slots...>(), "configure<Base, Slots...> / with<Slots...>: a slot is given twice");
  template <class... More>
  using with = configure<configure, More...>;
};

}  // namespace s3gaze::pipeline
