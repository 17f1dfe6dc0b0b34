// SPDX-License-Identifier: MIT
// pipeline/low_latency_config.hpp: the pipeline for live use, answering within 150 ms.
//
// default_config decides a tick about 1.3 s after its audio (pipeline.hpp, "Timing"): the
// audio front end's 25 frames of lookahead (pitch path, VAD hang-over), the turn tracker's
// 100 frames ("seconds until the sentence ends" seen from voice activity) and the rhythm
// slot's 41 frames (Bi-LSTM + attention 16, head lead 25) hidden inside the latter. Fine
// offline; too slow for a character that must look back when the user starts talking.
//
// low_latency_config is default_config with the same trained networks and fits, and less or
// no lookahead in each slot:
//   features      audio_features<low_latency::features_policy>: lookahead 9 frames (default
//                 25): the Viterbi pitch path decides 9 frames back; the VAD hang-over bridges
//                 pauses shorter than 8 frames (80 ms; default 24 frames, 240 ms)
//   turn_tracker  gaze::turn_tracker<0>: causal. Input [133] ("seconds until the sentence
//                 ends") is the transcript's when a sentence covers the frame, else 10 (the
//                 clamp, "not in sight") while speaking: without a transcript the network no
//                 longer sees the end of a speech run coming (it was trained with the 1 s
//                 window). The aversion network itself is causal (net_aversion_policy) and
//                 is reused unchanged, not retrained.
//   rhythm        low_latency::causal_rhythm<net_rhythm<models::rhythm_v1, 0>>: the trained
//                 rhythm network with its fitted gain, speech events and drift, run without the
//                 head lead and delayed by its own 16-frame lookahead instead of being fed
//                 ahead: the head offset added at frame t is the slot's output for frame
//                 t - 16, so the speech-driven head movements follow the voice by 0.16 s
//                 (default: they lead it by 0.25 s). Not retrained.
//   everything else (planner, state machine and its fitted hold times, animator, face scanning,
//   backchannels) as default_config.
// Latency (k_latency_samples, pipeline.hpp's formula): 160 (interpolation) + 2134 (front end:
// 694 + 9 * 160) + 0 (turn tracker) + 0 (planner) = 2294 samples = 143.4 ms, for every agent
// (the pipeline decides all agents' ticks together, so the microphone agent's frames trail
// its audio by this). tests/pipeline/test_low_latency.cpp measures it with a sharp speech
// onset. Its realism cost against default_config, measured on the realism checks, is in
// docs/latency.md.
//
//   s3gaze::pipeline::pipeline<s3gaze::pipeline::low_latency_config> p;
//   using two = s3gaze::pipeline::low_latency_config::with<s3gaze::pipeline::slot::max_agents<2>>;
#pragma once

#include <cstddef>
#include <cstdint>

#include "../core/ring_buffer.hpp"
#include "pipeline.hpp"

namespace s3gaze::pipeline {

namespace low_latency {

/// The audio front end with 9 frames of lookahead (see the top of this file).
struct features_policy : audio::features_defaults {
  static constexpr int lookahead_frames = 9;
};

/// A rhythm slot with lookahead (Inner: k_lookahead_frames, push_ahead, step) run causally:
/// each feature frame j is pushed into Inner as it arrives, and Inner's output for frame
/// j - Inner::k_lookahead_frames, ready at that moment, is what step() adds for frame j. The
/// head movements are delayed by k_delay_frames; nothing waits for later audio. Inner's step
/// reads the frame's `speech` flag only (net_rhythm: the drift's speaking/listening sd), kept
/// here for the delayed frame. noexcept, allocation-free, deterministic for a seed.
template <class Inner>
class causal_rhythm {
 public:
  using inner_type = Inner;
  /// Frames by which the head movements trail the frame they are added to.
  static constexpr std::size_t k_delay_frames = Inner::k_lookahead_frames;
  /// No lookahead: the pipeline need not feed this slot ahead of its decisions.
  static constexpr std::size_t k_lookahead_frames = 0;
  /// Outputs held between push_ahead() and step().
  static constexpr std::size_t k_queue_frames = 128;

  /// The wrapped slot (its run-time parameters: set them before the pipeline's init()).
  Inner& inner() noexcept { return m_inner; }
  const Inner& inner() const noexcept { return m_inner; }

  void reset(std::uint64_t seed) noexcept {
    m_inner.reset(seed);
    m_speech.clear();
    m_out.clear();
    m_pushed = 0;
  }

  template <class Frame>
  void push_ahead(const Frame& f) noexcept {
    m_inner.push_ahead(f);
    m_speech.push_overwrite(static_cast<bool>(f.speech));
    ik::head_anglesf o{};
    if (m_pushed >= k_delay_frames) {
      speech_only d;
      d.speech = m_speech[0];  // frame m_pushed - k_delay_frames (the ring holds k_delay_frames + 1)
      m_inner.step(d, o);
    }
    ++m_pushed;
    (void)m_out.push(o);
  }

  template <class Frame>
  void step(const Frame& f, ik::head_anglesf& head_offset) noexcept {
    (void)f;
    if (!m_out.empty()) head_offset += m_out.pop();
  }

 private:
  struct speech_only {
    bool speech = false;
  };
  Inner m_inner;
  ring_buffer<bool, k_delay_frames + 1> m_speech;
  ring_buffer<ik::head_anglesf, k_queue_frames> m_out;
  std::size_t m_pushed = 0;
};

/// The rhythm slot of low_latency_config.
using rhythm_slot = causal_rhythm<net_rhythm<models::rhythm_v1, 0>>;

using base_config = default_config::with<slot::features<audio_features<features_policy>>,
                                         slot::turn_tracker<gaze::turn_tracker<0>>, slot::rhythm<rhythm_slot>>;

}  // namespace low_latency

/// default_config for live use: audio-to-frame latency 143.4 ms (see the top of this file).
struct low_latency_config : low_latency::base_config {
  /// pipeline<low_latency_config>::k_latency_samples (pipeline.hpp's formula, checked by a
  /// static_assert below): frames trail the audio that releases them by at most this.
  static constexpr std::size_t k_latency_samples =
      static_cast<std::size_t>(k_hop_samples) + static_cast<std::size_t>(features::k_lookahead_samples) +
      turn_tracker::k_lookahead_frames * static_cast<std::size_t>(k_hop_samples);
  static constexpr double k_latency_s = static_cast<double>(k_latency_samples) / k_sample_rate;
  /// The bound the configuration is made for (issue: live use, <= 150 ms).
  static constexpr double k_latency_bound_s = 0.150;
  static_assert(k_latency_s <= k_latency_bound_s, "low_latency_config must answer within 150 ms");

  /// This configuration with the named slots replaced (checked; pipeline/contract.hpp).
  template <class... Slots>
  using with = configure<low_latency_config, Slots...>;
};

static_assert(pipeline<low_latency_config>::k_latency_samples == low_latency_config::k_latency_samples,
              "low_latency_config::k_latency_samples must be the pipeline's");
static_assert(low_latency_config::k_latency_samples == 2294, "documented as 2294 samples (143.4 ms)");

}  // namespace s3gaze::pipeline
