// SPDX-License-Identifier: MIT
// io::audio_reader compiled without libsndfile (S3GAZE_HAS_SNDFILE undefined, whatever the io
// target says): `nosndfile_probe FILE` reads FILE and exits 0, or prints the error and exits
// 2. tests/audio/test_audio_file.cpp checks what a WAV-only build says about a FLAC file.
#undef S3GAZE_HAS_SNDFILE
#include <cstdio>

#include <s3gaze/io/audio_file.hpp>

int main(int argc, char** argv) {
  if (argc != 2) return 1;
  static_assert(!s3gaze::io::k_has_sndfile, "built without libsndfile");
  s3gaze::io::audio_reader r;
  auto o = r.open(argv[1]);
  if (!o) {
    std::fprintf(stderr, "%s\n", o.err().message().c_str());
    return 2;
  }
  return 0;
}
