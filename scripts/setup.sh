#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# First README command: install dependencies, build the s3gaze tool, run the demo.
# Output goes to ./s3gaze-demo (every export format, the SVG timeline and viewer.html).
#
#   bash scripts/setup.sh [--no-deps] [--build-dir DIR] [OUT_DIR]
#
#   --no-deps        do not run scripts/deps.sh (the apt packages are already installed)
#   --build-dir DIR  build the tool in DIR instead of build/release; a DIR that is already
#                    configured (has a CMakeCache.txt, e.g. from `cmake --preset release`) is
#                    kept as it is configured and only the s3gaze_tool target is built
#   OUT_DIR          where the demo goes (default ./s3gaze-demo)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
deps=1
build="$here/build/release"
reuse=0
out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --no-deps) deps=0 ;;
    --build-dir)
      [ $# -ge 2 ] || { echo "setup.sh: --build-dir needs a directory" >&2; exit 2; }
      build=$(mkdir -p "$2" && cd "$2" && pwd)
      [ -f "$build/CMakeCache.txt" ] && reuse=1
      shift ;;
    -h|--help) sed -n '3,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "setup.sh: unknown option '$1' (see: bash scripts/setup.sh --help)" >&2; exit 2 ;;
    *) [ -z "$out" ] || { echo "setup.sh: more than one output directory ('$out', '$1')" >&2; exit 2; }
       out=$1 ;;
  esac
  shift
done
out=${out:-$PWD/s3gaze-demo}
[ "$deps" = 1 ] && bash "$here/scripts/deps.sh"
if [ "$reuse" = 0 ]; then
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DS3GAZE_NATIVE=ON \
    -DS3GAZE_BUILD_TESTS=OFF -DS3GAZE_BUILD_HEADER_CHECK=OFF >/dev/null
fi
cmake --build "$build" --target s3gaze_tool -j"$(nproc)"
if "$build/bin/s3gaze" help demo >/dev/null 2>&1; then
  "$build/bin/s3gaze" demo -o "$out"
  echo "demo written to $out (open $out/viewer.html in a browser)"
else
  "$build/bin/s3gaze" selftest
fi
