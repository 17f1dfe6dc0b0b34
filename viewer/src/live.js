// SPDX-License-Identifier: MIT
// The live page (viewer/live.html): microphone (agent 0, "user") and the character's audio element
// (agent 1, "avatar") -> AudioWorklet (10 ms blocks) -> a dedicated Worker running s3gaze
// WebAssembly (viewer/src/live-worker.js) -> this main thread, which only draws the character's
// head and eyes and the figures: the latency, the per-block processing time (timed in the
// worker), dropped and late blocks. No SharedArrayBuffer: messages only, so the page needs no
// cross-origin isolation headers (served with COOP/COEP it gets a 5 us timer instead of 100 us).
// window.s3gazeLive exposes the run for the browser test (tests/web/live_test.mjs): the PCM the
// worker pushed, every frame, the per-block times and the acknowledgement lags.

const q = new URLSearchParams(location.search);
const seconds = Number(q.get("seconds") || 0);
const ttsUrl = q.get("tts") || "../examples/data/demo/alice.wav";
const gate = q.get("gate") !== "0"; // the residual-echo gate on the microphone (gateLeak)
// Face scanning (S3Gaze.create's faceScan, on by default): the checkbox, ticked unless ?faceScan=0;
// read when the session starts.
const faceScanBox = document.getElementById("facescan");
if (q.get("faceScan") === "0") faceScanBox.checked = false;
const lowLatency = q.get("lowLatency") === "1"; // pipeline::low_latency_config (docs/latency.md)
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
  faceScanBox.disabled = true;
  const faceScan = (live.faceScan = faceScanBox.checked);
  try {
    const ctx = new AudioContext({ latencyHint: "interactive" });
    const rate = ctx.sampleRate;
    await ctx.audioWorklet.addModule(new URL("./live-worklet.js", import.meta.url));
    const worker = new Worker(new URL("./live-worker.js", import.meta.url), { type: "module" });
    const chan = new MessageChannel();
    const recent = new Float64Array(500); // the last 5 s of per-block times
    let blocks = 0, dropped = 0, late = 0, worstLag = 0, latest = null, info = null;
    const ready = new Promise((resolve, reject) => {
      worker.onerror = (e) => reject(new Error("worker: " + (e.message || "failed to load")));
      worker.onmessage = (e) => {
        const d = e.data;
        if (d.type === "ready") { info = d; resolve(); }
        else if (d.type === "error") reject(new Error(d.error));
        else if (d.type === "blocks") {
          for (let j = 0; j < d.times.length; ++j) recent[(d.blocks - d.times.length + j) % recent.length] = d.times[j];
          ({ blocks, dropped, late, worstLag, latest } = d);
          live.blocksSoFar = blocks;
        } else if (d.type === "done") finish(d);
      };
    });
    // Late: a block's frames not acknowledged to the audio thread within two blocks plus one
    // render callback (baseLatency) of its last sample, i.e. by the callback after the one that
    // completes the block after next: the worker has fallen a whole block behind (the worklet
    // sees messages between callbacks only; one block of slack takes the message path's jitter).
    const lateFrames = 2 * Math.round(rate / 100) + Math.round((ctx.baseLatency || 128 / rate) * rate);
    worker.postMessage({ type: "init", scene, rate, seconds, gate, faceScan, lateFrames, lowLatency, port: chan.port2 }, [chan.port2]);
    await ready;
    const tap = new AudioWorkletNode(ctx, "s3gaze-tap", { numberOfInputs: 2, numberOfOutputs: 1, outputChannelCount: [1] });
    tap.port.postMessage({ port: chan.port1 }, [chan.port1]);
    ctx.createMediaElementSource(tts).connect(tap, 0, 1);
    tap.connect(ctx.destination);
    // The microphone last, then the character's audio at once: the two streams start together.
    const mic = await navigator.mediaDevices.getUserMedia({ audio: { echoCancellation: true, noiseSuppression: false, autoGainControl: false } });
    ctx.createMediaStreamSource(mic).connect(tap, 0, 0);
    tts.loop = true;
    await tts.play();
    Object.assign(live, { state: "running", rate, latencySeconds: info.latencySeconds, crossOriginIsolated: info.crossOriginIsolated,
      baseLatency: ctx.baseLatency, outputLatency: ctx.outputLatency, lateFrames });

    function finish(d) {
      mic.getTracks().forEach((t) => t.stop());
      ctx.close();
      worker.terminate();
      Object.assign(live, d, { state: "done" });
      statsEl.textContent += "\ndone";
    }

    let lastText = 0, drawn = -1;
    const draw = (now) => {
      if (live.state !== "running") return;
      requestAnimationFrame(draw);
      if (latest && latest.index !== drawn) { // a new frame (30 fps): redraw
        drawn = latest.index;
        g2.clearRect(0, 0, canvas.width, canvas.height);
        if (drawn >= 0) drawFace(latest);
      }
      if (now - lastText < 250) return; // the figures at 4 Hz
      lastText = now;
      const r = Array.from(recent.subarray(0, Math.min(blocks, recent.length))).sort((a, b) => a - b);
      const p = (x) => (r.length ? r[Math.min(r.length - 1, Math.floor(x * r.length))] * 1000 : 0);
      // End-to-end: audio time of the newest frame vs the audio time that has arrived.
      const arrived = blocks / 100, shown = latest ? latest.index / info.fps : -1;
      statsEl.textContent = `audio ${arrived.toFixed(1)} s at ${rate} Hz   frames to ${Math.max(0, shown).toFixed(2)} s\n` +
        `latency (audio -> frame) ${latest && latest.index >= 0 ? ((arrived - shown) * 1000).toFixed(0) : "-"} ms (pipeline ${Math.round(info.latencySeconds * 1000)} ms + one frame + block)\n` +
        `per-10ms-block processing in the worker (2 agents, last 5 s): p50 ${p(0.5).toFixed(0)} us  p99 ${p(0.99).toFixed(0)} us  max ${p(1).toFixed(0)} us  (timer ${info.crossOriginIsolated ? "5" : "100"} us)\n` +
        `blocks ${blocks}  dropped ${dropped}  late ${late} (frames not ready by the audio callback after the block after next's; worst ${(worstLag / rate * 1000).toFixed(1)} ms after its own audio)\n` +
        (latest && latest.index >= 0 ? `avatar: ${latest.state ? "averted" : "looking at the user"}  user speaking ${latest.userSpeech ? "yes" : "no"}` : "");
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
    g2.beginPath(); g2.arc(ex + Math.sin(f.eye[1]) * 14, ey + Math.sin(f.eye[0]) * 10, 5, 0, 2 * Math.PI); g2.fill();
  }
  g2.fillStyle = "#a56"; g2.fillRect(fx - 18, fy + 40, 36, 6);
  g2.restore();
  g2.fillStyle = "#ccc";
  g2.fillText(`head yaw ${(yaw * 57.2958).toFixed(1)}  pitch ${(pitch * 57.2958).toFixed(1)}  roll ${(roll * 57.2958).toFixed(1)} deg`, 330, 60);
  g2.fillText(`eyes yaw ${(f.eye[1] * 57.2958).toFixed(1)}  pitch ${(f.eye[0] * 57.2958).toFixed(1)} deg   blink ${f.blink.toFixed(2)}`, 330, 80);
  g2.fillText(`state ${f.state ? "averted" : "focus"}   target ${f.target}`, 330, 100);
}

document.getElementById("start").onclick = start;
if (q.get("auto") === "1") start();
