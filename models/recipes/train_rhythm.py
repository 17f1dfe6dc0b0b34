#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Train the default rhythmic-head network (S3 paper, section 5.5) on dumped corpus features.

Model: Bi-LSTM(73 -> 2x16) -> windowed multi-head self-attention (32 wide, window 32 frames,
2 heads, 8 frames lookahead; exactly net::attention's band mask) -> dense(32 -> 3): head
offsets (pitch, yaw, roll) per 10 ms frame, radians. Targets: the head-motion teacher
(training/s3gaze/training/head_teacher.hpp) written by `s3gaze-train dump_features`. Inputs: the 73-value rhythm
vectors of the same tool (motion/rhythm_features.hpp), normalised with the training set's
mean / sd (baked into the header).

Loss (as in the paper): weighted MSE on position and on velocity; each frame's weight grows
with the target's distance from the mean, w = 1 + ALPHA * |y - mean| / sd (per axis), so
the network is pushed away from a static mean. Trained in degrees; the final layer is
scaled by pi/180 before export so the header outputs radians. 9:1 split by dialogue.

Usage: /usr/bin/python3 models/recipes/train_rhythm.py --dumps DIR --out-json
       models/data/rhythm_v1.json --metrics models/data/rhythm_v1_metrics.json
       [--budget-min 20] [--threads 2]
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np
import torch
import torch.nn as nn

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

RI = common.rhythm_layout()  # the C++ feature layout (motion/rhythm_features.hpp)

SEG, HOP = 400, 200
H, D, W, HEADS, AHEAD = 16, 32, 32, 2, 8
LB = 8  # streaming lookahead of the bidirectional layer (C++ only)
NIN = RI.k_rhythm_features
ALPHA, VEL_W = 1.0, 0.05
ARCH = (f"rnn:bilstm({NIN},{H},lookahead={LB}) | attn:attention({D},{W},heads={HEADS},lookahead={AHEAD}) | "
        f"head:dense({D},3)")


def band_mask(T, past, ahead):
    i = torch.arange(T)[:, None]
    j = torch.arange(T)[None, :]
    return ~((j >= i - past) & (j <= i + ahead))


class RhythmNet(nn.Module):
    """The streaming form of the C++ network, trained as it runs: the forward LSTM over the whole
    segment; the backward half of frame t from a zero state over frames t+LB, ..., t only (the
    truncation of net::bidirectional's streaming form, frames past the end repeat the last one
    as rhythmic_head::flush does); attention with net::attention's band mask."""

    def __init__(self):
        super().__init__()
        self.fwd = nn.LSTM(NIN, H, batch_first=True)
        self.bwd = nn.LSTM(NIN, H, batch_first=True)
        self.attn = nn.MultiheadAttention(D, HEADS, batch_first=True)
        self.head = nn.Linear(D, 3)

    def forward(self, x):
        B, T, F = x.shape
        zf, _ = self.fwd(x)
        xp = torch.cat([x, x[:, -1:].expand(B, LB, F)], 1)          # B, T+LB, F
        win = xp.unfold(1, LB + 1, 1).permute(0, 1, 3, 2)            # B, T, LB+1, F (t .. t+LB)
        win = win.flip(2).reshape(B * T, LB + 1, F)                  # t+LB .. t
        zb, _ = self.bwd(win)
        zb = zb[:, -1].reshape(B, T, H)
        z = torch.cat([zf, zb], 2)
        m = band_mask(T, W - 1 - AHEAD, AHEAD)
        a, _ = self.attn(z, z, z, attn_mask=m, need_weights=False)
        return self.head(a)


def load_streaming(state_dict):
    """RhythmNet from a state_dict in the exported (ExportNet / bidirectional) layout."""
    m = RhythmNet()
    sd = {}
    for k, v in state_dict.items():
        if k.startswith("rnn."):
            n = k[4:]
            sd[("bwd." + n[:-len("_reverse")]) if n.endswith("_reverse") else ("fwd." + n)] = v
        else:
            sd[k] = v
    m.load_state_dict(sd)
    return m


def load_export(path):
    """An exported model (this script's JSON: the state dict in the export layout, radians, and
    the input mean / sd) as (RhythmNet in the streaming form, mean, std), in eval mode."""
    doc = json.load(open(path))
    m = load_streaming({k: torch.tensor(np.array(v, np.float32)) for k, v in doc["state_dict"].items()})
    m.eval()
    return m, np.array(doc["input_mean"], np.float32), np.array(doc["input_std"], np.float32)


def audio_inputs(d, side):
    """A dump's rhythm inputs as the default model is trained on them: float32, the word cues
    (68..70) zeroed (audio only)."""
    x = common.load(d, side, "rhythm").astype(np.float32)
    x[:, RI.word_onset:RI.speaking_rate + 1] = 0.0
    return x


def predict(model, x, mean, std):
    """The model's output [T, 3] (the export's unit) on raw inputs x [T, NIN], normalised with
    mean / std, in chunks of 2000 frames (the band mask and the attention matrix grow as T^2)."""
    xn = torch.from_numpy((x - mean) / std)
    with torch.no_grad():
        return np.concatenate([model(xn[i:i + 2000][None])[0].numpy() for i in range(0, len(xn), 2000)])


class ExportNet(nn.Module):
    """The same weights in torch's bidirectional layout (the generator's "rnn" = bilstm)."""

    def __init__(self, net):
        super().__init__()
        self.rnn = nn.LSTM(NIN, H, batch_first=True, bidirectional=True)
        self.attn = net.attn
        self.head = net.head
        with torch.no_grad():
            for n in ("weight_ih_l0", "weight_hh_l0", "bias_ih_l0", "bias_hh_l0"):
                getattr(self.rnn, n).copy_(getattr(net.fwd, n))
                getattr(self.rnn, n + "_reverse").copy_(getattr(net.bwd, n))


def stats(y, fps=100.0):
    """Per-axis sd (deg), pitch+yaw speed percentiles (deg/s) after a 5-frame (30 fps) mean,
    resampled to 30 fps like docs/calibration.md §5."""
    idx = (np.arange(int(len(y) * 30 / fps)) * fps / 30).astype(int)
    z = np.degrees(y[idx])
    k = np.ones(5) / 5
    zs = np.stack([np.convolve(z[:, a], k, mode="same") for a in range(3)], 1)
    v = np.gradient(zs[:, :2], 1 / 30, axis=0)
    sp = np.hypot(v[:, 0], v[:, 1])
    return {"sd_deg": [round(float(s), 3) for s in zs.std(0)],
            "speed_p50_p90_p99": [round(float(np.percentile(sp, q)), 2) for q in (50, 90, 99)]}


def main():
    ap = argparse.ArgumentParser()
    common.add_training_args(ap, epochs=6, audio_inputs=RI.word_onset)
    ap.add_argument("--target", choices=["head_events", "head"], default="head_events",
                    help="head_events (default): the teacher's speech-locked layers, the part predictable from "
                         "speech (the pipeline's rhythm slot adds the teacher's drift layer as a seeded random "
                         "process); head: the teacher's full output")
    ap.add_argument("--speed-dist-w", type=float, default=0.0,
                    help="weight of the speed-distribution term: the sorted pitch+yaw speeds of the batch "
                         "(0.17 s mean, as section 5 measures them) against the teacher's, which keeps the fast tail")
    ap.add_argument("--pos-dist-w", type=float, default=0.0,
                    help="weight of the per-axis position-distribution term (sorted offsets of the batch vs the teacher's)")
    ap.add_argument("--speed-corr-w", type=float, default=0.0,
                    help="weight of 1 - r between the network's and the teacher's speed (as above) per segment: "
                         "the fast movements at the teacher's moments, not anywhere")
    ap.add_argument("--energy-corr-w", type=float, default=0.0,
                    help="weight of 1 - r between the network's pitch+yaw speed (as above) and the speech energy "
                         "(input 64, the same 17-frame mean) per segment: section 5's speed-energy coupling")
    ap.add_argument("--lp-dist-w", type=float, default=0.0,
                    help="weight of the slow-motion distribution term: the sorted per-axis offsets of the batch "
                         "after a --lp-frames moving average against the teacher's, which keeps the held poses "
                         "(the network's time scale) where a plain MSE shrinks them towards the mean")
    ap.add_argument("--lp-frames", type=int, default=100, help="moving-average length of --lp-dist-w (frames)")
    ap.add_argument("--acf-w", type=float, default=0.0,
                    help="weight of the time-scale term: per segment, the normalised autocorrelation of pitch and "
                         "yaw (0.17 s mean, centred, as section 5's 1/e time is measured) at lags of 0.1-0.9 s "
                         "against the teacher's, squared error; it asks for the target's time scale, not its phase")
    ap.add_argument("--select", choices=["mse", "loss", "t1e", "s5"], default="mse",
                    help="keep the epoch with the lowest held-out MSE, or the lowest held-out training loss, or "
                         "(t1e) the lowest held-out MSE among the epochs whose median 1/e time on the held-out "
                         "talking turns is at least --min-t1e and whose speed-energy r is above 0.1 (section 5's "
                         "ranges with a margin), the lowest MSE if none is; or (s5) the most held-out tracks "
                         "inside every section-5 check of the realism test on their talking turns, then the "
                         "lowest held-out MSE")
    ap.add_argument("--min-t1e", type=float, default=0.35)
    ap.add_argument("--epoch-out", default="", help="also write every epoch's export to PREFIX_epN.json")
    ap.add_argument("--keep-init", action="store_true",
                    help="with --init: the starting model is epoch 0 and is kept unless an epoch beats it")
    ap.add_argument("--word-cues", action="store_true",
                    help="keep inputs 68..70 (word onset, sentence position, speaking rate); by default "
                         "they are zeroed so the model is trained for audio-only input, the pipeline's case "
                         "without a transcript")
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    rng = np.random.default_rng(a.seed)
    t0 = time.time()
    train_dirs, held_dirs = common.training_split(a.dumps, a.heldout_every, a.max_train_dialogues)
    load = lambda dirs, n: [common.load(d, s, n).astype(np.float32) for d in dirs for s in ("a", "b")]  # noqa
    xtr, ytr = load(train_dirs, "rhythm"), load(train_dirs, a.target)
    xte, yte = load(held_dirs, "rhythm"), load(held_dirs, a.target)
    tte = [common.load(d, s, "turn") for d in held_dirs for s in ("a", "b")]
    if not a.word_cues:
        for x in xtr + xte:
            x[:, RI.word_onset:RI.speaking_rate + 1] = 0.0
    allx = np.concatenate(xtr)
    mean, std = allx.mean(0), allx.std(0)
    std[std < 1e-6] = 1.0
    del allx
    ally = np.degrees(np.concatenate(ytr))
    ymean, ystd = ally.mean(0), ally.std(0)
    del ally
    xtr_n = [torch.from_numpy((x - mean) / std) for x in xtr]
    ytr_d = [torch.from_numpy(np.degrees(y).astype(np.float32)) for y in ytr]
    segs = [(i, s) for i, x in enumerate(xtr) for s in common.segments(len(x), SEG, HOP)]
    model = RhythmNet()
    if a.init:
        model, mean, std = load_export(a.init)
        model.train()
        with torch.no_grad():  # the export is in radians; training is in degrees
            model.head.weight.mul_(180 / math.pi)
            model.head.bias.mul_(180 / math.pi)
        xtr_n = [torch.from_numpy((x - mean) / std) for x in xtr]
    opt = torch.optim.Adam(model.parameters(), lr=a.lr)
    ym, ys = torch.tensor(ymean, dtype=torch.float32), torch.tensor(ystd, dtype=torch.float32)

    def loss_fn(p, y, energy=None):
        w = 1.0 + ALPHA * (y - ym).abs() / ys
        lp = (w * (p - y) ** 2).mean()
        dv_p, dv_y = (p[:, 1:] - p[:, :-1]) * 100.0, (y[:, 1:] - y[:, :-1]) * 100.0
        wv = 1.0 + ALPHA * dv_y.abs() / (dv_y.abs().mean() + 1e-6)
        lv = (wv * (dv_p - dv_y) ** 2).mean()
        total = lp + VEL_W * lv
        if a.speed_dist_w > 0 or a.speed_corr_w > 0:
            sp, sy = smooth_speed(p), smooth_speed(y)
        if a.speed_dist_w > 0:
            total = total + a.speed_dist_w * ((torch.sort(sp.reshape(-1))[0] - torch.sort(sy.reshape(-1))[0]) ** 2).mean()
        if a.speed_corr_w > 0:
            sp, sy = sp - sp.mean(1, keepdim=True), sy - sy.mean(1, keepdim=True)
            r = (sp * sy).sum(1) / torch.sqrt((sp ** 2).sum(1) * (sy ** 2).sum(1) + 1e-6)
            total = total + a.speed_corr_w * (1.0 - r).mean()
        if a.energy_corr_w > 0 and energy is not None:
            sp = smooth_speed(p)
            e = nn.functional.avg_pool1d(energy[:, None, :], 17, 1)[:, 0]
            e = 0.5 * (e[:, 7:] + e[:, :-7])  # centred like the speed's 7-frame difference
            sp, e = sp - sp.mean(1, keepdim=True), e - e.mean(1, keepdim=True)
            r = (sp * e).sum(1) / torch.sqrt((sp ** 2).sum(1) * (e ** 2).sum(1) + 1e-6)
            total = total + a.energy_corr_w * (1.0 - r).mean()
        if a.pos_dist_w > 0:
            qp, qy = torch.sort(p.reshape(-1, 3), 0)[0], torch.sort(y.reshape(-1, 3), 0)[0]
            total = total + a.pos_dist_w * ((qp - qy) ** 2).mean()
        if a.acf_w > 0:
            total = total + a.acf_w * ((acf(p) - acf(y)) ** 2).mean()
        if a.lp_dist_w > 0:
            slow = lambda z: nn.functional.avg_pool1d(z.transpose(1, 2), a.lp_frames, 1).transpose(1, 2).reshape(-1, 3)  # noqa: E731
            qp, qy = torch.sort(slow(p), 0)[0], torch.sort(slow(y), 0)[0]
            total = total + a.lp_dist_w * ((qp - qy) ** 2).mean()
        return total, lp, lv

    acf_lags = (10, 20, 30, 45, 60, 90)

    def smooth_pitch_yaw(z):
        """Pitch and yaw [B, 2, T-16] of z [B, T, 3] after a 17-frame mean (0.17 s, as section 5
        smooths before measuring)."""
        return nn.functional.avg_pool1d(z[:, :, :2].transpose(1, 2), 17, 1)

    def acf(z):
        """Normalised autocorrelation [B, 2, lags] of smooth_pitch_yaw(z), centred per segment."""
        zs = smooth_pitch_yaw(z)
        zs = zs - zs.mean(2, keepdim=True)
        e0 = (zs * zs).sum(2) + 1e-3
        return torch.stack([(zs[:, :, k:] * zs[:, :, :-k]).sum(2) / e0 for k in acf_lags], 2)

    def smooth_speed(z):
        """Pitch+yaw speed (deg/s) of smooth_pitch_yaw(z), central difference over 7 frames."""
        zs = smooth_pitch_yaw(z)
        v = (zs[:, :, 7:] - zs[:, :, :-7]) * (100.0 / 7.0)
        return torch.sqrt(v[:, 0] ** 2 + v[:, 1] ** 2 + 1e-6)

    def evaluate():
        model.eval()
        out = [(np.radians(predict(model, x, mean, std)), y) for x, y in zip(xte, yte)]
        # The held-out training loss (400-frame segments, as trained) and the section-5 statistics
        # on the agents' own turns of >= 5 s (common.talking_stats, as tests/models/test_realism.cpp).
        hl, hn, talk = 0.0, 0, []
        with torch.no_grad():
            for (p, y), x, turn in zip(out, xte, tte):
                for s in common.segments(len(p), SEG, SEG):
                    pp = torch.from_numpy(np.degrees(p[s:s + SEG]).astype(np.float32))[None]
                    yy = torch.from_numpy(np.degrees(y[s:s + SEG]).astype(np.float32))[None]
                    hl += float(loss_fn(pp, yy)[0])
                    hn += 1
                t = common.talking_stats(p, x[:, RI.energy_db], turn)
                if t:
                    talk.append(t)
        s5 = sum(all(common.section5_pass(t)) for t in talk)
        model.train()
        tmed = {k: round(float(np.median([t[k] for t in talk])), 3) for k in ("p50", "p90", "p99", "t1e", "r")}
        tmed["sd"] = [round(float(np.median([t["sd"][q] for t in talk])), 3) for q in range(3)]
        pred = np.concatenate([p for p, _ in out])
        true = np.concatenate([y for _, y in out])
        mse = float(np.mean((np.degrees(pred) - np.degrees(true)) ** 2))
        base = float(np.mean((np.degrees(true) - ymean) ** 2))
        # Speed vs energy coupling of the prediction (held-out, per track, mean r at best lag).
        rs, lags = [], []
        for (p, _), x in zip(out, xte):
            idx = (np.arange(int(len(p) * 30 / 100)) * 100 / 30).astype(int)
            z = np.degrees(p[idx])
            k = np.ones(5) / 5
            zs = np.stack([np.convolve(z[:, q], k, mode="same") for q in range(2)], 1)
            v = np.gradient(zs, 1 / 30, axis=0)
            sp = np.hypot(v[:, 0], v[:, 1])
            e = x[idx, RI.energy_db]
            best, bl = -2, 0
            for lag in range(-15, 16):
                if lag >= 0:
                    a_, b_ = sp[:len(sp) - lag], e[lag:]
                else:
                    a_, b_ = sp[-lag:], e[:lag]
                r = float(np.corrcoef(a_, b_)[0, 1])
                if r > best:
                    best, bl = r, lag / 30
            rs.append(best)
            lags.append(bl)
        return {"mse_deg2": round(mse, 4), "mse_static_mean_deg2": round(base, 4), "pred": stats(pred),
                "teacher": stats(true), "heldout_loss": round(hl / max(hn, 1), 4), "talking_turns": tmed,
                "speed_energy_r": round(float(np.median(rs)), 3),
                "speed_energy_lag_s": round(float(np.median(lags)), 3), "s5_tracks": s5}

    def select_key(m):
        if a.select == "loss":
            return (m["heldout_loss"],)
        if a.select == "s5":
            return (-m["s5_tracks"], m["mse_deg2"])
        if a.select == "t1e":
            t = m["talking_turns"]
            return (0 if t["t1e"] >= a.min_t1e and t["r"] > 0.1 else 1, m["mse_deg2"])
        return (m["mse_deg2"],)

    def write_export(state, path):
        """The state (degrees) exported in radians in torch's bidirectional layout; its sha256."""
        net = RhythmNet()
        net.load_state_dict(state)
        with torch.no_grad():  # degrees -> radians in the last layer
            net.head.weight.mul_(math.pi / 180)
            net.head.bias.mul_(math.pi / 180)
        return common.state_dict_json(ExportNet(net), path, {"input_mean": mean.tolist(), "input_std": std.tolist(), "arch": ARCH})

    history, best, best_state = [], None, None
    if a.init and a.keep_init:  # the starting model is epoch 0: an epoch must beat it to be kept
        m = evaluate()
        m.update({"epoch": 0, "train_loss": None, "minutes": round((time.time() - t0) / 60, 2)})
        history.append(m)
        print(json.dumps(m), flush=True)
        best, best_state = m, {k: v.clone() for k, v in model.state_dict().items()}
    for ep in range(a.epochs):
        order = rng.permutation(len(segs))
        tot, nb = 0.0, 0
        for b in range(0, len(order), a.batch):
            idx = order[b:b + a.batch]
            xb = torch.stack([xtr_n[segs[j][0]][segs[j][1]:segs[j][1] + SEG] for j in idx])
            yb = torch.stack([ytr_d[segs[j][0]][segs[j][1]:segs[j][1] + SEG] for j in idx])
            xb = common.augment_audio(xb, RI.word_onset, a.audio_noise, a.audio_offset)  # the audio inputs
            opt.zero_grad()
            loss, _, _ = loss_fn(model(xb), yb, xb[:, :, RI.energy_db])
            loss.backward()
            nn.utils.clip_grad_norm_(model.parameters(), 1.0)
            opt.step()
            tot += float(loss)
            nb += 1
            if (time.time() - t0) / 60 > a.budget_min:
                break
        m = evaluate()
        m.update({"epoch": ep + 1, "train_loss": round(tot / max(nb, 1), 4), "minutes": round((time.time() - t0) / 60, 2)})
        history.append(m)
        print(json.dumps(m), flush=True)
        if best is None or select_key(m) < select_key(best):
            best, best_state = m, {k: v.clone() for k, v in model.state_dict().items()}
        if a.epoch_out:
            write_export(model.state_dict(), f"{a.epoch_out}_ep{ep + 1}.json")
        if (time.time() - t0) / 60 > a.budget_min:
            print("time budget reached", flush=True)
            break
    sha = write_export(best_state, a.out_json)
    summary = {"heldout": best, "train_dialogues": len(train_dirs), "heldout_dialogues": len(held_dirs),
               "train_hours_agent_tracks": round(sum(len(x) for x in xtr) / 360000, 3),
               "segment_frames": SEG, "hop_frames": HOP, "word_cues": bool(a.word_cues), "target": a.target, "epochs_run": len(history), "seed": a.seed,
               "wall_minutes": round((time.time() - t0) / 60, 2), "torch": torch.__version__,
               "init": os.path.basename(a.init) if a.init else None,
               "loss": {"alpha": ALPHA, "vel_w": VEL_W, "speed_dist_w": a.speed_dist_w, "speed_corr_w": a.speed_corr_w, "pos_dist_w": a.pos_dist_w,
                        "lp_dist_w": a.lp_dist_w, "lp_frames": a.lp_frames, "acf_w": a.acf_w, "energy_corr_w": a.energy_corr_w, "audio_noise": a.audio_noise, "audio_offset": a.audio_offset, "select": a.select, "min_t1e": a.min_t1e, "keep_init": a.keep_init, "lr": a.lr}}
    with open(a.metrics, "w") as fh:
        json.dump(dict(summary, history=history, source_sha256=sha), fh, indent=1)
    with open(a.metrics.replace(".json", ".summary.json"), "w") as fh:
        json.dump(summary, fh, indent=1)
    print(json.dumps(best))


if __name__ == "__main__":
    main()
