#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Bare-metal Cortex-M7 builds (hard float FPv5-D16, no exceptions, no RTTI, scalar kernels):
#   1. tests/embedded/cm7_*.cpp: every core header compiled and linked into a small image;
#   2. the qemu mps2-an500 image (embedded/): pipeline<embedded_config> streaming a clip over
#      semihosting, linked into exactly 1 MB flash / 512 KB RAM (embedded/mps2_an500.ld), so an
#      overflow fails the link; fails too if malloc (or any heap) is linked in.
# Prints the image's flash (text + rodata + data init) and static RAM (data + bss + stack
# reserve) and the largest symbols. With RUN=1 (and qemu-system-arm) it also runs the image on
# a clip (tests/embedded/qemu_compare.cmake does that in CTest).
#   scripts/build-embedded.sh [OUT_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$here/build/cm7}
# Eigen and xsimd (host packages) without the rest of /usr/include, in one fixed place so the
# compile commands, and so ccache's hashes, are the same whatever OUT_DIR is.
deps=$here/build/cm7-deps
mkdir -p "$out" "$deps"
for d in Eigen:/usr/include/eigen3/Eigen xsimd:/usr/include/xsimd; do
  ln -sfn "${d#*:}" "$deps/${d%%:*}"
done
cxx=(arm-none-eabi-g++)
cc=(arm-none-eabi-gcc)
if command -v ccache >/dev/null 2>&1; then cxx=(ccache arm-none-eabi-g++); cc=(ccache arm-none-eabi-gcc); fi
fpu=${S3GAZE_CM7_FPU:-fpv5-d16}
arch=(-mcpu=cortex-m7 -mthumb -mfpu="$fpu" -mfloat-abi=hard)
# S3GAZE_CM7_KERNELS=scalar: the image's networks on the scalar reference kernels (timing only).
kdef=()
[ "${S3GAZE_CM7_KERNELS:-}" = scalar ] && kdef=(-DS3GAZE_CM7_SCALAR_KERNELS)
flags=(-std=gnu++17 "${kdef[@]}" "${arch[@]}" -O2
       -fno-exceptions -fno-rtti -fno-threadsafe-statics -ffp-contract=off -Wall -Wextra -Wpedantic -Werror
       -ffunction-sections -fdata-sections
       -DEIGEN_NO_MALLOC -DNDEBUG
       -I"$here/include" -I"$here/models" -I"$here/tests/support/weights" -isystem "$deps")

# 1. the core headers
mkdir -p "$out/core"
for src in "$here"/tests/embedded/cm7_*.cpp; do
  "${cxx[@]}" "${flags[@]}" -c "$src" -o "$out/core/$(basename "${src%.cpp}").o"
done
arm-none-eabi-g++ "${arch[@]}" --specs=nosys.specs -Wl,--gc-sections "$out"/core/*.o -o "$out/s3gaze_cm7.elf"
arm-none-eabi-size "$out/s3gaze_cm7.elf"
echo "cortex-m7: core headers compiled and linked"

# 2. the qemu image
img=$out/s3gaze_mps2_an500.elf
"${cc[@]}" "${arch[@]}" -O2 -Wall -Wextra -Werror -ffunction-sections -c "$here/embedded/startup_cm7.c" -o "$out/startup_cm7.o"
# arm-none-eabi-g++ 12 reports a false -Waggressive-loop-optimizations in dsp.hpp's
# det_logf_clamped tail loop once it is inlined with n = 64 (the loop runs 64 times).
"${cxx[@]}" "${flags[@]}" -Wno-aggressive-loop-optimizations -c "$here/embedded/main_cm7.cpp" -o "$out/main_cm7.o"
# -nostartfiles: our reset handler; no nosys stubs: a heap (_sbrk) cannot link.
arm-none-eabi-g++ "${arch[@]}" -nostartfiles -T "$here/embedded/mps2_an500.ld" -Wl,--gc-sections \
  -Wl,-Map="$out/s3gaze_mps2_an500.map" "$out/startup_cm7.o" "$out/main_cm7.o" -lm -lc -lgcc -o "$img"
if arm-none-eabi-nm "$img" | grep -Eq ' [TtWw] (malloc|_malloc_r|free|_free_r|_sbrk|_sbrk_r|realloc|calloc|_Znwj|_Znaj)$'; then
  echo "embedded image links an allocator:" >&2
  arm-none-eabi-nm "$img" | grep -E ' (malloc|_malloc_r|free|_free_r|_sbrk|_sbrk_r|realloc|calloc|_Znwj|_Znaj)$' >&2
  exit 1
fi
# Section sizes (Berkeley: text = .text + .rodata + .ARM.* + init arrays, data, bss + stack).
read -r text data bss _ < <(arm-none-eabi-size "$img" | tail -1)
stack=$(( 0x$(arm-none-eabi-nm "$img" | awk '$3=="__stack_size"{print $1}') ))
echo "mps2-an500 image ($fpu): flash $((text + data)) B of 1048576 (text+rodata $text, .data init $data);" \
     "RAM $((data + bss)) B of 524288 (.data $data, .bss $((bss - stack)), stack reserve $stack)"
echo "largest RAM symbols:"
arm-none-eabi-nm --size-sort -S -C "$img" | awk '$3 ~ /[bBdD]/' | tail -5
echo "largest flash symbols:"
arm-none-eabi-nm --size-sort -S -C "$img" | awk '$3 ~ /[tTrR]/' | tail -5
# Double-precision arithmetic done in software shows as libgcc __aeabi_d* routines. With
# FPv5-D16 only the int64 <-> double conversions are (their object file also holds dadd/dsub).
echo "software double routines linked:" $(arm-none-eabi-nm "$img" | awk '$3 ~ /^__aeabi_d/ {print $3}')

# 3. PROFILE=1: the per-stage profile image (embedded/profile_cm7.cpp; docs/embedded.md runs it)
#    and the sizeof table of the pipeline's members (embedded/sizes_cm7.cpp).
if [ "${PROFILE:-0}" = 1 ]; then
  "${cxx[@]}" "${flags[@]}" -Wno-aggressive-loop-optimizations -c "$here/embedded/profile_cm7.cpp" -o "$out/profile_cm7.o"
  arm-none-eabi-g++ "${arch[@]}" -nostartfiles -T "$here/embedded/mps2_an500.ld" -Wl,--gc-sections \
    "$out/startup_cm7.o" "$out/profile_cm7.o" -lm -lc -lgcc -o "$out/s3gaze_profile.elf"
  echo "profile image: $out/s3gaze_profile.elf"
  "${cxx[@]}" "${flags[@]}" -c "$here/embedded/sizes_cm7.cpp" -o "$out/sizes_cm7.o"
  echo "sizeof (bytes, Cortex-M7):"
  arm-none-eabi-nm -S "$out/sizes_cm7.o" | awk '$4 ~ /^size_/ {print $4, $2}' |
    while read -r n s; do echo "  ${n#size_} $((16#$s))"; done
fi
