#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds the libFuzzer targets in tests/fuzz/ with clang and runs each for its share of
# TOTAL seconds (default 60), seeded from tests/fuzz/corpus/<target>/. Any crash, leak,
# timeout or UB report fails the run.  scripts/fuzz.sh [TOTAL_SECONDS] [build-dir]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
total=${1:-60}
out=${2:-$here/build/fuzz}
shopt -s nullglob
targets=("$here"/tests/fuzz/fuzz_*.cpp)
if [ ${#targets[@]} -eq 0 ]; then echo "fuzz: no targets"; exit 0; fi
cmake -S "$here" -B "$out" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DS3GAZE_BUILD_TESTS=OFF -DS3GAZE_BUILD_EXAMPLES=OFF -DS3GAZE_BUILD_HEADER_CHECK=OFF -DS3GAZE_BUILD_FUZZ=ON >/dev/null
cmake --build "$out" -j"$(nproc)"
per=$(( total / ${#targets[@]} )); [ "$per" -ge 2 ] || per=2
for src in "${targets[@]}"; do
  name=$(basename "${src%.cpp}")
  corpus="$here/tests/fuzz/corpus/${name#fuzz_}"
  work="$out/corpus/$name"; mkdir -p "$work"
  seeds=(); [ -d "$corpus" ] && seeds=("$corpus")
  echo "fuzz: $name for ${per}s"
  "$out/tests/fuzz/$name" -max_total_time="$per" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    "$work" "${seeds[@]}" 2>"$out/$name.log" || { tail -50 "$out/$name.log"; echo "fuzz: $name FAILED"; exit 1; }
  grep -E "stat::number_of_executed_units|cov:" "$out/$name.log" | tail -2
done
echo "fuzz: all targets ran clean"
