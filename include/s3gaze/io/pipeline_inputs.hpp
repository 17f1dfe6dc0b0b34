// SPDX-License-Identifier: MIT
// io/pipeline_inputs.hpp: loads a scene file and everything it points to (per-agent WAVs or a
// mixed WAV + RTTM, Whisper transcripts, the tagged script) into pipeline inputs, runs the
// pipeline offline or streamed, and turns its frames into an io::animation for the exporters.
//
//   auto anim = s3gaze::io::animate("scene.json");  // one call: load, run, animation
//   if (!anim) die(anim.err().message());            // "FILE: PLACE: PROBLEM"
//   s3gaze::io::write_animation(*anim, "out.glb");
// or, in steps:
//   auto job = s3gaze::io::load_pipeline_job<s3gaze::pipeline::pipeline<>>("scene.json");
//   auto anim = s3gaze::io::animate(*job, {});       // offline; opt.stream_block > 0 streams
// A scene already parsed (io::parse_scene of JSON text, e.g. the C API's
// s3gaze_session_from_json) loads its media with the same rules:
//   auto job = s3gaze::io::load_pipeline_job<P>(std::move(*scene_file), opt);
//
// Input rules (README, "Inputs"):
//  - Per-agent mode: every agent has `audio`. Mixed mode: the scene has `mix` and `rttm`, and
//    agents name their RTTM label in `rttm_speaker`; an RTTM speaker that no agent names is
//    an error (line of the RTTM). An agent with neither audio nor a mix is an error.
//  - Audio (WAV; FLAC, MP3, Ogg Vorbis, Opus with libsndfile) at any rate is resampled to 16 kHz
//    (io::read_audio_16k); an agent's `channel` picks one channel of its file.
//  - Tracks of different lengths are an ERROR by default (names both files and lengths);
//    with `pad_tracks` shorter tracks are padded with silence to the longest.
//  - Transcripts give timed words; the script's tags are aligned to them (io::align_script),
//    or, for an agent without a transcript, to its voice activity: its RTTM spans (mixed
//    mode) or the front end's VAD over its own track (per-agent mode,
//    io::voice_activity_segments).
//  - fps: options.fps if > 0, else the scene's `fps`, else 30.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "../pipeline/pipeline.hpp"
#include "animation.hpp"
#include "audio_file.hpp"
#include "error.hpp"
#include "file.hpp"
#include "rttm.hpp"
#include "scene.hpp"
#include "script.hpp"
#include "wav.hpp"
#include "whisper.hpp"

namespace s3gaze::io {

struct pipeline_load_options {
  bool pad_tracks = false;  ///< pad shorter audio tracks with silence instead of failing
  bool strict = false;      ///< a warning (pipeline_job::warnings) is an error: the first one is returned
  /// Leave the audio on disk: check and measure every track (pipeline_job::sources) but read
  /// none into `tracks`; io::animate_to_file (io/animate_stream.hpp) then reads it in blocks.
  bool stream_audio = false;
  /// A scene that names no media at all (no agent has `audio`, the scene has no `mix`) loads
  /// with no tracks instead of failing: the caller gives the audio later (pushed or passed).
  bool allow_no_media = false;
  /// How the message for tracks of different lengths says to pad them (the caller's switch).
  std::string pad_hint = "--pad pads shorter tracks with silence";
};

/// An audio track of a job: the file, the channel picked (-1: all averaged), its 16 kHz length.
struct track_source {
  std::string path;
  int channel = -1;
  std::size_t samples = 0;
};

/// Script words of an agent of which fewer than this share align to its transcript draw a
/// warning (the script and the transcript are probably not the same text).
inline constexpr double k_script_match_warning_share = 0.5;
/// Agents whose positions (eye midpoints) are closer than this draw a warning, metres.
inline constexpr double k_agent_distance_warning_m = 0.2;

struct animate_options {
  double fps = 0.0;              ///< > 0 overrides the scene's fps
  std::uint64_t seed = 1;
  std::size_t stream_block = 0;  ///< 0: offline run(); else process() in blocks of this many samples
  bool face_scan = true;         ///< fixations move about the partner's face in eye contact (gaze/face_scan.hpp)
};

/// Everything a pipeline run needs, loaded and checked.
template <class Pipeline>
struct pipeline_job {
  scene_file<typename Pipeline::scene_type> scene;
  pipeline::audio_mode mode = pipeline::audio_mode::per_agent;
  std::vector<std::vector<float>> tracks;          ///< per agent, or one mixed track
  std::vector<std::string> track_paths;
  std::vector<std::vector<pipeline::timed_word>> words;  ///< per agent
  std::vector<pipeline::tag_span> tags;
  std::vector<pipeline::speech_span> speech;       ///< mixed mode
  std::size_t samples = 0;                         ///< length of every track (16 kHz)
  /// Valid but probably wrong input (the tool prints them on stderr, --strict makes them
  /// errors): script words that align badly with the transcript, an RTTM that is empty, is
  /// not an RTTM or never names an agent's rttm_speaker, agents closer than 0.2 m.
  std::vector<error> warnings;
  /// Where each track comes from (same order as track_paths): file, channel, 16 kHz length.
  /// With pipeline_load_options::stream_audio, `tracks` stays empty and these are read.
  std::vector<track_source> sources;
  /// Not errors, worth a line on stderr (e.g. a WAV read from a pipe: placeholder sizes).
  std::vector<std::string> notes;
};

namespace detail {

inline bool ends_sentence(const std::string& w) {
  std::size_t e = w.size();
  while (e > 0 && (w[e - 1] == ' ' || w[e - 1] == '"' || w[e - 1] == '\'' || w[e - 1] == ')')) --e;
  return e > 0 && (w[e - 1] == '.' || w[e - 1] == '?' || w[e - 1] == '!');
}

inline std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f s", s);
  return b;
}

}  // namespace detail

/// Voice-activity segments of one 16 kHz track of `n` samples, from the pipeline's own audio
/// front end (Pipeline::features_type, the same VAD the pipeline runs): each run of speech
/// frames k0..k1 gives [0.0075 + 0.01 k0, 0.0175 + 0.01 k1) s (the frames' centres +- half a
/// hop). This is what a script is laid on for an agent without a timed transcript
/// (io::align_script). The samples come from `read(float* out, std::size_t max)`, which returns
/// result<std::size_t> (how many it wrote, 0 at the end; samples past the end it gives are
/// silence up to n): a block at a time, so memory does not grow with the track's length.
/// Its error, if any, is returned.
template <class Pipeline, class Read>
result<std::vector<gaze::interval>> voice_activity_segments_read(std::size_t n, Read&& read) {
  using features_t = typename Pipeline::features_type;
  using frame_t = typename features_t::frame_type;
  auto fx = std::make_unique<features_t>();  // large: ring buffers inside
  fx->reset();
  std::vector<gaze::interval> out;
  long run_start = -1, last = -1;
  auto take = [&](const frame_t& f) {
    const long k = static_cast<long>(f.index);
    if (f.speech) {
      if (run_start < 0) run_start = k;
      last = k;
    } else if (run_start >= 0) {
      out.push_back({0.0075 + 0.01 * static_cast<double>(run_start), 0.0175 + 0.01 * static_cast<double>(last)});
      run_start = -1;
    }
  };
  frame_t f;
  const std::size_t frames = n <= 400 ? 1 : 1 + (n - 400 + 159) / 160;
  std::size_t seen = 0;
  // The track in blocks of 160 samples (a frame depends only on the samples, not on how they
  // are split), then silence until every frame of the track has been released.
  float blk[160];
  std::vector<float> buf(8000);
  std::size_t have = 0, at = 0;  // samples in buf, next unread one
  bool ended = false;
  const std::size_t tail = static_cast<std::size_t>(features_t::k_lookahead_samples) + 800;
  for (std::size_t off = 0; off < n + tail && seen < frames; off += 160) {
    const std::size_t m = off < n ? std::min<std::size_t>(160, n - off) : 160;
    for (std::size_t i = 0; i < m; ++i) {
      if (at == have && !ended && off < n) {
        auto r = read(buf.data(), buf.size());
        if (!r) return r.err();
        have = *r;
        at = 0;
        ended = have == 0;
      }
      blk[i] = (off < n && at < have) ? buf[at++] : 0.f;
    }
    fx->push(blk, m);
    while (fx->pull(f))
      if (seen < frames) {
        take(f);
        ++seen;
      }
  }
  if (run_start >= 0)
    out.push_back({0.0075 + 0.01 * static_cast<double>(run_start), 0.0175 + 0.01 * static_cast<double>(last)});
  return out;
}

/// voice_activity_segments_read over a track in memory.
template <class Pipeline>
std::vector<gaze::interval> voice_activity_segments(const std::vector<float>& track) {
  std::size_t at = 0;
  auto r = voice_activity_segments_read<Pipeline>(track.size(), [&](float* out, std::size_t max) -> result<std::size_t> {
    const std::size_t m = std::min(max, track.size() - at);
    std::copy(track.begin() + static_cast<std::ptrdiff_t>(at), track.begin() + static_cast<std::ptrdiff_t>(at + m), out);
    at += m;
    return m;
  });
  return r ? std::move(*r) : std::vector<gaze::interval>{};
}

/// Loads the media of a parsed scene file (see the file comment for the rules); messages name
/// the scene by its path (scene_file::path).
template <class Pipeline>
result<pipeline_job<Pipeline>> load_pipeline_job(scene_file<typename Pipeline::scene_type> scene,
                                                 const pipeline_load_options& opt = {}) {
  using job_t = pipeline_job<Pipeline>;
  job_t job;
  job.scene = std::move(scene);
  const std::string& scene_path = job.scene.path;
  const auto& sc = job.scene.scene;
  const std::size_t n = sc.agents.size();
  auto agent_name = [&](std::size_t a) { return std::string(sc.agents[a].name.c_str()); };
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      const double d = (sc.agents[a].position - sc.agents[b].position).norm();
      if (d < k_agent_distance_warning_m) {
        char m[64];
        std::snprintf(m, sizeof m, "%.3f m", d);
        job.warnings.push_back(make_error(scene_path, "/agents/" + std::to_string(b) + "/position",
                                          "agents '" + agent_name(a) + "' and '" + agent_name(b) + "' are " + m +
                                              " apart (closer than 0.2 m: probably a wrong position)"));
      }
    }
  bool all_audio = true, any_audio = false;
  for (std::size_t a = 0; a < n; ++a) {
    all_audio = all_audio && !job.scene.media[a].audio.empty();
    any_audio = any_audio || !job.scene.media[a].audio.empty();
  }
  // One track: read it (or, streaming, just open and measure it).
  auto add_track = [&](const std::string& path, int channel) -> result<void> {
    wav_options wo;
    wo.channel = channel;
    track_source src{path, channel, 0};
    if (opt.stream_audio) {
      audio_reader_16k r;
      if (auto o = r.open(path, wo); !o) return o.err();
      src.samples = static_cast<std::size_t>(r.samples());
      if (!r.note().empty()) job.notes.push_back(r.note());
    } else {
      auto w = read_audio_16k(path, wo);
      if (!w) return w.err();
      src.samples = w->samples.size();
      if (!w->note.empty()) job.notes.push_back(w->note);
      job.tracks.push_back(std::move(w->samples));
    }
    job.sources.push_back(src);
    job.track_paths.push_back(path);
    return {};
  };
  if (all_audio) {
    job.mode = pipeline::audio_mode::per_agent;
    for (std::size_t a = 0; a < n; ++a)
      if (auto t = add_track(job.scene.media[a].audio, job.scene.media[a].channel); !t) return t.err();
  } else if (!job.scene.mix.empty()) {
    job.mode = pipeline::audio_mode::mixed;
    if (job.scene.rttm.empty())
      return make_error(scene_path, "/rttm", "the scene has a mix but no rttm saying who speaks when");
    if (auto t = add_track(job.scene.mix, -1); !t) return t.err();
    auto rttm = read_rttm(job.scene.rttm);
    if (!rttm) return rttm.err();
    if (rttm->segments.empty() && rttm->other_lines > 0)
      job.warnings.push_back(make_error(job.scene.rttm, "line " + std::to_string(rttm->first_other_line),
                                        "not an RTTM: " + std::to_string(rttm->other_lines) +
                                            " line(s) and no SPEAKER record (SPEAKER file chnl tbeg tdur <NA> <NA> name <NA> <NA>)"));
    else if (rttm->segments.empty())
      job.warnings.push_back(make_error(job.scene.rttm, "", "the RTTM is empty: no one speaks in the mix"));
    else
      for (std::size_t a = 0; a < n; ++a) {
        const std::string& spk = job.scene.media[a].rttm_speaker;
        if (std::find(rttm->speakers.begin(), rttm->speakers.end(), spk) == rttm->speakers.end())
          job.warnings.push_back(make_error(job.scene.rttm, "",
                                            spk.empty() ? "agent '" + agent_name(a) + "' has no rttm_speaker in " + scene_path +
                                                              ": it never speaks"
                                                        : "names no segment of agent '" + agent_name(a) + "' (rttm_speaker '" +
                                                              spk + "' in " + scene_path + "): it never speaks"));
      }
    for (const auto& e : rttm->segments) {
      int agent = -1;
      for (std::size_t a = 0; a < n; ++a)
        if (job.scene.media[a].rttm_speaker == e.speaker) agent = static_cast<int>(a);
      if (agent < 0)
        return make_error(job.scene.rttm, "line " + std::to_string(e.line),
                          "speaker '" + e.speaker + "' is not the rttm_speaker of any agent in " + scene_path);
      job.speech.push_back({static_cast<std::uint8_t>(agent), e.start_s, e.end_s()});
    }
  } else if (any_audio || !opt.allow_no_media) {
    for (std::size_t a = 0; a < n; ++a)
      if (job.scene.media[a].audio.empty())
        return make_error(scene_path, "/agents/" + std::to_string(a),
                          "agent '" + std::string(sc.agents[a].name.c_str()) +
                              "' has no 'audio' and the scene has no 'mix'");
  }
  // Equal lengths (or padding).
  std::size_t longest = 0, li = 0;
  for (std::size_t i = 0; i < job.sources.size(); ++i)
    if (job.sources[i].samples > longest) {
      longest = job.sources[i].samples;
      li = i;
    }
  for (std::size_t i = 0; i < job.sources.size(); ++i) {
    if (job.sources[i].samples == longest) continue;
    if (!opt.pad_tracks)
      return make_error(job.track_paths[i], "",
                        "audio is " + detail::seconds(job.sources[i].samples / 16000.0) + " long but " +
                            job.track_paths[li] + " is " + detail::seconds(longest / 16000.0) +
                            "; agent tracks must have the same length (" + opt.pad_hint + ")");
    if (i < job.tracks.size()) job.tracks[i].resize(longest, 0.f);
  }
  if (longest == 0 && !job.sources.empty()) return make_error(job.track_paths[0], "", "audio has no samples");
  job.samples = longest;

  // The script (parsed before the transcripts: an agent without a transcript needs its
  // voice activity only when the script gives it words).
  result<parsed_script> ps = parsed_script{};
  if (!job.scene.script.empty()) {
    ps = load_script(job.scene.script, sc);
    if (!ps) return ps.err();
  }
  // Transcripts -> timed words.
  job.words.resize(n);
  std::vector<agent_speech> speech(n);
  for (std::size_t a = 0; a < n; ++a) {
    const std::string& tp = job.scene.media[a].transcript;
    if (tp.empty()) {
      // Voice-activity stand-in for script alignment: the RTTM spans (mixed mode), or the
      // front end's VAD over the agent's own track (per-agent mode).
      if (job.mode == pipeline::audio_mode::mixed) {
        for (const auto& s : job.speech)
          if (s.agent == a) speech[a].vad.push_back({s.start_s, s.end_s});
      } else if (a < ps->words.size() && !ps->words[a].empty()) {
        if (a < job.tracks.size()) {
          speech[a].vad = voice_activity_segments<Pipeline>(job.tracks[a]);
        } else {  // streaming from disk (stream_audio): a first pass over the file in blocks
          wav_options wo;
          wo.channel = job.sources[a].channel;
          audio_reader_16k r;
          if (auto o = r.open(job.sources[a].path, wo); !o) return o.err();
          // padded with silence to job.samples, as the in-memory path pads the track
          auto v = voice_activity_segments_read<Pipeline>(
              job.samples, [&](float* out, std::size_t max) { return r.read(out, max); });
          if (!v) return v.err();
          speech[a].vad = std::move(*v);
        }
      }
      continue;
    }
    auto tr = load_whisper(tp);
    if (!tr) return tr.err();
    speech[a] = speech_from_transcript(*tr);
    const auto words = tr->words();
    for (std::size_t i = 0; i < words.size(); ++i) {
      pipeline::timed_word w;
      w.start_s = words[i].start_s;
      w.end_s = words[i].end_s;
      w.ends_sentence = detail::ends_sentence(words[i].text);
      if (!job.words[a].empty() && w.start_s < job.words[a].back().start_s)
        return make_error(tp, "word " + std::to_string(i + 1), "word times go backwards");
      job.words[a].push_back(w);
    }
  }
  // Script -> aligned tags.
  if (!job.scene.script.empty()) {
    std::vector<script_alignment_stats> stats;
    auto tags = align_script(*ps, speech, &stats);
    if (!tags) return tags.err();
    job.tags = std::move(*tags);
    for (std::size_t a = 0; a < stats.size() && a < n; ++a) {
      const auto& st = stats[a];
      if (!st.timed || st.words == 0 ||
          static_cast<double>(st.matched) >= k_script_match_warning_share * static_cast<double>(st.words))
        continue;
      const auto& w = ps->words[a].front();
      job.warnings.push_back(make_error(
          job.scene.script, "line " + std::to_string(w.line) + ", column " + std::to_string(w.column),
          "only " + std::to_string(st.matched) + " of agent '" + agent_name(a) + "''s " + std::to_string(st.words) +
              " script words found a match in its transcript " + job.scene.media[a].transcript +
              " (is it the same text?); the others are spread between them"));
    }
  }
  if (opt.strict && !job.warnings.empty()) {
    error e = job.warnings.front();
    e.problem += " (an error with --strict)";
    return e;
  }
  return job;
}

/// Loads a scene file and its media (see the file comment for the rules).
template <class Pipeline>
result<pipeline_job<Pipeline>> load_pipeline_job(const std::string& scene_path,
                                                 const pipeline_load_options& opt = {}) {
  auto sf = load_scene<typename Pipeline::scene_type>(scene_path);
  if (!sf) return sf.err();
  return load_pipeline_job<Pipeline>(std::move(*sf), opt);
}

/// The animation container (scene placement, hotspot paths, target names) for frame_count
/// frames, with every agent's `frames` still empty (make_animation fills them).
template <class Pipeline>
animation make_animation_shell(const pipeline_job<Pipeline>& job, double fps, std::size_t frame_count,
                               const std::string& output_path = "") {
  namespace fs = std::filesystem;
  const auto& sc = job.scene.scene;
  const std::size_t n = sc.agents.size();
  animation a;
  a.fps = fps;
  a.frame_count = frame_count;
  auto rel = [&](const std::string& p) {
    if (p.empty() || output_path.empty()) return p;
    std::error_code ec;
    const fs::path base = fs::absolute(fs::path(output_path), ec).parent_path();
    const fs::path r = fs::relative(fs::absolute(fs::path(p), ec), base, ec);
    return ec || r.empty() ? p : r.generic_string();
  };
  for (std::size_t i = 0; i < n; ++i) {
    const gaze::agent& g = sc.agents[i];
    agent_track t;
    t.name = g.name.c_str();
    const vec3 pivot = g.head_pivot();
    t.position = {pivot.x(), pivot.y(), pivot.z()};
    const vec3 f = g.forward();
    t.facing_yaw = std::atan2(f.x(), f.z());
    t.eye_left_offset = eye_offset(g.rig, true);
    t.eye_right_offset = eye_offset(g.rig, false);
    if (job.mode == pipeline::audio_mode::per_agent && i < job.track_paths.size()) t.audio = rel(job.track_paths[i]);
    a.agents.push_back(std::move(t));
  }
  if (job.mode == pipeline::audio_mode::mixed && !job.track_paths.empty()) a.audio = rel(job.track_paths[0]);
  for (std::size_t i = 0; i < n; ++i) a.target_names.push_back(sc.agents[i].name.c_str());
  for (std::size_t h = 0; h < sc.hotspots.size(); ++h) {
    hotspot_track ht;
    ht.name = sc.hotspots[h].name.c_str();
    a.target_names.push_back(ht.name);
    if (sc.hotspots[h].keys.size() <= 1) {
      const vec3 p = sc.hotspots[h].position_at(0.0);
      ht.positions.push_back({p.x(), p.y(), p.z()});
    } else {
      for (std::size_t k = 0; k < a.frame_count; ++k) {
        const vec3 p = sc.hotspots[h].position_at(static_cast<double>(k) / fps);
        ht.positions.push_back({p.x(), p.y(), p.z()});
      }
    }
    a.hotspots.push_back(std::move(ht));
  }
  return a;
}

/// Builds the animation container (scene placement, hotspot paths, target names) for frames.
template <class Pipeline>
animation make_animation(const pipeline_job<Pipeline>& job, double fps, const std::vector<agent_frame>& frames,
                         const std::string& output_path = "") {
  const std::size_t n = job.scene.scene.agents.size();
  animation a = make_animation_shell(job, fps, n ? frames.size() / n : 0, output_path);
  for (std::size_t i = 0; i < n; ++i) {
    agent_track& t = a.agents[i];
    t.frames.resize(a.frame_count);
    for (std::size_t k = 0; k < a.frame_count; ++k) t.frames[k] = frames[k * n + i];
  }
  return a;
}

/// The pipeline's run inputs for a loaded job: fps (opt.fps, else the scene's), seed, audio
/// mode, words, tags and speech spans. They view the job's vectors: keep the job alive.
template <class Pipeline>
pipeline::run_inputs make_run_inputs(const pipeline_job<Pipeline>& job, const animate_options& opt) {
  pipeline::run_inputs in;
  in.fps = opt.fps > 0 ? opt.fps : job.scene.fps;
  in.seed = opt.seed;
  in.face_scan.enabled = opt.face_scan;
  in.mode = job.mode;
  for (std::size_t a = 0; a < job.words.size() && a < Pipeline::k_max_agents; ++a) in.words[a] = job.words[a];
  in.tags = job.tags;
  in.speech = job.speech;
  return in;
}

/// Runs the pipeline on a loaded job (offline, or streamed in opt.stream_block samples).
template <class Pipeline>
result<animation> animate(const pipeline_job<Pipeline>& job, const animate_options& opt,
                          const std::string& output_path = "") {
  const pipeline::run_inputs in = make_run_inputs(job, opt);
  const double fps = in.fps;
  // Default-initialised: make_unique<Pipeline>() would zero the whole (large) object first,
  // which init() then overwrites.
  std::unique_ptr<Pipeline> p(new Pipeline);
  const status st = p->init(job.scene.scene, in);
  if (!ok(st))
    return make_error(job.scene.path, "", std::string("pipeline set-up failed: ") + to_string(st) + ": " + p->problem());
  const std::size_t n = p->agent_count();
  const std::size_t nt = job.tracks.size();
  std::vector<agent_frame> frames;
  std::vector<span<const float>> tr(nt);
  if (opt.stream_block == 0) {
    frames.resize(p->frame_count(job.samples) * n);
    for (std::size_t i = 0; i < nt; ++i) tr[i] = span<const float>(job.tracks[i].data(), job.samples);
    const auto r = p->run(span<const span<const float>>(tr.data(), nt), frames);
    if (!ok(r.st)) return make_error(job.scene.path, "", std::string("pipeline failed: ") + to_string(r.st) + ": " + p->problem());
    frames.resize(r.frames * n);
  } else {
    std::vector<agent_frame> buf(p->max_frames(opt.stream_block) * n);
    for (std::size_t off = 0; off < job.samples; off += opt.stream_block) {
      const std::size_t m = std::min(opt.stream_block, job.samples - off);
      for (std::size_t i = 0; i < nt; ++i) tr[i] = span<const float>(job.tracks[i].data() + off, m);
      const auto r = p->process(span<const span<const float>>(tr.data(), nt), buf);
      if (!ok(r.st)) return make_error(job.scene.path, "", std::string("pipeline failed: ") + to_string(r.st) + ": " + p->problem());
      frames.insert(frames.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.frames * n));
    }
    buf.resize(std::max(buf.size(), p->frames_left() * n));
    const auto r = p->finish(buf);
    if (!ok(r.st)) return make_error(job.scene.path, "", std::string("pipeline failed: ") + to_string(r.st) + ": " + p->problem());
    frames.insert(frames.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.frames * n));
  }
  return make_animation(job, fps, frames, output_path);
}

/// The one-call path: loads the scene file and its media, runs the pipeline (offline, or
/// streamed when opt.stream_block > 0) and returns the animation, ready for the exporters
/// (io::write_animation). Errors name the file, the place and the problem.
///   auto anim = s3gaze::io::animate("scene.json");
template <class Pipeline = pipeline::pipeline<>>
result<animation> animate(const std::string& scene_path, const animate_options& opt = {},
                          const pipeline_load_options& load = {}, const std::string& output_path = "") {
  auto job = load_pipeline_job<Pipeline>(scene_path, load);
  if (!job) return job.err();
  return animate(*job, opt, output_path);
}

}  // namespace s3gaze::io
