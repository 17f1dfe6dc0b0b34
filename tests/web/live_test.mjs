// SPDX-License-Identifier: MIT
// node live_test.mjs CAPI_REFERENCE MIC.wav [SECONDS] [--bench OUT.json]
// The live page (viewer/live.html) in headless Chromium with a fake microphone playing MIC.wav
// and the demo's alice.wav as the character's audio element, for SECONDS (default 20) of audio.
// The page records the PCM it received (both agents) and every frame it computed; this test
// writes that PCM as float WAVs, animates it with the native C++ pipeline (capi_reference:
// pipeline::pipeline<> offline, seed 1, 30 fps), and asserts:
//   - no block dropped (stream positions contiguous, every push accepted); no block processed
//     more than 0.25 s after the audio thread completed it (after the first second);
//   - the same frame count; state identical on >= 99 % of agent-frames (measured: all);
//     head/eye angles within 1e-3 deg of the native frames on >= 99 % of them.
// Frames are indexed by audio time on both sides (the page's frame k is at k / fps of the
// stream it pushed), so no latency alignment is needed beyond that index.
// Prints the per-10 ms-block processing time (push of 2 agents + frames()) p50/p99 in Chromium.
import { createServer } from "node:http";
import { readFileSync, writeFileSync, mkdtempSync, rmSync, statSync } from "node:fs";
import { execFileSync } from "node:child_process";
import { join, resolve, extname } from "node:path";
import { tmpdir } from "node:os";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";

const here = fileURLToPath(new URL(".", import.meta.url));
const root = resolve(here, "../..");
const [refTool, micWav, secArg] = process.argv.slice(2);
const seconds = Number(secArg || 20);
const benchOut = process.argv.includes("--bench") ? process.argv[process.argv.indexOf("--bench") + 1] : null;
if (!refTool || !micWav) { console.error("usage: node live_test.mjs CAPI_REFERENCE MIC.wav [SECONDS]"); process.exit(2); }
let failures = 0;
const check = (ok, msg) => { if (!ok) { failures++; console.error("FAIL: " + msg); } else console.log("ok: " + msg); };

const types = { ".html": "text/html", ".js": "text/javascript", ".mjs": "text/javascript", ".wav": "audio/wav", ".json": "application/json" };
const server = createServer((req, res) => {
  const p = resolve(root, "." + decodeURIComponent(new URL(req.url, "http://x").pathname));
  if (!p.startsWith(root)) { res.writeHead(403); return res.end(); }
  try {
    const body = readFileSync(p);
    res.writeHead(200, { "content-type": types[extname(p)] || "application/octet-stream" });
    res.end(body);
  } catch { res.writeHead(404); res.end(); }
});
await new Promise((r) => server.listen(0, "127.0.0.1", r));
const port = server.address().port;

const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || "/usr/bin/chromium", args: [
  "--use-fake-ui-for-media-stream", "--use-fake-device-for-media-stream", `--use-file-for-fake-audio-capture=${resolve(micWav)}`,
  "--autoplay-policy=no-user-gesture-required", "--no-sandbox"] });
let live;
try {
  const page = await browser.newPage();
  page.on("console", (m) => { if (m.type() === "error") console.error("page: " + m.text()); });
  await page.goto(`http://127.0.0.1:${port}/viewer/live.html?auto=1&seconds=${seconds}`);
  await page.waitForFunction(() => window.s3gazeLive && (window.s3gazeLive.state === "done" || window.s3gazeLive.state === "error"),
    null, { timeout: (seconds + 60) * 1000, polling: 500 });
  await page.screenshot({ path: join(tmpdir(), "s3gaze_live.png") });
  live = await page.evaluate(() => window.s3gazeLive);
  // Throughput in the same page, off the real-time path: a fresh session fed the recorded PCM as
  // fast as it goes, each 10 ms block (2 agents + frames()) timed, and 100-block batches timed
  // (performance.now() is coarsened to 100 us in a page without cross-origin isolation, so the
  // batch mean is the precise figure).
  if (live.state === "done") live.bench = await page.evaluate(async () => {
    const { S3Gaze } = await import("/bindings/npm/src/index.mjs");
    const L = window.s3gazeLive, rate = L.rate, n = Math.round(rate / 100);
    const mic = Float32Array.from(L.mic), tts = Float32Array.from(L.tts);
    const g = await S3Gaze.create({ scene: { agents: [
      { name: "user", position: [0, 1.6, 1.2], facing: [0, 0, -1] }, { name: "avatar", position: [0, 1.6, 0], facing: [0, 0, 1] }] },
      sampleRate: rate });
    const blocks = Math.floor(mic.length / n), per = new Float64Array(blocks), batches = [];
    let tb = performance.now();
    for (let b = 0; b < blocks; ++b) {
      const t0 = performance.now();
      g.pushAudio(0, mic.subarray(b * n, (b + 1) * n), rate);
      g.pushAudio(1, tts.subarray(b * n, (b + 1) * n), rate);
      while (g.frames().count === g.capacity);
      per[b] = performance.now() - t0;
      if ((b + 1) % 100 === 0) { const t = performance.now(); batches.push((t - tb) / 100); tb = t; }
    }
    g.close();
    return { per: Array.from(per), batches };
  });
} finally {
  await browser.close();
  server.close();
}
check(live.state === "done", `page ran to the end (${live.state}${live.error ? ": " + live.error : ""})`);
if (live.state !== "done") process.exit(1);
const rate = live.rate, n = Math.round(rate / 100);
check(live.blocks >= seconds * 100, `${live.blocks} blocks of 10 ms at ${rate} Hz received`);
check(live.dropped === 0, `no block dropped (${live.dropped})`);
// Late: a block processed more than LATE_S after the audio thread completed it. Blocks queue in
// the worklet's message port (none is lost when the main thread is slow), so lateness adds to
// the latency of the frames; LATE_S = 0.25 s is a fifth of the default pipeline's 1.3 s. The
// first second (page start-up, wasm warm-up) is reported, not judged.
const LATE_S = 0.25;
const late = live.delays.slice(100).filter((d) => d > LATE_S).length;
const worstAfter = Math.max(...live.delays.slice(100));
check(late === 0, `no block late after the first second: worst delay audio thread -> processing ${(worstAfter * 1000).toFixed(1)} ms (<= ${LATE_S * 1000} ms); whole run ${(live.worstDelay * 1000).toFixed(1)} ms`);
const rms = (x) => Math.sqrt(x.reduce((s, v) => s + v * v, 0) / Math.max(1, x.length));
check(rms(live.mic) > 1e-3 && rms(live.tts) > 1e-3, `both streams carry signal (rms mic ${rms(live.mic).toFixed(4)}, character ${rms(live.tts).toFixed(4)})`);

// The received PCM as 32-bit float WAVs, and the scene the page used.
function wavF32(path, x, r) {
  const b = Buffer.alloc(44 + 4 * x.length);
  b.write("RIFF", 0); b.writeUInt32LE(36 + 4 * x.length, 4); b.write("WAVEfmt ", 8);
  b.writeUInt32LE(16, 16); b.writeUInt16LE(3, 20); b.writeUInt16LE(1, 22); b.writeUInt32LE(r, 24);
  b.writeUInt32LE(4 * r, 28); b.writeUInt16LE(4, 32); b.writeUInt16LE(32, 34); b.write("data", 36); b.writeUInt32LE(4 * x.length, 40);
  for (let i = 0; i < x.length; ++i) b.writeFloatLE(x[i], 44 + 4 * i);
  writeFileSync(path, b);
}
const work = mkdtempSync(join(tmpdir(), "s3gaze-live-"));
try {
  wavF32(join(work, "user.wav"), live.mic, rate);
  wavF32(join(work, "avatar.wav"), live.tts, rate);
  writeFileSync(join(work, "scene.json"), JSON.stringify({ fps: 30, agents: [
    { name: "user", position: [0, 1.6, 1.2], facing: [0, 0, -1], audio: "user.wav" },
    { name: "avatar", position: [0, 1.6, 0], facing: [0, 0, 1], audio: "avatar.wav" }],
    hotspots: [{ name: "window", position: [1.5, 1.8, 0.5], salience: 0.4 }] }));
  execFileSync(refTool, [join(work, "scene.json"), "1", "30", join(work, "native.bin")], { stdio: "inherit" });
  const ref = readFileSync(join(work, "native.bin"));
  const F = new Float32Array(ref.buffer, ref.byteOffset, ref.length / 4), I = new Int32Array(ref.buffer, ref.byteOffset, ref.length / 4);
  const m = ref.length / 60, got = live.frames.state.length;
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
} finally {
  rmSync(work, { recursive: true, force: true });
}
const t = live.times.slice().sort((a, b) => a - b);
const p = (x) => t[Math.min(t.length - 1, Math.floor(x * t.length))] * 1000;
console.log(`info: Chromium wasm, 2 agents, per-10ms-block time over ${t.length} blocks: p50 ${p(0.5).toFixed(0)} us, p99 ${p(0.99).toFixed(0)} us, max ${p(1).toFixed(0)} us`);
if (live.bench) {
  const b = live.bench.per.slice().sort((x, y) => x - y), m = live.bench.batches.slice().sort((x, y) => x - y);
  const pb = (x) => b[Math.min(b.length - 1, Math.floor(x * b.length))] * 1000;
  const mean = live.bench.per.reduce((s, v) => s + v, 0) / b.length * 1000;
  console.log(`info: Chromium wasm, 2 agents, as fast as it goes over ${b.length} blocks: per-block p50 ${pb(0.5).toFixed(0)} us, p99 ${pb(0.99).toFixed(0)} us (100 us timer); mean ${mean.toFixed(1)} us; 100-block batch means: median ${(m[m.length >> 1] * 1000).toFixed(1)} us, worst ${(m[m.length - 1] * 1000).toFixed(1)} us`);
  live.benchSummary = { p50_us: pb(0.5), p99_us: pb(0.99), mean_us: mean, batch_median_us: m[m.length >> 1] * 1000, batch_worst_us: m[m.length - 1] * 1000 };
}
const size = statSync(join(root, "bindings/npm/dist/s3gaze_wasm.mjs")).size + statSync(join(root, "bindings/npm/src/index.mjs")).size;
console.log(`info: wasm + JS (s3gaze_wasm.mjs with the wasm embedded + index.mjs): ${size} bytes`);
console.log(`info: screenshot ${join(tmpdir(), "s3gaze_live.png")}`);
if (benchOut) writeFileSync(benchOut, JSON.stringify({ live: { p50_us: p(0.5), p99_us: p(0.99), max_us: p(1), blocks: t.length }, bench: live.benchSummary, size_bytes: size }));
if (failures) { console.error(`${failures} check(s) failed`); process.exit(1); }
console.log("live: all checks passed");
