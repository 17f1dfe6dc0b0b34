#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Where in frequency the rhythm network's motion is, against its target, on held-out speech.

Runs an exported rhythm model (train_rhythm.py's JSON, e.g. models/data/rhythm_v1.json) over
the held-out dialogues of a dump directory (common.split, as training), takes the pitch and yaw
of the prediction and of the target (the teacher's speech-locked layers, x_head_events.npy) in
10.24 s Hann windows (half overlap) that lie at least 90 % inside the agent's own turns, and
prints per frequency band: the power of the prediction over the target's, and each one's share
of its total power. Also the talking-turn statistics (common.talking_stats) of both.

Usage: /usr/bin/python3 models/recipes/rhythm_spectrum.py --model models/data/rhythm_v1.json
       --dumps DIR [--threads 2]
"""
import argparse
import os
import sys

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
import train_rhythm  # noqa: E402

BANDS = ((0, .25), (.25, .5), (.5, 1), (1, 2), (2, 3), (3, 5), (5, 10))
N = 1024


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", required=True)
    ap.add_argument("--dumps", required=True)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    model, mean, std = train_rhythm.load_export(a.model)
    _, held = common.split(common.list_dumps(a.dumps))
    sp, sy, stats = np.zeros(N // 2 + 1), np.zeros(N // 2 + 1), {"prediction": [], "target": []}
    windows = 0
    for d in held:
        for s in "ab":
            x = train_rhythm.audio_inputs(d, s)
            y, turn = common.load(d, s, "head_events"), common.load(d, s, "turn")
            p = train_rhythm.predict(model, x, mean, std)
            for name, z in (("prediction", p), ("target", y)):
                t = common.talking_stats(z, x[:, common.rhythm_layout().energy_db], turn)
                if t:
                    stats[name].append(t)
            pw, n = common.turn_spectra(p[:, :2], turn, N)
            sp += pw.sum(0)
            sy += common.turn_spectra(y[:, :2], turn, N)[0].sum(0)
            windows += n
    f = np.fft.rfftfreq(N, 0.01)
    print(f"{len(held)} held-out dialogues, {windows} windows of {N / 100:.2f} s inside own turns")
    print("band (Hz)   pred/target power   target share   prediction share")
    for lo, hi in BANDS:
        k = (f >= lo) & (f < hi)
        print(f"{lo:4}-{hi:<4}      {sp[k].sum() / sy[k].sum():6.3f}          {sy[k].sum() / sy.sum():6.3f}"
              f"         {sp[k].sum() / sp.sum():6.3f}")
    for name, rows in stats.items():
        m = lambda g: round(float(np.median([g(r) for r in rows])), 3)  # noqa: E731
        print(name, "talking turns: sd", [m(lambda r: r["sd"][q]) for q in range(3)], "speed p50/p90/p99",
              m(lambda r: r["p50"]), m(lambda r: r["p90"]), m(lambda r: r["p99"]), "1/e", m(lambda r: r["t1e"]),
              "r", m(lambda r: r["r"]))


if __name__ == "__main__":
    main()
