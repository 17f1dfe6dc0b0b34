// SPDX-License-Identifier: MIT
// Audio front-end benchmarks: all features (psf mfcc/logfbank/ssc, mel, intensity, pitch,
// voice activity) of one track; the FFT; the resampler. Counter x_realtime = audio seconds
// per second of CPU time.
//   bm_features<P>      the reference dialogue track (speaker A) repeated to 60 s. Its pauses
//                       are digital silence, where the pitch analysis stops early (no FFTs).
//   bm_features_noisy   the same track plus white noise at -70 dB re full scale (rms 3e-4),
//                       so every frame runs the full pitch analysis: the worst case.
#include <benchmark/benchmark.h>

#include <vector>

#include <s3gaze/audio/audio.hpp>
#include <s3gaze/core/rng.hpp>
#include <s3gaze/io/wav.hpp>

using namespace s3gaze;

namespace {

std::vector<float> one_minute() {
  // The reference dialogue track (speech + pauses) repeated to 60 s.
  auto r = io::read_wav(std::string(S3GAZE_TEST_DATA_DIR) + "/audio/dialogue_speakerA.wav");
  std::vector<float> x;
  if (!r || r->samples.empty()) return x;
  while (x.size() < 60 * 16000) x.insert(x.end(), r->samples.begin(), r->samples.end());
  x.resize(60 * 16000);
  return x;
}

std::vector<float> one_minute_noisy() {
  std::vector<float> x = one_minute();
  rng r(3);
  const double a = 3e-4 * 1.7320508075688772;  // uniform on [-a, a]: rms 3e-4
  for (float& v : x) v += static_cast<float>(r.uniform(-a, a));
  return x;
}

template <class P>
void run_features(benchmark::State& st, const std::vector<float>& x) {
  if (x.empty()) {
    st.SkipWithError("tests/data/audio/dialogue_speakerA.wav missing");
    return;
  }
  static audio::feature_extractor<P> fx;
  std::vector<audio::feature_frame> out(fx.frame_count(x.size()));
  for (auto _ : st) {
    const std::size_t n = fx.run(span<const float>(x), span<audio::feature_frame>(out));
    benchmark::DoNotOptimize(n);
    benchmark::DoNotOptimize(out.data());
  }
  st.counters["x_realtime"] = benchmark::Counter(60.0 * double(st.iterations()), benchmark::Counter::kIsRate);
  st.counters["frames"] = double(out.size());
}

template <class P>
void bm_features(benchmark::State& st) {
  static const std::vector<float> x = one_minute();
  run_features<P>(st, x);
}

void bm_features_noisy(benchmark::State& st) {
  static const std::vector<float> x = one_minute_noisy();
  run_features<audio::default_features>(st, x);
}

struct no_pitch_no_vad : audio::features_defaults {
  static constexpr bool pitch = false;
  static constexpr bool vad = false;
};

void bm_fft512(benchmark::State& st) {
  static audio::real_fft<512> fft;
  alignas(64) float x[512], re[257], im[257];
  for (int i = 0; i < 512; ++i) x[i] = float((i * 7919) % 1000) * 1e-3f - 0.5f;
  for (auto _ : st) {
    fft.forward(x, re, im);
    benchmark::DoNotOptimize(re);
    benchmark::DoNotOptimize(im);
    benchmark::ClobberMemory();
  }
}

void bm_resample(benchmark::State& st) {
  const int fin = static_cast<int>(st.range(0));
  std::vector<float> x(std::size_t(fin) * 10);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = float((i * 7919) % 1000) * 1e-3f - 0.5f;
  audio::resampler rs;
  rs.init(fin, 16000, default_allocator::instance());
  std::vector<float> out(rs.max_output(x.size()) + 16);
  for (auto _ : st) {
    rs.reset();
    benchmark::DoNotOptimize(rs.process(span<const float>(x), span<float>(out)));
  }
  st.counters["x_realtime"] = benchmark::Counter(10.0 * double(st.iterations()), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK_TEMPLATE(bm_features, audio::default_features)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(bm_features, no_pitch_no_vad)->Unit(benchmark::kMillisecond);
BENCHMARK(bm_features_noisy)->Unit(benchmark::kMillisecond);
BENCHMARK(bm_fft512);
BENCHMARK(bm_resample)->Arg(8000)->Arg(44100)->Arg(48000)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
