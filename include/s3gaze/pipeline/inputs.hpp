// SPDX-License-Identifier: MIT
// pipeline/inputs.hpp: what the assembled pipeline is told besides audio: timed words, script
// tags and (for a mixed track) who speaks when. Core types: no allocation, no exceptions.
//
// Times are seconds from the start of the audio. The offline run gets everything at init();
// the streaming pipeline also accepts words and tags later, as they become known (a TTS
// engine knows its text before its audio). A word affects the ticks decided after it
// arrives (pipeline::push_word); a tag is accepted only if none of its frames is decided
// yet, and then acts exactly as if given at init, else it is refused with a status
// (pipeline::push_tag, pipeline::next_tag_time_s).
#pragma once

#include <cstddef>
#include <cstdint>

#include "../core/span.hpp"
#include "../gaze/face_scan.hpp"
#include "../gaze/tags.hpp"

namespace s3gaze::pipeline {

/// The most agents any configuration holds (max_agents <= k_agent_limit): the size of the
/// per-agent arrays that do not depend on the configuration.
inline constexpr std::size_t k_agent_limit = 8;

/// One recognised or scripted word of one agent.
struct timed_word {
  double start_s = 0.0;
  double end_s = 0.0;
  bool ends_sentence = false;  ///< the word carries '.', '?' or '!' (or ends a segment)
};

/// Script tags (paper Section 5.6, Table 1) with their aligned times: the planner's type
/// (gaze/tags.hpp), so io::align_script's output goes straight in. Point tags (nod, shake)
/// with start_s == end_s are gestures at start_s.
using tag_kind = gaze::tag_kind;
using tag_span = gaze::tag_span;

/// A stretch of speech of one agent (from an RTTM diarization of a mixed track).
struct speech_span {
  std::uint8_t agent = 0;
  double start_s = 0.0;
  double end_s = 0.0;
};

/// Where the audio comes from.
enum class audio_mode : std::uint8_t {
  per_agent,  ///< one track per agent (blocks[a] is agent a's audio)
  mixed       ///< one mixed track (blocks[0]); speech_spans say who speaks when
};

/// Everything but the audio itself. Spans are read during init() and copied; the caller's
/// storage need not outlive init().
struct run_inputs {
  double fps = 30.0;                 ///< output frames per second, (0, 1000]
  std::uint64_t seed = 1;            ///< all randomness derives from it
  audio_mode mode = audio_mode::per_agent;
  span<const timed_word> words[k_agent_limit];  ///< per agent (index < agent count), sorted by start
  span<const tag_span> tags;         ///< any order
  span<const speech_span> speech;    ///< mixed mode: any order
  /// Extra capacity for words/tags pushed while streaming (beyond those given here).
  std::size_t stream_word_capacity = 0;
  std::size_t stream_tag_capacity = 0;
  /// Face scanning in eye contact (gaze/face_scan.hpp); on by default (enabled = false: the
  /// eyes hold the partner's eye midpoint, with microsaccades).
  gaze::face_scan_params face_scan{};
};

}  // namespace s3gaze::pipeline
