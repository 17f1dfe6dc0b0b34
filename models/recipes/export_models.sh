#!/bin/sh
# Generates models/s3gaze/models/{aversion_v1,rhythm_v1}.hpp from the committed sources in
# models/data/ through the net runtime's generator (models/tools/export_weights.py). The output
# is a pure function of the sources: re-running it must leave `git diff` clean.
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
PY=/usr/bin/python3
cd "$ROOT"
if [ -f models/data/aversion_v1.json ]; then
  $PY models/tools/export_weights.py --state-dict models/data/aversion_v1.json \
    --arch "lstm:lstm(134,64) | head:dense(64,1,sigmoid)" --name aversion_v1 --storage fp32 \
    --metrics models/data/aversion_v1_metrics.summary.json \
    --recipe "models/recipes/make_all.sh (corpus: make_corpus.py seed 1; labels: gaze::statistical_gaze_teacher; train_aversion.py)" \
    --out models/s3gaze/models/aversion_v1.hpp
fi
if [ -f models/data/rhythm_v1.json ]; then
  $PY models/tools/export_weights.py --state-dict models/data/rhythm_v1.json \
    --arch "$($PY -c 'import json,sys; print(json.load(open("models/data/rhythm_v1.json"))["arch"])')" \
    --name rhythm_v1 --storage fp32 --metrics models/data/rhythm_v1_metrics.summary.json \
    --recipe "models/recipes/make_all.sh (corpus: make_corpus.py seed 1; labels: motion::run_head_teacher; train_rhythm.py)" \
    --out models/s3gaze/models/rhythm_v1.hpp
fi
