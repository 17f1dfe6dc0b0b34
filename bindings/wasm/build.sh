#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# bindings/wasm/build.sh [OUT_DIR] [--scalar]: the WebAssembly module of s3gaze with Debian's
# emscripten (apt emscripten, 3.1.6). It compiles the C API (bindings/c/src/s3gaze_capi.cpp,
# unchanged) and bindings/wasm/s3gaze_wasm.c into one ES module with the wasm embedded
# (SINGLE_FILE): OUT_DIR/s3gaze_wasm.mjs (default: bindings/npm/dist).
#
# SIMD: -msimd128 -msse2: xsimd 8.1 has no wasm target, so the library's SSE2 kernels are
# compiled through emscripten's SSE2-to-SIMD128 headers (the native x86-64 build without
# -mavx uses the same SSE2 kernels). --scalar builds without SIMD (xsimd off: the scalar
# reference kernels) for the comparison in bench/README.md.
# Eigen is built without its own vectorisation (EIGEN_DONT_VECTORIZE: its SSE path uses x86
# inline asm under clang-as-GNU); s3gaze's hot loops go through xsimd, not Eigen.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out="$root/bindings/npm/dist"
simd=(-msimd128 -msse2)
name=s3gaze_wasm
for a in "$@"; do
  case "$a" in
    --scalar) simd=(); name=s3gaze_wasm_scalar ;;
    *) out="$a" ;;
  esac
done
mkdir -p "$out"
out=$(cd "$out" && pwd)
# Debian's emscripten runs on Debian's node and its acorn (NODE_PATH); another node first on
# PATH cannot see it.
export NODE_PATH=${NODE_PATH:-/usr/share/nodejs}
export PATH=/usr/bin:$PATH
export EM_NODE_JS=${EM_NODE_JS:-/usr/bin/node}
# Eigen, xsimd and nlohmann-json through a folder of their own: emcc must not see /usr/include.
inc="$root/build/wasm/inc"
mkdir -p "$inc"
for p in "Eigen=/usr/include/eigen3/Eigen" "xsimd=/usr/include/xsimd" "nlohmann=/usr/include/nlohmann"; do
  ln -sfn "${p#*=}" "$inc/${p%%=*}"
done
obj="$root/build/wasm/obj${simd:+-simd}"
mkdir -p "$obj"
# -ffile-prefix-map: source paths in the module (assert messages) relative to the repository,
# so the shipped file does not carry the build machine's paths and is the same from any clone.
cflags=(-O2 -ffp-contract=off "${simd[@]}" -ffile-prefix-map="$root"=. -I"$root/bindings/c/include")
cxxflags=(-std=c++17 "${cflags[@]}" -fexceptions -DEIGEN_DONT_VECTORIZE -DS3GAZE_BUILDING_CAPI -DS3GAZE_ASSERT_MODE=3
  -include "$here/compat/wasm_compat.hpp" -I"$inc" -I"$root/include" -I"$root/models")
# Recompile only when a source is newer than the object (the C++ compile takes ~2 min).
if [ ! -f "$obj/capi.o" ] || [ -n "$(find "$root/include" "$root/models" "$root/bindings/c" "$here/compat" "$0" -newer "$obj/capi.o" -type f -print -quit)" ]; then
  emcc "${cxxflags[@]}" -c "$root/bindings/c/src/s3gaze_capi.cpp" -o "$obj/capi.o"
fi
emcc "${cflags[@]}" -std=c99 -c "$here/s3gaze_wasm.c" -o "$obj/glue.o"
fns=$(grep -ho 's3gaze_[a-z0-9_]*(' "$root/bindings/c/include/s3gaze.h" | sort -u | sed 's/($//')
fns="$fns $(grep -ho '^[a-z0-9_* ]*s3gw_[a-z_]*(' "$here/s3gaze_wasm.c" | grep -o 's3gw_[a-z_]*' | sort -u) malloc free"
exports=$(for f in $fns; do printf '"_%s",' "$f"; done)
emcc "${cflags[@]}" -fexceptions "$obj/capi.o" "$obj/glue.o" -o "$out/$name.mjs" \
  -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createS3GazeModule -sSINGLE_FILE=1 \
  -sENVIRONMENT=web,worker -sALLOW_MEMORY_GROWTH=1 -sINITIAL_MEMORY=33554432 \
  -sFILESYSTEM=1 -sEXPORTED_FUNCTIONS="[${exports%,}]" \
  -sEXPORTED_RUNTIME_METHODS='["UTF8ToString","stringToUTF8","lengthBytesUTF8","HEAPU8","HEAPF32","HEAP32","HEAPU32","HEAPF64","FS"]'
ls -l "$out/$name.mjs"
