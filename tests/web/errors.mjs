// SPDX-License-Identifier: MIT
// node errors.mjs PACKAGE_ENTRY: bad input gives an S3GazeError naming the problem (the C API's
// message), never a crash; the session stays usable after a rejected call.
import { resolve } from "node:path";
import { pathToFileURL } from "node:url";

const { S3Gaze, S3GazeError } = await import(pathToFileURL(resolve(process.argv[2])).href);
let failures = 0;
const check = (ok, msg) => { if (!ok) { failures++; console.error("FAIL: " + msg); } else console.log("ok: " + msg); };
async function throws(fn, status, pattern, what) {
  try { await fn(); check(false, `${what}: no error`); }
  catch (e) { check(e instanceof S3GazeError && [].concat(status).includes(e.status) && pattern.test(e.message), `${what}: ${e.name} ${e.status} "${e.message}"`); }
}
const agents = [{ name: "user", position: [0, 1.6, 1.2], facing: [0, 0, -1] }, { name: "avatar", position: [0, 1.6, 0], facing: [0, 0, 1] }];
await throws(() => S3Gaze.create({ scene: { agents: [{ name: "a", position: [0, 1], facing: [0, 0, 1] }] } }), 2, /position/, "scene: a 2-element position");
await throws(() => S3Gaze.create({ scene: "{ \"agents\": [ }" }), 2, /scene\.json/, "scene: malformed JSON text");
await throws(() => S3Gaze.create({ scene: { agents: [{ ...agents[0], audio: "missing.wav" }, { ...agents[1], audio: "b.wav" }] }, files: { "b.wav": new Uint8Array(8) } }), [2, 3], /missing\.wav/, "scene: a missing audio file");
await throws(() => S3Gaze.create({ scene: { agents }, faceScan: "off" }), 1, /options\.faceScan/, "faceScan: not a boolean");
const g = await S3Gaze.create({ scene: { agents }, sampleRate: 48000 });
const x = new Float32Array(480);
x[7] = NaN;
await throws(() => g.pushAudio(0, x), 6, /sample 7/, "pushAudio: NaN sample");
await throws(() => g.pushAudio(0, new Float32Array(480), 44100), 1, /48000/, "pushAudio: a rate other than the declared one");
await throws(() => g.pushAudio(5, new Float32Array(480)), 1, /agent 5/, "pushAudio: agent out of range");
await throws(() => g.pushTag({ kind: "wink", start: 1 }), 1, /unknown tag kind/, "pushTag: unknown kind");
check(g.pushAudio(0, new Float32Array(480)) === true, "the session still accepts audio after rejected calls");
g.close();
if (failures) process.exit(1);
console.log("errors: all checks passed");
