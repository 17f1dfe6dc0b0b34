// SPDX-License-Identifier: MIT
// pipeline/pipeline.hpp: the assembled S3 pipeline, pipeline<Config>.
//
// A plain object whose stages are named slots of a compile-time config (a
// pipeline of policies): audio features -> aversion probability -> gaze planner -> head/eye IK ->
// rhythmic head, gestures and blinks -> agent_frame per agent at the output fps.
//
//   using my_config = s3gaze::pipeline::default_config::with<
//       s3gaze::pipeline::slot::max_agents<2>,
//       s3gaze::pipeline::slot::aversion<my_aversion>>;   // any slot, by name
//   s3gaze::pipeline::pipeline<my_config> p;   // fine on the stack or static
//   p.init(scene, inputs);                     // validates; the only place that allocates
//   p.run(tracks, frames);                     // offline, whole tracks
//   // or streaming:
//   p.process(blocks, out);  ...  p.finish(out);
//
// What each slot must provide, and how configurations are composed, is the contract of
// pipeline/contract.hpp (checked at compile time); the data the slots exchange is in
// pipeline/slots.hpp.
//
// Offline and streaming give bit-identical frames: run() is process() over the whole tracks
// followed by finish(), and every stage advances per 10 ms tick, never per call.
//
// Timing. The control rate is 100 Hz (tick j at t = j * 10 ms, one feature frame each; frame
// j of the feature stream covers samples [160 j, 160 j + 400)). Output frame k is at
// t = k / fps, linearly interpolated between ticks floor(100 t) and floor(100 t) + 1
// (discrete fields - state, target - from the nearer tick). A tick is decided once its
// feature frame exists (feature lookahead) and the turn-timing slot has seen the speaking
// flags up to its lookahead (1 s by default: "seconds until the sentence ends" looks ahead
// at voice activity when no transcript covers the frame). So frame k is returned by the
// process() call whose audio reaches k / fps + k_latency_samples / 16000 s at the latest:
//   k_latency_samples = 160 (interpolation) + features::k_lookahead_samples
//                       + 160 * (turn-timing lookahead + planner lookahead)
//   (about 1.3 s with default_config: the audio front end's ~0.29 s plus the 1 s lookahead;
//   the constant is exact, the tests check frames against it; 143.4 ms with
//   low_latency_config, pipeline/low_latency_config.hpp, for live use).
// Words and tags may also be pushed while streaming (push_word, push_tag); a tag pushed
// before its start tick is decided (next_tag_time_s()) acts exactly as if given to init().
// The scene may change while streaming (set_agent_pose, set_hotspot): a key appended before
// the ticks after the previous key are decided acts exactly as the same key in the scene at
// init() (moving agents: gaze::scene::agent_keys).
// At the end of the stream, finish() pads with silence internally and returns the remaining
// frames; the stream has frame_count(n) = ceil(n * fps / 16000) frames.
//
// Audio: float samples in [-1, 1] at 16 kHz (the io layer converts/resamples), one track per
// agent, or one mixed track with speech spans (diarization) saying who speaks when; in the
// mixed mode each agent's features see the mix gated by its speech spans and its speaking
// flag is the spans'.
//
// Each slot's randomness is forked from the run's seed with a fixed stream id (stream_id).
//
// Listener backchannels (listener_backchannel, per agent, on by default; backchannel(a) before
// init()): a listener nods at the partner's pauses. Two conditions are Ward & Tsukahara's
// (2000) backchannel rule's: at least min_turn_s = 0.7 s of the partner's speech before, none
// within refractory_s = 0.8 s of the previous nod; their cue (a low-pitch region of 110 ms) is
// replaced by a pause: once the partner has been silent for cue_s = 0.2 s while the agent
// itself is silent (both chosen, not fitted), with probability p_nod = 0.8: one sin² nod
// (pitch down and back, amplitude N(4°, 1°) clamped to [2°, 7°], 0.45 s) starting
// U(0.2, 0.4) s after the pause began.
// The nod is added to the head offset like the rhythm slot's movements (the eyes keep their
// target). It uses the decided tick's speaking flags only (causal: no lookahead), one step per
// tick, from its own random stream (stream_id::backchannel + agent). enabled = false removes it.
//
// Not guaranteed: the same bits across CPUs/compilers for the trigonometry in the IK (the
// same build gives the same bits for every block size, which is what is tested).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <type_traits>
#include <utility>

#include "../config.hpp"
#include "../core/allocator.hpp"
#include "../core/math.hpp"
#include "../core/ring_buffer.hpp"
#include "../core/rng.hpp"
#include "../core/span.hpp"
#include "../core/status.hpp"
#include "../gaze/scene.hpp"
#include "animation.hpp"
#include "inputs.hpp"
#include "../gaze/aversion_features.hpp"
#include "../gaze/aversion_policy.hpp"
#include "../gaze/net_aversion.hpp"
#include "../motion/rhythmic_head.hpp"
#include "components.hpp"
#include "contract.hpp"
#include "rhythm_slot.hpp"
#include "slots.hpp"

// The default models (generated by models/tools/export_weights.py; see docs/models.md).
#include <s3gaze/models/aversion_v1.hpp>
#include <s3gaze/models/rhythm_v1.hpp>
#include <s3gaze/models/dwell_fit.hpp>

namespace s3gaze::pipeline {

namespace detail {
template <class R, class = void>
struct rhythm_feeds_ahead : std::false_type {};
template <class R>
struct rhythm_feeds_ahead<R, std::void_t<decltype(R::k_lookahead_frames)>> : std::true_type {};
// Slots that take tags pushed while streaming: status append_tags(span<const tag_span>, size_t).
template <class S, class = void>
struct takes_stream_tags : std::false_type {};
template <class S>
struct takes_stream_tags<S, std::void_t<decltype(std::declval<S&>().append_tags(
                                std::declval<span<const tag_span>>(), std::size_t{}))>> : std::true_type {};
/// The words behind a failing status of init()/run()/process()/finish() (pipeline::problem()):
/// literal text and unsigned numbers joined into a fixed buffer, no allocation, no printf.
class problem_text {
 public:
  void clear() noexcept { m_len = 0, m_buf[0] = '\0'; }
  problem_text& operator<<(const char* s) noexcept {
    while (*s && m_len + 1 < sizeof m_buf) m_buf[m_len++] = *s++;
    m_buf[m_len] = '\0';
    return *this;
  }
  problem_text& operator<<(std::size_t v) noexcept {
    char d[24];
    std::size_t n = 0;
    do d[n++] = static_cast<char>('0' + v % 10); while ((v /= 10) != 0 && n < sizeof d);
    while (n > 0 && m_len + 1 < sizeof m_buf) m_buf[m_len++] = d[--n];
    m_buf[m_len] = '\0';
    return *this;
  }
  const char* c_str() const noexcept { return m_buf; }

 private:
  char m_buf[192] = {};
  std::size_t m_len = 0;
};
}  // namespace detail

/// The default slots: the audio front end, the trained default models (models::aversion_v1
/// through gaze::net_aversion_policy; models::rhythm_v1 with its calibrated gain, speech events
/// and drift through pipeline::net_rhythm; docs/models.md), the S3 planner with bout
/// durations fitted to human bouts (gaze::hold_state_machine) and the gaze controller.
/// Compose from it with default_config::with<slot::NAME<...>...> (pipeline/contract.hpp).
struct default_config {
  static constexpr std::size_t max_agents = 4;
  static constexpr std::size_t max_hotspots = 16;
  static constexpr std::size_t max_hotspot_keys = 64;
  using features = audio_features<>;                       // audio::feature_extractor
  using turn_tracker = gaze::turn_tracker<100>;            // turn timing, 1 s lookahead
  using aversion = gaze::net_aversion_policy<models::aversion_v1>;  // the trained default model
  // gaze::planner with hold times drawn per bout (gaze::hold_state_machine), fitted so that
  // the output bouts match docs/calibration.md §1 (models/recipes/calibrate_hold.py,
  // models/data/dwell_fit.json)
  template <class Scene>
  using planner = s3_planner<Scene, gaze::hold_state_machine<models::dwell_fit>>;
  using animator = s3_animator<>;                          // motion::gaze_controller: IK, motion, blinks, gestures
  using rhythm = net_rhythm<models::rhythm_v1>;            // trained network + teacher drift

  /// This configuration with the named slots replaced (checked; pipeline/contract.hpp).
  template <class... Slots>
  using with = configure<default_config, Slots...>;
};

/// Random stream ids: each slot's rng is forked from the run's seed with its id (per-agent
/// slots: id + agent index). Fixed: changing one changes every output.
namespace stream_id {
inline constexpr std::uint64_t aversion = 100;  ///< + agent
inline constexpr std::uint64_t planner = 200;
inline constexpr std::uint64_t animator = 300;  ///< + agent
inline constexpr std::uint64_t rhythm = 400;    ///< + agent
inline constexpr std::uint64_t backchannel = 500;  ///< + agent
inline constexpr std::uint64_t face_scan = 600;    ///< + agent
}  // namespace stream_id

/// The listener-backchannel law of the pipeline (see the top of this file): the nod of
/// motion::listener_nods after 0.7 s of the partner's speech and none within 0.8 s of the
/// previous (Ward & Tsukahara's conditions), at partner silences of at least 0.2 s, in 4 of 5
/// of them. The values are chosen, not fitted.
inline motion::listener_nod_params listener_backchannel_law() noexcept {
  motion::listener_nod_params p;
  p.min_turn_s = 0.7;
  p.cue_s = 0.2;
  p.p_nod = 0.8;
  p.delay_min_s = 0.2;
  p.delay_max_s = 0.4;
  p.refractory_s = 0.8;
  return p;  // amplitude N(4, 1) deg in [2, 7] deg, 0.45 s: motion::listener_nod_params
}

/// The listener-backchannel layer's run-time parameters (pipeline::backchannel(a), read by
/// init()).
struct listener_backchannel {
  bool enabled = true;  ///< false: no listener nods
  motion::listener_nod_params params = listener_backchannel_law();
};

/// Result of process()/finish()/run(): a status and the number of frames written (each
/// frame is agent_count() consecutive agent_frame values, frame-major).
struct process_result {
  status st = status::ok;
  std::size_t frames = 0;
};

template <class Config = default_config>
class pipeline : private checked_config<Config> {
 public:
  static constexpr std::size_t k_max_agents = Config::max_agents;
  using scene_type = gaze::scene<Config::max_agents, Config::max_hotspots, Config::max_hotspot_keys>;
  using features_type = typename Config::features;
  using feature_frame = typename features_type::frame_type;
  using turn_tracker_type = typename Config::turn_tracker;
  using aversion_type = typename Config::aversion;
  using planner_type = typename Config::template planner<scene_type>;
  using animator_type = typename Config::animator;
  using rhythm_type = typename Config::rhythm;

  static constexpr std::size_t k_feature_lookahead = static_cast<std::size_t>(features_type::k_lookahead_samples);
  static constexpr std::size_t k_planner_lookahead_ticks = static_cast<std::size_t>(planner_type::k_lookahead_ticks);
  static constexpr std::size_t k_turn_lookahead_ticks = turn_tracker_type::k_lookahead_frames;
  /// Upper bound of the delay between a frame's time and the end of the audio that releases
  /// it: 10 ms interpolation + feature lookahead + turn-timing and planner lookahead.
  static constexpr std::size_t k_latency_samples =
      k_hop_samples + k_feature_lookahead + (k_turn_lookahead_ticks + k_planner_lookahead_ticks) * k_hop_samples;
  /// Feature frames kept between extraction and decision (turn-timing lookahead + slack).
  static constexpr std::size_t k_delay_ticks = k_turn_lookahead_ticks + 4;
  static constexpr bool k_rhythm_feeds_ahead = detail::rhythm_feeds_ahead<rhythm_type>::value;
  static constexpr std::size_t rhythm_lookahead() noexcept {
    if constexpr (k_rhythm_feeds_ahead) return rhythm_type::k_lookahead_frames; else return 0;
  }
  static constexpr std::size_t rhythm_queue() noexcept {
    if constexpr (k_rhythm_feeds_ahead) return rhythm_type::k_queue_frames; else return k_delay_ticks;
  }
  static_assert(rhythm_lookahead() <= k_turn_lookahead_ticks,
                "the rhythm slot's lookahead must fit in the turn tracker's lookahead");
  static_assert(rhythm_queue() >= k_delay_ticks, "the rhythm slot must hold the pipeline's lead of outputs");

  pipeline() = default;
  pipeline(const pipeline&) = delete;
  pipeline& operator=(const pipeline&) = delete;
  ~pipeline() { release(); }

  /// Validates the scene and inputs, copies them, allocates the word/tag/span stores (through
  /// `alloc`) and resets every slot. Can be called again to start over.
  status init(const scene_type& scene, const run_inputs& in,
              allocator& alloc = default_allocator::instance()) noexcept {
    release();
    m_ready = false;
    m_problem.clear();
    if (status s = scene.validate(); !ok(s)) return fail(s, "the scene does not validate (gaze::scene::validate)");
    if (scene.agents.size() > k_max_agents)
      return fail(status::capacity_exceeded, "the scene has ", scene.agents.size(), " agents, the configuration's max_agents is ", k_max_agents);
    if (!(in.fps > 0.0 && in.fps <= 1000.0) || !std::isfinite(in.fps))
      return fail(status::invalid_argument, "run_inputs::fps must be in (0, 1000] (set in.fps, e.g. to the scene's fps)");
    m_scene = scene;
    m_n = scene.agents.size();
    m_fps = in.fps;
    m_mode = in.mode;
    m_alloc = &alloc;
    // Words: copy and check order; reserve room for streaming pushes.
    for (std::size_t a = 0; a < m_n; ++a) {
      const span<const timed_word> w = in.words[a];
      for (std::size_t i = 0; i < w.size(); ++i) {
        if (!std::isfinite(w[i].start_s) || !std::isfinite(w[i].end_s))
          return fail(status::non_finite, "run_inputs::words[", a, "][", i, "] has a non-finite time");
        if (w[i].end_s < w[i].start_s || (i > 0 && w[i].start_s < w[i - 1].start_s))
          return fail(status::out_of_range, "run_inputs::words[", a, "][", i, "] ends before it starts or starts before the previous word");
      }
      if (!m_words[a].allocate(alloc, w.size() + in.stream_word_capacity) ||
          !m_sentences[a].allocate(alloc, w.size() + in.stream_word_capacity))
        return fail(status::capacity_exceeded, "the allocator refused the word store of agent ", a);
      m_sentence_open[a] = -1.0;
      for (std::size_t i = 0; i < w.size(); ++i) add_word(a, w[i]);
    }
    for (std::size_t i = 0; i < in.tags.size(); ++i)
      if (status s = check_tag(in.tags[i]); !ok(s))
        return fail(s, "run_inputs::tags[", i, "]: bad agent, target, times or hotspot index");
    if (!m_tags.allocate(alloc, in.tags.size() + in.stream_tag_capacity))
      return fail(status::capacity_exceeded, "the allocator refused the tag store");
    for (std::size_t i = 0; i < in.tags.size(); ++i) m_tags.push(in.tags[i]);
    if (m_mode == audio_mode::mixed) {
      for (std::size_t i = 0; i < in.speech.size(); ++i) {
        const speech_span& s = in.speech[i];
        if (!std::isfinite(s.start_s) || !std::isfinite(s.end_s))
          return fail(status::non_finite, "run_inputs::speech[", i, "] has a non-finite time");
        if (s.agent >= m_n) return fail(status::invalid_argument, "run_inputs::speech[", i, "] names agent ", std::size_t{s.agent}, " of ", m_n);
        if (s.end_s < s.start_s) return fail(status::invalid_argument, "run_inputs::speech[", i, "] ends before it starts");
      }
      if (!m_speech.allocate(alloc, in.speech.size())) return fail(status::capacity_exceeded, "the allocator refused the speech-span store");
      for (std::size_t i = 0; i < in.speech.size(); ++i) m_speech.push(in.speech[i]);
      // Sort by start (insertion sort: set-up only, spans are few hundred at most).
      for (std::size_t i = 1; i < m_speech.size; ++i)
        for (std::size_t j = i; j > 0 && m_speech.data[j].start_s < m_speech.data[j - 1].start_s; --j) {
          const speech_span t = m_speech.data[j];
          m_speech.data[j] = m_speech.data[j - 1];
          m_speech.data[j - 1] = t;
        }
    }
    if (!in.face_scan.valid()) return fail(status::invalid_argument, "run_inputs::face_scan has a parameter out of range");
    m_face_scan = in.face_scan;
    rng root(in.seed);
    for (std::size_t a = 0; a < m_n; ++a) {
      m_scan[a].reset(in.face_scan, root.fork(stream_id::face_scan + a).next_u64());
      m_features[a].reset();
      m_tracker[a].reset();
      m_tracker[a].set_sentences(m_sentences[a].view());
      m_aversion[a].reset(root.fork(stream_id::aversion + a).next_u64());
      if constexpr (k_rhythm_feeds_ahead)
        m_rhythm[a].reset(root.fork(stream_id::rhythm + a).next_u64());
      else
        m_rhythm[a].reset();
      m_delay[a].clear();
      m_partner[a] = m_scene.default_partner(a);
      m_nods[a].reset(root.fork(stream_id::backchannel + a).next_u64(), 100.0, m_backchannel[a].params);
    }
    if (status s = m_planner.reset(m_scene, m_tags.view(), root.fork(stream_id::planner).next_u64()); !ok(s))
      return fail(s, "the planner slot refused the scene or the tags");
    for (std::size_t a = 0; a < m_n; ++a)
      if (status s = m_animator[a].reset(m_scene.agent_at(a, 0.0), a, m_tags.view(), root.fork(stream_id::animator + a).next_u64()); !ok(s))
        return fail(s, "the animator slot of agent ", a, " refused its agent or the tags");
    m_samples = 0;
    m_pushed = 0;
    m_ticks = 0;
    m_feature_ticks = 0;
    m_next_frame = 0;
    m_have_prev = false;
    m_finished = false;
    for (std::size_t a = 0; a < k_max_agents; ++a) m_pending_valid[a] = false;
    m_ready = true;
    return status::ok;
  }

  /// The slot objects (per agent; one planner for all). Slots keep their run-time parameters
  /// in public members read by reset(): set them here before init(), which resets every slot
  /// and keeps them (e.g. animator_slot(a).params, animator_slot(a).head_ik().weights).
  features_type& features_slot(std::size_t a) noexcept { return m_features[a]; }
  aversion_type& aversion_slot(std::size_t a) noexcept { return m_aversion[a]; }
  planner_type& planner_slot() noexcept { return m_planner; }
  animator_type& animator_slot(std::size_t a) noexcept { return m_animator[a]; }
  rhythm_type& rhythm_slot(std::size_t a) noexcept { return m_rhythm[a]; }
  /// The listener-backchannel layer of agent a (listener nods; see the top of this file).
  listener_backchannel& backchannel(std::size_t a) noexcept { return m_backchannel[a]; }

  std::size_t agent_count() const noexcept { return m_n; }
  /// What the last failing init()/run()/process()/finish() found wrong, in words (e.g.
  /// "run(): expected 1 mixed track (run_inputs::mode is mixed), got 2"); "" after success.
  const char* problem() const noexcept { return m_problem.c_str(); }
  double fps() const noexcept { return m_fps; }
  const scene_type& scene() const noexcept { return m_scene; }
  /// Number of output frames for a stream of n samples: ceil(n * fps / 16000).
  std::size_t frame_count(std::size_t n_samples) const noexcept {
    return static_cast<std::size_t>(std::ceil(static_cast<double>(n_samples) * m_fps / k_sample_rate));
  }
  /// Largest number of frames one process() call over n samples can return (size `out` to
  /// this times agent_count()).
  std::size_t max_frames(std::size_t n_samples) const noexcept {
    // A call completes at most n/160 + 1 ticks; each releases the frames of one tick
    // interval (at most fps/100 + 1).
    const double ticks = static_cast<double>(n_samples / k_hop_samples + 2);
    return static_cast<std::size_t>(std::ceil(ticks * m_fps / 100.0)) + 1;
  }
  /// Samples pushed so far.
  std::size_t samples() const noexcept { return m_samples; }

  /// Adds a word of agent `a` while streaming (in start order). It influences ticks decided
  /// after it arrives: give it at least k_latency_samples before its end for full effect.
  status push_word(std::size_t a, const timed_word& w) noexcept {
    if (!m_ready) return status::not_initialized;
    if (a >= m_n) return status::invalid_argument;
    if (!std::isfinite(w.start_s) || !std::isfinite(w.end_s)) return status::non_finite;
    if (w.end_s < w.start_s || (m_words[a].size && w.start_s < m_words[a].data[m_words[a].size - 1].start_s))
      return status::out_of_range;
    if (m_words[a].size >= m_words[a].capacity) return status::capacity_exceeded;
    add_word(a, w);
    m_tracker[a].set_sentences(m_sentences[a].view());
    return status::ok;
  }
  /// Adds a script tag while streaming (a TTS engine that knows its text before its audio).
  /// It reaches the planner (gaze tags: avert-*, no-aversion, aversion, look-at) and the
  /// animator (gestures) of every agent.
  ///
  /// Rule: a tag is accepted iff t.start_s >= next_tag_time_s(), the time of the first tick
  /// not decided yet (with 5 ms of slack for rounding, so a start written as a decimal is
  /// never refused over its last bit: precisely, iff start_s >= next_tag_time_s() - 0.005,
  /// which is still after the last decided tick). An accepted tag takes effect exactly as if
  /// it had been given to init() after init's tags, in push order: the stream's frames are
  /// bit-identical to an offline run whose run_inputs::tags are init's tags followed by the
  /// pushed ones. A tag that starts earlier (some of its frames are already decided) is
  /// REJECTED with status::out_of_range and changes nothing; to apply the rest of it, push a
  /// copy with start_s = next_tag_time_s(). The decided ticks trail the audio by the latency
  /// (16000 * next_tag_time_s() <= samples() - k_latency_samples + 2 * 160), so a tag is
  /// always on time when pushed while
  ///   samples() <= 16000 * start_s + k_latency_samples - 2 * 160
  /// i.e. up to about 1.28 s of audio after its start with default_config, and in
  /// particular whenever it is pushed before the audio reaches its start (tests/pipeline
  /// pushes tags at that last moment and compares with the offline run).
  /// Other statuses (nothing changed): not_initialized; invalid_argument after finish() or
  /// for a bad agent/target; out_of_range for end_s < start_s or a bad hotspot; non_finite;
  /// capacity_exceeded when run_inputs::stream_tag_capacity tags have been pushed, or when
  /// the agent's animator queue of pending gestures is full (64 with s3_animator);
  /// unsupported when the planner or animator slot has no append_tags() hook. noexcept, no
  /// allocation (the store is sized at init()).
  status push_tag(const tag_span& t) noexcept {
    if (!m_ready) return status::not_initialized;
    if (m_finished) return status::invalid_argument;
    if (status s = check_tag(t); !ok(s)) return s;
    // What the planner's set_tags() checks for every kind, so the planner cannot refuse it.
    if (t.end_s < t.start_s) return status::out_of_range;
    if (t.target_hotspot >= static_cast<int>(m_scene.hotspots.size()) || t.target_agent >= static_cast<int>(m_n))
      return status::out_of_range;
    if (!(t.start_s >= (static_cast<double>(m_ticks) - 0.5) * k_tick_s)) return status::out_of_range;
    if constexpr (!detail::takes_stream_tags<planner_type>::value || !detail::takes_stream_tags<animator_type>::value) {
      return status::unsupported;
    } else {
      if (!m_tags.push(t)) return status::capacity_exceeded;
      const span<const tag_span> all = m_tags.view();
      const std::size_t first = all.size() - 1;
      // The tag's own agent first: the only slot allowed to refuse (e.g. its gesture queue is
      // full); then nothing else has seen the tag and it is dropped.
      const std::size_t own = static_cast<std::size_t>(t.agent);
      if (status s = m_animator[own].append_tags(all, first); !ok(s)) {
        --m_tags.size;
        return s;
      }
      for (std::size_t a = 0; a < m_n; ++a)
        if (a != own) (void)m_animator[a].append_tags(all, first);
      (void)m_planner.append_tags(all, first);
      return status::ok;
    }
  }
  /// Earliest start time push_tag() accepts: the time of the first undecided tick,
  /// (decided ticks) * 10 ms. Grows as the audio is consumed.
  double next_tag_time_s() const noexcept { return static_cast<double>(m_ticks) * k_tick_s; }

  /// A scene that changes while live: agent `a` stands at `position` (eye midpoint, world
  /// metres) facing `facing` (world direction, not zero; stored as given) at stream time t_s. Appends a key
  /// to the agent's keys in the pipeline's scene (scene().agent_keys[a]), so the planner and
  /// the animator see exactly what the same key given in the scene at init() gives: position
  /// interpolated linearly from the previous key, facing by normalised linear interpolation.
  ///
  /// Rule (as push_tag): t_s >= next_scene_time_s() - 0.005 (not before an undecided tick)
  /// and t_s >= the agent's last key. When the previous key (or, for an agent without keys,
  /// its static pose, always) lies before the last decided tick, a copy of it is first added
  /// at that tick's time (the decided past keeps the pose it was decided with; the agent moves
  /// from there). So keys pushed while the decided ticks are still at or before the previous key -
  /// with default_config, any key pushed before the audio reaches the previous key's time +
  /// ~1.3 s - give frames bit-identical to an init() whose scene holds the same keys.
  /// Keys no longer needed (before the last key at or before the next tick) are dropped, so
  /// the capacity (Config::max_hotspot_keys) bounds the keys pending in the future only.
  /// Statuses (nothing changed on error): not_initialized; invalid_argument (unknown agent,
  /// zero facing, or after finish()); non_finite; out_of_range (time going backwards);
  /// capacity_exceeded (the key list is full). noexcept, no allocation.
  status set_agent_pose(std::size_t a, double t_s, const vec3& position, const vec3& facing) noexcept {
    if (!m_ready) return status::not_initialized;
    if (m_finished || a >= m_n) return status::invalid_argument;
    if (!std::isfinite(t_s) || !position.allFinite() || !facing.allFinite()) return status::non_finite;
    const float fn = facing.norm();
    if (!(fn > 1e-6f)) return status::invalid_argument;
    auto& keys = m_scene.agent_keys[a];
    if (!on_time(t_s) || (!keys.empty() && t_s < keys.back().t_s)) return status::out_of_range;
    gaze::agent_key k;
    k.t_s = t_s;
    k.position = position;
    k.facing = facing;  // as given (agent_at and the rig use its direction)
    gaze::agent_key hold;
    if (keys.empty()) {
      hold.position = m_scene.agents[a].position;
      hold.facing = m_scene.agents[a].facing;
    } else {
      compact(keys);
      hold = keys.back();
    }
    // The static pose of an agent without keys is held up to now (or to t_s, before the
    // stream's first tick), so the decided past - and what init() set up - keep it.
    const bool need_hold = keys.empty() || (m_ticks > 0 && hold.t_s < hold_time());
    if (keys.size() + (need_hold ? 2 : 1) > keys.capacity()) return status::capacity_exceeded;
    if (need_hold) {
      hold.t_s = hold_time() < t_s ? hold_time() : t_s;
      keys.push_back(hold);
    }
    keys.push_back(k);
    return status::ok;
  }
  /// Hotspot `h` is at `position` with `salience` at stream time t_s (the user's camera, a
  /// thrown ball): appends a key to scene().hotspots[h].keys, with the rule, the hold copy,
  /// the dropping of old keys and the statuses of set_agent_pose (invalid_argument: unknown
  /// hotspot; out_of_range also for a salience above 1). `position` null or a negative
  /// salience repeat the previous key's value.
  status set_hotspot(std::size_t h, double t_s, const vec3* position, float salience) noexcept {
    if (!m_ready) return status::not_initialized;
    if (m_finished || h >= m_scene.hotspots.size()) return status::invalid_argument;
    if (!std::isfinite(t_s) || (position && !position->allFinite()) || !std::isfinite(salience)) return status::non_finite;
    if (salience > 1.0f) return status::out_of_range;
    auto& keys = m_scene.hotspots[h].keys;  // never empty (scene::validate)
    if (!on_time(t_s) || t_s < keys.back().t_s) return status::out_of_range;
    compact(keys);
    gaze::hotspot_key hold = keys.back();
    gaze::hotspot_key k;
    k.t_s = t_s;
    k.position = position ? *position : hold.position;
    k.salience = salience >= 0.0f ? salience : hold.salience;
    const bool need_hold = m_ticks > 0 && hold.t_s < hold_time();  // then hold_time() < t_s
    if (keys.size() + (need_hold ? 2 : 1) > keys.capacity()) return status::capacity_exceeded;
    if (need_hold) {
      hold.t_s = hold_time();
      keys.push_back(hold);
    }
    keys.push_back(k);
    return status::ok;
  }
  /// Earliest key time set_agent_pose()/set_hotspot() accept (= next_tag_time_s()).
  double next_scene_time_s() const noexcept { return next_tag_time_s(); }

  /// Streaming: consumes n samples of every track (blocks[a] has n samples; mixed mode: one
  /// block) and writes the frames that became final into `out` (frame-major,
  /// agent_count() entries per frame). `out` must hold max_frames(n) * agent_count() entries,
  /// else capacity_exceeded is returned before anything is consumed. noexcept, no allocation.
  process_result process(span<const span<const float>> blocks, span<agent_frame> out) noexcept {
    if (!m_ready) return {fail(status::not_initialized, "process() before a successful init()"), 0};
    if (m_finished) return {fail(status::invalid_argument, "process() after finish(): call init() to start again"), 0};
    if (status s = check_tracks(blocks, "process()"); !ok(s)) return {s, 0};
    const std::size_t n = blocks[0].size();
    if (out.size() < max_frames(n) * m_n)
      return {fail(status::capacity_exceeded, "process(): out holds ", out.size(), " agent frames, max_frames(n) * agent_count() = ", max_frames(n) * m_n), 0};
    return consume(blocks, out);
  }

  /// Ends the stream: pads with silence until every frame of the stream is final and writes
  /// the rest into `out` (which must hold frames_left() * agent_count() entries). After
  /// finish(), call init() to start a new stream.
  process_result finish(span<agent_frame> out) noexcept {
    if (!m_ready) return {fail(status::not_initialized, "finish() before a successful init()"), 0};
    if (m_finished) return {status::ok, 0};
    const std::size_t total = frame_count(m_samples);
    if (out.size() < frames_left() * m_n)
      return {fail(status::capacity_exceeded, "finish(): out holds ", out.size(), " agent frames, frames_left() * agent_count() = ", frames_left() * m_n), 0};
    begin_output(out, total);
    static constexpr float zeros[k_hop_samples] = {};
    span<const float> zb[k_max_agents];
    const std::size_t tracks = m_mode == audio_mode::mixed ? 1 : m_n;
    // Bounded: the slots' lookahead is at most k_latency_samples, so this many hops of
    // silence complete every frame (the guard only protects against a broken slot).
    std::size_t guard = k_latency_samples / k_hop_samples + 4;
    while (m_next_frame < total && !m_overflow && guard-- > 0) {
      const std::size_t to_hop = k_hop_samples - (m_pushed % k_hop_samples);
      for (std::size_t a = 0; a < tracks; ++a) zb[a] = span<const float>(zeros, to_hop);
      feed(span<const span<const float>>(zb, tracks), 0, to_hop, false);
    }
    m_finished = true;
    if (m_next_frame < total) m_overflow = true;
    process_result r = end_output();
    if (m_next_frame < total) r.st = status::internal;
    return r;
  }

  /// Frames of the stream so far that have not been returned yet.
  std::size_t frames_left() const noexcept { return frame_count(m_samples) - m_next_frame; }

  /// Offline: the whole tracks (equal length; mixed mode: one track) into `out`, which must
  /// hold frame_count(n) * agent_count() entries. Identical to process() over any split of
  /// the same tracks followed by finish(). noexcept, no allocation.
  process_result run(span<const span<const float>> tracks, span<agent_frame> out) noexcept {
    if (!m_ready) return {fail(status::not_initialized, "run() before a successful init()"), 0};
    if (m_finished || m_samples != 0)
      return {fail(status::invalid_argument, "run() on a pipeline that has already consumed audio: call init() first"), 0};
    if (status s = check_tracks(tracks, "run()"); !ok(s)) return {s, 0};
    const std::size_t n = tracks[0].size();
    if (out.size() < frame_count(n) * m_n)
      return {fail(status::capacity_exceeded, "run(): out holds ", out.size(), " agent frames, frame_count(n) * agent_count() = ", frame_count(n) * m_n), 0};
    // A stream never emits frame k before it has audio past k / fps, so the whole output
    // fits in frame_count(n) frames at every step.
    process_result a = consume(tracks, out);
    if (!ok(a.st)) return a;
    process_result b = finish(out.subspan(a.frames * m_n, out.size() - a.frames * m_n));
    return {b.st, a.frames + b.frames};
  }

 private:
  template <class T>
  struct store {
    T* data = nullptr;
    std::size_t size = 0, capacity = 0;
    bool allocate(allocator& a, std::size_t cap) noexcept {
      size = 0;
      capacity = cap;
      if (cap == 0) return true;
      data = static_cast<T*>(a.allocate(cap * sizeof(T), alignof(T)));
      return data != nullptr;
    }
    void free(allocator& a) noexcept {
      if (data) a.deallocate(data, capacity * sizeof(T), alignof(T));
      data = nullptr;
      size = capacity = 0;
    }
    bool push(const T& v) noexcept {
      if (size >= capacity) return false;
      data[size++] = v;
      return true;
    }
    span<const T> view() const noexcept { return span<const T>(data, size); }
  };

  struct tick_out {
    agent_frame f[k_max_agents];
  };

  bool on_time(double t_s) const noexcept { return t_s >= (static_cast<double>(m_ticks) - 0.5) * k_tick_s; }
  // Time of the last decided tick (0 before any): the key a late update holds until.
  double hold_time() const noexcept { return m_ticks > 0 ? static_cast<double>(m_ticks - 1) * k_tick_s : 0.0; }
  // Drops the keys no tick still to decide can reach: all before the last key earlier than
  // the next tick's time (interpolation at t >= that time is unchanged, scene::locate_key).
  template <class Keys>
  void compact(Keys& keys) const noexcept {
    const double t_next = static_cast<double>(m_ticks) * k_tick_s;
    std::size_t drop = 0;
    while (drop + 1 < keys.size() && keys[drop + 1].t_s < t_next) ++drop;
    if (drop == 0) return;
    for (std::size_t i = drop; i < keys.size(); ++i) keys[i - drop] = keys[i];
    for (std::size_t i = 0; i < drop; ++i) keys.pop_back();
  }

  status check_tag(const tag_span& t) const noexcept {
    if (!std::isfinite(t.start_s) || !std::isfinite(t.end_s)) return status::non_finite;
    if (t.agent < 0 || static_cast<std::size_t>(t.agent) >= m_n) return status::invalid_argument;
    const bool point = t.kind == tag_kind::nod || t.kind == tag_kind::shake;
    if (!point && t.end_s < t.start_s) return status::out_of_range;
    if (t.kind == tag_kind::look_at) {
      if (t.target_hotspot >= 0 && static_cast<std::size_t>(t.target_hotspot) >= m_scene.hotspots.size()) return status::out_of_range;
      if (t.target_agent >= 0 && static_cast<std::size_t>(t.target_agent) >= m_n) return status::out_of_range;
      if (t.target_hotspot < 0 && t.target_agent < 0) return status::invalid_argument;
    }
    return status::ok;
  }

  template <class... Parts>
  status fail(status s, const Parts&... parts) noexcept {
    m_problem.clear();
    (void)(m_problem << ... << parts);
    return s;
  }
  status check_tracks(span<const span<const float>> tracks, const char* call) noexcept {
    const bool mixed = m_mode == audio_mode::mixed;
    const std::size_t nt = mixed ? 1 : m_n;
    if (tracks.size() != nt) {
      if (mixed)
        return fail(status::invalid_argument, call, ": expected 1 mixed track (run_inputs::mode is mixed), got ", tracks.size());
      return fail(status::invalid_argument, call, ": expected ", nt, " tracks, one per agent (run_inputs::mode is per_agent), got ",
                  tracks.size(), tracks.size() == 1 ? " (a mix needs in.mode = audio_mode::mixed and in.speech)" : "");
    }
    for (std::size_t a = 0; a < nt; ++a)
      if (tracks[a].size() != tracks[0].size())
        return fail(status::invalid_argument, call, ": track ", a, " has ", tracks[a].size(), " samples, track 0 has ",
                    tracks[0].size(), " (tracks must have equal lengths)");
    return status::ok;
  }

  void release() noexcept {
    if (!m_alloc) return;
    for (std::size_t a = 0; a < k_max_agents; ++a) {
      m_words[a].free(*m_alloc);
      m_sentences[a].free(*m_alloc);
    }
    m_tags.free(*m_alloc);
    m_speech.free(*m_alloc);
  }

  // Pushes `take` samples (not crossing a hop boundary) of every track into the extractors,
  // then runs the ticks whose feature frames are complete.
  void feed(span<const span<const float>> blocks, std::size_t off, std::size_t take, bool real) noexcept {
    if (m_mode == audio_mode::per_agent) {
      for (std::size_t a = 0; a < m_n; ++a) m_features[a].push(blocks[a].data() + off, take);
    } else {
      float gated[k_hop_samples];
      for (std::size_t a = 0; a < m_n; ++a) {
        for (std::size_t i = 0; i < take; ++i) {
          const double t = static_cast<double>(m_pushed + i) / k_sample_rate;
          gated[i] = speaking_in_spans(a, t) ? blocks[0][off + i] : 0.f;
        }
        m_features[a].push(gated, take);
      }
    }
    m_pushed += take;
    if (real) m_samples += take;
    for (;;) {
      bool all = true;
      for (std::size_t a = 0; a < m_n; ++a)
        if (!m_pending_valid[a]) m_pending_valid[a] = m_features[a].pull(m_pending[a]);
      for (std::size_t a = 0; a < m_n; ++a) all = all && m_pending_valid[a];
      if (!all) break;
      feature_tick();
      for (std::size_t a = 0; a < m_n; ++a) m_pending_valid[a] = false;
    }
  }

  bool speaking_in_spans(std::size_t a, double t) const noexcept {
    // Spans are sorted by start; the scan stops at the first start after t.
    for (std::size_t i = 0; i < m_speech.size; ++i) {
      const speech_span& s = m_speech.data[i];
      if (s.start_s > t) break;
      if (s.agent == a && t < s.end_s) return true;
    }
    return false;
  }

  // Words -> sentence intervals for the turn-timing slot (a sentence runs from its first
  // word's start to the end of the word that ends it).
  void add_word(std::size_t a, const timed_word& w) noexcept {
    (void)m_words[a].push(w);
    if (m_sentence_open[a] < 0.0) m_sentence_open[a] = w.start_s;
    if (w.ends_sentence) {
      (void)m_sentences[a].push(gaze::interval{m_sentence_open[a], w.end_s});
      m_sentence_open[a] = -1.0;
    }
  }

  // Stage 1, per feature frame of every agent: speaking flags into the turn trackers, the
  // frame into the delay line. Stage 2 runs when the trackers release a tick.
  void feature_tick() noexcept {
    const double t = static_cast<double>(m_feature_ticks) * k_tick_s;
    bool speaking[k_max_agents] = {};
    for (std::size_t a = 0; a < m_n; ++a) {
      speaking[a] = m_mode == audio_mode::mixed ? speaking_in_spans(a, t) : m_pending[a].speech;
      m_pending[a].speech = speaking[a];
      (void)m_delay[a].push(m_pending[a]);
      if constexpr (k_rhythm_feeds_ahead) m_rhythm[a].push_ahead(m_pending[a]);
    }
    ++m_feature_ticks;
    bool released = true;
    for (std::size_t a = 0; a < m_n; ++a) {
      // The partner flag: any other agent speaking (two agents: the other one).
      bool other = false;
      for (std::size_t b = 0; b < m_n; ++b) other = other || (b != a && speaking[b]);
      released = m_tracker[a].push(speaking[a], other, m_timing[a]) && released;
    }
    if (released) decide_tick();
  }

  // Stage 2: tick m_ticks (its features are the delay lines' fronts, its turn timing in
  // m_timing): aversion policy -> planner -> rhythm, gestures, blinks -> IK -> frames.
  void decide_tick() noexcept {
    const double t = static_cast<double>(m_ticks) * k_tick_s;
    planner_input<k_max_agents> pin;
    pin.t_s = t;
    pin.n_agents = m_n;
    alignas(64) float x[gaze::k_aversion_feature_count];
    for (std::size_t a = 0; a < m_n; ++a) {
      const int partner = m_partner[a];
      const std::size_t pa = partner >= 0 ? static_cast<std::size_t>(partner) : a;
      gaze::assemble_aversion_features(m_delay[a].front(), m_delay[pa].front(), m_timing[a], x);
      pin.p_avert[a] = m_aversion[a](x);
      pin.speaking[a] = m_timing[a].own_speaking;
    }
    gaze_decision dec[k_max_agents];
    m_planner.step(pin, dec);
    // The agents posed at t, once per tick (face scanning and the animators use them).
    for (std::size_t a = 0; a < m_n; ++a) m_posed[a] = m_scene.agent_at(a, t);
    // Face scanning (gaze/face_scan.hpp, run_inputs::face_scan, on by default): in focus on an
    // agent, the fixations move about its face; each new fixation is a small gaze shift.
    for (std::size_t a = 0; a < m_n; ++a) {
      const int tg = dec[a].target;
      if (m_face_scan.enabled && dec[a].state == 0 && tg >= 0 && static_cast<std::size_t>(tg) < m_n &&
          static_cast<std::size_t>(tg) != a) {
        bool fresh = false;
        dec[a].look_at = m_scan[a].step(t, m_posed[a], m_posed[static_cast<std::size_t>(tg)], tg,
                                        pin.speaking[a], dec[a].shift, fresh);
        dec[a].shift = dec[a].shift || fresh;
      } else {
        m_scan[a].idle();
      }
    }
    tick_out& cur = m_cur;
    for (std::size_t a = 0; a < m_n; ++a) {
      if (dec[a].partner >= 0) m_partner[a] = dec[a].partner;
      const feature_frame& ff = m_delay[a].front();
      animator_input ain;
      ain.t_s = t;
      ain.decision = dec[a];
      ain.agent = &m_posed[a];
      m_rhythm[a].step(ff, ain.head_offset);
      if (m_backchannel[a].enabled)
        ain.head_offset += ik::head_angles_cast<float>(m_nods[a].step(m_timing[a].own_speaking, m_timing[a].partner_speaking));
      agent_pose pose;
      m_animator[a].step(ain, pose);
      const float blink = pose.blink;
      agent_frame& f = cur.f[a];
      f.head[0] = pose.head[0];
      f.head[1] = pose.head[1];
      f.head[2] = pose.head[2];
      f.eye_left[0] = pose.eye_left[0];
      f.eye_left[1] = pose.eye_left[1];
      f.eye_right[0] = pose.eye_right[0];
      f.eye_right[1] = pose.eye_right[1];
      f.look_at[0] = dec[a].look_at.x();
      f.look_at[1] = dec[a].look_at.y();
      f.look_at[2] = dec[a].look_at.z();
      f.state = dec[a].state;
      f.p_avert = pin.p_avert[a];
      f.blink = blink;
      f.target = dec[a].target;
      f.speech = m_timing[a].own_speaking ? 1.f : 0.f;
      set_lids(f);
    }
    for (std::size_t a = 0; a < m_n; ++a) (void)m_delay[a].pop();
    ++m_ticks;
    emit_frames();
  }

  process_result consume(span<const span<const float>> blocks, span<agent_frame> out) noexcept {
    begin_output(out, static_cast<std::size_t>(-1));
    const std::size_t n = blocks[0].size();
    std::size_t off = 0;
    while (off < n && !m_overflow) {
      const std::size_t to_hop = k_hop_samples - (m_pushed % k_hop_samples);
      const std::size_t take = to_hop < n - off ? to_hop : n - off;
      feed(blocks, off, take, true);
      off += take;
    }
    return end_output();
  }
  void begin_output(span<agent_frame> out, std::size_t limit) noexcept {
    m_out = out;
    m_out_frames = 0;
    m_out_limit = limit;
    m_overflow = false;
  }
  process_result end_output() noexcept {
    process_result r{m_overflow ? status::capacity_exceeded : status::ok, m_out_frames};
    m_out = span<agent_frame>();
    return r;
  }

  // After tick m_ticks-1 (m_cur) is computed: emits every frame k with
  // floor(100 k / fps) <= m_ticks - 2, interpolated between m_prev and m_cur.
  void emit_frames() noexcept {
    if (!m_have_prev) {
      m_prev = m_cur;
      m_have_prev = true;
      return;
    }
    const double j0 = static_cast<double>(m_ticks - 2);
    while (m_next_frame < m_out_limit) {
      const double x = static_cast<double>(m_next_frame) * 100.0 / m_fps;
      const double fl = std::floor(x);
      if (fl > j0) break;
      if ((m_out_frames + 1) * m_n > m_out.size()) {
        m_overflow = true;
        break;
      }
      const float w = static_cast<float>(x - fl);
      agent_frame* dst = m_out.data() + m_out_frames * m_n;
      for (std::size_t a = 0; a < m_n; ++a) dst[a] = lerp(m_prev.f[a], m_cur.f[a], w);
      ++m_out_frames;
      ++m_next_frame;
    }
    m_prev = m_cur;
  }

  static agent_frame lerp(const agent_frame& a, const agent_frame& b, float w) noexcept {
    agent_frame f = w < 0.5f ? a : b;
    auto l = [w](float x, float y) { return w == 0.f ? x : x + (y - x) * w; };
    for (int i = 0; i < 3; ++i) f.head[i] = l(a.head[i], b.head[i]);
    for (int i = 0; i < 2; ++i) {
      f.eye_left[i] = l(a.eye_left[i], b.eye_left[i]);
      f.eye_right[i] = l(a.eye_right[i], b.eye_right[i]);
    }
    for (int i = 0; i < 3; ++i) f.look_at[i] = l(a.look_at[i], b.look_at[i]);
    f.p_avert = l(a.p_avert, b.p_avert);
    f.blink = l(a.blink, b.blink);
    set_lids(f);  // the lid law of the emitted frame's own pitch and blink (not interpolated)
    return f;
  }

  scene_type m_scene;
  std::size_t m_n = 0;
  double m_fps = 30.0;
  audio_mode m_mode = audio_mode::per_agent;
  detail::problem_text m_problem;
  allocator* m_alloc = nullptr;
  bool m_ready = false, m_finished = false;
  store<timed_word> m_words[k_max_agents];
  store<gaze::interval> m_sentences[k_max_agents];
  double m_sentence_open[k_max_agents] = {};
  store<tag_span> m_tags;
  store<speech_span> m_speech;

  features_type m_features[k_max_agents];
  feature_frame m_pending[k_max_agents] = {};
  bool m_pending_valid[k_max_agents] = {};
  ring_buffer<feature_frame, k_delay_ticks> m_delay[k_max_agents];
  turn_tracker_type m_tracker[k_max_agents];
  gaze::turn_timing m_timing[k_max_agents];
  int m_partner[k_max_agents] = {};
  aversion_type m_aversion[k_max_agents];
  planner_type m_planner;
  animator_type m_animator[k_max_agents];
  gaze::face_scanner m_scan[k_max_agents];
  gaze::agent m_posed[k_max_agents];  ///< the agents posed at the current tick's time
  gaze::face_scan_params m_face_scan{};
  rhythm_type m_rhythm[k_max_agents];
  listener_backchannel m_backchannel[k_max_agents];
  motion::listener_nods m_nods[k_max_agents];

  std::size_t m_samples = 0;  ///< real samples pushed
  std::size_t m_pushed = 0;   ///< samples pushed including finish()'s padding
  std::size_t m_ticks = 0;          ///< decided ticks
  std::size_t m_feature_ticks = 0;  ///< feature frames of every agent received
  std::size_t m_next_frame = 0;
  tick_out m_prev{}, m_cur{};
  bool m_have_prev = false;
  span<agent_frame> m_out;
  std::size_t m_out_frames = 0, m_out_limit = 0;
  bool m_overflow = false;
};

}  // namespace s3gaze::pipeline
