// SPDX-License-Identifier: MIT
// node parity.mjs PACKAGE_ENTRY DEMO_DIR REFERENCE.bin [--bench OUT.json] [--no-face-scan] [--low-latency]
// The WebAssembly build streamed against the native build: the demo scene (two agents, their
// transcripts and the tagged script, seed 7, 30 fps) is loaded into the wasm module's file
// system, each agent's WAV pushed in 10 ms blocks at its own rate, and every frame compared
// with the native C++ pipeline's (bindings/c/tests/reference.cpp: raw s3gaze_frame records).
// Asserts: same frame count; state and target identical on every frame; angles within
// ANGLE_TOL_DEG; look-at within LOOK_TOL_M; blink within BLINK_TOL. Also: frames() returns the
// same object and the same typed arrays every call (no per-block JS allocation), and the
// per-block time (push of both agents + frames()) p50/p99 under Node. --no-face-scan: the
// session made with faceScan: false, against the native pipeline without face scanning
// (capi_reference ... --no-face-scan, the tool's --no-face-scan frames).
import { readFileSync, readdirSync, writeFileSync } from "node:fs";
import { join, resolve } from "node:path";
import { pathToFileURL } from "node:url";

// Bounds (justified in tests/web/README.md): the wasm module runs the same SSE2 kernels as the
// native x86-64 build (SSE2 -> SIMD128 translation is exact per instruction); what differs is
// the C library's elementary functions (musl vs glibc sin/cos/atan2/exp, a few ulp), Eigen
// unvectorised in wasm, which perturb the IK's last float bits. Those differences do not
// accumulate into decisions (state/target identical is asserted); angles stay within 1e-4 deg (measured 3.4e-6 on the demo).
const ANGLE_TOL_DEG = 1e-4, LOOK_TOL_M = 1e-4, BLINK_TOL = 1e-4;

const [entry, demo, refPath] = process.argv.slice(2);
// --low-latency: the package's lowLatency option against capi_reference ... --low-latency.
const lowLatency = process.argv.includes("--low-latency");
const benchOut = process.argv.includes("--bench") ? process.argv[process.argv.indexOf("--bench") + 1] : null;
const noFaceScan = process.argv.includes("--no-face-scan");
if (!entry || !demo || !refPath) {
  console.error("usage: node parity.mjs PACKAGE_ENTRY DEMO_DIR REFERENCE.bin [--bench OUT.json] [--no-face-scan] [--low-latency]");
  process.exit(2);
}
const { S3Gaze } = await import(pathToFileURL(resolve(entry)).href);
let failures = 0;
const check = (ok, msg) => { if (!ok) { failures++; console.error("FAIL: " + msg); } else console.log("ok: " + msg); };

const ref = readFileSync(refPath);
check(ref.length > 0 && ref.length % 60 === 0, `reference ${refPath} loaded (${ref.length} bytes, 60-byte frames)`);
const refF = new Float32Array(ref.buffer, ref.byteOffset, ref.length / 4);
const refI = new Int32Array(ref.buffer, ref.byteOffset, ref.length / 4);

const sceneText = readFileSync(join(demo, "scene.json"), "utf8");
const scene = JSON.parse(sceneText);
const files = {};
for (const f of readdirSync(demo)) if (/\.(wav|json|txt|rttm)$/.test(f) && f !== "scene.json") files[f] = readFileSync(join(demo, f));
const tracks = [];
for (const a of scene.agents) tracks.push(await S3Gaze.readWav(files[a.audio]));
const rates = tracks.map((t) => t.sampleRate);
const gaze = await S3Gaze.create({ scene: sceneText, files, sampleRate: rates, seed: 7, fps: 30, capacity: 64, lowLatency,
  ...(noFaceScan ? { faceScan: false } : {}) });
if (noFaceScan) console.log("info: faceScan: false");
check(Math.abs(gaze.latencySeconds - (lowLatency ? 2294 : 20854) / 16000) < 1e-12,
  `latencySeconds ${gaze.latencySeconds} (${lowLatency ? "low_latency_config" : "default_config"})`);
check(gaze.agentCount === 2 && gaze.agents.join() === "alice,bob", `session: agents ${gaze.agents.join(",")}`);

const n = gaze.agentCount;
const out = { head: [], eyeLeft: [], eyeRight: [], lookAt: [], blink: [], state: [], target: [] };
let first = null, sameObject = true, sameArrays = true, frameCount = 0;
const take = () => {
  const f = gaze.frames();
  if (first === null) first = { f, head: f.head, state: f.state };
  sameObject &&= f === first.f;
  sameArrays &&= f.head === first.head && f.state === first.state;
  for (let i = 0; i < f.count * n; ++i) {
    for (let c = 0; c < 3; ++c) out.head.push(f.head[3 * i + c]), out.lookAt.push(f.lookAt[3 * i + c]);
    for (let c = 0; c < 2; ++c) out.eyeLeft.push(f.eyeLeft[2 * i + c]), out.eyeRight.push(f.eyeRight[2 * i + c]);
    out.blink.push(f.blink[i]);
    out.state.push(f.state[i]);
    out.target.push(f.target[i]);
  }
  frameCount += f.count;
  return f.count;
};

const blocks = tracks.map((t) => Math.round(t.sampleRate / 100)); // 10 ms
const len = Math.min(...tracks.map((t) => t.samples.length / t.sampleRate));
const times = [];
const views = tracks.map((t) => t.samples);
for (let b = 0; (b + 1) * 0.01 <= len + 1e-9; ++b) {
  const t0 = performance.now();
  for (let a = 0; a < n; ++a) {
    const s = views[a].subarray(b * blocks[a], (b + 1) * blocks[a]);
    if (!gaze.pushAudio(a, s, rates[a])) throw new Error(`queue full at block ${b}`);
  }
  while (take() === gaze.capacity);
  times.push(performance.now() - t0);
}
// The tail (samples after the last whole 10 ms block), then finish.
for (let a = 0; a < n; ++a) {
  const rest = views[a].subarray(Math.floor(len * 100) * blocks[a]);
  if (rest.length) gaze.pushAudio(a, rest, rates[a]);
}
while (take() === gaze.capacity);
gaze.finish();
while (take() > 0);
check(sameObject && sameArrays, "frames() returns the same object and the same typed arrays every call");

const refFrames = ref.length / 60 / n;
check(frameCount === refFrames, `frame count ${frameCount} == native ${refFrames}`);
const m = Math.min(frameCount, refFrames) * n;
let stateDiff = 0, targetDiff = 0, maxAng = 0, maxLook = 0, maxBlink = 0, exact = 0;
const DEG = 180 / Math.PI;
for (let i = 0; i < m; ++i) {
  const r = 15 * i;
  let same = true;
  for (let c = 0; c < 3; ++c) {
    const d = Math.abs(out.head[3 * i + c] - refF[r + c]) * DEG;
    maxAng = Math.max(maxAng, d);
    same &&= d === 0;
    const l = Math.abs(out.lookAt[3 * i + c] - refF[r + 7 + c]);
    maxLook = Math.max(maxLook, l);
  }
  for (let c = 0; c < 2; ++c) {
    maxAng = Math.max(maxAng, Math.abs(out.eyeLeft[2 * i + c] - refF[r + 3 + c]) * DEG,
      Math.abs(out.eyeRight[2 * i + c] - refF[r + 5 + c]) * DEG);
    same &&= out.eyeLeft[2 * i + c] === refF[r + 3 + c] && out.eyeRight[2 * i + c] === refF[r + 5 + c];
  }
  maxBlink = Math.max(maxBlink, Math.abs(out.blink[i] - refF[r + 11]));
  if (out.state[i] !== refI[r + 13]) stateDiff++;
  if (out.target[i] !== refI[r + 14]) targetDiff++;
  if (same) exact++;
}
check(m > 0 && stateDiff === 0, `state identical on ${m - stateDiff}/${m} agent-frames`);
check(m > 0 && targetDiff === 0, `target identical on ${m - targetDiff}/${m} agent-frames`);
check(maxAng <= ANGLE_TOL_DEG, `max angle difference ${maxAng.toExponential(3)} deg <= ${ANGLE_TOL_DEG}`);
check(maxLook <= LOOK_TOL_M, `max look-at difference ${maxLook.toExponential(3)} m <= ${LOOK_TOL_M}`);
check(maxBlink <= BLINK_TOL, `max blink difference ${maxBlink.toExponential(3)} <= ${BLINK_TOL}`);
console.log(`info: head and eye angles bit-identical on ${exact}/${m} agent-frames`);
const sorted = times.slice().sort((a, b) => a - b);
const q = (p) => sorted[Math.min(sorted.length - 1, Math.floor(p * sorted.length))];
console.log(`info: Node wasm, 2 agents, per-10ms-block time: p50 ${(q(0.5) * 1000).toFixed(1)} us, p99 ${(q(0.99) * 1000).toFixed(1)} us, max ${(sorted[sorted.length - 1] * 1000).toFixed(0)} us over ${times.length} blocks`);
if (benchOut) writeFileSync(benchOut, JSON.stringify({ p50_us: q(0.5) * 1000, p99_us: q(0.99) * 1000, blocks: times.length, max_angle_deg: maxAng, exact, total: m }));
gaze.close();
if (failures) { console.error(`${failures} check(s) failed`); process.exit(1); }
console.log("parity: all checks passed");
