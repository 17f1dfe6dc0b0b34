// SPDX-License-Identifier: MIT
// node adapters_test.mjs: the s3gaze/three adapters, run from a folder where the packed s3gaze
// tarball, three and @pixiv/three-vrm are installed (tests/web/pack_test.sh sets it up).
// 1. Conventions: with a frame of known angles, the head's and eyes' world rotations equal
//    R q R^-1 B (R: the character root's world rotation, q: Ry(yaw) Rx(pitch) Rz(roll) of the
//    library, B: the bone's world rest rotation), on bones whose rest axes are rolled at random,
//    and a positive yaw turns the face toward the character's left (+X of its root), a positive
//    pitch downward.
// 2. Ready Player Me / TalkingHead rig (bones Head, LeftEye, RightEye; ARKit eye morphs): bone
//    mode and ARKit-weight mode (weights as the library's ARKit exporter computes them); the
//    eyeBlink*/eyeWide* morphs follow each eye's lid (not the blink alone).
// 3. A real @pixiv/three-vrm VRM built from a minimal humanoid (raw bones rolled): the normalized
//    bones driven, vrm.update() copies them to the raw bones, whose world rotations must obey 1;
//    per-eye blinks (from the lids) through the VRM expression manager.
// 4. The wasm pipeline drives a rig: frames of the demo's first seconds applied each frame; the
//    frames' lid follows the eyelid law, and the rig's blink weights follow the lid.
import * as THREE from "three";
import { VRM, VRMHumanoid, VRMExpressionManager, VRMExpression } from "@pixiv/three-vrm";
import { S3Gaze } from "s3gaze";
import { ThreeGazeRig, talkingHeadRig, vrmRig, headQuaternion, eyeQuaternion } from "s3gaze/three";

let failures = 0;
const check = (ok, msg) => { if (!ok) { failures++; console.error("FAIL: " + msg); } else console.log("ok: " + msg); };
const DEG = Math.PI / 180;

// A deterministic generator for the rest rolls.
let seed = 12345;
const rnd = () => ((seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648) * 2 - 1;
const randomQuat = () => new THREE.Quaternion().setFromEuler(new THREE.Euler(rnd() * 2, rnd() * 2, rnd() * 2));

// A synthetic batch of one frame for one agent, in the layout gaze.frames() returns.
function frameOf({ head = [0, 0, 0], eyeL = [0, 0], eyeR = [0, 0], blink = 0, lid = [blink, blink] }) {
  return { count: 1, agents: 1, first: 0, head: Float32Array.from(head), eyeLeft: Float32Array.from(eyeL),
    eyeRight: Float32Array.from(eyeR), lookAt: new Float32Array(3), blink: Float32Array.of(blink),
    pAvert: new Float32Array(1), speech: new Float32Array(1), state: new Int32Array(1), target: new Int32Array(1),
    lid: Float32Array.from(lid) };
}
// The upper-lid closure law (motion/eyelid.hpp), to check the frames' lid: gaze part g (down
// 1:1, up 0.8:1, closed at 50 deg down, raised at most 0.8 * 35 / 50), then g + (1 - g) blink.
function lidLaw(pitch, blink) {
  const g = pitch >= 0 ? Math.min(pitch / (50 * DEG), 1) : Math.max(0.8 * pitch / (50 * DEG), -0.8 * 35 / 50);
  const b = Math.min(Math.max(blink, 0), 1);
  return g + (1 - g) * b;
}

// A character: root (rotated to face -X in the world, as the demo's bob) > body > neck > head >
// eyes, every bone with a random rest rotation.
function makeCharacter(names = { head: "head", leftEye: "eyeL", rightEye: "eyeR" }, Node = THREE.Object3D) {
  const root = new THREE.Group();
  root.position.set(0.6, 0, 0);
  root.quaternion.setFromAxisAngle(new THREE.Vector3(0, 1, 0), -Math.PI / 2); // +Z -> -X
  const body = new Node(); body.quaternion.copy(randomQuat()); root.add(body);
  const neck = new Node(); neck.quaternion.copy(randomQuat()); neck.position.set(0, 1.5, 0); body.add(neck);
  const head = new Node(); head.name = names.head; head.quaternion.copy(randomQuat()); head.position.set(0, 0.1, 0); neck.add(head);
  const eyeL = new Node(); eyeL.name = names.leftEye; eyeL.quaternion.copy(randomQuat()); eyeL.position.set(0.03, 0.05, 0.08); head.add(eyeL);
  const eyeR = new Node(); eyeR.name = names.rightEye; eyeR.quaternion.copy(randomQuat()); eyeR.position.set(-0.03, 0.05, 0.08); head.add(eyeR);
  root.updateMatrixWorld(true);
  return { root, body, neck, head, eyeL, eyeR };
}
const worldQ = (o) => { o.updateWorldMatrix(true, false); return o.getWorldQuaternion(new THREE.Quaternion()); };
const angleBetween = (a, b) => 2 * Math.acos(Math.min(1, Math.abs(a.dot(b))));

// Expected world rotation of a bone turned by q (character frame): R q R^-1 B.
const expected = (R, q, B) => R.clone().multiply(q).multiply(R.clone().invert()).multiply(B);

function checkConventions(label, c, rig, f, { eyes = true } = {}) {
  // Back to rest (a zero frame gives every bone its rest rotation), then B = the rest.
  rig.apply(frameOf({}), 0, 0);
  if (c.update) c.update();
  const R = worldQ(c.root);
  const Bh = worldQ(c.head), Bl = worldQ(c.eyeL), Br = worldQ(c.eyeR);
  // The face direction in the world at rest: the root's +Z.
  rig.apply(f, 0, 0);
  if (c.update) c.update();
  const qh = headQuaternion(f.head[0], f.head[1], f.head[2]);
  const eh = angleBetween(worldQ(c.head), expected(R, qh, Bh));
  check(eh < 1e-5, `${label}: head world rotation = R q R^-1 B (error ${eh.toExponential(2)} rad)`);
  if (eyes) {
    const ql = qh.clone().multiply(eyeQuaternion(f.eyeLeft[0], f.eyeLeft[1]));
    const qr = qh.clone().multiply(eyeQuaternion(f.eyeRight[0], f.eyeRight[1]));
    const el = angleBetween(worldQ(c.eyeL), expected(R, ql, Bl)), er = angleBetween(worldQ(c.eyeR), expected(R, qr, Br));
    check(el < 1e-5 && er < 1e-5, `${label}: eye world rotations = R q_head q_eye R^-1 B (errors ${el.toExponential(2)}, ${er.toExponential(2)} rad)`);
  }
  // Face direction: the head's rest-forward (root +Z at rest) turned by the head's change.
  const delta = worldQ(c.head).multiply(Bh.clone().invert());
  const fwd = new THREE.Vector3(0, 0, 1).applyQuaternion(R).applyQuaternion(delta).applyQuaternion(R.clone().invert());
  return fwd; // in the root's frame
}

// 1. Plain three.js nodes.
{
  const c = makeCharacter();
  const rig = new ThreeGazeRig({ root: c.root, head: c.head, leftEye: c.eyeL, rightEye: c.eyeR });
  let fwd = checkConventions("nodes yaw", c, rig, frameOf({ head: [0, 0.3, 0], eyeL: [0.1, -0.2], eyeR: [-0.05, 0.25] }));
  check(fwd.x > 0.29 && fwd.x < 0.3 && Math.abs(fwd.y) < 1e-6, `nodes: yaw +0.3 rad turns the face to the character's left (+X): forward ${fwd.toArray().map((v) => v.toFixed(4))}`);
  fwd = checkConventions("nodes pitch", c, rig, frameOf({ head: [0.2, 0, 0] }));
  check(fwd.y < -0.19 && Math.abs(fwd.x) < 1e-6, `nodes: pitch +0.2 rad turns the face downward: forward ${fwd.toArray().map((v) => v.toFixed(4))}`);
  checkConventions("nodes all axes", c, rig, frameOf({ head: [0.15, -0.4, 0.1], eyeL: [-0.2, 0.3], eyeR: [0.05, -0.1] }));
  // World: the demo's bob faces -X; yaw to his left (+X local) is world -Z.
  rig.apply(frameOf({ head: [0, 0.5, 0] }), 0, 0);
  const w = new THREE.Vector3(0, 0, 1).applyQuaternion(worldQ(c.root)).applyQuaternion(worldQ(c.head).multiply(worldQ(c.head).invert()));
  check(Math.abs(w.x + 1) < 1e-6, "nodes: the root faces world -X at rest");
}

// 2. Ready Player Me / TalkingHead.
{
  const c = makeCharacter({ head: "Head", leftEye: "LeftEye", rightEye: "RightEye" }, THREE.Bone);
  const mesh = new THREE.Mesh(new THREE.BufferGeometry(), new THREE.MeshBasicMaterial());
  const names = ["eyeBlinkLeft", "eyeBlinkRight", "eyeLookDownLeft", "eyeLookUpLeft", "eyeLookOutLeft", "eyeLookInLeft",
    "eyeLookDownRight", "eyeLookUpRight", "eyeLookOutRight", "eyeLookInRight", "eyeWideLeft", "eyeWideRight", "mouthSmile"];
  mesh.morphTargetDictionary = Object.fromEntries(names.map((n, i) => [n, i]));
  mesh.morphTargetInfluences = new Array(names.length).fill(0);
  c.root.add(mesh);
  // blink 0.75; the lids (which include the blink and the eyes' pitch) 0.8 and 0.6
  const f = frameOf({ head: [0.1, 0.2, -0.05], eyeL: [10 * DEG, 15 * DEG], eyeR: [-12.5 * DEG, 15 * DEG], blink: 0.75,
    lid: [0.8, 0.6] });
  const rig = talkingHeadRig(c.root);
  checkConventions("talkinghead bones", c, rig, f);
  const w = (n) => mesh.morphTargetInfluences[mesh.morphTargetDictionary[n]];
  check(Math.abs(w("eyeBlinkLeft") - 0.8) < 1e-6 && Math.abs(w("eyeBlinkRight") - 0.6) < 1e-6,
    `talkinghead: eyeBlink morphs = each eye's lid (${w("eyeBlinkLeft").toFixed(3)}, ${w("eyeBlinkRight").toFixed(3)})`);
  check(w("eyeWideLeft") === 0 && w("eyeWideRight") === 0, "talkinghead: eyeWide 0 for lids below level");
  // Raised lids (looking up): eyeWide = -lid / 0.56, eyeBlink 0.
  rig.apply(frameOf({ eyeL: [-20 * DEG, 0], eyeR: [-35 * DEG, 0], lid: [-0.28, -0.56] }), 0, 0);
  check(Math.abs(w("eyeWideLeft") - 0.5) < 1e-6 && Math.abs(w("eyeWideRight") - 1) < 1e-6 && w("eyeBlinkLeft") === 0 &&
    w("eyeBlinkRight") === 0, `talkinghead: raised lids -> eyeWide (${w("eyeWideLeft").toFixed(3)}, ${w("eyeWideRight").toFixed(3)}), eyeBlink 0`);
  rig.apply(f, 0, 0);
  check(w("eyeLookOutLeft") === 0, "talkinghead bones mode: eyeLook* morphs untouched");
  const c2 = makeCharacter({ head: "Head", leftEye: "LeftEye", rightEye: "RightEye" }, THREE.Bone);
  c2.root.add(mesh);
  const eyeRest = c2.eyeL.quaternion.clone();
  const rig2 = talkingHeadRig(c2.root, { mode: "arkit" });
  rig2.apply(f, 0, 0);
  check(c2.eyeL.quaternion.equals(eyeRest), "talkinghead arkit mode: eye bones untouched");
  // Left eye yaw +15 deg (toward the character's left = outward for the left eye): out 0.5 of 30;
  // pitch +10 deg (down) = 0.4 of 25. Right eye yaw +15 deg = inward 0.5; pitch -12.5 (up) = 0.5.
  const near = (n, v) => Math.abs(w(n) - v) < 1e-5;
  check(near("eyeLookOutLeft", 0.5) && near("eyeLookInLeft", 0) && near("eyeLookDownLeft", 0.4) && near("eyeLookUpLeft", 0),
    `talkinghead arkit: left eye out ${w("eyeLookOutLeft").toFixed(3)} down ${w("eyeLookDownLeft").toFixed(3)}`);
  check(near("eyeLookInRight", 0.5) && near("eyeLookOutRight", 0) && near("eyeLookUpRight", 0.5) && near("eyeLookDownRight", 0),
    `talkinghead arkit: right eye in ${w("eyeLookInRight").toFixed(3)} up ${w("eyeLookUpRight").toFixed(3)}`);
  check(w("mouthSmile") === 0, "talkinghead: other morphs untouched");
}

// 3. @pixiv/three-vrm.
{
  const c = makeCharacter({ head: "J_Bip_C_Head", leftEye: "J_Adj_L_FaceEye", rightEye: "J_Adj_R_FaceEye" }, THREE.Bone);
  c.body.name = "J_Bip_C_Hips";
  c.neck.name = "J_Bip_C_Neck";
  // three-vrm sets up its normalized bones in the world axes at load time, when the model's root
  // is unrotated (the loader's case); the app places the avatar afterwards.
  const placed = c.root.quaternion.clone();
  c.root.quaternion.identity();
  c.root.updateMatrixWorld(true);
  const humanoid = new VRMHumanoid({ hips: { node: c.body }, spine: { node: c.neck }, head: { node: c.head },
    leftEye: { node: c.eyeL }, rightEye: { node: c.eyeR } }, { autoUpdateHumanBones: true });
  c.root.add(humanoid.normalizedHumanBonesRoot);
  c.root.quaternion.copy(placed);
  const em = new VRMExpressionManager();
  for (const n of ["blinkLeft", "blinkRight", "blink"]) em.registerExpression(new VRMExpression(n));
  const vrm = new VRM({ scene: c.root, humanoid, expressionManager: em, meta: { metaVersion: "1" } });
  c.root.updateMatrixWorld(true);
  const rig = vrmRig(vrm);
  c.update = () => { vrm.update(0); c.root.updateMatrixWorld(true); };
  checkConventions("three-vrm raw bones after vrm.update()", c, rig,
    frameOf({ head: [0.12, -0.3, 0.08], eyeL: [0.1, 0.2], eyeR: [0.1, 0.15], blink: 0.6, lid: [0.7, 0.65] }));
  check(Math.abs(em.getValue("blinkLeft") - 0.7) < 1e-6 && Math.abs(em.getValue("blinkRight") - 0.65) < 1e-6,
    `three-vrm: blinkLeft/blinkRight expressions = each eye's lid (${em.getValue("blinkLeft").toFixed(3)}, ${em.getValue("blinkRight").toFixed(3)})`);
  const fwd = checkConventions("three-vrm yaw", c, rig, frameOf({ head: [0, 0.3, 0] }));
  check(fwd.x > 0.29, `three-vrm: yaw +0.3 turns the face to the character's left (+X): ${fwd.x.toFixed(4)}`);
}

// 4. The wasm pipeline drives a rig: 4 s of a synthetic "speaker" (a 200 Hz buzz in bursts)
//    facing a silent partner; the head must move and every pose stays finite.
{
  const scene = { agents: [{ name: "user", position: [0, 1.6, 1.2], facing: [0, 0, -1] },
    { name: "avatar", position: [0, 1.6, 0], facing: [0, 0, 1] }] };
  const gaze = await S3Gaze.create({ scene, sampleRate: 48000 });
  const c = makeCharacter();
  const blinks = [0, 0];
  const rig = new ThreeGazeRig({ root: c.root, head: c.head, leftEye: c.eyeL, rightEye: c.eyeR,
    blink: (l, r) => { blinks[0] = l; blinks[1] = r; } });
  const block = new Float32Array(480), silence = new Float32Array(480);
  let applied = 0, finite = true, maxTurn = 0, lidErr = 0, blinkErr = 0, lidNotBlink = 0;
  const rest = c.head.quaternion.clone();
  for (let b = 0; b < 800; ++b) {
    for (let i = 0; i < 480; ++i) block[i] = (Math.floor(b / 150) % 2 === 0 ? 0.3 : 0) * Math.sin(2 * Math.PI * 200 * (b * 480 + i) / 48000);
    gaze.pushAudio(0, silence);
    gaze.pushAudio(1, block);
    for (;;) {
      const f = gaze.frames();
      if (f.lid.length !== gaze.capacity * f.agents * 2) lidErr = Infinity;
      for (let k = 0; k < f.count; ++k) {
        rig.apply(f, 1, k);
        applied++;
        const i = k * f.agents + 1;
        for (let e = 0; e < 2; ++e) {
          const lid = f.lid[2 * i + e], pitch = (e ? f.eyeRight : f.eyeLeft)[2 * i];
          lidErr = Math.max(lidErr, Math.abs(lid - lidLaw(pitch, f.blink[i])));
          blinkErr = Math.max(blinkErr, Math.abs(blinks[e] - Math.min(Math.max(lid, 0), 1)));
          if (Math.abs(lid - f.blink[i]) > 0.01) lidNotBlink++;
        }
        const q = c.head.quaternion;
        finite &&= Number.isFinite(q.x + q.y + q.z + q.w);
        maxTurn = Math.max(maxTurn, angleBetween(q, rest));
      }
      if (f.count < gaze.capacity) break;
    }
  }
  check(applied > 60, `pipeline -> rig: ${applied} frames applied`);
  check(finite && maxTurn > 0.5 * DEG, `pipeline -> rig: head poses finite, largest turn ${(maxTurn / DEG).toFixed(2)} deg`);
  check(lidErr < 1e-5, `pipeline frames: lid follows the eyelid law of the eye's pitch and the blink (max error ${lidErr.toExponential(2)})`);
  check(lidNotBlink > 0, `pipeline frames: the lid differs from the blink on ${lidNotBlink} eye-frames (the pitch counts)`);
  check(blinkErr < 1e-6, `pipeline -> rig: blink(left, right) = clamp(lid) (max error ${blinkErr.toExponential(2)})`);
  gaze.close();
}

if (failures) { console.error(`${failures} check(s) failed`); process.exit(1); }
console.log("adapters: all checks passed");
