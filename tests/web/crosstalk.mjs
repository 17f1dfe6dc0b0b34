// SPDX-License-Identifier: MIT
// node crosstalk.mjs PACKAGE_ENTRY DEMO_DIR: the character's voice leaking into the microphone at
// -20 dB must not make the user's agent speak during the character's turns.
// User = bob (the microphone), character = alice (her own clean track, as an app has its TTS).
// Run 1: microphone = bob.wav. Run 2: microphone = bob.wav + 0.1 * alice.wav (-20 dB). On the
// agent-frames where the clean run says the user is silent and the character speaks, the
// leaky run's user speech flag must stay 0 on >= 99 % of them with gateLeak (the package's
// residual-echo gate) applied to the microphone; without it (printed) the leak alone does it.
import { readFileSync } from "node:fs";
import { join, resolve } from "node:path";
import { pathToFileURL } from "node:url";

const [entry, demo] = process.argv.slice(2);
const { S3Gaze, gateLeak } = await import(pathToFileURL(resolve(entry)).href);
const bob = await S3Gaze.readWav(readFileSync(join(demo, "bob.wav")));
const alice = await S3Gaze.readWav(readFileSync(join(demo, "alice.wav")));
const n = Math.min(bob.samples.length, alice.samples.length);
const leaky = new Float32Array(n);
for (let i = 0; i < n; ++i) leaky[i] = bob.samples[i] + 0.1 * alice.samples[i];
const scene = { agents: [
  { name: "user", position: [0, 1.6, 1.2], facing: [0, 0, -1] }, { name: "avatar", position: [0, 1.6, 0], facing: [0, 0, 1] }] };

async function speech(mic, gate) {
  const g = await S3Gaze.create({ scene, sampleRate: 16000 });
  const user = [], avatar = [];
  const take = () => { const f = g.frames(); for (let k = 0; k < f.count; ++k) { user.push(f.speech[2 * k]); avatar.push(f.speech[2 * k + 1]); } return f.count; };
  for (let b = 0; b + 160 <= n; b += 160) {
    const m = mic.slice(b, b + 160);
    if (gate) gateLeak(m, alice.samples.subarray(b, b + 160));
    g.pushAudio(0, m);
    g.pushAudio(1, alice.samples.subarray(b, b + 160));
    while (take() === g.capacity);
  }
  g.finish();
  while (take() > 0);
  g.close();
  return { user, avatar };
}
const clean = await speech(bob.samples.subarray(0, n), false);
const raw = await speech(leaky, false);
const leak = await speech(leaky, true);
let rawWrong = 0;
for (let k = 0; k < clean.user.length; ++k) if (clean.user[k] === 0 && clean.avatar[k] === 1 && raw.user[k] !== 0) rawWrong++;
let turns = 0, wrong = 0, userSpeaks = 0, userKept = 0;
for (let k = 0; k < clean.user.length; ++k) {
  if (clean.user[k] === 0 && clean.avatar[k] === 1) { turns++; if (leak.user[k] !== 0) wrong++; }
  if (clean.user[k] === 1) { userSpeaks++; if (leak.user[k] === 1) userKept++; }
}
let failures = 0;
const check = (ok, msg) => { if (!ok) { failures++; console.error("FAIL: " + msg); } else console.log("ok: " + msg); };
check(turns > 100, `${turns} frames where the character speaks and the user is silent`);
console.log(`info: without the gate the leak makes the user speak on ${rawWrong}/${turns} of them`);
check(wrong <= 0.01 * turns, `character's voice at -20 dB in the microphone, gateLeak on: user flagged speaking on ${wrong}/${turns} of them (<= 1 %)`);
check(userKept >= 0.95 * userSpeaks, `the user's own speech still detected with the leak: ${userKept}/${userSpeaks} frames (>= 95 %)`);
if (failures) process.exit(1);
console.log("crosstalk: all checks passed");
