// SPDX-License-Identifier: MIT
// motion/f0_reference.hpp: a speaker's running pitch reference (motion::f0_reference), shared
// by the speech cues (motion/speech_cues.hpp: the rhythm slot's event layer and the head
// teacher of the training kit) and the rhythm network's inputs (motion/rhythm_features.hpp).
#pragma once

#include "../core/math.hpp"

namespace s3gaze::motion {

/// Lowest f0 taken as a pitch: only voiced frames above it move the reference or make an accent.
inline constexpr float k_min_f0_hz = 40.f;

/// A speaker's running f0 reference, used by the teacher's layers 2 and 4, the rhythm
/// network's inputs and the rhythm slot's event layer: an exponential moving average of ln f0
/// over voiced frames (f0 > 40 Hz) with a time constant of 1 s of voicing.
class f0_reference {
 public:
  void reset(double fps) noexcept {
    m_rate = 1.0 - det_exp(-1.0 / fps);
    m_log_ref = 0.0;
  }
  /// Folds in one frame (only voiced frames with f0 > 40 Hz move the reference).
  void update(bool voiced, float f0_hz) noexcept {
    if (!voiced || !(f0_hz > k_min_f0_hz)) return;
    const double lf = det_log(static_cast<double>(f0_hz));
    m_log_ref = m_log_ref == 0.0 ? lf : m_log_ref + m_rate * (lf - m_log_ref);
  }
  bool ready() const noexcept { return m_log_ref != 0.0; }
  /// 12 log2(f0 / reference); 0 before the first voiced frame.
  double semitones(float f0_hz) const noexcept {
    if (!ready() || !(f0_hz > 0.f)) return 0.0;
    return 12.0 * (det_log(static_cast<double>(f0_hz)) - m_log_ref) / 0.69314718055994530942;
  }

 private:
  double m_rate = 0.01, m_log_ref = 0.0;
};

}  // namespace s3gaze::motion
