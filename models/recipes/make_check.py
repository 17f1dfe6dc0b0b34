#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Writes tests/data/models/{aversion,rhythm}_v1_check.json: a short held-out input sequence
(raw, un-normalised features as dumped by `s3gaze dump_features`) and PyTorch's outputs of the
trained model on it, so tests/models can check that the embedded header computes the trained
network. Also stores the teacher labels of those frames.

Usage: /usr/bin/python3 models/recipes/make_check.py --dumps DIR [--frames 300]
"""
import argparse
import json
import os
import sys

import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import common  # noqa: E402
import train_aversion  # noqa: E402
import train_rhythm  # noqa: E402


def load_model(kind, path):
    if kind == "rhythm":
        return train_rhythm.load_export(path)  # the truncated streaming form the C++ runs
    doc = json.load(open(path))
    sd = {k: torch.tensor(np.array(v, np.float32)) for k, v in doc["state_dict"].items()}
    m = train_aversion.AversionNet(sd["lstm.weight_hh_l0"].shape[1])
    m.load_state_dict(sd)
    m.eval()
    return m, np.array(doc["input_mean"], np.float32), np.array(doc["input_std"], np.float32)


def q4(a):
    """Rows of '%.4f' numbers (json.loads of them gives back the same float32 values)."""
    return [[float("%.4f" % v) for v in row] for row in a]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dumps", required=True)
    ap.add_argument("--frames", type=int, default=300)
    a = ap.parse_args()
    _, held = common.split(common.list_dumps(a.dumps))
    d = held[0]
    out_dir = os.path.join(ROOT, "tests", "data", "models")
    os.makedirs(out_dir, exist_ok=True)
    x = common.load(d, "a", "aversion")
    y = common.load(d, "a", "avert")
    spk = np.nonzero(x[:, common.aversion_layout().k_own_speaking] > 0.5)[0]
    s0 = max(0, int(spk[0]) - 50) if len(spk) else 0
    xs = x[s0:s0 + a.frames].astype(np.float32).round(4)  # 4 decimals: exact in the JSON text
    src = os.path.join(ROOT, "models", "data", "aversion_v1.json")
    if os.path.exists(src):
        m, mu, sd = load_model("aversion", src)
        with torch.no_grad():
            p = torch.sigmoid(m(torch.from_numpy((xs - mu) / sd)[None]))[0].numpy()
        json.dump({"dialogue": os.path.basename(d), "start_frame": s0, "input": q4(xs),
                   "output": p.astype(np.float64).round(7).tolist(), "teacher": y[s0:s0 + a.frames].tolist()},
                  open(os.path.join(out_dir, "aversion_v1_check.json"), "w"), separators=(",", ":"))
    xr = common.load(d, "a", "rhythm")[s0:s0 + a.frames].astype(np.float32).round(4)
    src = os.path.join(ROOT, "models", "data", "rhythm_v1.json")
    if os.path.exists(src):
        m, mu, sd = load_model("rhythm", src)
        with torch.no_grad():
            p = m(torch.from_numpy((xr - mu) / sd)[None])[0].numpy()
        json.dump({"dialogue": os.path.basename(d), "start_frame": s0, "input": q4(xr),
                   "output": p.astype(np.float64).round(8).tolist()},
                  open(os.path.join(out_dir, "rhythm_v1_check.json"), "w"), separators=(",", ":"))


if __name__ == "__main__":
    main()
