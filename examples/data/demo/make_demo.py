#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Builds the s3gaze demo dialogue; run through make_demo.sh (see its header for the source
and licence). Standard library only; deterministic for fixed espeak-ng and sox versions.

Writes into OUTDIR:
  alice.wav, bob.wav      one 16 kHz mono 16-bit track per agent, equal length
  mix.wav                 both tracks summed (x0.7), for the mixed-track + RTTM mode
  mix.rttm                the diarization of mix.wav (speakers SPEAKER_00, SPEAKER_01)
  alice.json, bob.json    Whisper-style transcripts with word timings (exact, by construction)
  script.txt              the tagged script ("name: text" lines)
  scene.json              two agents 1.2 m apart facing each other, three hotspots
  scene_mix.json          the same scene driven by mix.wav + mix.rttm
"""
import json
import os
import re
import subprocess
import sys
import tempfile
import wave

RATE = 16000
VOICES = {"alice": "en+f3", "bob": "en-us+m3"}
RTTM_NAMES = {"alice": "SPEAKER_00", "bob": "SPEAKER_01"}
SPEED_WPM = 205

# (speaker, gap before this turn starts relative to the previous turn's end [s], text).
# A negative gap is an overlap. Tags follow the planner's script syntax.
TURNS = [
    ("alice", 0.30, "Hi Bob, did you see the new gallery?"),
    ("bob", 0.35, "Not yet. Is it any good?"),
    ("alice", 0.45, "It is wonderful. A huge painting of the sea, right by the door."),
    ("bob", -0.30, "Oh, I love the sea."),
    ("alice", 0.30, "Look, <look-at:poster>they put a poster of it over there.</look-at:poster>"),
    ("bob", 0.50, "<nod>That is nice.</nod> Let me think... maybe on Sunday?"),
    ("alice", 0.40, "Sunday works. <avert-up>Let me remember, it opens at ten, I think.</avert-up>"),
    ("bob", 0.35, "Great. <no-aversion>Then it is a plan.</no-aversion>"),
    ("alice", 0.30, "See you then."),
]
WORD_GAP_S = 0.025      # between words of a phrase
COMMA_PAUSE_S = 0.22    # after ','
SENTENCE_PAUSE_S = 0.40  # after '.', '?', '!' inside a turn
ELLIPSIS_PAUSE_S = 0.60  # after '...' (a within-turn hesitation)
TAIL_S = 0.5            # silence after the last word
NOISE_LSB = 6           # noise floor amplitude (about -75 dBFS)
MIX_GAIN = 0.7


def synth_word(word, voice, tmpdir):
    """Synthesises one word, resampled to 16 kHz and trimmed of leading/trailing silence."""
    raw = os.path.join(tmpdir, "raw.wav")
    cut = os.path.join(tmpdir, "cut.wav")
    subprocess.run(["espeak-ng", "-v", voice, "-s", str(SPEED_WPM), "-w", raw, word], check=True)
    subprocess.run(["sox", "-R", "-D", raw, "-r", str(RATE), "-b", "16", "-c", "1", cut,
                    "silence", "1", "0.005", "0.2%", "reverse", "silence", "1", "0.005", "0.2%",
                    "reverse"], check=True)
    with wave.open(cut, "rb") as w:
        assert w.getframerate() == RATE and w.getsampwidth() == 2 and w.getnchannels() == 1
        data = w.readframes(w.getnframes())
    return [int.from_bytes(data[i:i + 2], "little", signed=True) for i in range(0, len(data), 2)]


def tokens(text):
    """Splits a tagged line into ('tag', '<...>') and ('word', 'Bob,') tokens."""
    out = []
    for m in re.finditer(r"<[^>]*>|[^\s<]+", text):
        t = m.group(0)
        out.append(("tag", t) if t.startswith("<") else ("word", t))
    return out


def main():
    outdir = sys.argv[1]
    tracks = {name: [] for name in VOICES}   # sparse: list of (start_sample, samples)
    words = {name: [] for name in VOICES}    # (start, end, text, sentence_index)
    cache = {}
    t = 0.0
    sentence = 0
    with tempfile.TemporaryDirectory() as tmp:
        for speaker, gap, text in TURNS:
            t = max(0.0, t + gap)
            toks = [w for kind, w in tokens(text) if kind == "word"]
            for i, w in enumerate(toks):
                spoken = re.sub(r"[^A-Za-z']", "", w)
                key = (speaker, spoken.lower())
                if key not in cache:
                    cache[key] = synth_word(spoken, VOICES[speaker], tmp)
                samples = cache[key]
                start = round(t * RATE)
                tracks[speaker].append((start, samples))
                end_t = (start + len(samples)) / RATE
                words[speaker].append((start / RATE, end_t, w, sentence))
                t = end_t
                if i + 1 < len(toks):
                    if w.endswith("..."):
                        t += ELLIPSIS_PAUSE_S
                    elif w[-1] in ".?!":
                        t += SENTENCE_PAUSE_S
                    elif w.endswith(","):
                        t += COMMA_PAUSE_S
                    else:
                        t += WORD_GAP_S
                if w[-1] in ".?!" and not w.endswith("..."):
                    sentence += 1
            sentence += 1
    total = round((t + TAIL_S) * RATE)

    # Deterministic noise floor (LCG, different stream per track).
    def render(name, seed):
        buf = [0] * total
        state = seed
        for i in range(total):
            state = (state * 1103515245 + 12345) & 0x7FFFFFFF
            buf[i] = (state >> 16) % (2 * NOISE_LSB + 1) - NOISE_LSB
        for start, samples in tracks[name]:
            for j, s in enumerate(samples):
                buf[start + j] += s
        return [max(-32768, min(32767, v)) for v in buf]

    pcm = {name: render(name, seed) for name, seed in (("alice", 1), ("bob", 2))}
    mix = [max(-32768, min(32767, round((a + b) * MIX_GAIN))) for a, b in zip(pcm["alice"], pcm["bob"])]

    def write_wav(path, samples):
        with wave.open(path, "wb") as w:
            w.setnchannels(1)
            w.setsampwidth(2)
            w.setframerate(RATE)
            w.writeframes(b"".join(int(s).to_bytes(2, "little", signed=True) for s in samples))

    for name in VOICES:
        write_wav(os.path.join(outdir, name + ".wav"), pcm[name])
    write_wav(os.path.join(outdir, "mix.wav"), mix)

    # Whisper-style transcripts: a segment per sentence, words with leading spaces.
    for name in VOICES:
        segs = []
        by_sentence = {}
        for w in words[name]:
            by_sentence.setdefault(w[3], []).append(w)
        for idx, (_, ws) in enumerate(sorted(by_sentence.items())):
            segs.append({
                "id": idx,
                "start": round(ws[0][0], 3),
                "end": round(ws[-1][1], 3),
                "text": " " + " ".join(w[2] for w in ws),
                "words": [{"word": " " + w[2], "start": round(w[0], 3), "end": round(w[1], 3),
                           "probability": 1.0} for w in ws],
            })
        doc = {"text": "".join(s["text"] for s in segs), "segments": segs, "language": "en"}
        with open(os.path.join(outdir, name + ".json"), "w") as f:
            json.dump(doc, f, indent=1)
            f.write("\n")

    # RTTM of the mix: a speaker segment per stretch of speech with pauses < 0.5 s merged.
    lines = []
    for name in VOICES:
        spans = []
        for w in words[name]:
            if spans and w[0] - spans[-1][1] < 0.5:
                spans[-1][1] = w[1]
            else:
                spans.append([w[0], w[1]])
        for a, b in spans:
            lines.append((a, "SPEAKER mix 1 %.3f %.3f <NA> <NA> %s <NA> <NA>" % (a, b - a, RTTM_NAMES[name])))
    with open(os.path.join(outdir, "mix.rttm"), "w") as f:
        for _, line in sorted(lines):
            f.write(line + "\n")

    with open(os.path.join(outdir, "script.txt"), "w") as f:
        for speaker, _, text in TURNS:
            f.write("%s: %s\n" % (speaker, text))

    duration = total / RATE
    hotspots = [
        {"name": "poster", "keys": [{"t": 0.0, "position": [0.0, 1.9, 2.2], "salience": 0.6}]},
        {"name": "window", "keys": [{"t": 0.0, "position": [-2.0, 1.7, -1.5], "salience": 0.3}]},
        # Someone walking past behind bob, left to right and back.
        {"name": "passerby", "keys": [
            {"t": 0.0, "position": [2.5, 1.7, -2.5], "salience": 0.2},
            {"t": round(duration / 2, 3), "position": [2.5, 1.7, 2.5], "salience": 0.4},
            {"t": round(duration, 3), "position": [2.5, 1.7, -2.5], "salience": 0.2}]},
    ]
    agents = [
        {"name": "alice", "position": [-0.6, 1.6, 0.0], "facing": [1.0, 0.0, 0.0],
         "audio": "alice.wav", "transcript": "alice.json", "rttm_speaker": RTTM_NAMES["alice"]},
        {"name": "bob", "position": [0.6, 1.7, 0.0], "facing": [-1.0, 0.0, 0.0],
         "audio": "bob.wav", "transcript": "bob.json", "rttm_speaker": RTTM_NAMES["bob"]},
    ]
    scene = {"fps": 30, "script": "script.txt", "agents": agents, "hotspots": hotspots}
    with open(os.path.join(outdir, "scene.json"), "w") as f:
        json.dump(scene, f, indent=1)
        f.write("\n")
    mix_agents = [{k: v for k, v in a.items() if k != "audio"} for a in agents]
    scene_mix = {"fps": 30, "script": "script.txt", "mix": "mix.wav", "rttm": "mix.rttm",
                 "agents": mix_agents, "hotspots": hotspots}
    with open(os.path.join(outdir, "scene_mix.json"), "w") as f:
        json.dump(scene_mix, f, indent=1)
        f.write("\n")
    print("demo: %.2f s, %d words (alice %d, bob %d)" % (duration, len(words["alice"]) + len(words["bob"]),
                                                      len(words["alice"]), len(words["bob"])))


if __name__ == "__main__":
    main()
