// SPDX-License-Identifier: MIT
// The tool's path against the pipeline's, on the same two-minute two-agent dialogue: the
// demo's voices repeated to 120 s (as bench_pipeline repeats them to 60 s), its transcripts
// and script, written as 16 kHz WAVs into a temporary directory at start-up.
//   BM_tool_pipeline_offline   init() + run() over the tracks in memory (BM_pipeline_offline's
//                              work, on these 120 s)
//   BM_tool_animate_to_file/F  what `s3gaze animate SCENE -o out.F` does after start-up:
//                              load_pipeline_job (audio left on disk) + io::animate_to_file
//                              (audio read in blocks, frames written as they come), F = json,
//                              csv, bvh
// The ratio of the two CPU times is the tool's overhead (bench/README.md, "The tool").
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>
#include <s3gaze/io/animate_stream.hpp>
#include <s3gaze/io/pipeline_inputs.hpp>
#include <s3gaze/pipeline/pipeline.hpp>

namespace {

using pipe_t = s3gaze::pipeline::pipeline<>;
namespace fs = std::filesystem;
constexpr std::size_t k_seconds = 120;

struct fixture {
  std::string dir, scene;
  s3gaze::io::pipeline_job<pipe_t> job;  // in memory, for the pipeline-only case
  s3gaze::pipeline::run_inputs inputs;
  bool ok = false;
  ~fixture() {
    std::error_code ec;
    if (!dir.empty()) fs::remove_all(dir, ec);
  }
};

void put32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

// Writes `samples` 16-bit mono samples at 16 kHz: the demo track's data repeated.
bool write_repeated(const std::string& src, const std::string& dst, std::size_t samples) {
  auto bytes = s3gaze::io::read_file(src);
  if (!bytes) return false;
  auto L = s3gaze::io::parse_wav_layout(*bytes, src);
  if (!L || L->sample_rate != 16000 || L->channels != 1 || L->bits_per_sample != 16 || L->frames() == 0) return false;
  const std::string data = bytes->substr(static_cast<std::size_t>(L->data_offset), static_cast<std::size_t>(L->data_bytes));
  std::string h = "RIFF";
  put32(h, static_cast<std::uint32_t>(36 + 2 * samples));
  h += "WAVEfmt ";
  put32(h, 16);
  h += std::string("\x01\x00\x01\x00", 4);
  put32(h, 16000);
  put32(h, 32000);
  h += std::string("\x02\x00\x10\x00", 4);
  h += "data";
  put32(h, static_cast<std::uint32_t>(2 * samples));
  std::ofstream f(dst, std::ios::binary);
  f << h;
  std::size_t left = 2 * samples;
  while (left > 0) {
    const std::size_t m = std::min(left, data.size());
    f.write(data.data(), static_cast<std::streamsize>(m));
    left -= m;
  }
  return static_cast<bool>(f);
}

fixture& two_minutes() {
  static fixture fx;
  static bool done = false;
  if (done) return fx;
  done = true;
  const std::string demo = std::string(S3GAZE_TEST_DATA_DIR) + "/../../examples/data/demo";
  fx.dir = (fs::temp_directory_path() / ("s3gaze_bench_tool_" + std::to_string(::getpid()))).string();
  fs::create_directories(fx.dir);
  std::ifstream in(demo + "/scene.json");
  nlohmann::json sc = nlohmann::json::parse(in, nullptr, false);
  if (sc.is_discarded()) return fx;
  for (auto& a : sc["agents"]) {
    const std::string name = a["name"].get<std::string>();
    const std::string wav = fx.dir + "/" + name + ".wav";
    if (!write_repeated(demo + "/" + a["audio"].get<std::string>(), wav, 16000 * k_seconds)) return fx;
    a["audio"] = wav;
    a["transcript"] = demo + "/" + a["transcript"].get<std::string>();
  }
  sc["script"] = demo + "/" + sc["script"].get<std::string>();
  fx.scene = fx.dir + "/scene.json";
  std::ofstream(fx.scene) << sc.dump(1);
  auto job = s3gaze::io::load_pipeline_job<pipe_t>(fx.scene);
  if (!job) {
    std::fprintf(stderr, "bench_tool: %s\n", job.err().message().c_str());
    return fx;
  }
  fx.job = std::move(*job);
  fx.inputs.fps = 30;
  fx.inputs.seed = 1;
  fx.inputs.mode = fx.job.mode;
  for (std::size_t a = 0; a < fx.job.words.size(); ++a) fx.inputs.words[a] = fx.job.words[a];
  fx.inputs.tags = fx.job.tags;
  fx.ok = fx.job.samples == 16000 * k_seconds;
  return fx;
}

void BM_tool_pipeline_offline(benchmark::State& state) {
  const fixture& d = two_minutes();
  if (!d.ok) {
    state.SkipWithError("could not write the two-minute dialogue");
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
  state.counters["x_realtime"] = benchmark::Counter(double(k_seconds), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_tool_pipeline_offline)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_tool_animate_to_file(benchmark::State& state) {
  const fixture& d = two_minutes();
  if (!d.ok) {
    state.SkipWithError("could not write the two-minute dialogue");
    return;
  }
  static const char* k_ext[] = {"json", "csv", "bvh"};
  const std::string out = d.dir + "/out." + k_ext[state.range(0)];
  state.SetLabel(k_ext[state.range(0)]);
  s3gaze::io::pipeline_load_options lo;
  lo.stream_audio = true;
  for (auto _ : state) {
    auto job = s3gaze::io::load_pipeline_job<pipe_t>(d.scene, lo);
    if (!job) {
      state.SkipWithError(job.err().message().c_str());
      return;
    }
    auto w = s3gaze::io::animate_to_file(*job, {}, out);
    if (!w) {
      state.SkipWithError(w.err().message().c_str());
      return;
    }
    benchmark::DoNotOptimize(w->size());
  }
  state.counters["x_realtime"] = benchmark::Counter(double(k_seconds), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_tool_animate_to_file)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
