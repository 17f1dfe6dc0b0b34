// SPDX-License-Identifier: MIT
import type { Object3D, Quaternion } from "three";
import type { Frames } from "../src/index.js";

export declare function headQuaternion(pitch: number, yaw: number, roll: number, out?: Quaternion): Quaternion;
export declare function eyeQuaternion(pitch: number, yaw: number, out?: Quaternion): Quaternion;
export declare function arkitEyeWeights(f: Frames, index: number, out?: Record<string, number>,
  ranges?: { yaw: number; up: number; down: number }): Record<string, number>;

export declare class NodeDriver {
  constructor(node: Object3D, root: Object3D);
  set(q: Quaternion): void;
  restore(): void;
}

export interface MorphBinding { mesh: Object3D & { morphTargetInfluences: number[] }; index: Record<string, number>; eyeMorphs?: boolean }

export declare class ThreeGazeRig {
  constructor(o: { root: Object3D; head: Object3D; leftEye?: Object3D | null; rightEye?: Object3D | null;
    /** eyeBlinkLeft/Right weights (0..1) from the frame's lids. */
    blink?: ((left: number, right: number) => void) | null; morphs?: MorphBinding[] | null; eyeBones?: boolean });
  /** Poses frame k of the batch `f` for agent `agent`. */
  apply(f: Frames, agent: number, k: number): void;
}

export declare function talkingHeadRig(avatar: Object3D, o?: { mode?: "bones" | "arkit" | "both" }): ThreeGazeRig;
/** vrm: a @pixiv/three-vrm VRM (structural: humanoid, scene, expressionManager, lookAt). */
export declare function vrmRig(vrm: any): ThreeGazeRig;
