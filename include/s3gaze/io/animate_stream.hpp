// SPDX-License-Identifier: MIT
// io/animate_stream.hpp: a scene to an animation file with bounded memory: the audio is read
// from disk in blocks (io::audio_reader_16k), the pipeline runs in the streaming mode, and
// the frames go out as they come.
//
//   io::pipeline_load_options lo;  lo.stream_audio = true;       // measure, do not read
//   auto job = io::load_pipeline_job<pipeline::pipeline<>>("scene.json", lo);
//   auto files = io::animate_to_file(*job, {}, "out.csv");        // same bytes as animate +
//                                                                 // write_animation_files
// Memory: CSV rows are written as the frames come (nothing grows with the length); JSON (one
// column per agent) and BVH keep the frames (io::agent_frame, 60 bytes per agent and frame)
// and write the text in pieces of about 1 MB; the other formats build the whole animation
// and encode it in memory as write_animation_files does (glTF needs its arrays whole).
// The output is byte-identical to io::animate() + io::write_animation_files() for every
// format and block size (the pipeline's offline and streaming runs are bit-identical).
#pragma once

#include <algorithm>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "animation.hpp"
#include "audio_file.hpp"
#include "error.hpp"
#include "file.hpp"
#include "pipeline_inputs.hpp"

namespace s3gaze::io {

/// Samples per process() call when animate_options::stream_block is 0.
inline constexpr std::size_t k_animate_block_samples = 16000;

/// Runs the pipeline on `job` and writes `path` in format `f` (from the extension when
/// automatic). Tracks come from job.tracks when they are loaded, else from job.sources (read
/// in blocks; shorter tracks padded with silence to job.samples, as load_pipeline_job's
/// pad_tracks does in memory). Returns every path written; on error nothing is written.
template <class Pipeline>
result<std::vector<std::string>> animate_to_file(const pipeline_job<Pipeline>& job, const animate_options& opt,
                                                 const std::string& path, format f = format::automatic,
                                                 const export_options& eo = {}) {
  if (f == format::automatic) {
    auto ff = format_from_path(path);
    if (!ff) return ff.err();
    f = *ff;
  }
  const pipeline::run_inputs in = make_run_inputs(job, opt);
  const double fps = in.fps;
  // Default-initialised: make_unique<Pipeline>() would zero the whole (large) object first,
  // which init() then overwrites.
  std::unique_ptr<Pipeline> p(new Pipeline);
  const status st = p->init(job.scene.scene, in);
  if (!ok(st)) return make_error(job.scene.path, "", std::string("pipeline set-up failed: ") + to_string(st) + ": " + p->problem());
  const std::size_t n = p->agent_count();
  const bool in_memory = !job.tracks.empty();
  const std::size_t nt = in_memory ? job.tracks.size() : job.sources.size();
  const std::size_t total = p->frame_count(job.samples);

  // Audio: memory spans, or one block reader per track.
  const std::size_t block = opt.stream_block ? opt.stream_block : k_animate_block_samples;
  std::vector<std::unique_ptr<audio_reader_16k>> readers;
  std::vector<std::vector<float>> bufs;
  std::vector<std::size_t> left(nt, 0);  // samples still to read from each file
  if (!in_memory) {
    for (std::size_t i = 0; i < nt; ++i) {
      auto r = std::make_unique<audio_reader_16k>();
      wav_options wo;
      wo.channel = job.sources[i].channel;
      if (auto o = r->open(job.sources[i].path, wo); !o) return o.err();
      left[i] = static_cast<std::size_t>(std::min<std::uint64_t>(r->samples(), job.samples));
      readers.push_back(std::move(r));
      bufs.emplace_back(block);
    }
  }
  std::vector<span<const float>> tr(nt);

  // Frames: CSV rows go out as they come; the rest is kept per agent.
  animation anim = make_animation_shell(job, fps, total, path);
  const bool csv = f == format::csv;
  atomic_file_writer csv_out;
  std::string text;
  std::unique_ptr<detail::exp::csv_rows> rows;
  if (csv) {
    if (auto v = detail::exp::validate_impl(anim, path, false); !v) return v.err();
    if (auto o = csv_out.open(path); !o) return o.err();
    rows = std::make_unique<detail::exp::csv_rows>(anim);
    text = k_csv_header;
    text += '\n';
  } else {
    for (auto& t : anim.agents) t.frames.reserve(total);
  }
  std::size_t next = 0;  // frame index of the next frame to come
  auto take = [&](const agent_frame* fr, std::size_t count) -> result<void> {
    for (std::size_t k = 0; k < count; ++k, ++next) {
      if (next >= total) return make_error(job.scene.path, "", "pipeline returned more frames than frame_count");
      for (std::size_t i = 0; i < n; ++i) {
        const agent_frame& a = fr[k * n + i];
        if (csv) {
          if (auto v = detail::exp::validate_frame(a, i, next, anim.target_names.size(), path); !v) return v;
          rows->row(text, next, i, a);
        } else {
          anim.agents[i].frames.push_back(a);
        }
      }
      if (csv && text.size() >= detail::exp::k_flush_bytes) {
        csv_out.write(text);
        text.clear();
      }
    }
    return {};
  };

  std::vector<agent_frame> out(p->max_frames(block) * n);
  for (std::size_t off = 0; off < job.samples; off += block) {
    const std::size_t m = std::min(block, job.samples - off);
    for (std::size_t i = 0; i < nt; ++i) {
      if (in_memory) {
        tr[i] = span<const float>(job.tracks[i].data() + off, m);
        continue;
      }
      float* b = bufs[i].data();
      const std::size_t want = std::min(m, left[i]);
      std::size_t got = 0;
      while (got < want) {
        auto r = readers[i]->read(b + got, want - got);
        if (!r) return r.err();
        if (*r == 0) break;
        got += *r;
      }
      if (got < want)
        return make_error(job.sources[i].path, "", "ended after " + std::to_string(off + got) + " of " +
                                                       std::to_string(job.sources[i].samples) + " samples (16 kHz)");
      left[i] -= got;
      if (got < m) std::fill(b + got, b + m, 0.f);  // padding of a shorter track
      tr[i] = span<const float>(b, m);
    }
    const auto r = p->process(span<const span<const float>>(tr.data(), nt), out);
    if (!ok(r.st)) return make_error(job.scene.path, "", std::string("pipeline failed: ") + to_string(r.st) + ": " + p->problem());
    if (auto t = take(out.data(), r.frames); !t) return t.err();
  }
  out.resize(std::max(out.size(), p->frames_left() * n));
  const auto r = p->finish(out);
  if (!ok(r.st)) return make_error(job.scene.path, "", std::string("pipeline failed: ") + to_string(r.st) + ": " + p->problem());
  if (auto t = take(out.data(), r.frames); !t) return t.err();
  if (next != total)
    return make_error(job.scene.path, "", "pipeline returned " + std::to_string(next) + " frames, expected " +
                                              std::to_string(total));
  readers.clear();
  if (csv) {
    csv_out.write(text);
    if (auto c = csv_out.commit(); !c) return c.err();
    return std::vector<std::string>{path};
  }
  return write_animation_files(anim, path, f, eo);
}

}  // namespace s3gaze::io
