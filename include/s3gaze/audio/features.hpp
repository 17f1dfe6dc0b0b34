// SPDX-License-Identifier: MIT
// audio/features.hpp: S3's speech features, streaming and allocation-free.
//
// feature_extractor<Policy> turns 16 kHz float samples in [-1, 1] into feature_frame's at
// 100 frames per second (frame k covers samples [160k, 160k + 400), centre 0.0125 + 0.01k s).
//
// What each field is (P = power spectrum of the frame, see below):
//  - mfcc, logfbank, ssc: exactly python_speech_features 0.6.1 (mfcc(numcep=13, nfilt=26,
//    nfft=512, preemph=0.97, ceplifter=22, appendEnergy=True), logfbank, ssc) on the input
//    multiplied by Policy::input_scale (default 32768: the library's usual int16-scaled call;
//    float_scale_features uses 1). Pre-emphasis y[n] = s x[n] - 0.97 s x[n-1] over the whole
//    stream (y[0] = s x[0]); rectangular 400-sample frames, zero padded at the end only;
//    P_k = |rfft_512(frame)|^2 / 512, k = 0..256; 26 triangular filters on psf's rounded
//    bins; logfbank = ln(max(fb P, eps)); mfcc = lifter(DCT-II ortho(logfbank))[0..12] with
//    c0 := ln(max(sum P, eps)); ssc_j = sum_k w_jk P'_k f_k / sum_k w_jk P'_k with
//    P' = max(P, eps) elementwise, f_k = 1 + k 7999/256 Hz. eps = 2^-52.
//  - mel (64 bands, for the rhythmic-head model):
//      mel[m] = ln(max(sum_k w_mk P_k, eps)),  m = 0..63,
//    same P as above, w_mk HTK-style triangles with continuous edges
//    f_m = mel^-1(m mel(8000)/65), mel(f) = 2595 log10(1 + f/700) (see dsp.hpp).
//  - energy_db: intensity as Praat reports it, 10 log10(sum_n w_n (x_n - mean)^2 / sum_n w_n
//    / (2e-5)^2) over the frame's 400 raw input samples (Hann window w; full-scale sine =
//    91 dB); floored at -6.02 dB (mean square 1e-10), so digital silence is -6.02.
//  - f0_hz, voiced: Boersma autocorrelation pitch (pitch.hpp), floor 75 Hz, ceiling 600 Hz,
//    Praat's costs, fixed-lag Viterbi path; f0_hz = 0 when unvoiced.
//  - speech: voice activity (vad.hpp): running noise floor, periodicity cue, hang-over.
//  - periodicity: best normalised autocorrelation in the pitch range (0..1).
//
// Streaming:
//   feature_extractor<> fx;  fx.init();          // no allocation: all storage is in the object
//   fx.push(block);  while (fx.pull(frame)) use(frame);   // blocks of any size
//   fx.finish();     while (fx.pull(frame)) use(frame);   // the zero-padded last frames
// push() returns the number of samples it took: all of them unless more than
// k_max_buffered samples wait unpulled (call pull() until it returns false between pushes
// and any block up to Policy::max_block is always taken whole).
//
// Latency: frame k is released by pull() once sample 160k + 534 + 160 L has been pushed
// (L = Policy::lookahead_frames, default 25), i.e. k_latency_samples = 4694 samples
// (293 ms) after the frame's first sample: 25 ms frame + 8.4 ms pitch window/decimation
// look-ahead + L frames for the Viterbi pitch path and the VAD hang-over. A policy with a
// smaller L trades latency for shorter bridged pauses (L - 1 frames) and a shorter
// pitch-path look-ahead.
//
// Determinism: a frame depends only on the samples, never on how they were split into
// blocks, so streaming in any block size gives bit-identical frames to run() (tested for
// blocks of 1, 7, 160, 4096). Non-finite input samples are replaced by 0 and counted in
// non_finite_samples().
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "../core/span.hpp"
#include "../core/status.hpp"
#include "dsp.hpp"
#include "fft.hpp"
#include "pitch.hpp"
#include "vad.hpp"

namespace s3gaze::audio {

/// One 10 ms analysis frame.
struct feature_frame {
  float mfcc[13];
  float logfbank[26];
  float ssc[26];
  float mel[64];
  float energy_db;
  float f0_hz;
  bool voiced;
  bool speech;
  float periodicity;  ///< best normalised autocorrelation in the pitch range (0 = none)
  std::int64_t index; ///< frame number k; centre time 0.0125 + 0.01 k s
};

/// Knobs of the extractor. Derive from it and override what you need.
struct features_defaults {
  static constexpr int sample_rate = 16000;
  static constexpr int frame_length = 400;
  static constexpr int hop = 160;
  static constexpr int nfft = 512;
  /// Input multiplier before the psf features (32768: int16-scaled, psf's usual call).
  static constexpr float input_scale = 32768.0f;
  static constexpr float preemph = 0.97f;
  static constexpr int ceplifter = 22;
  /// Frames of look-ahead for the pitch path and the VAD hang-over (0..60).
  static constexpr int lookahead_frames = 25;
  /// Largest block push() always accepts whole.
  static constexpr int max_block = 8192;
  static constexpr bool pitch = true;
  static constexpr bool vad = true;
  static constexpr pitch_params pitch_config() noexcept { return pitch_params{}; }
  static constexpr vad_params vad_config() noexcept { return vad_params{}; }
};

struct default_features : features_defaults {};
/// python_speech_features called on samples in [-1, 1] (logfbank shifts by -2 ln 32768).
struct float_scale_features : features_defaults {
  static constexpr float input_scale = 1.0f;
};

namespace detail {
template <class P>
constexpr bool is_feature_policy_v =
    P::sample_rate == 16000 && P::frame_length == 400 && P::hop == 160 && P::nfft == 512 &&
    P::lookahead_frames >= 0 && P::lookahead_frames <= 60 && P::max_block >= 1;
constexpr std::size_t next_pow2(std::size_t v) noexcept {
  std::size_t p = 1;
  while (p < v) p *= 2;
  return p;
}
}  // namespace detail

template <class Policy = default_features>
class feature_extractor {
  static_assert(detail::is_feature_policy_v<Policy>,
                "feature policy: 16 kHz, 400/160 framing, nfft 512, lookahead 0..60, max_block >= 1");

 public:
  using policy = Policy;
  static constexpr int k_frame_rate = 100;
  static constexpr int k_lookahead = Policy::lookahead_frames;
  static constexpr int k_dec_taps = 31;  // 16 -> 8 kHz anti-alias filter for pitch
  static constexpr int k_dec_half = k_dec_taps / 2;
  /// Samples after frame k's first sample (160 k) that must be pushed before it is released.
  static constexpr std::int64_t k_ready_offset = 2 * (80 + 100 + 160 - 1) + k_dec_half + 1 - 160;
  static constexpr std::int64_t k_latency_samples = 160 + k_ready_offset + 160 * k_lookahead;
  static constexpr std::size_t k_ring = detail::next_pow2(std::size_t(Policy::max_block) + 1024);
  static constexpr std::size_t k_max_buffered = k_ring - 1024;

  /// Frames an offline run over n samples yields (psf: 1 if n <= 400, else 1 + ceil((n - 400)/160)).
  static constexpr std::size_t frame_count(std::size_t n) noexcept {
    return n <= 400 ? 1 : 1 + (n - 400 + 159) / 160;
  }

  feature_extractor() noexcept { init(); }

  /// Builds the tables (no allocation) and resets the stream.
  status init() noexcept {
    psf_filterbank(m_fb, 512, 16000.0, 0.0, 8000.0);
    mel_filterbank(m_mel, 512, 16000.0, 8000.0);
    for (int k = 0; k < 257; ++k) m_ssc_f[k] = static_cast<float>(1.0 + k * (7999.0 / 256.0));
    for (int n = 0; n < 13; ++n) {
      const double s = n == 0 ? std::sqrt(1.0 / 26.0) : std::sqrt(2.0 / 26.0);
      const double lift = 1.0 + (Policy::ceplifter / 2.0) *
                                    std::sin(3.14159265358979323846 * n / Policy::ceplifter);
      for (int m = 0; m < 26; ++m)
        m_dct_t[m][n] = static_cast<float>(
            s * lift * std::cos(3.14159265358979323846 * n * (2 * m + 1) / (2.0 * 26)));
    }
    double wsum = 0;
    for (int i = 0; i < 400; ++i) {
      m_hann[i] = static_cast<float>(0.5 - 0.5 * std::cos(2.0 * 3.14159265358979323846 * (i + 0.5) / 400));
      wsum += m_hann[i];
    }
    m_inv_wsum = static_cast<float>(1.0 / wsum);
    // Windowed-sinc (Blackman) low-pass at 3.6 kHz for the 8 kHz pitch signal.
    double hs = 0;
    double h[k_dec_taps];
    for (int i = 0; i < k_dec_taps; ++i) {
      const double t = i - k_dec_half;
      const double fc = 3600.0 / 16000.0;
      const double x = 2.0 * 3.14159265358979323846 * fc * t;
      const double sinc = t == 0 ? 2.0 * fc : std::sin(x) / (3.14159265358979323846 * t);
      const double a = 2.0 * 3.14159265358979323846 * i / (k_dec_taps - 1);
      h[i] = sinc * (0.42 - 0.5 * std::cos(a) + 0.08 * std::cos(2 * a));
      hs += h[i];
    }
    for (int i = 0; i < k_dec_taps; ++i) m_dec_h[i] = static_cast<float>(h[i] / hs);
    m_pitch.init(Policy::pitch_config());
    m_track.init(Policy::pitch_config());
    m_vad.init(Policy::vad_config(), 100.0f);
    reset();
    return status::ok;
  }

  /// Starts a new stream (tables are kept).
  void reset() noexcept {
    m_n_in = 0;
    m_n_total = -1;
    m_n_dec = 0;
    m_next = 0;
    m_released = 0;
    m_total_frames = -1;
    m_global_peak = 0.0f;
    m_non_finite = 0;
    m_prev_speech = false;
    m_last_speech = -1;
    m_track.reset();
    m_vad.reset();
  }

  /// Appends samples (16 kHz, [-1, 1]); returns how many were taken (see the header).
  std::size_t push(span<const float> x) noexcept {
    if (m_n_total >= 0) return 0;  // finished
    const std::int64_t oldest = oldest_needed();
    const std::int64_t room = static_cast<std::int64_t>(k_ring) - (m_n_in - oldest);
    std::size_t n = x.size();
    if (room <= 0) return 0;
    if (static_cast<std::int64_t>(n) > room) n = static_cast<std::size_t>(room);
    for (std::size_t i = 0; i < n;) {  // in runs that do not wrap the ring
      const std::size_t at = static_cast<std::size_t>(m_n_in) & (k_ring - 1);
      std::size_t c = k_ring - at;
      if (c > n - i) c = n - i;
      const float* S3GAZE_RESTRICT src = x.data() + i;
      float* S3GAZE_RESTRICT d0 = m_raw + at;
      float* S3GAZE_RESTRICT d1 = m_raw + at + k_ring;  // mirror: any window of <= k_ring samples is contiguous
      int bad = 0;
      for (std::size_t j = 0; j < c; ++j) {
        const float v = src[j];
        const bool fin = v - v == 0.0f;  // false for NaN or infinity
        bad += fin ? 0 : 1;
        const float w = fin ? v : 0.0f;
        d0[j] = w;
        d1[j] = w;
      }
      m_non_finite += bad;
      m_n_in += static_cast<std::int64_t>(c);
      i += c;
    }
    return n;
  }

  /// Marks the end of the stream: the remaining frames (zero padded) become available.
  void finish() noexcept {
    if (m_n_total >= 0) return;
    m_n_total = m_n_in;
    m_total_frames = static_cast<std::int64_t>(frame_count(static_cast<std::size_t>(m_n_in)));
  }

  /// Next finished frame, if any.
  bool pull(feature_frame& out) noexcept {
    for (;;) {
      const bool done_computing = m_total_frames >= 0 && m_next >= m_total_frames;
      if (m_released < m_next && (m_released + k_lookahead < m_next || done_computing)) {
        release(out);
        return true;
      }
      if (done_computing) return false;
      if (!ready(m_next)) return false;
      compute_dispatched(m_next);
      ++m_next;
    }
  }

  /// Frame k's analysis compiled in this translation unit, without run-time dispatch (the
  /// dispatch tables call it on their own compiled copy; not for users).
  void compute_local(std::int64_t k) noexcept { compute(k); }

  /// Offline: reset, push all of x, finish, and write every frame to out
  /// (out.size() >= frame_count(x.size())). Returns the number of frames written.
  std::size_t run(span<const float> x, span<feature_frame> out) noexcept {
    reset();
    std::size_t pos = 0, nf = 0;
    feature_frame f;
    while (pos < x.size()) {
      pos += push(x.subspan(pos));
      while (pull(f))
        if (nf < out.size()) out[nf++] = f;
    }
    finish();
    while (pull(f))
      if (nf < out.size()) out[nf++] = f;
    return nf;
  }

  /// Replaces the voice-activity parameters at run time (takes effect from the next frame).
  void set_vad_params(const vad_params& p) noexcept { m_vad.init(p, 100.0f); }

  std::int64_t samples_pushed() const noexcept { return m_n_in; }
  std::int64_t non_finite_samples() const noexcept { return m_non_finite; }
  float noise_floor_db() const noexcept { return m_vad.noise_floor_db(); }

 private:
  static constexpr float k_eps = 2.220446049250313e-16f;
  static constexpr int k_L = k_lookahead;
  static constexpr std::size_t k_dec_ring = 1024;
  static constexpr int k_dec_batch = 16;  // decimated samples per vectorised FIR batch
  static_assert(k_dec_taps % 2 == 1, "odd FIR length");
  static constexpr std::size_t k_flag_ring = 128;
  static_assert(k_flag_ring >= 2 * 60 + 4, "flag ring");

  std::int64_t oldest_needed() const noexcept {
    const std::int64_t a = m_next * 160 - 1;
    // Without pitch the decimated signal is never computed and holds nothing back.
    const std::int64_t b = Policy::pitch ? 2 * m_n_dec - k_dec_half : a;
    const std::int64_t o = a < b ? a : b;
    return o < 0 ? 0 : (o > m_n_in ? m_n_in : o);
  }
  bool ready(std::int64_t k) const noexcept {
    if (m_total_frames >= 0) return k < m_total_frames;
    return m_n_in >= k * 160 + 160 + k_ready_offset;
  }
  float raw(std::int64_t n) const noexcept {
    if (n < 0 || n >= m_n_in) return 0.0f;  // beyond m_n_in only after finish()
    return m_raw[static_cast<std::size_t>(n) & (k_ring - 1)];
  }
  void ensure_dec(std::int64_t upto) noexcept {  // decimated samples [0, upto)
    while (m_n_dec < upto) {
      const std::int64_t c = 2 * m_n_dec;
      constexpr int B = k_dec_batch;
      if (upto - m_n_dec >= B && c - k_dec_half >= 0 && c + 2 * (B - 1) + k_dec_half < m_n_in) {
        // B outputs at once, vectorised across outputs on the even/odd phases of the input:
        // output l = sum_i h_i x[2l + i], tap i = 2q reads even[l + q], i = 2q + 1 odd[l + q].
        // Each output sums its taps in the same order as the scalar path below, so the
        // result is bit-identical to it.
        const float* S3GAZE_RESTRICT x = m_raw + (static_cast<std::size_t>(c - k_dec_half) & (k_ring - 1));
        alignas(32) float ev[B + k_dec_half], od[B + k_dec_half];  // x[0..2B+28]
        for (int j = 0; j < B + k_dec_half - 1; ++j) {
          ev[j] = x[2 * j];
          od[j] = x[2 * j + 1];
        }
        ev[B + k_dec_half - 1] = x[2 * (B + k_dec_half - 1)];
        od[B + k_dec_half - 1] = 0.0f;  // never read
        detail::f8 acc[B / 8];
        for (int v = 0; v < B / 8; ++v) acc[v] = detail::f8_zero();
        for (int q = 0; q <= k_dec_half; ++q) {
          const float he = m_dec_h[2 * q];
          for (int v = 0; v < B / 8; ++v) acc[v] = acc[v] + he * detail::f8_load(ev + q + 8 * v);
          if (2 * q + 1 < k_dec_taps) {
            const float ho = m_dec_h[2 * q + 1];
            for (int v = 0; v < B / 8; ++v) acc[v] = acc[v] + ho * detail::f8_load(od + q + 8 * v);
          }
        }
        const std::size_t at = static_cast<std::size_t>(m_n_dec) & (k_dec_ring - 1);
        for (int v = 0; v < B / 8; ++v) {
          for (int l = 0; l < 8; ++l) {
            const std::size_t o = (at + 8 * v + l) & (k_dec_ring - 1);
            m_dec[o] = acc[v][l];
            m_dec[o + k_dec_ring] = acc[v][l];
          }
        }
        m_n_dec += B;
        continue;
      }
      float s = 0.0f;
      if (c - k_dec_half >= 0 && c + k_dec_half < m_n_in) {
        const float* S3GAZE_RESTRICT x = m_raw + (static_cast<std::size_t>(c - k_dec_half) & (k_ring - 1));
        for (int i = 0; i < k_dec_taps; ++i) s += m_dec_h[i] * x[i];
      } else {
        for (int i = 0; i < k_dec_taps; ++i) s += m_dec_h[i] * raw(c - k_dec_half + i);
      }
      const std::size_t at = static_cast<std::size_t>(m_n_dec) & (k_dec_ring - 1);
      m_dec[at] = s;
      m_dec[at + k_dec_ring] = s;  // mirror: any window of <= k_dec_ring samples is contiguous
      ++m_n_dec;
    }
  }

  // Run-time dispatch (net/simd/dispatch.hpp): for the shipped policies, the active table's
  // copy of compute() compiled for this CPU's instruction set runs on this object (the data
  // members do not depend on the instruction set; the size check guards that). Same bits.
  S3GAZE_FORCE_INLINE void compute_dispatched(std::int64_t k) noexcept {
#if defined(S3GAZE_DISPATCH) && S3GAZE_DISPATCH
    constexpr bool k_base = std::is_same_v<Policy, features_defaults>;
    if constexpr (k_base || std::is_same_v<Policy, default_features>) {
      const dispatch::kernel_table& t = dispatch::table();
      constexpr int i = k_base ? 0 : 1;
      if (t.features_size[i] == sizeof(*this)) {
        t.features_compute[i](this, k);
        return;
      }
    }
#endif
    compute(k);
  }

  void compute(std::int64_t k) noexcept {
    feature_frame& f = m_pending[static_cast<std::size_t>(k) % (k_L + 1)];
    f.index = k;
    const std::int64_t base = k * 160;
    const float sc = Policy::input_scale;
    const float a = Policy::preemph;
    // Frame, pre-emphasised and scaled; samples past the end (after finish) are zero in
    // the emphasised domain, as psf pads the emphasised signal.
    const std::int64_t end = m_n_total >= 0 ? m_n_total : m_n_in;
    if (base >= 1 && base + 400 <= end) {  // the common case: contiguous, no edges
      const float* S3GAZE_RESTRICT x = m_raw + (static_cast<std::size_t>(base - 1) & (k_ring - 1));
      for (int i = 0; i < 400; ++i) m_x[i] = x[i + 1];
      // Written as even/odd samples for the FFT (real_fft::forward_eo).
      for (int i = 0; i < 200; ++i) {
        m_fe[i] = sc * x[2 * i + 1] - a * (sc * x[2 * i]);
        m_fo[i] = sc * x[2 * i + 2] - a * (sc * x[2 * i + 1]);
      }
    } else {
      for (int i = 0; i < 400; ++i) {
        const std::int64_t n = base + i;
        const float x0 = raw(n);
        m_x[i] = x0;
        const float y = n < end ? (n == 0 ? sc * x0 : sc * x0 - a * (sc * raw(n - 1))) : 0.0f;
        (i % 2 == 0 ? m_fe : m_fo)[i / 2] = y;
      }
    }
    for (int i = 200; i < 256; ++i) m_fe[i] = m_fo[i] = 0.0f;
    // Intensity.
    const float xm = sum8(m_x, 400) * (1.0f / 400.0f);
    for (int i = 0; i < 400; i += 8) {
      const detail::f8 v = detail::f8_load(m_x + i) - xm;
      detail::f8_store(m_x + i, v * v);
    }
    float ms = dot8(m_hann, m_x, 400) * m_inv_wsum;
    if (!(ms > 1e-10f)) ms = 1e-10f;
    f.energy_db = 4.342944819f * det_logf(ms) + 93.979400087f;
    // Spectrum and the psf features.
    m_fft.power_eo(m_fe, m_fo, m_p, 1.0f / 512.0f);
    const float e = sum8(m_p, 257);
    for (int i = 0; i < 257; ++i) {
      const float p = m_p[i] == 0.0f ? k_eps : m_p[i];
      m_pe[i] = p;
      m_pr[i] = p * m_ssc_f[i];
    }
    // One pass over the psf weights gives fb P (logfbank), fb P' (ssc denominator) and
    // fb (P' f) (ssc numerator).
    float fb[26], num[26], den[26];
    m_fb.apply3(m_p, m_pe, m_pr, fb, den, num);
    det_logf_clamped(fb, 0.0f, k_eps, f.logfbank, 26);  // ln(fb > 0 ? fb : eps)
    {  // DCT across the 13 outputs (each output sums over m in order)
      detail::f8 a0 = detail::f8_zero(), a1 = a0;
      for (int m = 0; m < 26; ++m) {
        const float v = f.logfbank[m];
        a0 = a0 + detail::f8_load(m_dct_t[m]) * v;
        a1 = a1 + detail::f8_load(m_dct_t[m] + 8) * v;
      }
      for (int n = 0; n < 8; ++n) f.mfcc[n] = a0[n];
      for (int n = 8; n < 13; ++n) f.mfcc[n] = a1[n - 8];
    }
    f.mfcc[0] = det_logf(e > 0.0f ? e : k_eps);
    for (int j = 0; j < 26; ++j) f.ssc[j] = num[j] / den[j];
    float mel[64];
    m_mel.apply(m_p, mel);
    det_logf_clamped(mel, k_eps, k_eps, f.mel, 64);  // ln(max(mel, eps))
    // Pitch candidates on the 8 kHz signal: 320 samples centred on 80k + 100.
    pitch_candidates pc;
    if constexpr (Policy::pitch) {
      const std::int64_t d0 = 80 * k - 60;
      ensure_dec(d0 + pitch_analyzer::k_window);
      if (d0 >= 0) {  // contiguous thanks to the mirrored ring
        m_pitch.analyse(m_dec + (static_cast<std::size_t>(d0) & (k_dec_ring - 1)), m_global_peak, pc);
      } else {
        for (int i = 0; i < pitch_analyzer::k_window; ++i) {
          const std::int64_t j = d0 + i;
          m_seg[i] = j < 0 ? 0.0f : m_dec[static_cast<std::size_t>(j) & (k_dec_ring - 1)];
        }
        m_pitch.analyse(m_seg, m_global_peak, pc);
      }
      m_track.push(pc);
    }
    f.periodicity = pc.periodicity;
    vad_evidence ev;
    if constexpr (Policy::vad) ev = m_vad.update(f.energy_db, pc.periodicity);
    m_raw_flag[static_cast<std::size_t>(k) & (k_flag_ring - 1)] = ev.start;
    m_ext_flag[static_cast<std::size_t>(k) & (k_flag_ring - 1)] = ev.extend;
  }

  bool raw_flag(std::int64_t j) const noexcept {
    if (j < 0 || j >= m_next) return false;
    return m_raw_flag[static_cast<std::size_t>(j) & (k_flag_ring - 1)];
  }
  bool ext_flag(std::int64_t j) const noexcept {
    if (j < 0 || j >= m_next) return false;
    return m_ext_flag[static_cast<std::size_t>(j) & (k_flag_ring - 1)];
  }
  bool confirmed(std::int64_t j) const noexcept {
    return raw_flag(j) && (raw_flag(j - 1) || raw_flag(j + 1));
  }

  void release(feature_frame& out) noexcept {
    const std::int64_t j = m_released;
    out = m_pending[static_cast<std::size_t>(j) % (k_L + 1)];
    const int lag = static_cast<int>(m_next - 1 - j);
    if constexpr (Policy::pitch) {
      out.f0_hz = m_track.decide(lag);
    } else {
      out.f0_hz = 0.0f;
    }
    out.voiced = out.f0_hz > 0.0f;
    // Voice activity (vad.hpp): confirmed start evidence, hysteresis through `extend`
    // frames, and a hang-over that bridges pauses shorter than B = L - 1 frames.
    bool sp = confirmed(j);
    if (!sp) {
      constexpr std::int64_t B = k_L > 1 ? k_L - 1 : 1;
      std::int64_t run = ext_flag(j) ? j : -1, core = -1;
      for (std::int64_t i = j + 1; i <= j + B; ++i) {
        if (!ext_flag(i)) {
          run = -1;
          continue;
        }
        if (run < 0) run = i;
        if (confirmed(i)) {
          core = run;
          break;
        }
      }
      if (ext_flag(j) && (m_prev_speech || core == j)) sp = true;
      else if (core >= 0 && m_last_speech >= 0 && j - m_last_speech <= B) sp = true;
    }
    if (sp) m_last_speech = j;
    out.speech = sp;
    m_prev_speech = sp;
    ++m_released;
  }

  // tables
  sparse_filterbank<26, 257> m_fb;
  sparse_filterbank<64, 257> m_mel;
  alignas(64) float m_dct_t[26][16] = {};  // [m][n], n = 13..15 unused (zero)
  alignas(64) float m_ssc_f[257] = {};
  alignas(64) float m_hann[400] = {};
  float m_inv_wsum = 0.0f;
  float m_dec_h[k_dec_taps] = {};
  real_fft<512> m_fft;
  pitch_analyzer m_pitch;
  pitch_tracker<k_L> m_track;
  vad_state m_vad;
  // scratch
  alignas(64) float m_fe[256] = {};  // pre-emphasised frame, even samples
  alignas(64) float m_fo[256] = {};  // odd samples
  alignas(64) float m_x[400] = {};
  alignas(64) float m_p[257] = {};
  alignas(64) float m_pe[257] = {};
  alignas(64) float m_pr[257] = {};
  alignas(64) float m_seg[pitch_analyzer::k_window] = {};
  // stream state
  alignas(64) float m_raw[2 * k_ring] = {};
  alignas(64) float m_dec[2 * k_dec_ring] = {};
  feature_frame m_pending[k_L + 1] = {};
  bool m_raw_flag[k_flag_ring] = {};
  bool m_ext_flag[k_flag_ring] = {};
  bool m_prev_speech = false;
  std::int64_t m_last_speech = -1;
  std::int64_t m_n_in = 0, m_n_total = -1, m_n_dec = 0, m_next = 0, m_released = 0;
  std::int64_t m_total_frames = -1, m_non_finite = 0;
  float m_global_peak = 0.0f;
};

}  // namespace s3gaze::audio
