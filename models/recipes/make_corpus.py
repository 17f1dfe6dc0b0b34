#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Synthetic two-party dialogue corpus for the default s3gaze models (deterministic from a seed).

Each dialogue: two speakers with different espeak-ng voices (language variant x voice
variant), speaking rates and pitches; turn-taking that mirrors the library's timing model
(training/s3gaze/training/gaze_teacher.hpp, timing_params): turn lengths log-normal (median 2 s, sigma
1.1; --turn-median, --turn-sigma), phrases separated by within-turn pauses (median 0.35 s, 0.15-1.0 s), floor-transfer
offsets N(0.2, 0.45) s clamped to [-0.8, 2.0] (negative = overlap), the same speaker going
on after a long pause with probability 0.12 (--keep-floor), one-word backchannels from the listener;
optional room noise and cross-talk bleed.

Writes OUT/dNNNN/{a.wav, b.wav, timing.json}:
  a.wav, b.wav   16 kHz mono 16-bit, one track per speaker, equal length
  timing.json    {"seed", "duration_s", "noise_db", "bleed_db", "speakers": [{"voice", "rate",
                 "pitch", "speech": [[s, e], ...] (each synthesised phrase, trimmed: exact),
                 "sentences": [[s, e, text], ...] (exact), "words": [[s, e, word], ...]
                 (approximate: a phrase's span shared out by letters)}, ...]}
The teacher labels are made from timing.json by `s3gaze-train dump_features` (C++), so the
corpus itself holds audio and timing only.

Usage: /usr/bin/python3 models/recipes/make_corpus.py --out WORK/corpus [--dialogues 36]
       [--seconds 300] [--seed 1] [--jobs 2] [--heldout-voices]
       [--turn-median 2.0] [--turn-sigma 1.1] [--keep-floor 0.12]
Needs espeak-ng (Debian package espeak-ng) and numpy.
"""
import argparse
import json
import math
import os
import random
import struct
import subprocess
import sys
import wave
from multiprocessing import Pool

import numpy as np

RATE = 16000

LANGS = ["en-us", "en", "en-gb-scotland", "en-gb-x-rp", "en-029", "en-us-nyc", "en-gb-x-gbclan",
         "en-gb-x-gbcwmd"]
TRAIN_VARIANTS = ["m1", "m2", "m3", "m4", "m5", "m7", "f1", "f2", "f3", "f5", "Annie", "Alicia",
                  "Andrea", "Belinda", "Linda", "David", "Mike", "Paul", "Rob", "Max", "Jacky",
                  "Michael", "Steph", "adam", "Gene", "john", "klatt", "quincy", "Lee"]
# Never used for training: the held-out test material (phrase bank, realism dialogue).
HELDOUT_VARIANTS = ["m6", "f4", "Edward", "anika"]

SUBJ = ["I", "we", "you", "they", "my sister", "the neighbours", "our teacher", "my friend Sam",
        "the people at work", "everyone", "nobody", "my dad", "the kids", "the manager"]
VERB = ["really liked", "wanted to see", "forgot about", "talked about", "found", "never tried",
        "kept thinking about", "went back to", "finally finished", "almost missed", "booked",
        "were looking at", "could not find", "painted", "fixed", "cooked", "visited", "read"]
OBJ = ["the new gallery", "that little restaurant", "the old bridge", "a strange book",
       "the garden", "the train station", "a long movie", "the concert", "the lake", "the market",
       "the museum downtown", "a tiny cafe", "the mountains", "the football match", "the library",
       "a second hand bike", "the harbour", "the bakery on the corner", "an old photo album"]
TAIL = ["last weekend", "yesterday", "on Sunday", "after work", "a few years ago", "in the morning",
        "with my cousins", "for the first time", "again", "by accident", "before the rain",
        "on the way home", "during the holidays", "late at night"]
OPEN = ["well", "so", "actually", "you know", "honestly", "I mean", "anyway", "oh", "right",
        "to be fair", "I guess"]
QUEST = ["did you ever go there", "what do you think", "have you seen it", "would you like that",
         "is that not strange", "do you remember", "how was it for you", "was it expensive"]
REMARK = ["it was wonderful", "it was a bit crowded", "the weather was perfect",
          "it took forever", "that was funny", "I could not believe it", "it was much smaller",
          "it felt like a dream", "the music was loud", "nobody else was there",
          "it is not far from here", "we should go together", "it costs almost nothing"]
BACKCHANNEL = ["yeah", "mhm", "right", "okay", "sure", "really", "wow", "oh yes", "uh huh", "true",
               "exactly", "no way", "I see"]


def make_phrase(r):
    k = r.random()
    if k < 0.35:
        s = f"{r.choice(SUBJ)} {r.choice(VERB)} {r.choice(OBJ)}"
        if r.random() < 0.5:
            s += " " + r.choice(TAIL)
    elif k < 0.5:
        s = r.choice(QUEST)
    elif k < 0.8:
        s = r.choice(REMARK)
    else:
        s = f"{r.choice(OPEN)}, {r.choice(REMARK)}"
    return s


def parse_wav_bytes(b):
    """espeak-ng --stdout writes a RIFF header with unknown sizes; read the PCM after 'data'."""
    i = b.find(b"data")
    if i < 0:
        return np.zeros(0, np.float32), 22050
    rate = struct.unpack("<I", b[24:28])[0]
    pcm = np.frombuffer(b[i + 8:len(b) - ((len(b) - i - 8) % 2)], dtype="<i2").astype(np.float32)
    return pcm / 32768.0, rate


def resample(x, src, dst):
    """Band-limited resampling by FFT (short clips only)."""
    if src == dst or len(x) == 0:
        return x
    n = len(x)
    m = int(round(n * dst / src))
    X = np.fft.rfft(x)
    Y = np.zeros(m // 2 + 1, complex)
    k = min(len(X), len(Y))
    Y[:k] = X[:k]
    return (np.fft.irfft(Y, m) * (m / n)).astype(np.float32)


def trim(x, thr_db=-42.0):
    """Cuts leading/trailing silence (10 ms frames below the peak by thr_db)."""
    if len(x) == 0:
        return x
    fr = 160
    nf = len(x) // fr
    if nf == 0:
        return x
    e = np.sqrt(np.mean(x[:nf * fr].reshape(nf, fr) ** 2, axis=1) + 1e-12)
    on = np.where(20 * np.log10(e / (e.max() + 1e-12)) > thr_db)[0]
    if len(on) == 0:
        return x[:0]
    return x[on[0] * fr:(on[-1] + 1) * fr]


def synth(text, voice, rate, pitch):
    out = subprocess.run(["espeak-ng", "-v", voice, "-s", str(rate), "-p", str(pitch), "--stdout", text],
                         check=True, capture_output=True).stdout
    x, sr = parse_wav_bytes(out)
    y = trim(resample(x, sr, RATE))
    # 5 ms fades so cuts never click.
    f = min(80, len(y) // 2)
    if f > 0:
        ramp = np.linspace(0, 1, f, dtype=np.float32)
        y[:f] *= ramp
        y[-f:] *= ramp[::-1]
    return y


def lognormal(r, median, sigma, lo, hi):
    return min(hi, max(lo, math.exp(math.log(median) + sigma * r.gauss(0, 1))))


def make_speaker(r, heldout):
    variants = HELDOUT_VARIANTS if heldout else TRAIN_VARIANTS
    return {"voice": f"{r.choice(LANGS)}+{r.choice(variants)}", "rate": r.randint(140, 205),
            "pitch": r.randint(25, 75), "level_db": r.uniform(-26, -18)}


def place(track, x, t, level_db):
    i = int(round(t * RATE))
    if i + len(x) > len(track):
        return False
    rms = math.sqrt(float(np.mean(x ** 2)) + 1e-12)
    g = 10 ** (level_db / 20) / rms
    track[i:i + len(x)] += g * x
    return True


def words_of(text, s, e):
    ws = [w.strip(",.?!") for w in text.split()]
    ws = [w for w in ws if w]
    tot = sum(len(w) + 1 for w in ws)
    out, t = [], s
    for w in ws:
        d = (e - s) * (len(w) + 1) / tot
        out.append([round(t, 3), round(t + d, 3), w])
        t += d
    return out


def make_dialogue(args):
    idx, seed, seconds, outdir, heldout, turn_median, turn_sigma, keep_floor = args
    r = random.Random(seed * 1000003 + idx)
    spk = [make_speaker(r, heldout) for _ in range(2)]
    while spk[1]["voice"] == spk[0]["voice"]:
        spk[1] = make_speaker(r, heldout)
    n = int(seconds * RATE)
    tracks = [np.zeros(n, np.float32), np.zeros(n, np.float32)]
    speech = [[], []]
    sents = [[], []]
    words = [[], []]
    own_end = [0.0, 0.0]
    who = r.randrange(2)
    t = 0.5
    while t < seconds - 1.0:
        t = max(t, own_end[who] + 0.1)
        target = lognormal(r, turn_median, turn_sigma, 0.3, 30.0)
        s = t
        last_end = t
        if target < 0.7:
            # A one-word turn.
            text = r.choice(BACKCHANNEL)
            x = synth(text, spk[who]["voice"], spk[who]["rate"], spk[who]["pitch"])
            if len(x) and place(tracks[who], x, s, spk[who]["level_db"]):
                e = s + len(x) / RATE
                speech[who].append([round(s, 3), round(e, 3)])
                sents[who].append([round(s, 3), round(e, 3), text])
                words[who].extend(words_of(text, s, e))
                last_end = e
        else:
            sent_start, sent_text = None, []
            while s - t < target:
                text = make_phrase(r)
                x = synth(text, spk[who]["voice"], spk[who]["rate"], spk[who]["pitch"])
                if len(x) == 0 or not place(tracks[who], x, s, spk[who]["level_db"]):
                    break
                e = s + len(x) / RATE
                speech[who].append([round(s, 3), round(e, 3)])
                words[who].extend(words_of(text, s, e))
                if sent_start is None:
                    sent_start = s
                sent_text.append(text)
                end_sentence = r.random() < 0.55 or e - t >= target
                if end_sentence:
                    sents[who].append([round(sent_start, 3), round(e, 3), ", ".join(sent_text)])
                    sent_start, sent_text = None, []
                # Listener backchannel during a long phrase.
                other = 1 - who
                if e - s > 1.2 and r.random() < 1 - math.exp(-0.06 * (e - s)):
                    bs = r.uniform(s + 0.4, e - 0.4)
                    if bs > own_end[other] + 0.1:
                        bt = r.choice(BACKCHANNEL)
                        bx = synth(bt, spk[other]["voice"], spk[other]["rate"], spk[other]["pitch"])
                        if len(bx) and place(tracks[other], bx, bs, spk[other]["level_db"] - 3):
                            be = bs + len(bx) / RATE
                            speech[other].append([round(bs, 3), round(be, 3)])
                            sents[other].append([round(bs, 3), round(be, 3), bt])
                            words[other].extend(words_of(bt, bs, be))
                            own_end[other] = be
                last_end = e
                s = e + lognormal(r, 0.35, 0.5, 0.15, 1.0)
            if sent_start is not None:
                sents[who].append([round(sent_start, 3), round(last_end, 3), ", ".join(sent_text)])
        own_end[who] = max(own_end[who], last_end)
        if r.random() < keep_floor:
            t = last_end + 1.4 + r.random()
        else:
            fto = min(2.0, max(-0.8, r.gauss(0.2, 0.45)))
            t = max(last_end + fto, t + 0.2)
            who = 1 - who
    # Room noise and cross-talk bleed.
    rng = np.random.default_rng(seed * 7919 + idx)
    noise_db = None
    bleed_db = None
    mixed = [tr.copy() for tr in tracks]
    if r.random() < 0.4:
        bleed_db = round(r.uniform(-32, -20), 1)
        g = 10 ** (bleed_db / 20)
        d = r.randint(16, 48)
        for w in range(2):
            mixed[w][d:] += g * tracks[1 - w][:-d]
    if r.random() < 0.6:
        noise_db = round(r.uniform(-65, -45), 1)
        for w in range(2):
            wn = rng.standard_normal(n).astype(np.float32)
            brown = np.cumsum(rng.standard_normal(n)).astype(np.float32)
            c = np.concatenate([[0.0], np.cumsum(brown, dtype=np.float64)])
            lo = np.clip(np.arange(n) - 400, 0, n)
            hi = np.clip(np.arange(n) + 401, 0, n)
            brown -= ((c[hi] - c[lo]) / (hi - lo)).astype(np.float32)  # remove the drift (801-tap mean)
            brown /= (np.std(brown) + 1e-9)
            mixed[w] += 10 ** (noise_db / 20) * (0.5 * wn + 0.85 * brown)
    d = os.path.join(outdir, "d%04d" % idx)
    os.makedirs(d, exist_ok=True)
    for w, name in enumerate(("a", "b")):
        pcm = np.clip(np.round(mixed[w] * 32767), -32768, 32767).astype("<i2")
        with wave.open(os.path.join(d, name + ".wav"), "wb") as fh:
            fh.setnchannels(1)
            fh.setsampwidth(2)
            fh.setframerate(RATE)
            fh.writeframes(pcm.tobytes())
    for w in range(2):
        order = sorted(range(len(speech[w])), key=lambda i: speech[w][i][0])
        speech[w] = [speech[w][i] for i in order]
        sents[w].sort(key=lambda v: v[0])
        words[w].sort(key=lambda v: v[0])
    meta = {"seed": seed, "index": idx, "duration_s": seconds, "noise_db": noise_db, "bleed_db": bleed_db,
            "heldout_voices": heldout, "turn_median_s": turn_median, "turn_sigma": turn_sigma, "keep_floor": keep_floor,
            "speakers": [{"voice": spk[w]["voice"], "rate": spk[w]["rate"], "pitch": spk[w]["pitch"],
                          "speech": speech[w], "sentences": sents[w], "words": words[w]} for w in range(2)]}
    with open(os.path.join(d, "timing.json"), "w") as fh:
        json.dump(meta, fh)
    return idx


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--dialogues", type=int, default=36)
    ap.add_argument("--seconds", type=float, default=300.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--first", type=int, default=0, help="index of the first dialogue")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--heldout-voices", action="store_true", help="use only the held-out voices")
    ap.add_argument("--turn-median", type=float, default=2.0, help="median turn length (s)")
    ap.add_argument("--turn-sigma", type=float, default=1.1, help="sigma of the log-normal turn length")
    ap.add_argument("--keep-floor", type=float, default=0.12,
                    help="probability that the same speaker goes on after a long pause")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    todo = [(i, a.seed, a.seconds, a.out, a.heldout_voices, a.turn_median, a.turn_sigma, a.keep_floor) for i in range(a.first, a.first + a.dialogues)]
    with Pool(a.jobs) as p:
        for i in p.imap_unordered(make_dialogue, todo):
            print("dialogue", i, "done", file=sys.stderr, flush=True)


if __name__ == "__main__":
    main()
