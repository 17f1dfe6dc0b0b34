#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Peak resident memory and time of `s3gaze animate` on a long two-agent dialogue with
# word-level Whisper transcripts and a tagged script (bench/make_long_dialogue.py), to JSON,
# CSV and BVH at 30 and 100 fps, measured with /usr/bin/time -v. Inputs go to a temp dir
# (2 hours of two 16 kHz tracks are 460 MB) and are removed afterwards.
#
#   bench/tool_memory.sh TOOL [SECONDS=7200] [FORMATS="json csv bvh"] [FPS="30 100"] [INPUT_OPTIONS]
#
# INPUT_OPTIONS go to make_long_dialogue.py, e.g. "--audio demo --no-transcripts": the demo's
# voices and no transcripts, the script laid on each agent's voice activity.
set -euo pipefail
tool=$(readlink -f "$1")
secs=${2:-7200}
formats=${3:-json csv bvh}
rates=${4:-30 100}
input_opts=${5:-}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 "$here/make_long_dialogue.py" "$work/in" --seconds "$secs" $input_opts
printf "%-6s %5s %12s %10s\n" format fps peak_rss_MB wall_s
for f in $formats; do
  for r in $rates; do
    /usr/bin/time -v "$tool" animate "$work/in/scene.json" -o "$work/out.$f" --fps "$r" -q 2> "$work/time.txt" ||
      { cat "$work/time.txt" >&2; exit 1; }
    kb=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$work/time.txt")
    wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$work/time.txt")
    printf "%-6s %5s %12.1f %10s\n" "$f" "$r" "$(awk -v k="$kb" 'BEGIN{print k/1024}')" "$wall"
    rm -f "$work/out.$f"
  done
done
