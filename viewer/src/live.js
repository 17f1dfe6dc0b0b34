// SPDX-License-Identifier: MIT
// The live page (viewer/live.html): microphone (agent 0, "user") and the character's audio element
// (agent 1, "avatar") -> AudioWorklet (10 ms blocks) -> s3gaze WebAssembly on the main thread ->
// a 2D drawing of the character's head and eyes, with the latency and per-block times.
// window.s3gazeLive exposes the run for the browser test (tests/web/live_test.mjs): the PCM the
// page received, every frame, the per-block times, dropped blocks and the worst queue delay.
import { S3Gaze, gateLeak } from "../../bindings/npm/src/index.mjs";

const q = new URLSearchParams(location.search);
const seconds = Number(q.get("seconds") || 0);
const ttsUrl = q.get("tts") || "../examples/data/demo/alice.wav";
const gate = q.get("gate") !== "0"; // the residual-echo gate on the microphone (gateLeak)
const statsEl = document.getElementById("stats");
const canvas = document.getElementById("view");
const g2 = canvas.getContext("2d");
const tts = document.getElementById("tts");
tts.src = ttsUrl;

const scene = { agents: [
  { name: "user", position: [0, 1.6, 1.2], facing: [0, 0, -1] },
  { name: "avatar", position: [0, 1.6, 0], facing: [0, 0, 1] }],
  hotspots: [{ name: "window", position: [1.5, 1.8, 0.5], salience: 0.4 }] };

const live = (window.s3gazeLive = { state: "idle", error: null });

async function start() {
  document.getElementById("start").disabled = true;
  try {
    const ctx = new AudioContext({ latencyHint: "interactive" });
    const rate = ctx.sampleRate;
    const mic = await navigator.mediaDevices.getUserMedia({ audio: { echoCancellation: true, noiseSuppression: false, autoGainControl: false } });
    await ctx.audioWorklet.addModule(new URL("./live-worklet.js", import.meta.url));
    const gaze = await S3Gaze.create({ scene, sampleRate: rate, capacity: 64 });
    const tap = new AudioWorkletNode(ctx, "s3gaze-tap", { numberOfInputs: 2, numberOfOutputs: 1, outputChannelCount: [1] });
    ctx.createMediaStreamSource(mic).connect(tap, 0, 0);
    ctx.createMediaElementSource(tts).connect(tap, 0, 1);
    tap.connect(ctx.destination);
    const n = Math.round(rate / 100);
    const cap = seconds > 0 ? Math.ceil(seconds * 100) + 10 : 0; // blocks recorded (test runs)
    const rec = cap ? { mic: new Float32Array(cap * n), tts: new Float32Array(cap * n) } : null;
    const frames = { head: [], eyeLeft: [], eyeRight: [], lookAt: [], blink: [], state: [], target: [] };
    const times = new Float64Array(Math.max(cap, 1));
    const recent = new Float64Array(500);
    const delays = new Float64Array(Math.max(cap, 1));
    let blocks = 0, dropped = 0, worstDelay = 0, lastFrame = -1, latest = null, latestIndex = -1;
    Object.assign(live, { state: "running", rate, frames, latencySeconds: gaze.latencySeconds });

    const keep = (f) => {
      for (let k = 0; k < f.count; ++k) {
        if (rec) {
          for (let a = 0; a < f.agents; ++a) {
            const i = k * f.agents + a;
            for (let c = 0; c < 3; ++c) frames.head.push(f.head[3 * i + c]), frames.lookAt.push(f.lookAt[3 * i + c]);
            for (let c = 0; c < 2; ++c) frames.eyeLeft.push(f.eyeLeft[2 * i + c]), frames.eyeRight.push(f.eyeRight[2 * i + c]);
            frames.blink.push(f.blink[i]);
            frames.state.push(f.state[i]);
            frames.target.push(f.target[i]);
          }
        }
      }
      if (f.count) {
        latestIndex = f.first + f.count - 1;
        const i = (f.count - 1) * f.agents + 1; // the avatar
        latest = { head: [f.head[3 * i], f.head[3 * i + 1], f.head[3 * i + 2]], eyeL: [f.eyeLeft[2 * i], f.eyeLeft[2 * i + 1]],
          blink: f.blink[i], state: f.state[i], target: f.target[i], userSpeech: f.speech[i - 1] };
      }
    };

    const finish = () => {
      tap.port.onmessage = null;
      gaze.finish();
      for (let f = gaze.frames(); f.count > 0; f = gaze.frames()) keep(f);
      mic.getTracks().forEach((t) => t.stop());
      ctx.close();
      Object.assign(live, { state: "done", blocks, dropped, worstDelay, times: Array.from(times.subarray(0, blocks)),
        delays: Array.from(delays.subarray(0, Math.min(blocks, delays.length))), mic: rec ? Array.from(rec.mic.subarray(0, blocks * n)) : null, tts: rec ? Array.from(rec.tts.subarray(0, blocks * n)) : null,
        stats: gaze.stats() });
      statsEl.textContent += "\ndone";
    };

    tap.port.onmessage = (e) => {
      const d = e.data;
      if (lastFrame >= 0 && d.frame !== lastFrame + n) dropped++;
      lastFrame = d.frame;
      // Timed: the library's calls only (pushes of both agents, frames()); not the page's copies.
      if (gate) gateLeak(d.mic, d.tts); // the recorded PCM is the gated one (what was pushed)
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
      delays[blocks % delays.length] = ctx.currentTime - d.time;
      // Delay between the block's completion in the audio thread and its processing here.
      worstDelay = Math.max(worstDelay, ctx.currentTime - d.time);
      if (rec && blocks < cap) { rec.mic.set(d.mic, blocks * n); rec.tts.set(d.tts, blocks * n); times[blocks] = dt; }
      recent[blocks % recent.length] = dt;
      blocks++;
      if (seconds > 0 && blocks >= seconds * 100) finish();
    };
    tts.loop = true;
    await tts.play();

    const draw = () => {
      if (live.state !== "running") return;
      requestAnimationFrame(draw);
      g2.clearRect(0, 0, canvas.width, canvas.height);
      if (latest) drawFace(latest);
      const r = Array.from(recent.subarray(0, Math.min(blocks, recent.length))).sort((a, b) => a - b);
      const p = (x) => (r.length ? r[Math.min(r.length - 1, Math.floor(x * r.length))] * 1000 : 0);
      // End-to-end: audio time of the newest frame vs the audio time that has arrived.
      const arrived = blocks / 100, shown = latestIndex / gaze.fps;
      statsEl.textContent = `audio ${arrived.toFixed(1)} s at ${rate} Hz   frames to ${Math.max(0, shown).toFixed(2)} s\n` +
        `latency (audio -> frame) ${latestIndex >= 0 ? ((arrived - shown) * 1000).toFixed(0) : "-"} ms (pipeline ${Math.round(gaze.latencySeconds * 1000)} ms + one frame + block)\n` +
        `per-10ms-block time (2 agents, last 5 s): p50 ${p(0.5).toFixed(0)} us  p99 ${p(0.99).toFixed(0)} us\n` +
        `blocks ${blocks}  dropped ${dropped}  worst queue delay ${(worstDelay * 1000).toFixed(1)} ms\n` +
        (latest ? `avatar: ${latest.state ? "averted" : "looking at the user"}  user speaking ${latest.userSpeech ? "yes" : "no"}` : "");
    };
    requestAnimationFrame(draw);
  } catch (err) {
    live.state = "error";
    live.error = String(err && err.message || err);
    statsEl.textContent = "error: " + live.error;
  }
}

function drawFace(f) {
  const cx = 180, cy = 150, R = 95;
  const yaw = f.head[1], pitch = f.head[0], roll = f.head[2];
  g2.save();
  g2.translate(cx, cy);
  g2.rotate(-roll);
  g2.fillStyle = "#d9b99b";
  g2.beginPath(); g2.ellipse(0, 0, R * 0.8, R, 0, 0, 2 * Math.PI); g2.fill();
  // Features shifted by the head's yaw (to the character's left = the viewer's right) and pitch.
  const fx = Math.sin(yaw) * R * 0.8, fy = Math.sin(pitch) * R;
  for (const side of [-1, 1]) {
    const ex = fx + side * 32, ey = fy - 20;
    g2.fillStyle = "#fff";
    g2.beginPath(); g2.ellipse(ex, ey, 16, 11 * (1 - Math.min(1, f.blink)), 0, 0, 2 * Math.PI); g2.fill();
    g2.fillStyle = "#234";
    g2.beginPath(); g2.arc(ex + Math.sin(f.eyeL[1]) * 14, ey + Math.sin(f.eyeL[0]) * 10, 5, 0, 2 * Math.PI); g2.fill();
  }
  g2.fillStyle = "#a56"; g2.fillRect(fx - 18, fy + 40, 36, 6);
  g2.restore();
  g2.fillStyle = "#ccc";
  g2.fillText(`head yaw ${(yaw * 57.2958).toFixed(1)}  pitch ${(pitch * 57.2958).toFixed(1)}  roll ${(roll * 57.2958).toFixed(1)} deg`, 330, 60);
  g2.fillText(`eyes yaw ${(f.eyeL[1] * 57.2958).toFixed(1)}  pitch ${(f.eyeL[0] * 57.2958).toFixed(1)} deg   blink ${f.blink.toFixed(2)}`, 330, 80);
  g2.fillText(`state ${f.state ? "averted" : "focus"}   target ${f.target}`, 330, 100);
}

document.getElementById("start").onclick = start;
if (q.get("auto") === "1") start();
