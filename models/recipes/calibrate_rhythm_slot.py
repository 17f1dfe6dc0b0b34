#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Calibrate the pipeline's rhythm slot (pipeline::net_rhythm, include/s3gaze/pipeline/rhythm_slot.hpp)
on the TRAINING corpus to docs/calibration.md §5. The network (models::rhythm_v1) is not retrained.

The slot = network (audio only) x per-axis gain + speech events (yaw / roll) + drift. Steps:
 1. builds models/recipes/calibrate_rhythm_slot.cpp (the evaluator; the test build's flags) and
    caches, per training-corpus track, the network's streamed output and the prosody the slot sees;
 2. gain (variance matching, derived, not searched): per axis, on the training split,
    gain = sd(teacher target) / sd(network output) where the network predicts the axis
    (correlation with the target >= 0.5), else 1. The targets are the teacher's speech-locked
    layers the network was trained on (dump_features' x_head_events.npy). An MSE regression
    shrinks its output towards the mean by about its correlation; the gain restores the spread.
    The fit (3.) then scales each axis's gain by a factor in 0.3-1.5. All three axes are predicted since the head teacher's visual-prosody layer (yaw and roll from
    intonation and loudness); the random-sign yaw / roll parts of its nods come from the event layer;
 3. Nelder-Mead (fixed seeds: common random numbers) over the drift time constant, the drift sd
    per axis while speaking (the listening sds keep the teacher's listening / speaking ratios), the
    yaw / roll share of the peak movements and of the phrase-final movements (their pitch part is
    the teacher's, as a residual around the network's prediction), the peak movements' size and
    the factor on each axis's gain, minimising the
    squared log error of the slot's section-5 statistics (each 300 s training track's median over
    the agent's own turns of >= 5 s, as section 5 measured talking clips; mean over tracks:
    sd per axis, speed p50 / p90 / p99, autocorrelation time) against the section-5 values;
 4. reports the result on the training corpus's held-out 10% (not used by the fit), checks that
    the real slot (end to end from the WAVs) gives exactly the evaluator's statistics, and writes
    models/data/rhythm_slot_fit.json and regenerates models/s3gaze/models/rhythm_slot_fit.hpp from it.
The realism dialogue of tests/models (corpus seed 9001, held-out voices) is never used.

Usage: /usr/bin/python3 models/recipes/calibrate_rhythm_slot.py --corpus WORK/corpus
       --dumps WORK/dump --work WORK/rhythm-slot-fit [--iters 250]
(WORK: make_all.sh's work directory.) Then models/tools/export_fits.py turns the JSON into
models/s3gaze/models/rhythm_slot_fit.hpp, which rhythm_slot.hpp reads (this script runs it).
"""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

HERE, ROOT = common.HERE, common.ROOT

# docs/calibration.md §5 (median over clips): sd pitch / yaw / roll (deg), pitch+yaw speed
# p50 / p90 / p99 (deg/s), autocorrelation below 1/e (s).
TARGET = {"sd": [1.5, 2.8, 2.5], "p50": 6.8, "p90": 18.3, "p99": 41.6, "t1e": 0.6}
# The teacher's drift sds (motion::drift_params, read from speech_cues.hpp): the listening /
# speaking ratio is kept.
TEACHER_SPEAKING, TEACHER_LISTENING = common.drift_defaults()
# Fitted: name, start (the teacher's value), lower, upper.
PARAMS = [
    ("drift_tau_s", 0.36, 0.08, 1.0),
    ("drift_sd_speaking_p", 0.8, 0.0, 4.0),
    ("drift_sd_speaking_y", 3.1, 0.0, 8.0),
    ("drift_sd_speaking_r", 2.7, 0.0, 8.0),
    ("ev_nod_yr", 0.35, 0.0, 3.0),   # nod_axis_sd yaw = roll
    ("ev_pf_yr", 0.8, 0.0, 3.0),     # phrase_final_axis_sd yaw = roll
    # A factor on each axis's variance-matched gain, and the size of the peak movements: the
    # fit may trade some of the network's motion for the bursts of the event layer and the
    # drift (with the teacher of 2026-12-13 it keeps 0.50 / 0.95 / 0.91 of it).
    ("gs_p", 1.0, 0.3, 1.5), ("gs_y", 1.0, 0.3, 1.5), ("gs_r", 1.0, 0.3, 1.5),
    ("ev_nod_amp_deg", 1.9, 0.5, 6.0),
]
SEED = 77


def clipped(x):
    """The parameters of PARAMS at x, each clipped to its range (what the optimiser's x means)."""
    return {n: float(np.clip(xi, lo, hi)) for (n, _, lo, hi), xi in zip(PARAMS, x)}


def settings(x, gain):
    v = clipped(x)
    s = {f"gain_{a}": g * v["gs_" + a[0]] for a, g in zip(("pitch", "yaw", "roll"), gain)}
    s["ev_nod_amp_deg"] = v["ev_nod_amp_deg"]
    s["drift_tau_s"] = v["drift_tau_s"]
    for i, c in enumerate("pyr"):
        sp = v[f"drift_sd_speaking_{c}"]
        s[f"drift_sd_speaking_{c}"] = sp
        s[f"drift_sd_listening_{c}"] = sp * TEACHER_LISTENING[i] / TEACHER_SPEAKING[i]
    s["ev_nod_y"] = s["ev_nod_r"] = v["ev_nod_yr"]
    s["ev_pf_y"] = s["ev_pf_r"] = v["ev_pf_yr"]
    # Pitch: the residual of the teacher's nods / phrase-final movements around what the network
    # predicts, at the teacher's size (share 1): not fitted.
    s["ev_nod_p"] = s["ev_pf_p"] = 1.0
    s["seed"] = SEED
    return s


def line(s):
    return " ".join(f"{k}={v:.9g}" for k, v in s.items())


class Evaluator:
    def __init__(self, exe, cache, split):
        self.p = subprocess.Popen([exe, "eval", cache, split], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

    def __call__(self, s):
        self.p.stdin.write(line(s) + "\n")
        self.p.stdin.flush()
        return json.loads(self.p.stdout.readline())

    def close(self):
        self.p.stdin.close()
        self.p.wait()


def loss(st):
    m = st["mean"]  # sd p, y, r, p50, p90, p99, t1e, r_energy (means over tracks)
    e = sum(np.log(m[i] / TARGET["sd"][i]) ** 2 for i in range(3))
    e += np.log(m[3] / TARGET["p50"]) ** 2 + np.log(m[4] / TARGET["p90"]) ** 2 + np.log(m[5] / TARGET["p99"]) ** 2
    e += np.log(m[6] / TARGET["t1e"]) ** 2
    return float(e)


def write_turns(cache, dumps):
    """The agents' own-turn masks (dump_features x_turn.npy == 1) next to the cached tracks, one
    byte per frame: the evaluator measures section 5 on own turns of >= 5 s, as section 5
    measured talking clips and as tests/models/test_realism.cpp measures the slot."""
    for f in sorted(os.listdir(cache)):
        if not (f.startswith("d") and f.endswith(".npy")):
            continue
        n = len(np.load(os.path.join(cache, f), mmap_mode="r"))
        t = np.load(os.path.join(dumps, f[:5], f"{f[6]}_turn.npy"))
        if len(t) != n:
            sys.exit(f"{f}: {n} cached frames but {len(t)} turn frames")
        (t == 1).astype(np.uint8).tofile(os.path.join(cache, f[:7] + ".turn"))


def gains(cache, dumps):
    """Variance matching per axis on the training split (see the module comment)."""
    pred, true = [], []
    for f in sorted(os.listdir(cache)):
        if not (f.startswith("d") and f.endswith(".npy")):
            continue
        idx, side = int(f[1:5]), f[6]
        if idx % 10 == 9:
            continue
        c = np.load(os.path.join(cache, f))
        y = np.load(os.path.join(dumps, f[:5], f"{side}_head_events.npy"))
        if len(y) != len(c):
            sys.exit(f"{f}: {len(c)} cached frames but {len(y)} teacher frames")
        pred.append(c[:, :3].astype(np.float64))
        true.append(y.astype(np.float64))
    p, y = np.concatenate(pred), np.concatenate(true)
    out = []
    for a in range(3):
        r = float(np.corrcoef(p[:, a], y[:, a])[0, 1])
        sdp, sdy = float(p[:, a].std()), float(y[:, a].std())
        g = sdy / sdp if r >= 0.5 else 1.0
        out.append({"axis": "pitch yaw roll".split()[a], "r": round(r, 4), "sd_network_deg": round(np.degrees(sdp), 4),
                    "sd_teacher_deg": round(np.degrees(sdy), 4), "gain": round(g, 4)})
    return out, len(pred), int(len(p))


def summary(st):
    m = st["mean"]
    return {"sd_deg": [round(v, 3) for v in m[:3]], "speed_p50_p90_p99": [round(v, 2) for v in m[3:6]],
            "autocorr_1e_s": round(m[6], 3), "speed_energy_r": round(m[7], 3),
            "median_over_tracks": {"sd_deg": st["sd"], "speed_p50_p90_p99": [st["p50"], st["p90"], st["p99"]],
                                   "autocorr_1e_s": st["t1e"], "speed_energy_r": st["r"], "lag_s": st["lag"]},
            "tracks": st["tracks"],
            "share_of_tracks_passing_every_realism_check": st["pass_share"],
            "tracks_missing_each_check_sd_pyr_p50_p90_p99_1e_r": st["misses"]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--corpus", required=True, help="make_corpus.py output (the training corpus)")
    ap.add_argument("--dumps", required=True, help="its dump_features output")
    ap.add_argument("--work", required=True, help="scratch directory (evaluator, cache)")
    ap.add_argument("--iters", type=int, default=250)
    ap.add_argument("--out", default=os.path.join(ROOT, "models", "data", "rhythm_slot_fit.json"))
    a = ap.parse_args()
    t0 = time.time()
    os.makedirs(a.work, exist_ok=True)
    exe = os.path.join(a.work, "calibrate_rhythm_slot")
    common.build("calibrate_rhythm_slot.cpp", exe, "-O3", ["-march=native"])
    cache = os.path.join(a.work, "cache")
    subprocess.check_call([exe, "cache", a.corpus, cache], stderr=subprocess.DEVNULL)
    write_turns(cache, a.dumps)
    gain_rows, n_tracks, n_frames = gains(cache, a.dumps)
    gain = [g["gain"] for g in gain_rows]
    print(json.dumps(gain_rows), flush=True)

    ev = Evaluator(exe, cache, "train")
    # The slot as it was (teacher drift, gain 1, no event layer), for the record.
    before_ev = dict(settings([p[1] for p in PARAMS], [1.0, 1.0, 1.0]), events=0)
    before = ev(before_ev)
    hist = []

    def f(x):
        st = ev(settings(x, gain))
        e = loss(st)
        hist.append(e)
        return e

    x0 = [p[1] for p in PARAMS]
    step = [0.1, 0.3, 0.8, 0.8, 0.3, 0.3, 0.2, 0.2, 0.2, 0.5]
    x, fx = common.nelder_mead(f, x0, step, a.iters)
    # Rounded to 4 decimals (what the generated rhythm_slot_fit.hpp carries); the statistics below are of these values.
    best = {k: (round(v, 4) if isinstance(v, float) else v) for k, v in settings(x, gain).items()}
    train = ev(best)
    ev.close()
    held_ev = Evaluator(exe, cache, "held")
    held = held_ev(best)
    held_ev.close()
    # The real slot end to end from the WAVs on the held-out 10%: must equal the emulation.
    real = json.loads(subprocess.check_output([exe, "slot", a.corpus, cache, "held"] + line(best).split()))
    exact = real == held
    if not exact:
        print("WARNING: the real slot differs from the evaluator's emulation", real, held, file=sys.stderr)
    fitted = dict(best)
    doc = {
        "what": "pipeline::net_rhythm<models::rhythm_v1> defaults (include/s3gaze/pipeline/rhythm_slot.hpp): "
                "network output gain, speech-event yaw/roll shares, drift layer",
        "recipe": "/usr/bin/python3 models/recipes/calibrate_rhythm_slot.py (+ calibrate_rhythm_slot.cpp)",
        "data": {"corpus": "make_all.sh's corpus (make_corpus.py --seed 1)", "split": "training dialogues (index % 10 != 9)", "tracks": n_tracks,
                 "frames": n_frames, "gain_targets": "dump_features x_head_events.npy (the network's training targets)",
                 "never_used": "the realism dialogue of tests/models (corpus seed 9001, held-out voices)"},
        "targets_calibration_s5": TARGET,
        "gain": gain_rows,
        "gain_scale_fitted": [round(clipped(x)["gs_" + c], 4) for c in "pyr"],
        "fitted": fitted,
        "loss": round(fx, 5), "evaluations": len(hist), "iters": a.iters, "seed": SEED,
        "train": summary(train), "before_train": summary(before),
        "heldout_10pct_of_training_corpus": summary(held),
        "real_slot_equals_evaluator": exact,
        "wall_s": round(time.time() - t0, 1),
    }
    with open(a.out, "w") as fh:
        json.dump(doc, fh, indent=1)
        fh.write("\n")
    print(json.dumps({"train": doc["train"], "held": doc["heldout_10pct_of_training_corpus"], "exact": exact}))
    subprocess.check_call(["/usr/bin/python3", os.path.join(ROOT, "models", "tools", "export_fits.py")])
    print(f"wall {time.time() - t0:.1f} s", file=sys.stderr)
    return 0 if exact else 1


if __name__ == "__main__":
    sys.exit(main())
