// SPDX-License-Identifier: MIT
// bench_pipeline: the whole pipeline (default_config) on a two-agent, 60-second dialogue: the
// shipped demo (examples/data/demo, 30.2 s) played twice.
//   BM_pipeline_offline     init() + run() over 60 s; counter x_realtime = audio s / wall s
//   BM_pipeline_stream_10ms process() of one 10 ms block (160 samples x 2 agents), timed per
//                           block over the 60 s stream; counters p50_us, p99_us, max_us,
//                           first_us (the first block after init(), worst over iterations)
//                           in wall-clock time, and the same as *_cpu_us in this thread's
//                           CPU time (CLOCK_THREAD_CPUTIME_ID: without preemption by other
//                           processes; each reading costs a system call, ~0.1-0.3 us)
//   BM_pipeline_features_only the audio front end alone (the pipeline's features slot, two
//                           agents, 160-sample pushes as the pipeline does, 60 s): its share of
//                           BM_pipeline_offline is the part the other stages cannot reduce. It
//                           costs about twice bench_audio's bm_features<default_features> per
//                           track because the demo's pauses are low-level noise, not digital
//                           silence, so every frame runs the full pitch analysis (the
//                           bm_features_noisy case); each agent's features are computed once.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include <s3gaze/io/pipeline_inputs.hpp>
#include <s3gaze/pipeline/pipeline.hpp>

namespace {

using pipe_t = s3gaze::pipeline::pipeline<>;

struct dialogue {
  s3gaze::io::pipeline_job<pipe_t> job;
  s3gaze::pipeline::run_inputs inputs;
  bool ok = false;
};

const dialogue& sixty_seconds() {
  static dialogue d = [] {
    dialogue r;
    const std::string scene = std::string(S3GAZE_TEST_DATA_DIR) + "/../../examples/data/demo/scene.json";
    auto job = s3gaze::io::load_pipeline_job<pipe_t>(scene);
    if (!job) {
      std::fprintf(stderr, "bench_pipeline: %s\n", job.err().message().c_str());
      return r;
    }
    r.job = std::move(*job);
    for (auto& t : r.job.tracks) {
      const std::size_t n = t.size();
      t.resize(16000 * 60, 0.f);
      for (std::size_t i = n; i < t.size(); ++i) t[i] = t[i - n];
    }
    r.job.samples = 16000 * 60;
    r.inputs.fps = 30;
    r.inputs.seed = 1;
    for (std::size_t a = 0; a < r.job.words.size(); ++a) r.inputs.words[a] = r.job.words[a];
    r.inputs.tags = r.job.tags;
    r.ok = true;
    return r;
  }();
  return d;
}

void BM_pipeline_offline(benchmark::State& state) {
  const dialogue& d = sixty_seconds();
  if (!d.ok) {
    state.SkipWithError("demo dialogue not found");
    return;
  }
  auto p = std::make_unique<pipe_t>();
  std::vector<s3gaze::pipeline::agent_frame> out;
  std::vector<s3gaze::span<const float>> tr;
  for (const auto& t : d.job.tracks) tr.emplace_back(t.data(), t.size());
  for (auto _ : state) {
    if (p->init(d.job.scene.scene, d.inputs) != s3gaze::status::ok) {
      state.SkipWithError("init failed");
      return;
    }
    out.resize(p->frame_count(d.job.samples) * p->agent_count());
    auto r = p->run(s3gaze::span<const s3gaze::span<const float>>(tr.data(), tr.size()), out);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["x_realtime"] = benchmark::Counter(60.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_pipeline_offline)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// This thread's CPU time in microseconds (excludes time the scheduler gave to other
// processes: on a shared machine the wall-clock percentiles include preemption).
double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

void BM_pipeline_stream_10ms(benchmark::State& state) {
  const dialogue& d = sixty_seconds();
  if (!d.ok) {
    state.SkipWithError("demo dialogue not found");
    return;
  }
  auto p = std::make_unique<pipe_t>();
  std::vector<s3gaze::pipeline::agent_frame> out;
  std::vector<double> us, cpu;
  us.reserve(6000 * 16);
  cpu.reserve(6000 * 16);
  double first_us = 0.0, first_cpu_us = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    if (p->init(d.job.scene.scene, d.inputs) != s3gaze::status::ok) {
      state.SkipWithError("init failed");
      return;
    }
    out.resize(std::max(p->max_frames(160), p->frame_count(pipe_t::k_latency_samples + 480)) * p->agent_count());
    state.ResumeTiming();
    for (std::size_t off = 0; off + 160 <= d.job.samples; off += 160) {
      s3gaze::span<const float> tr[2] = {s3gaze::span<const float>(d.job.tracks[0].data() + off, 160),
                                         s3gaze::span<const float>(d.job.tracks[1].data() + off, 160)};
      const double c0 = thread_cpu_us();
      const auto t0 = std::chrono::steady_clock::now();
      auto r = p->process(s3gaze::span<const s3gaze::span<const float>>(tr, 2), out);
      const auto t1 = std::chrono::steady_clock::now();
      const double c1 = thread_cpu_us();
      benchmark::DoNotOptimize(r);
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      cpu.push_back(c1 - c0);
      if (off == 0) {  // the first block after init()
        first_us = std::max(first_us, us.back());
        first_cpu_us = std::max(first_cpu_us, cpu.back());
      }
    }
  }
  std::sort(us.begin(), us.end());
  if (!us.empty()) {
    state.counters["p50_us"] = us[us.size() / 2];
    state.counters["p99_us"] = us[us.size() * 99 / 100];
    state.counters["max_us"] = us.back();
    state.counters["blocks"] = static_cast<double>(us.size());
    state.counters["first_us"] = first_us;
    std::sort(cpu.begin(), cpu.end());
    state.counters["p50_cpu_us"] = cpu[cpu.size() / 2];
    state.counters["p99_cpu_us"] = cpu[cpu.size() * 99 / 100];
    state.counters["max_cpu_us"] = cpu.back();
    state.counters["first_cpu_us"] = first_cpu_us;
  }
  state.counters["x_realtime"] = benchmark::Counter(60.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_pipeline_stream_10ms)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_pipeline_features_only(benchmark::State& state) {
  const dialogue& d = sixty_seconds();
  if (!d.ok) {
    state.SkipWithError("demo dialogue not found");
    return;
  }
  using fx_t = pipe_t::features_type;
  auto fx = std::make_unique<fx_t[]>(2);
  pipe_t::feature_frame f{};
  std::int64_t frames = 0;
  for (auto _ : state) {
    for (int a = 0; a < 2; ++a) fx[a].reset();
    for (std::size_t off = 0; off + 160 <= d.job.samples; off += 160) {
      for (int a = 0; a < 2; ++a) {
        fx[a].push(d.job.tracks[static_cast<std::size_t>(a)].data() + off, 160);
        while (fx[a].pull(f)) ++frames;
      }
    }
    benchmark::DoNotOptimize(f);
  }
  benchmark::DoNotOptimize(frames);
  state.counters["x_realtime"] = benchmark::Counter(60.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_pipeline_features_only)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
