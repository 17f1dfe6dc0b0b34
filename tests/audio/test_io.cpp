// SPDX-License-Identifier: MIT
// WAV reading, the resampler (stop band, ripple, sox round trip), RTTM, and the
// `s3gaze features` command on good and bad files.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

#include "audio_test_util.hpp"
#include "support/alloc_counter.hpp"
#include <s3gaze/io/rttm.hpp>

using namespace s3gaze;
namespace fs = std::filesystem;

namespace {

void put16(std::string& s, unsigned v) {
  s.push_back(char(v & 0xff));
  s.push_back(char((v >> 8) & 0xff));
}
void put32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(char((v >> (8 * i)) & 0xff));
}

// A WAV file image: fmt (plain or WAVE_FORMAT_EXTENSIBLE) + data.
std::string make_wav(unsigned tag, unsigned channels, unsigned rate, unsigned bits, const std::string& payload,
                     bool extensible = false, std::int64_t data_len_override = -1) {
  std::string fmt;
  put16(fmt, extensible ? 0xFFFE : tag);
  put16(fmt, channels);
  put32(fmt, rate);
  put32(fmt, rate * channels * bits / 8);
  put16(fmt, channels * bits / 8);
  put16(fmt, bits);
  if (extensible) {
    put16(fmt, 22);
    put16(fmt, bits);
    put32(fmt, 0);
    put16(fmt, tag);
    const unsigned char guid_tail[14] = {0x00, 0x00, 0x00, 0x00, 0x10, 0x00, 0x80, 0x00, 0x00, 0xAA, 0x00, 0x38, 0x9B, 0x71};
    fmt.append(reinterpret_cast<const char*>(guid_tail), 14);
  }
  std::string w = "RIFF";
  put32(w, static_cast<std::uint32_t>(4 + 8 + fmt.size() + 8 + payload.size()));
  w += "WAVE";
  w += "fmt ";
  put32(w, static_cast<std::uint32_t>(fmt.size()));
  w += fmt;
  w += "LIST";  // an unknown chunk to skip
  put32(w, 3);
  w += "abc";
  w.push_back('\0');  // pad byte
  w += "data";
  put32(w, static_cast<std::uint32_t>(data_len_override >= 0 ? std::uint64_t(data_len_override) : payload.size()));
  w += payload;
  return w;
}

std::string tmp_dir() {
  const fs::path p = fs::temp_directory_path() / ("s3gaze_audio_test_" + std::to_string(::getpid()));
  fs::create_directories(p);
  return p.string();
}


}  // namespace

TEST_CASE("WAV reader decodes every supported encoding", "[audio][wav]") {
  // The same 3 stereo frames in each encoding: L = 0.5, -0.25, 0; R = -0.5, 0.25, 0.75.
  const double L[3] = {0.5, -0.25, 0.0}, R[3] = {-0.5, 0.25, 0.75};
  struct enc {
    unsigned tag, bits;
    bool ext;
    double tol;
  };
  const enc encs[] = {{1, 8, false, 1.0 / 128}, {1, 16, false, 1e-6}, {1, 24, false, 1e-6}, {1, 32, false, 1e-6},
                      {3, 32, false, 1e-7}, {3, 64, false, 1e-7}, {1, 16, true, 1e-6}, {3, 32, true, 1e-7}};
  for (const auto& e : encs) {
    std::string pay;
    for (int f = 0; f < 3; ++f)
      for (double v : {L[f], R[f]}) {
        if (e.tag == 3 && e.bits == 32) {
          float x = float(v);
          pay.append(reinterpret_cast<const char*>(&x), 4);
        } else if (e.tag == 3) {
          pay.append(reinterpret_cast<const char*>(&v), 8);
        } else if (e.bits == 8) {
          pay.push_back(char(std::lround(v * 128 + 128) > 255 ? 255 : std::lround(v * 128 + 128)));
        } else {
          const double full = std::ldexp(1.0, int(e.bits) - 1);
          long long q = std::llround(v * full);
          if (q >= full) q = static_cast<long long>(full) - 1;
          for (unsigned b = 0; b < e.bits / 8; ++b) pay.push_back(char((q >> (8 * b)) & 0xff));
        }
      }
    const std::string w = make_wav(e.tag, 2, 22050, e.bits, pay, e.ext);
    INFO("tag " << e.tag << " bits " << e.bits << " extensible " << e.ext);
    for (int ch : {-1, 0, 1}) {
      io::wav_options o;
      o.channel = ch;
      auto r = io::parse_wav(w, "mem.wav", o);
      REQUIRE(r.ok());
      CHECK(r->sample_rate == 22050);
      CHECK(r->channels == 2);
      REQUIRE(r->samples.size() == 3);
      for (int f = 0; f < 3; ++f) {
        const double want = ch < 0 ? 0.5 * (L[f] + R[f]) : (ch == 0 ? L[f] : R[f]);
        CHECK(std::abs(r->samples[f] - want) <= e.tol + 1e-7);
      }
    }
  }
}

TEST_CASE("WAV reader reports bad files with file, place and problem", "[audio][wav]") {
  std::string pcm(8, '\0');
  struct bad {
    std::string bytes;
    const char* expect;
  };
  std::string nan_pay;
  const float vals[2] = {0.1f, std::nanf("")};
  nan_pay.append(reinterpret_cast<const char*>(vals), 8);
  const std::string good = make_wav(1, 1, 16000, 16, pcm);
  const bad cases[] = {
      {good.substr(0, 10), "truncated header"},
      {good.substr(0, 30), "truncated header"},
      {make_wav(1, 1, 16000, 16, pcm, false, 1000), "data chunk longer than the file"},
      {make_wav(1, 0, 16000, 16, pcm), "zero channels"},
      {make_wav(0x55, 1, 16000, 16, pcm), "unsupported codec"},
      {make_wav(1, 1, 16000, 12, pcm), "unsupported PCM bit depth"},
      {make_wav(3, 1, 16000, 32, nan_pay), "NaN sample"},
      {std::string("RIFX") + good.substr(4), "not a WAV file"},
  };
  for (const auto& c : cases) {
    auto r = io::parse_wav(c.bytes, "bad.wav");
    INFO("expect: " << c.expect);
    REQUIRE_FALSE(r.ok());
    const std::string m = r.err().message();
    INFO(m);
    CHECK(m.find("bad.wav") == 0);
    CHECK(m.find(c.expect) != std::string::npos);
    CHECK(m.find("byte") != std::string::npos);
  }
  // The NaN message points at the sample's byte: header 12 + fmt 24 + LIST 12 + data hdr 8 + 4.
  auto r = io::parse_wav(make_wav(3, 1, 16000, 32, nan_pay), "bad.wav");
  REQUIRE_FALSE(r.ok());
  CHECK(r.err().where == "byte 60");
}

namespace {

// Gain (dB) of a sine at f through fin -> 16 kHz over the settled middle of the output:
// in the pass band the amplitude of the least-squares fit of a sine/cosine pair at f (exact
// for any window length), in the stop band the output RMS (the alias lands elsewhere).
double tone_gain_db(audio::resampler& rs, int fin, double f, bool pass) {
  const std::size_t n = std::size_t(fin) / 4;  // 0.25 s
  std::vector<float> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = static_cast<float>(0.5 * std::sin(2 * 3.14159265358979323846 * f * double(i) / fin));
  rs.reset();
  std::vector<float> y(rs.max_output(n) + rs.max_output(rs.flush_input_samples()) + 16);
  std::size_t m = rs.process(span<const float>(x), span<float>(y));
  m += rs.flush(span<float>(y.data() + m, y.size() - m));
  const std::size_t a = m / 4, b = 3 * m / 4;
  if (!pass) {
    double p = 0;
    for (std::size_t i = a; i < b; ++i) p += double(y[i]) * y[i];
    p /= double(b - a);
    return 10 * std::log10(p / 0.125 + 1e-30);
  }
  double ss = 0, sc = 0, cc = 0, ys = 0, yc = 0;
  for (std::size_t i = a; i < b; ++i) {
    const double w = 2 * 3.14159265358979323846 * f * double(i) / 16000.0;
    const double sn = std::sin(w), cs = std::cos(w);
    ss += sn * sn;
    sc += sn * cs;
    cc += cs * cs;
    ys += y[i] * sn;
    yc += y[i] * cs;
  }
  const double det = ss * cc - sc * sc;
  const double ca = (ys * cc - yc * sc) / det, cb = (yc * ss - ys * sc) / det;
  return 20 * std::log10(std::sqrt(ca * ca + cb * cb) / 0.5);
}

}  // namespace

// Design: pass band to 0.98 x 8 kHz, stop band from 8 kHz (no aliasing into the output band),
// 90 dB Kaiser design; the test requires >= 80 dB rejection and <= 0.01 dB pass-band ripple.
TEST_CASE("resampler stop-band rejection and pass-band ripple", "[audio][resample]") {
  for (int fin : {8000, 11025, 22050, 24000, 32000, 44100, 48000, 96000, 44101}) {
    audio::resampler rs;
    REQUIRE(rs.init(fin, 16000, default_allocator::instance()) == status::ok);
    if (fin == 44101) CHECK_FALSE(rs.exact_phases());
    const double fmin = std::min(fin, 16000) / 2.0;
    double ripple = 0, worst_stop = -300;
    for (double f = 50; f <= 0.98 * fmin; f += 0.98 * fmin / 23) ripple = std::max(ripple, std::abs(tone_gain_db(rs, fin, f, true)));
    if (fin > 16000)
      for (double f = 8000 + 10; f < fin / 2.0; f += (fin / 2.0 - 8000) / 17) worst_stop = std::max(worst_stop, tone_gain_db(rs, fin, f, false));
    INFO(fin << " Hz -> 16 kHz: pass-band ripple " << ripple << " dB, worst stop-band gain " << worst_stop << " dB");
    CHECK(ripple <= 0.01);
    CHECK(worst_stop <= -80.0);
  }
}

TEST_CASE("resampler streams bit-identically and without allocation", "[audio][resample]") {
  std::vector<float> x(44100);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(std::sin(0.01 * double(i)) * 0.3 + 0.1 * std::sin(0.37 * double(i)));
  audio::resampler rs;
  REQUIRE(rs.init(44100, 16000, default_allocator::instance()) == status::ok);
  std::vector<float> ref(rs.max_output(x.size()) + 1000), got(ref.size());
  std::size_t n = rs.process(span<const float>(x), span<float>(ref));
  n += rs.flush(span<float>(ref.data() + n, ref.size() - n));
  CHECK(n == 16000);
  for (std::size_t block : {std::size_t(1), std::size_t(7), std::size_t(4096)}) {
    rs.reset();
    std::size_t m = 0;
    {
      s3gaze_test::alloc_guard g;
      for (std::size_t pos = 0; pos < x.size(); pos += block) {
        const std::size_t len = std::min(block, x.size() - pos);
        m += rs.process(span<const float>(x.data() + pos, len), span<float>(got.data() + m, got.size() - m));
      }
      m += rs.flush(span<float>(got.data() + m, got.size() - m));
      CHECK(g.count() == 0);
    }
    REQUIRE(m == n);
    CHECK(std::memcmp(got.data(), ref.data(), n * sizeof(float)) == 0);
  }
}

namespace {
int run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  if (rc == -1) return -1;
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
}  // namespace

// sox upsamples a 16 kHz reference to 44.1 kHz (16-bit, no dither) and 48 kHz (float 32);
// our reader + resampler bring it back. On speech frames the log filterbank energies are
// within 0.05 of the original's (the criterion).
TEST_CASE("sox 44.1/48 kHz round trip preserves log filterbank energies", "[audio][resample][sox]") {
  if (run("sox --version > /dev/null 2>&1") != 0) FAIL("sox is required for this test (apt-get install sox); it was not found on PATH");
  const std::string src = audio_test::data("dialogue_speakerA.wav");
  const auto x = audio_test::load_wav("dialogue_speakerA.wav");
  REQUIRE(!x.empty());
  const auto ref = audio_test::extract<>(x);
  REQUIRE(!ref.empty());
  const std::string dir = tmp_dir();
  struct variant {
    int rate;
    const char* enc;
  };
  for (const variant v : {variant{44100, "-b 16"}, variant{48000, "-e floating-point -b 32"}}) {
    const std::string out = dir + "/up" + std::to_string(v.rate) + ".wav";
    const std::string cmd = "sox -D '" + src + "' " + v.enc + " '" + out + "' rate -v -b 99 " + std::to_string(v.rate) + " 2>&1";
    REQUIRE(run(cmd) == 0);
    auto w = io::read_wav_16k(out);
    REQUIRE(w.ok());
    const auto fr = audio_test::extract<>(w->samples);
    REQUIRE(fr.size() + 2 >= ref.size());
    double worst = 0;
    std::size_t speech = 0;
    double worst_t = 0;
    int worst_band = -1;
    for (std::size_t k = 0; k < std::min(fr.size(), ref.size()); ++k) {
      // speech frames with sound in them (a bridged pause of exact zeros has logfbank
      // = ln(eps) = -36 in the original, which no resampled copy reproduces)
      if (!ref[k].speech || ref[k].energy_db < 30.0f) continue;
      ++speech;
      for (int j = 0; j < 26; ++j) {
        const double d = std::abs(fr[k].logfbank[j] - ref[k].logfbank[j]);
        if (d > worst) {
          worst = d;
          worst_t = 0.0125 + 0.01 * double(k);
          worst_band = j;
        }
      }
    }
    INFO(v.rate << " Hz round trip: " << speech << " speech frames, max |d logfbank| " << worst << " (band "
                << worst_band << " at " << worst_t << " s)");
    CHECK(speech > 300);
    CHECK(worst <= 0.05);
  }
  fs::remove_all(dir);
}

TEST_CASE("RTTM parsing and per-speaker activity gate the mixed track", "[audio][rttm]") {
  const std::string text =
      "; comment\n"
      "SPEAKER dialogue 1 0.5 2.356625 <NA> <NA> A <NA> <NA>\n"
      "SPEAKER dialogue 1 3.556625 2.1295 <NA> <NA> B <NA> <NA>\n"
      "SPEAKER dialogue 1 6.386125 2.22625 <NA> <NA> A <NA> <NA>\n"
      "SPEAKER dialogue 1 9.312375 1.538938 <NA> <NA> B <NA> <NA>\n"
      "SPEAKER dialogue 1 11.551313 1.91775 <NA> <NA> A <NA> <NA>\n";
  auto r = io::parse_rttm(text, "d.rttm");
  REQUIRE(r.ok());
  REQUIRE(r->segments.size() == 5);
  REQUIRE(r->speakers == std::vector<std::string>{"A", "B"});
  CHECK(r->segments[1].end_s() == Approx(5.686125));
  auto bad = io::parse_rttm("SPEAKER f 1 x 1.0 <NA> <NA> A <NA> <NA>\n", "b.rttm");
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.err().message() == "b.rttm: line 1, field 4 (tbeg): not a number: 'x'");
  auto short_line = io::parse_rttm("SPEAKER f 1 0.5\n", "c.rttm");
  REQUIRE_FALSE(short_line.ok());
  CHECK(short_line.err().where == "line 1");

  const auto mix = audio_test::load_wav("dialogue_mix.wav");
  const auto a = audio_test::load_wav("dialogue_speakerA.wav");
  REQUIRE(!mix.empty());
  REQUIRE(mix.size() == a.size());
  const auto fm = audio_test::extract<>(mix);
  const auto fa = audio_test::extract<>(a);
  REQUIRE(fm.size() == fa.size());
  const auto act = io::speaker_activity(*r, "A", fm.size());
  CHECK(act[static_cast<std::size_t>((1.0 - 0.0125) * 100)]);
  CHECK_FALSE(act[static_cast<std::size_t>((4.0 - 0.0125) * 100)]);
  const auto ga = io::gate_by_speaker(fm, act);
  std::size_t same = 0;
  for (std::size_t k = 0; k < ga.size(); ++k) same += ga[k].speech == fa[k].speech ? 1 : 0;
  const double agree = double(same) / double(ga.size());
  INFO("A's stream from the mix gated by the RTTM vs A's own track: speech agreement " << agree);
  CHECK(agree >= 0.95);
}

