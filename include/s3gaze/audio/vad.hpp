// audio/vad.hpp: per-frame voice activity evidence with a running noise floor.
//
// Algorithm (one decision per 10 ms frame; the smoothing lives in feature_extractor):
//   noise floor  N_t = min(E_t, N_{t-1} + rise)          (E_t = frame intensity in dB; the
//                                                        floor falls at once to any quieter
//                                                        frame and rises by `rise_db_per_s`)
//   raw_t  = E_t > max(N_t + margin_db, abs_min_db)
//         or (E_t > max(N_t + voiced_margin_db, abs_min_db) and periodicity_t > periodicity)
//   (periodicity = the best normalised autocorrelation of the pitch analysis: the spectral/
//    harmonic cue that lets quieter voiced speech through while steady noise stays out)
// then, in feature_extractor, with B = lookahead - 1 frames of look-ahead:
//   confirmed_t = raw_t and (raw_{t-1} or raw_{t+1})       (drops 1-frame clicks and bursts)
//   speech_t    = confirmed_t or (some confirmed in [t-B, t) and some confirmed in (t, t+B])
// i.e. a hang-over that bridges pauses shorter than B frames without delaying the offset.
// Bleed of another speaker at -20 dB stays below margin_db above the floor in our tests.
// Not guaranteed: separating two speakers of equal level on one microphone (use the
// RTTM-gated streams for a mixed track).
#pragma once

namespace s3gaze::audio {

struct vad_params {
  float rise_db_per_s = 3.0f;
  float margin_db = 14.0f;
  float voiced_margin_db = 9.0f;
  float periodicity = 0.6f;
  float abs_min_db = 20.0f;  ///< intensity (dB re 2e-5, full scale = 94 dB) never counted as speech
};

class vad_state {
 public:
  void init(const vad_params& p, float frame_rate) noexcept {
    m_p = p;
    m_rise = p.rise_db_per_s / frame_rate;
    reset();
  }
  void reset() noexcept { m_first = true; }
  bool update(float energy_db, float periodicity) noexcept {
    if (m_first) {
      m_floor = energy_db;
      m_first = false;
    }
    const float up = m_floor + m_rise;
    m_floor = energy_db < up ? energy_db : up;
    float t1 = m_floor + m_p.margin_db, t2 = m_floor + m_p.voiced_margin_db;
    if (t1 < m_p.abs_min_db) t1 = m_p.abs_min_db;
    if (t2 < m_p.abs_min_db) t2 = m_p.abs_min_db;
    return energy_db > t1 || (energy_db > t2 && periodicity > m_p.periodicity);
  }
  float noise_floor_db() const noexcept { return m_floor; }

 private:
  vad_params m_p{};
  float m_rise = 0.03f;
  float m_floor = 0.0f;
  bool m_first = true;
};

}  // namespace s3gaze::audio
