#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Regenerates the shipped demo dialogue (examples/data/demo/) from text alone.
#
# Source: synthesised speech, espeak-ng (GPL-3.0 program; its output audio is not covered by
# the program's licence) with the voices en+f3 ("alice") and en-us+m3 ("bob"), converted to
# 16 kHz mono 16-bit with sox. The dialogue text, timings, scene and script are written for
# s3gaze and are CC0 (see README.md).
#
# Every word is synthesised on its own and placed at a time chosen here, so the word timings
# in the transcripts are exact by construction (not recognised). A low-level noise floor
# from a fixed linear congruential generator makes the silences realistic and keeps the
# output deterministic: the same espeak-ng and sox versions give the same bytes.
#
# Needs: espeak-ng, sox, /usr/bin/python3 (standard library only).
# Usage: examples/data/demo/make_demo.sh [OUTDIR]   (default: the script's own directory)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
out="${1:-$here}"
mkdir -p "$out"
command -v espeak-ng >/dev/null || { echo "make_demo.sh: espeak-ng not found (apt-get install espeak-ng)" >&2; exit 1; }
command -v sox >/dev/null || { echo "make_demo.sh: sox not found (apt-get install sox)" >&2; exit 1; }
exec /usr/bin/python3 "$here/make_demo.py" "$out"
