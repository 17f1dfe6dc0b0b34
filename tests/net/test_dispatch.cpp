// SPDX-License-Identifier: MIT
// Run-time ISA dispatch (net/simd/dispatch.hpp): only in a dispatched build (S3GAZE_DISPATCH,
// the default build of the project's programs on x86-64). Every table this CPU can run is
// exercised here, whatever S3GAZE_ISA says; the other net/audio/pipeline tests run on the
// active table (CTest runs them once per forced instruction set, see cmake/dispatch_tests.cmake).
#include <catch2/catch.hpp>

#include <s3gaze/audio/fft.hpp>
#include <s3gaze/core/rng.hpp>
#include <s3gaze/net/net.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#if defined(S3GAZE_DISPATCH) && S3GAZE_DISPATCH
using namespace s3gaze;
namespace dsp = s3gaze::dispatch;

namespace {

const dsp::isa k_all[] = {dsp::isa::sse2, dsp::isa::avx2, dsp::isa::avx512, dsp::isa::avx512bf16,
                          dsp::isa::neon};

struct aligned_vec {
  std::vector<float> raw;
  float* p;
  explicit aligned_vec(std::size_t n) : raw(n + 16, 0.0f) {
    p = raw.data();
    while (reinterpret_cast<std::uintptr_t>(p) % 64 != 0) ++p;
  }
};

void fill(float* p, std::size_t n, std::uint64_t seed, double s) {
  rng g(seed);
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<float>(g.uniform(-s, s));
}

// Restores the table that was active when the test started.
struct restore_isa {
  dsp::isa was = dsp::active_isa();
  ~restore_isa() { dsp::force_isa(was); }
};

}  // namespace

TEST_CASE("dispatch: the active table is the forced or the best one", "[net][dispatch]") {
  const dsp::isa a = dsp::active_isa();
  INFO("active " << dsp::isa_name(a) << ", best " << dsp::isa_name(dsp::best_isa()));
  REQUIRE(dsp::isa_supported(a));
  const char* e = std::getenv("S3GAZE_ISA");
  const dsp::isa want = dsp::parse_isa(e);
  if (want != dsp::isa::none && dsp::isa_supported(want)) {
    CHECK(a == want);
  } else {
    CHECK(a == dsp::best_isa());
  }
  CHECK(std::strcmp(net::active_isa_name(), dsp::isa_name(a)) == 0);
  CHECK(dsp::parse_isa("avx3") == dsp::isa::none);
  CHECK(dsp::isa_supported(dsp::isa::none) == false);
#if defined(__x86_64__)
  CHECK(dsp::isa_supported(dsp::isa::sse2));
  CHECK_FALSE(dsp::force_isa(dsp::isa::neon));  // refused, nothing changes
  CHECK(dsp::active_isa() == a);
#endif
}

// Each table's mat-vec against the scalar reference on sizes that exercise every block and
// tail shape (rows 16 .. 1040, forward and reversed column order, two inputs); the sse2 table
// is the baseline compile of the same source, so it must equal simd_kernels bit for bit.
TEST_CASE("dispatch: every table this CPU runs matches the scalar reference", "[net][dispatch]") {
  restore_isa keep;
  const std::size_t rows_list[] = {16, 48, 112, 256, 272, 400, 1040};
  const std::size_t n1 = 65, n2 = 37;
  int tested = 0;
  for (dsp::isa i : k_all) {
    if (!dsp::isa_supported(i)) continue;
    REQUIRE(dsp::force_isa(i));
    ++tested;
    const dsp::kernel_table& t = dsp::table();
    REQUIRE(t.id == i);
    for (std::size_t rows : rows_list) {
      aligned_vec w1(rows * n1), w2(rows * n2), x1(n1), x2(n2), init(rows), y(rows), r(rows), b(rows);
      fill(w1.p, rows * n1, 1, 0.15);
      fill(w2.p, rows * n2, 2, 0.15);
      fill(x1.p, n1, 3, 1.0);
      fill(x2.p, n2, 4, 1.0);
      fill(init.p, rows, 5, 0.5);
      // reference with run-time rows: the scalar loops
      for (std::size_t k = 0; k < rows; ++k) {
        double s = init.p[k];
        for (std::size_t j = 0; j < n1; ++j) s += static_cast<double>(w1.p[j * rows + k]) * x1.p[j];
        for (std::size_t j = 0; j < n2; ++j) s += static_cast<double>(w2.p[j * rows + k]) * x2.p[j];
        r.p[k] = static_cast<float>(s);
      }
      for (int rev = 0; rev < 2; ++rev) {
        t.gemv[0][rev](rows, y.p, init.p, w1.p, x1.p, n1, w2.p, x2.p, n2);
        double err = 0.0;
        for (std::size_t k = 0; k < rows; ++k) err = std::max(err, std::fabs(double(y.p[k]) - r.p[k]));
        INFO(t.name << " rows " << rows << " rev " << rev);
        CHECK(err <= 2e-5);
#if defined(__x86_64__)
        if (i == dsp::isa::sse2 && rows == 256) {  // the baseline compile: identical bits
          aligned_vec z(rows);
          if (rev)
            net::simd_kernels::gemv2<net::fp32, 256, true>(z.p, init.p, w1.p, x1.p, n1, w2.p, x2.p, n2);
          else
            net::simd_kernels::gemv2<net::fp32, 256, false>(z.p, init.p, w1.p, x1.p, n1, w2.p, x2.p, n2);
          CHECK(std::memcmp(z.p, y.p, rows * sizeof(float)) == 0);
        }
#endif
      }
      // block mat-mat (4-frame blocks and single frames): every frame equals the reference
      const std::size_t frames = 7;
      aligned_vec X(frames * n1), Y(frames * rows);
      fill(X.p, frames * n1, 6, 1.0);
      t.gemm[0](rows, Y.p, init.p, w1.p, X.p, n1, n1, frames);
      double err = 0.0;
      for (std::size_t f = 0; f < frames; ++f)
        for (std::size_t k = 0; k < rows; ++k) {
          double s = init.p[k];
          for (std::size_t j = 0; j < n1; ++j) s += static_cast<double>(w1.p[j * rows + k]) * X.p[f * n1 + j];
          err = std::max(err, std::fabs(s - Y.p[f * rows + k]));
        }
      INFO(t.name << " gemm rows " << rows);
      CHECK(err <= 2e-5);
    }
  }
  CHECK(tested >= 1);
}

// A recurrent model on every table: within float rounding of the scalar reference, and
// bit-identical when run twice (determinism for one build and one CPU path).
TEST_CASE("dispatch: models on every table are deterministic and within 2e-6 of scalar", "[net][dispatch]") {
  restore_isa keep;
  using opts_s = net::options<net::fp32, net::exact_math, net::scalar_kernels>;
  using opts_d = net::options<net::fp32, net::exact_math, net::dispatch_kernels>;
  using MS = net::basic_model<opts_s, 73, 3, net::bidirectional<net::lstm<73, 16>, 8>,
                              net::attention<32, 32, 2, 8>, net::dense<32, 3>>;
  using MD = net::basic_model<opts_d, 73, 3, net::bidirectional<net::lstm<73, 16>, 8>,
                              net::attention<32, 32, 2, 8>, net::dense<32, 3>>;
  std::vector<float> raw(MS::weight_buffer_floats() + 16);
  float* p = raw.data();
  while (reinterpret_cast<std::uintptr_t>(p) % 64 != 0) ++p;
  net::weight_table table;
  table.count = MS::k_tensors;
  table.storage = net::storage_kind::fp32;
  rng g(11);
  for (std::size_t i = 0; i < MS::k_tensors; ++i) {
    table.tensors[i] = p;
    table.sizes[i] = MS::tensor_size(i);
    for (std::size_t k = 0; k < MS::tensor_size(i); ++k) p[k] = static_cast<float>(g.uniform(-0.15, 0.15));
    p += net::pad_to(MS::tensor_size(i));
  }
  const std::size_t frames = 200;
  std::vector<float> x(frames * 73);
  for (auto& v : x) v = static_cast<float>(g.normal(0.0, 1.0));
  auto ms = std::make_unique<MS>();
  REQUIRE(ms->bind(table) == status::ok);
  std::vector<float> ref(frames * 3, 0.0f);
  std::vector<float> y(3);
  for (std::size_t t = 0; t < frames; ++t)
    if (ms->forward(x.data() + t * 73, y.data())) std::copy(y.begin(), y.end(), ref.begin() + t * 3);
  int tested = 0;
  for (dsp::isa i : k_all) {
    if (!dsp::isa_supported(i)) continue;
    REQUIRE(dsp::force_isa(i));
    ++tested;
    std::vector<float> out[2];
    for (int run = 0; run < 2; ++run) {
      auto md = std::make_unique<MD>();
      REQUIRE(md->bind(table) == status::ok);
      out[run].assign(frames * 3, 0.0f);
      for (std::size_t t = 0; t < frames; ++t)
        if (md->forward(x.data() + t * 73, y.data())) std::copy(y.begin(), y.end(), out[run].begin() + t * 3);
    }
    double err = 0.0, mag = 0.0;
    for (std::size_t k = 0; k < ref.size(); ++k) {
      err = std::max(err, std::fabs(double(out[0][k]) - ref[k]));
      mag = std::max(mag, std::fabs(double(ref[k])));
    }
    INFO(dsp::isa_name(i) << ": max |dispatch - scalar| " << err << ", magnitude " << mag);
    CHECK(mag > 0.05);
    CHECK(err <= 2e-6);
    CHECK(std::memcmp(out[0].data(), out[1].data(), out[0].size() * sizeof(float)) == 0);
  }
  CHECK(tested >= 1);
}

// The FFT gives the same bits on every instruction set (audio/fft.hpp): every table's copy
// equals the baseline compile of the same code, for both sizes and both entry points.
TEST_CASE("dispatch: the FFT of every table equals the baseline FFT bit for bit", "[audio][dispatch]") {
  restore_isa keep;
  auto f512 = std::make_unique<audio::real_fft<512>>();
  auto f256 = std::make_unique<audio::real_fft<256>>();
  alignas(64) float e[256], o[256], p_ref[257], p[257], re_ref[257], im_ref[257], re[257], im[257];
  fill(e, 256, 21, 3000.0);
  fill(o, 256, 22, 3000.0);
  f512->power_eo_local(e, o, p_ref, 1.0f / 512.0f);
  f512->forward_eo_local(e, o, re_ref, im_ref);
  alignas(64) float p2_ref[129], re2_ref[129], im2_ref[129], p2[129], re2[129], im2[129];
  f256->power_eo_local(e, o, p2_ref, 1.0f);
  f256->forward_eo_local(e, o, re2_ref, im2_ref);
  int tested = 0;
  for (dsp::isa i : k_all) {
    if (!dsp::isa_supported(i)) continue;
    REQUIRE(dsp::force_isa(i));
    ++tested;
    INFO(dsp::isa_name(i));
    f512->power_eo(e, o, p, 1.0f / 512.0f);
    f512->forward_eo(e, o, re, im);
    f256->power_eo(e, o, p2, 1.0f);
    f256->forward_eo(e, o, re2, im2);
    CHECK(std::memcmp(p, p_ref, sizeof p) == 0);
    CHECK(std::memcmp(re, re_ref, sizeof re) == 0);
    CHECK(std::memcmp(im, im_ref, sizeof im) == 0);
    CHECK(std::memcmp(p2, p2_ref, sizeof p2) == 0);
    CHECK(std::memcmp(re2, re2_ref, sizeof re2) == 0);
    CHECK(std::memcmp(im2, im2_ref, sizeof im2) == 0);
  }
  CHECK(tested >= 1);
}
#endif
