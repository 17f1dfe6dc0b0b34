// SPDX-License-Identifier: MIT
// audio/vad.hpp: per-frame voice activity evidence with a running noise floor.
//
// Algorithm (one decision per 10 ms frame; the smoothing lives in feature_extractor):
//   noise floor  N_t = min(E_t, N_{t-1} + rise)          (E_t = frame intensity in dB; the
//                                                        floor falls at once to any quieter
//                                                        frame and rises by `rise_db_per_s`)
//   start_t  = E_t > max(N_t + margin_db, abs_min_db)
//           or (E_t > max(N_t + voiced_margin_db, abs_min_db) and periodicity_t > periodicity)
//   extend_t = start_t or E_t > max(N_t + extend_margin_db, abs_min_db)
//   (periodicity = the best normalised autocorrelation of the pitch analysis: the spectral/
//    harmonic cue that lets quieter voiced speech through while steady noise stays out)
// then, in feature_extractor, with B = lookahead - 1 frames of look-ahead:
//   confirmed_t = start_t and (start_{t-1} or start_{t+1})   (drops 1-frame clicks)
//   core run    = a run of extend frames that contains a confirmed frame
//   speech_t    = confirmed_t
//              or (extend_t and (speech_{t-1} or t starts a core run within (t, t+B]))
//                                                                        (hysteresis)
//              or (some speech in [t-B, t) and a core run starts in (t, t+B])   (hang-over)
// i.e. a hang-over that bridges pauses shorter than B frames without delaying the offset,
// and hysteresis that lets the weak edges of a word join it while weak sounds on their own
// (noise bursts, another speaker's bleed) never start speech.
// Bleed of another speaker at -20 dB stays below margin_db above the floor in our tests.
// Not guaranteed: separating two speakers of equal level on one microphone (use the
// RTTM-gated streams for a mixed track).
#pragma once

namespace s3gaze::audio {

struct vad_params {
  float rise_db_per_s = 3.0f;
  float margin_db = 12.0f;
  float voiced_margin_db = 12.0f;
  float periodicity = 0.6f;
  float abs_min_db = 20.0f;  ///< intensity (dB re 2e-5, full scale = 94 dB) never counted as speech
  float extend_margin_db = 3.0f;  ///< hysteresis: a frame this far above the floor extends a speech run
};

/// Per-frame evidence: `start` may begin speech, `extend` may only continue a run.
struct vad_evidence {
  bool start = false;
  bool extend = false;
};

class vad_state {
 public:
  void init(const vad_params& p, float frame_rate) noexcept {
    m_p = p;
    m_rise = p.rise_db_per_s / frame_rate;
    reset();
  }
  void reset() noexcept { m_first = true; }
  vad_evidence update(float energy_db, float periodicity) noexcept {
    if (m_first) {
      m_floor = energy_db;
      m_first = false;
    }
    const float up = m_floor + m_rise;
    m_floor = energy_db < up ? energy_db : up;
    float t1 = m_floor + m_p.margin_db, t2 = m_floor + m_p.voiced_margin_db;
    float t3 = m_floor + m_p.extend_margin_db;
    if (t1 < m_p.abs_min_db) t1 = m_p.abs_min_db;
    if (t2 < m_p.abs_min_db) t2 = m_p.abs_min_db;
    if (t3 < m_p.abs_min_db) t3 = m_p.abs_min_db;
    vad_evidence ev;
    ev.start = energy_db > t1 || (energy_db > t2 && periodicity > m_p.periodicity);
    ev.extend = ev.start || energy_db > t3;
    return ev;
  }
  float noise_floor_db() const noexcept { return m_floor; }

 private:
  vad_params m_p{};
  float m_rise = 0.03f;
  float m_floor = 0.0f;
  bool m_first = true;
};

}  // namespace s3gaze::audio
