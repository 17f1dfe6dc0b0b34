// SPDX-License-Identifier: MIT
// pipeline/rhythm_slot.hpp: the trained rhythmic-head network as the pipeline's rhythm slot.
//
// net_rhythm<Weights> = motion::rhythmic_head over the network of a generated weight header
// (default models::rhythm_v1) + two seeded layers for what the network cannot predict:
//   * the network maps the agent's own audio features (motion/rhythm_features.hpp; no
//     transcript cues: the default model is trained audio-only) to the speech-locked head
//     movements it was distilled from (the training kit's head teacher: the nods at energy peaks, the
//     phrase-final movements, and the visual-prosody layer's accent steps, poses set by each
//     pitch accent's intonation and loudness). Its output is scaled per axis by k_rhythm_slot_gain
//     (head().params.output_scale): variance matching on the training corpus, sd(teacher) /
//     sd(network) per axis, times a fitted factor (the fit keeps part of the network and lets
//     the two layers below add the rest);
//   * speech events (rhythm_events): the teacher's cue law (motion/speech_cues.hpp) for nods and phrase-final
//     movements (prominent energy peaks of own speech, f0 accents, ends of speech runs) run
//     causally on the same audio features, adding what the network cannot learn: the yaw and
//     roll components the teacher gives them with random signs, and in pitch the residual of the teacher's down nods
//     around their expectation (zero mean; the network predicts the expectation). The layer
//     runs with the slot's whole lookahead (k_lookahead_frames: its output for frame t sees
//     the audio up to t + k_lookahead_frames), so each movement starts where the teacher's law
//     puts it, or as soon as its cue is seen if that is later: a phrase-final movement
//     k_phrase_final_lead_s before its speech run ends, as in the teacher; a peak's nod, which
//     is seen motion::k_peak_window_s after the peak, 0.26 s before it (the teacher: lead_s +
//     nod_down_s / 2 = 0.29 s), its fastest point 0.15 s before the peak (the teacher 0.18 s);
//   * the slow drift (the teacher's layer 1, motion::drift_process: critically damped
//     filtered noise, sd per axis larger while speaking), from the slot's seed (s3gaze::rng),
//     causally, one step per frame.
// drift_enabled = false leaves the network alone, at the slot's gain (both seeded layers off).
// The defaults (k_rhythm_slot_gain, rhythm_slot_drift(), rhythm_slot_events()) are fitted by
// models/recipes/calibrate_rhythm_slot.py on the training corpus (never on held-out speech) to
// docs/calibration.md §5, measured as §5 was on the agents' own turns of at least 5 s, into
// models/data/rhythm_slot_fit.json; models/tools/export_fits.py generates
// s3gaze/models/rhythm_slot_fit.hpp from it, which this header reads (the fit's figures are in
// the JSON and docs/models.md, not here).
// The head leads the voice: step() for frame t adds the network's output for frame
// t + k_lead_frames (k_rhythm_head_lead_s = 0.25 s), and the event layer, run with the
// lookahead this needs, starts its movements where the teacher's law puts them (above); the
// drift, which follows no cue, is at frame t. People's head movements precede the speech
// energy they go with (docs/calibration.md §5: the head's speed correlates best with the energy
// about 0.18 s later); with the network at frame t and the events at their cue, the slot's
// speed followed the energy (best lag about -0.07 s on own turns: the nods started at their
// peak, the network's phrase-end movements follow the energy's drop). The value is chosen, not
// fitted (docs/models.md, "Rhythm", has the measured lead).
// The speed gain: with the lead alone the pipeline's head speed correlated with the energy at
// r 0.22-0.23 on the unseen dialogue's own turns, short of §5's 0.27: the drift follows no
// cue, and the network's phrase-end movements come after the energy drops. With the seeded
// layers on, the sum of the three layers is therefore played at a speed that follows the own
// speech energy k_rhythm_energy_lead_s (§5's 0.18 s) ahead: each frame the output moves by
// g(t) times the sum's own step, g = 1 + k_rhythm_speed_gain_per_db * (energy above the running
// speech level - k_rhythm_energy_reference_db, dB), so faster before loud speech and slower
// before pauses, and is pulled back to the sum with the time constant k_rhythm_speed_return_s
// so that the pose does not wander from it. The energy is read from the audio the slot already
// looks ahead into (no added latency). Chosen, not fitted (docs/models.md, "Rhythm").
// Feeding: the pipeline pushes every feature frame as it arrives (push_ahead, stage 1, which
// runs k_turn_lookahead_ticks ahead of the decisions) and calls step() when it decides that
// frame; the slot's lookahead (k_lookahead_frames = the network's 16 frames + k_lead_frames)
// is hidden inside the turn tracker's 1 s lookahead (a static_assert of the pipeline), so the
// output for frame t + k_lead_frames is ready when frame t is decided and the head is not
// delayed. The output of frame t uses audio up to frame t + k_lookahead_frames only (the
// events are computed with the network's output, at push time), so it does not depend on how
// far ahead the caller pushes. At the end of the stream the pipeline pads silence through
// stage 1, which drains the network. noexcept, allocation-free, deterministic for a seed.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "../core/math.hpp"
#include "../core/ring_buffer.hpp"
#include "../core/rng.hpp"
#include "../motion/rhythm_features.hpp"
#include "../motion/rhythmic_head.hpp"
#include "../motion/speech_cues.hpp"
#include <s3gaze/models/rhythm_slot_fit.hpp>

namespace s3gaze::pipeline {

/// The slot's speech-event layer: the cue law of motion/speech_cues.hpp (energy-peak nods,
/// phrase-final movements; the head teacher's layer 2), causal, with per-axis component sizes
/// of its own.
struct rhythm_event_params : motion::speech_cue_params {
  /// Per-axis size of a peak's movement relative to its amplitude A (pitch, yaw, roll).
  /// Yaw, roll: sd of a random-sign component (the teacher: nod_yaw_roll_fraction), made only when the movement
  /// happens (probability q = p_nod * strength). Pitch: the teacher's nod is always down (1 A);
  /// the network already predicts its expectation, so the slot adds only the part it cannot
  /// predict, the residual (B A - q E[A]) with B the Bernoulli(q) draw (zero mean), times this
  /// share (1 = the teacher's law; 0 = none).
  double nod_axis_sd[3] = {1.0, nod_yaw_roll_fraction, nod_yaw_roll_fraction};
  /// As nod_axis_sd for the phrase-final movement (the teacher: pitch k_phrase_final_pitch_share
  /// a down, yaw and roll random k_phrase_final_yaw_roll_sd a); pitch is again the residual
  /// share (B - p_phrase_final) k_phrase_final_pitch_share a.
  double phrase_final_axis_sd[3] = {1.0, motion::k_phrase_final_yaw_roll_sd, motion::k_phrase_final_yaw_roll_sd};
};

/// Streaming speech-event layer (see rhythm_event_params). push() takes frame j's prosody and
/// returns the offset of frame j - delay (`delay` frames of lookahead, >= 16 at 100 fps so that
/// a peak's +-motion::k_peak_window_s window is complete when its movement starts). noexcept, no
/// allocation.
class rhythm_events {
 public:
  static constexpr std::size_t k_max_pulses = 12;
  static constexpr long k_max_half = 31;

  void reset(const rhythm_event_params& p, double fps, long delay, std::uint64_t seed) noexcept {
    m_p = p;
    m_fps = fps;
    m_delay = delay;
    m_rng.reseed(seed);
    m_half = motion::peak_window_frames(fps);
    if (m_half > k_max_half) m_half = k_max_half;
    m_sep = static_cast<long>(std::lround(p.peak_min_separation_s * fps));
    m_ring.clear();
    m_j = -1;
    m_f0_ref.reset(fps);
    m_last_peak = -1000000;
    m_run_start = -1;
    m_prev_speaking = false;
    m_n_pulses = 0;
  }

  /// Frame j (= number of earlier pushes); returns true with `out` = the offset of frame
  /// j - delay once j >= delay.
  bool push(const motion::prosody_frame& f, ik::head_anglesf& out) noexcept {
    ++m_j;
    m_ring.push_overwrite(f);
    const long now = m_j - m_delay;  // the output frame
    // Ends of own speech runs (the teacher's phrase-final movements).
    if (f.speaking && !m_prev_speaking) m_run_start = m_j;
    if (!f.speaking && m_prev_speaking && m_run_start >= 0) {
      const double len = static_cast<double>(m_j - m_run_start) / m_fps;
      const double u = m_rng.uniform();
      const double a = deg2rad(m_p.phrase_final_amp_deg);
      const double c[3] = {m_rng.normal(), m_rng.normal(), m_rng.normal()};
      (void)c[0];
      if (len >= m_p.min_phrase_s) {
        const bool on = u < m_p.p_phrase_final;
        const double dp = motion::k_phrase_final_pitch_share * a * ((on ? 1.0 : 0.0) - m_p.p_phrase_final) *
                          m_p.phrase_final_axis_sd[0];
        const double t0 = start_time(static_cast<double>(m_j) / m_fps - motion::k_phrase_final_lead_s, now);
        add(t0, m_p.phrase_final_s * 0.5, motion::k_phrase_final_hold_s, m_p.phrase_final_s, dp,
            on ? a * c[1] * m_p.phrase_final_axis_sd[1] : 0.0, on ? a * c[2] * m_p.phrase_final_axis_sd[2] : 0.0);
      }
      m_run_start = -1;
    }
    m_prev_speaking = f.speaking;
    // Energy-peak candidate k = j - half: its +-half window ends at j.
    const long k = m_j - m_half;
    if (k >= 0) candidate(k, now);
    if (now < 0) return false;
    out = value(now);
    return true;
  }

 private:
  struct pulse {
    double t0, rise, hold, fall, d[3];
  };
  // Frame i's prosody (j - 2 half <= i <= j) from the ring (0 = oldest).
  const motion::prosody_frame& at(long i) const noexcept {
    return m_ring[static_cast<std::size_t>(static_cast<long>(m_ring.size()) - 1 - (m_j - i))];
  }
  double start_time(double wanted_s, long now) const noexcept {
    const double earliest = static_cast<double>(now) / m_fps;
    return wanted_s > earliest ? wanted_s : earliest;
  }
  void add(double t0, double rise, double hold, double fall, double dp, double dy, double dr) noexcept {
    if (dp == 0.0 && dy == 0.0 && dr == 0.0) return;
    if (m_n_pulses >= k_max_pulses) return;  // not reached at 100 fps: <= 3 peaks + 2 phrase ends overlap
    m_pulses[m_n_pulses++] = pulse{t0, rise, hold, fall, {dp, dy, dr}};
  }
  void candidate(long k, long now) noexcept {
    const motion::prosody_frame& f = at(k);
    m_f0_ref.update(f.voiced, f.f0_hz);
    if (!f.speaking || k - m_last_peak < m_sep) return;
    const auto energy = [this](long i) { return at(i).energy_db; };
    const motion::energy_peak pk =
        motion::test_energy_peak(energy, k, k - m_half < 0 ? 0 : k - m_half, k + m_half);
    if (!pk.is_peak) return;
    const double prom = static_cast<double>(f.energy_db - pk.lo);
    if (prom < m_p.peak_min_prominence_db) return;
    m_last_peak = k;
    const double strength = motion::cue_strength(prom, f, m_f0_ref, m_p);
    const double u = m_rng.uniform();
    const double base = deg2rad(m_p.nod_amp_deg) * std::sqrt(strength);
    const double amp = base * m_rng.lognormal(0.0, m_p.nod_amp_sigma);
    const double c[3] = {m_rng.normal(), m_rng.normal(), m_rng.normal()};
    (void)c[0];
    const double q = clamp(m_p.p_nod * strength, 0.0, motion::k_max_nod_probability);
    const bool on = u < q;
    // Pitch: the residual of the teacher's down nod around its expectation q E[A]
    // (E[lognormal(0, s)] = exp(s^2 / 2)).
    const double mean_amp = base * det_exp(0.5 * m_p.nod_amp_sigma * m_p.nod_amp_sigma);
    const double dp = ((on ? amp : 0.0) - q * mean_amp) * m_p.nod_axis_sd[0];
    // The teacher's down stroke peaks lead_s before the energy peak; here the movement starts
    // when the peak is known.
    const double t0 = start_time(static_cast<double>(k) / m_fps - m_p.lead_s - 0.5 * m_p.nod_down_s, now);
    add(t0, m_p.nod_down_s, m_p.nod_hold_s, m_p.nod_up_s, dp, on ? amp * c[1] * m_p.nod_axis_sd[1] : 0.0,
        on ? amp * c[2] * m_p.nod_axis_sd[2] : 0.0);
  }
  ik::head_anglesf value(long frame) noexcept {
    const double t = static_cast<double>(frame) / m_fps;
    double v[3] = {0.0, 0.0, 0.0};
    std::size_t keep = 0;
    for (std::size_t i = 0; i < m_n_pulses; ++i) {
      const pulse& q = m_pulses[i];
      if (t >= q.t0 + q.rise + q.hold + q.fall) continue;  // over: dropped
      m_pulses[keep++] = q;
      if (t < q.t0) continue;
      const double s = motion::pulse_shape(t, q.t0, q.rise, q.hold, q.fall);
      for (int a = 0; a < 3; ++a) v[a] += q.d[a] * s;
    }
    m_n_pulses = keep;
    ik::head_anglesf o;
    o.pitch = static_cast<float>(v[0]);
    o.yaw = static_cast<float>(v[1]);
    o.roll = static_cast<float>(v[2]);
    return o;
  }

  rhythm_event_params m_p{};
  double m_fps = 100.0;
  long m_delay = 16, m_half = 15, m_sep = 22, m_j = -1;
  rng m_rng{};
  ring_buffer<motion::prosody_frame, 2 * k_max_half + 2> m_ring;
  motion::f0_reference m_f0_ref;
  long m_last_peak = -1000000, m_run_start = -1;
  bool m_prev_speaking = false;
  pulse m_pulses[k_max_pulses] = {};
  std::size_t m_n_pulses = 0;
};

// ---- fitted defaults: generated s3gaze/models/rhythm_slot_fit.hpp (see the top of this file).
/// Per-axis output gain on the network (pitch, yaw, roll): variance matching times a fitted
/// factor. Change head().params.output_scale for more or less of the network's audio-driven
/// motion.
inline constexpr double k_rhythm_slot_gain[3] = {models::rhythm_slot_fit::k_gain[0], models::rhythm_slot_fit::k_gain[1],
                                                 models::rhythm_slot_fit::k_gain[2]};

/// The slot's drift layer (the teacher's law; time constant and sds fitted, the gain smoothing
/// of motion::drift_params kept).
inline motion::drift_params rhythm_slot_drift() noexcept {
  motion::drift_params p;
  p.drift_tau_s = models::rhythm_slot_fit::k_drift_tau_s;
  for (int a = 0; a < 3; ++a) {
    p.drift_sd_speaking_deg[a] = models::rhythm_slot_fit::k_drift_sd_speaking_deg[a];
    p.drift_sd_listening_deg[a] = models::rhythm_slot_fit::k_drift_sd_listening_deg[a];
  }
  return p;
}

/// The slot's speech-event layer (the teacher's cue law; the peak movements' size and the
/// per-axis shares fitted).
inline rhythm_event_params rhythm_slot_events() noexcept {
  rhythm_event_params p;
  p.nod_amp_deg = models::rhythm_slot_fit::k_nod_amp_deg;
  for (int a = 0; a < 3; ++a) {
    p.nod_axis_sd[a] = models::rhythm_slot_fit::k_nod_axis_sd[a];
    p.phrase_final_axis_sd[a] = models::rhythm_slot_fit::k_phrase_final_axis_sd[a];
  }
  return p;
}

/// How far the network's output leads the frame the slot adds it to, and how much more
/// lookahead the event layer gets (see the top of this file): chosen, not fitted.
inline constexpr double k_rhythm_head_lead_s = 0.25;
inline constexpr std::size_t k_rhythm_head_lead_frames =
    static_cast<std::size_t>(k_rhythm_head_lead_s * motion::k_rhythm_frame_rate + 0.5);
static_assert(k_rhythm_head_lead_frames == 25, "the head lead is documented as 25 frames (0.25 s)");

/// The speed gain (see the top of this file): with the seeded layers on, the slot's summed
/// output moves at g(t) times its own speed,
/// g(t) = 1 + k_rhythm_speed_gain_per_db * (e(t) - k_rhythm_energy_reference_db), e(t) the own
/// speech energy k_rhythm_energy_lead_s ahead, in dB above the running speech level (clipped
/// to +-motion::rhythm_feature_state::k_db_clip: g in [0.5, 1.3]), smoothed with
/// k_rhythm_energy_smoothing_s; the result is pulled back to the unscaled sum with
/// k_rhythm_speed_return_s. Chosen, not fitted (docs/models.md, "Rhythm").
inline constexpr double k_rhythm_speed_gain_per_db = 0.2 / 12.0;
inline constexpr double k_rhythm_energy_reference_db = 6.0;  ///< g = 1 there
inline constexpr double k_rhythm_energy_lead_s = 0.18;       ///< docs/calibration.md §5's lead
inline constexpr double k_rhythm_energy_smoothing_s = 0.05;
inline constexpr double k_rhythm_speed_return_s = 0.5;
inline constexpr std::size_t k_rhythm_energy_lead_frames =
    static_cast<std::size_t>(k_rhythm_energy_lead_s * motion::k_rhythm_frame_rate + 0.5);

/// LeadFrames: the head lead in frames (default k_rhythm_head_lead_frames, 0.25 s; the
/// low-latency configuration, pipeline/low_latency_config.hpp, runs the slot with 0).
template <class Weights, std::size_t LeadFrames = k_rhythm_head_lead_frames>
class net_rhythm {
 public:
  using model_type = typename Weights::model;
  using head_type = motion::rhythmic_head<model_type>;
  /// Frames by which the network's output leads the frame step() adds it to.
  static constexpr std::size_t k_lead_frames = LeadFrames;
  /// Frames the slot must be pushed ahead of step() (the network's latency + the lead).
  static constexpr std::size_t k_lookahead_frames = head_type::k_latency_frames + k_lead_frames;
  /// Outputs held between push_ahead() and step(): the pipeline's lead may be up to this.
  static constexpr std::size_t k_queue_frames = 128;
  /// Random stream id of the speech-event layer, forked from reset()'s seed (the drift draws
  /// from the seed itself). Fixed: changing it changes every output.
  static constexpr std::uint64_t k_events_stream = 2;
  /// The speed gain's energy lead: k_rhythm_energy_lead_frames, or the whole lookahead when
  /// that is shorter (LeadFrames 0, the low-latency configuration: the energy of the newest
  /// frame pushed, i.e. no added lookahead).
  static constexpr std::size_t k_energy_lead_frames =
      k_rhythm_energy_lead_frames < k_lookahead_frames ? k_rhythm_energy_lead_frames : k_lookahead_frames;

  motion::drift_params drift = rhythm_slot_drift();         ///< the drift layer's law; read by reset()
  rhythm_event_params events = rhythm_slot_events();        ///< the event layer's law; read by reset()
  /// The seeded layers (drift and speech events) on; false = the network alone.
  bool drift_enabled = true;
  bool events_enabled = true;  ///< the speech-event layer (with drift_enabled)

  net_rhythm() noexcept {
    m_head.net().template bind<Weights>();
    for (int a = 0; a < 3; ++a) m_head.params.output_scale[a] = k_rhythm_slot_gain[a];
  }

  /// The network's controller (its params.output_scale holds the per-axis gain).
  head_type& head() noexcept { return m_head; }

  void reset(std::uint64_t seed) noexcept {
    m_head.reset();
    m_out.clear();
    m_skip = k_lead_frames;  // frames 0 .. k_lead_frames - 1 lead no frame
    m_rng.reseed(seed);
    m_drift.reset(drift, motion::k_rhythm_frame_rate);  // set `drift` before reset()
    m_events.reset(events, motion::k_rhythm_frame_rate, static_cast<long>(k_lookahead_frames),
                   rng(seed).fork(k_events_stream).next_u64());
    m_energy.clear();
    m_level = 0.0;
    m_have_level = false;
    m_envelope = -motion::rhythm_feature_state::k_db_clip;
    m_envelope_rate = 1.0 - det_exp(-1.0 / (motion::k_rhythm_frame_rate * k_rhythm_energy_smoothing_s));
    m_return_rate = 1.0 / (motion::k_rhythm_frame_rate * k_rhythm_speed_return_s);
    for (int a = 0; a < 3; ++a) m_sum[a] = m_out_pose[a] = 0.0;
    m_started = false;
  }

  /// Stage 1: the agent's feature frame as soon as it exists.
  template <class Frame>
  void push_ahead(const Frame& f) noexcept {
    queued q;
    const bool have_net = m_head.push_frame(f, motion::transcript_cues{}, q.net);
    motion::prosody_frame pf;
    pf.energy_db = static_cast<float>(f.energy_db);
    pf.f0_hz = static_cast<float>(f.f0_hz);
    pf.voiced = static_cast<bool>(f.voiced);
    pf.speaking = static_cast<bool>(f.speech);
    const bool have_ev = m_events.push(pf, q.ev);  // same frame as the network's output
    // The speed gain's energy (dB above the running speech level, as rhythm feature 72 but
    // defined between speech runs too) of frame j; q, added at frame j - k_lookahead_frames,
    // takes that of frame j - k_lookahead_frames + k_energy_lead_frames.
    constexpr double clip = motion::rhythm_feature_state::k_db_clip;
    double e = -clip;
    const double edb = static_cast<double>(f.energy_db);
    if (edb == edb && edb < 1e30 && edb > -1e30) {
      if (f.speech) {
        m_level = m_have_level ? m_level + k_level_rate * (edb - m_level) : edb;
        m_have_level = true;
      }
      if (m_have_level) e = clamp(edb - m_level, -clip, clip);
    }
    m_energy.push_overwrite(static_cast<float>(e));
    constexpr std::size_t back = k_lookahead_frames - k_energy_lead_frames;
    q.energy = m_energy.size() > back ? m_energy[m_energy.size() - 1 - back] : static_cast<float>(-clip);
    if (have_net) {
      if (!have_ev) q.ev = ik::head_anglesf{};
      if (m_skip > 0)
        --m_skip;  // the network's output of frame j is added at frame j - k_lead_frames (with
                   // the events of that frame: their delay is k_lookahead_frames)
      else
        (void)m_out.push(q);
    }
  }

  /// Stage 2: the frame t being decided; adds the network's output for frame t + k_lead_frames,
  /// the speech events and the drift for t, their sum at the speed gain of the energy
  /// k_rhythm_energy_lead_s ahead (the seeded layers on).
  template <class Frame>
  void step(const Frame& f, ik::head_anglesf& head_offset) noexcept {
    if (!drift_enabled) {
      if (!m_out.empty()) head_offset += ik::head_angles_cast<float>(m_out.pop().net);
      return;
    }
    double x[3] = {0.0, 0.0, 0.0};
    double energy = -motion::rhythm_feature_state::k_db_clip;
    if (!m_out.empty()) {
      const queued q = m_out.pop();
      const ik::head_anglesf net = ik::head_angles_cast<float>(q.net);
      x[0] = static_cast<double>(net.pitch);
      x[1] = static_cast<double>(net.yaw);
      x[2] = static_cast<double>(net.roll);
      if (events_enabled) {
        x[0] += static_cast<double>(q.ev.pitch);
        x[1] += static_cast<double>(q.ev.yaw);
        x[2] += static_cast<double>(q.ev.roll);
      }
      energy = static_cast<double>(q.energy);
    }
    const ik::head_anglesf d = m_drift.step(f.speech, m_rng);  // the teacher's layer 1
    x[0] += static_cast<double>(d.pitch);
    x[1] += static_cast<double>(d.yaw);
    x[2] += static_cast<double>(d.roll);
    m_envelope += m_envelope_rate * (energy - m_envelope);
    const double g = 1.0 + k_rhythm_speed_gain_per_db * (m_envelope - k_rhythm_energy_reference_db);
    for (int a = 0; a < 3; ++a) {
      if (m_started)
        m_out_pose[a] += g * (x[a] - m_sum[a]) + m_return_rate * (x[a] - m_out_pose[a]);
      else
        m_out_pose[a] = x[a];
      m_sum[a] = x[a];
    }
    m_started = true;
    head_offset.pitch += static_cast<float>(m_out_pose[0]);
    head_offset.yaw += static_cast<float>(m_out_pose[1]);
    head_offset.roll += static_cast<float>(m_out_pose[2]);
  }

 private:
  struct queued {
    ik::head_angles net;
    ik::head_anglesf ev;
    float energy = 0.0f;  ///< the speed gain's energy (dB re. the speech level) of its frame
  };
  static constexpr double k_level_rate =
      1.0 / (motion::rhythm_feature_state::k_level_time_constant_s * motion::k_rhythm_frame_rate);
  ring_buffer<float, 64> m_energy;  // >= k_lookahead_frames - k_energy_lead_frames + 1
  double m_level = 0.0, m_envelope = 0.0, m_envelope_rate = 0.0, m_return_rate = 0.0;
  double m_sum[3] = {0.0, 0.0, 0.0}, m_out_pose[3] = {0.0, 0.0, 0.0};
  bool m_have_level = false, m_started = false;
  head_type m_head;
  ring_buffer<queued, k_queue_frames> m_out;
  std::size_t m_skip = k_lead_frames;
  rng m_rng{};
  motion::drift_process m_drift;
  rhythm_events m_events;
};

}  // namespace s3gaze::pipeline
