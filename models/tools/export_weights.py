#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Turn a PyTorch state_dict into an s3gaze weight header (alignas(64) static constexpr tables).

Run with Debian's python3 (numpy needed; torch only for .pt sources):
  /usr/bin/python3 models/tools/export_weights.py --state-dict X.json --arch "ARCH" \\
      --name NAME --out models/s3gaze/models/NAME.hpp [--storage fp32|fp16|bf16] \\
      [--input-mean M --input-std S | --norm NORM.json] [--metrics METRICS.json] [--recipe TEXT]

Source (--state-dict): a .pt file (torch.save of a state_dict or of a module), or JSON: either
{"state_dict": {key: nested lists}, ...} or {key: nested lists}. If the JSON also has top-level
"input_mean" and "input_std" arrays they are used as the input normalisation unless
--input-mean/--input-std/--norm are given.

ARCH syntax: layers in data-flow order, separated by "|" or "->":
    [PREFIX:]TYPE(ARGS)
PREFIX is the state_dict key prefix of the module (e.g. "lstm" for "lstm.weight_ih_l0"; may
contain dots; empty = no prefix). TYPE and ARGS:
    lstm(IN, HIDDEN[, l=K])                     keys PREFIX.weight_ih_lK, weight_hh_lK, bias_ih_lK, bias_hh_lK
    gru(IN, HIDDEN[, l=K])                      same keys, gates r,z,n
    bilstm(IN, HIDDEN[, l=K][, lookahead=L])    also the *_lK_reverse keys; output 2*HIDDEN;
    bigru(IN, HIDDEN[, l=K][, lookahead=L])     L = streaming lookahead (frames, C++ only)
    dense(IN, OUT[, ACT])                       keys PREFIX.weight [OUT][IN], PREFIX.bias;
                                                ACT = identity (default) | sigmoid | tanh | relu
    attention(DIM, WINDOW[, heads=N][, lookahead=A])
                                                torch.nn.MultiheadAttention keys PREFIX.in_proj_weight,
                                                in_proj_bias, out_proj.weight, out_proj.bias
A 2-layer torch LSTM (num_layers=2) is "rnn:lstm(65,64) | rnn:lstm(64,64,l=1)".
Examples:
    "lstm:lstm(134,64) | head:dense(64,1,sigmoid)"
    "rnn:bilstm(65,32,lookahead=8) | attn:attention(64,32,heads=4,lookahead=8) | head:dense(64,3)"

Output: a header in namespace s3gaze::models with struct NAME: provenance strings, constexpr
sizes, the tensors in the kernel layout (column-major, gate blocks padded to 16 elements, see
include/s3gaze/net/*.hpp), k_tensors / k_tensor_sizes, optional input_mean/input_std, and
`using model = s3gaze::net::basic_model<...>` for the architecture. The output is a pure
function of the inputs (no timestamps, no absolute paths), so a test can re-run it and diff.
"""
import argparse
import hashlib
import json
import os
import re
import sys

import numpy as np

PAD = 16
ACTS = ("identity", "sigmoid", "tanh", "relu")


def pad_to(n):
    return (n + PAD - 1) // PAD * PAD


class ArchError(ValueError):
    pass


def parse_arch(text):
    """Parses the --arch string into a list of layer dicts."""
    parts = [p.strip() for p in re.split(r"\||->", text) if p.strip()]
    if not parts:
        raise ArchError("empty --arch")
    layers = []
    for p in parts:
        m = re.fullmatch(r"(?:([\w.]*):)?\s*(\w+)\s*\(([^)]*)\)", p)
        if not m:
            raise ArchError(f"cannot parse layer '{p}' (expected [PREFIX:]TYPE(ARGS))")
        prefix, kind, args = m.group(1) or "", m.group(2).lower(), m.group(3)
        pos, kw = [], {}
        for a in [a.strip() for a in args.split(",") if a.strip()]:
            if "=" in a:
                k, v = [s.strip() for s in a.split("=", 1)]
                kw[k] = v
            else:
                pos.append(a)
        L = {"prefix": prefix, "kind": kind}
        try:
            if kind in ("lstm", "gru", "bilstm", "bigru"):
                if len(pos) != 2:
                    raise ArchError(f"{kind} needs (IN, HIDDEN): '{p}'")
                L["in"], L["hidden"] = int(pos[0]), int(pos[1])
                L["l"] = int(kw.pop("l", 0))
                L["lookahead"] = int(kw.pop("lookahead", 0))
                if kind in ("lstm", "gru") and L["lookahead"]:
                    raise ArchError(f"lookahead only applies to bidirectional layers: '{p}'")
                L["out"] = L["hidden"] * (2 if kind.startswith("bi") else 1)
            elif kind == "dense":
                if len(pos) not in (2, 3):
                    raise ArchError(f"dense needs (IN, OUT[, ACT]): '{p}'")
                L["in"], L["out"] = int(pos[0]), int(pos[1])
                L["act"] = pos[2].lower() if len(pos) == 3 else kw.pop("act", "identity")
                if L["act"] not in ACTS:
                    raise ArchError(f"unknown activation '{L['act']}' (one of {', '.join(ACTS)})")
            elif kind == "attention":
                if len(pos) != 2:
                    raise ArchError(f"attention needs (DIM, WINDOW): '{p}'")
                L["in"] = L["out"] = int(pos[0])
                L["window"] = int(pos[1])
                L["heads"] = int(kw.pop("heads", 1))
                L["lookahead"] = int(kw.pop("lookahead", 0))
                if L["in"] % L["heads"]:
                    raise ArchError(f"DIM must be a multiple of heads: '{p}'")
                if L["window"] <= L["lookahead"]:
                    raise ArchError(f"WINDOW must exceed lookahead: '{p}'")
            else:
                raise ArchError(f"unknown layer type '{kind}' in '{p}'")
        except ValueError as e:
            if isinstance(e, ArchError):
                raise
            raise ArchError(f"bad number in '{p}': {e}")
        if kw:
            raise ArchError(f"unknown option(s) {sorted(kw)} in '{p}'")
        layers.append(L)
    for a, b in zip(layers, layers[1:]):
        if a["out"] != b["in"]:
            raise ArchError(f"widths do not chain: {a['kind']} outputs {a['out']}, "
                            f"{b['kind']} takes {b['in']}")
    return layers


def key(L, name):
    return f"{L['prefix']}.{name}" if L["prefix"] else name


def get(sd, L, name, shape):
    k = key(L, name)
    if k not in sd:
        raise KeyError(f"state_dict has no key '{k}' (layer {L['kind']}); keys: {sorted(sd)[:12]}...")
    a = np.asarray(sd[k], dtype=np.float32)
    if tuple(a.shape) != tuple(shape):
        raise ValueError(f"'{k}' has shape {list(a.shape)}, arch expects {list(shape)}")
    return a


def colmajor(w, gates, h):
    """w: [gates*h][n] torch layout -> [n][gates][pad(h)] flattened."""
    n = w.shape[1]
    hp = pad_to(h)
    out = np.zeros((n, gates, hp), dtype=np.float32)
    for g in range(gates):
        out[:, g, :h] = w[g * h:(g + 1) * h, :].T
    return out.reshape(-1)


def gatevec(b, gates, h):
    hp = pad_to(h)
    out = np.zeros((gates, hp), dtype=np.float32)
    for g in range(gates):
        out[g, :h] = b[g * h:(g + 1) * h]
    return out.reshape(-1)


def pack_rnn(sd, L, suffix, cell):
    """Returns [(name, array, is_matrix)] for one direction of an LSTM/GRU."""
    n_in, h = L["in"], L["hidden"]
    gates = 4 if cell == "lstm" else 3
    l = L["l"]
    w_ih = get(sd, L, f"weight_ih_l{l}{suffix}", (gates * h, n_in))
    w_hh = get(sd, L, f"weight_hh_l{l}{suffix}", (gates * h, h))
    b_ih = get(sd, L, f"bias_ih_l{l}{suffix}", (gates * h,))
    b_hh = get(sd, L, f"bias_hh_l{l}{suffix}", (gates * h,))
    if cell == "lstm":
        b = gatevec(b_ih + b_hh, 4, h)
        return [("w_x", colmajor(w_ih, 4, h), True), ("w_h", colmajor(w_hh, 4, h), True),
                ("b", b, False)]
    bx = np.concatenate([b_ih[:2 * h] + b_hh[:2 * h], b_ih[2 * h:]])
    bhn = np.zeros(pad_to(h), dtype=np.float32)
    bhn[:h] = b_hh[2 * h:]
    return [("w_x", colmajor(w_ih, 3, h), True), ("w_h", colmajor(w_hh, 3, h), True),
            ("b_x", gatevec(bx, 3, h), False), ("b_hn", bhn, False)]


def pack_layer(sd, L):
    k = L["kind"]
    if k in ("lstm", "gru"):
        return pack_rnn(sd, L, "", k)
    if k in ("bilstm", "bigru"):
        cell = k[2:]
        f = [("fwd_" + n, a, m) for n, a, m in pack_rnn(sd, L, "", cell)]
        r = [("bwd_" + n, a, m) for n, a, m in pack_rnn(sd, L, "_reverse", cell)]
        return f + r
    if k == "dense":
        w = get(sd, L, "weight", (L["out"], L["in"]))
        b = get(sd, L, "bias", (L["out"],))
        return [("w", colmajor(w, 1, L["out"]), True), ("b", gatevec(b, 1, L["out"]), False)]
    if k == "attention":
        d = L["in"]
        w = get(sd, L, "in_proj_weight", (3 * d, d))
        b = get(sd, L, "in_proj_bias", (3 * d,))
        wo = get(sd, L, "out_proj.weight", (d, d))
        bo = get(sd, L, "out_proj.bias", (d,))
        return [("w_qkv", colmajor(w, 3, d), True), ("b_qkv", gatevec(b, 3, d), False),
                ("w_o", colmajor(wo, 1, d), True), ("b_o", gatevec(bo, 1, d), False)]
    raise ArchError(k)


def cpp_type(L):
    k = L["kind"]
    if k == "lstm":
        return f"net::lstm<{L['in']}, {L['hidden']}>"
    if k == "gru":
        return f"net::gru<{L['in']}, {L['hidden']}>"
    if k in ("bilstm", "bigru"):
        return f"net::bidirectional<net::{k[2:]}<{L['in']}, {L['hidden']}>, {L['lookahead']}>"
    if k == "dense":
        return f"net::dense<{L['in']}, {L['out']}, net::{L['act']}>"
    return f"net::attention<{L['in']}, {L['window']}, {L['heads']}, {L['lookahead']}>"


def to_bf16(a):
    u = a.astype(np.float32).view(np.uint32).astype(np.uint64)
    nan = (u & 0x7FFFFFFF) > 0x7F800000
    r = ((u + 0x7FFF + ((u >> 16) & 1)) >> 16).astype(np.uint16)
    r[nan] = ((u[nan] >> 16) | 0x40).astype(np.uint16)
    return r


def to_fp16(a):
    return a.astype(np.float32).astype(np.float16).view(np.uint16)


def fmt_float(v):
    v = np.float32(v)
    if v == 0:
        return "0.0f"
    a = np.format_float_positional(v, unique=True, trim="0")
    b = np.format_float_scientific(v, unique=True, trim="0")
    s = a if len(a) <= len(b) else b
    return s + "f"


def emit_array(lines, ctype, name, values, fmt, per_line=16):
    lines.append(f"  alignas(64) static constexpr {ctype} {name}[{len(values)}] = {{")
    for i in range(0, len(values), per_line):
        lines.append("      " + ", ".join(fmt(v) for v in values[i:i + per_line]) + ",")
    lines.append("  };")


def load_list_arg(v, names):
    """A comma-separated list, or a JSON file holding a list or an object with one of `names`."""
    if os.path.exists(v):
        with open(v) as f:
            d = json.load(f)
        if isinstance(d, dict):
            for n in names:
                if n in d:
                    return np.asarray(d[n], dtype=np.float32)
            raise ValueError(f"{v}: none of the keys {names}")
        return np.asarray(d, dtype=np.float32)
    return np.asarray([float(x) for x in v.split(",")], dtype=np.float32)


def load_state_dict(path):
    if path.endswith(".pt") or path.endswith(".pth"):
        import torch  # optional dependency
        obj = torch.load(path, map_location="cpu")
        if hasattr(obj, "state_dict"):
            obj = obj.state_dict()
        if isinstance(obj, dict) and "state_dict" in obj:
            obj = obj["state_dict"]
        return {k: v.detach().cpu().numpy() for k, v in obj.items()}, {}
    with open(path) as f:
        d = json.load(f)
    sd = d.get("state_dict", d) if isinstance(d, dict) else None
    if not isinstance(sd, dict):
        raise ValueError(f"{path}: expected a JSON object (a state_dict or {{\"state_dict\": ...}})")
    return sd, d


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--state-dict", required=True, help="source .json or .pt")
    ap.add_argument("--arch", required=True, help="architecture string (syntax above)")
    ap.add_argument("--name", required=True, help="C++ struct name (identifier)")
    ap.add_argument("--out", required=True, help="output header path")
    ap.add_argument("--storage", default="fp32", choices=["fp32", "fp16", "bf16"])
    ap.add_argument("--input-mean", help="comma list or JSON file (list or {input_mean|mean: [...]})")
    ap.add_argument("--input-std", help="comma list or JSON file (list or {input_std|std: [...]})")
    ap.add_argument("--norm", help="JSON file with input_mean and input_std")
    ap.add_argument("--metrics", help="JSON file with training/eval metrics (embedded verbatim, keys sorted)")
    ap.add_argument("--recipe", default="", help="how the weights were made (free text, e.g. models/recipes/x.md)")
    a = ap.parse_args(argv)

    if not re.fullmatch(r"[A-Za-z_]\w*", a.name):
        ap.error(f"--name '{a.name}' is not a C++ identifier")
    try:
        layers = parse_arch(a.arch)
    except ArchError as e:
        ap.error(str(e))
    with open(a.state_dict, "rb") as f:
        sha = hashlib.sha256(f.read()).hexdigest()
    sd, doc = load_state_dict(a.state_dict)

    mean = std = None
    if a.norm:
        mean = load_list_arg(a.norm, ["input_mean", "mean"])
        std = load_list_arg(a.norm, ["input_std", "std"])
    if a.input_mean or a.input_std:
        if not (a.input_mean and a.input_std):
            ap.error("--input-mean and --input-std go together")
        mean = load_list_arg(a.input_mean, ["input_mean", "mean"])
        std = load_list_arg(a.input_std, ["input_std", "std"])
    if mean is None and isinstance(doc, dict) and "input_mean" in doc and "input_std" in doc:
        mean = np.asarray(doc["input_mean"], dtype=np.float32)
        std = np.asarray(doc["input_std"], dtype=np.float32)
    n_in, n_out = layers[0]["in"], layers[-1]["out"]
    if mean is not None:
        if mean.shape != (n_in,) or std.shape != (n_in,):
            ap.error(f"input_mean/input_std must have {n_in} values (got {mean.shape}, {std.shape})")
        if np.any(std <= 0) or not np.all(np.isfinite(std)):
            ap.error("input_std must be positive and finite")

    metrics = ""
    if a.metrics:
        with open(a.metrics) as f:
            metrics = json.dumps(json.load(f), sort_keys=True, separators=(",", ":"))

    tensors = []
    try:
        for i, L in enumerate(layers):
            for n, arr, is_m in pack_layer(sd, L):
                tensors.append((f"l{i}_{n}", arr, is_m))
    except (KeyError, ValueError) as e:
        print(f"export_weights.py: {a.state_dict}: {e.args[0] if e.args else e}", file=sys.stderr)
        return 2

    st = a.storage
    wtype = "float" if st == "fp32" else "std::uint16_t"
    model_t = (f"net::basic_model<net::options<net::{st}>, {n_in}, {n_out},\n"
               + ",\n".join("                                 " + cpp_type(L) for L in layers) + ">")
    cmd = (f"export_weights.py --state-dict {os.path.basename(a.state_dict)} --arch \"{a.arch}\" "
           f"--name {a.name} --storage {st}")

    def cstr(s):
        return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'

    out = []
    out.append(f"// {a.name}.hpp: generated by models/tools/export_weights.py -- do not edit.")
    out.append(f"// source: {os.path.basename(a.state_dict)} sha256 {sha}")
    out.append(f"// arch: {a.arch}")
    out.append(f"// storage: {st}; normalisation: {'yes' if mean is not None else 'no'}")
    if a.recipe:
        out.append(f"// recipe: {a.recipe}")
    if metrics:
        out.append(f"// metrics: {metrics}")
    out.append(f"// regenerate: /usr/bin/python3 models/tools/{cmd} --out <this file> ...")
    out.append("#pragma once")
    out.append("")
    out.append("#include <cstddef>")
    out.append("#include <cstdint>")
    out.append("")
    out.append("#include <s3gaze/net/net.hpp>")
    out.append("")
    out.append("namespace s3gaze::models {")
    out.append("")
    out.append(f"struct {a.name} {{")
    out.append(f"  static constexpr const char* k_name = {cstr(a.name)};")
    out.append(f"  static constexpr const char* k_arch = {cstr(a.arch)};")
    out.append(f"  static constexpr const char* k_source = {cstr(os.path.basename(a.state_dict))};")
    out.append(f"  static constexpr const char* k_source_sha256 = {cstr(sha)};")
    out.append(f"  static constexpr const char* k_recipe = {cstr(a.recipe)};")
    out.append(f"  static constexpr const char* k_metrics = {cstr(metrics)};")
    out.append(f"  using storage = net::{st};")
    out.append(f"  using model = {model_t};")
    out.append(f"  static constexpr std::size_t k_input_size = {n_in};")
    out.append(f"  static constexpr std::size_t k_output_size = {n_out};")
    out.append(f"  static constexpr bool k_has_normalization = {'true' if mean is not None else 'false'};")
    if mean is not None:
        emit_array(out, "float", "input_mean", mean, fmt_float)
        emit_array(out, "float", "input_std", std, fmt_float)
    for name, arr, is_m in tensors:
        if is_m and st != "fp32":
            bits = to_bf16(arr) if st == "bf16" else to_fp16(arr)
            emit_array(out, wtype, name, bits, lambda v: f"0x{int(v):04x}")
        else:
            emit_array(out, "float", name, arr, fmt_float)
    out.append(f"  static constexpr const void* k_tensors[{len(tensors)}] = {{")
    for name, _, _ in tensors:
        out.append(f"      {name},")
    out.append("  };")
    out.append(f"  static constexpr std::size_t k_tensor_sizes[{len(tensors)}] = {{")
    out.append("      " + ", ".join(str(len(arr)) for _, arr, _ in tensors) + ",")
    out.append("  };")
    out.append("};")
    out.append("")
    out.append("}  // namespace s3gaze::models")
    text = "\n".join(out) + "\n"
    d = os.path.dirname(os.path.abspath(a.out))
    os.makedirs(d, exist_ok=True)
    tmp = a.out + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
