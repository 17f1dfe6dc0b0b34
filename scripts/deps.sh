#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs what s3gaze needs on Debian 12 (idempotent, quiet). Run as root (or with sudo).
#   scripts/deps.sh          build + test dependencies (what CI needs; python3-torch is among
#                            them: the retraining walk-through test trains a tiny model)
set -euo pipefail
pkgs=(build-essential cmake ninja-build git pkg-config
      libeigen3-dev libxsimd-dev nlohmann-json3-dev catch2 libbenchmark-dev
      python3 python3-numpy python3-torch espeak-ng sox
      libsndfile1-dev ffmpeg
      g++-aarch64-linux-gnu qemu-user gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib libnewlib-arm-none-eabi
      clang libclang-rt-14-dev chromium
      python3-pytest python3-venv python3-pip python3-setuptools python3-wheel
      mono-mcs mono-runtime blender wine wine64 gcc-mingw-w64-x86-64-posix g++-mingw-w64-x86-64-posix
      qemu-system-arm)
command -v node >/dev/null 2>&1 || pkgs+=(nodejs npm)
pkgs+=(emscripten)  # bindings/wasm/build.sh (runs on Debian's /usr/bin/node, which it pulls in)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO=sudo
  echo "installing: ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
# JavaScript side (viewer bundle, glTF validator, playwright-core): from the npm registry,
# pinned by viewer/package-lock.json.
here=$(cd "$(dirname "$0")/.." && pwd)
if [ -f "$here/viewer/package-lock.json" ]; then
  if [ ! -d "$here/viewer/node_modules" ] || [ "$here/viewer/package-lock.json" -nt "$here/viewer/node_modules/.package-lock.json" ]; then
    (cd "$here/viewer" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  fi
fi
# tests/web (three, @pixiv/three-vrm, playwright-core), pinned by tests/web/package-lock.json.
if [ -f "$here/tests/web/package-lock.json" ]; then
  if [ ! -d "$here/tests/web/node_modules" ] || [ "$here/tests/web/package-lock.json" -nt "$here/tests/web/node_modules/.package-lock.json" ]; then
    (cd "$here/tests/web" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  fi
fi
echo "dependencies ok"
