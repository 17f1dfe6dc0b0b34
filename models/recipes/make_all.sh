#!/bin/sh
# Regenerates the default models from nothing:
#   corpus (espeak-ng) -> features + teacher labels (s3gaze dump_features) -> training (PyTorch)
#   -> models/data/*.json (committed sources) -> models/s3gaze/models/*.hpp (export_weights.py).
#
# Usage: models/recipes/make_all.sh [WORK_DIR]      (default WORK_DIR=/work/corpus-build)
# Environment: BUILD (cmake build dir with the s3gaze tool; default /work/build-models),
#   DIALOGUES (36 x 300 s = 3 h), TRAIN_BUDGET_MIN (per model, default 20), THREADS (2),
#   FIT_TEACHER=1 to re-fit the gaze teacher first (prints new defaults for teacher.hpp).
# Needs: espeak-ng, Debian's /usr/bin/python3 with python3-torch and python3-numpy, cmake, ninja.
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
WORK=${1:-/work/corpus-build}
BUILD=${BUILD:-/work/build-models}
DIALOGUES=${DIALOGUES:-36}
BUDGET=${TRAIN_BUDGET_MIN:-20}
THREADS=${THREADS:-2}
PY=/usr/bin/python3
mkdir -p "$WORK/corpus" "$WORK/dump"

if [ "${FIT_TEACHER:-0}" = 1 ]; then
  $PY "$ROOT/models/recipes/fit_teacher.py" --hours 6 --iters 200
fi

[ -f "$BUILD/build.ninja" ] || cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DS3GAZE_TEST_AREAS=models
cmake --build "$BUILD" --target s3gaze_tool -j2
TOOL="$BUILD/bin/s3gaze"

$PY "$ROOT/models/recipes/make_corpus.py" --out "$WORK/corpus" --dialogues "$DIALOGUES" --seconds 300 --seed 1 --jobs 2

for d in "$WORK"/corpus/d*; do
  b=$(basename "$d")
  i=$(echo "$b" | sed 's/^d0*//'); i=${i:-0}
  mkdir -p "$WORK/dump/$b"
  "$TOOL" dump_features "$d" --out "$WORK/dump/$b" --seed $((i + 1)) >/dev/null
done

$PY "$ROOT/models/recipes/train_aversion.py" --dumps "$WORK/dump" --out-json "$ROOT/models/data/aversion_v1.json" \
  --metrics "$ROOT/models/data/aversion_v1_metrics.json" --budget-min "$BUDGET" --threads "$THREADS"
$PY "$ROOT/models/recipes/train_rhythm.py" --dumps "$WORK/dump" --out-json "$ROOT/models/data/rhythm_v1.json" \
  --metrics "$ROOT/models/data/rhythm_v1_metrics.json" --budget-min "$BUDGET" --threads "$THREADS"
"$ROOT/models/recipes/export_models.sh"
