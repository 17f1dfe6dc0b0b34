// SPDX-License-Identifier: MIT
// The live page's processing worker (a dedicated module Worker): s3gaze WebAssembly runs here,
// off the main thread (which only draws). Blocks come straight from the AudioWorklet through a
// MessagePort (viewer/src/live-worklet.js); every block is timed here with performance.now()
// around the library's calls (both agents' pushAudio and frames()), acknowledged to the
// worklet when its frames are ready, and summarised to the page (one small message a block).
// For test runs (seconds > 0) it records the PCM it pushed, every frame and the per-block
// timings, and posts them to the page at the end (transferred, not copied).
import { S3Gaze, gateLeak } from "../../bindings/npm/src/index.mjs";

let gaze = null;
self.onmessage = async (e) => {
  const c = e.data;
  if (c.type !== "init") return;
  try {
    gaze = await S3Gaze.create({ scene: c.scene, sampleRate: c.rate, capacity: 64, faceScan: c.faceScan !== false,
      lowLatency: c.lowLatency === true });
  } catch (err) {
    self.postMessage({ type: "error", error: String((err && err.message) || err) });
    return;
  }
  run(c.port, c);
};

function run(port, { rate, seconds, gate, lateFrames }) {
  const n = Math.round(rate / 100);
  const total = seconds > 0 ? Math.ceil(seconds * 100) : 0; // blocks to process (test runs)
  const cap = Math.max(total, 1);
  const rec = total ? { mic: new Float32Array(cap * n), raw: new Float32Array(cap * n), tts: new Float32Array(cap * n) } : null;
  const maxFrames = Math.ceil(cap / 100 * gaze.fps) + 70, A = gaze.agentCount;
  const fr = total ? { head: new Float32Array(3 * A * maxFrames), eyeLeft: new Float32Array(2 * A * maxFrames),
    eyeRight: new Float32Array(2 * A * maxFrames), state: new Int32Array(A * maxFrames), speech: new Float32Array(A * maxFrames) } : null;
  const times = new Float64Array(cap), arrive = new Float64Array(cap), done = new Float64Array(cap);
  const end = new Float64Array(cap), ackLag = new Float64Array(cap).fill(-1);
  let blocks = 0, dropped = 0, lastEnd = -1, kept = 0, firstEnd = -1, late = 0, worstLag = 0;
  const ECHO_BLOCKS = 50; // 500 ms: an echo canceller's tail
  const ring = new Float32Array(ECHO_BLOCKS * n), energy = new Float64Array(ECHO_BLOCKS);
  const batch = new Float64Array(5); // per-block times posted to the page every 5 blocks
  const latest = { index: -1, head: [0, 0, 0], eye: [0, 0], blink: 0, state: 0, target: -1, userSpeech: 0 };

  const keep = (f) => {
    if (fr) {
      for (let k = 0; k < f.count && kept < maxFrames; ++k, ++kept) {
        const i = k * A, o = kept * A;
        fr.head.set(f.head.subarray(3 * i, 3 * i + 3 * A), 3 * o);
        fr.eyeLeft.set(f.eyeLeft.subarray(2 * i, 2 * i + 2 * A), 2 * o);
        fr.eyeRight.set(f.eyeRight.subarray(2 * i, 2 * i + 2 * A), 2 * o);
        fr.state.set(f.state.subarray(i, i + A), o);
        fr.speech.set(f.speech.subarray(i, i + A), o);
      }
    }
    if (f.count) {
      const i = (f.count - 1) * A + 1; // the avatar
      latest.index = f.first + f.count - 1;
      latest.head[0] = f.head[3 * i]; latest.head[1] = f.head[3 * i + 1]; latest.head[2] = f.head[3 * i + 2];
      latest.eye[0] = f.eyeLeft[2 * i]; latest.eye[1] = f.eyeLeft[2 * i + 1];
      latest.blink = f.blink[i]; latest.state = f.state[i]; latest.target = f.target[i]; latest.userSpeech = f.speech[i - 1];
    }
  };

  const finish = () => {
    port.onmessage = null;
    gaze.finish();
    for (let f = gaze.frames(); f.count > 0; f = gaze.frames()) keep(f);
    const out = { type: "done", rate, blocks, dropped, fps: gaze.fps, agents: A, frameCount: kept,
      crossOriginIsolated: self.crossOriginIsolated === true, stats: gaze.stats(),
      times, arrive, done, end, ackLag, timeOrigin: performance.timeOrigin };
    const transfer = [times.buffer, arrive.buffer, done.buffer, end.buffer, ackLag.buffer];
    if (rec) { Object.assign(out, rec); transfer.push(rec.mic.buffer, rec.raw.buffer, rec.tts.buffer); }
    if (fr) { out.frames = fr; transfer.push(fr.head.buffer, fr.eyeLeft.buffer, fr.eyeRight.buffer, fr.state.buffer, fr.speech.buffer); }
    gaze.close();
    self.postMessage(out, transfer);
  };

  port.onmessage = (e) => {
    const d = e.data;
    const t = performance.now();
    if (lastEnd >= 0 && d.end !== lastEnd + n) dropped++;
    lastEnd = d.end;
    if (firstEnd < 0) firstEnd = d.end;
    // The worklet's acknowledgement lags of earlier blocks, in context frames.
    for (let j = 0; j + 1 < d.acks.length; j += 2) {
      const a = Math.round((d.acks[j] - firstEnd) / n);
      if (a >= 0 && a < cap) { ackLag[a] = d.acks[j + 1]; if (a >= 100) { worstLag = Math.max(worstLag, d.acks[j + 1]); if (d.acks[j + 1] > lateFrames) late++; } }
    }
    const b = blocks;
    if (rec && b < cap) rec.raw.set(d.mic, b * n);
    // The residual-echo gate against the loudest of the character's last ECHO_BLOCKS blocks
    // (the echo reaches the microphone up to that much after the audio went out); the recorded
    // PCM is what was pushed.
    let en = 0;
    for (let i = 0; i < n; ++i) en += d.tts[i] * d.tts[i];
    ring.set(d.tts, (b % ECHO_BLOCKS) * n);
    energy[b % ECHO_BLOCKS] = en;
    if (gate) {
      let loud = b % ECHO_BLOCKS;
      for (let j = 0; j < ECHO_BLOCKS; ++j) if (energy[j] > energy[loud]) loud = j;
      gateLeak(d.mic, ring.subarray(loud * n, (loud + 1) * n));
    }
    // Timed: the library's calls only (both pushes, frames()), not the page's copies.
    let t0 = performance.now();
    if (!gaze.pushAudio(0, d.mic, rate) || !gaze.pushAudio(1, d.tts, rate)) dropped++;
    let f = gaze.frames();
    let dt = performance.now() - t0;
    for (;;) {
      keep(f);
      if (f.count < gaze.capacity) break;
      t0 = performance.now();
      f = gaze.frames();
      dt += performance.now() - t0;
    }
    const ready = performance.now();
    port.postMessage({ end: d.end }); // frames ready: acknowledged to the audio thread
    if (b < cap) {
      times[b] = dt; arrive[b] = t; done[b] = ready; end[b] = d.end;
      if (rec) { rec.mic.set(d.mic, b * n); rec.tts.set(d.tts, b * n); }
    }
    blocks++;
    batch[b % 5] = dt;
    if (blocks % 5 === 0) self.postMessage({ type: "blocks", blocks, dropped, late, worstLag, times: batch, latest });
    if (total && blocks >= total) finish();
  };
  self.postMessage({ type: "ready", fps: gaze.fps, latencySeconds: gaze.latencySeconds, crossOriginIsolated: self.crossOriginIsolated === true });
}
