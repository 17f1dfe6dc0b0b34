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
