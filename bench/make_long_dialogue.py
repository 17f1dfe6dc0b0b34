#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Writes a long two-agent dialogue into a directory, for the tool's memory and speed figures
(bench/tool_memory.sh, bench/README.md "The tool"):

  make_long_dialogue.py DIR [--seconds 7200] [--audio silent|demo] [--no-transcripts] [--demo-scene]

DIR/scene.json: alice and bob, one 16 kHz 16-bit mono WAV each (silent, or the shipped demo's
voices repeated to the length), word-level Whisper JSON transcripts (alice and bob take turns
of about 4 s, a word every 0.4 s) and a tagged script (every line of the transcripts, one
tag in four lines). The files are generated, not shipped: 2 hours of WAV are 230 MB a track.
With --no-transcripts (needs --audio demo: silence has no voice activity) the scene names no
transcripts, so the script is laid on each agent's voice activity (the VAD over its track).
With --demo-scene, DIR/scene.json is instead the shipped demo scene with its voices repeated to
the length and its own transcripts and script (what bench/bench_tool.cpp runs).
"""
import argparse
import json
import os
import struct
import sys
import wave

ap = argparse.ArgumentParser()
ap.add_argument("dir")
ap.add_argument("--seconds", type=float, default=7200.0)
ap.add_argument("--audio", choices=["silent", "demo"], default="silent")
ap.add_argument("--demo-scene", action="store_true")
ap.add_argument("--no-transcripts", action="store_true")
args = ap.parse_args()
if args.no_transcripts and args.audio != "demo":
    ap.error("--no-transcripts needs --audio demo (silent tracks have no voice activity to lay the script on)")
os.makedirs(args.dir, exist_ok=True)
here = os.path.dirname(os.path.abspath(__file__))
demo = os.path.join(here, "..", "examples", "data", "demo")
rate = 16000
n = int(round(args.seconds * rate))


def write_wav(path, src=None):
    with wave.open(path, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        if src is None:
            block = b"\0\0" * rate
            left = n
            while left > 0:
                m = min(left, rate)
                w.writeframes(block[: 2 * m])
                left -= m
        else:
            with wave.open(src, "rb") as r:
                assert r.getframerate() == rate and r.getsampwidth() == 2 and r.getnchannels() == 1
                data = r.readframes(r.getnframes())
            left = n
            while left > 0:
                m = min(left, len(data) // 2)
                w.writeframes(data[: 2 * m])
                left -= m


if args.demo_scene:
    with open(os.path.join(demo, "scene.json")) as f:
        scene = json.load(f)
    for a in scene["agents"]:
        wav = os.path.join(args.dir, a["name"] + ".wav")
        write_wav(wav, os.path.join(demo, a["audio"]))
        a["audio"] = os.path.abspath(wav)
        a["transcript"] = os.path.abspath(os.path.join(demo, a["transcript"]))
    scene["script"] = os.path.abspath(os.path.join(demo, scene["script"]))
    with open(os.path.join(args.dir, "scene.json"), "w") as f:
        json.dump(scene, f, indent=1)
    print("%s: the demo scene, %.0f s" % (args.dir, args.seconds), file=sys.stderr)
    sys.exit(0)

words = ["so", "what", "do", "you", "think", "about", "the", "poster", "over", "there", "it", "is", "nice"]
transcripts = {"alice": [], "bob": []}
script = []
t = 0.5
turn = 0
line_no = 0
while t + 4.0 < args.seconds:
    who = "alice" if turn % 2 == 0 else "bob"
    ws = []
    for i in range(9):
        w = words[(turn + i) % len(words)]
        ws.append({"word": " " + w, "start": round(t + 0.4 * i, 3), "end": round(t + 0.4 * i + 0.3, 3), "probability": 0.9})
    ws[-1]["word"] += "."
    text = "".join(x["word"] for x in ws)
    transcripts[who].append({"id": len(transcripts[who]), "start": ws[0]["start"], "end": ws[-1]["end"], "text": text, "words": ws})
    plain = text.strip()
    if line_no % 4 == 3:
        parts = plain.split(" ")
        plain = " ".join(parts[:3]) + " <look-at:poster>" + " ".join(parts[3:6]) + "</look-at:poster> " + " ".join(parts[6:])
    script.append(who + ": " + plain)
    line_no += 1
    turn += 1
    t += 4.2

for who in ("alice", "bob"):
    segs = transcripts[who]
    if not args.no_transcripts:
        with open(os.path.join(args.dir, who + ".json"), "w") as f:
            json.dump({"text": "".join(s["text"] for s in segs), "segments": segs}, f)
    write_wav(os.path.join(args.dir, who + ".wav"), None if args.audio == "silent" else os.path.join(demo, who + ".wav"))
with open(os.path.join(args.dir, "script.txt"), "w") as f:
    f.write("\n".join(script) + "\n")
scene = {
    "fps": 30,
    "script": "script.txt",
    "agents": [
        {"name": "alice", "position": [-0.6, 1.6, 0.0], "facing": [1, 0, 0], "audio": "alice.wav", "transcript": "alice.json"},
        {"name": "bob", "position": [0.6, 1.7, 0.0], "facing": [-1, 0, 0], "audio": "bob.wav", "transcript": "bob.json"},
    ],
    "hotspots": [{"name": "poster", "keys": [{"t": 0.0, "position": [0.0, 1.9, 2.2], "salience": 0.6}]}],
}
if args.no_transcripts:
    for a in scene["agents"]:
        del a["transcript"]
with open(os.path.join(args.dir, "scene.json"), "w") as f:
    json.dump(scene, f, indent=1)
print("%s: %.0f s, %d turns%s" % (args.dir, args.seconds, turn, ", no transcripts" if args.no_transcripts else ""),
      file=sys.stderr)
