// SPDX-License-Identifier: MIT
// example_streaming: feeds a two-agent dialogue to the pipeline in 10 ms blocks, as a live
// voice chat or a TTS engine would, and prints frames as they become final.
//   example_streaming examples/data/demo/scene.json
#include <cstdio>
#include <memory>
#include <vector>

#include <s3gaze/io/pipeline_inputs.hpp>
#include <s3gaze/pipeline/pipeline.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: example_streaming SCENE.json\n");
    return 2;
  }
  using pipe_t = s3gaze::pipeline::pipeline<>;
  auto job = s3gaze::io::load_pipeline_job<pipe_t>(argv[1]);  // only to get audio and a scene
  if (!job || job->mode != s3gaze::pipeline::audio_mode::per_agent || job->tracks.size() != 2) {
    std::fprintf(stderr, "%s\n", job ? "needs a two-agent scene with one WAV per agent" : job.err().message().c_str());
    return 2;
  }
  s3gaze::pipeline::run_inputs in;
  in.fps = 30;
  in.stream_word_capacity = 4096;  // words arrive while streaming (below)
  auto p = std::make_unique<pipe_t>();
  if (p->init(job->scene.scene, in) != s3gaze::status::ok) return 1;
  std::printf("latency: %zu samples (%.3f s)\n", pipe_t::k_latency_samples, pipe_t::k_latency_samples / 16000.0);

  // Everything below is noexcept and allocation-free: the output buffer is sized once.
  std::vector<s3gaze::pipeline::agent_frame> out(
      std::max(p->max_frames(160), p->frame_count(pipe_t::k_latency_samples + 480)) * p->agent_count());
  std::size_t word[2] = {0, 0}, frames = 0;
  for (std::size_t off = 0; off + 160 <= job->samples; off += 160) {
    const double now = static_cast<double>(off) / 16000.0;
    // A TTS engine knows its words before it speaks them: hand them over 2 s early.
    for (std::size_t a = 0; a < 2; ++a)
      while (word[a] < job->words[a].size() && job->words[a][word[a]].start_s < now + 2.0)
        (void)p->push_word(a, job->words[a][word[a]++]);
    s3gaze::span<const float> blocks[2] = {{job->tracks[0].data() + off, 160}, {job->tracks[1].data() + off, 160}};
    const auto r = p->process(s3gaze::span<const s3gaze::span<const float>>(blocks, 2), out);
    for (std::size_t k = 0; k < r.frames; ++k, ++frames)
      if (frames % 30 == 0)
        std::printf("t=%5.2f s (audio at %5.2f s): alice %s, bob %s\n", frames / 30.0, now,
                    out[2 * k].state ? "averted" : "focus  ", out[2 * k + 1].state ? "averted" : "focus");
  }
  const auto r = p->finish(out);
  std::printf("%zu frames in all\n", frames + r.frames);
  return 0;
}
