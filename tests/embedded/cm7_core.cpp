// SPDX-License-Identifier: MIT
// Compiled for a bare-metal Cortex-M7 (arm-none-eabi-g++, hard float, -fno-exceptions
// -fno-rtti, no SIMD: xsimd finds no supported instruction set and the scalar kernels are
// used) by scripts/build-embedded.sh. It includes every core header (everything but io/),
// instantiates the main templates and runs an embedded-weight LSTM with 16-bit (bf16)
// tables, proving the core builds for an embedded target with no ML runtime.
#include <s3gaze/s3gaze.hpp>
#include <s3gaze/audio/audio.hpp>
#include <s3gaze/eval/eval.hpp>
#include <s3gaze/net/net.hpp>
#include <s3gaze/pipeline/pipeline.hpp>
#include <s3gaze/models/test_lstm_h64_bf16.hpp>

namespace {
struct bf16_options : s3gaze::net::default_options {
  using storage = s3gaze::net::bf16;  // half the flash and RAM bandwidth of fp32 tables
};
using small_net = s3gaze::net::basic_model<bf16_options, 65, 1, s3gaze::net::lstm<65, 64>,
                                           s3gaze::net::dense<64, 1, s3gaze::net::sigmoid>>;
}  // namespace

extern "C" int s3gaze_cm7_entry(unsigned seed) {
  s3gaze::rng r(seed);
  s3gaze::static_vector<float, 16> v;
  s3gaze::ring_buffer<float, 8> rb;
  for (int i = 0; i < 16; ++i) {
    v.push_back(static_cast<float>(r.normal()));
    rb.push_overwrite(static_cast<float>(r.gamma(1.2394, 0.188)));
  }
  static small_net net;  // state lives in the object: static storage, no heap
  net.bind<s3gaze::models::test_lstm_h64_bf16>();
  float in[65], out = 0.f, acc = 0.f;
  for (int t = 0; t < 10; ++t) {
    for (float& x : in) x = static_cast<float>(r.normal());
    net.forward(in, &out);
    acc += out;
  }
  for (float x : v) acc += x;
  return static_cast<int>(acc * 1000.f) + static_cast<int>(rb.size());
}

int main() { return s3gaze_cm7_entry(7u) == 0x7fffffff ? 1 : 0; }
