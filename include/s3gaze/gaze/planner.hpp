// SPDX-License-Identifier: MIT
// gaze/planner.hpp: the look-at-point planner of S3 (paper §5.1–5.3, §5.6, §5.8).
//
// Speech decides WHEN a character looks away from its partner (p_avert per agent and
// frame, from the aversion network (gaze::net_aversion_policy) or any aversion policy, through
// the state machine), the scene decides WHERE (target walk over hotspots, other agents and ambient
// points), and the script's tags override both.
//
// Input per frame (100 Hz, frame n at t = n / 100 s): for every agent its p_avert and its
// speaking flag. Output per frame and agent: state (0 focus, 1 averted = not looking at the
// partner), p_avert, the target kind/point/index, the partner, and `new_target` on frames
// where a gaze shift starts; the sequence of new targets is the agent's list of gaze targets
// {t, point, kind, name}.
//
// Decision for each agent and frame, first rule that applies:
//   1. <look-at:NAME> active           -> look_at NAME (hotspot position, or agent's eyes)
//   2. <no-aversion> active            -> focus;  <aversion> active -> avert
//      (both: no-aversion wins)
//   3. scene capture: a hotspot whose salience crosses τ = 0.5 upward (s(t−dt) <= τ < s(t))
//      draws the gaze (look_at) for capture_hold_s (1 s) or until its salience falls to
//      <= τ; a hotspot zeroed by the agent's directional tag does not capture. A hotspot out of
//      reach (see below) holds the gaze at most capture_unreachable_hold_s (0.3 s): the head
//      turns toward it as far as the neck allows and the gaze lets go.
// Reach: a point more than reach_yaw (cos: reach_cos, 95°: the head's ±75° plus the eyes'
// comfortable 20°) to the side of the agent's facing, measured horizontally from its eyes,
// is out of reach: the aversion walk does not choose it, and an averted gaze on a hotspot that
// moves out of reach starts a new walk step.
//   4. partner change (N-party)        -> focus on the new partner (a gaze shift)
//   5. mutual gaze (listeners only)    -> an averted listener whose partner is speaking and
//      STARTED looking at it (focus on this listener) after the listener's aversion began
//      returns to focus mutual_reaction_s (0.25 s) after that look began.
//   6. the state machine on p' = 1 − (1 − p)^f (f = style.aversion_frequency; f = 0 never
//      averts): see gaze/state_machine.hpp for the thresholds and what Δp is measured against.
// Leaving a rule 1–3 override, the state machine restarts at the current p' (averted iff
// p' > 0.5). Agents that speak in this frame are processed first (pass 1), listeners second
// (pass 2), so rule 5 sees the speakers' gaze of the same frame.
//
// Partner (N-party, §5.8): a speaker counts once it has spoken for partner_min_speech_s
// (0.25 s) without pause. A listener's partner is the established speaker whose run began
// last; a speaker's partner is the other agent that was an established speaker most
// recently (the previous speaker). Others stay candidates of the walk with salience
// other_agent_salience. Initial partners: scene::default_partner.
//
// Focus target: the partner's eye midpoint, or (focus_mode::eyes_mouth) a walk over left
// eye / right eye / mouth (0.4 / 0.4 / 0.2) with shifted-gamma fixations.
// Aversion: the walk of gaze/target_walk.hpp; directional tags (<avert-up|down|left|right>)
// zero the salience of candidates in the opposite half-space (e.g. for up: at or below the
// line of sight to the partner's eyes) and force the ambient direction class.
//
// Lookahead: 0 frames. Frame n is decided from inputs of frames <= n only (the feature side,
// gaze::turn_tracker, has its own documented lookahead). step() is noexcept, allocation-free
// and deterministic: rng streams per agent are forked from the seed given to init(); run()
// (offline) is a loop over step(), so offline and streamed outputs are identical.
//
// Moving agents (scene::agent_keys): every frame sees the agents posed at its time
// (scene::agent_at), hotspots at their keyed positions and saliences; keys appended to the
// referenced scene between step() calls (live updates) are seen from the next frame on.
//
// The scene and the tag list are referenced, not copied: they must outlive the planner.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "../core/math.hpp"
#include "../core/rng.hpp"
#include "../core/span.hpp"
#include "../core/status.hpp"
#include "scene.hpp"
#include "state_machine.hpp"
#include "tags.hpp"
#include "target_walk.hpp"

namespace s3gaze::gaze {

enum class focus_mode : std::uint8_t { eye_midpoint, eyes_mouth };

/// Compile-time shape of a planner. Derive and override what you need.
struct planner_defaults {
  static constexpr std::size_t max_agents = 4;
  static constexpr std::size_t max_hotspots = 16;
  static constexpr std::size_t max_keys = 64;
  using state_machine = s3_state_machine;
  using target_walk = s3_target_walk;
};

/// Run-time knobs (defaults = the paper / docs/calibration.md values).
struct planner_params {
  double frame_rate_hz = 100.0;
  float capture_tau = 0.5f;            ///< salience-jump threshold τ
  double capture_hold_s = 1.0;         ///< how long a salience jump holds the gaze at most
  double capture_unreachable_hold_s = 0.3;  ///< the same for a hotspot out of reach
  float reach_cos = -0.0871557f;       ///< cos of the reach angle (95°) from the facing
  double mutual_reaction_s = 0.25;     ///< listener's delay to meet the speaker's gaze
  double partner_min_speech_s = 0.25;  ///< speech needed before a speaker becomes partner
  double turn_bridge_s = 0.3;          ///< pauses shorter than this do not end a turn
  double cognitive_window_s = 2.0;     ///< aversions this soon after own turn onset are "cognitive"
  float other_agent_salience = 0.4f;   ///< non-partner agents as walk candidates
  float ambient_salience = 0.5f;       ///< the ambient candidate of each walk step
  focus_mode focus = focus_mode::eye_midpoint;
  ambient_targets ambient;
};

/// What one agent's gaze does at one frame (the planner's output per agent; the pipeline's
/// animation frame is pipeline::agent_frame).
struct agent_gaze {
  std::uint8_t state = 0;    ///< 0 focus (on the partner), 1 averted (anything else)
  float p_avert = 0.0f;      ///< as given (before the style remap)
  target_kind kind = target_kind::focus;
  bool new_target = false;   ///< a gaze shift toward `point` starts at this frame
  int partner = -1;          ///< current conversational partner (agent index)
  int target_agent = -1;     ///< agent looked at (focus or look-at), or -1
  int target_hotspot = -1;   ///< hotspot looked at, or -1 (both -1 = ambient point)
  aversion_direction ambient_direction = aversion_direction::up;  ///< for ambient points
  vec3 point{0.0f, 0.0f, 0.0f};  ///< world point looked at in this frame
};

/// One entry of an agent's gaze-target sequence.
struct gaze_target {
  double t_s = 0.0;
  vec3 point{0.0f, 0.0f, 0.0f};
  target_kind kind = target_kind::focus;
  int target_agent = -1;
  int target_hotspot = -1;
  fixed_name name;  ///< agent or hotspot name, or "ambient-up|down|left|right"
};

namespace detail {
template <class M, class = void>
struct is_state_machine : std::false_type {};
template <class M>
struct is_state_machine<M, std::void_t<decltype(std::declval<M&>().reset()), decltype(std::declval<M&>().step(0.5f)),
                                       decltype(std::declval<M&>().force(true, 0.5f)),
                                       decltype(std::declval<const M&>().averted())>>
    : std::integral_constant<bool, std::is_convertible<decltype(std::declval<M&>().step(0.5f)), bool>::value &&
                                       noexcept(std::declval<M&>().reset()) && noexcept(std::declval<M&>().step(0.5f)) &&
                                       noexcept(std::declval<M&>().force(true, 0.5f))> {};
/// A state machine with `void seed(std::uint64_t) noexcept` (its own random stream, e.g.
/// gaze::hold_state_machine) is seeded per agent after reset().
template <class M, class = void>
struct has_seed : std::false_type {};
template <class M>
struct has_seed<M, std::void_t<decltype(std::declval<M&>().seed(std::uint64_t{0}))>> : std::true_type {};
}  // namespace detail

template <class Config = planner_defaults>
class planner {
  static_assert(detail::is_state_machine<typename Config::state_machine>::value,
                "state_machine: needs `void reset() noexcept`, `bool step(float p) noexcept` (true = averted), "
                "`void force(bool averted, float p) noexcept` and `bool averted() const noexcept` "
                "(pipeline/contract.hpp)");

 public:
  static constexpr std::size_t k_max_agents = Config::max_agents;
  static constexpr std::size_t k_max_hotspots = Config::max_hotspots;
  static constexpr std::size_t k_lookahead_frames = 0;
  /// Random stream id of agent 0's rng, forked from the planner's seed (agent a: + a).
  /// Fixed: changing it changes every output.
  static constexpr std::uint64_t k_agent_stream = 1;
  /// Random stream id of agent 0's state-machine seed (a state machine with seed(), e.g.
  /// hold_state_machine; agent a: + a). Fixed: changing it changes every output.
  static constexpr std::uint64_t k_hold_stream = 0x5A00;
  using scene_type = scene<Config::max_agents, Config::max_hotspots, Config::max_keys>;
  using state_machine_type = typename Config::state_machine;
  using target_walk_type = typename Config::target_walk;

  struct input {
    float p_avert[k_max_agents]{};
    std::uint8_t speaking[k_max_agents]{};
  };
  struct output {
    std::int64_t frame = 0;
    double t_s = 0.0;
    agent_gaze agents[k_max_agents];
  };

  planner() noexcept = default;

  /// Validates and binds the scene and the tags (both must outlive the planner).
  status init(const scene_type& sc, span<const tag_span> tags, std::uint64_t seed,
              const planner_params& params = planner_params{}) noexcept;
  /// Back to frame 0 with the same scene, tags, seed and params.
  void reset() noexcept;
  /// Re-binds the tag list without resetting (streaming: tags that became known later, e.g.
  /// from a TTS engine). Same checks as init(); on error the old list stays bound.
  status set_tags(span<const tag_span> tags) noexcept;

  /// Decides the next frame from its input. noexcept, allocation-free.
  status step(const input& in, output& out) noexcept;

  /// Offline: step() over every input frame; calls sink(const output&) for each.
  template <class Sink>
  status run(span<const input> frames, Sink&& sink) noexcept {
    output o;
    for (const input& f : frames) {
      const status st = step(f, o);
      if (st != status::ok) return st;
      sink(static_cast<const output&>(o));
    }
    return status::ok;
  }

  /// The gaze_target entry for a frame where new_target is set.
  gaze_target target_of(const output& o, std::size_t agent) const noexcept;

  std::size_t agent_count() const noexcept { return m_scene ? m_scene->agents.size() : 0; }
  const planner_params& params() const noexcept { return m_params; }
  state_machine_type& state_machine(std::size_t a) noexcept { return m_agents[a].sm; }
  target_walk_type& walk() noexcept { return m_walk; }

 private:
  struct agent_state {
    state_machine_type sm;
    rng r{0};
    target_kind mode = target_kind::focus;
    bool overridden = false;  // rules 1-3 applied in the previous frame
    int partner = -1;
    int tgt_agent = -1, tgt_hotspot = -1;
    aversion_direction amb_dir = aversion_direction::up;
    vec3 amb_point{0.0f, 0.0f, 0.0f};
    int focus_part = 0;  // eyes_mouth: 0 midpoint, 1 left eye, 2 right eye, 3 mouth
    double fixation_end_s = 0.0;
    int capture_hotspot = -1;
    double capture_until_s = -1.0;
    std::int64_t aversion_start = -1;
    std::int64_t focus_partner_since = -1;  // frame since which it looks at its partner
    std::int64_t run_start = -1, last_speech = -1000000000, turn_start = -1;
    std::int64_t established_last = -1;  // last frame it was an established speaker
    vec3 last_point{0.0f, 0.0f, 0.0f};
    bool speaking = false, was_speaking = false, established = false;
    bool partner_changed = false;
  };

  // What the rules chose for an agent at a frame (agent / hotspot for look_at).
  struct choice {
    target_kind mode = target_kind::focus;
    int agent = -1, hotspot = -1;
  };
  void process(std::size_t a, const input& in, output& out) noexcept;
  void pose_agents(double t) noexcept;
  static float style_remap(float p, float frequency) noexcept;
  bool override_rules(std::size_t a, const active_tags& tags, double t, choice& c) noexcept;
  target_kind conversation_rules(std::size_t a, float pe, target_kind prev_mode) noexcept;
  bool choose_target(std::size_t a, const choice& c, target_kind prev_mode, int prev_ta, int prev_th,
                     const active_tags& tags, double t) noexcept;
  void write_output(std::size_t a, float p, bool new_target, const vec3& pt, output& out) const noexcept;
  vec3 focus_point(std::size_t a) const noexcept;
  vec3 current_point(std::size_t a, double t) const noexcept;
  void begin_walk_step(std::size_t a, const active_tags& tags, double t) noexcept;
  bool opposite(std::size_t a, const active_tags& tags, const vec3& p) const noexcept;
  bool reachable(std::size_t a, const vec3& p) const noexcept;

  const scene_type* m_scene = nullptr;
  span<const tag_span> m_tags;
  planner_params m_params;
  target_walk_type m_walk;
  std::uint64_t m_seed = 0;
  std::int64_t m_frame = 0;
  agent_state m_agents[k_max_agents];
  agent m_posed[k_max_agents];  // the scene's agents posed at the current frame's time
  float m_sal_prev[k_max_hotspots]{};
  float m_sal[k_max_hotspots]{};
  bool m_jump[k_max_hotspots]{};
  walk_candidate m_cand[k_max_hotspots + k_max_agents + 1];
  double m_scratch[k_max_hotspots + k_max_agents + 1];
};

}  // namespace s3gaze::gaze

#include "detail/planner.impl.hpp"
