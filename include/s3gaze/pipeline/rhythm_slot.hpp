// pipeline/rhythm_slot.hpp: the trained rhythmic-head network as the pipeline's rhythm slot.
//
// net_rhythm<Weights> = motion::rhythmic_head over the network of a generated weight header
// (default models::rhythm_v1) + two seeded layers for what the network cannot predict:
//   * the network maps the agent's own audio features (motion/rhythm_features.hpp; no
//     transcript cues: the default model is trained audio-only) to the speech-locked head
//     movements it was distilled from (motion/head_teacher.hpp: the nods at energy peaks, the
//     phrase-final movements, and the visual-prosody layer's accent steps, poses set by each
//     pitch accent's intonation and loudness). Its output is scaled per axis by k_rhythm_slot_gain
//     (head().params.output_scale): variance matching on the training corpus, sd(teacher) /
//     sd(network) where the network predicts the axis (r >= 0.5; pitch r 0.69, yaw 0.62, roll
//     0.68), times a fitted factor (0.50 / 0.95 / 0.91: the fit keeps most of the network and
//     lets the two layers below add the rest);
//   * speech events (rhythm_events): the teacher's cue law for nods and phrase-final
//     movements (prominent energy peaks of own speech, f0 accents, ends of speech runs) run
//     causally on the same audio features, adding what the network cannot learn: the yaw and
//     roll components the teacher gives them with random signs, and in pitch the residual of the teacher's down nods
//     around their expectation (zero mean; the network predicts the expectation). Each
//     movement starts as soon as the slot's lookahead lets it see its cue (a peak needs 0.15 s
//     of audio after it), i.e. at the peak rather than 0.29 s before it as in the teacher: the
//     network's pitch leads the energy (by about 0.2 s), these movements follow it (their
//     fastest point about 0.1 s after the peak);
//   * the slow drift (the teacher's layer 1, motion::drift_process: critically damped
//     filtered noise, sd per axis larger while speaking), from the slot's seed (s3gaze::rng),
//     causally, one step per frame.
// drift_enabled = false leaves the network alone, at the slot's gain (both seeded layers off).
// The defaults (k_rhythm_slot_gain, rhythm_slot_drift(), rhythm_slot_events()) are fitted by
// models/recipes/calibrate_rhythm_slot.py on the training corpus (never on held-out speech) to
// CALIBRATION.md §5, measured as §5 was on the agents' own turns of at least 5 s; the result is
// models/data/rhythm_slot_fit.json (tests/models/test_rhythm_slot.cpp checks that the two agree).
// Feeding: the pipeline pushes every feature frame as it arrives (push_ahead, stage 1, which
// runs k_turn_lookahead_ticks ahead of the decisions) and calls step() when it decides that
// frame; the network's latency (k_lookahead_frames = 16 frames) is hidden inside the turn
// tracker's 1 s lookahead, so the output of frame t is ready when frame t is decided and the
// head is not delayed. The output of frame t uses audio up to frame t + k_lookahead_frames
// only (the events are computed with the network's output, at push time), so it does not
// depend on how far ahead the caller pushes. At the end of the stream the pipeline pads
// silence through stage 1, which drains the network. noexcept, allocation-free, deterministic
// for a seed.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "../core/math.hpp"
#include "../core/ring_buffer.hpp"
#include "../core/rng.hpp"
#include "../motion/head_teacher.hpp"
#include "../motion/rhythmic_head.hpp"

namespace s3gaze::pipeline {

namespace detail {
/// The head teacher's defaults, whose cue law the event layer runs.
inline constexpr motion::head_teacher_params k_teacher_cues{};
}  // namespace detail

/// The slot's speech-event layer: the cue law of motion::run_head_teacher's layer 2 (energy-
/// peak nods, phrase-final movements), causal, with per-axis component sizes of its own.
struct rhythm_event_params {
  // Cues: the teacher's (motion::head_teacher_params, layer 2).
  double peak_min_prominence_db = detail::k_teacher_cues.peak_min_prominence_db;  ///< above the lowest within +-0.15 s
  double peak_min_separation_s = detail::k_teacher_cues.peak_min_separation_s;
  double p_nod = detail::k_teacher_cues.p_nod;                      ///< per prominent peak, scaled by its strength
  double accent_semitones = detail::k_teacher_cues.accent_semitones;  ///< f0 this far above the reference doubles p
  double nod_amp_deg = detail::k_teacher_cues.nod_amp_deg;          ///< median amplitude (log-normal) of a peak movement
  double nod_amp_sigma = detail::k_teacher_cues.nod_amp_sigma;
  double nod_down_s = detail::k_teacher_cues.nod_down_s, nod_hold_s = detail::k_teacher_cues.nod_hold_s,
         nod_up_s = detail::k_teacher_cues.nod_up_s;
  /// Per-axis size of a peak's movement relative to its amplitude A (pitch, yaw, roll).
  /// Yaw, roll: sd of a random-sign component (the teacher: 0.35), made only when the movement
  /// happens (probability q = p_nod * strength). Pitch: the teacher's nod is always down (1 A);
  /// the network already predicts its expectation, so the slot adds only the part it cannot
  /// predict, the residual (B A - q E[A]) with B the Bernoulli(q) draw (zero mean), times this
  /// share (1 = the teacher's law; 0 = none).
  double nod_axis_sd[3] = {1.0, 0.35, 0.35};
  double p_phrase_final = detail::k_teacher_cues.p_phrase_final, min_phrase_s = detail::k_teacher_cues.min_phrase_s;
  double phrase_final_amp_deg = detail::k_teacher_cues.phrase_final_amp_deg,
         phrase_final_s = detail::k_teacher_cues.phrase_final_s;
  /// As nod_axis_sd for the phrase-final movement (the teacher: pitch 0.4 a down, yaw and roll
  /// random 0.8 a); pitch is again the residual share (B - p_phrase_final) 0.4 a.
  double phrase_final_axis_sd[3] = {1.0, 0.8, 0.8};
};

/// Streaming speech-event layer (see rhythm_event_params). push() takes frame j's prosody and
/// returns the offset of frame j - delay (`delay` frames of lookahead, >= 16 at 100 fps so that
/// a peak's +-0.15 s window is complete when its movement starts). noexcept, no allocation.
class rhythm_events {
 public:
  static constexpr std::size_t k_max_pulses = 12;
  static constexpr long k_max_half = 31;

  void reset(const rhythm_event_params& p, double fps, long delay, std::uint64_t seed) noexcept {
    m_p = p;
    m_fps = fps;
    m_delay = delay;
    m_rng.reseed(seed);
    m_half = static_cast<long>(std::lround(0.15 * fps));
    if (m_half < 1) m_half = 1;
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
  bool push(const motion::prosody_frame& f, motion::head_offset& out) noexcept {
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
        const double dp = 0.4 * a * ((on ? 1.0 : 0.0) - m_p.p_phrase_final) * m_p.phrase_final_axis_sd[0];
        const double t0 = start_time(static_cast<double>(m_j) / m_fps - 0.25, now);
        add(t0, m_p.phrase_final_s * 0.5, 0.1, m_p.phrase_final_s, dp,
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
    const motion::detail::energy_peak pk =
        motion::detail::test_energy_peak(energy, k, k - m_half < 0 ? 0 : k - m_half, k + m_half);
    if (!pk.is_peak) return;
    const double prom = static_cast<double>(f.energy_db - pk.lo);
    if (prom < m_p.peak_min_prominence_db) return;
    m_last_peak = k;
    double strength = prom / (2.0 * m_p.peak_min_prominence_db);
    if (strength > 2.0) strength = 2.0;
    if (f.voiced && f.f0_hz > 40.f && m_f0_ref.ready()) {
      const double st = m_f0_ref.semitones(f.f0_hz);
      strength *= 1.0 + clamp(st / m_p.accent_semitones, 0.0, 1.5);
    }
    const double u = m_rng.uniform();
    const double base = deg2rad(m_p.nod_amp_deg) * std::sqrt(strength);
    const double amp = base * m_rng.lognormal(0.0, m_p.nod_amp_sigma);
    const double c[3] = {m_rng.normal(), m_rng.normal(), m_rng.normal()};
    (void)c[0];
    const double q = clamp(m_p.p_nod * strength, 0.0, 0.95);
    const bool on = u < q;
    // Pitch: the residual of the teacher's down nod around its expectation q E[A]
    // (E[lognormal(0, s)] = exp(s^2 / 2)).
    const double mean_amp = base * det_exp(0.5 * m_p.nod_amp_sigma * m_p.nod_amp_sigma);
    const double dp = ((on ? amp : 0.0) - q * mean_amp) * m_p.nod_axis_sd[0];
    // The teacher's down stroke peaks 0.18 s before the energy peak; here the movement starts
    // when the peak is known.
    const double t0 = start_time(static_cast<double>(k) / m_fps - 0.18 - 0.5 * m_p.nod_down_s, now);
    add(t0, m_p.nod_down_s, m_p.nod_hold_s, m_p.nod_up_s, dp, on ? amp * c[1] * m_p.nod_axis_sd[1] : 0.0,
        on ? amp * c[2] * m_p.nod_axis_sd[2] : 0.0);
  }
  motion::head_offset value(long frame) noexcept {
    const double t = static_cast<double>(frame) / m_fps;
    double v[3] = {0.0, 0.0, 0.0};
    std::size_t keep = 0;
    for (std::size_t i = 0; i < m_n_pulses; ++i) {
      const pulse& q = m_pulses[i];
      if (t >= q.t0 + q.rise + q.hold + q.fall) continue;  // over: dropped
      m_pulses[keep++] = q;
      if (t < q.t0) continue;
      const double s = motion::detail::min_jerk((t - q.t0) / q.rise) -
                       motion::detail::min_jerk((t - q.t0 - q.rise - q.hold) / q.fall);
      for (int a = 0; a < 3; ++a) v[a] += q.d[a] * s;
    }
    m_n_pulses = keep;
    motion::head_offset o;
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

// ---- fitted defaults: models/recipes/calibrate_rhythm_slot.py on the training corpus (33 dialogues,
// 66 tracks of 300 s) -> models/data/rhythm_slot_fit.json; keep the two in step.
/// Per-axis output gain on the network (pitch, yaw, roll): variance matching, sd(teacher target)
/// / sd(network) on the training corpus (1.174, 1.0507, 1.052; the network predicts every axis,
/// pitch r 0.77, yaw 0.82, roll 0.84), times a fitted factor (0.300, 0.300, 0.4695). The fit
/// measures CALIBRATION.md §5 on the agents' own turns, as §5 measured talking clips; the network
/// alone already lands inside §5 there, so with the speech-event layer's nods and the drift added
/// the fit keeps its lower bound, 0.3, of the network on pitch and yaw and 0.47 on roll. Change
/// head().params.output_scale for more or less of the network's audio-driven motion.
inline constexpr double k_rhythm_slot_gain[3] = {0.3522, 0.3152, 0.4939};

/// The slot's drift layer (the teacher's law; time constant and sds fitted, the listening /
/// speaking ratios of the teacher kept).
inline motion::head_teacher_params rhythm_slot_drift() noexcept {
  motion::head_teacher_params p;
  p.drift_tau_s = 0.8903;
  p.drift_sd_speaking_deg[0] = 1.4741;  // pitch
  p.drift_sd_listening_deg[0] = 1.1056;
  p.drift_sd_speaking_deg[1] = 1.7762;  // yaw
  p.drift_sd_listening_deg[1] = 1.0886;
  p.drift_sd_speaking_deg[2] = 0.6856;  // roll
  p.drift_sd_listening_deg[2] = 0.4317;
  return p;
}

/// The slot's speech-event layer (the teacher's cue law; the peak movements' size and the yaw /
/// roll shares fitted).
inline rhythm_event_params rhythm_slot_events() noexcept {
  rhythm_event_params p;
  p.nod_amp_deg = 1.077;
  p.nod_axis_sd[1] = p.nod_axis_sd[2] = 1.2971;
  p.phrase_final_axis_sd[1] = p.phrase_final_axis_sd[2] = 1.0548;
  return p;
}

template <class Weights>
class net_rhythm {
 public:
  using model_type = typename Weights::model;
  using head_type = motion::rhythmic_head<model_type>;
  /// Frames the slot must be pushed ahead of step() (the network's latency).
  static constexpr std::size_t k_lookahead_frames = head_type::k_latency_frames;
  /// Outputs held between push_ahead() and step(): the pipeline's lead may be up to this.
  static constexpr std::size_t k_queue_frames = 128;

  motion::head_teacher_params drift = rhythm_slot_drift();  ///< the drift layer's law; read by reset()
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
    m_rng.reseed(seed);
    m_drift.reset(drift, motion::k_rhythm_frame_rate);  // set `drift` before reset()
    m_events.reset(events, motion::k_rhythm_frame_rate, static_cast<long>(k_lookahead_frames),
                   rng(seed).fork(2).next_u64());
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
    if (have_net) {
      if (!have_ev) q.ev = motion::head_offset{};
      (void)m_out.push(q);
    }
  }

  /// Stage 2: the frame being decided; adds the network's output for it, the speech events
  /// and the drift.
  template <class Frame>
  void step(const Frame& f, float* head_offset) noexcept {
    if (!m_out.empty()) {
      const queued q = m_out.pop();
      head_offset[0] += static_cast<float>(q.net.pitch);
      head_offset[1] += static_cast<float>(q.net.yaw);
      head_offset[2] += static_cast<float>(q.net.roll);
      if (drift_enabled && events_enabled) {
        head_offset[0] += q.ev.pitch;
        head_offset[1] += q.ev.yaw;
        head_offset[2] += q.ev.roll;
      }
    }
    if (!drift_enabled) return;
    const motion::head_offset d = m_drift.step(f.speech, m_rng);  // the teacher's layer 1
    head_offset[0] += d.pitch;
    head_offset[1] += d.yaw;
    head_offset[2] += d.roll;
  }

 private:
  struct queued {
    ik::head_angles net;
    motion::head_offset ev;
  };
  head_type m_head;
  ring_buffer<queued, k_queue_frames> m_out;
  rng m_rng{};
  motion::drift_process m_drift;
  rhythm_events m_events;
};

}  // namespace s3gaze::pipeline
