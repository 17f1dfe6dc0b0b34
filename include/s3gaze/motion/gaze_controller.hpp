// SPDX-License-Identifier: MIT
// motion/gaze_controller.hpp: gaze targets -> head and eye rotation curves, per agent.
//
// One controller per agent (S3 paper Sections 3, 5.4, 5.7, plus gestures and blinks):
//  * Gaze state: the gaze direction relative to the body, seen from the head pivot, and the
//    log of the look-at distance: (yaw, pitch, ln r). It moves as a sum of sub-movements of
//    the settings' velocity profile (minimum jerk by default, motion/submovement.hpp): at each gaze command an eye sub-movement of gain α
//    toward a noisy target (σ = (1 − α)‖Δθ‖/3 per axis), main-sequence duration (≥ 100 ms);
//    then every 200 ms a new one toward the remaining error, exact once the error is under
//    `eye_exact_below`. Sub-movements superpose, so a new command during a shift never makes
//    a velocity step. A shift larger than the eyes carry in one saccade is split (head-free
//    gaze shifts, docs/calibration.md §3): the saccade goes only as far as keeps the eye within
//    `eye_saccade_reach` of the head and its amplitude within `eye_saccade_max`; the rest of
//    the gaze displacement is one sub-movement with the head's start and duration, so the
//    head carries it and the eye-in-head angle moves between two values inside the reach.
//    The reach holds both for the head now and for the end of its movement under way, so a
//    shift that starts while the head still turns the other way does not leave the eye
//    beyond the reach until the head reverses.
//  * Head: the settings' head solver (ik::head_contribution<> by default) gives the head target
//    (closed form of the paper's objective, then refined with the real eye positions so the
//    eyes end inside the eye reach, then the head range). One sub-movement (α = 0: no noise,
//    no corrections) of max(600 ms, k·|Δ|/head_peak_velocity), k the profile's peak factor
//    (1.875 for minimum jerk), starting U(100, 200) ms after the eyes.
//  * Eyes: each frame the look-at point is rebuilt from the gaze state and each eye's angles
//    are computed from it in that eye's frame (ik::eye_angles), so the eyes hold a world point
//    while the head moves (vestibulo-ocular reflex) and converge on near points. Eye angles
//    are clamped to the motor range (reached only for targets past the head range).
//  * Microsaccades (motion/microsaccade.hpp) in fixations, as conjugate eye rotations added to
//    both eyes' angles (the look-at point does not include them), blinks (motion/blink.hpp), gestures
//    (motion/gesture.hpp) and an optional per-frame head delta (the rhythmic head controller,
//    motion/rhythmic_head.hpp, or listener nods) are layered on top; the head sum is clamped to
//    the head range.
//  * Pursuit: when the commanded point or the rig moves slower than `pursuit_max_velocity`
//    (40°/s, smooth-pursuit speeds) the gaze follows it directly; a faster move or a jump
//    starts a new shift (a saccade), so the eyes never jump between frames. Pursuit that takes
//    the gaze away from the head while the eye is more than `pursuit_head_follow_beyond` (15°)
//    from the head's planned end moves the head with the gaze (the head carries the pursuit);
//    otherwise the head is re-planned every `head_replan` of pursuit.
//
// Streaming: push_target()/push_gesture() queue inputs (time-ordered, fixed capacity), step(t)
// processes every event up to t in time order and returns the pose at t. All random draws happen
// at event times that do not depend on the frame rate, and every curve is a closed form of
// time, so the same inputs and seed give the same curves at 30, 60 or 100 fps and bit-identical
// frames whether run in one process() call or step by step. step() is noexcept and does not
// allocate.
//
// Not guaranteed: targets outside head range + eye range (e.g. behind the body) are followed
// as far as the limits allow, turning the way the gaze was already turning; moving targets are
// followed by pursuit only as well as the caller updates their point.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "../core/math.hpp"
#include "../core/ring_buffer.hpp"
#include "../core/rng.hpp"
#include "../core/span.hpp"
#include "../core/static_vector.hpp"
#include "../core/status.hpp"
#include "../ik/angles.hpp"
#include "../ik/eye_angles.hpp"
#include "../ik/head_contribution.hpp"
#include "../ik/limits.hpp"
#include "blink.hpp"
#include "gesture.hpp"
#include "microsaccade.hpp"
#include "submovement.hpp"
#include "types.hpp"

namespace s3gaze {
namespace motion {

/// Runtime parameters of the controller (all radians / seconds).
struct controller_params {
  ik::eye_limits eye_limits{};       ///< motor range, ±45° / ±35°
  ik::head_limits head_limits{};     ///< neck range
  /// Eye angles saturate smoothly (C¹) within this margin of the motor range, so an eye that
  /// reaches its limit before the head arrives has no velocity step (0 = hard clamp). The
  /// head planner keeps settled eyes inside head_ik.eye_reach (24° / 20°), far below the knee.
  double eye_soft_margin = deg2rad(5.0);
  double eye_gain = 0.9;             ///< α of the eye sub-movements, in [0.5, 1]
  double eye_min_duration_s = 0.1;   ///< paper: 100 ms (longer per the main sequence)
  double eye_correction_interval_s = 0.2;  ///< paper: a new eye sub-movement every 200 ms
  double eye_exact_below = deg2rad(2.5);   ///< remaining error under which a sub-movement is exact
  /// Largest eye-in-head amplitude of one saccade (docs/calibration.md §3: eye amplitude in
  /// head-free gaze shifts saturates near 35°); the head carries the rest of the shift.
  double eye_saccade_max = deg2rad(30.0);
  /// A saccade ends with the eye at most this far from the head's direction at its start
  /// (pivot angles); the head carries the rest.
  double eye_saccade_reach = deg2rad(20.0);
  /// The head is planned so that each settled eye ends within this eccentricity of the head
  /// (both axes together), besides the head solver's eye_reach box.
  double eye_rest_max = deg2rad(20.0);
  double head_duration_s = 0.6;      ///< paper: 600 ms
  double head_peak_velocity = deg2rad(150.0);  ///< longer head movements for large shifts
  double head_latency_min_s = 0.1, head_latency_max_s = 0.2;  ///< head starts after the eyes
  double pursuit_max_velocity = deg2rad(40.0);  ///< rad/s; faster target motion is a new shift
  /// Pursuit that has moved the gaze this far since the head was last planned re-plans the
  /// head (a partner walking round the character, the body turning under a fixation).
  double head_replan = deg2rad(5.0);
  /// Pursuit that moves the gaze away from the head while the eye is farther than this from
  /// the head's planned end moves the head with it (the head carries the pursuit).
  double pursuit_head_follow_beyond = deg2rad(15.0);
  double min_distance_m = 0.1;       ///< look-at points closer than this are pushed out
  bool microsaccades = true;
  bool blinks = true;
  microsaccade_params microsaccade{};
  blink_params blink{};

  status validate() const noexcept {
    if (!eye_limits.valid() || !head_limits.valid()) return status::invalid_argument;
    if (!(eye_gain >= 0.5 && eye_gain <= 1.0)) return status::invalid_argument;
    if (!(eye_min_duration_s > 0.0) || !(eye_correction_interval_s > 0.0)) return status::invalid_argument;
    if (!(eye_exact_below >= 0.0) || !(head_duration_s > 0.0) || !(head_peak_velocity > 0.0))
      return status::invalid_argument;
    if (!(eye_saccade_max > 0.0) || !(eye_saccade_reach > 0.0) || !(eye_rest_max > 0.0))
      return status::invalid_argument;
    if (!(head_latency_min_s >= 0.0) || head_latency_max_s < head_latency_min_s) return status::invalid_argument;
    if (!(pursuit_max_velocity >= 0.0) || !(min_distance_m > 0.0) || !(head_replan > 0.0) ||
        !(pursuit_head_follow_beyond >= 0.0)) return status::invalid_argument;
    if (!(eye_soft_margin >= 0.0) || eye_soft_margin >= eye_limits.pitch_up ||
        eye_soft_margin >= eye_limits.pitch_down || eye_soft_margin >= eye_limits.yaw_max)
      return status::invalid_argument;
    if (!microsaccade.valid() || !blink.valid()) return status::invalid_argument;
    return status::ok;
  }
};

/// Compile-time settings. Derive and override what you need:
///   head_policy       θ_p policy of the default head solver (ik/head_contribution.hpp)
///   head_ik           (optional) the whole head-contribution solver; default
///                     ik::head_contribution<head_policy>. Any type with
///                     yaw_pitch solve(const ik::head_query&) const noexcept and members
///                     ik::eye_limits eye_reach, ik::head_limits limits. Its default-constructed
///                     value (weights, policy parameters, eye reach) is the controller's start.
///   velocity_profile  the shape of every sub-movement (eye, head, microsaccade):
///                     motion/submovement.hpp (default minimum_jerk)
///   params()          the run-time parameters pipeline::s3_animator starts from
struct controller_defaults {
  using head_policy = ik::default_head_policy;
  using velocity_profile = minimum_jerk;
  static constexpr std::size_t max_queued_targets = 128;
  static constexpr std::size_t max_gestures = 64;
  static controller_params params() noexcept { return controller_params{}; }
};

namespace detail {
template <class S, class = void>
struct head_ik_of {
  using type = ik::head_contribution<typename S::head_policy>;
};
template <class S>
struct head_ik_of<S, std::void_t<typename S::head_ik>> {
  using type = typename S::head_ik;
};
template <class S, class = void>
struct velocity_profile_of {
  using type = minimum_jerk;
};
template <class S>
struct velocity_profile_of<S, std::void_t<typename S::velocity_profile>> {
  using type = typename S::velocity_profile;
};
}  // namespace detail

template <class Settings = controller_defaults>
class gaze_controller {
 public:
  using head_ik_type = typename detail::head_ik_of<Settings>::type;
  using velocity_profile = typename detail::velocity_profile_of<Settings>::type;
  static_assert(ik::detail::is_head_solver<head_ik_type>::value,
                "head_ik: needs `ik::yaw_pitch solve(const ik::head_query& q) const noexcept` and members "
                "`ik::eye_limits eye_reach` and `ik::head_limits limits` (pipeline/contract.hpp)");
  static_assert(detail::is_velocity_profile<velocity_profile>::value,
                "velocity_profile: needs `static double position(double tau) noexcept` (s(0) = 0, s(1) = 1), "
                "`static double velocity(double t0, double tf, double t) noexcept` and "
                "`static constexpr double k_peak_velocity` (pipeline/contract.hpp)");
  static constexpr std::size_t k_max_targets = Settings::max_queued_targets;
  static constexpr std::size_t k_max_gestures = Settings::max_gestures;

  /// The head-contribution solver (weights, θ_p policy parameters, eye reach). Set before init()
  /// or between steps; init() copies the head range from params into it.
  head_ik_type head_ik{};

  /// Validates params and resets to a neutral pose (head 0, looking 2 m straight ahead) at t = 0.
  status init(const controller_params& params, const agent_rig& rig, std::uint64_t seed) noexcept {
    const status st = params.validate();
    if (st != status::ok) return st;
    if (!rig_finite(rig)) return status::non_finite;
    m_p = params;
    head_ik.limits = params.head_limits;
    m_rig = rig;
    rng root(seed);
    m_rng_eye = root.fork(k_stream_eye);
    m_rng_head = root.fork(k_stream_head);
    m_rng_ms = root.fork(k_stream_microsaccade);
    m_targets.clear();
    m_gestures.clear();
    m_t = 0.0;
    const double zero3[3] = {0.0, 0.0, det_log(2.0)};
    m_eye.reset(zero3);
    const double zero2[2] = {0.0, 0.0};
    m_head.reset(zero2);
    m_ms.reset(zero2);
    m_have_target = false;
    m_target_point = rig.head_pivot_world + rig.world_from_body * vec3d(0.0, 0.0, 2.0);
    m_target[0] = 0.0;
    m_target[1] = 0.0;
    m_target[2] = zero3[2];
    m_kind = gaze_kind::focus;
    m_tick_t = k_never;
    m_head_t = k_never;
    m_carry_start = -k_never;
    // the neutral start is a fixation too
    m_ms_t = params.microsaccades ? microsaccade_sampler::first_delay(m_rng_ms, params.microsaccade) : k_never;
    m_ms_count = 0;
    m_ms_last_amp = 0.0;
    m_blink.reset(params.blink, root.fork(k_stream_blink), 0.0);
    return status::ok;
  }

  /// Sets the starting pose (before the first step, or to teleport): head angles (only pitch and
  /// yaw are used; roll comes from gestures and deltas) and the point looked at.
  void set_pose(const ik::head_angles& head, const vec3d& look_at_world) noexcept {
    if (!finite3(look_at_world) || !std::isfinite(head.yaw) || !std::isfinite(head.pitch)) return;
    const double h[2] = {head.yaw, head.pitch};
    m_head.reset(h);
    m_target_point = look_at_world;
    body_angles(look_at_world, 0.0, m_target);
    m_eye.reset(m_target);
    const double zero2[2] = {0.0, 0.0};
    m_ms.reset(zero2);
    m_tick_t = k_never;
    m_head_t = k_never;
    m_carry_start = -k_never;
    m_ms_t = m_p.microsaccades ? m_t + microsaccade_sampler::first_delay(m_rng_ms, m_p.microsaccade) : k_never;
    m_have_target = true;
  }

  /// Changes the rig (body rotation, pivot, eyes); the gaze follows by pursuit or a new shift.
  /// A rig with non-finite values is ignored (the previous one stays).
  void set_rig(const agent_rig& rig) noexcept {
    if (rig_finite(rig)) m_rig = rig;
  }
  const agent_rig& rig() const noexcept { return m_rig; }
  const controller_params& params() const noexcept { return m_p; }

  /// Queues a gaze command. Commands must come in non-decreasing t_s (earlier ones are moved to
  /// the last queued time). Returns false when the queue is full.
  bool push_target(const gaze_command& c) noexcept {
    if (m_targets.full() || !finite3(c.point_world) || !(c.t_s == c.t_s)) return false;
    gaze_command q = c;
    if (!m_targets.empty() && q.t_s < m_targets.back().t_s) q.t_s = m_targets.back().t_s;
    if (q.t_s < m_t) q.t_s = m_t;
    return m_targets.push(q);
  }
  /// Queues a gesture; false when full or when t0_s / amplitude_deg are not finite (or the
  /// amplitude exceeds 180°). Gestures may overlap and come in any order; the queue is kept in
  /// start order (equal starts: push order) and overlapping gestures are summed in that order,
  /// so the frames do not depend on when a gesture was pushed as long as it is pushed before
  /// the step at its start time (streaming tags: pipeline::push_tag). Finished gestures leave
  /// the queue, so the capacity bounds the gestures pending at once.
  bool push_gesture(const gesture_span& g) noexcept {
    if (!std::isfinite(g.t0_s) || !std::isfinite(g.amplitude_deg) || std::fabs(g.amplitude_deg) > 180.0f)
      return false;
    const gesture_curve c = gesture_curve::from(g);
    if (!m_gestures.push_back(c)) return false;
    std::size_t i = m_gestures.size() - 1;
    for (; i > 0 && m_gestures[i - 1].t0_s > c.t0_s; --i) m_gestures[i] = m_gestures[i - 1];
    m_gestures[i] = c;
    return true;
  }
  /// Gestures queued and not finished yet (at most Settings::max_gestures).
  std::size_t gestures_pending() const noexcept { return m_gestures.size(); }
  /// Updates the point of the command in force (a moving partner) without a new command.
  void update_target_point(const vec3d& p) noexcept {
    if (finite3(p)) m_target_point = p;
  }

  std::size_t queued_targets() const noexcept { return m_targets.size(); }

  /// Convenience for a planner that reports, per control tick, the current look-at point and
  /// whether a new target was chosen (pipeline::gaze_decision): a shift queues `c` (its t_s is
  /// the tick time), otherwise the point in force is updated (pursuit); then step(c.t_s).
  frame_pose follow(const gaze_command& c, bool shift,
                    const ik::head_angles& head_delta = ik::head_angles{}) noexcept {
    if (shift || !m_have_target) {
      if (!push_target(c)) update_target_point(c.point_world);
    } else {
      update_target_point(c.point_world);
    }
    return step(c.t_s, head_delta);
  }

  /// Advances to time t_s (non-decreasing; an earlier time is treated as the last one) and
  /// returns the pose. `head_delta` (pitch, yaw, roll) is added to the head before clamping.
  frame_pose step(double t_s, const ik::head_angles& head_delta = ik::head_angles{}) noexcept {
    if (!(t_s >= m_t)) t_s = m_t;  // also catches NaN
    run_events(t_s);
    m_t = t_s;
    track(t_s);
    ik::head_angles d = head_delta;  // non-finite deltas count as 0
    if (!(d.pitch == d.pitch) || std::fabs(d.pitch) > 1e6) d.pitch = 0.0;
    if (!(d.yaw == d.yaw) || std::fabs(d.yaw) > 1e6) d.yaw = 0.0;
    if (!(d.roll == d.roll) || std::fabs(d.roll) > 1e6) d.roll = 0.0;
    return evaluate(t_s, d);
  }

  /// A block of frames: out[k] is frame first_frame + k, at time (first_frame + k) / fps
  /// (docs/conventions.md), with optional per-frame head deltas (deltas.size() == 0 or
  /// == out.size()). Calling it over consecutive blocks of any sizes gives the same bits as one
  /// call over all frames, or as step((first_frame + k) / fps) frame by frame.
  status process(span<frame_pose> out, std::uint64_t first_frame, double fps,
                 span<const ik::head_angles> deltas = span<const ik::head_angles>()) noexcept {
    if (!(fps > 0.0)) return status::invalid_argument;
    if (!deltas.empty() && deltas.size() != out.size()) return status::invalid_argument;
    for (std::size_t k = 0; k < out.size(); ++k)
      out[k] = step(static_cast<double>(first_frame + k) / fps, deltas.empty() ? ik::head_angles{} : deltas[k]);
    return status::ok;
  }

  // --- introspection (tests, tools) ---
  /// The gaze-driven head (no gestures, no deltas) at the last step's time.
  ik::yaw_pitch gaze_head(double t) const noexcept {
    double h[2];
    m_head.position(t, h);
    return {h[0], h[1]};
  }
  long long blink_count() const noexcept { return m_blink.count(); }
  long long microsaccade_count() const noexcept { return m_ms_count; }
  double last_microsaccade_amplitude() const noexcept { return m_ms_last_amp; }
  double time() const noexcept { return m_t; }

 private:
  static constexpr double k_never = 1e300;
  /// Random stream ids, forked from init()'s seed: eye-target noise, head, microsaccades,
  /// blinks. Fixed: changing one changes every output.
  static constexpr std::uint64_t k_stream_eye = 1, k_stream_head = 2, k_stream_microsaccade = 3, k_stream_blink = 4;

  static bool finite3(const vec3d& v) noexcept {
    return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
  }
  static bool rig_finite(const agent_rig& r) noexcept {
    return r.world_from_body.allFinite() && finite3(r.head_pivot_world) && finite3(r.eyes.center_offset) &&
           std::isfinite(r.eyes.interocular_m);
  }

  // Angles of a world point relative to the body, from the pivot: (yaw, pitch, ln r).
  void body_angles(const vec3d& p, double yaw_hint, double out[3]) const noexcept {
    const vec3d v = m_rig.world_from_body.transpose() * (p - m_rig.head_pivot_world);
    // Targets in front take yaw in (-pi, pi]. Only a target behind (|yaw| > 150 deg) while the
    // gaze is already turned past 90 deg keeps the branch of the turn under way (no flip).
    ik::yaw_pitch a = ik::angles_of(v);
    if (std::fabs(a.yaw) > deg2rad(150.0) && std::fabs(yaw_hint) > k_pi * 0.5)
      a.yaw = yaw_hint + ik::wrap_pi(a.yaw - yaw_hint);
    double r = v.norm();
    if (!(r > m_p.min_distance_m)) r = m_p.min_distance_m;
    out[0] = a.yaw;
    out[1] = clamp(a.pitch, -deg2rad(89.0), deg2rad(89.0));
    out[2] = det_log(r);
  }

  void run_events(double t) noexcept {
    for (;;) {
      // candidate times, in a fixed tie order
      double te = k_never;
      int which = -1;
      if (!m_targets.empty() && m_targets.front().t_s <= t && m_targets.front().t_s < te) {
        te = m_targets.front().t_s;
        which = 0;
      }
      if (m_tick_t <= t && m_tick_t < te) {
        te = m_tick_t;
        which = 1;
      }
      if (m_head_t <= t && m_head_t < te) {
        te = m_head_t;
        which = 2;
      }
      if (m_ms_t <= t && m_ms_t < te) {
        te = m_ms_t;
        which = 3;
      }
      if (m_p.blinks && m_blink.next_time() <= t && m_blink.next_time() < te) {
        te = m_blink.next_time();
        which = 4;
      }
      if (which < 0) return;
      m_eye.retire(te);
      m_head.retire(te);
      m_ms.retire(te);
      switch (which) {
        case 0: shift(te, m_targets.pop()); break;
        case 1: correct(te); break;
        case 2: start_head(te); break;
        case 3: microsaccade(te); break;
        case 4: m_blink.fire_spontaneous(); break;
        default: return;
      }
    }
  }

  static double norm2(double a, double b) noexcept { return std::sqrt(a * a + b * b); }

  // One eye sub-movement from the planned end toward the target; exact when close.
  void eye_submovement(double te) noexcept {
    double e[3];
    m_eye.planned_end(e);
    double d[3] = {m_target[0] - e[0], m_target[1] - e[1], m_target[2] - e[2]};
    const double a = norm2(d[0], d[1]);
    if (a >= m_p.eye_exact_below) {
      const double g = m_p.eye_gain, sd = (1.0 - g) * a / 3.0;
      d[0] = g * d[0] + m_rng_eye.normal(0.0, sd);
      d[1] = g * d[1] + m_rng_eye.normal(0.0, sd);
    }
    const double amp = norm2(d[0], d[1]);
    m_eye.add(te, main_sequence_duration_s(amp, m_p.eye_min_duration_s, velocity_profile::k_peak_velocity), d);
  }

  void shift(double te, const gaze_command& c) noexcept {
    m_cmd = c;
    m_kind = c.kind;
    m_target_point = c.point_world;
    double cur[3];
    m_eye.planned_end(cur);
    body_angles(c.point_world, cur[0], m_target);
    m_have_target = true;
    // head: target now, movement after the latency (no eye random draws here)
    double h_now[2];
    m_head.position(te, h_now);
    plan_head(te, c.dwell_s);
    m_head_t = te + m_rng_head.uniform(m_p.head_latency_min_s, m_p.head_latency_max_s);
    // eyes: the part of the shift the head carries (if any), then the saccade now, then
    // corrections every 200 ms
    carry_with_head(te, cur, h_now);
    eye_submovement(te);
    m_tick_t = te + m_p.eye_correction_interval_s;
    // fixational offset back to zero with the saccade
    double ms_end[2];
    m_ms.planned_end(ms_end);
    if (ms_end[0] != 0.0 || ms_end[1] != 0.0) {
      const double back[2] = {-ms_end[0], -ms_end[1]};
      m_ms.add(te, m_p.eye_min_duration_s, back);
    }
    m_ms_t = k_never;
    if (m_p.blinks) {
      double h[2];
      m_head.planned_end(h);
      m_blink.on_shift(te, norm2(m_head_target.yaw - h[0], m_head_target.pitch - h[1]));
    }
  }

  // Head movement duration for a displacement of a (rad).
  double head_duration(double a) const noexcept {
    const double dur = velocity_profile::k_peak_velocity * a / m_p.head_peak_velocity;
    return dur < m_p.head_duration_s ? m_p.head_duration_s : dur;
  }

  // Largest s in [0, 1] such that a saccade over s·(dy, dp) from eye-in-head (ey, ep) keeps
  // s·|d| <= eye_saccade_max and ends within eye_saccade_reach (or, starting outside it, does
  // not end farther out than it started).
  double saccade_fraction(double ey, double ep, double dy, double dp) const noexcept {
    const double dd = dy * dy + dp * dp;
    if (!(dd > 0.0)) return 1.0;
    double s = 1.0;
    const double amax = m_p.eye_saccade_max;
    if (dd > amax * amax) s = amax / std::sqrt(dd);
    const double r = m_p.eye_saccade_reach;
    const double b = ey * dy + ep * dp, c = ey * ey + ep * ep - r * r;
    // |e + s d|² = dd s² + 2 b s + (|e|² − r²)
    if (dd * s * s + 2.0 * b * s + c <= 0.0) return s;
    double sr;
    if (c > 0.0) {
      sr = -2.0 * b / dd;  // outside: not farther out than the start
    } else {
      sr = (-b + std::sqrt(b * b - dd * c)) / dd;
    }
    if (!(sr > 0.0)) sr = 0.0;
    return sr < s ? sr : s;
  }

  // The part of the shift from the planned gaze `from` to m_target that the eyes do not carry
  // in one saccade: one gaze sub-movement with the head's start (m_head_t) and duration, so the
  // head carries it. A carried part of an earlier shift that has not started is dropped first
  // (its head movement was replaced by this shift's; only carried parts start later than now).
  void carry_with_head(double te, double from[3], const double h_now[2]) noexcept {
    if (m_carry_start > te) {  // not started: it contributes nothing yet, so dropping it is smooth
      m_eye.drop_unstarted(te);
      m_eye.planned_end(from);
    }
    m_carry_start = -k_never;
    const double dy = m_target[0] - from[0], dp = m_target[1] - from[1];
    double hp[2];
    m_head.planned_end(hp);
    // A head still turning (a reversal: the shift starts before the last head movement ends)
    // goes on to its planned end before this shift's head movement takes it back, so the
    // saccade keeps the eye within reach of both the head now and that end.
    double s = saccade_fraction(from[0] - h_now[0], from[1] - h_now[1], dy, dp);
    const double s_end = saccade_fraction(from[0] - hp[0], from[1] - hp[1], dy, dp);
    if (s_end < s) s = s_end;
    if (s >= 1.0) return;
    const double d[3] = {(1.0 - s) * dy, (1.0 - s) * dp, 0.0};
    m_carry_start = m_head_t;
    m_eye.add(m_carry_start, head_duration(norm2(m_head_target.yaw - hp[0], m_head_target.pitch - hp[1])), d);
  }

  void plan_head(double te, double dwell_s) noexcept {
    m_drift[0] = m_drift[1] = 0.0;
    double h[2];
    m_head.position(te, h);
    ik::head_query q;
    q.gaze = {m_target[0], m_target[1]};
    q.current_head = {h[0], h[1]};
    q.dwell_s = dwell_s;
    q.kind = m_kind;
    ik::yaw_pitch head = head_ik.solve(q);
    // Refine with the real eye positions: move the head just enough that both eyes end inside
    // the eye reach (the pivot-based angles of the solver ignore the eyes' offset).
    const ik::eye_limits& reach = head_ik.eye_reach;
    for (int it = 0; it < 16; ++it) {
      const ik::mat3d wfh = m_rig.world_from_body * ik::head_rotation({head.pitch, head.yaw, 0.0});
      const ik::yaw_pitch l = ik::eye_angles_raw(wfh, m_rig.head_pivot_world, m_rig.eyes.left_offset(),
                                                 m_target_point, 0.0);
      const ik::yaw_pitch r = ik::eye_angles_raw(wfh, m_rig.head_pivot_world, m_rig.eyes.right_offset(),
                                                 m_target_point, 0.0);
      auto excess = [](double v, double lo, double hi) { return v > hi ? v - hi : (v < lo ? v - lo : 0.0); };
      const double ly = excess(l.yaw, -reach.yaw_max, reach.yaw_max);
      const double ry = excess(r.yaw, -reach.yaw_max, reach.yaw_max);
      const double lp = excess(l.pitch, -reach.pitch_up, reach.pitch_down);
      const double rp = excess(r.pitch, -reach.pitch_up, reach.pitch_down);
      double ey = std::fabs(ly) > std::fabs(ry) ? ly : ry;
      double ep = std::fabs(lp) > std::fabs(rp) ? lp : rp;
      // eccentricity of the farther eye beyond eye_rest_max: move the head along it
      if (ey == 0.0 && ep == 0.0) {
        const double nl = norm2(l.yaw, l.pitch), nr = norm2(r.yaw, r.pitch);
        const ik::yaw_pitch& e = nl > nr ? l : r;
        const double n = nl > nr ? nl : nr;
        if (n > m_p.eye_rest_max + 1e-9) {
          const double k = 1.0 - m_p.eye_rest_max / n;
          ey = k * e.yaw;
          ep = k * e.pitch;
        }
      }
      if (ey == 0.0 && ep == 0.0) break;
      // behind the head the eye yaw wraps: push toward the side the gaze state turns to
      head.yaw += (std::fabs(ey) > k_pi * 0.5) ? (m_target[0] >= head.yaw ? 1.0 : -1.0) * deg2rad(30.0) : ey;
      head.pitch += ep;
      head = m_p.head_limits.clamped(head);
    }
    m_head_target = head;
  }

  void start_head(double te) noexcept {
    m_head_t = k_never;
    double h[2];
    m_head.planned_end(h);
    const double d[2] = {m_head_target.yaw - h[0], m_head_target.pitch - h[1]};
    const double a = norm2(d[0], d[1]);
    if (a == 0.0) return;
    m_head.add(te, head_duration(a), d);
  }

  void correct(double te) noexcept {
    double e[3];
    m_eye.planned_end(e);
    const double a = norm2(m_target[0] - e[0], m_target[1] - e[1]);
    if (a <= 1e-7 && std::fabs(m_target[2] - e[2]) <= 1e-7) {
      m_tick_t = k_never;
      // fixation starts when the last eye sub-movement ends
      if (m_p.microsaccades) {
        double fix = m_eye.moving() ? m_eye.end_time() : te;
        double t = fix + microsaccade_sampler::first_delay(m_rng_ms, m_p.microsaccade);
        m_ms_t = t > te ? t : te;
      }
      return;
    }
    eye_submovement(te);
    m_tick_t = te + m_p.eye_correction_interval_s;
  }

  void microsaccade(double te) noexcept {
    double off[2], nxt[2];
    m_ms.planned_end(off);
    microsaccade_sampler::step(m_rng_ms, m_p.microsaccade, off, nxt);
    const double d[2] = {nxt[0] - off[0], nxt[1] - off[1]};
    const double a = norm2(d[0], d[1]);
    m_ms.add(te, microsaccade_sampler::duration_s(a), d);
    ++m_ms_count;
    m_ms_last_amp = a;
    m_ms_t = te + microsaccade_sampler::interval(m_rng_ms, m_p.microsaccade);
  }

  // Pursuit of a moving point / rig; large jumps start a new shift.
  void track(double t) noexcept {
    const double dt = t - m_track_t;
    m_track_t = t;
    if (!m_have_target) return;
    double now[3];
    body_angles(m_target_point, m_target[0], now);
    const double d[3] = {now[0] - m_target[0], now[1] - m_target[1], now[2] - m_target[2]};
    if (d[0] == 0.0 && d[1] == 0.0 && d[2] == 0.0) return;
    // a tiny floor so float noise of a static rig never counts as a jump
    if (norm2(d[0], d[1]) <= m_p.pursuit_max_velocity * dt + 1e-9) {
      m_eye.offset(d);
      m_target[0] = now[0];
      m_target[1] = now[1];
      m_target[2] = now[2];
      // The head follows a pursuit that takes the gaze away from it beyond the dead zone of
      // the head policy (head-free pursuit: the head carries the target's angular velocity),
      // so the eyes do not lag into the periphery between head re-plans.
      double hp[2];
      m_head.planned_end(hp);
      const double ey = now[0] - d[0] - hp[0], ep = now[1] - d[1] - hp[1];
      if (norm2(ey, ep) > m_p.pursuit_head_follow_beyond && ey * d[0] + ep * d[1] > 0.0) {
        const double hd[2] = {d[0], d[1]};
        m_head.offset(hd);
      } else {
        m_drift[0] += d[0];
        m_drift[1] += d[1];
      }
      if (norm2(m_drift[0], m_drift[1]) > m_p.head_replan && m_head_t == k_never) {
        m_head.retire(t);
        plan_head(t, m_cmd.dwell_s);
        start_head(t);  // smooth pursuit: the head follows without a new latency
        m_drift[0] = m_drift[1] = 0.0;
      }
      return;
    }
    gaze_command c = m_cmd;
    c.t_s = t;
    c.point_world = m_target_point;
    m_eye.retire(t);
    m_head.retire(t);
    m_ms.retire(t);
    shift(t, c);
  }

  frame_pose evaluate(double t, const ik::head_angles& delta) noexcept {
    frame_pose f;
    f.t_s = t;
    f.kind = m_kind;
    double g[3], ms[2], h[2];
    m_eye.position(t, g);
    m_ms.position(t, ms);
    m_head.position(t, h);
    gesture_offset go;
    for (std::size_t i = 0; i < m_gestures.size();) {
      if (m_gestures[i].end_s() <= t) {  // finished: contributes exactly 0 from now on
        m_gestures.erase(i);             // (order kept: the sum order stays start order)
        continue;
      }
      go += m_gestures[i].at(t);
      ++i;
    }
    const double gy = g[0] + go.gaze_yaw;
    const double gp = clamp(g[1] + go.gaze_pitch, -deg2rad(89.0), deg2rad(89.0));
    f.look_at_world = m_rig.head_pivot_world +
                      m_rig.world_from_body * (ik::direction(gy, gp) * det_exp(g[2]));
    ik::head_angles head{h[1] + go.head_pitch + delta.pitch, h[0] + go.head_yaw + delta.yaw,
                         go.head_roll + delta.roll};
    f.head = m_p.head_limits.clamped(head);
    const ik::mat3d wfh = m_rig.world_from_body * ik::head_rotation(f.head);
    // Eye angles toward the look-at point (vergence, VOR), plus the fixational offset: a
    // microsaccade is a conjugate eye rotation, so it is added to both eyes' angles (the gaze
    // error it causes is at most microsaccade.radius, whatever the distance).
    // Yaw branch (matters only for points behind the head): the one of the gaze curve itself,
    // gaze yaw minus head yaw, which is continuous in time. The previous (clamped) eye yaw is
    // no hint there: a point crossing the back of the head would flip a saturated eye from
    // one limit to the other (90 deg) between two frames.
    const double yaw_hint = gy - f.head.yaw;
    ik::yaw_pitch l = ik::eye_angles_raw(wfh, m_rig.head_pivot_world, m_rig.eyes.left_offset(), f.look_at_world,
                                         yaw_hint);
    ik::yaw_pitch r = ik::eye_angles_raw(wfh, m_rig.head_pivot_world, m_rig.eyes.right_offset(), f.look_at_world,
                                         yaw_hint);
    l.yaw += ms[0];
    l.pitch += ms[1];
    r.yaw += ms[0];
    r.pitch += ms[1];
    ik::eye_pair eyes;
    eyes.left = m_p.eye_limits.soft_clamped(l, m_p.eye_soft_margin);
    eyes.right = m_p.eye_limits.soft_clamped(r, m_p.eye_soft_margin);
    f.eye_left = eyes.left;
    f.eye_right = eyes.right;
    f.blink = m_p.blinks ? static_cast<float>(m_blink.closure(t)) : 0.0f;
    return f;
  }

  controller_params m_p{};
  agent_rig m_rig{};
  rng m_rng_eye{}, m_rng_head{}, m_rng_ms{};
  ring_buffer<gaze_command, k_max_targets> m_targets;
  static_vector<gesture_curve, k_max_gestures> m_gestures;
  submovement_sum<3, 16, velocity_profile> m_eye;
  submovement_sum<2, 8, velocity_profile> m_head;
  submovement_sum<2, 8, velocity_profile> m_ms;
  blink_generator m_blink;
  gaze_command m_cmd{};
  vec3d m_target_point{0.0, 0.0, 1.0};
  double m_target[3] = {0.0, 0.0, 0.0};
  double m_drift[2] = {0.0, 0.0};  // pursuit since the last head plan
  double m_carry_start = -k_never;  // start of the last part carried with the head (carry_with_head)
  double m_track_t = 0.0;           // time of the last pursuit check
  ik::yaw_pitch m_head_target{};
  gaze_kind m_kind = gaze_kind::focus;
  double m_t = 0.0;
  double m_tick_t = k_never, m_head_t = k_never, m_ms_t = k_never;
  long long m_ms_count = 0;
  double m_ms_last_amp = 0.0;
  bool m_have_target = false;
};

}  // namespace motion
}  // namespace s3gaze
