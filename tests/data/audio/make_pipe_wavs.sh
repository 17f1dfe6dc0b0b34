#!/usr/bin/env bash
# Regenerates pipe_ffmpeg.wav and pipe_sox.wav: the first 0.8 s of utt_hello_enus.wav written
# by ffmpeg and by sox to a pipe, so their headers carry placeholder sizes (ffmpeg: RIFF and
# data 0xFFFFFFFF; sox: data 0x7FFFF000). tests/audio/test_io.cpp reads them.
set -euo pipefail
cd "$(dirname "$0")"
ffmpeg -v error -i utt_hello_enus.wav -t 0.8 -f wav - | cat > pipe_ffmpeg.wav
sox utt_hello_enus.wav -t wav - trim 0 0.8 2>/dev/null | cat > pipe_sox.wav
