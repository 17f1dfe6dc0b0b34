// pipeline/rhythm_slot.hpp: the trained rhythmic-head network as the pipeline's rhythm slot.
//
// net_rhythm<Weights> = motion::rhythmic_head over the network of a generated weight header
// (default models::rhythm_v1) + the head-motion teacher's drift layer:
//   * the network maps the agent's own audio features (motion/rhythm_features.hpp; no
//     transcript cues: the default model is trained audio-only) to the speech-locked head
//     movements it was distilled from (the nods at energy peaks and the phrase-final
//     movements of motion/head_teacher.hpp, layers 2 and 3);
//   * the slow drift that the teacher adds (layer 1: critically damped filtered noise, sd per
//     axis larger while speaking) cannot be predicted from speech, so it is not learned: it is
//     generated here with the teacher's own law and parameters (head_teacher_params), from the
//     slot's seed (s3gaze::rng), causally, one step per frame.
// Feeding: the pipeline pushes every feature frame as it arrives (push_ahead, stage 1, which
// runs k_turn_lookahead_ticks ahead of the decisions) and calls step() when it decides that
// frame; the network's latency (k_lookahead_frames = 16 frames) is hidden inside the turn
// tracker's 1 s lookahead, so the output of frame t is ready when frame t is decided and the
// head is not delayed. At the end of the stream the pipeline pads silence through stage 1,
// which drains the network. noexcept, allocation-free, deterministic for a seed.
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

template <class Weights>
class net_rhythm {
 public:
  using model_type = typename Weights::model;
  using head_type = motion::rhythmic_head<model_type>;
  /// Frames the slot must be pushed ahead of step() (the network's latency).
  static constexpr std::size_t k_lookahead_frames = head_type::k_latency_frames;
  /// Outputs held between push_ahead() and step(): the pipeline's lead may be up to this.
  static constexpr std::size_t k_queue_frames = 128;

  motion::head_teacher_params drift{};  ///< the drift layer's law (teacher defaults); read by reset()
  bool drift_enabled = true;

  net_rhythm() noexcept { m_head.net().template bind<Weights>(); }

  head_type& head() noexcept { return m_head; }

  void reset(std::uint64_t seed) noexcept {
    m_head.reset();
    m_out.clear();
    m_rng.reseed(seed);
    m_drift.reset(drift, motion::k_rhythm_frame_rate);  // set `drift` before reset()
  }

  /// Stage 1: the agent's feature frame as soon as it exists.
  template <class Frame>
  void push_ahead(const Frame& f) noexcept {
    ik::head_angles h;
    if (m_head.push_frame(f, motion::transcript_cues{}, h)) (void)m_out.push(h);
  }

  /// Stage 2: the frame being decided; adds the network's output for it and the drift.
  template <class Frame>
  void step(const Frame& f, float* head_offset) noexcept {
    if (!m_out.empty()) {
      const ik::head_angles h = m_out.pop();
      head_offset[0] += static_cast<float>(h.pitch);
      head_offset[1] += static_cast<float>(h.yaw);
      head_offset[2] += static_cast<float>(h.roll);
    }
    if (!drift_enabled) return;
    const motion::head_offset d = m_drift.step(f.speech, m_rng);  // the teacher's layer 1
    head_offset[0] += d.pitch;
    head_offset[1] += d.yaw;
    head_offset[2] += d.roll;
  }

 private:
  head_type m_head;
  ring_buffer<ik::head_angles, k_queue_frames> m_out;
  rng m_rng{};
  motion::drift_process m_drift;
};

}  // namespace s3gaze::pipeline
