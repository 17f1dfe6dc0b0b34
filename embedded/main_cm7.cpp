// SPDX-License-Identifier: MIT
// embedded/main_cm7.cpp: the Cortex-M7 image (qemu mps2-an500). Streams a speech clip through
// pipeline<embedded_config> (embedded/clip_run.hpp) one 10 ms hop at a time and writes the
// frames; everything goes through semihosting, outside the timed region:
//   in:  s3gaze_in.raw      int16 16 kHz, the two agents' tracks interleaved
//   out: s3gaze_out.bin     k_record_floats floats per agent per frame
//        s3gaze_timing.bin  uint32s: the calibration loop's instructions and SysTick ticks,
//                           then per hop the ticks of its process() call
//   console: memory used (pipeline object, arena, stack high-water), counts, calibration
// Timing: SysTick runs from the core clock; under `qemu -icount shift=0` each instruction
// advances the virtual clock by 1 ns, so ticks convert to instructions at a fixed ratio, which
// the image measures itself on a loop of known instruction count (calibrate()).
// No heap: the pipeline is a static object, init() takes its word/tag stores from a static
// arena, and scripts/build-embedded.sh fails if malloc is linked.
#include <cstddef>
#include <cstdint>

#include "clip_run.hpp"
#include "semihost.hpp"

extern "C" std::uint32_t s3gaze_stack_used(void);
extern "C" std::uint32_t s3gaze_stack_reserved(void);

namespace {

namespace er = s3gaze::embedded_run;

volatile std::uint32_t* const k_syst_csr = reinterpret_cast<volatile std::uint32_t*>(0xE000E010u);
volatile std::uint32_t* const k_syst_rvr = reinterpret_cast<volatile std::uint32_t*>(0xE000E014u);
volatile std::uint32_t* const k_syst_cvr = reinterpret_cast<volatile std::uint32_t*>(0xE000E018u);

void systick_start() noexcept {
  *k_syst_rvr = 0x00FFFFFFu;
  *k_syst_cvr = 0;
  *k_syst_csr = 0x5u;  // enable, core clock, no interrupt
}
inline std::uint32_t systick_now() noexcept { return *k_syst_cvr; }
// The counter counts down and wraps at 2^24: one interval shorter than 2^24 ticks.
inline std::uint32_t systick_elapsed(std::uint32_t from, std::uint32_t to) noexcept {
  return (from - to) & 0x00FFFFFFu;
}

// Ticks of a loop of exactly 2 * n + 1 instructions (mov, then n x (subs, bne); the timer
// reads are outside): under -icount the ratio instructions / tick is fixed.
std::uint32_t calibrate(std::uint32_t n) noexcept {
  const std::uint32_t t0 = systick_now();
  __asm__ volatile(
      "mov r0, %0\n"
      "1: subs r0, r0, #1\n"
      "bne 1b\n"
      :
      : "r"(n)
      : "r0", "cc");
  const std::uint32_t t1 = systick_now();
  return systick_elapsed(t0, t1);
}

alignas(8) unsigned char g_arena_buf[8192];
er::pipeline_type g_pipe;  // static storage (.bss), constructed before main()
s3gaze::pipeline::agent_frame g_out[er::k_max_frames_per_hop * er::k_agents];

int write_frames(int h, std::size_t frames) noexcept {
  float rec[er::k_record_floats];
  for (std::size_t i = 0; i < frames * er::k_agents; ++i) {
    er::to_record(g_out[i], rec);
    if (semihost::write(h, rec, sizeof(rec)) != 0) return 1;
  }
  return 0;
}

}  // namespace

extern "C" void HardFault_Handler() {
  semihost::puts("s3gaze_cm7: hard fault\n");
  semihost::exit(3);
}

extern "C" void s3gaze_exit(int code) { semihost::exit(code); }

// s3gaze::allocator's virtual destructor makes the compiler emit deleting destructors that
// name operator delete; nothing here is ever deleted. Defined so that libstdc++'s (which calls
// free, and drags in malloc) is not linked, and failing loudly if it ever were called.
void operator delete(void*) noexcept {
  semihost::puts("s3gaze_cm7: operator delete called\n");
  semihost::exit(4);
}
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }

// Static destructors never run on this target (main() returns into semihosting exit): the
// registration is a no-op, so newlib's atexit machinery (which can allocate) is not linked.
extern "C" int __aeabi_atexit(void*, void (*)(void*), void*) { return 0; }

int main() {
  systick_start();
  const std::uint32_t cal_n = 1000000;
  const std::uint32_t cal_ticks = calibrate(cal_n);

  const int in = semihost::open("s3gaze_in.raw", 1);
  if (in < 0) {
    semihost::puts("s3gaze_cm7: cannot open s3gaze_in.raw\n");
    return 2;
  }
  const int bytes = semihost::flen(in);
  const std::size_t hops = bytes > 0 ? static_cast<std::size_t>(bytes) / (er::k_hop * er::k_agents * 2) : 0;
  if (hops == 0) {
    semihost::puts("s3gaze_cm7: s3gaze_in.raw: no complete 10 ms hop of two int16 tracks\n");
    return 2;
  }
  const int out = semihost::open("s3gaze_out.bin", 5);
  const int tim = semihost::open("s3gaze_timing.bin", 5);
  if (out < 0 || tim < 0) {
    semihost::puts("s3gaze_cm7: cannot create the output files\n");
    return 2;
  }
  const std::uint32_t cal[2] = {2 * cal_n + 1, cal_ticks};
  if (semihost::write(tim, cal, sizeof(cal)) != 0) return 2;

  s3gaze::arena arena(g_arena_buf, sizeof(g_arena_buf));
  const std::uint32_t t_init0 = systick_now();
  const s3gaze::status st = er::start(g_pipe, arena);
  const std::uint32_t init_ticks = systick_elapsed(t_init0, systick_now());
  if (!s3gaze::ok(st)) {
    semihost::puts("s3gaze_cm7: init failed\n");
    return 1;
  }

  std::int16_t pcm[er::k_hop * er::k_agents];
  alignas(8) float a[er::k_hop], b[er::k_hop];
  const s3gaze::span<const float> blocks[2] = {s3gaze::span<const float>(a, er::k_hop),
                                               s3gaze::span<const float>(b, er::k_hop)};
  std::size_t frames = 0;
  std::uint64_t ticks_sum = 0;
  std::uint32_t ticks_max = 0;
  for (std::size_t h = 0; h < hops; ++h) {
    if (semihost::read(in, pcm, sizeof(pcm)) != 0) {
      semihost::puts("s3gaze_cm7: short read of s3gaze_in.raw\n");
      return 2;
    }
    er::to_float(pcm, er::k_hop, a, b);
    const std::uint32_t t0 = systick_now();
    const s3gaze::pipeline::process_result r =
        g_pipe.process(s3gaze::span<const s3gaze::span<const float>>(blocks, 2),
                       s3gaze::span<s3gaze::pipeline::agent_frame>(g_out, er::k_max_frames_per_hop * er::k_agents));
    const std::uint32_t dt = systick_elapsed(t0, systick_now());
    if (!s3gaze::ok(r.st)) {
      semihost::puts("s3gaze_cm7: process failed\n");
      return 1;
    }
    ticks_sum += dt;
    if (dt > ticks_max) ticks_max = dt;
    if (semihost::write(tim, &dt, sizeof(dt)) != 0 || write_frames(out, r.frames) != 0) return 2;
    frames += r.frames;
  }
  // finish(): the frames still held by the lookahead, written in chunks of the output buffer.
  {
    // frames_left() <= the latency's frames + 2
    constexpr std::size_t k_rest = er::pipeline_type::k_latency_samples * 30 / 16000 + 4;
    static s3gaze::pipeline::agent_frame rest[k_rest * er::k_agents];
    if (g_pipe.frames_left() > k_rest) return 1;
    const s3gaze::pipeline::process_result r =
        g_pipe.finish(s3gaze::span<s3gaze::pipeline::agent_frame>(rest, k_rest * er::k_agents));
    if (!s3gaze::ok(r.st)) {
      semihost::puts("s3gaze_cm7: finish failed\n");
      return 1;
    }
    float rec[er::k_record_floats];
    for (std::size_t i = 0; i < r.frames * er::k_agents; ++i) {
      er::to_record(rest[i], rec);
      if (semihost::write(out, rec, sizeof(rec)) != 0) return 2;
    }
    frames += r.frames;
  }
  semihost::close(out);
  semihost::close(tim);
  semihost::close(in);

  semihost::line() << "s3gaze_cm7: hops " << hops << " frames " << frames << " agents " << er::k_agents;
  semihost::line() << "s3gaze_cm7: pipeline object bytes " << sizeof(er::pipeline_type) << " arena used "
                   << arena.used() << " of " << arena.capacity();
  semihost::line() << "s3gaze_cm7: stack used bytes " << s3gaze_stack_used() << " of " << s3gaze_stack_reserved();
  semihost::line() << "s3gaze_cm7: calibration loop instructions " << (2ull * cal_n + 1) << " ticks " << cal_ticks;
  semihost::line() << "s3gaze_cm7: init ticks " << init_ticks << " process ticks sum " << ticks_sum << " max "
                   << ticks_max;
  return 0;
}
