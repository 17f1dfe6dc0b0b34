#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Fit the hold-time log-normals of the default configuration's gaze state machine
(gaze::hold_state_machine in include/s3gaze/gaze/state_machine.hpp) so that its OUTPUT bouts
match docs/calibration.md §1's empirical deciles (models/data/human_timing_targets.json).

On entering a state the machine draws a hold exp(N(mu, sigma)) s (the aversion's cut at
averted_hold_max_s) and keeps the state for it; from CUE_FRACTION of the hold on, S3's Δp /
threshold rules on p (a cue of the aversion network) may end it early; when the hold is over it
ends (a focus once p has moved towards aversion by more than MOVED). An output bout is therefore
a drawn hold moved by the network's cues within [CUE_FRACTION, 1] of it; this recipe finds the
holds (mu, sigma per state and the aversion's cut) and writes the bounds beside them. It reads the aversion network's p tracks from `s3gaze animate`
outputs (the `p_avert` series, which the state machine does not influence) of TRAINING-corpus
dialogues (make_corpus.py --seed 1, the dialogues named on the command line), simulates the
state machine over them (the same rules, float64, numpy's generator: the fit is of
distributions, not of one draw) and minimises the squared log ratios of deciles 2–9 of both
bout distributions to §1's plus the squared log ratio of the aversion rate to
60 / (focus mean + aversion mean) (plus a steep penalty beyond margins inside the tests' limits,
and below a focus mean of FOCUS_MEAN_MIN), each simulated DRAWS times per track, by a coordinate
descent from §1's own log-normals (or the current fit) and from the best of a seeded random
search, the better of the two. It writes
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


# The bounds of the cues' effect (hold_state_machine::cue_fraction, moved_delta: the fit writes
# them into dwell_fit.json, the state machine reads them from the generated header).
CUE_FRACTION = 0.7  # the S3 rules may end a state once 0.7 of its drawn hold has passed
MOVED = 0.001  # focus ends with its hold once p has moved towards aversion by more than this
FOCUS_HOLD_MAX_S = 60.0  # hold_state_machine::k_max_hold_frames / 100


def simulate(p, params, rng, delta=0.2, threshold=0.5, cue=CUE_FRACTION, moved_delta=MOVED):
    """hold_state_machine::step over a track (patience_frames 0), frame by frame; returns
    (focus bouts, aversion bouts, aversions) in frames, the first and last bout left out."""
    mf, sf, ma, sa, cap_a = params

    def draw(av):
        s = float(np.exp(rng.normal(ma, sa) if av else rng.normal(mf, sf)))
        s = min(s, cap_a if av else FOCUS_HOLD_MAX_S)
        return min(6000, int(s * FPS + 0.5))

    av, ext, bounds = False, 0.0, [0]
    hold = draw(False)
    left, el, moved = hold, 0, False
    for k, x in enumerate(p.tolist()):
        if left > 0:
            left -= 1
        el += 1
        sw = ext - x if av else x - ext
        if sw > moved_delta:
            moved = True
        if not av:
            if x < ext:
                ext = x
            ok = x - ext > delta and x > threshold
        else:
            if x > ext:
                ext = x
            ok = ext - x > delta and x < threshold
        over = left == 0
        change = ok and (over or el >= cue * hold)
        if not change and over and (av or moved):
            change = True
        if change:
            av = not av
            ext = x
            hold = draw(av)
            left, el, moved = hold, 0, False
            bounds.append(k)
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


# Draws per track: a few hundred bouts per track and draw leave deciles 10-20 % apart from one
# draw to the next; the fit is of their expectation.
DRAWS = 8


def evaluate(tracks, params, seed=7, draws=DRAWS):
    rng = np.random.default_rng(seed)
    f, a, n_av, frames = [], [], 0, 0
    for _ in range(draws):
        for p in tracks:
            bf, ba, _ = simulate(p, params, rng)
            f.append(bf); a.append(ba)
            frames += len(p)
    f, a = np.concatenate(f) / FPS, np.concatenate(a) / FPS
    # focus -> aversion changes per minute, counted as the stats tool does (every change in the track)
    n_av = len(a) + len(tracks) * draws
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
    x = [0.731, 1.09, 0.04, 0.955, 4.5]  # §1's log-normals, aversion holds cut at 4.5 s
    correction = None
    if a.pipeline:
        cur = json.load(open(os.path.join(ROOT, "models", "data", "dwell_fit.json")))["best"]
        x = [cur["focus_hold_mu"], cur["focus_hold_sigma"], cur["averted_hold_mu"], cur["averted_hold_sigma"],
             cur["averted_hold_max_s"]]
        sf, sa, srate = evaluate(tracks, x)
        pf, pa, prate = measured(a.pipeline)
        rf, ra, rr = deciles(pf) / deciles(sf), deciles(pa) / deciles(sa), prate / srate
        cal = {"f": cal["f"] / rf, "a": cal["a"] / ra, "rate": cal["rate"] / rr,
               "focus_mean_min": cal["focus_mean_min"] * np.mean(sf) / np.mean(pf)}
        correction = {"focus_deciles": [round(float(v), 4) for v in rf], "aversion_deciles": [round(float(v), 4) for v in ra],
                      "rate": round(float(rr), 4), "pipeline": [os.path.join(os.path.basename(os.path.dirname(os.path.abspath(p))), os.path.basename(p)) for p in a.pipeline]}
        print(json.dumps({"pipeline_over_simulation": correction}), flush=True)
    def descend(x):
        best, info = error(tracks, x, cal)
        for st in [0.4, 0.2, 0.1, 0.05]:
            improved = True
            while improved:
                improved = False
                for i in range(5):
                    for d in (-st, st):
                        y = list(x)
                        y[i] = round(y[i] + d * (5.0 if i == 4 else 1.0), 4)  # the cut in s: 2 s .. 0.25 s steps
                        if (i % 2 == 1 and y[i] <= 0.05) or (i == 4 and y[i] < 1.0):
                            continue
                        e, inf = error(tracks, y, cal)
                        if e < best:
                            best, info, x, improved = e, inf, y, True
                            print(json.dumps({"params": x, "err": round(best, 5), **info}), flush=True)
        return best, info, x

    # a coordinate descent from the start and from the best of a seeded random search (mu in
    # log s, sigma, the aversion cut in s); the better of the two
    rs = np.random.default_rng(3)
    rbest, rx = None, None
    for _ in range(40):
        y = [round(float(v), 3) for v in (rs.uniform(-1.2, 2.2), rs.uniform(0.6, 2.4), rs.uniform(-2.0, 1.0), rs.uniform(0.6, 2.2),
                                                rs.uniform(2.0, 10.0))]
        e, _ = error(tracks, y, cal)
        if rbest is None or e < rbest:
            rbest, rx = e, y
    best, info, x = descend(x)
    b2, i2, x2 = descend(rx)
    if b2 < best:
        best, info, x = b2, i2, x2
    res = {"model": "aversion_v1.json", "state_machine": "gaze::hold_state_machine",
           "recipe": "models/recipes/calibrate_hold.py",
           "animations": [os.path.join(os.path.basename(os.path.dirname(os.path.abspath(p))), os.path.basename(p)) for p in a.animations],
           "target": {"focus_deciles_s": list(cal["f"]), "aversion_deciles_s": list(cal["a"]),
                      "aversions_per_min": round(cal["rate"], 3),
                      "focus_mean_min_s": round(float(cal["focus_mean_min"]), 3)},
           "best": {"focus_hold_mu": x[0], "focus_hold_sigma": x[1], "averted_hold_mu": x[2],
                    "averted_hold_sigma": x[3], "averted_hold_max_s": x[4],
                    "focus_hold_max_s": FOCUS_HOLD_MAX_S, "cue_fraction": CUE_FRACTION, "moved_delta": MOVED, "err": round(best, 5), "simulated": info},
           "pipeline_over_simulation": correction, "seconds": round(time.time() - t0, 1)}
    with open(a.out, "w") as fh:
        json.dump(res, fh, indent=1)
    print(json.dumps(res["best"]))
    if not a.no_export:
        subprocess.check_call(["/usr/bin/python3", os.path.join(ROOT, "models", "tools", "export_fits.py")])


if __name__ == "__main__":
    main()
