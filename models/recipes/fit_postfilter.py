#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Fit and measure a post-filter for the rhythm network: a fixed linear filter per output axis
that gives the network's motion back the slow part its target has (in the manner of a
modulation-spectrum post-filter). An experiment: see the end of this text.

Why: a network trained with a mean-squared loss predicts the conditional mean of its target.
Where the target is only partly predictable from the audio it shrinks the prediction's power,
and more so at low frequencies (models/recipes/rhythm_spectrum.py: below 0.5 Hz the network
has about a third of its target's power, at 0.5-2 Hz about two thirds). Its motion is then
quicker than the target's (1/e time 0.30 s against 0.40 s on held-out talking turns). The
same problem and the same remedy are known from statistical speech synthesis (global-variance
and modulation-spectrum post-filters of generated parameter trajectories).

The filter, per axis, on the network's output y at 100 frames/s:
    s[t] = s[t-1] + alpha (y[t] - s[t-1]),   alpha = 1 - exp(-0.01 / tau)   (one-pole low pass)
    out[t] = gain * y[t] + boost * s[t]
Causal, deterministic, no randomness: it only re-weights the network's own motion. Its
response H(f) = gain + boost * alpha / (1 - (1 - alpha) e^{-i 2 pi f / 100}) has DC gain
gain + boost and high-frequency gain `gain`.

Fit: on the TRAINING split only (common.split, as training), measured as the tests measure
head motion (motion::compute_head_stats on the agent's own turns of at least 5 s, each turn a
clip: 30 fps, 5-frame mean, mean removed), per axis, the filtered network's statistics against
its target's (x_head_events.npy, the teacher's speech-locked layers the network is trained
on), each the median over clips. The gain is held at 1, so the filter only adds slow motion
and leaves the network's fast motion (its speeds) as it is. The filter is linear, so the clip
autocorrelations of its output are R_yy + b (R_ys + R_sy) + b^2 R_ss: for each tau of a grid
and each boost b the 1/e time and the sd come from the same four correlations. Chosen per
axis: the (tau, b) whose 1/e time and sd are nearest the target's (squared log ratios; among
near equals the smallest boost). The held-out split is reported before and after
(common.talking_stats, as train_rhythm.py and tests/models/test_realism.cpp measure talking
turns), with the band powers of models/recipes/rhythm_spectrum.py.

Also counts, over every held-out track (the split's and those of --extra-dumps, e.g. dialogues
of `make_corpus.py --heldout-voices`), the tracks inside every section-5 check of the realism
test (common.section5_pass) for the network, the filtered network and the target.

Usage: /usr/bin/python3 models/recipes/fit_postfilter.py --model models/data/rhythm_v1.json
       --dumps DIR --out FIT.json [--extra-dumps DIR ...] [--params PARAMS.json] [--threads 2]
--params evaluates given parameters ({"gain": [3], "boost": [3], "tau_s": [3]}) instead of
fitting them.

An experiment, not part of make_all.sh: the filter is not shipped (docs/models.md, "What is
left": it halves the network's 1/e misses over held-out tracks but does not make the network
alone pass on every track, the realism dialogue's among them).
"""
import argparse
import json
import os
import sys
import time

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
import train_rhythm  # noqa: E402

BANDS = ((0, .25), (.25, .5), (.5, 1), (1, 2), (2, 3), (3, 5))
N = 1024
FPS = 100.0
TAUS = np.geomspace(0.1, 4.0, 21)
RATIOS = np.arange(0.0, 8.0001, 0.05)   # the boost (the gain is 1)
MIN_CLIP_S = 5.0
MAX_LAG = 300                            # at 30 fps, as motion::compute_head_stats


def lowpass(y, tau, block=100):
    """The one-pole low pass s[t] = s[t-1] + alpha (y[t] - s[t-1]) of a 1-D array (double), in
    blocks: each block's zero-state response by a matrix product, the state carried between."""
    alpha = 1.0 - np.exp(-1.0 / (FPS * tau))
    y = np.asarray(y, np.float64)
    n = len(y)
    nb = (n + block - 1) // block
    yp = np.zeros(nb * block)
    yp[:n] = y
    k = np.arange(block)
    K = np.tril(alpha * (1.0 - alpha) ** np.maximum(k[:, None] - k[None, :], 0))
    dec = (1.0 - alpha) ** (k + 1)
    Z = yp.reshape(nb, block) @ K.T
    s0 = np.zeros(nb)
    for j in range(1, nb):
        s0[j] = dec[-1] * s0[j - 1] + Z[j - 1, -1]
    return (Z + dec[None, :] * s0[:, None]).reshape(-1)[:n]


def apply(p, prm):
    """The post-filter on [T, 3] outputs (double)."""
    out = np.empty(p.shape, np.float64)
    for a in range(p.shape[1]):
        out[:, a] = prm["gain"][a] * p[:, a].astype(np.float64) + prm["boost"][a] * lowpass(p[:, a], prm["tau_s"][a])
    return out


def clip_series(z, s, e):
    """A clip [s, e) of a 1-D 100 fps series (radians) as motion::compute_head_stats sees it
    (common.head_series: 30 fps, degrees, 5-frame mean, mean removed)."""
    return common.head_series(z[s:e, None], FPS)[:, 0]


def xcorr(u, v, lags):
    """c(l) = sum_t u[t] v[t+l] / (m - l), l = 0..lags-1."""
    m = len(u)
    nf = 1 << int(np.ceil(np.log2(2 * m)))
    c = np.fft.irfft(np.conj(np.fft.rfft(u, nf)) * np.fft.rfft(v, nf), nf)[:lags]
    return c / (m - np.arange(lags))


def t1e_of(c, m):
    """First lag (s) whose autocorrelation c/c[0] falls below 1/e, as motion::compute_head_stats
    (lags from 1 to min(m/2, 300) - 1); c: [..., lags]."""
    lim = min(m // 2, MAX_LAG)
    below = c[..., 1:lim] < c[..., :1] * 0.36787944117144233
    first = np.where(below.any(-1), below.argmax(-1) + 1, lim)
    return first / 30.0


def response2(f, tau, gain, boost):
    """|H(f)|^2 of the post-filter."""
    alpha = 1.0 - np.exp(-1.0 / (FPS * tau))
    z = np.exp(-2j * np.pi * f / FPS)
    return np.abs(gain + boost * alpha / (1.0 - (1.0 - alpha) * z)) ** 2


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", required=True)
    ap.add_argument("--dumps", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--params", help="evaluate these filter parameters (a JSON with gain, boost, tau_s) instead of fitting")
    ap.add_argument("--extra-dumps", nargs="*", default=[],
                    help="more held-out dump directories (dialogues training never saw, e.g. make_corpus.py "
                         "--heldout-voices), evaluated with the held-out split")
    a = ap.parse_args()
    t0 = time.time()
    torch.set_num_threads(a.threads)
    model, mean, std = train_rhythm.load_export(a.model)
    train, held = common.split(common.list_dumps(a.dumps))
    if not train or not held:
        sys.exit(f"fit_postfilter.py: {a.dumps}: no dumps (need dump_features output, training and held-out)")

    def run(d, s):
        x = train_rhythm.audio_inputs(d, s)
        return x, train_rhythm.predict(model, x, mean, std), common.load(d, s, "head_events"), common.load(d, s, "turn")

    f = np.fft.rfftfreq(N, 1.0 / FPS)
    sp, st = np.zeros((3, len(f))), np.zeros((3, len(f)))
    windows = 0
    nt, nc = len(TAUS), len(RATIOS)
    # per axis, per clip: the target's (1/e, sd, velocity sd); the network's 1/e [tau, ratio]
    # and its sd and velocity sd at gain 1 [tau, ratio]
    tgt = [[] for _ in range(3)]
    net_t1e, net_sd, net_vsd = ([[] for _ in range(3)] for _ in range(3))
    cc = RATIOS[:, None]
    for d in ([] if a.params else train):
        for s in "ab":
            _, p, y, turn = run(d, s)
            pw, n = common.turn_spectra(p, turn, N)
            sp += pw
            st += common.turn_spectra(y, turn, N)[0]
            windows += n
            clips = common.own_turns(turn, FPS, MIN_CLIP_S)
            if not clips:
                continue
            for ax in range(3):
                lps = [lowpass(p[:, ax], tau) for tau in TAUS]
                for b0, e0 in clips:
                    yt = clip_series(y[:, ax], b0, e0)
                    m = len(yt)
                    lags = min(m // 2, MAX_LAG)
                    ct = xcorr(yt, yt, lags)
                    vt = np.gradient(yt, 1 / 30.0)
                    tgt[ax].append((float(t1e_of(ct, m)), float(np.sqrt(ct[0])), float(vt.std())))
                    yc = clip_series(p[:, ax], b0, e0)
                    vy = np.gradient(yc, 1 / 30.0)
                    ryy = xcorr(yc, yc, lags)
                    t1, sd1, vs1 = np.empty((nt, nc)), np.empty((nt, nc)), np.empty((nt, nc))
                    for k in range(nt):
                        sc = clip_series(lps[k], b0, e0)
                        vs = np.gradient(sc, 1 / 30.0)
                        c = ryy[None] + cc * (xcorr(yc, sc, lags) + xcorr(sc, yc, lags))[None] \
                            + cc ** 2 * xcorr(sc, sc, lags)[None]
                        t1[k] = t1e_of(c, m)
                        sd1[k] = np.sqrt(c[:, 0])
                        vv = (vy[None] + cc * vs[None])
                        vs1[k] = vv.std(-1)
                    net_t1e[ax].append(t1)
                    net_sd[ax].append(sd1)
                    net_vsd[ax].append(vs1)
    if not a.params and (windows == 0 or not tgt[0]):
        sys.exit(f"fit_postfilter.py: {a.dumps}: no own turns of >= {MIN_CLIP_S} s in the training split")
    masks = [(f >= lo) & (f < hi) for lo, hi in BANDS]
    prm = {"gain": [], "boost": [], "tau_s": []}
    fit_rows, bands_before, bands_after = [], [], []
    if a.params:
        given = json.load(open(a.params))
        prm = {k: [float(v) for v in given[k]] for k in ("gain", "boost", "tau_s")}
    for ax in ([] if a.params else range(3)):
        T = np.array(tgt[ax])
        t1e_t, sd_t, vsd_t = np.median(T[:, 0]), np.median(T[:, 1]), np.median(T[:, 2])
        mt = np.median(np.array(net_t1e[ax]), 0)     # [tau, ratio]
        msd_all = np.median(np.array(net_sd[ax]), 0)  # [tau, ratio], gain 1
        # the target's 1/e time and sd, in the log; among near equals (1/e is counted in
        # 1/30 s lags) the smallest boost, then the shortest tau
        cost = (np.log(mt / t1e_t) ** 2 + np.log(msd_all / sd_t) ** 2 + 1e-4 * RATIOS[None, :]
                + 1e-6 * np.arange(nt)[:, None])
        k, j = np.unravel_index(np.argmin(cost), cost.shape)
        prm["tau_s"].append(round(float(TAUS[k]), 4))
        prm["gain"].append(1.0)
        prm["boost"].append(round(float(RATIOS[j]), 4))
        t1e_net = np.median(np.array(net_t1e[ax])[:, 0, 0])
        fit_rows.append({"clips": int(len(T)), "target": {"t1e_s": round(float(t1e_t), 3), "sd_deg": round(float(sd_t), 3),
                                                      "velocity_sd_deg_s": round(float(vsd_t), 2)},
                         "network": {"t1e_s": round(float(t1e_net), 3),
                                     "sd_deg": round(float(np.median(np.array(net_sd[ax])[:, 0, 0])), 3),
                                     "velocity_sd_deg_s": round(float(np.median(np.array(net_vsd[ax])[:, 0, 0])), 2)},
                         "network_postfilter": {"t1e_s": round(float(mt[k, j]), 3), "sd_deg": round(float(msd_all[k, j]), 3),
                                                "velocity_sd_deg_s": round(float(np.median(np.array(net_vsd[ax])[:, k, j])), 2)}})
        tb = np.array([st[ax][m].sum() for m in masks])
        h2 = response2(f, prm["tau_s"][-1], prm["gain"][-1], prm["boost"][-1])
        bands_before.append([round(float(sp[ax][m].sum() / t), 3) for m, t in zip(masks, tb)])
        bands_after.append([round(float((h2 * sp[ax])[m].sum() / t), 3) for m, t in zip(masks, tb)])

    def rep(rows):
        rows = [r for r in rows if r]
        m = lambda g: round(float(np.median([g(r) for r in rows])), 3)  # noqa: E731
        return {"sd_deg": [m(lambda r: r["sd"][q]) for q in range(3)],
                "speed_p50_p90_p99": [m(lambda r: r["p50"]), m(lambda r: r["p90"]), m(lambda r: r["p99"])],
                "t1e_s": m(lambda r: r["t1e"]), "r": m(lambda r: r["r"])}

    # every held-out track (the split's, whose medians are also reported, and the extra
    # dialogues') against every section 5 check of the realism test
    rows = {"network": [], "network_postfilter": [], "target": []}
    passes = {k: {"all": 0, "misses": dict.fromkeys(common.SECTION5_CHECKS, 0)} for k in rows}
    extra = [d for e in a.extra_dumps for d in common.list_dumps(e)]
    tracks = 0
    for d in held + extra:
        for s in "ab":
            x, p, y, turn = run(d, s)
            for k, z in (("network", p), ("network_postfilter", apply(p, prm)), ("target", y)):
                st_ = common.talking_stats(z, x[:, common.rhythm_layout().energy_db], turn)
                if d in held:
                    rows[k].append(st_)
                ok = common.section5_pass(st_) if st_ else [False] * len(common.SECTION5_CHECKS)
                passes[k]["all"] += all(ok)
                for n, v in zip(common.SECTION5_CHECKS, ok):
                    passes[k]["misses"][n] += not v
            tracks += 1
    out = {
        "filter": "out = gain*y + boost*s, s[t] = s[t-1] + alpha*(y[t] - s[t-1]), alpha = 1 - exp(-0.01/tau_s); "
                  "per axis (pitch, yaw, roll), 100 frames/s",
        "gain": prm["gain"], "boost": prm["boost"], "tau_s": prm["tau_s"],
        "fit": {"model": os.path.basename(a.model), "training_dialogues": len(train),
                "per_axis_training_turns": fit_rows, "bands_hz": [list(b) for b in BANDS], "windows": windows,
                "network_over_target_power_before": bands_before,
                "network_over_target_power_after": bands_after},
        "heldout_talking_turns": dict({"dialogues": len(held)}, **{k: rep(v) for k, v in rows.items()}),
        "section5_per_track": {"tracks": tracks, "extra_dumps": [os.path.basename(os.path.normpath(e)) for e in a.extra_dumps],
                               "tracks_inside_every_check": {k: v["all"] for k, v in passes.items()},
                               "tracks_outside_each_check": {k: v["misses"] for k, v in passes.items()}},
        "minutes": round((time.time() - t0) / 60.0, 2),
    }
    if a.params:
        out["fit"] = {"params": a.params}
    tmp = a.out + ".tmp"
    with open(tmp, "w") as fo:
        json.dump(out, fo, indent=1)
        fo.write("\n")
    os.replace(tmp, a.out)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
