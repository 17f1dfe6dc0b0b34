#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Second README command: build and run every test.
#   1. release build: unit tests, per-header checks (incl. -fno-exceptions -fno-rtti -Werror),
#      tool, benchmarks (built, not run), then ctest; then the default (run-time dispatched)
#      build's net/audio/pipeline tests on every ISA path, also under qemu-x86_64; then the
#      browser build's tests (tests/web/run.sh)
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
      # The default build (no -march, run-time ISA dispatch: include/s3gaze/net/simd/dispatch.hpp)
      # of the net, audio and pipeline tests and the tool: every table this CPU runs (forced in
      # turn), the per-ISA symbol check, the tests under qemu-x86_64 as an SSE-only CPU
      # (Westmere) and an AVX2 CPU without AVX-512 (Haswell), and the tool's output against the
      # -march=native build's (the same bits on the same CPU).
      stamp "dispatched default build"
      cmake -S . -B build/dispatch -G Ninja -DCMAKE_BUILD_TYPE=Release -DS3GAZE_TEST_AREAS="net;audio;pipeline" \
            -DS3GAZE_BUILD_HEADER_CHECK=OFF -DS3GAZE_BUILD_API_EXAMPLES=OFF -DS3GAZE_BUILD_BINDINGS=OFF -DS3GAZE_INSTALL=OFF >/dev/null
      cmake --build build/dispatch -j"$jobs"
      stamp "dispatched tests (best table, each forced table, symbols)"
      ctest --test-dir build/dispatch -j"$jobs" --output-on-failure -R "^(net|audio|pipeline|dispatch):"
      # Under qemu (about 100x slower) every test of the three areas but the pipeline's two
      # long ones (the 10-minute allocation count and the streaming-vs-offline sweep over block
      # sizes, which the forced runs above cover on every table); both CPUs in parallel.
      stamp "dispatched tests under qemu-x86_64 -cpu Westmere and -cpu Haswell"
      qemu_area() {
        local cpu=$1 area=$2 spec=()
        [ "$area" = pipeline ] &&
          spec=('~"no allocation after init over a 10-minute two-agent stream"~"streaming gives the offline frames bit for bit in any block size"')
        (cd build/dispatch/tests && qemu-x86_64 -cpu "$cpu" ./test_"$area" "${spec[@]}" >/dev/null) ||
          { echo "qemu -cpu $cpu: test_$area failed" >&2; return 1; }
      }
      pids=()
      for cpu in Westmere Haswell; do
        (for area in net audio pipeline; do qemu_area "$cpu" "$area" || exit 1; done) & pids+=($!)
      done
      for p in "${pids[@]}"; do wait "$p"; done
      stamp "dispatched tool output equals the native build's"
      tmpd=$(mktemp -d)
      build/release/bin/s3gaze animate examples/data/demo/scene.json -o "$tmpd/native.json" >/dev/null
      build/dispatch/bin/s3gaze animate examples/data/demo/scene.json -o "$tmpd/dispatch.json" >/dev/null
      cmp "$tmpd/native.json" "$tmpd/dispatch.json"
      rm -rf "$tmpd"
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
      # The human-timing table check compares figures measured by the release build's tools
      # (native, -O3) with docs/models.md; the -O1 sanitized tools need not round alike.
      # Two realism measurements (the low-latency configuration's realism, the head against the
      # voice over three corpora) run the same pipelines as the pipeline and realism cases that
      # stay here, only over more audio (4 and 2 minutes under ASan): release runs them.
      ctest --preset asan -j"$jobs" -E "^(consumer|viewer|compile_fail|embedded-qemu): ?|^bindings: ?(python|csharp|blender|windows|c realtime|c readme)|^docs: human-timing|^models: ?(low-latency pipeline: its realism|default models: the head leads the voice)"
      ;;
    fuzz)
      stamp "fuzz (short runs)"
      bash scripts/fuzz.sh "${S3GAZE_FUZZ_SECONDS:-60}"
      ;;
    *) echo "unknown stage $s" >&2; exit 2 ;;
  esac
done
stamp "all stages passed: ${stages[*]}"
