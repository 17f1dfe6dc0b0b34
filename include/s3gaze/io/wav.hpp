// io/wav.hpp: reading RIFF/WAVE files into float samples in [-1, 1].
//
// Supported: PCM integer 8 (unsigned), 16, 24, 32 bit; IEEE float 32 and 64 bit;
// WAVE_FORMAT_EXTENSIBLE carrying either; any channel count (one channel picked, or all
// averaged); any sample rate (resample with audio::resampler, or read_wav_16k()).
// Integers are scaled by 2^-(bits-1) (8-bit: (x - 128)/128), so int16 x maps to x/32768.
// Errors name the file, the byte offset or chunk, and the problem: truncated header,
// missing chunks, data chunk longer than the file, zero channels, unsupported codec or bit
// depth, NaN or infinite float samples (unless wav_options::allow_non_finite).
#pragma once

#include <cmath>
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

/// Parses WAV bytes (`name` is used in error messages).
inline result<wav_data> parse_wav(const std::string& bytes, const std::string& name,
                                  const wav_options& opt = {}) {
  using namespace detail;
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t size = bytes.size();
  if (size < 12) return make_error(name, byte_at(0), "truncated header: " + std::to_string(size) + " bytes, a WAV header needs at least 44");
  if (std::memcmp(b, "RIFF", 4) != 0) {
    if (std::memcmp(b, "RF64", 4) == 0) return make_error(name, byte_at(0), "unsupported: RF64 (64-bit WAV)");
    return make_error(name, byte_at(0), "not a WAV file (no RIFF signature)");
  }
  if (std::memcmp(b + 8, "WAVE", 4) != 0) return make_error(name, byte_at(8), "not a WAV file (RIFF type is not WAVE)");
  std::size_t pos = 12;
  bool have_fmt = false;
  unsigned tag = 0, channels = 0, bits = 0, block = 0;
  std::uint32_t rate = 0;
  std::size_t fmt_pos = 0;
  while (pos + 8 <= size) {
    const std::string id(reinterpret_cast<const char*>(b + pos), 4);
    const std::uint32_t len = rd_u32(b + pos + 4);
    const std::size_t body = pos + 8;
    if (id == "fmt ") {
      fmt_pos = pos;
      if (len < 16) return make_error(name, "fmt chunk at " + byte_at(pos), "corrupt: fmt chunk is " + std::to_string(len) + " bytes, needs 16");
      if (body + 16 > size) return make_error(name, "fmt chunk at " + byte_at(pos), "truncated header: file ends inside the fmt chunk");
      tag = rd_u16(b + body);
      channels = rd_u16(b + body + 2);
      rate = rd_u32(b + body + 4);
      block = rd_u16(b + body + 12);
      bits = rd_u16(b + body + 14);
      if (tag == 0xFFFE) {
        if (len < 40 || body + 40 > size)
          return make_error(name, "fmt chunk at " + byte_at(pos), "corrupt: WAVE_FORMAT_EXTENSIBLE fmt chunk shorter than 40 bytes");
        tag = rd_u16(b + body + 24);  // first two bytes of the sub-format GUID
        const unsigned valid = rd_u16(b + body + 18);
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
      if (len > size - body)
        return make_error(name, "data chunk at " + byte_at(pos), "truncated: data chunk declares " + std::to_string(len) + " bytes but only " + std::to_string(size - body) + " follow (data chunk longer than the file)");
      wav_data w;
      w.sample_rate = static_cast<int>(rate);
      w.channels = static_cast<int>(channels);
      w.bits_per_sample = static_cast<int>(bits);
      w.is_float = is_float;
      const std::size_t frames = len / block;
      w.samples.resize(frames);
      for (std::size_t f = 0; f < frames; ++f) {
        double acc = 0.0;
        const unsigned c0 = opt.channel >= 0 ? unsigned(opt.channel) : 0;
        const unsigned c1 = opt.channel >= 0 ? c0 + 1 : channels;
        for (unsigned c = c0; c < c1; ++c) {
          const std::size_t off = body + f * block + c * bps;
          const unsigned char* p = b + off;
          double v = 0.0;
          if (is_pcm) {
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
              return make_error(name, byte_at(off), std::string(std::isnan(v) ? "NaN" : "infinite") + " sample (frame " + std::to_string(f) + ", channel " + std::to_string(c) + ")");
            v = 0.0;  // sanitised: a NaN/Inf sample becomes silence
          } else if (std::fabs(v) > k_max_float_sample) {
            // Float samples are nominally in [-1, 1]; int16-scaled float files reach 32768.
            // Anything beyond 65536 is corrupt data that would overflow float arithmetic
            // downstream (found by fuzzing: finite doubles of 1e246 became inf floats).
            if (!opt.allow_non_finite)
              return make_error(name, byte_at(off), "sample out of range (" + std::to_string(v) + ", frame " + std::to_string(f) + ", channel " + std::to_string(c) + "; float samples must lie within +-65536)");
            v = v > 0 ? k_max_float_sample : -k_max_float_sample;
          }
          acc += v;
        }
        w.samples[f] = static_cast<float>(opt.channel >= 0 ? acc : acc / channels);
      }
      return w;
    }
    // Next chunk (chunks are padded to even length).
    const std::size_t next = body + std::size_t(len) + (len & 1u);
    if (next > size || next < body) {
      if (!have_fmt && id != "fmt ") return make_error(name, "chunk '" + id + "' at " + byte_at(pos), "truncated: chunk longer than the file, no fmt chunk");
      break;
    }
    pos = next;
  }
  if (!have_fmt) return make_error(name, byte_at(pos), "truncated header: no fmt chunk");
  return make_error(name, byte_at(pos), "truncated: no data chunk");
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
