#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Fit the statistical gaze teacher's free parameters to docs/calibration.md §1.

Builds models/recipes/teacher_eval.cpp (the library's teacher + synthetic timing model),
then runs a Nelder-Mead search (common random numbers: a fixed seed) that minimises the
weighted squared error between the teacher's statistics over `--hours` of synthetic
dialogue and the §1 targets. Writes models/data/teacher_fit.json (targets, fitted values,
achieved statistics); models/tools/export_fits.py turns its "params" into the generated
training/s3gaze/training/teacher_fit.hpp, the defaults of gaze::teacher_params.

Usage: /usr/bin/python3 models/recipes/fit_teacher.py [--hours 8] [--iters 250] [--variant cue]
                            [--corpus CORPUS_DIR --dump DUMP_DIR]

--variant cue fits gaze::cue_gaze_teacher (the deterministic distillation teacher) instead and
writes models/data/teacher_fit_cue.json (generated into training/s3gaze/training/cue_teacher_fit.hpp,
the defaults of cue_teacher_params).

--corpus/--dump fit on recorded dialogues instead of the synthetic timing model: the teacher
labels each agent from the extractor's voice activity (column gaze::k_own_speaking of
DUMP_DIR/dXXXX/x_aversion.npy, as `s3gaze-train dump_features --labels-from vad` labels the training data) and the statistics are
measured against the exact speech times of CORPUS_DIR/dXXXX/timing.json (as the realism test
measures the pipeline). The fit uses the training dialogues of common.split(); the held-out
tenth is evaluated once at the end ("stats_fresh_seed" is then the held-out dialogues).
"""
import argparse, json, os, subprocess, sys, tempfile, time
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

AV = common.aversion_layout()  # the C++ feature layout (gaze/aversion_features.hpp)

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

# docs/calibration.md §1 targets.
TARGET = {
    "focus_share": 0.723, "focus_share_speaking": 0.69, "focus_share_listening": 0.76,
    "focus_median_s": 2.04, "aversion_median_s": 0.96,
    "onset": [0.729, 0.742, 0.728, 0.636, 0.613, 0.669, 0.695],
    "end": [0.671, 0.710, 0.755, 0.752, 0.726],
}
# name, start, lower, upper
PARAMS = [
    ("focus_scale_speaking", 0.9, 0.3, 3.0),
    ("focus_scale_listening", 1.4, 0.3, 4.0),
    ("avert_scale_speaking", 1.0, 0.3, 3.0),
    ("avert_scale_listening", 0.95, 0.3, 3.0),
    ("p_cognitive", 0.45, 0.0, 1.0),
    ("cognitive_duration_mean_s", 1.6, 0.5, 3.0),
    ("cognitive_offset_mean_s", 0.0, -1.5, 1.0),
    ("p_lookback", 0.7, 0.0, 1.0),
    ("lookback_mean_s", 2.3, 0.5, 4.0),
]

# The cue teacher (deterministic): name, start (the hand-picked point the corpus fit started from;
# the fitted values become cue_teacher_params' defaults through models/data/teacher_fit_cue.json and
# the generated training/s3gaze/training/cue_teacher_fit.hpp), lower, upper.
PARAMS_CUE = [
    ("cognitive_min_rest_s", 0.6, 0.0, 4.0),
    ("cognitive_offset_s", 0.532, 0.0, 1.2),
    ("cognitive_fraction", 0.55, 0.05, 1.0),
    ("cognitive_max_s", 0.976, 0.4, 2.5),
    ("lookback_s", 0.3, 0.3, 2.5),
    ("lookback_min_turn_s", 6.387, 1.0, 12.0),
    ("boundary_min_rest_s", 0.048, 0.0, 1.5),
    ("pause_delay_s", 0.428, 0.0, 1.5),
    ("gap_speaking_s", 0.3, 0.3, 5.0),
    ("gap_listening_s", 1.406, 0.3, 6.0),
    ("hold_speaking_s", 1.928, 0.0, 2.0),
    ("hold_listening_s", 1.5, 0.0, 1.5),
    ("yield_s", 0.44, 0.0, 1.5),
    ("silence_s", 0.629, 0.0, 3.0),
    ("hold_silence_s", 0.067, 0.0, 1.5),
]


def evaluate(exe, variant, values, hours, seed, corpus=None):
    params = PARAMS_CUE if variant == "cue" else PARAMS
    args = [exe, f"hours={hours}", f"seed={seed}", f"variant={variant}"]
    if corpus:
        args.append(f"corpus={corpus}")
    args += [f"{n}={v:.6f}" for (n, *_), v in zip(params, values)]
    return json.loads(subprocess.check_output(args))


def write_corpus_file(corpus_dir, dump_dir, dialogues, path):
    """The teacher_eval corpus file of `dialogues` (dump directories): VAD and exact intervals."""
    fps, centre0 = 100.0, 0.0125  # dump_features: frame k centred at 0.0125 + 0.01 k
    with open(path, "w") as out:
        for d in dialogues:
            name = os.path.basename(d)
            t = json.load(open(os.path.join(corpus_dir, name, "timing.json")))
            vads = [np.load(os.path.join(d, f"{s}_aversion.npy"), mmap_mode="r")[:, AV.k_own_speaking] > 0.5 for s in "ab"]
            n = len(vads[0])
            out.write(f"dialogue {n} {fps:g}\n")
            for s, v in enumerate(vads):
                edges = np.flatnonzero(np.diff(np.concatenate([[0], v.astype(np.int8), [0]])))
                out.write(f"vad{s} " + " ".join(f"{a / fps:.4f} {b / fps:.4f}" for a, b in zip(edges[0::2], edges[1::2])) + "\n")
            shift = centre0 - 0.5 / fps  # the same shift as dump_features applies to exact times
            for s in range(2):
                sp = t["speakers"][s]["speech"]
                out.write(f"exact{s} " + " ".join(f"{a - shift:.4f} {b - shift:.4f}" for a, b in sp) + "\n")
            for s in range(2):  # transcript sentences, as dump_features gives them to the turn tracker
                se = t["speakers"][s]["sentences"]
                out.write(f"sent{s} " + " ".join(f"{x[0]:.4f} {x[1]:.4f}" for x in se) + "\n")


def loss(stats):
    e = 0.0
    for k in ("focus_share", "focus_share_speaking", "focus_share_listening"):
        e += 4.0 * ((stats[k] - TARGET[k]) / 0.02) ** 2
    for k in ("focus_median_s", "aversion_median_s"):
        e += ((np.log(stats[k]) - np.log(TARGET[k])) / 0.05) ** 2
    e += np.sum(((np.array(stats["onset"]) - TARGET["onset"]) / 0.03) ** 2)
    e += np.sum(((np.array(stats["end"]) - TARGET["end"]) / 0.03) ** 2)
    # The two aggregates the realism test checks: the dip in the first two seconds of own
    # turns (against the two seconds before) and the rise before turn ends.
    dip = lambda o: (o[0] + o[1]) / 2 - (o[3] + o[4]) / 2  # noqa: E731
    e += ((dip(stats["onset"]) - dip(TARGET["onset"])) / 0.02) ** 2
    rise = lambda v: v[2] - v[0]  # noqa: E731
    e += ((rise(stats["end"]) - rise(TARGET["end"])) / 0.02) ** 2
    return float(e)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--hours", type=float, default=8.0)
    ap.add_argument("--iters", type=int, default=250)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--variant", choices=["statistical", "cue"], default="statistical")
    ap.add_argument("--out", default=None)
    ap.add_argument("--corpus", default=None, help="corpus directory (make_corpus.py output)")
    ap.add_argument("--dump", default=None, help="its dump_features directory")
    a = ap.parse_args()
    params = PARAMS_CUE if a.variant == "cue" else PARAMS
    if a.out is None:
        a.out = os.path.join(ROOT, "models", "data", "teacher_fit_cue.json" if a.variant == "cue" else "teacher_fit.json")
    exe = os.path.join(tempfile.gettempdir(), "s3gaze_teacher_eval_%d" % os.getpid())
    common.build("teacher_eval.cpp", exe, "-O2")
    fit_file = check_file = None
    if a.corpus:
        train, held = common.split(common.list_dumps(a.dump))
        if not train or not held:
            sys.exit(f"{a.dump}: no dialogue dumps found")
        fit_file, check_file = exe + ".fit.txt", exe + ".held.txt"
        write_corpus_file(a.corpus, a.dump, train, fit_file)
        write_corpus_file(a.corpus, a.dump, held, check_file)
    lo = np.array([p[2] for p in params]); hi = np.array([p[3] for p in params])
    def f(x):
        x = np.clip(x, lo, hi)
        return loss(evaluate(exe, a.variant, x, a.hours, a.seed, fit_file))
    t0 = time.time()
    x, fx = common.nelder_mead(f, [p[1] for p in params], 0.15 * (hi - lo), a.iters, log_digits=2)
    x = np.clip(x, lo, hi)
    fitted = evaluate(exe, a.variant, x, a.hours, a.seed, fit_file)
    # fresh dialogues: not the fitting seed (synthetic), or the held-out tenth (corpus)
    check = evaluate(exe, a.variant, x, a.hours, a.seed + 100, check_file)
    for tmp in (exe, fit_file, check_file):
        if tmp:
            os.remove(tmp)
    res = {"variant": a.variant, "targets": TARGET, "params": {p[0]: round(float(v), 3) for p, v in zip(params, x)},
           "loss": fx, "stats_fit_seed": fitted, "stats_fresh_seed": check,
           "source": "corpus VAD labels, exact-timing statistics" if a.corpus else "synthetic timing model",
           "hours": fitted["hours"], "seed": a.seed,
           "seconds": round(time.time() - t0, 1)}
    with open(a.out, "w") as fh:
        json.dump(res, fh, indent=1)
    print(json.dumps(res["params"]))
    print(json.dumps(check))


if __name__ == "__main__":
    main()
