#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# First README command: install dependencies, build the s3gaze tool, run the demo.
# Output goes to ./s3gaze-demo (every export format, the SVG timeline and viewer.html).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bash "$here/scripts/deps.sh"
cmake -S "$here" -B "$here/build/release" -G Ninja -DCMAKE_BUILD_TYPE=Release -DS3GAZE_NATIVE=ON \
  -DS3GAZE_BUILD_TESTS=OFF -DS3GAZE_BUILD_HEADER_CHECK=OFF >/dev/null
cmake --build "$here/build/release" --target s3gaze_tool -j"$(nproc)"
out=${1:-$PWD/s3gaze-demo}
if "$here/build/release/bin/s3gaze" help demo >/dev/null 2>&1; then
  "$here/build/release/bin/s3gaze" demo -o "$out"
  echo "demo written to $out (open $out/viewer.html in a browser)"
else
  "$here/build/release/bin/s3gaze" selftest
fi
