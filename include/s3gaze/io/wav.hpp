// SPDX-License-Identifier: MIT
// io/wav.hpp: reading RIFF/WAVE files into float samples in [-1, 1].
//
// Supported: PCM integer 8 (unsigned), 16, 24, 32 bit; IEEE float 32 and 64 bit;
// WAVE_FORMAT_EXTENSIBLE carrying either; any channel count (one channel picked, or all
// averaged); any sample rate (resample with audio::resampler, or read_wav_16k()).
// Integers are scaled by 2^-(bits-1) (8-bit: (x - 128)/128), so int16 x maps to x/32768.
// Errors name the file, the byte offset or chunk, and the problem: truncated header,
// missing chunks, data chunk longer than the file, zero channels, unsupported codec or bit
// depth, NaN or infinite float samples (unless wav_options::allow_non_finite).
// A data size that is a placeholder (0, 0xFFFFFFFF: ffmpeg writing to a pipe; 0x7FFFF000: sox
// when it does not know the length) is not an error: the samples run to the end of the file
// and wav_data::note says so. A real size larger than what follows is still "truncated".
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "../audio/resample.hpp"
#include "error.hpp"
#include "file.hpp"

namespace s3gaze::io {

/// Largest magnitude accepted for a float sample (see wav_options::allow_non_finite).
inline constexpr double k_max_float_sample = 65536.0;

struct wav_options {
  int channel = -1;               ///< -1: average all channels; otherwise the 0-based channel
  /// Float files: NaN/Inf samples and samples beyond +-65536 are an error by default; with
  /// this set they are sanitised instead (NaN/Inf -> 0, out of range -> clamped).
  bool allow_non_finite = false;
};

struct wav_data {
  int sample_rate = 0;
  int channels = 0;           ///< channels in the file
  int bits_per_sample = 0;
  bool is_float = false;
  std::vector<float> samples; ///< mono (picked channel or the average), [-1, 1] for PCM
  std::string note;           ///< see wav_layout::note ("" for a regular file)
  double duration_s() const {
    return sample_rate > 0 ? double(samples.size()) / sample_rate : 0.0;
  }
};

namespace detail {
inline std::uint32_t rd_u32(const unsigned char* p) {
  return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) |
         (std::uint32_t(p[3]) << 24);
}
inline std::uint16_t rd_u16(const unsigned char* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::string byte_at(std::size_t off) { return "byte " + std::to_string(off); }
inline std::string codec_name(unsigned tag) {
  switch (tag) {
    case 0x0002: return "Microsoft ADPCM";
    case 0x0006: return "A-law";
    case 0x0007: return "mu-law";
    case 0x0011: return "IMA ADPCM";
    case 0x0055: return "MPEG layer 3";
    default: return "format tag " + std::to_string(tag);
  }
}
}  // namespace detail

/// Where the samples of a WAV file are and how they are encoded (parse_wav_layout).
struct wav_layout {
  int sample_rate = 0;
  int channels = 0;
  int bits_per_sample = 0;
  bool is_float = false;
  unsigned block = 0;             ///< bytes per frame (all channels)
  std::uint64_t data_offset = 0;  ///< first byte of the samples
  std::uint64_t data_bytes = 0;   ///< bytes of samples (a whole number of frames)
  /// Non-empty when the data size in the header is a placeholder (a WAV written to a pipe:
  /// 0, 0xFFFFFFFF from ffmpeg, 0x7FFFF000 from sox) and the samples were read to the end of
  /// the file instead. Not an error; the tool prints it as a note.
  std::string note;
  std::uint64_t frames() const noexcept { return block ? data_bytes / block : 0; }
};

namespace detail {

/// Data sizes that writers put in the header when they cannot seek back to fill in the real
/// one: 0xFFFFFFFF (ffmpeg to a pipe), 0x7FFFF000 (sox when the length is unknown).
inline bool is_placeholder_size(std::uint32_t len) { return len == 0xFFFFFFFFu || len == 0x7FFFF000u; }

inline std::string hex32(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08X", static_cast<unsigned>(v));
  return b;
}

/// Walks the RIFF chunks. `fetch(offset, n, dst)` copies n bytes at `offset` into dst and
/// returns false when fewer than n bytes are there; `size` is the file's size in bytes.
template <class Fetch>
result<wav_layout> walk_wav(Fetch&& fetch, std::uint64_t size, const std::string& name, const wav_options& opt) {
  unsigned char b[40];
  if (size < 12 || !fetch(0, 12, b))
    return make_error(name, byte_at(0), "truncated header: " + std::to_string(size) + " bytes, a WAV header needs at least 44");
  if (std::memcmp(b, "RIFF", 4) != 0) {
    if (std::memcmp(b, "RF64", 4) == 0) return make_error(name, byte_at(0), "unsupported: RF64 (64-bit WAV)");
    return make_error(name, byte_at(0), "not a WAV file (no RIFF signature)");
  }
  const std::uint32_t riff_len = rd_u32(b + 4);
  if (std::memcmp(b + 8, "WAVE", 4) != 0) return make_error(name, byte_at(8), "not a WAV file (RIFF type is not WAVE)");
  std::uint64_t pos = 12;
  bool have_fmt = false;
  unsigned tag = 0, channels = 0, bits = 0, block = 0;
  std::uint32_t rate = 0;
  std::uint64_t fmt_pos = 0;
  while (pos + 8 <= size) {
    if (!fetch(pos, 8, b)) break;
    const std::string id(reinterpret_cast<const char*>(b), 4);
    const std::uint32_t len = rd_u32(b + 4);
    const std::uint64_t body = pos + 8;
    if (id == "fmt ") {
      fmt_pos = pos;
      if (len < 16) return make_error(name, "fmt chunk at " + byte_at(pos), "corrupt: fmt chunk is " + std::to_string(len) + " bytes, needs 16");
      if (body + 16 > size || !fetch(body, 16, b)) return make_error(name, "fmt chunk at " + byte_at(pos), "truncated header: file ends inside the fmt chunk");
      tag = rd_u16(b);
      channels = rd_u16(b + 2);
      rate = rd_u32(b + 4);
      block = rd_u16(b + 12);
      bits = rd_u16(b + 14);
      if (tag == 0xFFFE) {
        if (len < 40 || body + 40 > size || !fetch(body, 40, b))
          return make_error(name, "fmt chunk at " + byte_at(pos), "corrupt: WAVE_FORMAT_EXTENSIBLE fmt chunk shorter than 40 bytes");
        tag = rd_u16(b + 24);  // first two bytes of the sub-format GUID
        const unsigned valid = rd_u16(b + 18);
        if (valid != 0 && valid != bits && !(tag == 1 && valid < bits))
          return make_error(name, "fmt chunk at " + byte_at(pos), "corrupt: valid bits " + std::to_string(valid) + " > container " + std::to_string(bits));
      }
      have_fmt = true;
    } else if (id == "data") {
      if (!have_fmt) return make_error(name, "data chunk at " + byte_at(pos), "corrupt: data chunk before the fmt chunk");
      if (channels == 0) return make_error(name, "fmt chunk at " + byte_at(fmt_pos), "zero channels");
      if (rate == 0) return make_error(name, "fmt chunk at " + byte_at(fmt_pos), "sample rate is 0");
      const bool is_pcm = tag == 1, is_float = tag == 3;
      if (!is_pcm && !is_float) return make_error(name, "fmt chunk at " + byte_at(fmt_pos), "unsupported codec: " + codec_name(tag) + " (only PCM and IEEE float)");
      if (is_pcm && bits != 8 && bits != 16 && bits != 24 && bits != 32)
        return make_error(name, "fmt chunk at " + byte_at(fmt_pos), "unsupported PCM bit depth " + std::to_string(bits));
      if (is_float && bits != 32 && bits != 64)
        return make_error(name, "fmt chunk at " + byte_at(fmt_pos), "unsupported float bit depth " + std::to_string(bits));
      const unsigned bps = bits / 8;
      if (block != bps * channels)
        return make_error(name, "fmt chunk at " + byte_at(fmt_pos), "corrupt: block align " + std::to_string(block) + " != channels x bytes per sample (" + std::to_string(bps * channels) + ")");
      if (opt.channel >= 0 && unsigned(opt.channel) >= channels)
        return make_error(name, "", "channel " + std::to_string(opt.channel) + " requested, file has " + std::to_string(channels));
      wav_layout L;
      L.sample_rate = static_cast<int>(rate);
      L.channels = static_cast<int>(channels);
      L.bits_per_sample = static_cast<int>(bits);
      L.is_float = is_float;
      L.block = block;
      L.data_offset = body;
      const std::uint64_t avail = size - body;
      const std::uint64_t whole = avail - avail % block;
      // A placeholder size: the writer could not seek back (pipe). 0 counts as one only when
      // samples follow and the RIFF size does not cover them either (a genuinely empty data
      // chunk followed by other chunks keeps its 0).
      const bool zero_placeholder = len == 0 && avail >= block && std::uint64_t(riff_len) + 8 <= body;
      if ((is_placeholder_size(len) && len > avail) || zero_placeholder) {
        L.data_bytes = whole;
        L.note = name + ": data chunk at " + byte_at(pos) + ": the data size " + hex32(len) +
                 " is a placeholder (a WAV written to a pipe); read to the end of the file: " +
                 std::to_string(whole / block) + " frames";
        return L;
      }
      if (len > avail)
        return make_error(name, "data chunk at " + byte_at(pos), "truncated: data chunk declares " + std::to_string(len) + " bytes but only " + std::to_string(avail) + " follow (data chunk longer than the file)");
      L.data_bytes = std::uint64_t(len) - len % block;
      return L;
    }
    // Next chunk (chunks are padded to even length).
    const std::uint64_t next = body + std::uint64_t(len) + (len & 1u);
    if (next > size) {
      if (!have_fmt && id != "fmt ") return make_error(name, "chunk '" + id + "' at " + byte_at(pos), "truncated: chunk longer than the file, no fmt chunk");
      break;
    }
    pos = next;
  }
  if (!have_fmt) return make_error(name, byte_at(pos), "truncated header: no fmt chunk");
  return make_error(name, byte_at(pos), "truncated: no data chunk");
}

}  // namespace detail

/// The layout of WAV bytes (`name` is used in error messages): format, where the samples are,
/// how many. Placeholder data sizes (see wav_layout::note) are resolved to the end of `bytes`.
inline result<wav_layout> parse_wav_layout(const std::string& bytes, const std::string& name,
                                           const wav_options& opt = {}) {
  auto fetch = [&](std::uint64_t off, std::size_t n, unsigned char* dst) {
    if (off > bytes.size() || bytes.size() - off < n) return false;
    std::memcpy(dst, bytes.data() + off, n);
    return true;
  };
  return detail::walk_wav(fetch, bytes.size(), name, opt);
}

/// Decodes `frames` frames of interleaved samples at `p` (laid out as `L`) into mono floats
/// (opt.channel, or the average of all channels). `first_frame` numbers the first of them and
/// `file_offset` is p's byte offset in the file (for error messages). Allocates nothing.
inline result<void> decode_wav_frames(const unsigned char* p0, std::size_t frames, const wav_layout& L,
                                      const wav_options& opt, float* out, const std::string& name,
                                      std::uint64_t first_frame = 0, std::uint64_t file_offset = 0) {
  using namespace detail;
  const unsigned bits = static_cast<unsigned>(L.bits_per_sample), bps = bits / 8;
  const unsigned channels = static_cast<unsigned>(L.channels);
  const unsigned c0 = opt.channel >= 0 ? unsigned(opt.channel) : 0;
  const unsigned c1 = opt.channel >= 0 ? c0 + 1 : channels;
  if (!L.is_float && bits == 16 && c1 - c0 == 1) {
    // The common case (one 16-bit channel): x / 32768 is exact in float, so this gives the
    // bits of the general path below (double, then float) without it.
    const unsigned char* p = p0 + c0 * 2;
    for (std::size_t f = 0; f < frames; ++f, p += L.block)
      out[f] = static_cast<float>(static_cast<std::int16_t>(rd_u16(p))) * (1.0f / 32768.0f);
    return {};
  }
  for (std::size_t f = 0; f < frames; ++f) {
    double acc = 0.0;
    for (unsigned c = c0; c < c1; ++c) {
      const std::size_t off = f * L.block + c * bps;
      const unsigned char* p = p0 + off;
      double v = 0.0;
      if (!L.is_float) {
        switch (bits) {
          case 8: v = (double(p[0]) - 128.0) / 128.0; break;
          case 16: v = double(static_cast<std::int16_t>(rd_u16(p))) / 32768.0; break;
          case 24: {
            std::int32_t s = std::int32_t(p[0]) | (std::int32_t(p[1]) << 8) | (std::int32_t(p[2]) << 16);
            if (s & 0x800000) s -= 0x1000000;
            v = double(s) / 8388608.0;
            break;
          }
          default: v = double(static_cast<std::int32_t>(rd_u32(p))) / 2147483648.0; break;
        }
      } else if (bits == 32) {
        float x;
        std::memcpy(&x, p, 4);
        v = x;
      } else {
        std::memcpy(&v, p, 8);
      }
      if (!std::isfinite(v)) {
        if (!opt.allow_non_finite)
          return make_error(name, byte_at(file_offset + off), std::string(std::isnan(v) ? "NaN" : "infinite") + " sample (frame " + std::to_string(first_frame + f) + ", channel " + std::to_string(c) + ")");
        v = 0.0;  // sanitised: a NaN/Inf sample becomes silence
      } else if (std::fabs(v) > k_max_float_sample) {
        // Float samples are nominally in [-1, 1]; int16-scaled float files reach 32768.
        // Anything beyond 65536 is corrupt data that would overflow float arithmetic
        // downstream (found by fuzzing: finite doubles of 1e246 became inf floats).
        if (!opt.allow_non_finite)
          return make_error(name, byte_at(file_offset + off), "sample out of range (" + std::to_string(v) + ", frame " + std::to_string(first_frame + f) + ", channel " + std::to_string(c) + "; float samples must lie within +-65536)");
        v = v > 0 ? k_max_float_sample : -k_max_float_sample;
      }
      acc += v;
    }
    out[f] = static_cast<float>(opt.channel >= 0 ? acc : acc / channels);
  }
  return {};
}

/// Parses WAV bytes (`name` is used in error messages).
inline result<wav_data> parse_wav(const std::string& bytes, const std::string& name,
                                  const wav_options& opt = {}) {
  auto L = parse_wav_layout(bytes, name, opt);
  if (!L) return L.err();
  wav_data w;
  w.sample_rate = L->sample_rate;
  w.channels = L->channels;
  w.bits_per_sample = L->bits_per_sample;
  w.is_float = L->is_float;
  w.note = L->note;
  const std::size_t frames = static_cast<std::size_t>(L->frames());
  w.samples.resize(frames);
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  if (auto d = decode_wav_frames(b + L->data_offset, frames, *L, opt, w.samples.data(), name, 0, L->data_offset); !d)
    return d.err();
  return w;
}

/// Reads a WAV file (see parse_wav).
inline result<wav_data> read_wav(const std::string& path, const wav_options& opt = {}) {
  auto bytes = read_file(path);
  if (!bytes) return bytes.err();
  return parse_wav(*bytes, path, opt);
}

/// Reads a WAV file and resamples it to 16 kHz (audio::resampler, >= 80 dB stop band).
inline result<wav_data> read_wav_16k(const std::string& path, const wav_options& opt = {}) {
  auto r = read_wav(path, opt);
  if (!r) return r;
  if (r->sample_rate == 16000) return r;
  audio::resampler rs;
  if (rs.init(r->sample_rate, 16000, default_allocator::instance()) != status::ok)
    return make_error(path, "", "cannot resample from " + std::to_string(r->sample_rate) + " Hz");
  std::vector<float> out(rs.max_output(r->samples.size()) + rs.max_output(rs.flush_input_samples()) + 16);
  std::size_t n = rs.process(span<const float>(r->samples), span<float>(out));
  n += rs.flush(span<float>(out.data() + n, out.size() - n));
  out.resize(n);
  r->samples = std::move(out);
  r->sample_rate = 16000;
  return r;
}

}  // namespace s3gaze::io
