#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Makes the PyTorch 1.13 parity references for the net runtime (tests/data/net/*.json).

Run from the repository root with Debian's python3 (python3-torch):
    /usr/bin/python3 models/reference/make_references.py [--shared PATH_TO_lstm_ref_h64.json]

Every file holds {"generator", "arch", "state_dict", "input" [T][In], "output" [T][Out],
"tolerance", ...}; the state_dict is also the source the generated headers
models/s3gaze/models/test_*.hpp are made from (models/reference/regen_headers.sh).
Numbers are written as the shortest decimal that round-trips the float32 value.

References:
  lstm_h64.json     the shared torch reference (LSTM(65,64) -> Linear(64,1) -> sigmoid, 500
                    frames), re-encoded: state_dict, input, hidden, output (no recomputation).
  gru.json          nn.GRU(16, 24), 600 frames; output = hidden sequence.
  stack2.json       nn.LSTM(12, 20, num_layers=2) -> Linear(20, 2) -> tanh, 600 frames, with an
                    input normalisation (input_mean/input_std; torch runs on (x - mean) / std).
  bilstm.json       nn.LSTM(10, 12, bidirectional=True), 600 frames: "output" (full sequence) and
                    "output_stream" (lookahead 4: frame t's backward half is the reverse LSTM run
                    from a zero state over frames t+4 .. t only), frames 0..T-5; and
                    "output_stream_full": what streaming + drain/flush gives for all T frames
                    (the last 4 frames' backward context is cut at the sequence end).
  bigru.json        nn.GRU(10, 12, bidirectional=True), 600 frames, lookahead 3: "output",
                    "output_stream" (frames 0..T-4), "output_stream_full" (all T frames).
  attention.json    nn.MultiheadAttention(16, 4 heads) with the band mask of
                    net::attention<16, 10, 4, 2> (past 7, lookahead 2), 600 frames.
  rhythm.json       Bi-LSTM(8, 8) -> attention(16, window 12, 2 heads, lookahead 3) -> Linear(16, 3):
                    "output" offline; "output_stream" for bidirectional lookahead 3 (frames
                    0 .. T-1-3-3); "output_stream_full" for streaming + flush (all T frames:
                    the bidirectional tail, then attention over all T streamed frames).
  dense_acts.json   Linear(65, 37) and its identity/relu/sigmoid/tanh outputs, 500 frames.
"""
import argparse
import json
import os

import numpy as np
import torch

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "data", "net")


def f32(a):
    a = np.asarray(a, dtype=np.float32)
    if a.ndim == 0:
        return float(np.format_float_positional(a, unique=True))
    return [f32(x) for x in a]


def sd_json(mods):
    out = {}
    for prefix, m in mods.items():
        for k, v in m.state_dict().items():
            out[f"{prefix}.{k}"] = f32(v.detach().numpy())
    return out


def write(name, d):
    path = os.path.join(OUT, name)
    with open(path, "w") as f:
        json.dump(d, f, separators=(",", ":"))
        f.write("\n")
    print(f"wrote {path} ({os.path.getsize(path)} bytes)")


def gen_meta(seed):
    return f"torch {torch.__version__}, torch.manual_seed({seed}), default init, randn inputs"


def band_mask(T, past, ahead):
    t = torch.arange(T).unsqueeze(1)
    s = torch.arange(T).unsqueeze(0)
    allowed = (s >= t - past) & (s <= t + ahead)
    return ~allowed  # True = not allowed (torch bool attn_mask convention)


def reverse_windowed(bi, x, L, full=False):
    """Backward half of a bidirectional LSTM/GRU with a lookahead of L frames (streaming): frame
    t's backward state runs from zero over frames min(t + L, T - 1) .. t. full=False: frames
    0 .. T-1-L only (what step() emits); full=True: all T frames (step() + drain())."""
    H = bi.hidden_size
    cls = torch.nn.LSTM if isinstance(bi, torch.nn.LSTM) else torch.nn.GRU
    rev = cls(bi.input_size, H, batch_first=True)
    with torch.no_grad():
        rev.weight_ih_l0.copy_(bi.weight_ih_l0_reverse)
        rev.weight_hh_l0.copy_(bi.weight_hh_l0_reverse)
        rev.bias_ih_l0.copy_(bi.bias_ih_l0_reverse)
        rev.bias_hh_l0.copy_(bi.bias_hh_l0_reverse)
    T = x.shape[1]
    outs = []
    with torch.no_grad():
        for t in range(T if full else T - L):
            seg = torch.flip(x[:, t:min(t + L + 1, T), :], dims=[1])
            y, _ = rev(seg)
            outs.append(y[0, -1])
    return torch.stack(outs)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--shared", required=True,
                    help="the shared LSTM reference lstm_ref_h64.json (the project's reference data, outside the repository)")
    a = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    torch.set_num_threads(1)

    # ---- the shared LSTM reference, re-encoded
    with open(a.shared) as f:
        ref = json.load(f)
    write("lstm_h64.json", {
        "generator": ref["generator"] + " (re-encoded from lstm_ref_h64.json by make_references.py)",
        "arch": "lstm:lstm(65,64) | dense:dense(64,1,sigmoid)",
        "state_dict": {k: f32(v) for k, v in ref["state_dict"].items()},
        "input": f32(ref["input"]), "hidden": f32(ref["hidden"]),
        "output": [[v] for v in f32(ref["output"])], "tolerance": 1e-5})

    # ---- GRU
    torch.manual_seed(41)
    gru = torch.nn.GRU(16, 24, batch_first=True)
    x = torch.randn(1, 600, 16, generator=torch.Generator().manual_seed(42))
    with torch.no_grad():
        y, _ = gru(x)
    write("gru.json", {"generator": gen_meta(41), "arch": "gru:gru(16,24)",
                       "state_dict": sd_json({"gru": gru}), "input": f32(x[0]), "output": f32(y[0]),
                       "tolerance": 1e-5})

    # ---- 2-layer LSTM + dense(tanh) with input normalisation
    torch.manual_seed(51)
    rnn = torch.nn.LSTM(12, 20, num_layers=2, batch_first=True)
    head = torch.nn.Linear(20, 2)
    g = torch.Generator().manual_seed(52)
    mean = torch.randn(12, generator=g) * 3.0
    std = torch.rand(12, generator=g) * 2.0 + 0.5
    x = torch.randn(1, 600, 12, generator=g) * std + mean
    with torch.no_grad():
        h, _ = rnn((x - mean) / std)
        y = torch.tanh(head(h))
    write("stack2.json", {"generator": gen_meta(51),
                          "arch": "rnn:lstm(12,20) | rnn:lstm(20,20,l=1) | head:dense(20,2,tanh)",
                          "state_dict": sd_json({"rnn": rnn, "head": head}),
                          "input_mean": f32(mean), "input_std": f32(std),
                          "input": f32(x[0]), "output": f32(y[0]), "tolerance": 1e-5})

    # ---- bidirectional LSTM, offline and streaming (lookahead 4)
    torch.manual_seed(61)
    bi = torch.nn.LSTM(10, 12, batch_first=True, bidirectional=True)
    x = torch.randn(1, 600, 10, generator=torch.Generator().manual_seed(62))
    L = 4
    with torch.no_grad():
        y, _ = bi(x)
    hb = reverse_windowed(bi, x, L)
    ys = torch.cat([y[0, :600 - L, :12], hb], dim=1)
    ysf = torch.cat([y[0, :, :12], reverse_windowed(bi, x, L, full=True)], dim=1)
    write("bilstm.json", {"generator": gen_meta(61), "arch": f"rnn:bilstm(10,12,lookahead={L})",
                          "lookahead": L, "state_dict": sd_json({"rnn": bi}), "input": f32(x[0]),
                          "output": f32(y[0]), "output_stream": f32(ys),
                          "output_stream_full": f32(ysf), "tolerance": 1e-5})

    # ---- bidirectional GRU, offline and streaming (lookahead 3)
    torch.manual_seed(101)
    bg = torch.nn.GRU(10, 12, batch_first=True, bidirectional=True)
    x = torch.randn(1, 600, 10, generator=torch.Generator().manual_seed(102))
    L = 3
    with torch.no_grad():
        y, _ = bg(x)
    ys = torch.cat([y[0, :600 - L, :12], reverse_windowed(bg, x, L)], dim=1)
    ysf = torch.cat([y[0, :, :12], reverse_windowed(bg, x, L, full=True)], dim=1)
    write("bigru.json", {"generator": gen_meta(101), "arch": f"rnn:bigru(10,12,lookahead={L})",
                         "lookahead": L, "state_dict": sd_json({"rnn": bg}), "input": f32(x[0]),
                         "output": f32(y[0]), "output_stream": f32(ys),
                         "output_stream_full": f32(ysf), "tolerance": 1e-5})

    # ---- attention alone: net::attention<16, 10, 4, 2>
    torch.manual_seed(71)
    D, W, NH, A = 16, 10, 4, 2
    mha = torch.nn.MultiheadAttention(D, NH, batch_first=True)
    x = torch.randn(1, 600, D, generator=torch.Generator().manual_seed(72))
    with torch.no_grad():
        y, _ = mha(x, x, x, attn_mask=band_mask(600, W - 1 - A, A), need_weights=False)
    write("attention.json", {"generator": gen_meta(71),
                             "arch": f"attn:attention({D},{W},heads={NH},lookahead={A})",
                             "state_dict": sd_json({"attn": mha}), "input": f32(x[0]),
                             "output": f32(y[0]), "tolerance": 1e-5})

    # ---- rhythmic-head shaped model: Bi-LSTM -> attention -> linear
    torch.manual_seed(81)
    Lb, D, W, NH, A = 3, 16, 12, 2, 3
    bi = torch.nn.LSTM(8, 8, batch_first=True, bidirectional=True)
    mha = torch.nn.MultiheadAttention(D, NH, batch_first=True)
    head = torch.nn.Linear(D, 3)
    T = 600
    x = torch.randn(1, T, 8, generator=torch.Generator().manual_seed(82))
    with torch.no_grad():
        z, _ = bi(x)
        a_, _ = mha(z, z, z, attn_mask=band_mask(T, W - 1 - A, A), need_weights=False)
        y = head(a_)
        # streaming: bidirectional outputs with truncated backward context, then the same
        # attention over them (valid while the attention window stays inside those frames)
        hb = reverse_windowed(bi, x, Lb)
        zs = torch.cat([z[0, :T - Lb, :8], hb], dim=1).unsqueeze(0)
        Ts = T - Lb
        a_s, _ = mha(zs, zs, zs, attn_mask=band_mask(Ts, W - 1 - A, A), need_weights=False)
        ys = head(a_s)[0, :Ts - A]
        # streaming + flush: all T bidirectional frames (tail cut at the end), attention over
        # all of them (windows cut at the end as offline)
        zf = torch.cat([z[0, :, :8], reverse_windowed(bi, x, Lb, full=True)], dim=1).unsqueeze(0)
        a_f, _ = mha(zf, zf, zf, attn_mask=band_mask(T, W - 1 - A, A), need_weights=False)
        ysf = head(a_f)[0]
    write("rhythm.json", {"generator": gen_meta(81),
                          "arch": f"rnn:bilstm(8,8,lookahead={Lb}) | attn:attention({D},{W},heads={NH},lookahead={A}) | head:dense({D},3)",
                          "state_dict": sd_json({"rnn": bi, "attn": mha, "head": head}),
                          "input": f32(x[0]), "output": f32(y[0]), "output_stream": f32(ys),
                          "output_stream_full": f32(ysf), "tolerance": 1e-5})

    # ---- dense + activations (65 -> 37: not a multiple of any vector width)
    torch.manual_seed(91)
    lin = torch.nn.Linear(65, 37)
    x = torch.randn(1, 500, 65, generator=torch.Generator().manual_seed(92)) * 2.0
    with torch.no_grad():
        z = lin(x)[0]
    write("dense_acts.json", {"generator": gen_meta(91), "arch": "dense:dense(65,37,ACT)",
                              "state_dict": sd_json({"dense": lin}), "input": f32(x[0]),
                              "output_identity": f32(z), "output_relu": f32(torch.relu(z)),
                              "output_sigmoid": f32(torch.sigmoid(z)),
                              "output_tanh": f32(torch.tanh(z)), "tolerance": 1e-5})


if __name__ == "__main__":
    main()
