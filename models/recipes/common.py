# SPDX-License-Identifier: MIT
"""Shared helpers of the training recipes (Debian's /usr/bin/python3 with python3-torch, numpy)."""
import glob
import hashlib
import json
import os

import numpy as np


def list_dumps(dump_dir):
    """Dialogue dump directories, sorted (each holds a_*.npy and b_*.npy from dump_features)."""
    return sorted(d for d in glob.glob(os.path.join(dump_dir, "d*")) if os.path.isfile(os.path.join(d, "a_avert.npy")))


def split(dirs, heldout_every=10):
    """9:1 split by dialogue: every 10th dialogue (index % 10 == 9) is held out."""
    train, held = [], []
    for d in dirs:
        idx = int(os.path.basename(d)[1:])
        (held if idx % heldout_every == heldout_every - 1 else train).append(d)
    return train, held


def training_split(dump_dir, heldout_every=10, max_train_dialogues=0):
    """The recipes' dialogues: split() of list_dumps(dump_dir), the training part cut to its first
    max_train_dialogues if that is set; exits with a message naming dump_dir if either part is empty."""
    dirs = list_dumps(dump_dir)
    train, held = split(dirs, heldout_every)
    if max_train_dialogues:
        train = train[:max_train_dialogues]
    if not train or not held:
        raise SystemExit(f"need training and held-out dialogues in {dump_dir} (found {len(dirs)})")
    return train, held


def augment_audio(xb, width, noise, offset):
    """The trainers' augmentation of a normalised batch xb [B, T, F] (torch): N(0, noise^2) per
    frame and then one N(0, offset^2) per segment and dimension added to the audio inputs
    [0, width); labels depend on the speech timing only, so this keeps a network from memorising
    the training voices. Returns xb unchanged if both are 0, else a new tensor."""
    if noise <= 0 and offset <= 0:
        return xb
    import torch  # the recipes that train import it; common.py itself needs only numpy
    xb = xb.clone()
    if noise > 0:
        xb[:, :, :width] += noise * torch.randn(xb.shape[0], xb.shape[1], width)
    if offset > 0:
        xb[:, :, :width] += offset * torch.randn(xb.shape[0], 1, width)
    return xb


def load(d, side, name):
    return np.load(os.path.join(d, f"{side}_{name}.npy"))


def segments(n, seg, hop):
    """Start indices of seg-long windows every hop frames covering [0, n) (last one flush)."""
    if n <= seg:
        return [0]
    s = list(range(0, n - seg + 1, hop))
    if s[-1] != n - seg:
        s.append(n - seg)
    return s


def state_dict_json(model, path, extra):
    sd = {k: v.detach().cpu().numpy().astype(np.float32).tolist() for k, v in model.state_dict().items()}
    doc = {"state_dict": sd}
    doc.update(extra)
    txt = json.dumps(doc, separators=(",", ":"))
    with open(path, "w") as fh:
        fh.write(txt)
    return hashlib.sha256(txt.encode()).hexdigest()


def aversion_metrics(p, y, fps=100.0, tol_s=0.5):
    """Frame accuracy, IOU of the aversion class, transition accuracy, instance ratio.

    p: predicted p_avert per frame, y: teacher label (1 = averted). The prediction is p > 0.5.
    Transition accuracy: share of the teacher's state changes matched by a prediction change
    in the same direction within +-tol_s (each prediction change matched at most once);
    transition precision: the same seen from the prediction's changes.
    """
    yh = (p > 0.5).astype(np.int8)
    y = y.astype(np.int8)
    acc = float(np.mean(yh == y))
    inter = float(np.sum((yh == 1) & (y == 1)))
    union = float(np.sum((yh == 1) | (y == 1)))
    iou = inter / union if union > 0 else 1.0
    on_acc = float(np.mean(yh[y == 0] == 0)) if np.any(y == 0) else 1.0
    off_acc = float(np.mean(yh[y == 1] == 1)) if np.any(y == 1) else 1.0

    def changes(v):
        d = np.diff(v)
        idx = np.nonzero(d)[0] + 1
        return idx, d[idx - 1]

    ti, td = changes(y)
    pi, pd = changes(yh)
    tol = int(round(tol_s * fps))
    used = np.zeros(len(pi), bool)
    hit = 0
    for t, s in zip(ti, td):
        lo, hi = np.searchsorted(pi, t - tol), np.searchsorted(pi, t + tol, side="right")
        best = -1
        for j in range(lo, hi):
            if not used[j] and pd[j] == s and (best < 0 or abs(pi[j] - t) < abs(pi[best] - t)):
                best = j
        if best >= 0:
            used[best] = True
            hit += 1
    trans_acc = hit / len(ti) if len(ti) else 1.0
    trans_prec = hit / len(pi) if len(pi) else 1.0
    n_true = int(np.sum(td == 1))
    n_pred = int(np.sum(pd == 1))
    return {"frame_accuracy": round(acc, 4), "iou": round(iou, 4), "gaze_on_accuracy": round(on_acc, 4),
            "gaze_off_accuracy": round(off_acc, 4), "transition_accuracy": round(trans_acc, 4),
            "transition_precision": round(trans_prec, 4),
            "aversion_instance_ratio": round(n_pred / n_true, 4) if n_true else 0.0,
            "focus_share_pred": round(float(1 - yh.mean()), 4), "focus_share_teacher": round(float(1 - y.mean()), 4),
            "frames": int(len(y))}


def head_series(y, fps=100.0):
    """A head track as motion::compute_head_stats measures it: [N, k] radians at `fps`
    resampled to 30 fps (nearest earlier frame), in degrees, 5-frame mean (shortened at the
    ends), each column's mean removed. Returns [M, k] float64."""
    m = int(len(y) * 30.0 / fps)
    idx = np.minimum((np.arange(m) * fps / 30.0).astype(int), len(y) - 1)
    z = np.degrees(y[idx].astype(np.float64))
    cs = np.concatenate([np.zeros((1, z.shape[1])), np.cumsum(z, 0)])
    lo, hi = np.maximum(np.arange(m) - 2, 0), np.minimum(np.arange(m) + 3, m)
    zs = (cs[hi] - cs[lo]) / (hi - lo)[:, None]
    return zs - zs.mean(0)


def head_stats(y, energy_db, fps=100.0):
    """motion::compute_head_stats in numpy (docs/calibration.md §5 as the C++ tests measure it):
    resample to 30 fps, 5-frame mean (shortened at the ends), per-axis sd (deg), pitch+yaw speed
    percentiles (central differences, deg/s), mean over pitch and yaw of the first lag whose
    autocorrelation falls below 1/e (s), the best speed-vs-energy r over lags of +-0.5 s.
    `y` is [N, 3] radians, `energy_db` [N]."""
    zc = head_series(y, fps)
    m = len(zc)
    var = (zc ** 2).mean(0)
    t1e = 0.0
    for a in range(2):
        x = zc[:, a].astype(np.float32).astype(np.float64)
        lag = 1
        while lag < m // 2 and lag < 300:
            c = float(np.dot(x[:-lag], x[lag:])) / (m - lag)
            if var[a] > 0 and c / var[a] < 0.36787944117144233:
                break
            lag += 1
        t1e += lag / 30.0
    i0, i1 = np.maximum(np.arange(m) - 1, 0), np.minimum(np.arange(m) + 1, m - 1)
    dt = (i1 - i0) / 30.0
    v = (zc[i1, :2] - zc[i0, :2]) / dt[:, None]
    sp = np.hypot(v[:, 0], v[:, 1])
    e = energy_db[np.minimum((np.arange(m) * fps / 30.0).astype(int), len(energy_db) - 1)].astype(np.float64)
    best, best_lag = -2.0, 0.0
    for lag in range(-15, 16):
        a_, b_ = (sp[:m - lag], e[lag:]) if lag >= 0 else (sp[-lag:], e[:m + lag])
        if a_.std() > 0 and b_.std() > 0:
            r = float(np.corrcoef(a_, b_)[0, 1])
            if r > best:
                best, best_lag = r, lag / 30.0
    ss = np.sort(sp)
    return {"sd": np.sqrt(var).tolist(), "p50": float(ss[m // 2]), "p90": float(ss[m * 9 // 10]),
            "p99": float(ss[m * 99 // 100]), "t1e": t1e / 2.0, "r": best, "lag": best_lag}


def own_turns(turn, fps=100.0, min_s=5.0):
    """The agent's own turns (runs of turn == 1) of at least min_s: [(start, end)] frames."""
    own = np.concatenate([[0], (turn == 1).astype(np.int8), [0]])
    d = np.diff(own)
    return [(s, e) for s, e in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)) if e - s >= min_s * fps]


def turn_spectra(z, turn, n=1024):
    """Power spectra (degrees^2) of each column of z [T, axes] (radians) summed over the n-frame
    Hann windows, half overlapping, that lie at least 90 % inside the agent's own turns (turn == 1);
    each window's mean removed. Returns ([axes, n/2 + 1], windows)."""
    own, w = turn == 1, np.hanning(n)
    acc, windows = np.zeros((z.shape[1], n // 2 + 1)), 0
    for i in range(0, len(z) - n, n // 2):
        if own[i:i + n].mean() < 0.9:
            continue
        windows += 1
        seg = np.degrees(z[i:i + n].astype(np.float64))
        acc += np.abs(np.fft.rfft((seg - seg.mean(0)) * w[:, None], axis=0).T) ** 2
    return acc, windows


def talking_stats(y, energy_db, turn, fps=100.0, min_s=5.0):
    """Median of head_stats over the agent's own turns of at least min_s (turn == 1 runs), as
    tests/models/test_realism.cpp measures the network on talking turns. None if < 1 clip."""
    rows = [head_stats(y[s:e], energy_db[s:e], fps) for s, e in own_turns(turn, fps, min_s)]
    if not rows:
        return None
    med = lambda k: float(np.median([r[k] for r in rows]))  # noqa: E731
    return {"clips": len(rows), "sd": [float(np.median([r["sd"][a] for r in rows])) for a in range(3)],
            "p50": med("p50"), "p90": med("p90"), "p99": med("p99"), "t1e": med("t1e"), "r": med("r")}


SECTION5_CHECKS = ("sd_pitch", "sd_yaw", "sd_roll", "speed_p50", "speed_p90", "speed_p99", "t1e", "r")


def section5_pass(st, t1e_lo=0.3, t1e_hi=1.0, r_lo=0.1):
    """motion::check_section5 on a talking_stats result, with the realism test's ranges (1/e in
    0.3-1.0 s, r > 0.1): one bool per SECTION5_CHECKS entry."""
    return [1.1 < st["sd"][0] < 2.9, 1.3 < st["sd"][1] < 8.3, 1.5 < st["sd"][2] < 7.2,
            6.8 / 1.5 < st["p50"] < 6.8 * 1.5, 18.3 / 1.5 < st["p90"] < 18.3 * 1.5,
            41.6 / 1.5 < st["p99"] < 41.6 * 1.5, t1e_lo < st["t1e"] < t1e_hi, st["r"] > r_lo]


# ---- shared by the recipes: the repository, the C++ side's constants, builds, optimiser ----

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def cxx_constants(rel_header, namespace=None):
    """The `inline constexpr <type> NAME = VALUE;` constants of a repository header (relative to
    the repository root), as {NAME: int or float}; with `namespace`, only those inside
    `namespace NAME { ... }`. The recipes read feature layouts and cue constants from here, so
    no index or constant is retyped in Python."""
    import re
    with open(os.path.join(ROOT, rel_header)) as f:
        text = f.read()
    if namespace is not None:
        m = re.search(r"namespace\s+" + re.escape(namespace) + r"\s*\{(.*?)\}\s*//\s*namespace\s+" +
                      re.escape(namespace), text, re.S)
        if not m:
            raise SystemExit(f"{rel_header}: no namespace {namespace}")
        text = m.group(1)
    out = {}
    for name, value in re.findall(r"inline\s+constexpr\s+[\w:]+\s+(\w+)\s*=\s*([-+0-9.eE]+)f?\s*;", text):
        out[name] = float(value) if any(c in value for c in ".eE") else int(value)
    return out


class _Layout:
    """Attribute access to a dict of constants (layout.k_own_speaking)."""

    def __init__(self, d, what):
        self.__dict__.update(d)
        self._what = what

    def __getattr__(self, name):
        raise AttributeError(f"{self._what} has no constant {name}")


def aversion_layout():
    """The 134-value aversion-network input (include/s3gaze/gaze/aversion_features.hpp):
    k_aversion_feature_count, k_own_speaking (130; everything before it is audio), k_partner_speaking,
    k_turn_elapsed, k_sentence_remaining, ..."""
    return _Layout(cxx_constants("include/s3gaze/gaze/aversion_features.hpp"), "aversion_features.hpp")


def rhythm_layout():
    """The 73-value rhythm-network input (include/s3gaze/motion/rhythm_features.hpp): count
    (k_rhythm_features), mels (k_rhythm_mels) and the indices of motion::rhythm_index (energy_db,
    word_onset .. speaking_rate = the transcript cues, f0_semitones, energy_re_level)."""
    h = "include/s3gaze/motion/rhythm_features.hpp"
    d = {k: v for k, v in cxx_constants(h).items() if k.startswith("k_")}
    d.update(cxx_constants(h, "rhythm_index"))
    return _Layout(d, "rhythm_features.hpp")


def drift_defaults():
    """The teacher's drift sds (degrees; speaking, listening; pitch, yaw, roll) from
    motion::drift_params (include/s3gaze/motion/speech_cues.hpp)."""
    import re
    with open(os.path.join(ROOT, "include", "s3gaze", "motion", "speech_cues.hpp")) as f:
        text = f.read()
    out = []
    for name in ("drift_sd_speaking_deg", "drift_sd_listening_deg"):
        m = re.search(name + r"\[3\]\s*=\s*\{([^}]*)\}", text)
        if not m:
            raise SystemExit(f"speech_cues.hpp: no default for {name}")
        out.append([float(v) for v in m.group(1).split(",")])
    return out[0], out[1]


def cxx_flags():
    """Compiler flags for a recipe's C++ helper built against this tree: the project's include
    folders (include/, models/, training/) and Eigen's, found through pkg-config (Debian's
    libeigen3-dev ships eigen3.pc), as the library's CMake build finds it."""
    import shlex
    import subprocess
    try:
        eigen = shlex.split(subprocess.check_output(["pkg-config", "--cflags", "eigen3"], text=True))
    except (OSError, subprocess.CalledProcessError):
        raise SystemExit("pkg-config --cflags eigen3 failed: install pkg-config and libeigen3-dev (scripts/deps.sh)")
    eigen = ["-isystem" + f[2:] if f.startswith("-I") else f for f in eigen]
    return ["-std=c++17", "-ffp-contract=off", "-I" + os.path.join(ROOT, "include"), "-I" + os.path.join(ROOT, "models"),
            "-I" + os.path.join(ROOT, "training")] + eigen


def build(source, exe, opt="-O2", extra=()):
    """Compiles the recipe helper `source` (a file of models/recipes/) into `exe` with cxx_flags()."""
    import subprocess
    cmd = ["g++"] + cxx_flags() + [opt] + list(extra) + [os.path.join(HERE, source), "-o", exe]
    subprocess.check_call(cmd)


def nelder_mead(f, x0, step, iters, log_every=20, log_digits=4):
    """Minimises f from x0 (initial simplex x0 + step[i] e_i) for `iters` iterations: reflection,
    expansion, contraction, shrink (the standard coefficients 1, 2, 0.5, 0.5). Logs the best
    loss every log_every iterations to stderr. Returns (x, f(x)) of the best vertex."""
    import sys
    n = len(x0)
    pts = [np.array(x0, float)]
    for i in range(n):
        x = np.array(x0, float)
        x[i] += step[i]
        pts.append(x)
    vals = [f(p) for p in pts]
    for it in range(iters):
        order = np.argsort(vals)
        pts = [pts[i] for i in order]
        vals = [vals[i] for i in order]
        c = np.mean(pts[:-1], axis=0)
        xr = c + (c - pts[-1])
        fr = f(xr)
        if fr < vals[0]:
            xe = c + 2 * (c - pts[-1])
            fe = f(xe)
            pts[-1], vals[-1] = (xe, fe) if fe < fr else (xr, fr)
        elif fr < vals[-2]:
            pts[-1], vals[-1] = xr, fr
        else:
            xc = c + 0.5 * (pts[-1] - c)
            fc = f(xc)
            if fc < vals[-1]:
                pts[-1], vals[-1] = xc, fc
            else:
                for i in range(1, n + 1):
                    pts[i] = pts[0] + 0.5 * (pts[i] - pts[0])
                    vals[i] = f(pts[i])
        if it % log_every == 0:
            print(f"iter {it}: loss {vals[0]:.{log_digits}f}", file=sys.stderr, flush=True)
    i = int(np.argmin(vals))
    return pts[i], vals[i]


def add_training_args(ap, epochs, audio_inputs, budget_min=20.0, lr=3e-3, heldout_every=10):
    """The trainers' shared options (train_aversion.py, train_rhythm.py): data, outputs, the
    budget, the optimiser, the split, the starting model and the audio augmentation (of the
    normalised inputs [0, audio_inputs)). `ap` is an ArgumentParser."""
    ap.add_argument("--dumps", required=True, help="dump_features output: one dXXXX folder per dialogue")
    ap.add_argument("--out-json", required=True, help="the trained state_dict (+ normalisation) as JSON")
    ap.add_argument("--metrics", required=True, help="the metrics report (JSON)")
    ap.add_argument("--epochs", type=int, default=epochs)
    ap.add_argument("--budget-min", type=float, default=budget_min, help="wall-clock budget (minutes)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--lr", type=float, default=lr)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--heldout-every", type=int, default=heldout_every, help="every Nth dialogue is held out (9:1)")
    ap.add_argument("--max-train-dialogues", type=int, default=0)
    ap.add_argument("--init", default="", help="start from this exported model JSON (continue training; its "
                                               "normalisation is kept)")
    ap.add_argument("--audio-noise", type=float, default=0.0,
                    help=f"augmentation: add N(0, s^2) per frame to the normalised audio inputs [0, {audio_inputs})")
    ap.add_argument("--audio-offset", type=float, default=0.0,
                    help="augmentation: add one N(0, s^2) offset per segment and dimension to the normalised "
                         f"audio inputs [0, {audio_inputs}) (voice / channel variation)")
