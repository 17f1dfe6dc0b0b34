// SPDX-License-Identifier: MIT
// example_long_stream: hours of synthetic two-agent dialogue through the streaming pipeline in
// 10 ms blocks; prints resident memory (start, every hour, end) and the per-block processing
// time of the first and the last 10 minutes (mean, p99), to check constant memory and no drift.
//   nice example_long_stream [SECONDS=28800] [WINDOW_S=600]
// The audio is generated on the fly (deterministic: speech-like syllable bursts with pauses,
// alternating turns, s3gaze::rng with a fixed seed), so nothing but the pipeline grows.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

#include <s3gaze/core/rng.hpp>
#include <s3gaze/pipeline/pipeline.hpp>

namespace s3gaze_example {
// Deterministic two-agent dialogue: alternating turns (1-6 s) of syllable bursts (120-300 ms,
// pitch ~125 Hz / ~210 Hz with harmonics and a raised-cosine envelope) separated by short
// pauses (40-200 ms) and turn gaps (0.2-1.2 s); a -70 dB noise floor. O(1) memory.
class dialogue_synth {
 public:
  explicit dialogue_synth(std::uint64_t seed) : m_rng(seed) { next_turn(); }
  void fill(float* a, float* b, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      float s = 0.f;
      if (m_in_syllable) {
        const double u = static_cast<double>(m_pos) / static_cast<double>(m_len);
        const double env = 0.5 - 0.5 * std::cos(2.0 * 3.141592653589793 * u);
        m_phase += 2.0 * 3.141592653589793 * m_f0 * (1.0 + 0.05 * std::sin(3.141592653589793 * u)) / 16000.0;
        if (m_phase > 2.0 * 3.141592653589793) m_phase -= 2.0 * 3.141592653589793;
        s = static_cast<float>(0.3 * env * (std::sin(m_phase) + 0.5 * std::sin(2 * m_phase) + 0.25 * std::sin(3 * m_phase)));
      }
      const float n0 = static_cast<float>(m_rng.uniform(-3e-4, 3e-4));
      const float n1 = static_cast<float>(m_rng.uniform(-3e-4, 3e-4));
      a[i] = (m_speaker == 0 ? s : 0.f) + n0;
      b[i] = (m_speaker == 1 ? s : 0.f) + n1;
      if (++m_pos >= m_len) advance();
    }
  }

 private:
  void next_turn() {
    m_speaker = m_rng.bernoulli(0.8) ? 1 - m_speaker : m_speaker;
    m_turn_left = static_cast<std::size_t>(m_rng.uniform(1.0, 6.0) * 16000.0);
    m_f0 = (m_speaker == 0 ? 125.0 : 210.0) * m_rng.uniform(0.9, 1.1);
    start_segment(true);
  }
  void start_segment(bool syllable) {
    m_in_syllable = syllable;
    m_pos = 0;
    m_len = static_cast<std::size_t>((syllable ? m_rng.uniform(0.12, 0.30) : m_rng.uniform(0.04, 0.20)) * 16000.0);
  }
  void advance() {
    m_turn_left = m_turn_left > m_len ? m_turn_left - m_len : 0;
    if (m_turn_left == 0 && m_in_syllable) {  // turn gap: silence for both
      m_in_syllable = false;
      m_pos = 0;
      m_len = static_cast<std::size_t>(m_rng.uniform(0.2, 1.2) * 16000.0);
      m_gap = true;
      return;
    }
    if (m_gap) {
      m_gap = false;
      next_turn();
      return;
    }
    start_segment(!m_in_syllable);
  }
  s3gaze::rng m_rng;
  int m_speaker = 1;
  bool m_in_syllable = false, m_gap = false;
  std::size_t m_pos = 0, m_len = 1, m_turn_left = 0;
  double m_f0 = 125.0, m_phase = 0.0;
};
}  // namespace s3gaze_example

namespace {

long rss_kib() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return -1;
  long size = 0, resident = 0;
  const int n = std::fscanf(f, "%ld %ld", &size, &resident);
  std::fclose(f);
  return n == 2 ? resident * (sysconf(_SC_PAGESIZE) / 1024) : -1;
}

struct stats {
  double mean_us, p50_us, p99_us, max_us;
};
stats summarise(std::vector<double> v) {
  if (v.empty()) return {0, 0, 0, 0};
  double s = 0;
  for (double x : v) s += x;
  std::sort(v.begin(), v.end());
  return {s / v.size(), v[v.size() / 2], v[std::min(v.size() - 1, static_cast<std::size_t>(0.99 * v.size()))], v.back()};
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 8.0 * 3600.0;
  const double window_s = argc > 2 ? std::atof(argv[2]) : 600.0;
  if (!(seconds > 0) || !(window_s > 0)) {
    std::fprintf(stderr, "usage: example_long_stream [SECONDS=28800] [WINDOW_S=600]\n");
    return 2;
  }
  using pipe_t = s3gaze::pipeline::pipeline<>;
  using scene_t = pipe_t::scene_type;
  scene_t sc;
  s3gaze::gaze::agent a, b;
  a.name = "alice";
  a.position = s3gaze::vec3(-0.6f, 1.6f, 0.f);
  a.facing = s3gaze::vec3(1.f, 0.f, 0.f);
  b.name = "bob";
  b.position = s3gaze::vec3(0.6f, 1.65f, 0.f);
  b.facing = s3gaze::vec3(-1.f, 0.f, 0.f);
  (void)sc.agents.push_back(a);
  (void)sc.agents.push_back(b);
  s3gaze::gaze::hotspot<pipe_t::scene_type::k_max_keys> lamp;
  lamp.name = "lamp";
  (void)lamp.keys.push_back({0.0, s3gaze::vec3(0.f, 2.2f, 1.5f), 0.4f});
  (void)sc.hotspots.push_back(lamp);

  s3gaze::pipeline::run_inputs in;
  in.fps = 30;
  in.seed = 7;
  auto p = std::make_unique<pipe_t>();
  if (p->init(sc, in) != s3gaze::status::ok) {
    std::fprintf(stderr, "init failed\n");
    return 1;
  }
  constexpr std::size_t k_block = 160;
  const std::size_t blocks = static_cast<std::size_t>(std::ceil(seconds * 16000.0 / k_block));
  const std::size_t window = std::min(blocks, static_cast<std::size_t>(window_s * 100.0));
  const std::size_t blocks_per_hour = 360000;
  std::vector<s3gaze::pipeline::agent_frame> out(p->max_frames(k_block) * 2);
  std::vector<s3gaze::pipeline::agent_frame> tail(p->frame_count(pipe_t::k_latency_samples + 4 * k_block) * 2 + 64);
  // Both windows' storage is touched before the first RSS reading, so filling them later
  // does not show up as growth.
  std::vector<double> first_us(window, 0.0), last_us(window, 0.0);
  std::size_t n_first = 0, n_last = 0;
  long rss_warm = -1;
  s3gaze_example::dialogue_synth synth(2026);
  float x0[k_block], x1[k_block];
  std::size_t frames = 0, bad = 0;
  const long rss_start = rss_kib();
  std::printf("long stream: %.0f s of two-agent audio (%zu blocks of %zu samples), windows of %.0f s\n", seconds,
              blocks, k_block, window / 100.0);
  std::printf("rss start (after init): %ld KiB\n", rss_start);
  std::fflush(stdout);
  const auto wall0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < blocks; ++i) {
    synth.fill(x0, x1, k_block);
    s3gaze::span<const float> bl[2] = {{x0, k_block}, {x1, k_block}};
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = p->process(s3gaze::span<const s3gaze::span<const float>>(bl, 2), out);
    const auto t1 = std::chrono::steady_clock::now();
    if (r.st != s3gaze::status::ok) {
      std::fprintf(stderr, "process failed at block %zu: %s\n", i, s3gaze::to_string(r.st));
      return 1;
    }
    const double us = std::chrono::duration<double, std::micro>(t1 - t0).count();
    if (i < window) first_us[n_first++] = us;
    if (i >= blocks - window) last_us[n_last++] = us;
    if (i + 1 == window) rss_warm = rss_kib();
    for (std::size_t k = 0; k < r.frames * 2; ++k) {
      const auto& f = out[k];
      bad += !(std::isfinite(f.head[0]) && std::isfinite(f.head[1]) && std::isfinite(f.head[2]) &&
               std::isfinite(f.eye_left[0]) && std::isfinite(f.eye_left[1]) && std::isfinite(f.eye_right[0]) &&
               std::isfinite(f.eye_right[1]) && std::isfinite(f.blink));
    }
    frames += r.frames;
    if ((i + 1) % blocks_per_hour == 0) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      std::printf("  %5.2f h of audio: rss %ld KiB, wall %.1f s\n", (i + 1) / 360000.0, rss_kib(), wall);
      std::fflush(stdout);
    }
  }
  const auto r = p->finish(tail);
  if (r.st != s3gaze::status::ok) {
    std::fprintf(stderr, "finish failed: %s\n", s3gaze::to_string(r.st));
    return 1;
  }
  frames += r.frames;
  const long rss_end = rss_kib();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const stats f = summarise(first_us), l = summarise(last_us);
  const std::size_t samples = blocks * k_block;
  std::printf("rss after the first %.0f s: %ld KiB\n", window / 100.0, rss_warm);
  std::printf("rss end: %ld KiB (growth %ld KiB since init, %ld KiB since the first window)\n", rss_end,
              rss_end - rss_start, rss_end - rss_warm);
  std::printf("per-block time, first %.0f s: mean %.2f us, p50 %.2f us, p99 %.2f us, max %.1f us\n", window / 100.0,
              f.mean_us, f.p50_us, f.p99_us, f.max_us);
  std::printf("per-block time, last  %.0f s: mean %.2f us, p50 %.2f us, p99 %.2f us, max %.1f us\n", window / 100.0,
              l.mean_us, l.p50_us, l.p99_us, l.max_us);
  std::printf("drift (last/first): mean %.3f, p50 %.3f, p99 %.3f\n", l.mean_us / f.mean_us, l.p50_us / f.p50_us,
              l.p99_us / f.p99_us);
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("cpu: user %.1f s, sys %.1f s; peak rss %ld KiB\n", ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6,
              ru.ru_stime.tv_sec + ru.ru_stime.tv_usec * 1e-6, ru.ru_maxrss);
  std::printf("frames: %zu (expected %zu), non-finite agent frames: %zu\n", frames, p->frame_count(samples), bad);
  std::printf("wall: %.1f s (%.0fx real time)\n", wall, samples / 16000.0 / wall);
  return (frames == p->frame_count(samples) && bad == 0) ? 0 : 1;
}
