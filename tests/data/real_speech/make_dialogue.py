#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""A two-speaker dialogue of real recorded speech from the clips in clips/ (see README.md):
speaker a speaks the LibriVox clips, speaker b the other recordings. Deterministic (no
arguments change the arrangement but --seconds): turns alternate between the speakers; a turn
is 1-2 clips of a's (about 5 s each) or 2-4 of b's (about 2.4 s each) (each pool gone through in a fixed shuffled order, reshuffled
after each pass, so a clip repeats only after every other clip of its pool was spoken) with
0.25-0.7 s pauses between them; the next speaker starts 0.15-1.0 s after the turn ends (no
overlap), or, with probability 0.15, the same speaker goes on after a 1.4-2.4 s pause.

Writes OUT/{a.wav, b.wav, timing.json, scene.json}:
  a.wav, b.wav   16 kHz mono 16-bit, one track per speaker, equal length (silence where the
                 speaker does not speak: the clips' own recording noise only)
  timing.json    {"duration_s", "speakers": [{"clips": [[start, file], ...],
                 "speech": [[s, e], ...] (runs of frames above the clip's speech level)}, ...]}
  scene.json     two agents facing each other, audio only (no transcript)

Usage: /usr/bin/python3 tests/data/real_speech/make_dialogue.py --out DIR [--seconds 240]
Needs numpy.
"""
import argparse
import json
import os
import random
import wave

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
RATE = 16000
POOLS = (["librivox_0870", "librivox_0880", "librivox_0890", "librivox_0920", "librivox_0930"],
         ["cards_001", "cards_002", "cards_003", "cards_004", "cards_005", "goforward", "numbers", "something"])


def read_clip(name):
    with wave.open(os.path.join(HERE, "clips", name + ".wav")) as w:
        if w.getframerate() != RATE or w.getnchannels() != 1 or w.getsampwidth() != 2:
            raise SystemExit("%s: not 16 kHz mono 16-bit" % name)
        return np.frombuffer(w.readframes(w.getnframes()), "<i2").astype(np.float64) / 32768.0


def speech_runs(x):
    """Runs of 10 ms frames within 30 dB of the clip's loudest frame, gaps under 0.2 s closed,
    runs under 0.1 s dropped: (start, end) in seconds within the clip."""
    fr = RATE // 100
    n = len(x) // fr
    e = 10 * np.log10(np.mean(x[:n * fr].reshape(n, fr) ** 2, axis=1) + 1e-12)
    on = e > e.max() - 30.0
    runs, k = [], 0
    while k < n:
        if not on[k]:
            k += 1
            continue
        j = k
        while j < n and on[j]:
            j += 1
        if runs and k - runs[-1][1] < 20:
            runs[-1][1] = j
        else:
            runs.append([k, j])
        k = j
    return [(a / 100.0, b / 100.0) for a, b in runs if b - a >= 10]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--seconds", type=float, default=240.0)
    a = ap.parse_args()
    r = random.Random(27)
    clips = [{n: read_clip(n) for n in pool} for pool in POOLS]
    runs = [{n: speech_runs(x) for n, x in c.items()} for c in clips]
    order = [[], []]

    def next_clip(who):
        if not order[who]:
            order[who] = list(POOLS[who])
            r.shuffle(order[who])
        return order[who].pop()

    n = int(a.seconds * RATE)
    tracks = [np.zeros(n), np.zeros(n)]
    placed = [[], []]
    speech = [[], []]
    who, t = 0, 0.5
    while True:
        k = r.randint(1, 2) if who == 0 else r.randint(2, 4)
        names = [next_clip(who) for _ in range(k)]
        s = t
        fits = True
        turn = []
        for i, name in enumerate(names):
            x = clips[who][name]
            if int(round(s * RATE)) + len(x) > n:
                fits = False
                break
            turn.append((s, name))
            s += len(x) / RATE
            if i + 1 < k:
                s += r.uniform(0.25, 0.7)
        if not fits or not turn:
            break
        for s0, name in turn:
            x = clips[who][name]
            i0 = int(round(s0 * RATE))
            tracks[who][i0:i0 + len(x)] += x
            placed[who].append([round(i0 / RATE, 3), name + ".wav"])
            speech[who].extend([[round(i0 / RATE + b, 3), round(i0 / RATE + e, 3)] for b, e in runs[who][name]])
        end = s
        if r.random() < 0.15:
            t = end + r.uniform(1.4, 2.4)
        else:
            t = end + r.uniform(0.15, 1.0)
            who = 1 - who
    os.makedirs(a.out, exist_ok=True)
    for w, name in enumerate(("a", "b")):
        pcm = np.clip(np.round(tracks[w] * 32768.0), -32768, 32767).astype("<i2")
        with wave.open(os.path.join(a.out, name + ".wav"), "wb") as fh:
            fh.setnchannels(1)
            fh.setsampwidth(2)
            fh.setframerate(RATE)
            fh.writeframes(pcm.tobytes())
    with open(os.path.join(a.out, "timing.json"), "w") as fh:
        json.dump({"duration_s": a.seconds,
                   "speakers": [{"clips": placed[w], "speech": speech[w]} for w in range(2)]}, fh)
    scene = {"fps": 100, "agents": [
        {"name": "a", "position": [-0.6, 1.6, 0.0], "facing": [1.0, 0.0, 0.0], "audio": "a.wav"},
        {"name": "b", "position": [0.6, 1.65, 0.0], "facing": [-1.0, 0.0, 0.0], "audio": "b.wav"}]}
    with open(os.path.join(a.out, "scene.json"), "w") as fh:
        json.dump(scene, fh, indent=1)


if __name__ == "__main__":
    main()
