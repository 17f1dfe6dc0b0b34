#!/usr/bin/env bash
# Second README command: build and run every test.
#   1. release build: unit tests, per-header checks (incl. -fno-exceptions -fno-rtti -Werror),
#      tool, benchmarks (built, not run), then ctest
#   2. bare-metal Cortex-M7 compile of the core and link of the qemu image (docs/embedded.md)
#   3. aarch64 cross build of the unit tests, run under qemu-aarch64 (NEON path)
#   4. AddressSanitizer + UndefinedBehaviorSanitizer build of the unit tests and the tool (not the
#      API examples, which no test runs), run leak-checked
#   5. short libFuzzer runs of every parser (clang)
# Stages can be picked: scripts/test.sh release embedded aarch64 asan fuzz
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
jobs=$(nproc)
stages=("$@")
[ ${#stages[@]} -gt 0 ] || stages=(release embedded aarch64 asan fuzz)
t0=$(date +%s)
stamp() { echo "== [$(( $(date +%s) - t0 ))s] $*"; }
for s in "${stages[@]}"; do
  case "$s" in
    release)
      stamp "release build"
      cmake --preset release >/dev/null
      cmake --build --preset release -j"$jobs"
      stamp "release tests"
      ctest --preset release -j"$jobs"
      stamp "browser: wasm build, Node parity, npm pack + adapters, live microphone (tests/web/run.sh)"
      bash tests/web/run.sh build/release
      ;;
    embedded)
      stamp "Cortex-M7 build"
      bash scripts/build-embedded.sh build/cm7
      ;;
    aarch64)
      stamp "aarch64 build"
      cmake --preset aarch64 -DS3GAZE_TEST_AREAS="${S3GAZE_AARCH64_AREAS:-core;net;audio;gaze;ik;motion}" >/dev/null
      cmake --build --preset aarch64 -j"$jobs"
      stamp "aarch64 tests (qemu-aarch64)"
      # The tool is not cross-built (S3GAZE_BUILD_EXAMPLES=OFF), so the one test that drives
      # it is run by the native stages only.
      ctest --preset aarch64 -j"$jobs" -E "features tool tests"
      ;;
    asan)
      stamp "ASan+UBSan build"
      cmake --preset asan >/dev/null
      cmake --build --preset asan -j"$jobs"
      stamp "ASan+UBSan tests"
      # The packaging test (a consumer project built and installed with the default flags) and
      # the viewer's browser tests run no sanitized code, nor do the compile-only checks of the
      # configuration contract: the release stage runs them. So do the bindings' Python, C#,
      # Blender and Windows tests (their hosts - python3, mono, blender, wine - would need the ASan
      # runtime preloaded; the C program covers the same C API code under ASan+UBSan here), the
      # README C example (built without sanitizers), and the C API's real-time test, which
      # interposes malloc as ASan does.
      # The Cortex-M7 image under qemu (embedded-qemu) runs no sanitized code either (its host
      # side is the pipeline, sanitized by the pipeline and embedded tests): release runs it.
      ctest --preset asan -j"$jobs" -E "^(consumer|viewer|compile_fail|embedded-qemu): ?|^bindings: ?(python|csharp|blender|windows|c realtime|c readme)"
      ;;
    fuzz)
      stamp "fuzz (short runs)"
      bash scripts/fuzz.sh "${S3GAZE_FUZZ_SECONDS:-60}"
      ;;
    *) echo "unknown stage $s" >&2; exit 2 ;;
  esac
done
stamp "all stages passed: ${stages[*]}"
