#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# tests/web/run.sh BUILD_DIR: the browser side, after a native build in BUILD_DIR (it needs its
# lib/capi_reference, the C++ pipeline's frames):
#   1. bindings/wasm/build.sh (emscripten: the wasm ES module into bindings/npm/dist)
#   2. parity.mjs: wasm frames vs native on the demo (Node), with face scanning (the default)
#      and without (faceScan: false vs capi_reference --no-face-scan); live_scene.mjs: agent poses and
#      hotspot keys set while streaming == the same keys in the scene; crosstalk.mjs: the character's voice
#      at -20 dB in the microphone (with the package's gateLeak)
#   3. pack_test.sh: npm pack, offline install in an empty folder, README example, adapters
#   4. live_test.mjs: viewer/live.html in headless Chromium, fake microphone (the user with the
#      character at -20 dB), S3GAZE_LIVE_SECONDS (default 60 s of audio); then 20 s with the
#      page's face scanning off (?faceScan=0) against the native pipeline without it
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$(cd "${1:?usage: tests/web/run.sh BUILD_DIR}" && pwd)
node=/usr/bin/node
t0=$(date +%s)
stamp() { echo "-- [$(( $(date +%s) - t0 ))s] $*"; }
[ -x "$build/lib/capi_reference" ] || cmake --build "$build" --target capi_reference
stamp "wasm build"
bash "$root/bindings/wasm/build.sh"
ref=$(mktemp -d)
trap 'rm -rf "$ref"' EXIT
"$build/lib/capi_reference" "$root/examples/data/demo/scene.json" 7 30 "$ref/reference_7.bin" >/dev/null
"$build/lib/capi_reference" "$root/examples/data/demo/scene.json" 7 30 "$ref/reference_7_noscan.bin" --no-face-scan >/dev/null
stamp "parity (Node)"
"$node" "$here/parity.mjs" "$root/bindings/npm/src/index.mjs" "$root/examples/data/demo" "$ref/reference_7.bin"
"$node" "$here/parity.mjs" "$root/bindings/npm/src/index.mjs" "$root/examples/data/demo" "$ref/reference_7_noscan.bin" --no-face-scan
"$build/lib/capi_reference" "$root/examples/data/demo/scene.json" 7 30 "$ref/reference_7_ll.bin" --low-latency >/dev/null
"$node" "$here/parity.mjs" "$root/bindings/npm/src/index.mjs" "$root/examples/data/demo" "$ref/reference_7_ll.bin" --low-latency
"$node" "$here/errors.mjs" "$root/bindings/npm/src/index.mjs"
"$node" "$here/live_scene.mjs" "$root/bindings/npm/src/index.mjs"
"$node" "$here/crosstalk.mjs" "$root/bindings/npm/src/index.mjs" "$root/examples/data/demo"
stamp "npm pack + adapters"
bash "$here/pack_test.sh"
stamp "live microphone (headless Chromium)"
"$node" "$here/live_test.mjs" "$build/lib/capi_reference" "$root/examples/data/demo" "${S3GAZE_LIVE_SECONDS:-60}"
stamp "live microphone, face scanning off (headless Chromium)"
"$node" "$here/live_test.mjs" "$build/lib/capi_reference" "$root/examples/data/demo" 20 --no-face-scan
stamp "browser tests passed"
