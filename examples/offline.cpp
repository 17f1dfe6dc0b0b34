// SPDX-License-Identifier: MIT
// example_offline: a scene file in, a glTF out, with the pipeline driven by hand (the one-call
// path is io::animate(scene_path): see README.md, API).
//   example_offline examples/data/demo/scene.json out.glb
//   example_offline examples/data/demo/scene_mix.json out.glb   (one mix + RTTM)
#include <cstdio>
#include <memory>
#include <vector>

#include <s3gaze/io/animation.hpp>
#include <s3gaze/io/pipeline_inputs.hpp>
#include <s3gaze/pipeline/pipeline.hpp>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: example_offline SCENE.json OUT\n");
    return 2;
  }
  using pipe_t = s3gaze::pipeline::pipeline<>;  // default_config
  // 1. Load the scene and its media (WAVs, transcripts, script) - the io layer.
  auto job = s3gaze::io::load_pipeline_job<pipe_t>(argv[1]);
  if (!job) {
    std::fprintf(stderr, "%s\n", job.err().message().c_str());
    return 2;
  }
  // 2. Tell the pipeline what else is known: fps, seed, the audio mode (one track per agent,
  //    or one mix with who-speaks-when spans from the RTTM), words, tags.
  s3gaze::pipeline::run_inputs in;
  in.fps = job->scene.fps;
  in.seed = 42;
  in.mode = job->mode;
  in.speech = job->speech;
  for (std::size_t a = 0; a < job->words.size(); ++a) in.words[a] = job->words[a];
  in.tags = job->tags;
  // 3. init() validates and allocates; run() is noexcept and allocation-free.
  auto p = std::make_unique<pipe_t>();  // a plain object (large: it holds every slot's state)
  if (const auto st = p->init(job->scene.scene, in); st != s3gaze::status::ok) {
    std::fprintf(stderr, "init: %s: %s\n", s3gaze::to_string(st), p->problem());
    return 1;
  }
  std::vector<s3gaze::span<const float>> tracks;
  for (const auto& t : job->tracks) tracks.emplace_back(t.data(), t.size());
  std::vector<s3gaze::pipeline::agent_frame> frames(p->frame_count(job->samples) * p->agent_count());
  const auto r = p->run(s3gaze::span<const s3gaze::span<const float>>(tracks.data(), tracks.size()), frames);
  if (r.st != s3gaze::status::ok) {
    std::fprintf(stderr, "run: %s: %s\n", s3gaze::to_string(r.st), p->problem());
    return 1;
  }
  // frames[k * agents + a] is agent a at t = k / fps (radians inside; degrees in the files).
  const auto& f = frames[(r.frames / 2) * p->agent_count()];
  std::printf("%zu frames; agent 0 mid-way: head yaw %.1f deg, state %d, p_avert %.2f\n", r.frames,
              s3gaze::rad2deg(f.head[1]), f.state, f.p_avert);
  // 4. Write any format.
  const auto anim = s3gaze::io::make_animation(*job, in.fps, frames, argv[2]);
  if (auto w = s3gaze::io::write_animation(anim, argv[2]); !w) {
    std::fprintf(stderr, "%s\n", w.err().message().c_str());
    return 2;
  }
  return 0;
}
