#!/usr/bin/env bash
# Compiles the core headers for a bare-metal Cortex-M7 (hard float, no exceptions, no RTTI,
# scalar fallback) and links a tiny image with newlib's nosys stubs.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$here/build/cm7}
mkdir -p "$out/deps"
for d in Eigen:/usr/include/eigen3/Eigen xsimd:/usr/include/xsimd; do
  ln -sfn "${d#*:}" "$out/deps/${d%%:*}"
done
flags=(-std=gnu++17 -mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard -O2
       -fno-exceptions -fno-rtti -ffp-contract=off -Wall -Wextra -Wpedantic -Werror
       -DEIGEN_NO_MALLOC -DNDEBUG
       -I"$here/include" -I"$here/models" -I"$here/tests/support/weights" -isystem "$out/deps")
for src in "$here"/tests/embedded/*.cpp; do
  arm-none-eabi-g++ "${flags[@]}" -c "$src" -o "$out/$(basename "${src%.cpp}").o"
done
arm-none-eabi-g++ -mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard --specs=nosys.specs \
  -Wl,--gc-sections "$out"/*.o -o "$out/s3gaze_cm7.elf"
arm-none-eabi-size "$out/s3gaze_cm7.elf"
echo "cortex-m7: core headers compiled and linked"
