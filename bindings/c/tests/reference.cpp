// SPDX-License-Identifier: MIT
// capi_reference SCENE SEED FPS OUT.bin [--no-face-scan] [--low-latency]: the scene through
// pipeline::pipeline<> (or pipeline<low_latency_config>) directly (the C++ API, no C API), frames
// written as raw s3gaze_frame records (the C API's layout, the pipeline's agent_frame values) for
// capi_test_c and the wasm parity test to compare. --no-face-scan: run_inputs::face_scan.enabled =
// false (the tool's flag of the same name).
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "../src/win32_compat.hpp"

#include <s3gaze/io/pipeline_inputs.hpp>
#include <s3gaze/pipeline/low_latency_config.hpp>
#include <s3gaze/pipeline/pipeline.hpp>

#include "s3gaze.h"

template <class pipe_t>
int reference(char** argv, bool no_scan) {
  auto job = s3gaze::io::load_pipeline_job<pipe_t>(argv[1]);
  if (!job) {
    std::fprintf(stderr, "%s\n", job.err().message().c_str());
    return 2;
  }
  s3gaze::pipeline::run_inputs in;
  in.seed = std::strtoull(argv[2], nullptr, 10);
  in.fps = std::atof(argv[3]);
  in.face_scan.enabled = !no_scan;
  in.mode = job->mode;
  for (std::size_t a = 0; a < job->words.size(); ++a) in.words[a] = job->words[a];
  in.tags = job->tags;
  in.speech = job->speech;
  auto p = std::make_unique<pipe_t>();
  if (p->init(job->scene.scene, in) != s3gaze::status::ok) return 1;
  std::vector<s3gaze::span<const float>> tr;
  for (const auto& t : job->tracks) tr.emplace_back(t.data(), job->samples);
  std::vector<s3gaze::pipeline::agent_frame> f(p->frame_count(job->samples) * p->agent_count());
  const auto r = p->run(s3gaze::span<const s3gaze::span<const float>>(tr.data(), tr.size()), f);
  if (r.st != s3gaze::status::ok) return 1;
  std::vector<s3gaze_frame> out(r.frames * p->agent_count());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto& a = f[i];
    s3gaze_frame& c = out[i];
    for (int k = 0; k < 3; ++k) c.head[k] = a.head[k];
    for (int k = 0; k < 2; ++k) c.eye_left[k] = a.eye_left[k];
    for (int k = 0; k < 2; ++k) c.eye_right[k] = a.eye_right[k];
    for (int k = 0; k < 3; ++k) c.look_at[k] = a.look_at[k];
    c.p_avert = a.p_avert;
    c.blink = a.blink;
    c.speech = a.speech;
    c.state = a.state;
    c.target = a.target;
  }
  std::FILE* fp = std::fopen(argv[4], "wb");
  if (!fp || std::fwrite(out.data(), sizeof(s3gaze_frame), out.size(), fp) != out.size() || std::fclose(fp) != 0) return 1;
  std::printf("%zu frames x %zu agents\n", r.frames, p->agent_count());
  return 0;
}

int main(int argc, char** argv) {
  bool no_scan = false, low = false, bad = argc < 5;
  for (int i = 5; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-face-scan") no_scan = true;
    else if (a == "--low-latency") low = true;
    else bad = true;
  }
  if (bad) {
    std::fprintf(stderr, "usage: capi_reference SCENE SEED FPS OUT.bin [--no-face-scan] [--low-latency]\n");
    return 2;
  }
  return low ? reference<s3gaze::pipeline::pipeline<s3gaze::pipeline::low_latency_config>>(argv, no_scan)
             : reference<s3gaze::pipeline::pipeline<>>(argv, no_scan);
}
