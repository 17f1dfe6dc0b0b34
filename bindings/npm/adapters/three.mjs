// SPDX-License-Identifier: MIT
// s3gaze/three: drives three.js characters from s3gaze frames.
//
// s3gaze's axes (docs/conventions.md) are three.js's: right-handed, Y up, and a character faces
// its local +Z (glTF, Ready Player Me, VRM 1.0; VRM 0.x after VRMUtils.rotateVRM0). Head angles
// (pitch, yaw, roll) compose R = Ry(yaw) Rx(pitch) Rz(roll), i.e. THREE.Euler(pitch, yaw, roll,
// "YXZ"); eye angles R = Ry(yaw) Rx(pitch), relative to the head. Yaw is positive to the
// character's left (+X), pitch positive downward: the right-hand rules about +Y and +X.
//
// Those rotations are in the character's frame (its root object, facing +Z). A bone's rest
// axes can be anything (Mixamo, Ready Player Me and VRM raw bones are rolled): each driver
// captures, at creation, the bone's rest local rotation L and A = P^-1 R (P: the bone's
// parent world rotation at rest, R: the root's), and sets local = A q A^-1 L. So the bone turns
// by q about the character's own axes whatever its rest roll. An eye bone is a child of the
// head bone: with the head turned by q_head, the same formula with q_eye gives the eye's world
// rotation R q_head q_eye R^-1 times its rest, which is what the library's eye angles mean.
import { Euler, Quaternion } from "three";

const _e = new Euler(0, 0, 0, "YXZ");
const _q = new Quaternion();

/** Quaternion of head angles (radians): Ry(yaw) Rx(pitch) Rz(roll). */
export function headQuaternion(pitch, yaw, roll, out = new Quaternion()) {
  _e.set(pitch, yaw, roll, "YXZ");
  return out.setFromEuler(_e);
}
/** Quaternion of eye angles (radians): Ry(yaw) Rx(pitch). */
export function eyeQuaternion(pitch, yaw, out = new Quaternion()) {
  _e.set(pitch, yaw, 0, "YXZ");
  return out.setFromEuler(_e);
}

/** Turns one Object3D (bone or node) by rotations given in the character root's frame. */
export class NodeDriver {
  constructor(node, root) {
    this.node = node;
    root.updateWorldMatrix(true, true);
    this.rest = node.quaternion.clone();
    const p = new Quaternion();
    if (node.parent) node.parent.getWorldQuaternion(p);
    const r = new Quaternion();
    root.getWorldQuaternion(r);
    this.a = p.invert().multiply(r); // P^-1 R
    this.aInv = this.a.clone().invert();
  }
  /** Sets the node's local rotation to A q A^-1 L. */
  set(q) {
    this.node.quaternion.copy(this.a).multiply(q).multiply(this.aInv).multiply(this.rest);
  }
  restore() { this.node.quaternion.copy(this.rest); }
}

// ARKit eye weights as s3gaze's exporter writes them (io::compute_eye_blendshapes, the ARKit
// and Live Link writers): gaze weight = clamp(angle / range); yaw range 30 deg (in/out), up 25,
// down 25. Lids from each eye's upper-lid closure c (frames' `lid`, motion/eyelid.hpp: it
// follows the eye's pitch and includes the blink): eyeBlink = clamp(c, 0, 1), eyeWide =
// clamp(-c / LID_RAISE_MAX, 0, 1), LID_RAISE_MAX = 0.8 * 35 / 50 (motion::k_lid_raise_max: the
// lid's rise at the eyes' 35 deg upward limit).
const DEG = Math.PI / 180;
const LID_RAISE_MAX = (0.8 * 35) / 50;
const clamp01 = (v) => (v > 0 ? (v > 1 ? 1 : v) : 0);
/** ARKit eye blendshape weights of one frame into `out` (an object reused by the caller). */
export function arkitEyeWeights(f, i, out = {}, ranges = { yaw: 30, up: 25, down: 25 }) {
  const lp = f.eyeLeft[2 * i], ly = f.eyeLeft[2 * i + 1], rp = f.eyeRight[2 * i], ry = f.eyeRight[2 * i + 1];
  const y = ranges.yaw * DEG, u = ranges.up * DEG, d = ranges.down * DEG;
  const cl = f.lid[2 * i], cr = f.lid[2 * i + 1];
  out.eyeBlinkLeft = clamp01(cl);
  out.eyeBlinkRight = clamp01(cr);
  out.eyeWideLeft = clamp01(-cl / LID_RAISE_MAX);
  out.eyeWideRight = clamp01(-cr / LID_RAISE_MAX);
  out.eyeLookDownLeft = clamp01(lp / d);
  out.eyeLookUpLeft = clamp01(-lp / u);
  out.eyeLookOutLeft = clamp01(ly / y);
  out.eyeLookInLeft = clamp01(-ly / y);
  out.eyeLookDownRight = clamp01(rp / d);
  out.eyeLookUpRight = clamp01(-rp / u);
  out.eyeLookOutRight = clamp01(-ry / y);
  out.eyeLookInRight = clamp01(ry / y);
  return out;
}

const _h = new Quaternion();
const _l = new Quaternion();
const _r = new Quaternion();

/**
 * A character made of three.js nodes: { root, head, leftEye, rightEye } (eyes optional),
 * `blink(left, right)` optional: the eyeBlinkLeft/Right weights from the lids (arkitEyeWeights;
 * looking down lowers them partly, a blink closes them). apply(frames, agent, k) poses frame k
 * (of the batch gaze.frames() returned) of agent `agent`. Allocates nothing per call.
 */
export class ThreeGazeRig {
  constructor({ root, head, leftEye = null, rightEye = null, blink = null, morphs = null, eyeBones = true }) {
    if (!root || !head) throw new Error("s3gaze/three: root and head are required");
    this.head = new NodeDriver(head, root);
    this.leftEye = leftEye && eyeBones ? new NodeDriver(leftEye, root) : null;
    this.rightEye = rightEye && eyeBones ? new NodeDriver(rightEye, root) : null;
    this.blink = blink;
    this.morphs = morphs; // [{ mesh, index: { eyeBlinkLeft: i, ... } }]
    this._w = {};
  }
  apply(f, agent, k) {
    const i = k * f.agents + agent;
    headQuaternion(f.head[3 * i], f.head[3 * i + 1], f.head[3 * i + 2], _h);
    this.head.set(_h);
    if (this.leftEye) this.leftEye.set(eyeQuaternion(f.eyeLeft[2 * i], f.eyeLeft[2 * i + 1], _l));
    if (this.rightEye) this.rightEye.set(eyeQuaternion(f.eyeRight[2 * i], f.eyeRight[2 * i + 1], _r));
    if (!this.blink && !this.morphs) return;
    const w = arkitEyeWeights(f, i, this._w);
    if (this.blink) this.blink(w.eyeBlinkLeft, w.eyeBlinkRight);
    if (this.morphs) {
      for (const m of this.morphs) {
        const infl = m.mesh.morphTargetInfluences;
        for (const name in m.index) {
          if (!m.eyeMorphs && name.startsWith("eyeLook")) continue;
          infl[m.index[name]] = w[name];
        }
      }
    }
  }
}

const ARKIT_EYES = ["eyeBlinkLeft", "eyeBlinkRight", "eyeWideLeft", "eyeWideRight", "eyeLookDownLeft", "eyeLookUpLeft", "eyeLookOutLeft",
  "eyeLookInLeft", "eyeLookDownRight", "eyeLookUpRight", "eyeLookOutRight", "eyeLookInRight"];

/**
 * A Ready Player Me / TalkingHead avatar (glTF scene, facing +Z): bones named Head, LeftEye,
 * RightEye; morph targets eyeBlinkLeft/Right, eyeWideLeft/Right and eyeLook* on its meshes.
 * mode "bones" (default): head and eye bones, lid morphs (eyeBlink*, eyeWide*, from the lids);
 * "arkit": head bone, eyes and lids as ARKit morph weights (for rigs without eye bones); "both":
 * eye bones and eyeLook* morphs.
 */
export function talkingHeadRig(avatar, { mode = "bones" } = {}) {
  const find = (n) => avatar.getObjectByName(n);
  const head = find("Head");
  if (!head) throw new Error("s3gaze/three: the avatar has no bone named Head");
  const morphs = [];
  avatar.traverse((o) => {
    if (!o.morphTargetDictionary || !o.morphTargetInfluences) return;
    const index = {};
    for (const n of ARKIT_EYES) if (n in o.morphTargetDictionary) index[n] = o.morphTargetDictionary[n];
    if (Object.keys(index).length) morphs.push({ mesh: o, index, eyeMorphs: mode !== "bones" });
  });
  return new ThreeGazeRig({ root: avatar, head, leftEye: find("LeftEye"), rightEye: find("RightEye"),
    morphs: morphs.length ? morphs : null, eyeBones: mode !== "arkit" });
}

/**
 * A @pixiv/three-vrm VRM (VRM 1.0, or 0.x after VRMUtils.rotateVRM0: facing +Z). Head and eye
 * bones through vrm.humanoid (normalized bones when the humanoid has them, since three-vrm
 * copies those onto the raw rig in vrm.update()); blinks through vrm.expressionManager
 * ("blinkLeft"/"blinkRight" from each eye's lid, or "blink" from their mean; VRM has no
 * preset for a raised lid, so eyeWide is not driven). A VRM whose eyes are not bones (expression look-at)
 * gets vrm.lookAt.yaw/pitch (degrees) set from the mean of both eyes instead.
 * three-vrm sets its normalized bones up in the world axes at load time, while the model's root
 * is unrotated (as its loader does); placing or turning vrm.scene afterwards is fine.
 */
export function vrmRig(vrm) {
  const h = vrm.humanoid;
  if (!h) throw new Error("s3gaze/three: vrm.humanoid is missing");
  const bone = (n) => (h.getNormalizedBoneNode ? h.getNormalizedBoneNode(n) : null) || (h.getRawBoneNode ? h.getRawBoneNode(n) : null) ||
    (h.getBoneNode ? h.getBoneNode(n) : null);
  const head = bone("head");
  if (!head) throw new Error("s3gaze/three: the VRM humanoid has no head bone");
  const root = vrm.scene;
  const em = vrm.expressionManager;
  let blink = null;
  if (em) {
    const has = (n) => (em.getExpression ? !!em.getExpression(n) : true);
    if (has("blinkLeft") && has("blinkRight")) blink = (l, r) => { em.setValue("blinkLeft", l); em.setValue("blinkRight", r); };
    else if (has("blink")) blink = (l, r) => em.setValue("blink", 0.5 * (l + r));
  }
  const le = bone("leftEye"), re = bone("rightEye");
  const rig = new ThreeGazeRig({ root, head, leftEye: le, rightEye: re, blink });
  if (!le && !re && vrm.lookAt) {
    // VRMLookAt (three-vrm 3.x, VRMLookAt.lookAt): yaw degrees positive toward the model's +X (its
    // left), pitch degrees positive downward: the library's own signs, in degrees.
    const base = rig.apply.bind(rig);
    rig.apply = (f, agent, k) => {
      base(f, agent, k);
      const i = k * f.agents + agent;
      vrm.lookAt.autoUpdate = false;
      vrm.lookAt.yaw = ((f.eyeLeft[2 * i + 1] + f.eyeRight[2 * i + 1]) / 2) / DEG;
      vrm.lookAt.pitch = ((f.eyeLeft[2 * i] + f.eyeRight[2 * i]) / 2) / DEG;
    };
  }
  return rig;
}
