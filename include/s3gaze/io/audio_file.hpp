// SPDX-License-Identifier: MIT
// io/audio_file.hpp: reading audio files in blocks (WAV always; FLAC, MP3, Ogg Vorbis and Opus
// through libsndfile when the io target found it, S3GAZE_HAS_SNDFILE), and at 16 kHz.
//
//   s3gaze::io::audio_reader_16k r;
//   if (auto o = r.open("speech.flac", {/*channel*/ 1}); !o) die(o.err().message());
//   std::vector<float> block(16000);
//   while (true) { auto n = r.read(block.data(), block.size()); if (!n) die(...); if (!*n) break; ... }
//
// audio_reader reads the file's own rate, one mono channel (wav_options::channel, or the average
// of all channels), a block at a time: memory does not grow with the file's length. WAV goes
// through the same header walk and decoder as io::parse_wav (wav.hpp), so a block-read WAV gives
// exactly parse_wav's samples, including its placeholder-size rule (a WAV from a pipe) and its
// errors. audio_reader_16k adds audio::resampler (which streams bit-identically), so its output
// equals read_wav_16k's; samples() is the exact 16 kHz length, known before reading.
//
// Without libsndfile, a FLAC/MP3/Ogg/... file is an error that names the format its first bytes
// say it is and gives the sox/ffmpeg line that converts it to WAV (audio_format_hint).
#pragma once

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#if defined(S3GAZE_HAS_SNDFILE)
#include <sndfile.h>
#endif

#include "../audio/resample.hpp"
#include "error.hpp"
#include "wav.hpp"

namespace s3gaze::io {

/// True when this build reads FLAC, MP3, Ogg Vorbis and Opus (libsndfile).
inline constexpr bool k_has_sndfile =
#if defined(S3GAZE_HAS_SNDFILE)
    true;
#else
    false;
#endif

/// The container/codec that the first bytes of a file announce: "WAV", "RF64", "FLAC", "MP3",
/// "Ogg Vorbis", "Ogg Opus", "Ogg FLAC", "Ogg", "AIFF", "MP4/M4A (AAC)", "WebM/Matroska",
/// "CAF", "AU", or "" when they announce nothing known.
inline std::string sniff_audio_format(const unsigned char* b, std::size_t n) {
  auto is = [&](std::size_t off, const char* sig) {
    const std::size_t l = std::strlen(sig);
    return n >= off + l && std::memcmp(b + off, sig, l) == 0;
  };
  if (is(0, "RIFF") && is(8, "WAVE")) return "WAV";
  if (is(0, "RF64")) return "RF64";
  if (is(0, "fLaC")) return "FLAC";
  if (is(0, "OggS")) {
    // The first page's packet starts at 27 + segment count.
    if (n > 27) {
      const std::size_t p = 27 + b[26];
      if (is(p, "\x01vorbis")) return "Ogg Vorbis";
      if (is(p, "OpusHead")) return "Ogg Opus";
      if (is(p, "\x7F" "FLAC")) return "Ogg FLAC";
    }
    return "Ogg";
  }
  if (is(0, "ID3")) return "MP3";
  if (n >= 2 && b[0] == 0xFF && (b[1] & 0xE0) == 0xE0 && ((b[1] >> 1) & 3) != 0) return "MP3";  // MPEG audio frame sync
  if (is(0, "FORM") && (is(8, "AIFF") || is(8, "AIFC"))) return "AIFF";
  if (is(4, "ftyp")) return "MP4/M4A (AAC)";
  if (is(0, "\x1A\x45\xDF\xA3")) return "WebM/Matroska";
  if (is(0, "caff")) return "CAF";
  if (is(0, ".snd")) return "AU";
  return "";
}

/// "convert it to WAV: sox IN -b 16 OUT.wav  (or: ffmpeg -i IN OUT.wav)" for `path`.
inline std::string audio_convert_hint(const std::string& path, const std::string& fmt) {
  std::string stem = path;
  const std::size_t slash = stem.find_last_of("/\\");
  const std::size_t dot = stem.find_last_of('.');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) stem = stem.substr(0, dot);
  const std::string out = stem + ".wav";
  // sox reads FLAC, Ogg Vorbis, AIFF, AU and (with libsox-fmt-mp3) MP3; Opus, AAC and WebM need ffmpeg.
  const bool sox_ok = fmt == "FLAC" || fmt == "Ogg Vorbis" || fmt == "AIFF" || fmt == "AU" || fmt == "MP3";
  std::string h = "convert it to WAV: ";
  if (sox_ok) h += "sox '" + path + "' '" + out + "'  (or: ffmpeg -i '" + path + "' '" + out + "')";
  else h += "ffmpeg -i '" + path + "' '" + out + "'";
  return h;
}

/// Reads one mono channel (or the channel average) of an audio file at its own rate, in blocks.
class audio_reader {
 public:
  audio_reader() = default;
  audio_reader(const audio_reader&) = delete;
  audio_reader& operator=(const audio_reader&) = delete;
  ~audio_reader() { close(); }

  /// Opens `path`: WAV by the built-in reader, other formats through libsndfile when built
  /// with it. Errors name the file and the problem (a format this build cannot read says
  /// which format it looks like and how to convert it).
  result<void> open(const std::string& path, const wav_options& opt = {}) {
    close();
    m_path = path;
    m_opt = opt;
    m_f = std::fopen(path.c_str(), "rb");
    if (!m_f) return make_error(path, "", std::string("cannot open file: ") + std::strerror(errno));
    if (std::fseek(m_f, 0, SEEK_END) != 0) return fail("cannot seek (not a regular file?)");
    const long sz = std::ftell(m_f);
    if (sz < 0) return fail("cannot tell the file size");
    m_size = static_cast<std::uint64_t>(sz);
    unsigned char head[64] = {};
    std::rewind(m_f);
    const std::size_t got = std::fread(head, 1, sizeof head, m_f);
    m_format = sniff_audio_format(head, got);
    // WAV (and anything unrecognised, which the WAV reader names) by the built-in reader;
    // RF64 too unless libsndfile reads it.
    if (m_format == "WAV" || m_format.empty() || (m_format == "RF64" && !k_has_sndfile)) return open_wav();
#if defined(S3GAZE_HAS_SNDFILE)
    std::fclose(m_f);
    m_f = nullptr;
    return open_sndfile();
#else
    const std::string fmt = m_format;
    close();
    return make_error(path, "", "this looks like " + fmt +
                                    ", which this build of s3gaze cannot read (built without libsndfile: only WAV); " +
                                    audio_convert_hint(path, fmt));
#endif
  }

  /// Frames in the file (at its own rate); exact.
  std::uint64_t frames() const noexcept { return m_frames; }
  int sample_rate() const noexcept { return m_rate; }
  int channels() const noexcept { return m_channels; }
  /// "WAV", "FLAC", "MP3", "Ogg Vorbis", "Ogg Opus", ... (sniff_audio_format).
  const std::string& format() const noexcept { return m_format; }
  /// A note about the file that is not an error (wav_layout::note), "" normally.
  const std::string& note() const noexcept { return m_note; }
  const std::string& path() const noexcept { return m_path; }

  /// Reads up to n frames into out (mono); returns how many (0 at the end).
  result<std::size_t> read(float* out, std::size_t n) {
    if (m_pos >= m_frames) return std::size_t(0);
    const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(n, m_frames - m_pos));
    std::size_t done = 0;
    while (done < want) {
      const std::size_t m = std::min(want - done, k_chunk_frames);
      if (m_f) {
        const std::size_t bytes = m * m_layout.block;
        if (std::fread(m_raw.data(), 1, bytes, m_f) != bytes)
          return make_error(m_path, "byte " + std::to_string(m_layout.data_offset + m_pos * m_layout.block),
                            "read error or file shrank while reading");
        if (auto d = decode_wav_frames(m_raw.data(), m, m_layout, m_opt, out + done, m_path, m_pos,
                                       m_layout.data_offset + m_pos * m_layout.block);
            !d)
          return d.err();
      }
#if defined(S3GAZE_HAS_SNDFILE)
      else if (m_snd) {
        const sf_count_t r = sf_readf_float(m_snd, m_interleaved.data(), static_cast<sf_count_t>(m));
        if (r != static_cast<sf_count_t>(m))
          return make_error(m_path, "frame " + std::to_string(m_pos + (r > 0 ? r : 0)),
                            "the " + m_format + " stream ended early (" + std::to_string(m_frames) +
                                " frames announced): truncated or corrupt file");
        mix_down(m_interleaved.data(), m, out + done);
      }
#endif
      m_pos += m;
      done += m;
    }
    return done;
  }

  void close() noexcept {
    if (m_f) std::fclose(m_f);
    m_f = nullptr;
#if defined(S3GAZE_HAS_SNDFILE)
    if (m_snd) sf_close(m_snd);
    m_snd = nullptr;
#endif
    m_pos = m_frames = 0;
  }

 private:
  static constexpr std::size_t k_chunk_frames = 4096;

  result<void> fail(const std::string& problem) {
    const std::string p = m_path;
    close();
    return make_error(p, "", problem);
  }

  result<void> open_wav() {
    auto fetch = [this](std::uint64_t off, std::size_t n, unsigned char* dst) {
      if (off > m_size || m_size - off < n) return false;
      if (std::fseek(m_f, static_cast<long>(off), SEEK_SET) != 0) return false;
      return std::fread(dst, 1, n, m_f) == n;
    };
    auto L = detail::walk_wav(fetch, m_size, m_path, m_opt);
    if (!L) {
      const error e = L.err();
      close();
      return e;
    }
    m_layout = *L;
    m_note = L->note;
    m_rate = L->sample_rate;
    m_channels = L->channels;
    m_frames = L->frames();
    m_format = "WAV";
    if (std::fseek(m_f, static_cast<long>(L->data_offset), SEEK_SET) != 0) return fail("cannot seek to the samples");
    m_raw.resize(k_chunk_frames * m_layout.block);
    return {};
  }

#if defined(S3GAZE_HAS_SNDFILE)
  result<void> open_sndfile() {
    SF_INFO info{};
    m_snd = sf_open(m_path.c_str(), SFM_READ, &info);
    if (!m_snd) {
      const std::string why = sf_strerror(nullptr);
      const std::string fmt = m_format;
      close();
      return make_error(m_path, "", (fmt.empty() ? std::string("not an audio file s3gaze can read")
                                                 : "cannot read this " + fmt + " file") +
                                        " (libsndfile: " + why + "); " + audio_convert_hint(m_path, fmt));
    }
    if (info.channels <= 0) return fail("zero channels");
    if (info.samplerate <= 0) return fail("sample rate is 0");
    if (m_opt.channel >= 0 && m_opt.channel >= info.channels)
      return fail("channel " + std::to_string(m_opt.channel) + " requested, file has " + std::to_string(info.channels));
    m_rate = info.samplerate;
    m_channels = info.channels;
    // MP3 has no reliable length in its header (libsndfile estimates it without a Xing/Info
    // frame), and a FLAC may say 0 = unknown: count by decoding once, then reopen.
    const int major = info.format & SF_FORMAT_TYPEMASK;
    bool exact = info.frames > 0 && info.frames < SF_COUNT_MAX;
    if (major == SF_FORMAT_MPEG) exact = false;
    if (!exact) {
      std::vector<float> tmp(k_chunk_frames * static_cast<std::size_t>(info.channels));
      std::uint64_t count = 0;
      sf_count_t r;
      while ((r = sf_readf_float(m_snd, tmp.data(), static_cast<sf_count_t>(k_chunk_frames))) > 0)
        count += static_cast<std::uint64_t>(r);
      sf_close(m_snd);
      m_snd = sf_open(m_path.c_str(), SFM_READ, &info);
      if (!m_snd) return fail("cannot reopen the file");
      m_frames = count;
    } else {
      m_frames = static_cast<std::uint64_t>(info.frames);
    }
    // Float samples in [-1, 1] (libsndfile's default normalisation: int16 x -> x / 32768).
    sf_command(m_snd, SFC_SET_NORM_FLOAT, nullptr, SF_TRUE);
    m_interleaved.resize(k_chunk_frames * static_cast<std::size_t>(m_channels));
    return {};
  }

  void mix_down(const float* in, std::size_t m, float* out) const noexcept {
    const std::size_t ch = static_cast<std::size_t>(m_channels);
    for (std::size_t f = 0; f < m; ++f) {
      float v;
      if (m_opt.channel >= 0) {
        v = in[f * ch + static_cast<std::size_t>(m_opt.channel)];
      } else {
        double acc = 0.0;
        for (std::size_t c = 0; c < ch; ++c) acc += in[f * ch + c];
        v = static_cast<float>(acc / static_cast<double>(ch));
      }
      // Decoders do not produce NaN/Inf; clamp anyway so downstream float math stays finite.
      if (!(v == v)) v = 0.f;
      if (v > static_cast<float>(k_max_float_sample)) v = static_cast<float>(k_max_float_sample);
      if (v < -static_cast<float>(k_max_float_sample)) v = -static_cast<float>(k_max_float_sample);
      out[f] = v;
    }
  }
  SNDFILE* m_snd = nullptr;
  std::vector<float> m_interleaved;
#endif

  std::string m_path, m_format, m_note;
  wav_options m_opt;
  std::FILE* m_f = nullptr;
  std::uint64_t m_size = 0;
  wav_layout m_layout;
  std::vector<unsigned char> m_raw;
  int m_rate = 0, m_channels = 0;
  std::uint64_t m_frames = 0, m_pos = 0;
};

/// audio_reader resampled to 16 kHz (audio::resampler; identical to read_wav_16k's samples).
class audio_reader_16k {
 public:
  result<void> open(const std::string& path, const wav_options& opt = {}) {
    if (auto o = m_in.open(path, opt); !o) return o;
    m_rate = m_in.sample_rate();
    m_out_pos = 0;
    m_pending.clear();
    m_pending_at = 0;
    m_flushed = false;
    if (m_rate == 16000) {
      m_samples = m_in.frames();
    } else {
      if (m_rs.init(m_rate, 16000, default_allocator::instance()) != status::ok)
        return make_error(path, "", "cannot resample from " + std::to_string(m_rate) + " Hz");
      // resampler::flush: the stream has ceil(N * 16000 / fin) outputs.
      m_samples = (m_in.frames() * 16000u + static_cast<std::uint64_t>(m_rate) - 1) / static_cast<std::uint64_t>(m_rate);
      m_block.resize(k_block);
      m_pending.resize(m_rs.max_output(k_block) + m_rs.max_output(m_rs.flush_input_samples()) + 16);
      m_pending_n = 0;
    }
    return {};
  }
  /// Samples at 16 kHz in the whole file (exact, known before reading).
  std::uint64_t samples() const noexcept { return m_samples; }
  const audio_reader& source() const noexcept { return m_in; }
  const std::string& note() const noexcept { return m_in.note(); }

  /// Reads up to n 16 kHz samples; returns how many (0 at the end).
  result<std::size_t> read(float* out, std::size_t n) {
    if (m_rate == 16000) return m_in.read(out, n);
    std::size_t done = 0;
    while (done < n) {
      if (m_pending_at < m_pending_n) {
        const std::size_t m = std::min(n - done, m_pending_n - m_pending_at);
        std::memcpy(out + done, m_pending.data() + m_pending_at, m * sizeof(float));
        m_pending_at += m;
        done += m;
        continue;
      }
      if (m_flushed) break;
      m_pending_at = 0;
      auto r = m_in.read(m_block.data(), m_block.size());
      if (!r) return r.err();
      if (*r > 0) {
        m_pending_n = m_rs.process(span<const float>(m_block.data(), *r), span<float>(m_pending.data(), m_pending.size()));
      } else {
        m_pending_n = m_rs.flush(span<float>(m_pending.data(), m_pending.size()));
        m_flushed = true;
      }
    }
    m_out_pos += done;
    return done;
  }

 private:
  static constexpr std::size_t k_block = 8192;
  audio_reader m_in;
  audio::resampler m_rs;
  int m_rate = 0;
  std::uint64_t m_samples = 0, m_out_pos = 0;
  std::vector<float> m_block, m_pending;
  std::size_t m_pending_n = 0, m_pending_at = 0;
  bool m_flushed = false;
};

/// Reads a whole audio file (any format audio_reader reads) at 16 kHz into memory; equal to
/// read_wav_16k for a WAV file.
inline result<wav_data> read_audio_16k(const std::string& path, const wav_options& opt = {}) {
  audio_reader_16k r;
  if (auto o = r.open(path, opt); !o) return o.err();
  wav_data w;
  w.sample_rate = 16000;
  w.channels = r.source().channels();
  w.note = r.note();
  w.samples.resize(static_cast<std::size_t>(r.samples()));
  std::size_t at = 0;
  while (at < w.samples.size()) {
    auto n = r.read(w.samples.data() + at, w.samples.size() - at);
    if (!n) return n.err();
    if (*n == 0) break;
    at += *n;
  }
  if (at != w.samples.size())
    return make_error(path, "", "ended after " + std::to_string(at) + " of " + std::to_string(w.samples.size()) + " samples");
  return w;
}

}  // namespace s3gaze::io
