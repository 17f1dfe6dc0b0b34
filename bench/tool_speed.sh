#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# CPU time of `s3gaze animate` on the two-minute two-agent demo dialogue (bench_tool's input:
# make_long_dialogue.py --demo-scene), start-up excluded: CPU(120 s run) - CPU(1 s run), the
# best of REPS runs each, the tools interleaved run by run (this VM's speed drifts). Compare
# with bench_tool's BM_tool_pipeline_offline (the pipeline alone on the same audio).
#
#   bench/tool_speed.sh "TOOL [TOOL...]" [REPS=5] [EXT=json]
set -euo pipefail
tools=($1)
reps=${2:-5}
ext=${3:-json}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 "$here/make_long_dialogue.py" "$work/d120" --seconds 120 --demo-scene 2>/dev/null
/usr/bin/python3 "$here/make_long_dialogue.py" "$work/d1" --seconds 1 --demo-scene 2>/dev/null
declare -A best
for ((r = 0; r < reps; r++)); do
  for i in "${!tools[@]}"; do
    for d in d120 d1; do
      /usr/bin/time -f "%U %S" -o "$work/t" "${tools[$i]}" animate "$work/$d/scene.json" -o "$work/out.$ext" -q
      cpu=$(awk '{printf "%.3f", $1 + $2}' "$work/t")
      k="$i.$d"
      if [ -z "${best[$k]:-}" ] || awk -v a="$cpu" -v b="${best[$k]}" 'BEGIN{exit !(a < b)}'; then best[$k]=$cpu; fi
    done
  done
done
printf "%-50s %10s %10s %14s %10s\n" tool cpu_120s cpu_1s cpu_excl_start x_realtime
for i in "${!tools[@]}"; do
  a=${best[$i.d120]}; b=${best[$i.d1]}
  printf "%-50s %10s %10s %14s %10s\n" "${tools[$i]}" "$a" "$b" "$(awk -v a="$a" -v b="$b" 'BEGIN{printf "%.3f", a - b}')" \
    "$(awk -v a="$a" -v b="$b" 'BEGIN{printf "%.0f", 119 / (a - b)}')"
done
