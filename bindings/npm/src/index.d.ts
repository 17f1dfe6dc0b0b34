// SPDX-License-Identifier: MIT
// Types of the s3gaze package (src/index.mjs). Angles in radians; axes of docs/conventions.md.

export type TagKind = "avert-up" | "avert-down" | "avert-left" | "avert-right" | "no-aversion" | "aversion" |
  "look-at" | "nod" | "shake" | "tilt" | "eye-roll" | "look-up";
export declare const TAG_KINDS: readonly TagKind[];
/** Status code pushAudio reports as `false`. */
export declare const QUEUE_FULL: 5;

export type Vec3 = [number, number, number];
/** A moving agent's key (docs/scene-schema.md). */
export interface SceneAgentKey {
  t: number;
  position?: Vec3;
  facing?: Vec3;
}
export interface SceneAgent {
  name: string;
  /** Static agents: position (and facing); moving agents give `keys` instead. */
  position?: Vec3;
  facing?: Vec3;
  keys?: SceneAgentKey[];
  audio?: string;
  transcript?: string;
  partner?: string;
  style?: { aversion_frequency?: number; aversion_amplitude?: number; [k: string]: unknown };
  [k: string]: unknown;
}
export interface SceneHotspot {
  name: string;
  position?: [number, number, number];
  salience?: number;
  keys?: { t: number; position: [number, number, number]; salience?: number }[];
}
/** docs/scene-schema.md */
export interface Scene {
  fps?: number;
  script?: string;
  agents: SceneAgent[];
  hotspots?: SceneHotspot[];
  [k: string]: unknown;
}

export interface CreateOptions {
  /** Scene object or JSON text. Media it names are read from `files`. */
  scene: Scene | string;
  /** Files the scene names (audio, transcripts, script), by relative path. */
  files?: Record<string, Uint8Array | ArrayBuffer>;
  /** Rate of every agent's pushes, or one per agent (default 16000). */
  sampleRate?: number | number[];
  seed?: number;
  /** Output frame rate (0 = the scene's, else 30). */
  fps?: number;
  queueSeconds?: number;
  /** What streaming does when an agent's audio stops arriving (default "wait"). */
  stall?: "wait" | "silence";
  maxLagSeconds?: number;
  /** Frames per frames() call (default 64). */
  capacity?: number;
  /** Face scanning (default true): in focus on the partner the fixations move about the
   * partner's face (eyes, between them, toward the mouth); false holds the partner's eye
   * midpoint (the tool's --no-face-scan). */
  faceScan?: boolean;
  /** The live configuration (pipeline::low_latency_config): latencySeconds 0.143 instead of
   * 1.3, at the realism cost of docs/latency.md (default false). */
  lowLatency?: boolean;
}

/** The object frames() returns: the same object and typed arrays every call. */
export interface Frames {
  /** Frames in this batch; entry [k * agents + a] for k < count. */
  count: number;
  agents: number;
  /** Stream index of this batch's frame 0 (time = first / fps). */
  first: number;
  /** pitch, yaw, roll per entry (3 floats), relative to the agent's facing. */
  head: Float32Array;
  /** pitch, yaw per entry (2 floats), relative to the head. */
  eyeLeft: Float32Array;
  eyeRight: Float32Array;
  /** world point looked at (3 floats, metres). */
  lookAt: Float32Array;
  /** blink closure 0 open .. 1 closed (the blink alone; `lid` adds the eye's pitch). */
  blink: Float32Array;
  pAvert: Float32Array;
  speech: Float32Array;
  /** 0 focus on the partner, 1 averted. */
  state: Int32Array;
  /** index into S3Gaze.targets, -1 none. */
  target: Int32Array;
  /** upper-lid closure of the left and right eye per entry (2 floats): 0 the level-gaze lid,
   * 1 closed, negative raised (to -0.56 at the eyes' upward limit). It follows the eye's pitch
   * (down 1:1, up 0.8:1, closed at 50 deg down) and includes the blink (s3gaze_frame_lids). */
  lid: Float32Array;
}

export interface Tag {
  kind: TagKind;
  agent?: number | string;
  /** look-at: an agent or hotspot name. */
  target?: string;
  start: number;
  end?: number;
  amplitudeDeg?: number;
  durationSeconds?: number;
}

export interface StreamStats {
  samplesIn: number[];
  silenceFilled: number[];
  samplesDropped: number[];
  samplesProcessed: number;
  framesEmitted: number;
}

export declare class S3GazeError extends Error {
  status: number;
  statusName: string;
}

/** Silences `mic` in place when `reference` is louder by more than marginDb (default 12). */
export declare function gateLeak(mic: Float32Array, reference: Float32Array, marginDb?: number): boolean;

export declare function loadModule(): Promise<unknown>;

export declare class S3Gaze {
  static create(options: CreateOptions): Promise<S3Gaze>;
  static readWav(bytes: Uint8Array | ArrayBuffer): Promise<{ samples: Float32Array; sampleRate: number }>;
  readonly agents: string[];
  readonly agentCount: number;
  /** Agents, then hotspots: what Frames.target indexes. */
  readonly targets: string[];
  readonly fps: number;
  readonly capacity: number;
  /** Audio beyond a frame's time the pipeline needs before releasing it (seconds). */
  readonly latencySeconds: number;
  /** false: the agent's queue is full, nothing consumed. */
  pushAudio(agent: number | string, samples: Float32Array, sampleRate?: number): boolean;
  pushWord(agent: number | string, startSeconds: number, endSeconds: number, endsSentence?: boolean): void;
  pushTag(tag: Tag): void;
  nextTagTime(): number;
  /**
   * A scene that changes while live: the agent's pose (eye midpoint, facing direction; metres)
   * at stream time t (seconds), appended as a key. Throws S3GazeError (1 unknown agent or zero
   * facing, 7 time going backwards, 4 key list full).
   */
  setAgentPose(agent: number | string, t: number, position: ArrayLike<number>, facing: ArrayLike<number>): void;
  /** A hotspot's position (null: unchanged) and salience (0..1; negative/omitted: unchanged) at t. */
  setHotspot(hotspot: number | string, t: number, position: ArrayLike<number> | null, salience?: number): void;
  /** Earliest time setAgentPose / setHotspot accept (seconds). */
  nextSceneTime(): number;
  frames(): Frames;
  framesReady(): number;
  finish(): void;
  reset(): void;
  stats(): StreamStats;
  close(): void;
}
export default S3Gaze;
