// SPDX-License-Identifier: MIT
// training/gaze_teacher.hpp (training kit, not installed): a statistical gaze teacher — an aversion policy locked to speech events.
//
// What it is. A semi-Markov focus/aversion process whose bouts are drawn from the human
// bout distributions of docs/calibration.md §1 (Wohltjen & Wheatley 2021; deciles mapped through
// a standard normal, log-normal tails), scaled per context (speaking / listening), and
// interrupted by the speech events of Andrist et al. (2013, 2014; docs/calibration.md §2):
//   - cognitive aversions around the agent's own turn onsets (planning speech),
//   - a look back at the partner before the agent's own turn ends (floor management),
//   - regulating ("intimacy") aversions when a focus bout has run its course, placed at the
//     next pause / phrase boundary while speaking (waiting at most max_wait_s),
//   - listener behaviour: longer focus bouts while the partner holds the floor.
// The free parameters (bout scales, probabilities, cognitive duration) were fitted by
// models/recipes/fit_teacher.py so that over long synthetic dialogues (dialogue_timing
// below) the labels reproduce §1: focus share 0.72, 0.69 speaking / 0.76 listening, bout
// medians 2.04 s / 0.96 s, the dip after own turn onset and the rise before own turn end.
// The fitted values are the defaults of teacher_params; models/data/teacher_fit.json holds
// the fit's report.
//
// Uses. (1) It labels the synthetic corpus the default aversion network is distilled from
// (models/recipes/). (2) It can be used on its own as an alternative aversion policy: feed
// one teacher_input per frame and read p_avert / state (streaming, noexcept, no
// allocation, deterministic for a seed). Lookahead (time until the own turn ends, until the
// next own turn) is optional: with it the look-back and the pre-onset part of cognitive
// aversions are placed as in the calibration, without it they degrade gracefully (no
// look-back; cognitive aversions start at the onset).
//
// What it does not guarantee: it knows nothing of the scene, the script or the words; the
// statistics hold on average over long dialogues (minutes), not per turn.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <s3gaze/core/math.hpp>
#include <s3gaze/core/rng.hpp>
#include <s3gaze/core/span.hpp>
#include <s3gaze/core/status.hpp>
#include <s3gaze/gaze/aversion_features.hpp>
#include <s3gaze/training/cue_teacher_fit.hpp>
#include <s3gaze/training/teacher_fit.hpp>

namespace s3gaze::gaze {

/// A time interval [start_s, end_s) of speech (or of a turn), seconds: the runtime's
/// gaze::interval (gaze/aversion_features.hpp), the type the turn tracker reads sentences in.
using speech_interval = interval;

/// Why the teacher is looking where it looks.
enum class teacher_kind : std::uint8_t {
  focus = 0,       ///< looking at the partner
  cognitive = 1,   ///< planning aversion around an own turn onset
  regulating = 2,  ///< intimacy-regulating aversion (speaking or listening)
};

/// One frame of the teacher's inputs. Only own_turn/own_speaking/partner_turn are needed;
/// the lookahead fields are optional (< 0 = unknown).
struct teacher_input {
  bool own_speaking = false;      ///< own voice active in this frame
  bool partner_speaking = false;  ///< partner's voice active in this frame
  bool own_turn = false;          ///< inside an own turn (speech and within-turn pauses)
  bool partner_turn = false;      ///< inside a partner's turn
  bool boundary = false;          ///< a pause / phrase boundary of the own speech starts here
  float s_since_turn_start = 0.f; ///< seconds since the own turn began (0 outside turns)
  float s_until_turn_end = -1.f;  ///< seconds until the own turn ends; < 0 unknown
  float s_until_next_turn = -1.f; ///< outside own turns: seconds until the next one; < 0 unknown
  float turn_length_s = -1.f;     ///< length of the current/next own turn; < 0 unknown
  /// The aversion network's own input [133] at this frame (seconds until the own transcript
  /// sentence ends while the own voice is active, 0 while it is not; see turn_tracker); < 0
  /// unknown. Filled by add_network_timing(); cue_gaze_teacher keys its cognitive rule to it.
  float sentence_remaining_s = -1.f;
};

/// Per-frame flags on the network's frame grid from speech intervals whose ends are frame
/// boundaries (frame k spans [k/fps, (k+1)/fps)): 1 for the frames of [round(start x fps),
/// round(end x fps)). The inverse of turning a run of voice-activity frames [k0, k1) into the
/// interval [k0/fps, k1/fps), as dump-features does.
inline status flags_from_intervals(span<const speech_interval> v, double fps, span<std::uint8_t> out) noexcept {
  if (!(fps > 0.0)) return status::invalid_argument;
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = 0;
  const long n = static_cast<long>(out.size());
  for (const speech_interval& x : v)
    for (long k = std::max(0L, std::lround(x.start_s * fps)); k < std::min(n, std::lround(x.end_s * fps)); ++k)
      out[static_cast<std::size_t>(k)] = 1;
  return status::ok;
}

/// Copies the network's turn-timing input [133] (turn_tracker / compute_turn_timing of the
/// same voice activity and transcript sentences) into teacher inputs, frame by frame.
inline status add_network_timing(span<const turn_timing> timing, span<teacher_input> in) noexcept {
  if (timing.size() < in.size()) return status::invalid_argument;
  for (std::size_t k = 0; k < in.size(); ++k)
    in[k].sentence_remaining_s = timing[k].own_speaking ? timing[k].sentence_remaining_s : 0.f;
  return status::ok;
}

/// One frame of the teacher's output.
struct teacher_output {
  float p_avert = 0.f;       ///< 1 while averted, 0 while focused (a hard label)
  bool averted = false;
  teacher_kind kind = teacher_kind::focus;
};

/// Bout-duration law: the deciles of a human distribution, mapped from z ~ N(0,1)
/// piecewise-linearly in log duration, with log-normal tails of slope sigma beyond the
/// outer deciles. Deterministic (uses rng::normal only).
struct bout_law {
  double deciles_s[9];
  double tail_sigma;
  double min_s, max_s;

  /// The duration for a standard-normal z, times `scale`.
  double at(double z, double scale) const noexcept {
    constexpr double zq[9] = {-1.2815515655, -0.8416212336, -0.5244005127, -0.2533471031, 0.0,
                              0.2533471031,  0.5244005127,  0.8416212336,  1.2815515655};
    double lg;
    if (z <= zq[0]) {
      lg = det_log(deciles_s[0]) + (z - zq[0]) * tail_sigma;
    } else if (z >= zq[8]) {
      lg = det_log(deciles_s[8]) + (z - zq[8]) * tail_sigma;
    } else {
      int k = 0;
      while (k < 7 && z > zq[k + 1]) ++k;
      const double a = (z - zq[k]) / (zq[k + 1] - zq[k]);
      lg = (1.0 - a) * det_log(deciles_s[k]) + a * det_log(deciles_s[k + 1]);
    }
    return clamp(det_exp(lg) * scale, min_s, max_s);
  }
  double sample(rng& r, double scale) const noexcept { return at(r.normal(), scale); }
};

/// §1 focus bouts (deciles 0.55 ... 8.28 s; log-normal sigma 1.09).
inline constexpr bout_law k_focus_bouts{{0.55, 0.90, 1.24, 1.59, 2.04, 2.59, 3.49, 5.02, 8.28},
                                        1.09, 0.10, 60.0};
/// §1 aversion bouts (deciles 0.17 ... 3.15 s; log-normal sigma 0.955).
inline constexpr bout_law k_aversion_bouts{{0.17, 0.37, 0.55, 0.74, 0.96, 1.23, 1.62, 2.16, 3.15},
                                           0.955, 0.08, 12.0};

/// Parameters. The fitted defaults come from models/data/teacher_fit.json (fit_teacher.py),
/// through the generated training/teacher_fit.hpp; Andrist's timing values are kept where §1
/// agreed.
struct teacher_params {
  // Bout scales (multiply the §1 bout laws) per context.
  double focus_scale_speaking = training::teacher_fit::k_focus_scale_speaking;
  double focus_scale_listening = training::teacher_fit::k_focus_scale_listening;
  double avert_scale_speaking = training::teacher_fit::k_avert_scale_speaking;
  double avert_scale_listening = training::teacher_fit::k_avert_scale_listening;
  // Cognitive aversion at own turn onsets.
  double p_cognitive = training::teacher_fit::k_p_cognitive;          ///< probability per own turn (of at least min_turn_s)
  double cognitive_offset_mean_s = training::teacher_fit::k_cognitive_offset_mean_s;///< start relative to the onset (negative = before)
  double cognitive_offset_sd_s = 0.25;
  double cognitive_duration_mean_s = training::teacher_fit::k_cognitive_duration_mean_s;  ///< from the start; Andrist: 1.0 + 1.2 s
  double cognitive_duration_sd_s = 0.4;
  double cognitive_min_s = 0.5, cognitive_max_s = 3.0;
  double min_turn_s = 1.0;             ///< shorter turns (backchannels) get no cognitive aversion
  // Look-back before the own turn ends (needs s_until_turn_end).
  double p_lookback = training::teacher_fit::k_p_lookback;
  double lookback_mean_s = training::teacher_fit::k_lookback_mean_s, lookback_sd_s = 0.5;  ///< Andrist: N(2.3, 0.5) s
  double lookback_min_s = 0.5, lookback_max_s = 4.0;
  double lookback_short_fraction = 0.25;  ///< for turns shorter than the drawn lead
  // Regulating aversions while speaking wait for a pause / phrase boundary this long.
  double max_wait_s = 1.0;
};

/// The teacher: feed one teacher_input per frame (fixed frame period dt).
class statistical_gaze_teacher {
 public:
  statistical_gaze_teacher() noexcept { reset(0x6A2E7EAC4Eull); }
  explicit statistical_gaze_teacher(std::uint64_t seed, const teacher_params& p = {}) noexcept
      : m_p(p) {
    reset(seed);
  }

  const teacher_params& params() const noexcept { return m_p; }
  void set_params(const teacher_params& p) noexcept { m_p = p; }

  /// Restarts from a focused state with a new seed.
  void reset(std::uint64_t seed) noexcept {
    m_rng.reseed(seed);
    m_averted = false;
    m_kind = teacher_kind::focus;
    m_remaining = 0.0;
    m_focus_elapsed = 0.0;
    m_focus_due = k_focus_bouts.sample(m_rng, m_p.focus_scale_listening);
    m_wait = 0.0;
    m_prev_turn = false;
    m_cog_decided = false;
    m_cog_planned = false;
    m_cog_started = false;
    m_cog_offset = 0.0;
    m_cog_duration = 0.0;
    m_lb_apply = false;
    m_lb_lead = 0.0;
    m_lb_active = false;
  }

  /// Advances by one frame of length dt_s (> 0) and returns the label of that frame.
  teacher_output step(const teacher_input& in, double dt_s) noexcept {
    const bool speaking = in.own_turn;
    // ---- own turn onset / end -------------------------------------------------------
    if (in.own_turn && !m_prev_turn) on_turn_start(in);
    if (!in.own_turn && m_prev_turn) {
      m_lb_active = false;
      m_cog_decided = false;
      m_cog_started = false;
      m_cog_planned = false;
      // A focus bout that was held by the look-back may end soon after the turn.
      if (!m_averted && m_focus_due > 1e8) m_focus_due = m_focus_elapsed + draw_focus(false) * 0.5;
    }
    // ---- cognitive aversion: planned from lookahead before the onset ---------------
    if (!in.own_turn && in.s_until_next_turn >= 0.f && !m_cog_decided) {
      const bool long_enough = !(in.turn_length_s >= 0.f) || in.turn_length_s >= m_p.min_turn_s;
      decide_cognitive(long_enough);
    }
    if (m_cog_planned && !m_cog_started) {
      const double rel = in.own_turn ? in.s_since_turn_start
                                     : (in.s_until_next_turn >= 0.f ? -in.s_until_next_turn : -1e9);
      if (rel >= m_cog_offset) start_cognitive(m_cog_duration - (rel - m_cog_offset));
    }
    // ---- look-back before the own turn ends -----------------------------------------
    if (in.own_turn && m_lb_apply && !m_lb_active && in.s_until_turn_end >= 0.f &&
        in.s_until_turn_end <= m_lb_lead) {
      m_lb_active = true;
      if (m_averted) to_focus(speaking);
      m_focus_due = 1e9;  // hold the partner until the turn is over
    }
    // ---- bout dynamics --------------------------------------------------------------
    if (m_averted) {
      m_remaining -= dt_s;
      if (m_remaining <= 0.0) to_focus(speaking);
    } else {
      m_focus_elapsed += dt_s;
      if (!m_lb_active && m_focus_elapsed >= m_focus_due) {
        if (speaking && !in.boundary && m_wait < m_p.max_wait_s) {
          m_wait += dt_s;
        } else {
          m_averted = true;
          m_kind = teacher_kind::regulating;
          m_remaining = k_aversion_bouts.sample(
              m_rng, speaking ? m_p.avert_scale_speaking : m_p.avert_scale_listening);
          m_wait = 0.0;
        }
      }
    }
    m_prev_turn = in.own_turn;
    teacher_output o;
    o.averted = m_averted;
    o.p_avert = m_averted ? 1.f : 0.f;
    o.kind = m_kind;
    return o;
  }

 private:
  double draw_focus(bool speaking) noexcept {
    return k_focus_bouts.sample(m_rng, speaking ? m_p.focus_scale_speaking : m_p.focus_scale_listening);
  }
  void to_focus(bool speaking) noexcept {
    m_averted = false;
    m_kind = teacher_kind::focus;
    m_focus_elapsed = 0.0;
    m_wait = 0.0;
    m_focus_due = draw_focus(speaking);
  }
  void decide_cognitive(bool long_enough) noexcept {
    m_cog_decided = true;
    m_cog_started = false;
    // Draw all three numbers unconditionally so the stream does not depend on the branch.
    const bool yes = m_rng.bernoulli(m_p.p_cognitive);
    m_cog_offset = m_rng.normal(m_p.cognitive_offset_mean_s, m_p.cognitive_offset_sd_s);
    m_cog_duration = clamp(m_rng.normal(m_p.cognitive_duration_mean_s, m_p.cognitive_duration_sd_s),
                           m_p.cognitive_min_s, m_p.cognitive_max_s);
    m_cog_planned = yes && long_enough;
  }
  void start_cognitive(double duration) noexcept {
    m_cog_started = true;
    if (duration < 0.1) return;
    m_averted = true;
    m_kind = teacher_kind::cognitive;
    m_remaining = std::max(m_remaining, duration);
    m_wait = 0.0;
  }
  void on_turn_start(const teacher_input& in) noexcept {
    if (!m_cog_decided) {
      const bool long_enough = !(in.turn_length_s >= 0.f) || in.turn_length_s >= m_p.min_turn_s;
      decide_cognitive(long_enough);
      // Without lookahead the pre-onset part is lost: start no earlier than the onset.
      if (m_cog_offset < 0.0) {
        m_cog_duration += m_cog_offset;
        m_cog_offset = 0.0;
      }
    }
    const bool lb = m_rng.bernoulli(m_p.p_lookback);
    double lead = clamp(m_rng.normal(m_p.lookback_mean_s, m_p.lookback_sd_s), m_p.lookback_min_s,
                        m_p.lookback_max_s);
    if (in.turn_length_s >= 0.f && lead > in.turn_length_s)
      lead = m_p.lookback_short_fraction * in.turn_length_s;
    m_lb_apply = lb;
    m_lb_lead = lead;
    m_lb_active = false;
    // Speaking: the running focus bout is re-drawn with the speaking scale.
    if (!m_averted) m_focus_due = std::min(m_focus_due, m_focus_elapsed + draw_focus(true));
  }

  teacher_params m_p{};
  rng m_rng{};
  bool m_averted = false;
  teacher_kind m_kind = teacher_kind::focus;
  double m_remaining = 0.0, m_focus_elapsed = 0.0, m_focus_due = 0.0, m_wait = 0.0;
  bool m_prev_turn = false;
  bool m_cog_decided = false, m_cog_planned = false, m_cog_started = false;
  double m_cog_offset = 0.0, m_cog_duration = 0.0;
  bool m_lb_apply = false, m_lb_active = false;
  double m_lb_lead = 0.0;
};

// ---------------------------------------------------------------------------------------
// Offline helpers: turns from speech intervals, per-frame inputs, labelling a dialogue.
// ---------------------------------------------------------------------------------------

/// Rules that group one party's speech intervals into turns.
struct turn_rules {
  double max_pause_s = 1.0;     ///< a longer silence ends the turn
  double max_partner_s = 0.5;   ///< partner speech longer than this inside a pause ends it
};

/// Groups `own` speech intervals (sorted by start, non-overlapping) into turns. Returns the
/// number of turns written (at most out.size(); capacity_exceeded via `st` when it was
/// too small).
inline std::size_t segment_turns(span<const speech_interval> own, span<const speech_interval> partner,
                                 span<speech_interval> out, status* st = nullptr,
                                 const turn_rules& rules = {}) noexcept {
  if (st) *st = status::ok;
  std::size_t n = 0;
  std::size_t pj = 0;
  for (std::size_t i = 0; i < own.size(); ++i) {
    bool extend = false;
    if (n > 0) {
      const double gap0 = out[n - 1].end_s, gap1 = own[i].start_s;
      if (gap1 - gap0 <= rules.max_pause_s) {
        double partner_in_gap = 0.0;
        while (pj < partner.size() && partner[pj].end_s <= gap0) ++pj;
        for (std::size_t k = pj; k < partner.size() && partner[k].start_s < gap1; ++k)
          partner_in_gap += std::min(gap1, partner[k].end_s) - std::max(gap0, partner[k].start_s);
        extend = partner_in_gap <= rules.max_partner_s;
      }
    }
    if (extend) {
      out[n - 1].end_s = std::max(out[n - 1].end_s, own[i].end_s);
    } else {
      if (n >= out.size()) {
        if (st) *st = status::capacity_exceeded;
        return n;
      }
      out[n++] = own[i];
    }
  }
  return n;
}

/// Fills one teacher_input per frame (frame k covers [k/fps, (k+1)/fps)) from both parties'
/// speech intervals and turns (from segment_turns). Lookahead fields are filled (offline).
inline status make_teacher_inputs(span<const speech_interval> own_speech,
                                  span<const speech_interval> partner_speech,
                                  span<const speech_interval> own_turns,
                                  span<const speech_interval> partner_turns, double fps,
                                  span<teacher_input> out) noexcept {
  if (!(fps > 0.0)) return status::invalid_argument;
  std::size_t is = 0, ip = 0, it = 0, ipt = 0;
  bool prev_speaking = false;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double t = (static_cast<double>(k) + 0.5) / fps;
    teacher_input in;
    while (is < own_speech.size() && own_speech[is].end_s <= t) ++is;
    while (ip < partner_speech.size() && partner_speech[ip].end_s <= t) ++ip;
    while (it < own_turns.size() && own_turns[it].end_s <= t) ++it;
    while (ipt < partner_turns.size() && partner_turns[ipt].end_s <= t) ++ipt;
    in.own_speaking = is < own_speech.size() && own_speech[is].start_s <= t;
    in.partner_speaking = ip < partner_speech.size() && partner_speech[ip].start_s <= t;
    in.partner_turn = ipt < partner_turns.size() && partner_turns[ipt].start_s <= t;
    if (it < own_turns.size()) {
      const speech_interval& tr = own_turns[it];
      in.turn_length_s = static_cast<float>(tr.end_s - tr.start_s);
      if (tr.start_s <= t) {
        in.own_turn = true;
        in.s_since_turn_start = static_cast<float>(t - tr.start_s);
        in.s_until_turn_end = static_cast<float>(tr.end_s - t);
      } else {
        in.s_until_next_turn = static_cast<float>(tr.start_s - t);
      }
    }
    in.boundary = in.own_turn && prev_speaking && !in.own_speaking;
    prev_speaking = in.own_speaking;
    out[k] = in;
  }
  return status::ok;
}

// ---------------------------------------------------------------------------------------
// A synthetic two-party timing model (speech activity only): used to fit the teacher, in
// the realism tests, and mirrored by the corpus generator (models/recipes/make_corpus.py).
// ---------------------------------------------------------------------------------------

/// Turn-taking statistics. Turn length: log-normal with median 2 s (§1 deciles 0 1 1 1 2 3
/// 4 5 9 s at 1 s resolution, sigma 1.1); within a turn, phrases (median 1.5 s) separated by
/// pauses (median 0.35 s, 0.15–1.0 s); floor transfer offsets N(0.2, 0.45) s clamped to
/// [-0.8, 2.0] (negative = overlap; Heldner & Edlund 2010 report ~40% overlaps, mode near
/// 0.2 s); the same speaker continues after a long pause with probability 0.12; listener
/// backchannels (0.25–0.6 s) at 0.06 per second of partner speech.
struct timing_params {
  double turn_median_s = 2.0, turn_sigma = 1.1, turn_min_s = 0.3, turn_max_s = 30.0;
  double phrase_median_s = 1.5, phrase_sigma = 0.5;
  double pause_median_s = 0.35, pause_sigma = 0.5, pause_min_s = 0.15, pause_max_s = 1.0;
  double fto_mean_s = 0.2, fto_sd_s = 0.45, fto_min_s = -0.8, fto_max_s = 2.0;
  double p_same_speaker = 0.12, same_speaker_gap_s = 1.4;
  double backchannel_rate_hz = 0.06, backchannel_min_s = 0.25, backchannel_max_s = 0.6;
};

/// Generates `duration_s` seconds of two-party speech activity. Writes sorted,
/// non-overlapping intervals per party into a/b and their counts into na/nb. Returns
/// capacity_exceeded if a buffer filled up (the dialogue is then shorter).
inline status generate_dialogue_timing(double duration_s, std::uint64_t seed, span<speech_interval> a,
                                       std::size_t& na, span<speech_interval> b, std::size_t& nb,
                                       const timing_params& p = {}) noexcept {
  rng r(seed);
  na = nb = 0;
  span<speech_interval> bufs[2] = {a, b};
  std::size_t* counts[2] = {&na, &nb};
  auto push = [&](int who, double s, double e) -> bool {
    std::size_t& n = *counts[who];
    span<speech_interval> buf = bufs[who];
    if (e <= s) return true;
    if (n > 0 && s <= buf[n - 1].end_s + 0.05) {  // merge touching / overlapping
      buf[n - 1].end_s = std::max(buf[n - 1].end_s, e);
      return true;
    }
    if (n >= buf.size()) return false;
    buf[n++] = speech_interval{s, e};
    return true;
  };
  int who = r.bernoulli(0.5) ? 1 : 0;
  double t = 0.5;
  while (t < duration_s) {
    const double len = clamp(r.lognormal(det_log(p.turn_median_s), p.turn_sigma), p.turn_min_s,
                             p.turn_max_s);
    // Phrases and pauses inside the turn.
    double s = t;
    const double end = t + len;
    double last_end = t;
    while (s < end - 0.05) {
      const double ph = clamp(r.lognormal(det_log(p.phrase_median_s), p.phrase_sigma), 0.2, 8.0);
      const double e = std::min(end, s + ph);
      if (!push(who, s, e)) return status::capacity_exceeded;
      // Backchannel from the listener inside a long phrase.
      if (r.bernoulli(1.0 - det_exp(-p.backchannel_rate_hz * (e - s))) && e - s > 1.2) {
        const double bs = r.uniform(s + 0.4, e - 0.4);
        const double bl = r.uniform(p.backchannel_min_s, p.backchannel_max_s);
        if (!push(1 - who, bs, bs + bl)) return status::capacity_exceeded;
      }
      last_end = e;
      s = e + clamp(r.lognormal(det_log(p.pause_median_s), p.pause_sigma), p.pause_min_s, p.pause_max_s);
    }
    if (r.bernoulli(p.p_same_speaker)) {
      t = last_end + p.same_speaker_gap_s + r.uniform(0.0, 1.0);
    } else {
      const double fto = clamp(r.normal(p.fto_mean_s, p.fto_sd_s), p.fto_min_s, p.fto_max_s);
      const double next = std::max(last_end + fto, t + 0.2);
      // The other party must not start inside its own last interval (merge rule handles it).
      who = 1 - who;
      t = next;
    }
  }
  // Trim to the duration.
  for (int w = 0; w < 2; ++w) {
    std::size_t& n = *counts[w];
    while (n > 0 && bufs[w][n - 1].start_s >= duration_s) --n;
    if (n > 0 && bufs[w][n - 1].end_s > duration_s) bufs[w][n - 1].end_s = duration_s;
  }
  return status::ok;
}

// ---------------------------------------------------------------------------------------
// The §1 statistics of a labelled dialogue (for fitting and tests).
// ---------------------------------------------------------------------------------------

/// §1 statistics of a focus/aversion labelling.
struct gaze_stats {
  double focus_share = 0.0;
  double focus_share_speaking = 0.0;   ///< frames inside own turns
  double focus_share_listening = 0.0;  ///< frames inside partner turns and not own turns
  double focus_median_s = 0.0, aversion_median_s = 0.0;
  std::size_t n_focus_bouts = 0, n_aversion_bouts = 0;
  /// P(focus) in 1 s bins around own turns of >= 3 s: onset bins -3..+3, end bins -3..+1.
  double onset[7] = {};
  double end[5] = {};
  std::size_t n_long_turns = 0;
};

/// Computes gaze_stats. `focus[k]` is 1 when frame k looks at the partner. `scratch` must hold
/// at least (number of bouts + 1) floats (frames.size()/2 + 1 always suffices).
inline status compute_gaze_stats(span<const std::uint8_t> focus, span<const teacher_input> in,
                                 span<const speech_interval> own_turns, double fps,
                                 span<float> scratch, gaze_stats& out) noexcept {
  out = gaze_stats{};
  const std::size_t n = focus.size();
  if (n == 0 || in.size() != n || !(fps > 0.0)) return status::invalid_argument;
  double f = 0, fs = 0, ns = 0, fl = 0, nl = 0;
  for (std::size_t k = 0; k < n; ++k) {
    f += focus[k];
    if (in[k].own_turn) {
      fs += focus[k];
      ns += 1;
    } else if (in[k].partner_turn) {
      fl += focus[k];
      nl += 1;
    }
  }
  out.focus_share = f / static_cast<double>(n);
  out.focus_share_speaking = ns > 0 ? fs / ns : 0.0;
  out.focus_share_listening = nl > 0 ? fl / nl : 0.0;
  // Bout medians (complete bouts only: the first and last runs are cut by the recording).
  auto median_of = [&](std::uint8_t value, std::size_t& count) -> double {
    std::size_t m = 0, k = 0;
    while (k < n && focus[k] == focus[0]) ++k;  // skip the first run
    while (k < n) {
      std::size_t j = k;
      while (j < n && focus[j] == focus[k]) ++j;
      if (j < n && focus[k] == value) {
        if (m >= scratch.size()) return -1.0;
        scratch[m++] = static_cast<float>((j - k) / fps);
      }
      k = j;
    }
    count = m;
    if (m == 0) return 0.0;
    std::nth_element(scratch.begin(), scratch.begin() + m / 2, scratch.begin() + m);
    return scratch[m / 2];
  };
  out.focus_median_s = median_of(1, out.n_focus_bouts);
  out.aversion_median_s = median_of(0, out.n_aversion_bouts);
  if (out.focus_median_s < 0 || out.aversion_median_s < 0) return status::capacity_exceeded;
  // Onset / end profiles.
  double on_sum[7] = {}, on_n[7] = {}, end_sum[5] = {}, end_n[5] = {};
  const std::size_t per_s = static_cast<std::size_t>(std::lround(fps));
  for (const speech_interval& tr : own_turns) {
    if (tr.end_s - tr.start_s < 3.0) continue;
    ++out.n_long_turns;
    for (int b = -3; b <= 3; ++b) {
      const double t0 = tr.start_s + b;
      const long k0 = std::lround(t0 * fps);
      for (std::size_t j = 0; j < per_s; ++j) {
        const long k = k0 + static_cast<long>(j);
        if (k < 0 || k >= static_cast<long>(n)) continue;
        on_sum[b + 3] += focus[static_cast<std::size_t>(k)];
        on_n[b + 3] += 1;
      }
    }
    for (int b = -3; b <= 1; ++b) {
      const double t0 = tr.end_s + b;
      const long k0 = std::lround(t0 * fps);
      for (std::size_t j = 0; j < per_s; ++j) {
        const long k = k0 + static_cast<long>(j);
        if (k < 0 || k >= static_cast<long>(n)) continue;
        end_sum[b + 3] += focus[static_cast<std::size_t>(k)];
        end_n[b + 3] += 1;
      }
    }
  }
  for (int i = 0; i < 7; ++i) out.onset[i] = on_n[i] > 0 ? on_sum[i] / on_n[i] : 0.0;
  for (int i = 0; i < 5; ++i) out.end[i] = end_n[i] > 0 ? end_sum[i] / end_n[i] : 0.0;
  return status::ok;
}

// ---------------------------------------------------------------------------------------
// The cue teacher: a deterministic variant for distillation.
// ---------------------------------------------------------------------------------------

/// Parameters of cue_gaze_teacher (fitted by models/recipes/fit_teacher.py --variant cue; the
/// fitted defaults come from models/data/teacher_fit_cue.json through the generated
/// training/cue_teacher_fit.hpp).
struct cue_teacher_params {
  // Cognitive aversion early in own turns: cognitive_offset_s after the onset, if the agent
  // is then speaking with at least cognitive_min_rest_s of its sentence left (the network's
  // input [133]; without it, teacher_input::sentence_remaining_s < 0, the rule falls back to
  // turns of at least cognitive_min_turn_s).
  double cognitive_min_rest_s = training::cue_teacher_fit::k_cognitive_min_rest_s;
  double cognitive_min_turn_s = 2.475;
  double cognitive_offset_s = training::cue_teacher_fit::k_cognitive_offset_s;       ///< start after the onset
  double cognitive_fraction = training::cue_teacher_fit::k_cognitive_fraction;       ///< duration = fraction x (offset + rest), clamped:
  double cognitive_min_s = 0.4, cognitive_max_s = training::cue_teacher_fit::k_cognitive_max_s;
  // Look-back: no aversion in the last lookback_s of own turns of at least
  // lookback_min_turn_s (a running aversion ends there).
  double lookback_s = training::cue_teacher_fit::k_lookback_s;
  double lookback_min_turn_s = training::cue_teacher_fit::k_lookback_min_turn_s;
  // Regulating aversions at pauses: the end of an own speech run inside a sentence (at least
  // boundary_min_rest_s of it left in the network's input [133] on the last speech frame; a
  // run that ends the sentence may end the turn, where the speaker looks at the partner), or
  // of the partner's while the agent is silent; only when the last aversion ended at least
  // gap_*_s ago. The
  // aversion lasts until the watched speech resumes plus hold_*_s, within [regulating_min_s,
  // regulating_max_s]; one begun at an own pause also ends once the partner has spoken for
  // yield_s (the partner took the floor).
  double boundary_min_rest_s = training::cue_teacher_fit::k_boundary_min_rest_s;
  /// A run that ends its sentence (or any run when [133] is unknown) starts the aversion only
  /// after pause_delay_s of silence of both parties (the partner did not take the floor).
  double pause_delay_s = training::cue_teacher_fit::k_pause_delay_s;
  double gap_speaking_s = training::cue_teacher_fit::k_gap_speaking_s, gap_listening_s = training::cue_teacher_fit::k_gap_listening_s;
  double hold_speaking_s = training::cue_teacher_fit::k_hold_speaking_s, hold_listening_s = training::cue_teacher_fit::k_hold_listening_s;
  double yield_s = training::cue_teacher_fit::k_yield_s;
  double regulating_min_s = 0.5, regulating_max_s = 2.0;
  // Shared silence (neither voice active) of at least silence_s: avert until someone
  // speaks + hold_silence_s (within the regulating clamp).
  double silence_s = training::cue_teacher_fit::k_silence_s, hold_silence_s = training::cue_teacher_fit::k_hold_silence_s;
  // Fallback when no cue comes: an aversion of fallback_s after max_focus_*_s of focus.
  // Off by default (a pure timer is the least predictable rule for a network).
  double max_focus_speaking_s = 1e9, max_focus_listening_s = 1e9;
  double fallback_s = 1.0;
};

/// A deterministic gaze teacher whose every decision is keyed to cues a network can see in
/// its inputs at the time (speech activity of both parties, the turn-timing inputs), so that
/// the labels it gives are predictable from speech — unlike statistical_gaze_teacher, whose
/// regulating aversions fall at random times (two seeds of it agree on only ~61% of the
/// frames of a dialogue). It is the label source the default aversion network is distilled
/// from. Rules, per frame (all times from teacher_input, seconds):
///   - cognitive: cognitive_offset_s after the onset of an own turn, if the agent is speaking
///     with at least cognitive_min_rest_s of its sentence left (teacher_input::
///     sentence_remaining_s, the network's input [133]), avert for clamp(cognitive_fraction x
///     (offset + rest), cognitive_min_s, cognitive_max_s); without that input, turns of at
///     least cognitive_min_turn_s (known offline only);
///   - look-back: inside the last lookback_s of an own turn (of at least lookback_min_turn_s)
///     the agent looks at the partner; a running aversion ends there (the one offline rule);
///   - regulating while speaking: at the end of an own speech run with at least
///     boundary_min_rest_s of its sentence left on its last frame (known when it happens: no
///     lookahead decides whether the pause stays inside the turn), if the last aversion
///     ended at least gap_speaking_s ago, avert until the own speech resumes +
///     hold_speaking_s or the partner has spoken for yield_s (duration clamped to
///     [regulating_min_s, regulating_max_s]);
///   - regulating while listening: the same at the end of a speech run of the partner while
///     the agent is silent, with gap_listening_s and hold_listening_s (ends when the agent
///     takes the turn);
///   - shared silence: when neither voice has been active for silence_s, avert until either
///     speaks + hold_silence_s (clamped the same way);
///   - fallback (off by default): after max_focus_*_s of uninterrupted focus, an aversion of
///     fallback_s.
/// noexcept, allocation-free, no randomness: the same inputs give the same labels.
class cue_gaze_teacher {
 public:
  cue_gaze_teacher() = default;
  explicit cue_gaze_teacher(const cue_teacher_params& p) noexcept : m_p(p) {}
  const cue_teacher_params& params() const noexcept { return m_p; }
  void set_params(const cue_teacher_params& p) noexcept { m_p = p; }

  void reset() noexcept { *this = cue_gaze_teacher(m_p); }

  /// One frame of dt_s seconds.
  teacher_output step(const teacher_input& in, double dt_s) noexcept {
    m_t += dt_s;
    const bool turn_start = in.own_turn && !m_prev_turn;
    const speech_ends ends = track_speech(in, dt_s);
    if (turn_start) plan_cognitive(in);
    confirm_cognitive(in);
    const bool lookback = in.own_turn && in.s_until_turn_end >= 0.f && in.s_until_turn_end < m_p.lookback_s &&
                          in.turn_length_s >= m_p.lookback_min_turn_s;
    if (m_averted && aversion_ends(in, lookback)) {
      m_averted = false;
      m_kind = teacher_kind::focus;
      m_last_end = m_t;
    }
    if (!m_averted && !lookback) maybe_begin(in, ends);
    teacher_output o;
    o.averted = m_averted;
    o.p_avert = m_averted ? 1.f : 0.f;
    o.kind = m_kind;
    return o;
  }

 private:
  /// Which speech a regulating aversion waits for (it ends that speech's hold after it resumes).
  enum class watch : std::uint8_t { own, partner, either, timed };
  struct speech_ends {
    bool own_run = false;      ///< an own pause (inside the sentence, or confirmed by shared silence)
    bool partner_run = false;  ///< the partner stopped while the agent is silent
  };

  // The ends of speech runs of this frame, and the running speech state.
  speech_ends track_speech(const teacher_input& in, double dt_s) noexcept {
    speech_ends e;
    if (m_prev_own && !in.own_speaking) {
      if (m_prev_rest >= m_p.boundary_min_rest_s)
        e.own_run = true;                            // a pause inside the sentence
      else
        m_pause_at = m_t + m_p.pause_delay_s;        // the sentence ended (or unknown): wait and see
    }
    if (in.own_speaking || in.partner_speaking) {
      m_pause_at = -1.0;
    } else if (m_pause_at >= 0.0 && m_t >= m_pause_at) {
      m_pause_at = -1.0;
      e.own_run = true;
    }
    m_prev_rest = in.sentence_remaining_s;
    e.partner_run = m_prev_partner_speaking && !in.partner_speaking && !in.own_speaking;
    m_prev_turn = in.own_turn;
    m_prev_own = in.own_speaking;
    m_prev_partner_speaking = in.partner_speaking;
    if (in.own_speaking || in.partner_speaking) m_last_speech_t = m_t;
    m_partner_run_s = in.partner_speaking ? m_partner_run_s + dt_s : 0.0;
    return e;
  }

  // At an own turn onset: the cognitive aversion, decided cognitive_offset_s later from what the
  // network sees ([133]), or now from the turn length when [133] is unknown.
  void plan_cognitive(const teacher_input& in) noexcept {
    m_cog_start = m_cog_end = -1.0;
    m_cog_at = -1.0;
    if (in.sentence_remaining_s >= 0.f) {
      m_cog_at = m_t + m_p.cognitive_offset_s;
    } else if (in.turn_length_s >= 0.f && in.turn_length_s >= m_p.cognitive_min_turn_s) {
      m_cog_start = m_t + m_p.cognitive_offset_s;
      m_cog_end = m_cog_start + clamp(m_p.cognitive_fraction * in.turn_length_s, m_p.cognitive_min_s,
                                      m_p.cognitive_max_s);
    }
  }
  void confirm_cognitive(const teacher_input& in) noexcept {
    if (!(m_cog_at >= 0.0 && m_t >= m_cog_at)) return;
    m_cog_at = -1.0;
    const double rest = in.sentence_remaining_s;
    if (in.own_speaking && rest >= m_p.cognitive_min_rest_s) {
      m_cog_start = m_t;
      m_cog_end = m_t + clamp(m_p.cognitive_fraction * (m_p.cognitive_offset_s + rest), m_p.cognitive_min_s,
                              m_p.cognitive_max_s);
    }
  }

  // Whether the running aversion ends this frame.
  bool aversion_ends(const teacher_input& in, bool lookback) noexcept {
    bool end = lookback;
    if (m_kind == teacher_kind::cognitive) return end || m_t >= m_cog_end;
    if (m_watch == watch::timed) return end || m_t - m_start >= m_p.fallback_s;
    const bool speech = m_watch == watch::own       ? in.own_speaking
                        : m_watch == watch::partner ? in.partner_speaking
                                                    : (in.own_speaking || in.partner_speaking);
    if (speech && m_resume < 0.0) m_resume = m_t;
    const double since = m_t - m_start;
    if (since >= m_p.regulating_max_s) end = true;
    const double hold = m_watch == watch::own       ? m_p.hold_speaking_s
                        : m_watch == watch::partner ? m_p.hold_listening_s
                                                    : m_p.hold_silence_s;
    if (m_resume >= 0.0 && m_t >= m_resume + hold && since >= m_p.regulating_min_s) end = true;
    // The context changed: the partner took the floor under an own-pause aversion, or the agent
    // takes the turn under a listening aversion (unless a cognitive one takes over).
    if (m_watch == watch::own && m_partner_run_s >= m_p.yield_s) end = true;
    if (m_watch == watch::partner && in.own_turn) end = true;
    return end;
  }

  // While focused (and not in the look-back): the first rule whose cue came begins an aversion.
  void maybe_begin(const teacher_input& in, const speech_ends& ends) noexcept {
    const double since_end = m_t - m_last_end;
    if (m_cog_start >= 0.0 && in.own_turn && m_t >= m_cog_start && m_t < m_cog_end) {
      begin(teacher_kind::cognitive, watch::timed);
    } else if (ends.own_run && since_end >= m_p.gap_speaking_s) {
      begin(teacher_kind::regulating, watch::own);
    } else if (ends.partner_run && since_end >= m_p.gap_listening_s) {
      begin(teacher_kind::regulating, watch::partner);
    } else if (!in.own_speaking && !in.partner_speaking && m_t - m_last_speech_t >= m_p.silence_s) {
      begin(teacher_kind::regulating, watch::either);
    } else if (since_end >= (in.own_turn ? m_p.max_focus_speaking_s : m_p.max_focus_listening_s)) {
      begin(teacher_kind::regulating, watch::timed);
    }
  }

  void begin(teacher_kind k, watch w) noexcept {
    m_averted = true;
    m_kind = k;
    m_watch = w;
    m_start = m_t;
    m_resume = -1.0;
  }

  cue_teacher_params m_p{};
  double m_t = 0.0, m_last_end = 0.0, m_start = 0.0, m_resume = -1.0, m_last_speech_t = 0.0;
  double m_cog_start = -1.0, m_cog_end = -1.0, m_cog_at = -1.0, m_partner_run_s = 0.0;
  double m_pause_at = -1.0;
  bool m_averted = false, m_prev_turn = false, m_prev_own = false, m_prev_partner_speaking = false;
  teacher_kind m_kind = teacher_kind::focus;
  float m_prev_rest = -1.f;
  watch m_watch = watch::timed;
};

// ---------------------------------------------------------------------------------------
// The teacher as an aversion policy of the planner (gaze/aversion_policy.hpp interface):
// reads only the turn-timing inputs [130..133] of the 134-value feature vector.
// ---------------------------------------------------------------------------------------

/// statistical_gaze_teacher behind the planner's aversion-policy interface
/// (`reset(seed)`, `float operator()(const float* features)`, one call per 100 Hz frame).
/// Own turns are rebuilt from [130] with the teacher's turn rules (pauses up to
/// turn_rules::max_pause_s keep the turn); [133] (seconds until the own sentence ends) is
/// can optionally be used as the lookahead to the turn end (lookback_from_sentence_end) when it
/// is below the saturation of the VAD-only tracker (`vad_lookahead_s`, 1 s). There is no
/// lookahead to own onsets, so cognitive aversions start at the onset. Output: 1 while
/// averted, 0 otherwise (the planner's |dp| > 0.2 rule then switches on every change).
/// EXPERIMENTAL: the fitted defaults assume the offline lookahead; in this streaming mode the
/// measured statistics are off (tests/models: focus 0.63, speaking 0.61, listening 0.66, no
/// clear onset dip, against 0.72 / 0.69 / 0.76 and a 0.11 dip). Re-fit before relying on it.
class teacher_aversion_policy {
 public:
  teacher_params params{};
  turn_rules rules{};
  double vad_lookahead_s = 1.0;
  /// Treat [133] (own sentence end, or with VAD only the end of the speech run) as the turn
  /// end for the look-back. Off by default: [133] cannot tell a sentence end or a pause from
  /// the end of the turn, and a look-back held from the first pause on suppresses the
  /// speaker's regulating aversions (measured: speaking focus 0.74 > listening 0.73).
  bool lookback_from_sentence_end = false;

  void reset(std::uint64_t seed) noexcept {
    m_teacher.set_params(params);
    m_teacher.reset(seed);
    m_in_turn = false;
    m_silence_s = 0.0;
    m_partner_in_pause_s = 0.0;
    m_turn_s = 0.0;
    m_partner_turn = false;
    m_partner_silence_s = 0.0;
  }

  float operator()(const float* f) noexcept {
    constexpr double dt = 1.0 / k_feature_rate_hz;
    const bool own = f[aversion_feature::k_own_speaking] > 0.5f;
    const bool partner = f[aversion_feature::k_partner_speaking] > 0.5f;
    if (own) {
      if (!m_in_turn) m_turn_s = 0.0;
      m_in_turn = true;
      m_silence_s = 0.0;
      m_partner_in_pause_s = 0.0;
    } else if (m_in_turn) {
      m_silence_s += dt;
      if (partner) m_partner_in_pause_s += dt;
      if (m_silence_s > rules.max_pause_s || m_partner_in_pause_s > rules.max_partner_s) m_in_turn = false;
    }
    if (partner) {
      m_partner_turn = true;
      m_partner_silence_s = 0.0;
    } else if (m_partner_turn) {
      m_partner_silence_s += dt;
      if (m_partner_silence_s > rules.max_pause_s) m_partner_turn = false;
    }
    teacher_input in;
    in.own_speaking = own;
    in.partner_speaking = partner;
    in.own_turn = m_in_turn;
    in.partner_turn = m_partner_turn && !m_in_turn;
    in.boundary = m_in_turn && m_prev_own && !own;
    in.s_since_turn_start = static_cast<float>(m_turn_s);
    const float rem = f[aversion_feature::k_sentence_remaining];
    if (lookback_from_sentence_end && own && rem > 0.f && rem < static_cast<float>(vad_lookahead_s) - 0.015f)
      in.s_until_turn_end = rem;
    m_prev_own = own;
    if (m_in_turn) m_turn_s += dt;
    return m_teacher.step(in, dt).p_avert;
  }

 private:
  statistical_gaze_teacher m_teacher{};
  bool m_in_turn = false, m_partner_turn = false, m_prev_own = false;
  double m_silence_s = 0.0, m_partner_in_pause_s = 0.0, m_turn_s = 0.0, m_partner_silence_s = 0.0;
};

}  // namespace s3gaze::gaze

