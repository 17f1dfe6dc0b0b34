// SPDX-License-Identifier: MIT
// audio/resample.hpp: streaming sample-rate conversion by windowed-sinc polyphase filtering.
//
// y(t_m) = sum_n x[n] k(t_m fin - n),  t_m = m / fout,
// k(tau) = (2 fc / fin) sinc(2 fc tau / fin) kaiser_beta(tau / W),  |tau| < W input samples,
// with fc = (1 + bandwidth)/2 * min(fin, fout)/2 (the middle of the transition band), the
// stop band starting at min(fin, fout)/2 (so nothing aliases into the output band), the pass
// band ending at bandwidth * min(fin, fout)/2, Kaiser beta = 0.1102 (A - 8.7) and
// 2W = (A - 7.95) / (2.285 * 2 pi * transition / fin) taps (Kaiser's formulas) for the
// stop-band attenuation A (default 90 dB, >= 80 dB measured in tests/audio).
// With fin/fout = M/L in lowest terms and L <= 4096 the L phases are tabulated exactly;
// otherwise 1024 phases with linear interpolation between neighbours (error < -100 dB).
// Zero phase: output m is aligned with input time m fin / fout (no delay to compensate);
// flush() emits the tail so that ceil(N fout / fin) samples come out for N in.
// Allocation only in init() (through the allocator you pass); process() and flush() are
// noexcept and allocation-free. Float taps, 8-lane float accumulation.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "../core/allocator.hpp"
#include "../core/span.hpp"
#include "../core/status.hpp"

namespace s3gaze::audio {

struct resampler_params {
  double bandwidth = 0.98;        ///< pass-band edge as a fraction of min(fin, fout)/2
  double attenuation_db = 90.0;   ///< stop-band design attenuation
};

class resampler {
 public:
  static constexpr std::size_t k_block = 4096;

  resampler() noexcept = default;
  resampler(const resampler&) = delete;
  resampler& operator=(const resampler&) = delete;
  ~resampler() { release(); }

  status init(int in_rate, int out_rate, allocator& a, resampler_params p = {}) noexcept {
    release();
    if (in_rate <= 0 || out_rate <= 0 || !(p.bandwidth > 0.0 && p.bandwidth < 1.0) ||
        !(p.attenuation_db >= 20.0))
      return status::invalid_argument;
    m_alloc = &a;
    m_fin = in_rate;
    m_fout = out_rate;
    const long g = gcd(in_rate, out_rate);
    m_L = out_rate / g;
    m_M = in_rate / g;
    m_exact = m_L <= 4096;
    m_phases = m_exact ? static_cast<int>(m_L) : 1024;
    const double fmin = in_rate < out_rate ? in_rate : out_rate;
    const double trans = (1.0 - p.bandwidth) * fmin / 2.0;
    const double fc = (1.0 + p.bandwidth) / 2.0 * fmin / 2.0;
    const double A = p.attenuation_db;
    const double beta = A > 50 ? 0.1102 * (A - 8.7) : 0.5842 * std::pow(A - 21, 0.4) + 0.07886 * (A - 21);
    const double ntaps = (A - 7.95) / (2.285 * 2.0 * 3.14159265358979323846 * trans / in_rate);
    m_W = static_cast<int>(std::ceil(ntaps / 2.0));
    if (m_W < 2) m_W = 2;
    m_row = ((2 * m_W + 7) / 8) * 8;
    const int rows = m_exact ? m_phases : m_phases + 1;
    m_table = static_cast<float*>(a.allocate(sizeof(float) * std::size_t(rows) * m_row, 64));
    m_cap = 2 * std::size_t(m_row) + k_block + 16;
    m_buf = static_cast<float*>(a.allocate(sizeof(float) * m_cap, 64));
    if (!m_table || !m_buf) {
      release();
      return status::capacity_exceeded;
    }
    const double i0b = bessel_i0(beta);
    const double c = 2.0 * fc / in_rate;
    for (int r = 0; r < rows; ++r) {
      const double frac = double(r) / m_phases;
      float* h = m_table + std::size_t(r) * m_row;
      for (int i = 0; i < m_row; ++i) {
        if (i >= 2 * m_W) {
          h[i] = 0.0f;
          continue;
        }
        const double tau = frac + (m_W - 1) - i;
        const double u = tau / m_W;
        if (u <= -1.0 || u >= 1.0) {
          h[i] = 0.0f;
          continue;
        }
        const double x = 3.14159265358979323846 * c * tau;
        const double s = tau == 0.0 ? c : c * std::sin(x) / x;
        h[i] = static_cast<float>(s * bessel_i0(beta * std::sqrt(1.0 - u * u)) / i0b);
      }
    }
    reset();
    return status::ok;
  }

  void reset() noexcept {
    if (!m_buf) return;
    // The buffer holds inputs [m_base, m_base + m_len); indices < 0 are zeros.
    m_base = -static_cast<std::int64_t>(m_row);
    m_len = static_cast<std::size_t>(m_row);
    for (std::size_t i = 0; i < m_len; ++i) m_buf[i] = 0.0f;
    m_in = 0;
    m_out = 0;
    m_flushed = false;
  }

  /// Upper bound on the outputs produced by n more inputs.
  std::size_t max_output(std::size_t n) const noexcept {
    return static_cast<std::size_t>(double(n) * m_fout / m_fin) + 2;
  }
  /// Zeros flush() feeds to push the filter tail out (for sizing).
  std::size_t flush_input_samples() const noexcept { return std::size_t(m_W) + 1; }
  int half_width() const noexcept { return m_W; }
  bool exact_phases() const noexcept { return m_exact; }

  /// Consumes all of `in`; writes at most out.size() samples (size it with max_output) and
  /// returns how many. Inputs beyond out's room are still consumed (outputs dropped), so
  /// size out properly.
  std::size_t process(span<const float> in, span<float> out) noexcept {
    std::size_t written = 0;
    std::size_t pos = 0;
    while (pos < in.size()) {
      std::size_t n = in.size() - pos;
      if (n > k_block) n = k_block;
      append(in.data() + pos, n);
      pos += n;
      written += produce(out, written, false);
    }
    return written;
  }

  /// Ends the stream: emits the remaining ceil(N fout / fin) - produced samples.
  std::size_t flush(span<float> out) noexcept {
    if (m_flushed || !m_buf) return 0;
    m_flushed = true;
    return produce(out, 0, true);
  }

 private:
  static long gcd(long a, long b) noexcept {
    while (b) {
      const long t = a % b;
      a = b;
      b = t;
    }
    return a;
  }
  static double bessel_i0(double x) noexcept {
    double s = 1.0, t = 1.0;
    for (int k = 1; k < 200; ++k) {
      t *= (x / (2.0 * k)) * (x / (2.0 * k));
      s += t;
      if (t < 1e-17 * s) break;
    }
    return s;
  }
  void release() noexcept {
    if (m_alloc) {
      const int rows = m_exact ? m_phases : m_phases + 1;
      if (m_table) m_alloc->deallocate(m_table, sizeof(float) * std::size_t(rows) * m_row, 64);
      if (m_buf) m_alloc->deallocate(m_buf, sizeof(float) * m_cap, 64);
    }
    m_table = nullptr;
    m_buf = nullptr;
  }
  void append(const float* x, std::size_t n) noexcept {
    if (m_len + n > m_cap) {  // drop inputs no output needs any more
      const std::int64_t keep_from = first_needed();
      std::size_t drop = static_cast<std::size_t>(keep_from - m_base);
      if (drop > m_len) drop = m_len;
      std::memmove(m_buf, m_buf + drop, sizeof(float) * (m_len - drop));
      m_len -= drop;
      m_base += static_cast<std::int64_t>(drop);
    }
    std::memcpy(m_buf + m_len, x, sizeof(float) * n);
    m_len += n;
    m_in += static_cast<std::int64_t>(n);
  }
  // Input position (integer part, phase) of output m.
  void locate(std::int64_t m, std::int64_t& n0, int& phase, float& alpha) const noexcept {
    if (m_exact) {
      const std::int64_t t = m * m_M;
      n0 = t / m_L;
      phase = static_cast<int>(t - n0 * m_L);
      alpha = 0.0f;
    } else {
      const double t = double(m) * double(m_fin) / double(m_fout);
      n0 = static_cast<std::int64_t>(std::floor(t));
      const double pf = (t - double(n0)) * m_phases;
      phase = static_cast<int>(pf);
      if (phase >= m_phases) phase = m_phases - 1;
      alpha = static_cast<float>(pf - phase);
    }
  }
  std::int64_t first_needed() const noexcept {
    std::int64_t n0;
    int ph;
    float al;
    locate(m_out, n0, ph, al);
    return n0 - m_W + 1;
  }
  std::size_t produce(span<float> out, std::size_t at, bool final) noexcept {
    std::size_t w = 0;
    const std::int64_t total = final ? static_cast<std::int64_t>(std::ceil(double(m_in) * m_fout / m_fin - 1e-9)) : -1;
    if (final) {  // pad with zeros so that every remaining output sees its full window
      const std::size_t pad = std::size_t(m_row) + 8;
      if (m_len + pad > m_cap) {
        const std::int64_t keep_from = first_needed();
        std::size_t drop = static_cast<std::size_t>(keep_from - m_base);
        if (drop > m_len) drop = m_len;
        std::memmove(m_buf, m_buf + drop, sizeof(float) * (m_len - drop));
        m_len -= drop;
        m_base += static_cast<std::int64_t>(drop);
      }
      for (std::size_t i = 0; i < pad && m_len < m_cap; ++i) m_buf[m_len++] = 0.0f;
    }
    for (;;) {
      if (final && m_out >= total) break;
      std::int64_t n0;
      int ph;
      float al;
      locate(m_out, n0, ph, al);
      const std::int64_t first = n0 - m_W + 1;
      if (!final && n0 + m_W >= m_in) break;
      if (first + m_row > m_base + static_cast<std::int64_t>(m_len)) break;  // cannot happen
      if (at + w >= out.size()) {  // no room: drop (documented)
        ++m_out;
        continue;
      }
      const float* x = m_buf + (first - m_base);
      const float* h = m_table + std::size_t(ph) * m_row;
      float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
      if (m_exact || al == 0.0f) {
        for (int i = 0; i < m_row; i += 8)
          for (int l = 0; l < 8; ++l) acc[l] += h[i + l] * x[i + l];
      } else {
        const float* h2 = h + m_row;
        const float b = 1.0f - al;
        for (int i = 0; i < m_row; i += 8)
          for (int l = 0; l < 8; ++l) acc[l] += (b * h[i + l] + al * h2[i + l]) * x[i + l];
      }
      out[at + w] = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
      ++w;
      ++m_out;
    }
    return w;
  }

  allocator* m_alloc = nullptr;
  float* m_table = nullptr;
  float* m_buf = nullptr;
  std::size_t m_cap = 0, m_len = 0;
  std::int64_t m_base = 0, m_in = 0, m_out = 0;
  long m_L = 1, m_M = 1;
  int m_fin = 1, m_fout = 1, m_W = 2, m_row = 8, m_phases = 1;
  bool m_exact = true, m_flushed = false;
};

}  // namespace s3gaze::audio
