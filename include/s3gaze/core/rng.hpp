// SPDX-License-Identifier: MIT
// core/rng.hpp: a seeded, platform-independent random generator and its samplers.
//
// Engine: xoshiro256** (Blackman & Vigna 2018), seeded through splitmix64. Samplers are
// written here rather than taken from <random>: the standard distributions are allowed to
// differ between standard libraries, so std::normal_distribution gives one animation with
// libstdc++ and another with libc++. Every sampler below uses only integer operations,
// IEEE-exact operations (+ - * / sqrt) and det_log/det_exp, so a seed gives bit-identical
// numbers with any standard library and on ARM (given -ffp-contract=off, set by the CMake
// target).
//
// Algorithms: uniform doubles from the top 53 bits; normal by Marsaglia's polar method
// (pairs, the spare kept in the object); gamma by Marsaglia & Tsang (2000), shape < 1 by
// the boost x·U^(1/shape); bounded integers by Lemire's multiply-shift with rejection.
#pragma once

#include <cstdint>

#include "math.hpp"
#include "span.hpp"

namespace s3gaze {

/// splitmix64 step: used for seeding and for hashing stream ids.
constexpr std::uint64_t splitmix64(std::uint64_t& x) noexcept {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/// Seeded random generator. Copyable (a copy continues the same sequence); 40 bytes.
class rng {
 public:
  explicit rng(std::uint64_t seed = 0x5EED5EEDull) noexcept { reseed(seed); }

  void reseed(std::uint64_t seed) noexcept {
    std::uint64_t x = seed;
    for (auto& s : m_s) s = splitmix64(x);
    m_has_spare = false;
    m_spare = 0.0;
  }

  /// A generator for an independent stream, derived from this one's state and `stream_id`
  /// without advancing this one.
  rng fork(std::uint64_t stream_id) const noexcept {
    std::uint64_t x = m_s[0] ^ rotl(m_s[2], 17) ^ (stream_id * 0xd1b54a32d192ed03ull);
    return rng(splitmix64(x) ^ stream_id);
  }

  /// Next 64 random bits.
  std::uint64_t next_u64() noexcept {
    const std::uint64_t result = rotl(m_s[1] * 5, 7) * 9;
    const std::uint64_t t = m_s[1] << 17;
    m_s[2] ^= m_s[0];
    m_s[3] ^= m_s[1];
    m_s[1] ^= m_s[2];
    m_s[0] ^= m_s[3];
    m_s[2] ^= t;
    m_s[3] = rotl(m_s[3], 45);
    return result;
  }
  std::uint64_t operator()() noexcept { return next_u64(); }

  /// Uniform in [0, 1).
  double uniform() noexcept { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  /// Uniform in [a, b).
  double uniform(double a, double b) noexcept { return a + (b - a) * uniform(); }
  /// Uniform in (0, 1]: safe to take the log of.
  double uniform_pos() noexcept { return static_cast<double>((next_u64() >> 11) + 1) * 0x1.0p-53; }

  /// Uniform integer in [0, n); n > 0. Lemire's method, unbiased.
  std::uint64_t uniform_int(std::uint64_t n) noexcept {
    if (n <= 1) return 0;
    // 64x64 -> 128 multiply, portable.
    for (;;) {
      const std::uint64_t x = next_u64();
      std::uint64_t hi, lo;
      mul128(x, n, hi, lo);
      if (lo >= n || lo >= (0 - n) % n) return hi;
    }
  }

  bool bernoulli(double p) noexcept { return uniform() < p; }

  /// Exponential with the given rate (mean 1/rate).
  double exponential(double rate) noexcept { return -det_log(uniform_pos()) / rate; }

  /// Standard normal, scaled: mean + sd·N(0,1).
  double normal(double mean = 0.0, double sd = 1.0) noexcept { return mean + sd * std_normal(); }

  /// Log-normal: exp(N(mu, sigma)).
  double lognormal(double mu, double sigma) noexcept { return det_exp(normal(mu, sigma)); }

  /// Gamma(shape k, scale θ): mean kθ, variance kθ². shape, scale > 0.
  double gamma(double shape, double scale = 1.0) noexcept {
    if (!(shape > 0.0) || !(scale > 0.0)) return 0.0;
    if (shape < 1.0) {
      const double g = gamma(shape + 1.0, 1.0);
      return scale * g * det_exp(det_log(uniform_pos()) / shape);
    }
    const double d = shape - 1.0 / 3.0;
    const double c = 1.0 / std::sqrt(9.0 * d);
    for (;;) {
      double x, v;
      do {
        x = std_normal();
        v = 1.0 + c * x;
      } while (v <= 0.0);
      v = v * v * v;
      const double u = uniform_pos();
      const double x2 = x * x;
      if (u < 1.0 - 0.0331 * x2 * x2) return scale * d * v;
      if (det_log(u) < 0.5 * x2 + d * (1.0 - v + det_log(v))) return scale * d * v;
    }
  }

  /// loc + Gamma(shape, scale): the fixation-duration law of the S3 paper.
  double shifted_gamma(double shape, double scale, double loc) noexcept {
    return loc + gamma(shape, scale);
  }

  /// Index drawn with probability weights[i] / sum(weights). Weights must be >= 0; if all
  /// are zero (or the span is empty) returns weights.size().
  template <class W>
  std::size_t categorical(span<const W> weights) noexcept {
    double total = 0.0;
    for (const W& w : weights) total += w > W(0) ? static_cast<double>(w) : 0.0;
    if (!(total > 0.0)) return weights.size();
    const double u = uniform() * total;
    double acc = 0.0;
    std::size_t last_pos = weights.size();
    for (std::size_t i = 0; i < weights.size(); ++i) {
      if (!(weights[i] > W(0))) continue;
      acc += static_cast<double>(weights[i]);
      last_pos = i;
      if (u < acc) return i;
    }
    return last_pos;  // rounding: u landed exactly on the total
  }
  std::size_t categorical(span<const double> weights) noexcept {
    return categorical<double>(weights);
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept {
    return (x << k) | (x >> (64 - k));
  }
  static void mul128(std::uint64_t a, std::uint64_t b, std::uint64_t& hi,
                     std::uint64_t& lo) noexcept {
    const std::uint64_t a_lo = a & 0xffffffffull, a_hi = a >> 32;
    const std::uint64_t b_lo = b & 0xffffffffull, b_hi = b >> 32;
    const std::uint64_t p0 = a_lo * b_lo, p1 = a_lo * b_hi, p2 = a_hi * b_lo, p3 = a_hi * b_hi;
    const std::uint64_t mid = (p0 >> 32) + (p1 & 0xffffffffull) + (p2 & 0xffffffffull);
    lo = (mid << 32) | (p0 & 0xffffffffull);
    hi = p3 + (p1 >> 32) + (p2 >> 32) + (mid >> 32);
  }
  double std_normal() noexcept {
    if (m_has_spare) {
      m_has_spare = false;
      return m_spare;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * det_log(s) / s);
    m_spare = v * m;
    m_has_spare = true;
    return u * m;
  }

  std::uint64_t m_s[4]{};
  double m_spare = 0.0;
  bool m_has_spare = false;
};

}  // namespace s3gaze
