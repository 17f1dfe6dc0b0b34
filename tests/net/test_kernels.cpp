// SPDX-License-Identifier: MIT
// SIMD kernels against the scalar reference (sizes that are not multiples of any vector width),
// storage conversions, the fast-math error bound, allocation counting, compile-time checks.
#include <catch2/catch.hpp>

#include <s3gaze/core/rng.hpp>
#include <s3gaze/models/test_bilstm.hpp>
#include <s3gaze/models/test_lstm_h64.hpp>
#include <s3gaze/models/test_rhythm.hpp>
#include <s3gaze/net/net.hpp>

#include <cmath>
#include <memory>
#include <type_traits>

#include "net_test_util.hpp"
#include "support/alloc_counter.hpp"

using namespace s3gaze;
using net_test::max_abs_diff;

namespace {

// Fills a run-time weight table for model M with random weights U(-s, s), s = 1/sqrt(fan),
// (torch's default init scale); padded entries are random too (they must not leak into
// outputs). 16-bit tables get the same values rounded.
template <class M>
struct random_weights {
  std::vector<float> raw;
  net::weight_table table;
  explicit random_weights(std::uint64_t seed, float scale = 0.15f) : raw(M::weight_buffer_floats() + 16) {
    using S = typename M::storage;
    rng g(seed);
    float* p = raw.data();
    while (reinterpret_cast<std::uintptr_t>(p) % 64 != 0) ++p;
    table.count = M::k_tensors;
    table.storage = S::k_kind;
    for (std::size_t i = 0; i < M::k_tensors; ++i) {
      const std::size_t n = M::tensor_size(i);
      table.tensors[i] = p;
      table.sizes[i] = n;
      if (M::tensor_is_matrix(i) && sizeof(typename S::type) == 2) {
        auto* q = reinterpret_cast<std::uint16_t*>(p);
        for (std::size_t k = 0; k < n; ++k)
          q[k] = static_cast<std::uint16_t>(net::narrow<S>(static_cast<float>(g.uniform(-scale, scale))));
        p += net::pad_to((n + 1) / 2);
      } else {
        for (std::size_t k = 0; k < n; ++k) p[k] = static_cast<float>(g.uniform(-scale, scale));
        p += net::pad_to(n);
      }
    }
  }
};

std::vector<float> random_input(std::size_t n, std::uint64_t seed) {
  rng g(seed);
  std::vector<float> v(n);
  for (auto& x : v) x = static_cast<float>(g.normal(0.0, 1.0));
  return v;
}

// Same architecture with scalar and SIMD kernels, same weights: streaming and offline outputs.
template <class Kernels, class Storage, class Math, std::size_t In, std::size_t Out, class... Layers>
double compare_kernels_with(std::size_t frames, double tol) {
  using MS = net::basic_model<net::options<Storage, Math, net::scalar_kernels>, In, Out, Layers...>;
  using MV = net::basic_model<net::options<Storage, Math, Kernels>, In, Out, Layers...>;  random_weights<MS> w(77);
  auto ms = std::make_unique<MS>();
  auto mv = std::make_unique<MV>();
  REQUIRE(ms->bind(w.table) == status::ok);
  REQUIRE(mv->bind(w.table) == status::ok);
  const auto x = random_input(frames * In, 78);
  std::vector<float> ys(Out), yv(Out);
  double err = 0.0, mag = 0.0;
  std::size_t emitted = 0;
  for (std::size_t t = 0; t < frames; ++t) {
    const bool a = ms->forward(x.data() + t * In, ys.data());
    const bool b = mv->forward(x.data() + t * In, yv.data());
    REQUIRE(a == b);
    if (!a) continue;
    ++emitted;
    err = std::max(err, max_abs_diff(ys.data(), yv.data(), Out));
    for (float v : ys) mag = std::max(mag, static_cast<double>(std::fabs(v)));
  }
  REQUIRE(emitted == frames - MS::k_latency);
  std::vector<float> os(frames * Out), ov(frames * Out);
  net_test::aligned_buffer ws(MS::workspace_floats(frames));
  REQUIRE(ms->forward_sequence(x.data(), frames, os.data(), span<float>(ws.p, ws.n)) == status::ok);
  REQUIRE(mv->forward_sequence(x.data(), frames, ov.data(), span<float>(ws.p, ws.n)) == status::ok);
  const double err_off = max_abs_diff(os.data(), ov.data(), frames * Out);
  INFO(Kernels::k_name << " vs scalar: streaming " << err << ", offline " << err_off
                      << ", output magnitude " << mag);
  CHECK(mag > 0.05);  // the outputs are not trivially zero
  CHECK(err <= tol);
  CHECK(err_off <= tol);
  if constexpr (MS::k_causal) {
    // the block-wise offline path (no workspace) agrees with the whole-sequence one
    std::vector<float> oc(frames * Out);
    mv->forward_sequence(x.data(), frames, oc.data());
    CHECK(max_abs_diff(oc.data(), ov.data(), frames * Out) == 0.0);
  }
  return std::max(err, err_off);
}

template <class Storage, class Math, std::size_t In, std::size_t Out, class... Layers>
void compare_kernels(std::size_t frames, double tol) {
  compare_kernels_with<net::default_kernels, Storage, Math, In, Out, Layers...>(frames, tol);
}

}  // namespace

// 2e-6: both paths are float32; SIMD fuses multiply-adds and uses xsimd's exp/tanh (1-2 ulp),
// scalar rounds every product; the difference after 300 recurrent frames was measured at
// ~2e-7 on AVX-512 (printed on failure).
TEST_CASE("simd kernels match the scalar reference (fp32, odd sizes)", "[net][simd]") {
  INFO("kernels: " << net::active_isa_name());
  compare_kernels<net::fp32, net::exact_math, 65, 37, net::lstm<65, 37>>(300, 2e-6);
  compare_kernels<net::fp32, net::exact_math, 65, 37, net::gru<65, 37>>(300, 2e-6);
  compare_kernels<net::fp32, net::exact_math, 65, 5, net::dense<65, 37, net::relu>,
                  net::dense<37, 5, net::sigmoid>>(300, 2e-6);
  compare_kernels<net::fp32, net::exact_math, 13, 74, net::bidirectional<net::gru<13, 37>, 3>>(300, 2e-6);
  compare_kernels<net::fp32, net::exact_math, 37, 3, net::attention<37, 9, 1, 2>, net::dense<37, 3>>(300, 2e-6);
  compare_kernels<net::fp32, net::exact_math, 9, 3, net::bidirectional<net::lstm<9, 18>, 2>,
                  net::attention<36, 7, 3, 1>, net::dense<36, 3>>(300, 2e-6);
  // Head widths that are a multiple of the vector width take the vectorised streaming
  // attention (transposed key ring): models::rhythm_v1's shape, and a window that is not a
  // multiple of 16 (padded, masked slots).
  compare_kernels<net::fp32, net::exact_math, 73, 3, net::bidirectional<net::lstm<73, 16>, 8>,
                  net::attention<32, 32, 2, 8>, net::dense<32, 3>>(300, 2e-6);
  compare_kernels<net::fp32, net::exact_math, 32, 3, net::attention<32, 21, 2, 3>, net::dense<32, 3>>(300, 2e-6);
}

TEST_CASE("simd kernels match the scalar reference (16-bit storage, fast math)", "[net][simd][storage]") {
  compare_kernels<net::bf16, net::exact_math, 65, 37, net::lstm<65, 37>>(300, 2e-6);
  compare_kernels<net::fp16, net::exact_math, 65, 37, net::gru<65, 37>>(300, 2e-6);
  compare_kernels<net::fp16, net::fast_math, 65, 1, net::lstm<65, 64>, net::dense<64, 1, net::sigmoid>>(300, 2e-6);
}

#if S3GAZE_NET_HAS_BF16DOT
// bf16dot_kernels also round the inputs of every mat-vec (x, h) to bf16 (relative error
// <= 2^-9), so they differ from the scalar bf16 reference (which multiplies float inputs) by
// far more than float rounding. Tolerance 1e-2 absolute on outputs of magnitude <= 1 (tanh/
// sigmoid/h) after 300 frames with weights U(-0.15, 0.15); measured values are printed.
// What the parity means for this policy is checked against torch in test_parity.cpp.
TEST_CASE("bf16 dot-product kernels track the scalar bf16 reference (odd sizes)", "[net][simd][bf16dot]") {
  double e[6];
  e[0] = compare_kernels_with<net::bf16dot_kernels, net::bf16, net::exact_math, 65, 37, net::lstm<65, 37>>(300, 1e-2);
  e[1] = compare_kernels_with<net::bf16dot_kernels, net::bf16, net::exact_math, 65, 37, net::gru<65, 37>>(300, 1e-2);
  e[2] = compare_kernels_with<net::bf16dot_kernels, net::bf16, net::exact_math, 65, 5, net::dense<65, 37, net::relu>,
                              net::dense<37, 5, net::sigmoid>>(300, 1e-2);
  e[3] = compare_kernels_with<net::bf16dot_kernels, net::bf16, net::exact_math, 13, 74,
                              net::bidirectional<net::gru<13, 37>, 3>>(300, 1e-2);
  e[4] = compare_kernels_with<net::bf16dot_kernels, net::bf16, net::exact_math, 37, 3, net::attention<37, 9, 1, 2>,
                              net::dense<37, 3>>(300, 1e-2);
  e[5] = compare_kernels_with<net::bf16dot_kernels, net::bf16, net::exact_math, 65, 1, net::lstm<65, 64>,
                              net::dense<64, 1, net::sigmoid>>(300, 1e-2);
  WARN("bf16dot vs scalar bf16 max abs difference: lstm(65,37) " << e[0] << ", gru " << e[1] << ", dense " << e[2]
       << ", bigru " << e[3] << ", attention " << e[4] << ", lstm(65,64)+dense " << e[5]);
#if defined(S3GAZE_DISPATCH) && S3GAZE_DISPATCH
  // a dispatched build on a table without AVX-512 BF16 runs the ordinary bf16 kernels
  if (!dispatch::table().gemv_bf16dot[0]) return;
#endif
  for (double v : e) CHECK(v > 1e-6);  // the inputs really are rounded (not the widening path)
}
#endif

TEST_CASE("16-bit conversions: exact widening, round-to-nearest-even narrowing", "[net][storage]") {
  rng g(5);
  for (int i = 0; i < 20000; ++i) {
    const float v = static_cast<float>(g.normal(0.0, 1.0) * std::pow(10.0, g.uniform(-6.0, 4.0)));
    const float hb = net::widen<net::bf16>(std::vector<std::uint16_t>{net::narrow<net::bf16>(v)}.data(), 0);
    const float hh = net::widen<net::fp16>(std::vector<std::uint16_t>{net::narrow<net::fp16>(v)}.data(), 0);
    CHECK(std::fabs(hb - v) <= std::fabs(v) * (1.0f / 256.0f));
    if (std::fabs(v) > 6.2e-5f && std::fabs(v) < 65000.0f) {
      CHECK(std::fabs(hh - v) <= std::fabs(v) * (1.0f / 2048.0f));
    } else if (std::fabs(v) <= 6.2e-5f) {
      CHECK(std::fabs(hh - v) <= 3.0e-8f);  // subnormal half spacing 2^-24 / 2
    }
  }
  // exact cases
  CHECK(net::detail::float_to_half(1.0f) == 0x3c00);
  CHECK(net::detail::float_to_half(-2.0f) == 0xc000);
  CHECK(net::detail::float_to_half(65504.0f) == 0x7bff);
  CHECK(net::detail::float_to_half(1e6f) == 0x7c00);
  CHECK(net::detail::half_to_float(0x0001) == std::ldexp(1.0f, -24));
  CHECK(net::detail::float_to_half(std::ldexp(1.0f, -24)) == 0x0001);
  CHECK(net::detail::float_to_bf16(1.0f) == 0x3f80);
  CHECK(net::detail::float_to_bf16(1.00390625f) == 0x3f80);  // tie -> even
  CHECK(net::detail::float_to_bf16(1.01171875f) == 0x3f82);  // tie -> even (up)
#if S3GAZE_NET_HAS_SIMD
  // SIMD widening = scalar widening, every 16-bit pattern that is a finite number
  alignas(64) std::uint16_t bits[net::k_pad];
  alignas(64) float out[net::simd::k_width];
  for (std::uint32_t base = 0; base < 65536; base += net::k_pad) {
    for (std::size_t k = 0; k < net::k_pad; ++k) bits[k] = static_cast<std::uint16_t>(base + k);
    for (std::size_t off = 0; off < net::k_pad; off += net::simd::k_width) {
      net::simd::load<net::bf16>(bits + off).store_aligned(out);
      for (std::size_t k = 0; k < net::simd::k_width; ++k) {
        const float ref = net::detail::bf16_to_float(bits[off + k]);
        if (std::isnan(ref)) CHECK(std::isnan(out[k])); else REQUIRE(out[k] == ref);
      }
      net::simd::load<net::fp16>(bits + off).store_aligned(out);
      for (std::size_t k = 0; k < net::simd::k_width; ++k) {
        const float ref = net::detail::half_to_float(bits[off + k]);
        if (std::isnan(ref)) CHECK(std::isnan(out[k])); else REQUIRE(out[k] == ref);
      }
    }
  }
#endif
}

TEST_CASE("fast math error bound (and exact math accuracy)", "[net][activations]") {
  double e_ft = 0, e_fs = 0, e_et = 0, e_es = 0, v_ft = 0, v_fs = 0, v_et = 0, v_es = 0;
#if S3GAZE_NET_HAS_SIMD
  constexpr std::size_t W = net::simd::k_width;
  alignas(64) float xin[W], o1[W], o2[W], o3[W], o4[W];
#endif
  for (long i = -200000; i <= 200000; ++i) {
    const float x = static_cast<float>(i) * 1e-4f;
    const double t = std::tanh(static_cast<double>(x)), s = 1.0 / (1.0 + std::exp(-static_cast<double>(x)));
    e_ft = std::max(e_ft, std::fabs(net::fast_math::tanh(x) - t));
    e_fs = std::max(e_fs, std::fabs(net::fast_math::sigmoid(x) - s));
    e_et = std::max(e_et, std::fabs(net::exact_math::tanh(x) - t));
    e_es = std::max(e_es, std::fabs(net::exact_math::sigmoid(x) - s));
#if S3GAZE_NET_HAS_SIMD
    xin[static_cast<std::size_t>(i + 200000) % W] = x;
    if (static_cast<std::size_t>(i + 200000) % W == W - 1) {
      const auto b = net::simd::batch::load_aligned(xin);
      net::fast_math::tanh(b).store_aligned(o1);
      net::fast_math::sigmoid(b).store_aligned(o2);
      net::exact_math::tanh(b).store_aligned(o3);
      net::exact_math::sigmoid(b).store_aligned(o4);
      for (std::size_t k = 0; k < W; ++k) {
        const double tk = std::tanh(static_cast<double>(xin[k]));
        const double sk = 1.0 / (1.0 + std::exp(-static_cast<double>(xin[k])));
        v_ft = std::max(v_ft, std::fabs(o1[k] - tk));
        v_fs = std::max(v_fs, std::fabs(o2[k] - sk));
        v_et = std::max(v_et, std::fabs(o3[k] - tk));
        v_es = std::max(v_es, std::fabs(o4[k] - sk));
      }
    }
#endif
  }
  INFO("scalar fast tanh " << e_ft << " sigmoid " << e_fs << "; exact tanh " << e_et
                           << " sigmoid " << e_es << "; simd fast tanh " << v_ft << " sigmoid "
                           << v_fs << "; simd exact tanh " << v_et << " sigmoid " << v_es);
  CHECK(e_ft <= 1e-6);
  CHECK(e_fs <= 1e-6);
  CHECK(v_ft <= 1e-6);
  CHECK(v_fs <= 1e-6);
  CHECK(e_et <= 2e-7);
  CHECK(e_es <= 2e-7);
  CHECK(v_et <= 2e-7);
  CHECK(v_es <= 2e-7);
  // print the measured values in the log (for the documentation)
  WARN("activation max abs error: scalar fast tanh " << e_ft << " sigmoid " << e_fs
                                                     << "; simd fast tanh " << v_ft << " sigmoid " << v_fs
                                                     << "; exact scalar " << e_et << "/" << e_es
                                                     << ", simd " << v_et << "/" << v_es);
}

TEST_CASE("forward, offline and the streaming bidirectional window do not allocate", "[net][alloc]") {
  using M = models::test_lstm_h64::model;
  using B = models::test_bilstm::model;
  using R = models::test_rhythm::model;
  auto m = std::make_unique<M>();
  auto b = std::make_unique<B>();
  auto r = std::make_unique<R>();
  m->bind<models::test_lstm_h64>();
  b->bind<models::test_bilstm>();
  r->bind<models::test_rhythm>();
  const auto x = random_input(200 * 65, 3);
  std::vector<float> y(200 * 24);
  net_test::aligned_buffer ws(R::workspace_floats(200));
  net_test::aligned_buffer wsb(B::workspace_floats(200));
  int emitted = 0;
  {
    s3gaze_test::alloc_guard g;
    for (int t = 0; t < 200; ++t) {
      emitted += m->forward(x.data() + t * 65, y.data()) ? 1 : 0;
      emitted += b->forward(x.data() + t * 10, y.data()) ? 1 : 0;  // window of 4 + 1 frames
      emitted += r->forward(x.data() + t * 8, y.data()) ? 1 : 0;
    }
    m->forward_sequence(x.data(), 200, y.data());
    (void)b->forward_sequence(x.data(), 200, y.data(), span<float>(wsb.p, wsb.n));
    (void)r->forward_sequence(x.data(), 200, y.data(), span<float>(ws.p, ws.n));
    m->reset();
    CHECK(g.count() == 0);
  }
  CHECK(emitted == 200 + 196 + 194);
}

TEST_CASE("model contracts: latency, workspace checks, noexcept", "[net][model]") {
  using M = models::test_lstm_h64::model;
  using R = models::test_rhythm::model;
  static_assert(M::k_latency == 0 && M::k_causal, "");
  static_assert(R::k_latency == 6 && !R::k_causal, "");
  static_assert(noexcept(std::declval<M&>().forward(nullptr, nullptr)), "forward is noexcept");
  static_assert(M::tensor_size(0) == 65 * 256 && M::tensor_is_matrix(0) && !M::tensor_is_matrix(2), "");
  static_assert(M::k_tensors == 5, "");
  auto r = std::make_unique<R>();
  r->bind<models::test_rhythm>();
  std::vector<float> x(80 * 8, 0.5f), y(80 * 3);
  net_test::aligned_buffer ws(R::workspace_floats(80));
  CHECK(r->forward_sequence(x.data(), 80, y.data(), span<float>(ws.p, ws.n - 1)) == status::invalid_argument);
  CHECK(r->forward_sequence(x.data(), 80, y.data(), span<float>(ws.p + 1, ws.n - 1)) == status::invalid_argument);
  CHECK(r->forward_sequence(x.data(), 80, y.data(), span<float>(ws.p, ws.n)) == status::ok);
  // determinism: the same input gives bit-identical output
  std::vector<float> y2(80 * 3);
  CHECK(r->forward_sequence(x.data(), 80, y2.data(), span<float>(ws.p, ws.n)) == status::ok);
  CHECK(y == y2);
}
