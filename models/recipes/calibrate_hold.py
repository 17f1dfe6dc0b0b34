#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Fit the hold-time log-normals of the default configuration's gaze state machine
(gaze::hold_state_machine in include/s3gaze/gaze/state_machine.hpp) so that its OUTPUT bouts
match docs/calibration.md §1's empirical deciles (models/data/human_timing_targets.json).

On entering a state the machine draws a hold exp(N(mu, sigma)) s and keeps the state for it
(unless p swings by more than urgent_delta across 0.5, a cue of the aversion network); then
S3's Δp / threshold rules on p may end it for patience_frames (0: the state ends with its
hold). An output bout is therefore a drawn hold, cut short by the network's cues; this recipe
finds the holds. It reads the aversion network's p tracks from `s3gaze animate`
outputs (the `p_avert` series, which the state machine does not influence) of TRAINING-corpus
dialogues (make_corpus.py --seed 1, the dialogues named on the command line), simulates the
state machine over them (the same rules, float64, numpy's generator: the fit is of
distributions, not of one draw) and minimises the squared log ratios of deciles 2–9 of both
bout distributions to §1's plus the squared log ratio of the aversion rate to
60 / (focus mean + aversion mean) (plus a steep penalty beyond margins inside the tests' limits,
and below a focus mean of FOCUS_MEAN_MIN) by a seeded random search and a coordinate descent from §1's own log-normals (or the current fit). It writes
models/data/dwell_fit.json and regenerates models/s3gaze/models/dwell_fit.hpp
(models/tools/export_fits.py).

The planner's other rules (overrides, mutual gaze: gaze/planner.hpp rules 1-5) end or restart
bouts, which the simulation leaves out. With --pipeline (the same dialogues animated with the
current fit, models/data/dwell_fit.json) the recipe measures, per decile and for the rate, the
ratio of the pipeline's figures to the simulation's with that fit, and fits the simulation to
§1's figures divided by those ratios (one correction step; repeat after rebuilding to iterate).

Usage: /usr/bin/python3 models/recipes/calibrate_hold.py ANIMATION.json... [--pipeline ANIMATION.json...] [--no-export]
"""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
FPS = 100.0


def p_tracks(path):
    doc = json.load(open(path))
    out = []

    def find(o):
        if isinstance(o, dict):
            if "p_avert" in o and isinstance(o["p_avert"], list):
                out.append(np.asarray(o["p_avert"], np.float64))
                return
            for v in o.values():
                find(v)
        elif isinstance(o, list):
            for v in o:
                find(v)
    find(doc)
    if not out:
        sys.exit(f"{path}: no p_avert series")
    return out


URGENT = 0.7  # hold_state_machine::urgent_delta
PATIENCE = 0  # hold_state_machine::patience_frames
MOVED = 0.05  # hold_state_machine::moved_delta


def simulate(p, params, rng, delta=0.2, threshold=0.5, max_hold=6000, urgent=URGENT, patience=PATIENCE):
    """hold_state_machine::step over a track; returns (focus bouts, aversion bouts, aversions) in frames,
    the first and last bout left out."""
    mf, sf, ma, sa = params
    n = len(p)
    k, averted, bounds = 0, False, [0]
    extreme = 0.0
    hold = min(max_hold, int(np.exp(rng.normal(mf, sf)) * FPS + 0.5))
    while True:
        # frames k+1 .. : the state may change at j >= k + max(hold, 1)
        j0 = k + max(hold, 1)
        if j0 >= n:
            break
        seg = p[k + 1:]
        if not averted:
            ext = np.minimum.accumulate(np.concatenate(([extreme], seg)))
            sw, ext = seg - ext[:-1], ext[1:]  # the swing from the extreme before this frame (urgent), after it (S3)
            ok = (seg - ext > delta) & (seg > threshold)
            hurry = (sw > urgent) & (seg > threshold)
        else:
            ext = np.maximum.accumulate(np.concatenate(([extreme], seg)))
            sw, ext = ext[:-1] - seg, ext[1:]
            ok = (ext - seg > delta) & (seg < threshold)
            hurry = (sw > urgent) & (seg < threshold)
        ok[:j0 - (k + 1)] = hurry[:j0 - (k + 1)]
        # focus ends by itself only once p has moved towards aversion; an aversion always does
        moved = np.maximum.accumulate(sw) > MOVED if not averted else np.ones_like(ok)
        ok[max(0, j0 + patience - (k + 1)):] |= moved[max(0, j0 + patience - (k + 1)):]  # the patience is over
        idx = np.flatnonzero(ok)
        if len(idx) == 0:
            break
        j = k + 1 + int(idx[0])
        averted = not averted
        extreme = p[j]
        k = j
        bounds.append(j)
        mu, sg = (ma, sa) if averted else (mf, sf)
        hold = min(max_hold, int(np.exp(rng.normal(mu, sg)) * FPS + 0.5))
    b = np.asarray(bounds)
    lens = np.diff(b)
    states = np.arange(len(lens)) % 2  # bout i starts in state i % 2 (0 focus)
    lens, states = lens[1:], states[1:]
    return lens[states == 0], lens[states == 1], int(np.sum(states == 0))


def state_tracks(path):
    doc = json.load(open(path))
    return [np.asarray(a["state"], np.int8) for a in doc["agents"]]


def measured(paths):
    """Bouts (s) and rate of the pipeline's own `state` series, as training/human_timing.hpp counts them."""
    f, a, n_av, frames = [], [], 0, 0
    for path in paths:
        for st in state_tracks(path):
            e = np.flatnonzero(np.diff(st)) + 1
            n_av += int(np.sum(st[e] == 1))
            b = np.concatenate(([0], e, [len(st)]))
            for i in range(1, len(b) - 2):
                (f if st[b[i]] == 0 else a).append((b[i + 1] - b[i]) / FPS)
            frames += len(st)
    return np.array(f), np.array(a), n_av / (frames / FPS / 60.0)


def deciles(x):
    x = np.sort(np.asarray(x, np.float64))
    return np.array([x[max(0, int(np.ceil(q / 10 * len(x))) - 1)] for q in range(1, 10)])


def evaluate(tracks, params, seed=7):
    rng = np.random.default_rng(seed)
    f, a, n_av, frames = [], [], 0, 0
    for p in tracks:
        bf, ba, _ = simulate(p, params, rng)
        f.append(bf); a.append(ba)
        frames += len(p)
    f, a = np.concatenate(f) / FPS, np.concatenate(a) / FPS
    # focus -> aversion changes per minute, counted as the stats tool does (every change in the track)
    n_av = len(a) + len(tracks)
    rate = n_av / (frames / FPS / 60.0)
    return f, a, rate


def error(tracks, params, cal):
    f, a, rate = evaluate(tracks, params)
    if len(f) < 20 or len(a) < 20:
        return 1e9, None
    df, da = deciles(f), deciles(a)
    lr = np.concatenate((np.log(df[1:] / cal["f"][1:]), np.log(da[1:] / cal["a"][1:])))
    lrate = np.log(rate / cal["rate"])
    # squared log ratios, plus a steep penalty beyond a margin inside the tests' limits
    # (deciles ×/÷ 1.35 -> margin 1.15; rate ±15 % -> margin ±8 %)
    e = float(np.sum(lr ** 2) + 4.0 * lrate ** 2 + 50.0 * np.sum(np.maximum(0.0, np.abs(lr) - np.log(1.15)) ** 2)
              + 50.0 * max(0.0, abs(lrate) - np.log(1.08)) ** 2
              + 50.0 * max(0.0, np.log(cal["focus_mean_min"] / np.mean(f))) ** 2)
    return e, {"focus_deciles_s": [round(float(v), 3) for v in df], "aversion_deciles_s": [round(float(v), 3) for v in da],
               "focus_mean_s": round(float(np.mean(f)), 3), "aversion_mean_s": round(float(np.mean(a)), 3),
               "aversions_per_min": round(rate, 3)}


# The tests ask for a mean focus bout of at least 3.2 s (§1: 3.75 s); the fit keeps a margin.
FOCUS_MEAN_MIN = 3.45


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("animations", nargs="+")
    ap.add_argument("--out", default=os.path.join(ROOT, "models", "data", "dwell_fit.json"))
    ap.add_argument("--pipeline", nargs="*", default=[], help="the same dialogues animated with the current fit")
    ap.add_argument("--no-export", action="store_true")
    a = ap.parse_args()
    t0 = time.time()
    tg = json.load(open(os.path.join(ROOT, "models", "data", "human_timing_targets.json")))["calibration"]
    cal = {"f": np.array(tg["focus_bout_deciles_s"]["value"]), "a": np.array(tg["aversion_bout_deciles_s"]["value"]),
           "rate": 60.0 / (tg["focus_bout_mean_s"]["value"] + tg["aversion_bout_mean_s"]["value"]),
           "focus_mean_min": FOCUS_MEAN_MIN}
    tracks = [t for path in a.animations for t in p_tracks(path)]
    x = [0.731, 1.09, 0.04, 0.955]  # §1's log-normals
    correction = None
    if a.pipeline:
        cur = json.load(open(os.path.join(ROOT, "models", "data", "dwell_fit.json")))["best"]
        x = [cur["focus_hold_mu"], cur["focus_hold_sigma"], cur["averted_hold_mu"], cur["averted_hold_sigma"]]
        sf, sa, srate = evaluate(tracks, x)
        pf, pa, prate = measured(a.pipeline)
        rf, ra, rr = deciles(pf) / deciles(sf), deciles(pa) / deciles(sa), prate / srate
        cal = {"f": cal["f"] / rf, "a": cal["a"] / ra, "rate": cal["rate"] / rr,
               "focus_mean_min": cal["focus_mean_min"] * np.mean(sf) / np.mean(pf)}
        correction = {"focus_deciles": [round(float(v), 4) for v in rf], "aversion_deciles": [round(float(v), 4) for v in ra],
                      "rate": round(float(rr), 4), "pipeline": [os.path.join(os.path.basename(os.path.dirname(os.path.abspath(p))), os.path.basename(p)) for p in a.pipeline]}
        print(json.dumps({"pipeline_over_simulation": correction}), flush=True)
    best, info = error(tracks, x, cal)
    # a seeded random search (mu in log s, sigma) before the coordinate descent
    rs = np.random.default_rng(3)
    for _ in range(160):
        y = [round(float(v), 3) for v in (rs.uniform(-1.2, 2.2), rs.uniform(0.6, 2.4), rs.uniform(-2.0, 1.0), rs.uniform(0.6, 2.2))]
        e, inf = error(tracks, y, cal)
        if e < best:
            best, info, x = e, inf, y
    steps = [0.4, 0.2, 0.1, 0.05]
    for st in steps:
        improved = True
        while improved:
            improved = False
            for i in range(4):
                for d in (-st, st):
                    y = list(x)
                    y[i] = round(y[i] + d, 4)
                    if i % 2 == 1 and y[i] <= 0.05:
                        continue
                    e, inf = error(tracks, y, cal)
                    if e < best:
                        best, info, x, improved = e, inf, y, True
                        print(json.dumps({"params": x, "err": round(best, 5), **info}), flush=True)
    res = {"model": "aversion_v1.json", "state_machine": "gaze::hold_state_machine",
           "recipe": "models/recipes/calibrate_hold.py",
           "animations": [os.path.join(os.path.basename(os.path.dirname(os.path.abspath(p))), os.path.basename(p)) for p in a.animations],
           "target": {"focus_deciles_s": list(cal["f"]), "aversion_deciles_s": list(cal["a"]),
                      "aversions_per_min": round(cal["rate"], 3),
                      "focus_mean_min_s": round(float(cal["focus_mean_min"]), 3)},
           "best": {"focus_hold_mu": x[0], "focus_hold_sigma": x[1], "averted_hold_mu": x[2],
                    "averted_hold_sigma": x[3], "err": round(best, 5), "simulated": info},
           "pipeline_over_simulation": correction, "seconds": round(time.time() - t0, 1)}
    with open(a.out, "w") as fh:
        json.dump(res, fh, indent=1)
    print(json.dumps(res["best"]))
    if not a.no_export:
        subprocess.check_call(["/usr/bin/python3", os.path.join(ROOT, "models", "tools", "export_fits.py")])


if __name__ == "__main__":
    main()
