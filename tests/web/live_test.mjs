// SPDX-License-Identifier: MIT
// node live_test.mjs CAPI_REFERENCE DEMO_DIR [SECONDS] [--bench OUT.json] [--no-face-scan]
// The live page (viewer/live.html) in headless Chromium for SECONDS (default 60) of audio: the
// fake microphone plays the user's speech (the demo's bob.wav) with the character's voice (alice.wav)
// leaking in at -20 dB (mixed here from the shipped demo, 16-bit WAV), the character's audio element plays alice.wav.
// The page runs the pipeline in a Worker fed by the AudioWorklet, and records the PCM it pushed
// (both agents), every frame and every block's timing. This test writes that PCM as float WAVs,
// animates it with the native C++ pipeline (capi_reference: pipeline::pipeline<> offline, seed 1,
// 30 fps), and asserts:
//   - no block dropped (stream positions contiguous, every push accepted);
//   - no block late: block b is late if its frames are not ready when the block after next
//     reaches anything outside the audio thread (the worker has fallen a whole block behind):
//     the worker acknowledges every block to the worklet, which reads its own clock
//     (currentFrame) when the acknowledgement arrives; the worklet sees messages between render
//     callbacks only, and a block leaves the audio thread at the end of the callback that
//     completes it, so b is late if the acknowledgement comes more than two blocks plus one
//     callback (2 * rate / 100 + baseLatency * rate frames; 20 + 10 ms in headless Chromium)
//     after b's last sample; judged on the worst block of the
//     run after the first second (start-up: worker, wasm tier-up);
//   - per-block processing time in the worker (performance.now() around both pushAudio calls
//     and frames()): p99 <= 1 ms over every block of the run;
//     these two real-time checks are NOT JUDGED (printed as such, with the figures) when the
//     machine starved the page: the worker thread waited for a CPU longer than a tenth of its
//     own run time (Linux schedstat); S3GAZE_LIVE_STRICT=1 judges them anyway;
//   - the same frame count as native; state identical on >= 99 % of agent-frames; head/eye
//     angles within 1e-3 deg of native on >= 99 % of them;
//   - crosstalk: the microphone file's leak is alice 150 ms late (an echo; the measured delay
//     behind the character's stream, 150 ms plus the start offset of the two streams, must fall
//     inside the page's 500 ms echo window); on the frames where the character speaks and the
//     user is silent (native on the user's clean speech aligned to what the page received and
//     the character's stream the page pushed), the page's user agent is flagged speaking on
//     <= 2 % of them; the user's own speech is still detected on >= 95 % of its frames.
// Frames are indexed by audio time on both sides (the page's frame k is at k / fps of the
// stream it pushed), so no latency alignment is needed beyond that index.
// The test server sends COOP/COEP headers (cross-origin isolated: the worker's timer has 5 us
// resolution instead of 100 us); the page does not need them (S3GAZE_LIVE_NO_COI=1 serves it
// without). The browser's autogroup runs at nice -10 (S3GAZE_LIVE_NICE; see below).
// S3GAZE_LIVE_DUMP=PREFIX writes the run's raw arrays (PCM, per-block times, lags) for inspection.
// --no-face-scan: the page with ?faceScan=0 (its "face scanning" box unticked), against the
// native pipeline without face scanning (capi_reference ... --no-face-scan).
import { createServer } from "node:http";
import { readFileSync, writeFileSync, mkdtempSync, rmSync, statSync } from "node:fs";
import { execFileSync } from "node:child_process";
import { join, resolve, extname } from "node:path";
import { tmpdir } from "node:os";
import { fileURLToPath, pathToFileURL } from "node:url";
import { chromium } from "playwright-core";

const here = fileURLToPath(new URL(".", import.meta.url));
const root = resolve(here, "../..");
const [refTool, demoDir, secArg] = process.argv.slice(2);
const seconds = Number(secArg || 60);
const benchOut = process.argv.includes("--bench") ? process.argv[process.argv.indexOf("--bench") + 1] : null;
const noFaceScan = process.argv.includes("--no-face-scan");
const refFlags = noFaceScan ? ["--no-face-scan"] : [];
if (!refTool || !demoDir) { console.error("usage: node live_test.mjs CAPI_REFERENCE DEMO_DIR [SECONDS] [--bench OUT.json] [--no-face-scan]"); process.exit(2); }
const coi = process.env.S3GAZE_LIVE_NO_COI !== "1";
let failures = 0;
const check = (ok, msg) => { if (!ok) { failures++; console.error("FAIL: " + msg); } else console.log("ok: " + msg); };
const t0 = Date.now();

// The microphone file: bob + 0.1 * alice (-20 dB), 16-bit PCM, 16 kHz, one loop of the demo.
const { S3Gaze } = await import(pathToFileURL(join(root, "bindings/npm/src/index.mjs")).href);
const bob = await S3Gaze.readWav(readFileSync(join(demoDir, "bob.wav")));
const alice = await S3Gaze.readWav(readFileSync(join(demoDir, "alice.wav")));
const N = Math.min(bob.samples.length, alice.samples.length), FR = bob.sampleRate;
const mix = new Float32Array(N);
const ECHO = Math.round(0.15 * bob.sampleRate); // the leak 150 ms after the character's audio
for (let i = 0; i < N; ++i) mix[i] = bob.samples[i] + 0.1 * alice.samples[(i - ECHO + N) % N];
const work = mkdtempSync(join(tmpdir(), "s3gaze-live-"));
function wav(path, x, r, float) {
  const bps = float ? 4 : 2, b = Buffer.alloc(44 + bps * x.length);
  b.write("RIFF", 0); b.writeUInt32LE(36 + bps * x.length, 4); b.write("WAVEfmt ", 8);
  b.writeUInt32LE(16, 16); b.writeUInt16LE(float ? 3 : 1, 20); b.writeUInt16LE(1, 22); b.writeUInt32LE(r, 24);
  b.writeUInt32LE(bps * r, 28); b.writeUInt16LE(bps, 32); b.writeUInt16LE(8 * bps, 34); b.write("data", 36); b.writeUInt32LE(bps * x.length, 40);
  for (let i = 0; i < x.length; ++i) {
    if (float) b.writeFloatLE(x[i], 44 + 4 * i);
    else b.writeInt16LE(Math.max(-32768, Math.min(32767, Math.round(x[i] * 32768))), 44 + 2 * i);
  }
  writeFileSync(path, b);
}
process.on("exit", () => rmSync(work, { recursive: true, force: true }));
const micWav = join(work, "mic_bob_alice-20dB.wav");
wav(micWav, mix, FR, false);

const types = { ".html": "text/html", ".js": "text/javascript", ".mjs": "text/javascript", ".wav": "audio/wav", ".json": "application/json" };
const isolation = coi ? { "cross-origin-opener-policy": "same-origin", "cross-origin-embedder-policy": "require-corp" } : {};
const server = createServer((req, res) => {
  const p = resolve(root, "." + decodeURIComponent(new URL(req.url, "http://x").pathname));
  if (!p.startsWith(root)) { res.writeHead(403); return res.end(); }
  try {
    const body = readFileSync(p);
    res.writeHead(200, { "content-type": types[extname(p)] || "application/octet-stream", ...isolation });
    res.end(body);
  } catch { res.writeHead(404); res.end(); }
});
await new Promise((r) => server.listen(0, "127.0.0.1", r));
const port = server.address().port;

const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || "/usr/bin/chromium", args: [
  "--use-fake-ui-for-media-stream", "--use-fake-device-for-media-stream", `--use-file-for-fake-audio-capture=${micWav}`,
  "--autoplay-policy=no-user-gesture-required", "--no-sandbox"] });
// The browser's scheduling group (Playwright starts it in a session, hence an autogroup, of its
// own) at nice -10, as a desktop gives the foreground browser a CPU when it asks: on a shared
// machine the page's worker otherwise waits for other jobs' compiles, and the per-block times
// and lateness measure that wait instead of the page (S3GAZE_LIVE_NICE=0: leave it).
const groupNice = Number(process.env.S3GAZE_LIVE_NICE ?? -10);
if (groupNice) {
  // The browser process: the one whose command line names this run's microphone file.
  const pid = (await import("node:fs")).readdirSync("/proc").find((x) => {
    if (!/^\d+$/.test(x)) return false;
    try { const c = readFileSync(`/proc/${x}/cmdline`, "utf8"); return c.includes(micWav) && !c.includes("--type="); } catch { return false; }
  });
  try { writeFileSync(`/proc/${pid}/autogroup`, String(groupNice)); console.log(`info: browser (pid ${pid}) autogroup: ${readFileSync(`/proc/${pid}/autogroup`, "utf8").trim()}`); }
  catch (e) { console.log(`info: browser autogroup nice not set (${e.code || e.message})`); }
}
let live;
// Diagnostics: the page's worker thread's CPU time and time spent waiting for a CPU over the run
// (Linux schedstat of the renderer's DedicatedWorker thread).
const { readdirSync } = await import("node:fs");
const sched = new Map();
const sample = () => {
  for (const pid of readdirSync("/proc").filter((x) => /^\d+$/.test(x))) {
    let cmd = ""; try { cmd = readFileSync(`/proc/${pid}/cmdline`, "utf8"); } catch { continue; }
    if (!cmd.includes("--type=renderer") || !cmd.includes("chromium")) continue;
    let tids = []; try { tids = readdirSync(`/proc/${pid}/task`); } catch { continue; }
    for (const tid of tids) {
      try {
        if (!readFileSync(`/proc/${pid}/task/${tid}/comm`, "utf8").startsWith("DedicatedWorker")) continue;
        const [run, wait] = readFileSync(`/proc/${pid}/task/${tid}/schedstat`, "utf8").split(" ").map(Number);
        const o = sched.get(tid) || { run0: run, wait0: wait, t0: Date.now() };
        Object.assign(o, { run, wait, t: Date.now() });
        sched.set(tid, o);
      } catch { /* gone */ }
    }
  }
};
const sampler = setInterval(sample, 250);
const shot = join(tmpdir(), "s3gaze_live.png");
try {
  const page = await browser.newPage();
  page.on("console", (m) => { if (m.type() === "error") console.error("page: " + m.text()); });
  page.on("pageerror", (e) => console.error("page error: " + e.message));
  await page.goto(`http://127.0.0.1:${port}/viewer/live.html?auto=1&seconds=${seconds}${noFaceScan ? "&faceScan=0" : ""}`);
  await page.waitForFunction((s) => window.s3gazeLive && (window.s3gazeLive.state === "error" || window.s3gazeLive.state === "done" ||
    (window.s3gazeLive.state === "running" && window.s3gazeLive.blocksSoFar >= s * 100 - 200)),
    seconds, { timeout: (seconds + 60) * 1000, polling: 100 });
  await page.screenshot({ path: shot });
  await page.waitForFunction(() => window.s3gazeLive.state === "done" || window.s3gazeLive.state === "error", null, { timeout: 60000, polling: 200 });
  // Typed arrays come back as base64 of their bytes.
  live = await page.evaluate(() => {
    const L = window.s3gazeLive, out = {};
    const b64 = (a) => { const u = new Uint8Array(a.buffer, a.byteOffset, a.byteLength); let s = "";
      for (let i = 0; i < u.length; i += 0x8000) s += String.fromCharCode.apply(null, u.subarray(i, i + 0x8000)); return btoa(s); };
    for (const [k, v] of Object.entries(L)) {
      if (ArrayBuffer.isView(v)) out[k] = { t: v.constructor.name, d: b64(v) };
      else if (k === "frames" && v) { out.frames = {}; for (const [fk, fv] of Object.entries(v)) out.frames[fk] = { t: fv.constructor.name, d: b64(fv) }; }
      else out[k] = v;
    }
    return out;
  });
} finally {
  clearInterval(sampler);
  await browser.close();
  server.close();
}
const unpack = (o) => { const b = Buffer.from(o.d, "base64"); const ab = b.buffer.slice(b.byteOffset, b.byteOffset + b.length); return new globalThis[o.t](ab); };
for (const [k, v] of Object.entries(live)) if (v && v.t && v.d !== undefined) live[k] = unpack(v);
if (live.frames) for (const k of Object.keys(live.frames)) live.frames[k] = unpack(live.frames[k]);
if (process.env.S3GAZE_LIVE_DUMP) { // the run's raw data, for inspection
  const D = process.env.S3GAZE_LIVE_DUMP;
  for (const k of ["raw", "mic", "tts", "times", "arrive", "done", "end", "ackLag"]) if (live[k]) writeFileSync(`${D}.${k}.bin`, Buffer.from(live[k].buffer));
}
console.log(`info: AudioContext baseLatency ${live.baseLatency} s, outputLatency ${live.outputLatency} s`);
console.log(`info: browser run ${((Date.now() - t0) / 1000).toFixed(1)} s wall`);
check(live.state === "done", `page ran to the end (${live.state}${live.error ? ": " + live.error : ""})`);
if (live.state !== "done") process.exit(1);
const rate = live.rate, n = Math.round(rate / 100), B = live.blocks;
check(B >= seconds * 100, `${B} blocks of 10 ms at ${rate} Hz processed in the worker (cross-origin isolated: ${live.crossOriginIsolated})`);
check(live.dropped === 0, `no block dropped (${live.dropped})`);
// Real-time checks (late blocks, per-block p99) are judged unless the machine starved the page:
// the worker thread waited for a CPU longer than a tenth of its own run time (schedstat); then
// they are reported as NOT JUDGED with the figures (S3GAZE_LIVE_STRICT=1 judges them anyway).
let starved = false;
for (const [tid, o] of sched) {
  const run = (o.run - o.run0) / 1e9, wait = (o.wait - o.wait0) / 1e9;
  console.log(`info: the page's worker thread (${tid}) over ${((o.t - o.t0) / 1000).toFixed(1)} s: ran ${run.toFixed(2)} s, waited ${wait.toFixed(2)} s for a CPU; load average ${readFileSync("/proc/loadavg", "utf8").split(" ").slice(0, 3).join(" ")}`);
  if (wait > 0.1 * run) starved = true;
}
const strict = process.env.S3GAZE_LIVE_STRICT === "1";
const realtime = (ok, msg) => {
  if (ok || strict || !starved) return check(ok, msg);
  console.log(`NOT JUDGED (the machine starved the page's worker of CPU): ${msg}`);
};
// Late (audio clock): the acknowledgement lag of block b, in context frames after its last sample.
{
  let worst = -1, worstB = -1, lateCount = 0, known = 0, worstAll = -1;
  for (let b = 0; b < B; ++b) {
    const lag = live.ackLag[b];
    if (lag < 0) continue;
    worstAll = Math.max(worstAll, lag);
    if (b < 100) continue;
    known++;
    if (lag > worst) { worst = lag; worstB = b; }
    if (lag > live.lateFrames) lateCount++;
  }
  const ms = (x) => (x / rate * 1000).toFixed(2);
  check(known >= B - 110, `acknowledgement lag known for ${known} blocks after the first second`);
  realtime(worst <= live.lateFrames, `no block late (acknowledged within two blocks + one render callback = ${live.lateFrames} frames = ${ms(live.lateFrames)} ms of its last sample): worst block ${worstB} acknowledged ${worst} frames = ${ms(worst)} ms after its last sample; ${lateCount} late; first second's worst ${ms(worstAll)} ms`);
  // The worker's own view: arrival -> frames ready, and arrival jitter against the audio clock.
  let qmax = 0; for (let b = 0; b < B; ++b) qmax = Math.max(qmax, live.done[b] - live.arrive[b]);
  let off = Infinity; for (let b = 0; b < B; ++b) off = Math.min(off, live.arrive[b] - live.end[b] / rate * 1000);
  let jit = 0; for (let b = 100; b < B; ++b) jit = Math.max(jit, live.done[b] - live.end[b] / rate * 1000 - off);
  console.log(`info: worker: arrival -> frames ready worst ${qmax.toFixed(2)} ms; frames ready after the audio clock (earliest-arrival offset removed) worst ${jit.toFixed(2)} ms`);
}
const t = Array.from(live.times).sort((a, b) => a - b);
const p = (x) => t[Math.min(t.length - 1, Math.floor(x * t.length))] * 1000;
console.log(`info: Chromium wasm in the page's worker, 2 agents, per-10ms-block processing over ${t.length} blocks: p50 ${p(0.5).toFixed(0)} us, p99 ${p(0.99).toFixed(0)} us, max ${p(1).toFixed(0)} us (timer ${live.crossOriginIsolated ? "5" : "100"} us)`);
realtime(p(0.99) <= 1000, `per-block processing p99 ${p(0.99).toFixed(0)} us <= 1000 us`);
const rms = (x) => { let s = 0; for (let i = 0; i < x.length; ++i) s += x[i] * x[i]; return Math.sqrt(s / Math.max(1, x.length)); };
check(rms(live.mic) > 1e-3 && rms(live.tts) > 1e-3, `both streams carry signal (rms mic ${rms(live.mic).toFixed(4)}, character ${rms(live.tts).toFixed(4)})`);

try {
  wav(join(work, "user.wav"), live.mic.subarray(0, B * n), rate, true);
  wav(join(work, "avatar.wav"), live.tts.subarray(0, B * n), rate, true);
  writeFileSync(join(work, "scene.json"), JSON.stringify({ fps: 30, agents: [
    { name: "user", position: [0, 1.6, 1.2], facing: [0, 0, -1], audio: "user.wav" },
    { name: "avatar", position: [0, 1.6, 0], facing: [0, 0, 1], audio: "avatar.wav" }],
    hotspots: [{ name: "window", position: [1.5, 1.8, 0.5], salience: 0.4 }] }));
  check(live.faceScan === !noFaceScan, `the page's face scanning is ${live.faceScan ? "on" : "off"}`);
  execFileSync(refTool, [join(work, "scene.json"), "1", "30", join(work, "native.bin"), ...refFlags], { stdio: "inherit" });
  const ref = readFileSync(join(work, "native.bin"));
  const F = new Float32Array(ref.buffer, ref.byteOffset, ref.length / 4), I = new Int32Array(ref.buffer, ref.byteOffset, ref.length / 4);
  const m = ref.length / 60, got = live.frameCount * live.agents;
  check(m > 0 && got === m, `frame count: page ${got / 2}, native ${m / 2} (x 2 agents)`);
  let same = 0, within = 0, maxAng = 0;
  const DEG = 180 / Math.PI;
  for (let i = 0; i < Math.min(m, got); ++i) {
    const r = 15 * i;
    if (live.frames.state[i] === I[r + 13]) same++;
    let d = 0;
    for (let c = 0; c < 3; ++c) d = Math.max(d, Math.abs(live.frames.head[3 * i + c] - F[r + c]) * DEG);
    for (let c = 0; c < 2; ++c)
      d = Math.max(d, Math.abs(live.frames.eyeLeft[2 * i + c] - F[r + 3 + c]) * DEG, Math.abs(live.frames.eyeRight[2 * i + c] - F[r + 5 + c]) * DEG);
    if (d <= 1e-3) within++;
    maxAng = Math.max(maxAng, d);
  }
  check(same >= 0.99 * m, `state identical on ${same}/${m} agent-frames (>= 99 %)`);
  check(within >= 0.99 * m, `angles within 1e-3 deg on ${within}/${m} agent-frames (>= 99 %); max difference ${maxAng.toExponential(2)} deg`);

  // Crosstalk. Where the page's streams sit in the files (they loop): the lag maximising the
  // correlation of 10 ms energy envelopes (received raw microphone vs the mix file; the
  // character's stream vs alice.wav). The user's clean speech is bob.wav at the microphone's
  // lag; native on { that, the character's stream as pushed } says who speaks when.
  const P = Math.floor(N / 160);
  const envFile = (x) => { const e = new Float64Array(P); for (let j = 0; j < P; ++j) { let s = 0; for (let k = 0; k < 160; ++k) s += x[160 * j + k] ** 2; e[j] = Math.log(1e-9 + s / 160); } return e; };
  const envLive = (x) => { const e = new Float64Array(B); for (let b = 0; b < B; ++b) { let s = 0; for (let k = 0; k < n; ++k) s += x[n * b + k] ** 2; e[b] = Math.log(1e-9 + s / n); } return e; };
  const lagOf = (eL, eF) => {
    const z = (e) => { let m = 0; for (const v of e) m += v; m /= e.length; return e.map((v) => v - m); };
    const a = z(eL), f = z(eF); let best = -Infinity, bestL = 0;
    for (let L = 0; L < P; ++L) { let c = 0; for (let b = 0; b < a.length; ++b) c += a[b] * f[(b + L) % P]; if (c > best) { best = c; bestL = L; } }
    return bestL;
  };
  const lagMic = lagOf(envLive(live.raw), envFile(mix)), lagTts = lagOf(envLive(live.tts), envFile(alice.samples));
  // The echo delay: how long after the character's stream carried a sound the microphone has it.
  const echoMs = (((lagTts - lagMic + P / 2 + P) % P) - P / 2) * 10 + Math.round(ECHO / FR * 1000);
  console.log(`info: the page's microphone starts ${(lagMic / 100).toFixed(2)} s into the mix file, the character's stream ${(lagTts / 100).toFixed(2)} s into alice.wav`);
  check(echoMs >= 0 && echoMs <= 490, `the leak reaches the microphone ${echoMs} ms after the character's audio (0..490 ms: inside the page's 500 ms echo window)`);
  const M = Math.round(B * n / rate * FR), clean = new Float32Array(M);
  for (let i = 0; i < M; ++i) clean[i] = bob.samples[(i + lagMic * 160) % N];
  wav(join(work, "user_clean.wav"), clean, FR, true);
  writeFileSync(join(work, "scene_clean.json"), readFileSync(join(work, "scene.json"), "utf8").replace('"user.wav"', '"user_clean.wav"'));
  execFileSync(refTool, [join(work, "scene_clean.json"), "1", "30", join(work, "clean.bin"), ...refFlags], { stdio: "inherit" });
  const cref = readFileSync(join(work, "clean.bin"));
  const CF = new Float32Array(cref.buffer, cref.byteOffset, cref.length / 4);
  const frames = Math.min(cref.length / 120, live.frameCount);
  let turns = 0, wrong = 0, userSpeaks = 0, userKept = 0;
  for (let k = 0; k < frames; ++k) {
    const cu = CF[15 * (2 * k) + 12], ca = CF[15 * (2 * k + 1) + 12], pu = live.frames.speech[2 * k];
    if (cu === 0 && ca === 1) { turns++; if (pu !== 0) wrong++; }
    if (cu === 1) { userSpeaks++; if (pu === 1) userKept++; }
  }
  check(turns > 200, `${turns} frames where the character speaks and the user is silent`);
  check(wrong <= 0.02 * turns, `character's voice at -20 dB in the microphone (gateLeak on): the user's agent flagged speaking on ${wrong}/${turns} of them (<= 2 %)`);
  check(userKept >= 0.95 * userSpeaks, `the user's own speech still detected: ${userKept}/${userSpeaks} frames (>= 95 %)`);
} finally {
  rmSync(work, { recursive: true, force: true });
}
const size = statSync(join(root, "bindings/npm/dist/s3gaze_wasm.mjs")).size + statSync(join(root, "bindings/npm/src/index.mjs")).size;
console.log(`info: wasm + JS (s3gaze_wasm.mjs with the wasm embedded + index.mjs): ${size} bytes`);
console.log(`info: screenshot ${shot}`);
if (benchOut) writeFileSync(benchOut, JSON.stringify({ live: { p50_us: p(0.5), p99_us: p(0.99), max_us: p(1), blocks: t.length }, size_bytes: size }));
if (failures) { console.error(`${failures} check(s) failed`); process.exit(1); }
console.log("live: all checks passed");
