// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <vector>

#include <s3gaze/core/rng.hpp>

#include "rng_golden.hpp"

namespace {
std::uint64_t fnv(std::uint64_t h, double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, 8);
  for (int i = 0; i < 8; ++i) {
    h ^= (b >> (8 * i)) & 0xff;
    h *= 0x100000001b3ull;
  }
  return h;
}
// Kolmogorov–Smirnov statistic of samples against a CDF.
double ks_stat(std::vector<double> x, const std::function<double(double)>& cdf) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double F = cdf(x[i]);
    d = std::max({d, F - i / n, (i + 1) / n - F});
  }
  return d;
}
// Regularised lower incomplete gamma P(a, x) (series / continued fraction, Numerical Recipes).
double gamma_p(double a, double x) {
  if (x <= 0) return 0;
  const double gln = std::lgamma(a);
  if (x < a + 1) {
    double ap = a, sum = 1.0 / a, del = sum;
    for (int n = 0; n < 500; ++n) {
      ap += 1;
      del *= x / ap;
      sum += del;
      if (std::fabs(del) < std::fabs(sum) * 1e-15) break;
    }
    return sum * std::exp(-x + a * std::log(x) - gln);
  }
  double b = x + 1 - a, c = 1e300, d = 1 / b, h = d;
  for (int i = 1; i < 500; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::fabs(d) < 1e-300) d = 1e-300;
    c = b + an / c;
    if (std::fabs(c) < 1e-300) c = 1e-300;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1) < 1e-15) break;
  }
  return 1 - std::exp(-x + a * std::log(x) - gln) * h;
}
// 99.9% critical value of the one-sample KS statistic: 1.949 / sqrt(n).
double ks_crit(std::size_t n) { return 1.949 / std::sqrt(static_cast<double>(n)); }
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}
double var(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return s / (v.size() - 1);
}
}  // namespace

TEST_CASE("det_log and det_exp agree with libm within 1 ulp-ish", "[core][math]") {
  s3gaze::rng r(7);
  for (int i = 0; i < 200000; ++i) {
    const double x = std::ldexp(r.uniform_pos(), static_cast<int>(r.uniform_int(200)) - 100);
    const double a = s3gaze::det_log(x), b = std::log(x);
    REQUIRE(std::fabs(a - b) <= 2 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::fabs(b)));
    const double y = r.uniform(-700, 700);
    const double e1 = s3gaze::det_exp(y), e2 = std::exp(y);
    REQUIRE(std::fabs(e1 - e2) <= 2 * std::numeric_limits<double>::epsilon() * e2);
  }
  REQUIRE(s3gaze::det_log(1.0) == 0.0);
  REQUIRE(std::isinf(s3gaze::det_log(0.0)));
  REQUIRE(std::isnan(s3gaze::det_log(-1.0)));
  REQUIRE(s3gaze::det_exp(0.0) == 1.0);
  REQUIRE(s3gaze::det_exp(-1000.0) == 0.0);
  REQUIRE(std::isinf(s3gaze::det_exp(1000.0)));
}

// The same seed must give the same bits on every platform: these hashes were recorded on
// x86-64 (libstdc++) and the aarch64 build checks them under qemu-aarch64 in CI.
TEST_CASE("rng sequences are bit-identical across platforms", "[core][rng][determinism]") {
  s3gaze::rng r(20240722);
  std::uint64_t h_u64 = 0xcbf29ce484222325ull, h_uni = h_u64, h_norm = h_u64, h_gamma = h_u64,
                h_logn = h_u64, h_cat = h_u64, h_sg = h_u64;
  const double w[5] = {0.1, 0.0, 2.5, 1.0, 0.4};
  for (int i = 0; i < 10000; ++i) {
    h_u64 = fnv(h_u64, static_cast<double>(r.next_u64() >> 11));
    h_uni = fnv(h_uni, r.uniform());
    h_norm = fnv(h_norm, r.normal(1.0, 2.0));
    h_gamma = fnv(h_gamma, r.gamma(0.7 + (i % 5), 1.3));
    h_logn = fnv(h_logn, r.lognormal(0.731, 1.09));
    h_cat = fnv(h_cat, static_cast<double>(r.categorical(s3gaze::span<const double>(w))));
    h_sg = fnv(h_sg, r.shifted_gamma(1.2394, 0.1880, 0.08));
  }
  const std::uint64_t all = fnv(fnv(fnv(fnv(fnv(fnv(h_u64, double(h_uni)), double(h_norm)), double(h_gamma)),
                                        double(h_logn)), double(h_cat)), double(h_sg));
  INFO("u64 " << h_u64 << " uni " << h_uni << " norm " << h_norm << " gamma " << h_gamma << " logn "
              << h_logn << " cat " << h_cat << " sg " << h_sg << " all " << all);
  CHECK(h_u64 == S3GAZE_RNG_H_U64);
  CHECK(h_uni == S3GAZE_RNG_H_UNI);
  CHECK(h_norm == S3GAZE_RNG_H_NORM);
  CHECK(h_gamma == S3GAZE_RNG_H_GAMMA);
  CHECK(h_logn == S3GAZE_RNG_H_LOGN);
  CHECK(h_cat == S3GAZE_RNG_H_CAT);
  CHECK(h_sg == S3GAZE_RNG_H_SG);
}

TEST_CASE("rng samplers match their distributions", "[core][rng]") {
  s3gaze::rng r(99);
  const std::size_t n = 40000;
  std::vector<double> x(n);

  SECTION("uniform") {
    for (auto& v : x) v = r.uniform();
    CHECK(mean(x) == Approx(0.5).margin(0.01));
    CHECK(var(x) == Approx(1.0 / 12).margin(0.003));
    CHECK(ks_stat(x, [](double v) { return std::clamp(v, 0.0, 1.0); }) < ks_crit(n));
  }
  SECTION("normal") {
    for (auto& v : x) v = r.normal(2.0, 3.0);
    CHECK(mean(x) == Approx(2.0).margin(0.05));
    CHECK(var(x) == Approx(9.0).epsilon(0.03));
    CHECK(ks_stat(x, [](double v) { return 0.5 * std::erfc(-(v - 2.0) / (3.0 * std::sqrt(2.0))); }) < ks_crit(n));
  }
  SECTION("gamma, shape >= 1 and < 1") {
    for (double k : {0.5, 1.2394, 2.96, 7.0}) {
      const double th = 0.75;
      for (auto& v : x) v = r.gamma(k, th);
      CHECK(mean(x) == Approx(k * th).epsilon(0.03));
      CHECK(var(x) == Approx(k * th * th).epsilon(0.06));
      CHECK(ks_stat(x, [&](double v) { return gamma_p(k, v / th); }) < ks_crit(n));
    }
  }
  SECTION("shifted gamma (S3 fixation durations)") {
    for (auto& v : x) v = r.shifted_gamma(1.2394, 0.1880, 0.08);
    CHECK(*std::min_element(x.begin(), x.end()) >= 0.08);
    CHECK(mean(x) == Approx(0.08 + 1.2394 * 0.188).epsilon(0.03));
    CHECK(ks_stat(x, [](double v) { return gamma_p(1.2394, (v - 0.08) / 0.188); }) < ks_crit(n));
  }
  SECTION("log-normal (focus bouts of docs/calibration.md)") {
    for (auto& v : x) v = r.lognormal(0.731, 1.09);
    std::vector<double> lx(n);
    for (std::size_t i = 0; i < n; ++i) lx[i] = std::log(x[i]);
    CHECK(mean(lx) == Approx(0.731).margin(0.02));
    CHECK(var(lx) == Approx(1.09 * 1.09).epsilon(0.03));
    CHECK(ks_stat(x, [](double v) { return 0.5 * std::erfc(-(std::log(v) - 0.731) / (1.09 * std::sqrt(2.0))); }) < ks_crit(n));
  }
  SECTION("exponential") {
    for (auto& v : x) v = r.exponential(2.0);
    CHECK(mean(x) == Approx(0.5).epsilon(0.03));
    CHECK(ks_stat(x, [](double v) { return 1 - std::exp(-2 * v); }) < ks_crit(n));
  }
  SECTION("categorical frequencies (chi-square)") {
    const double w[4] = {1.0, 0.0, 3.0, 6.0};
    double counts[4] = {0, 0, 0, 0};
    for (std::size_t i = 0; i < n; ++i) counts[r.categorical(s3gaze::span<const double>(w))] += 1;
    REQUIRE(counts[1] == 0);
    double chi2 = 0;
    for (int k : {0, 2, 3}) {
      const double e = n * w[k] / 10.0;
      chi2 += (counts[k] - e) * (counts[k] - e) / e;
    }
    CHECK(chi2 < 13.8);  // chi-square, 2 dof, p = 0.001
    const double zeros[2] = {0, 0};
    REQUIRE(r.categorical(s3gaze::span<const double>(zeros)) == 2);
  }
  SECTION("uniform_int is unbiased") {
    double counts[7] = {};
    for (std::size_t i = 0; i < n; ++i) counts[r.uniform_int(7)] += 1;
    double chi2 = 0;
    for (double c : counts) chi2 += (c - n / 7.0) * (c - n / 7.0) / (n / 7.0);
    CHECK(chi2 < 22.5);  // 6 dof, p = 0.001
  }
}

TEST_CASE("rng fork gives independent, reproducible streams", "[core][rng]") {
  s3gaze::rng a(5);
  auto f1 = a.fork(1), f1b = a.fork(1), f2 = a.fork(2);
  REQUIRE(f1.next_u64() == f1b.next_u64());
  REQUIRE(f1.next_u64() != f2.next_u64());
  s3gaze::rng b(5);
  REQUIRE(a.next_u64() == b.next_u64());  // forking did not advance the parent
}
