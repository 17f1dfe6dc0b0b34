// Compiled for a bare-metal Cortex-M7 (arm-none-eabi-g++, hard float, -fno-exceptions
// -fno-rtti, no SIMD: xsimd finds no supported instruction set and the scalar paths are
// used) by scripts/build-embedded.sh. It includes every core header and instantiates the
// main templates, proving the core builds for an embedded target with no ML runtime.
#include <s3gaze/s3gaze.hpp>

extern "C" int s3gaze_cm7_entry(unsigned seed) {
  s3gaze::rng r(seed);
  s3gaze::static_vector<float, 16> v;
  s3gaze::ring_buffer<float, 8> rb;
  for (int i = 0; i < 16; ++i) {
    v.push_back(static_cast<float>(r.normal()));
    rb.push_overwrite(static_cast<float>(r.gamma(1.2394, 0.188)));
  }
  float acc = 0.f;
  for (float x : v) acc += x;
  return static_cast<int>(acc * 1000.f) + static_cast<int>(rb.size());
}
