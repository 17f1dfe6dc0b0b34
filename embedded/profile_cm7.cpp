// SPDX-License-Identifier: MIT
// embedded/profile_cm7.cpp: per-stage instruction counts of embedded_config's components on the
// Cortex-M7 image (qemu mps2-an500, -icount shift=0, SysTick; as main_cm7.cpp). Not the
// pipeline: its slots run standalone, per 10 ms hop of s3gaze_in.raw, for both agents:
//   features  audio front end, push(160) + pull (MFCC, filterbanks, SSC, mel, pitch, VAD)
//   aversion  aversion_v1 forward on the assembled 134 inputs (own + partner frame)
//   rhythm    the rhythm slot: push_ahead (rhythm_v1 network + speech events) + step (drift, speed gain)
//   (and one agent's front end without its pitch path, for the pitch path's share)
// The planner and the animator (IK, motion, blinks) are the pipeline's total (main_cm7.cpp)
// minus these. Built by scripts/build-embedded.sh with PROFILE=1; prints a table.
#include <cstddef>
#include <cstdint>

#include "clip_run.hpp"
#include "semihost.hpp"

namespace {
namespace er = s3gaze::embedded_run;
using cfg = er::config;

volatile std::uint32_t* const k_syst_csr = reinterpret_cast<volatile std::uint32_t*>(0xE000E010u);
volatile std::uint32_t* const k_syst_rvr = reinterpret_cast<volatile std::uint32_t*>(0xE000E014u);
volatile std::uint32_t* const k_syst_cvr = reinterpret_cast<volatile std::uint32_t*>(0xE000E018u);
inline std::uint32_t now() noexcept { return *k_syst_cvr; }
inline std::uint32_t since(std::uint32_t t0) noexcept { return (t0 - now()) & 0x00FFFFFFu; }

cfg::features g_fx[2];
// The front end without its pitch path (f0 = 0; the default models read f0): its cost only.
struct no_pitch_policy : s3gaze::pipeline::embedded::features_policy {
  static constexpr bool pitch = false;
};
s3gaze::pipeline::audio_features<no_pitch_policy> g_fx_np;
cfg::aversion g_av[2];
cfg::rhythm g_rh[2];
}  // namespace

extern "C" void s3gaze_exit(int code) { semihost::exit(code); }
extern "C" int __aeabi_atexit(void*, void (*)(void*), void*) { return 0; }
void operator delete(void*) noexcept { semihost::exit(4); }
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }
extern "C" void HardFault_Handler() {
  semihost::puts("s3gaze_profile: hard fault\n");
  semihost::exit(3);
}

int main() {
  *k_syst_rvr = 0x00FFFFFFu;
  *k_syst_cvr = 0;
  *k_syst_csr = 0x5u;
  const int in = semihost::open("s3gaze_in.raw", 1);
  if (in < 0) return 2;
  const std::size_t hops = static_cast<std::size_t>(semihost::flen(in)) / (er::k_hop * 4);
  for (int a = 0; a < 2; ++a) {
    g_fx[a].reset();
    g_av[a].reset(1);
    g_rh[a].reset(2);
  }
  std::int16_t pcm[er::k_hop * 2];
  float x[2][er::k_hop];
  s3gaze::audio::feature_frame f[2];
  alignas(64) float feat[s3gaze::gaze::k_aversion_feature_count];
  std::uint64_t t_fx = 0, t_av = 0, t_rh = 0, t_np = 0;
  g_fx_np.reset();
  std::size_t frames = 0;
  for (std::size_t h = 0; h < hops; ++h) {
    if (semihost::read(in, pcm, sizeof(pcm)) != 0) return 2;
    er::to_float(pcm, er::k_hop, x[0], x[1]);
    std::uint32_t t0 = now();
    bool got[2];
    for (int a = 0; a < 2; ++a) {
      g_fx[a].push(x[a], er::k_hop);
      got[a] = g_fx[a].pull(f[a]);
    }
    t_fx += since(t0);
    {
      s3gaze::audio::feature_frame g;
      const std::uint32_t t1 = now();
      g_fx_np.push(x[0], er::k_hop);
      (void)g_fx_np.pull(g);
      t_np += since(t1);
    }
    if (!got[0] || !got[1]) continue;
    ++frames;
    s3gaze::gaze::turn_timing tt;
    t0 = now();
    float p = 0.f;
    for (int a = 0; a < 2; ++a) {
      tt.own_speaking = f[a].speech;
      tt.partner_speaking = f[1 - a].speech;
      s3gaze::gaze::assemble_aversion_features(f[a], f[1 - a], tt, feat);
      p += g_av[a](feat);
    }
    t_av += since(t0);
    t0 = now();
    s3gaze::ik::head_anglesf off;
    for (int a = 0; a < 2; ++a) {
      g_rh[a].push_ahead(f[a]);
      g_rh[a].step(f[a], off);
    }
    t_rh += since(t0);
    if (!(p == p) || !(off.pitch == off.pitch)) return 1;
  }
  // 40 instructions per tick (main_cm7.cpp's calibration; -icount shift=0, 25 MHz SysTick).
  semihost::line() << "s3gaze_profile: hops " << hops << " feature frames " << frames;
  semihost::line() << "s3gaze_profile: instructions per hop, both agents: features " << (t_fx * 40 / hops)
                   << " aversion " << (frames ? t_av * 40 / frames : 0) << " rhythm "
                   << (frames ? t_rh * 40 / frames : 0);
  semihost::line() << "s3gaze_profile: one agent's front end without the pitch path " << (t_np * 40 / hops);
  return 0;
}
