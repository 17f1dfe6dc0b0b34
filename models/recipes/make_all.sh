#!/bin/sh
# SPDX-License-Identifier: MIT
# Regenerates the default models from nothing:
#   corpus (espeak-ng) -> features + teacher labels (s3gaze-train dump_features) -> training (PyTorch)
#   -> models/data/*.json (committed sources) -> models/s3gaze/models/*.hpp (export_weights.py for the
#   weights, export_fits.py for the fitted constants: state-machine hold times, rhythm slot, teacher fits).
#
# Usage: models/recipes/make_all.sh [WORK_DIR]      (default WORK_DIR=build/models-work)
# Environment: BUILD (cmake build dir for the s3gaze-train tool; default build/models),
#   DIALOGUES (36) x DIALOGUE_SECONDS (300) = 3 h, AVERSION_BUDGET_MIN (45), RHYTHM_BUDGET_MIN (30)
#   and RHYTHM_CONT_BUDGET_MIN (24) for the two rhythm stages, THREADS (2), FIT_TEACHER=1 to re-fit the gaze teachers
#   (models/data/teacher_fit*.json, regenerated into training/s3gaze/training/*_fit.hpp: the statistical
#   variant on synthetic timing, then the cue variant on the corpus's voice activity, and stops there).
# The shipped weights (models/data/*.json) came from exactly these commands on this machine
# (2 vCPUs shared with other work); training is time-budgeted, so a re-run gives a comparable
# model, not the same bits. The headers are a pure function of models/data/ (export_models.sh).
# Running time at full size, as one job from a fresh clone on this 2-vCPU machine: 1 h 35 min
# (docs/models.md, "Training and export", has the steps).
# Needs: espeak-ng, Debian's /usr/bin/python3 with python3-torch and python3-numpy, cmake, ninja.
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
WORK=${1:-$ROOT/build/models-work}
BUILD=${BUILD:-$ROOT/build/models}
DIALOGUES=${DIALOGUES:-36}
AV_BUDGET=${AVERSION_BUDGET_MIN:-45}
RH_BUDGET=${RHYTHM_BUDGET_MIN:-30}
RH_CONT_BUDGET=${RHYTHM_CONT_BUDGET_MIN:-24}
SECONDS_PER_DIALOGUE=${DIALOGUE_SECONDS:-300}
THREADS=${THREADS:-2}
PY=/usr/bin/python3
mkdir -p "$WORK/corpus" "$WORK/dump"

if [ "${FIT_TEACHER:-0}" = 1 ]; then
  $PY "$ROOT/models/recipes/fit_teacher.py" --hours 6 --iters 200
  $PY "$ROOT/models/tools/export_fits.py"
fi

[ -f "$BUILD/build.ninja" ] || cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DS3GAZE_TEST_AREAS=models
cmake --build "$BUILD" --target s3gaze_train_tool -j2
TOOL="$BUILD/bin/s3gaze-train"

$PY "$ROOT/models/recipes/make_corpus.py" --out "$WORK/corpus" --dialogues "$DIALOGUES" --seconds "$SECONDS_PER_DIALOGUE" --seed 1 --jobs 2

for d in "$WORK"/corpus/d*; do
  b=$(basename "$d")
  i=$(echo "$b" | sed 's/^d0*//'); i=${i:-0}
  mkdir -p "$WORK/dump/$b"
  "$TOOL" dump_features "$d" --out "$WORK/dump/$b" --seed $((i + 1)) >/dev/null
done

if [ "${FIT_TEACHER:-0}" = 1 ]; then
  # The cue teacher (the labels) is fitted on this corpus: on the extractor's voice activity
  # of the dumps and the transcript sentences, statistics against the exact speech times (9 min). Its values are
  # compiled into the training tool (training/s3gaze/training/cue_teacher_fit.hpp, generated from
  # models/data/teacher_fit_cue.json), so the labels need a re-run without FIT_TEACHER.
  $PY "$ROOT/models/recipes/fit_teacher.py" --variant cue --iters 200 --corpus "$WORK/corpus" --dump "$WORK/dump"
  $PY "$ROOT/models/tools/export_fits.py"
  echo "teacher fits regenerated; re-run without FIT_TEACHER for labels made with them" >&2
  exit 0
fi

$PY "$ROOT/models/recipes/train_aversion.py" --dumps "$WORK/dump" --out-json "$ROOT/models/data/aversion_v1.json" \
  --metrics "$ROOT/models/data/aversion_v1_metrics.json" --hidden 32 --epochs 14 --lr 0.006 --audio-noise 0.5 --audio-offset 0.5 \
  --budget-min "$AV_BUDGET" --threads "$THREADS"
# Rhythm (as the shipped model): a first run, then a fine-tune with the speed-energy coupling
# term (--energy-corr-w) at a lower learning rate, one thread (it was run beside another job);
# the fine-tune keeps, of its start and its epochs, the one with the most held-out tracks inside
# every section-5 check of the realism test on their talking turns, then the lowest held-out MSE.
$PY "$ROOT/models/recipes/train_rhythm.py" --dumps "$WORK/dump" --out-json "$WORK/rhythm_stage1.json" \
  --metrics "$WORK/rhythm_stage1_metrics.json" --epochs 6 --budget-min "$RH_BUDGET" --threads "$THREADS"
$PY "$ROOT/models/recipes/train_rhythm.py" --dumps "$WORK/dump" --out-json "$ROOT/models/data/rhythm_v1.json" \
  --metrics "$ROOT/models/data/rhythm_v1_metrics.json" --init "$WORK/rhythm_stage1.json" --keep-init --epochs 2 \
  --lr 0.001 --energy-corr-w 10 --select s5 --budget-min "$RH_CONT_BUDGET" --threads 1
# The headers first: the slot calibration and the check data run the exported network.
"$ROOT/models/recipes/export_models.sh"
# The state machine's hold times (calibrate_hold.py) on `s3gaze animate` outputs of two training
# dialogues with the exported networks (their p_avert tracks), from the simulation alone: its
# --pipeline correction step rests on one pipeline draw per dialogue, whose deciles scatter by
# more than the correction (10-20 %).
cmake --build "$BUILD" --target s3gaze_tool -j2
mkdir -p "$WORK/hold"
for b in d0000 d0001; do
  (cd "$ROOT/models/recipes" && $PY -c "import sys, human_timing_table as h; h.write_job_files(sys.argv[1])" "$WORK/corpus/$b")
  "$BUILD/bin/s3gaze" animate "$WORK/corpus/$b/scene.json" -o "$WORK/hold/$b.json" --fps 100 --seed 1 -q
done
$PY "$ROOT/models/recipes/calibrate_hold.py" "$WORK/hold/d0000.json" "$WORK/hold/d0001.json"
# The pipeline's rhythm slot (network gain, speech events, drift) calibrated on the training
# tracks into models/data/rhythm_slot_fit.json; the script regenerates
# models/s3gaze/models/rhythm_slot_fit.hpp, which rhythm_slot.hpp reads.
$PY "$ROOT/models/recipes/calibrate_rhythm_slot.py" --corpus "$WORK/corpus" --dumps "$WORK/dump" --work "$WORK/rhythm-slot-fit"
$PY "$ROOT/models/recipes/make_check.py" --dumps "$WORK/dump"
