#!/bin/sh
# SPDX-License-Identifier: MIT
# Generates models/s3gaze/models/{aversion_v1,rhythm_v1}.hpp from the committed sources in
# models/data/ through the net runtime's generator (models/tools/export_weights.py), and the
# fitted constants (models/s3gaze/models/{rhythm_slot_fit,dwell_fit}.hpp, and the training kit's
# training/s3gaze/training/{teacher_fit,cue_teacher_fit}.hpp) through models/tools/export_fits.py.
# The output is a pure function of the sources: re-running it must leave `git diff` clean.
# OUT_DIR=DIR writes the headers there instead (the training kit's into DIR/training;
# tests/models regenerates into the build tree and byte-compares with the committed headers).
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
PY=/usr/bin/python3
OUT=${OUT_DIR:-models/s3gaze/models}
cd "$ROOT"
if [ -f models/data/aversion_v1.json ]; then
  $PY models/tools/export_weights.py --state-dict models/data/aversion_v1.json \
    --arch "$($PY -c 'import json,sys; print(json.load(open("models/data/aversion_v1.json"))["arch"])')" \
    --name aversion_v1 --storage fp32 \
    --metrics models/data/aversion_v1_metrics.summary.json \
    --recipe "models/recipes/make_all.sh (corpus: make_corpus.py seed 1; labels: gaze::cue_gaze_teacher; train_aversion.py)" \
    --out "$OUT/aversion_v1.hpp"
fi
if [ -f models/data/rhythm_v1.json ]; then
  $PY models/tools/export_weights.py --state-dict models/data/rhythm_v1.json \
    --arch "$($PY -c 'import json,sys; print(json.load(open("models/data/rhythm_v1.json"))["arch"])')" \
    --name rhythm_v1 --storage fp32 --metrics models/data/rhythm_v1_metrics.summary.json \
    --recipe "models/recipes/make_all.sh (corpus: make_corpus.py seed 1; labels: motion::run_head_teacher; train_rhythm.py)" \
    --out "$OUT/rhythm_v1.hpp"
fi
TRAINING_OUT=training/s3gaze/training
[ -z "${OUT_DIR:-}" ] || TRAINING_OUT="$OUT_DIR/training"
$PY models/tools/export_fits.py --out-models "$OUT" --out-training "$TRAINING_OUT" >/dev/null
