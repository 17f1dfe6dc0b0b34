// SPDX-License-Identifier: MIT
// node live_scene.mjs PACKAGE_ENTRY: a scene that changes while live, through the npm package.
// The user's camera moves (the "user" agent's pose, setAgentPose) and a hotspot moves and jumps
// in salience (setHotspot) while the audio streams; the frames must equal, bit for bit, those of
// a session whose scene holds the same motion as keys from the start. Also: the motion matters
// (a static scene gives other frames), and the errors (unknown agent / hotspot, time going
// backwards, key list full) are S3GazeErrors with the C API's status.
import { resolve } from "node:path";
import { pathToFileURL } from "node:url";

const { S3Gaze, S3GazeError } = await import(pathToFileURL(resolve(process.argv[2])).href);
let failures = 0;
const check = (ok, msg) => { if (!ok) { failures++; console.error("FAIL: " + msg); } else console.log("ok: " + msg); };
function throws(fn, status, pattern, what) {
  try { fn(); check(false, `${what}: no error`); }
  catch (e) { check(e instanceof S3GazeError && e.status === status && pattern.test(e.message), `${what}: ${e.status} "${e.message}"`); }
}

const RATE = 48000, SECONDS = 8, BLOCK = 480;
// Keys: the camera (user) walks and turns (axis-aligned facings: the loader normalises exactly),
// the screen hotspot moves and its salience jumps to 0.9 at one key (a capture).
const user = [], screen = [];
for (let i = 0; i < 9; ++i) {
  user.push({ t: i === 0 ? 0 : 0.9 * i + 0.013, position: [0.1 * (i % 3) - 0.1, 1.6, 1.2 - 0.05 * (i % 2)],
    facing: i % 4 === 3 ? [-1, 0, 0] : [0, 0, -1] });
  screen.push({ t: 0.8 * i, position: [-0.8 + 0.2 * i, 1.3, 0.6], salience: i === 5 ? 0.9 : 0.2 });
}
const sceneWith = (n) => ({
  fps: 30,
  agents: [{ name: "user", keys: user.slice(0, n) }, { name: "avatar", position: [0, 1.65, 0], facing: [0, 0, 1] }],
  hotspots: [{ name: "screen", keys: screen.slice(0, n) }],
});
// Two voices in turns of 1.6 s (deterministic).
const tracks = [0, 1].map((a) => {
  const x = new Float32Array(RATE * SECONDS);
  for (let i = 0; i < x.length; ++i) {
    const t = i / RATE;
    if (Math.floor(t / 1.6) % 2 !== a) continue;
    x[i] = 0.3 * Math.sin(2 * Math.PI * (a ? 190 : 120) * t) * (0.6 + 0.4 * Math.sin(2 * Math.PI * 4 * t));
  }
  return x;
});

let refused = 0;
// Streams the audio in 10 ms blocks; before each block, `before(gaze, secondsAfterBlock)`.
async function stream(scene, before) {
  const gaze = await S3Gaze.create({ scene, sampleRate: RATE, seed: 21 });
  const out = [];
  const take = () => {
    for (;;) {
      const f = gaze.frames();
      const m = f.count * f.agents;
      for (let i = 0; i < m; ++i)
        out.push(f.state[i], f.target[i], ...f.head.subarray(3 * i, 3 * i + 3), ...f.eyeLeft.subarray(2 * i, 2 * i + 2),
          ...f.eyeRight.subarray(2 * i, 2 * i + 2), ...f.lookAt.subarray(3 * i, 3 * i + 3), f.blink[i]);
      if (f.count < gaze.capacity) return;
    }
  };
  for (let off = 0; off < tracks[0].length; off += BLOCK) {
    if (before) before(gaze, (off + BLOCK) / RATE);
    for (let a = 0; a < 2; ++a) if (!gaze.pushAudio(a, tracks[a].subarray(off, off + BLOCK))) refused++;
    take();
  }
  gaze.finish();
  take();
  return { gaze, out };
}

const full = await stream(sceneWith(user.length), null);
const still = await stream(sceneWith(1), null);
let nextUser = 1, nextScreen = 1, lateOk = true;
const live = await stream(sceneWith(1), (gaze, reach) => {
  // Each key before the stream decides past the previous one: before the audio reaches the
  // previous key's time + the latency - 20 ms (the rule of the C++ pipeline's tests).
  while (nextUser < user.length && reach > user[nextUser - 1].t + gaze.latencySeconds - 0.02) {
    lateOk &&= gaze.nextSceneTime() <= user[nextUser - 1].t;
    const k = user[nextUser++];
    gaze.setAgentPose("user", k.t, k.position, k.facing);
  }
  while (nextScreen < screen.length && reach > screen[nextScreen - 1].t + gaze.latencySeconds - 0.02) {
    lateOk &&= gaze.nextSceneTime() <= screen[nextScreen - 1].t;
    const k = screen[nextScreen++];
    gaze.setHotspot("screen", k.t, k.position, k.salience);
  }
});

check(refused === 0, `no block refused (${refused})`);
const same = (x, y) => x.length === y.length && x.every((v, i) => Object.is(v, y[i]));
check(full.out.length > 0 && full.out.length === live.out.length, `frame values: ${full.out.length} (keys at create) vs ${live.out.length} (live)`);
check(!same(full.out, still.out), "the motion changes the frames (static scene differs)");
check(nextUser === user.length && nextScreen === screen.length && lateOk, "every update given before the stream decided past its previous key");
check(same(full.out, live.out), "live updates give the frames of the same keys at create, bit for bit");

// Errors while streaming: status and message; nothing changes.
{
  const g = live.gaze;
  g.reset();
  g.pushAudio(0, tracks[0].subarray(0, BLOCK));
  const t = g.nextSceneTime() + 5;
  throws(() => g.setAgentPose("nobody", t, [0, 1.6, 1], [0, 0, -1]), 1, /no agent named nobody/, "setAgentPose: unknown agent name");
  throws(() => g.setAgentPose(7, t, [0, 1.6, 1], [0, 0, -1]), 1, /unknown agent 7/, "setAgentPose: unknown agent index");
  throws(() => g.setAgentPose(0, t, [0, 1.6, 1], [0, 0, 0]), 1, /zero facing/, "setAgentPose: zero facing");
  throws(() => g.setHotspot("lamp", t, [0, 1, 1], 0.5), 1, /no hotspot named lamp/, "setHotspot: unknown hotspot name");
  throws(() => g.setHotspot(3, t, [0, 1, 1], 0.5), 1, /unknown hotspot 3/, "setHotspot: unknown hotspot index");
  g.setAgentPose(0, t, [0, 1.6, 1], [0, 0, -1]);
  throws(() => g.setAgentPose(0, t - 1, [0, 1.6, 1], [0, 0, -1]), 7, /backwards/, "setAgentPose: time going backwards");
  throws(() => g.setHotspot(0, t, null, 1.5), 7, /salience/, "setHotspot: salience above 1");
  let st = null, n = 0;
  try { for (; n < 1000; ++n) g.setHotspot("screen", t + n, null, 0.3); } catch (e) { st = e; }
  check(st instanceof S3GazeError && st.status === 4 && /full/.test(st.message), `setHotspot: the key list fills after ${n} keys (${st && st.message})`);
  g.close();
}
full.gaze.close();
still.gaze.close();
if (failures) process.exit(1);
console.log("live scene: all checks passed");
