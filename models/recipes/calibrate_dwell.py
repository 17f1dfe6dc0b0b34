#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Calibrate the minimum bout durations of the pipeline's gaze state machine for the shipped
aversion network (gaze::dwell_state_machine in include/s3gaze/gaze/state_machine.hpp).

A network trained frame by frame with BCE fragments the teacher's bouts (held-out
aversion-instance ratio ~3.6: a flicker across p = 0.5 becomes extra short bouts that the
state machine's Δp hysteresis alone does not remove). The state machine therefore holds each
state for at least min_focus_frames / min_averted_frames (100 Hz). This recipe picks the pair
on the TRAINING dialogues only (common.split) so that the focus and aversion bout medians and
the aversion share of network -> s3 state machine (Δp 0.2, threshold 0.5) -> dwell match the
teacher's on the same tracks, by a grid search (squared log ratios of the medians + the share
error in units of 0.05); it writes models/data/dwell_fit.json and regenerates
models/s3gaze/models/dwell_fit.hpp from it (models/tools/export_fits.py), which the default
configuration reads.

Usage: /usr/bin/python3 models/recipes/calibrate_dwell.py --dumps DIR [--model models/data/aversion_v1.json]
"""
import argparse, json, os, sys, time
import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import common  # noqa: E402
from train_aversion import AversionNet  # noqa: E402


def state_machine(p, min_focus, min_averted, delta=0.2, threshold=0.5):
    """gaze::dwell_state_machine::step over a track (the same rules, in float64)."""
    out = np.zeros(len(p), np.int8)
    averted, extreme, dwell = False, 0.0, 0
    for k, x in enumerate(p):
        dwell += 1
        if not averted:
            if x < extreme:
                extreme = x
            if dwell >= min_focus and x - extreme > delta and x > threshold:
                averted, extreme, dwell = True, x, 0
        else:
            if x > extreme:
                extreme = x
            if dwell >= min_averted and extreme - x > delta and x < threshold:
                averted, extreme, dwell = False, x, 0
        out[k] = averted
    return out


def bouts(s):
    """Lengths (frames) of focus (0) and aversion (1) runs, the first and last run dropped."""
    e = np.flatnonzero(np.diff(s)) + 1
    if len(e) < 3:
        return np.array([]), np.array([])
    lens = np.diff(e)
    vals = s[e[:-1]]
    return lens[vals == 0], lens[vals == 1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dumps", required=True)
    ap.add_argument("--model", default=os.path.join(ROOT, "models", "data", "aversion_v1.json"))
    ap.add_argument("--out", default=os.path.join(ROOT, "models", "data", "dwell_fit.json"))
    ap.add_argument("--max-dialogues", type=int, default=12, help="training dialogues used (speed)")
    a = ap.parse_args()
    t0 = time.time()
    torch.set_num_threads(2)
    doc = json.load(open(a.model))
    hidden = len(doc["state_dict"]["head.weight"][0])
    m = AversionNet(hidden)
    m.load_state_dict({k: torch.tensor(np.array(v, np.float32)) for k, v in doc["state_dict"].items()})
    m.eval()
    mean, std = np.array(doc["input_mean"], np.float32), np.array(doc["input_std"], np.float32)
    train, _ = common.split(common.list_dumps(a.dumps))
    if not train:
        sys.exit(f"{a.dumps}: no dialogue dumps")
    train = train[:a.max_dialogues]
    ps, ys = [], []
    for d in train:
        for s in "ab":
            x = common.load(d, s, "aversion").astype(np.float32)
            with torch.no_grad():
                ps.append(torch.sigmoid(m(torch.from_numpy((x - mean) / std)[None]))[0].numpy().astype(np.float64))
            ys.append(common.load(d, s, "avert").astype(np.int8))
    tf = np.concatenate([bouts(y)[0] for y in ys]); ta = np.concatenate([bouts(y)[1] for y in ys])
    target = (float(np.median(tf)), float(np.median(ta)))
    share_t = float(np.mean(np.concatenate(ys)))
    grid = []
    for mf in range(0, 201, 10):
        for ma in range(0, 101, 10):
            f, av, n_av, n = [], [], 0, 0
            for p in ps:
                st = state_machine(p, mf, ma)
                bf, ba = bouts(st)
                f.append(bf); av.append(ba)
                n_av += int(st.sum()); n += len(st)
            f, av = np.concatenate(f), np.concatenate(av)
            med = (float(np.median(f)), float(np.median(av)))
            share = n_av / n
            # bout medians (log ratio) and the aversion share (in units of 0.05) against the teacher
            err = np.log(med[0] / target[0]) ** 2 + np.log(med[1] / target[1]) ** 2 + ((share - share_t) / 0.05) ** 2
            grid.append({"min_focus_frames": mf, "min_averted_frames": ma, "focus_median_frames": med[0],
                         "aversion_median_frames": med[1], "aversion_share": round(share, 4), "err": round(float(err), 5)})
            print(json.dumps(grid[-1]), flush=True)
    best = min(grid, key=lambda g: g["err"])
    base = next(g for g in grid if g["min_focus_frames"] == 0 and g["min_averted_frames"] == 0)
    res = {"model": os.path.basename(a.model), "training_dialogues": [os.path.basename(d) for d in train],
           "teacher_bout_medians_frames": target, "teacher_aversion_share": round(share_t, 4), "best": best, "no_dwell": base, "grid": grid,
           "seconds": round(time.time() - t0, 1)}
    with open(a.out, "w") as fh:
        json.dump(res, fh, indent=1)
    print(f"min_focus_frames = {best['min_focus_frames']}, min_averted_frames = {best['min_averted_frames']}")
    import subprocess
    subprocess.check_call(["/usr/bin/python3", os.path.join(ROOT, "models", "tools", "export_fits.py")])


if __name__ == "__main__":
    main()
