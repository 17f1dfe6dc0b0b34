// SPDX-License-Identifier: MIT
// tests/embedded/host_reference.cpp: the host side of the Cortex-M7 image's test
// (tests/embedded/qemu_compare.cmake). Built with the scalar net kernels (S3GAZE_NET_NO_SIMD),
// as the image is, so host and image run the same arithmetic in the same order and differ only
// in the C maths library (glibc here, newlib there).
//   host_reference input A.wav B.wav SECONDS OUT.raw
//       the image's input: the two tracks' first SECONDS, int16, interleaved
//   host_reference check IN.raw IMAGE_FRAMES.bin IMAGE_TIMING.bin
//       runs embedded/clip_run.hpp on IN.raw exactly as the image does and compares: the frame
//       count, every discrete field (gaze state, target, speech) identical, every angle and
//       the look-at point within the tolerances below; prints the largest differences and the
//       image's instructions per 10 ms hop. Exit 0 when everything holds, 1 when not, 2 on
//       bad input.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <s3gaze/io/wav.hpp>

#include "../../embedded/clip_run.hpp"

namespace er = s3gaze::embedded_run;

namespace {

// Tolerances (docs/embedded.md, "Host and image"): newlib's and glibc's sin, cos, atan2, exp,
// pow, tanh may differ by an ulp on some arguments; those differences pass through the
// networks, the minimum-jerk motion and the IK at float rounding level (on the test clip the
// largest measured difference is 1.5e-8 rad, p_avert and the look-at point identical). The
// bounds sit about 100 float ulps of a radian-sized angle above that and far below anything
// visible (1e-5 rad = 0.0006 deg; 0.01 mm). A flipped discrete decision (gaze state, target,
// speech) would show as a large difference and fails on its own.
constexpr double k_angle_tol_rad = 1e-5;
constexpr double k_point_tol_m = 1e-5;
constexpr double k_scalar_tol = 1e-5;  // p_avert, blink

bool read_file(const std::string& path, std::vector<char>& bytes) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  return true;
}

int make_input(const std::string& a_path, const std::string& b_path, double seconds, const std::string& out) {
  auto a = s3gaze::io::read_wav_16k(a_path);
  if (!a) {
    std::fprintf(stderr, "%s\n", a.err().message().c_str());
    return 2;
  }
  auto b = s3gaze::io::read_wav_16k(b_path);
  if (!b) {
    std::fprintf(stderr, "%s\n", b.err().message().c_str());
    return 2;
  }
  std::size_t n = std::min(a->samples.size(), b->samples.size());
  n = std::min(n, static_cast<std::size_t>(seconds * 16000.0));
  n -= n % er::k_hop;
  if (n == 0) {
    std::fprintf(stderr, "%s, %s: no complete 10 ms hop\n", a_path.c_str(), b_path.c_str());
    return 2;
  }
  std::vector<std::int16_t> pcm(2 * n);
  auto q = [](float x) {
    const long v = std::lround(static_cast<double>(x) * 32768.0);
    return static_cast<std::int16_t>(std::max(-32768L, std::min(32767L, v)));
  };
  for (std::size_t i = 0; i < n; ++i) {
    pcm[2 * i] = q(a->samples[i]);
    pcm[2 * i + 1] = q(b->samples[i]);
  }
  std::ofstream f(out, std::ios::binary);
  f.write(reinterpret_cast<const char*>(pcm.data()), static_cast<std::streamsize>(pcm.size() * 2));
  if (!f) {
    std::fprintf(stderr, "%s: cannot write\n", out.c_str());
    return 2;
  }
  std::printf("wrote %s: %zu samples per agent (%.2f s)\n", out.c_str(), n, n / 16000.0);
  return 0;
}

// The host run of the image's loop (main_cm7.cpp): same hops, same calls.
bool run_host(const std::vector<std::int16_t>& pcm, std::vector<float>& records) {
  // The arena outlives the pipeline (whose destructor returns its stores to it).
  alignas(8) static unsigned char buf[8192];
  static s3gaze::arena arena(buf, sizeof(buf));
  static er::pipeline_type p;
  if (!s3gaze::ok(er::start(p, arena))) return false;
  const std::size_t hops = pcm.size() / (2 * er::k_hop);
  float a[er::k_hop], b[er::k_hop];
  const s3gaze::span<const float> blocks[2] = {s3gaze::span<const float>(a, er::k_hop),
                                               s3gaze::span<const float>(b, er::k_hop)};
  std::vector<s3gaze::pipeline::agent_frame> out(er::k_max_frames_per_hop * er::k_agents);
  float rec[er::k_record_floats];
  auto put = [&](const s3gaze::pipeline::agent_frame* f, std::size_t frames) {
    for (std::size_t i = 0; i < frames * er::k_agents; ++i) {
      er::to_record(f[i], rec);
      records.insert(records.end(), rec, rec + er::k_record_floats);
    }
  };
  for (std::size_t h = 0; h < hops; ++h) {
    er::to_float(pcm.data() + 2 * er::k_hop * h, er::k_hop, a, b);
    const auto r = p.process(s3gaze::span<const s3gaze::span<const float>>(blocks, 2),
                             s3gaze::span<s3gaze::pipeline::agent_frame>(out.data(), out.size()));
    if (!s3gaze::ok(r.st)) return false;
    put(out.data(), r.frames);
  }
  std::vector<s3gaze::pipeline::agent_frame> rest(p.frames_left() * er::k_agents);
  const auto r = p.finish(s3gaze::span<s3gaze::pipeline::agent_frame>(rest.data(), rest.size()));
  if (!s3gaze::ok(r.st)) return false;
  put(rest.data(), r.frames);
  return true;
}

int check(const std::string& in_path, const std::string& frames_path, const std::string& timing_path) {
  std::vector<char> in, img, tim;
  if (!read_file(in_path, in) || in.size() < 4 * er::k_hop) {
    std::fprintf(stderr, "%s: missing or shorter than one hop\n", in_path.c_str());
    return 2;
  }
  if (!read_file(frames_path, img)) {
    std::fprintf(stderr, "%s: missing (did the image run?)\n", frames_path.c_str());
    return 2;
  }
  if (!read_file(timing_path, tim) || tim.size() < 8) {
    std::fprintf(stderr, "%s: missing or empty (did the image run?)\n", timing_path.c_str());
    return 2;
  }
  std::vector<std::int16_t> pcm(in.size() / 2);
  std::memcpy(pcm.data(), in.data(), pcm.size() * 2);
  std::vector<float> host;
  if (!run_host(pcm, host)) {
    std::fprintf(stderr, "host run failed\n");
    return 1;
  }
  std::vector<float> target(img.size() / sizeof(float));
  std::memcpy(target.data(), img.data(), target.size() * sizeof(float));
  const std::size_t rec = er::k_record_floats * er::k_agents;
  const std::size_t hops = pcm.size() / (2 * er::k_hop);
  std::printf("input: %zu hops (%.2f s); host frames %zu, image frames %zu\n", hops, hops / 100.0,
              host.size() / rec, target.size() / rec);
  bool good = host.size() == target.size() && !host.empty() && img.size() % (rec * sizeof(float)) == 0;
  if (!good) std::printf("FAIL: frame counts differ (or no frames)\n");
  double d_head = 0, d_eye = 0, d_point = 0, d_scalar = 0;
  std::size_t discrete = 0, n_avert = 0, n_speech = 0;
  const std::size_t n = std::min(host.size(), target.size());
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t f = i % er::k_record_floats;
    const double d = std::fabs(static_cast<double>(host[i]) - target[i]);
    if (!std::isfinite(host[i]) || !std::isfinite(target[i])) {
      good = false;
      continue;
    }
    if (f < 3) d_head = std::max(d_head, d);
    else if (f < 7) d_eye = std::max(d_eye, d);
    else if (f < 10) d_point = std::max(d_point, d);
    else if (f == 10 || f == 13 || f == 14) {
      if (host[i] != target[i]) ++discrete;
      if (f == 10 && host[i] == 1.f) ++n_avert;
      if (f == 14 && host[i] == 1.f) ++n_speech;
    } else d_scalar = std::max(d_scalar, d);
  }
  std::printf("discrete fields differing: %zu (host: %zu averted and %zu speaking agent-frames of %zu)\n", discrete,
              n_avert, n_speech, n / er::k_record_floats);
  std::printf("max |host - image|: head %.3g rad, eyes %.3g rad, look-at %.3g m, p_avert/blink %.3g\n", d_head, d_eye,
              d_point, d_scalar);
  if (discrete != 0) good = false;
  if (d_head > k_angle_tol_rad || d_eye > k_angle_tol_rad) good = false;
  if (d_point > k_point_tol_m || d_scalar > k_scalar_tol) good = false;
  // The data must say something: both states and speech occur in the clip.
  if (n_speech == 0) {
    std::printf("FAIL: no speech detected in the clip\n");
    good = false;
  }

  // Timing: [calibration instructions, calibration ticks], then ticks per hop.
  std::vector<std::uint32_t> t(tim.size() / 4);
  std::memcpy(t.data(), tim.data(), t.size() * 4);
  if (t.size() != 2 + hops || t[1] == 0) {
    std::printf("FAIL: %s has %zu entries, expected 2 + %zu hops\n", timing_path.c_str(), t.size(), hops);
    return 1;
  }
  const double ipt = static_cast<double>(t[0]) / t[1];  // instructions per SysTick tick
  // Steady state: from the first decided tick (after the 1 s turn-timing lookahead + features).
  const std::size_t first = std::min(hops, static_cast<std::size_t>(er::pipeline_type::k_latency_samples / er::k_hop));
  std::vector<double> ins;
  for (std::size_t h = first; h < hops; ++h) ins.push_back(t[2 + h] * ipt);
  if (!ins.empty()) {
    std::sort(ins.begin(), ins.end());
    double sum = 0;
    for (double v : ins) sum += v;
    const double mean = sum / ins.size();
    auto pct = [&](double p) { return ins[std::min(ins.size() - 1, static_cast<std::size_t>(p * ins.size()))]; };
    std::printf("image: %.4g instructions per SysTick tick (calibration loop); steady hops %zu..%zu\n", ipt, first,
                hops - 1);
    std::printf("instructions per 10 ms hop (%zu agents): mean %.0f, p50 %.0f, p99 %.0f, max %.0f\n", er::k_agents,
                mean, pct(0.5), pct(0.99), ins.back());
    std::printf("at 480 MHz, 1 instruction/cycle: mean %.3f ms per hop, real-time factor %.2f (p99 %.2f, max %.2f)\n",
                mean / 480e3, 4.8e6 / mean, 4.8e6 / pct(0.99), 4.8e6 / ins.back());
  }
  std::printf("%s\n", good ? "OK: image frames match the host build" : "FAIL");
  return good ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "input" && argc == 6) return make_input(argv[2], argv[3], std::atof(argv[4]), argv[5]);
  if (cmd == "check" && argc == 5) return check(argv[2], argv[3], argv[4]);
  std::fprintf(stderr,
               "usage: host_reference input A.wav B.wav SECONDS OUT.raw\n"
               "       host_reference check IN.raw IMAGE_FRAMES.bin IMAGE_TIMING.bin\n");
  return 2;
}
