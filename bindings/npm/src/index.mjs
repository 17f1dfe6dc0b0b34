// SPDX-License-Identifier: MIT
// s3gaze for JavaScript: the streaming head-and-eye pipeline as WebAssembly (dist/s3gaze_wasm.mjs,
// built by bindings/wasm/build.sh from the C API). Runs in a page, a worker or Node.
//
//   const gaze = await S3Gaze.create({ scene, sampleRate: 48000 });
//   gaze.pushAudio(0, micBlock, 48000);       // Float32Array, any block size
//   const f = gaze.frames();                  // f.count frames ready, views reused every call
//   for (let k = 0; k < f.count; ++k) { const i = k * f.agents + a; f.head[3 * i + 1] ... }
//
// Units and axes as the library's (docs/conventions.md): right-handed, Y up, a character faces
// its local +Z, yaw positive to its left, pitch positive downward; metres; angles in RADIANS.
import createS3GazeModule from "../dist/s3gaze_wasm.mjs";

const TAG_KINDS = ["avert-up", "avert-down", "avert-left", "avert-right", "no-aversion", "aversion", "look-at",
  "nod", "shake", "tilt", "eye-roll", "look-up"];
const STATUS = ["ok", "invalid argument", "bad input", "i/o error", "capacity exceeded", "queue full",
  "non-finite value", "out of range", "wrong state", "out of memory", "internal error"];
export const QUEUE_FULL = 5;

/** An error of the library: `status` (S3GAZE_ERR_* code) and the library's message. */
export class S3GazeError extends Error {
  constructor(status, message) {
    super(message);
    this.name = "S3GazeError";
    this.status = status;
    this.statusName = STATUS[status] || "unknown status";
  }
}

let modulePromise = null;
/** The WebAssembly module (instantiated once per realm). */
export function loadModule() {
  if (!modulePromise) modulePromise = createS3GazeModule();
  return modulePromise;
}

let sessionCounter = 0;

export class S3Gaze {
  /**
   * options.scene: scene object or JSON text (docs/scene-schema.md); media it names (audio,
   *   transcript, script) are read from options.files ({ "alice.wav": Uint8Array, ... }).
   * options.sampleRate: rate of every agent's pushes (number) or one per agent (default 16000).
   * options.seed (1), options.fps (0 = the scene's or 30), options.queueSeconds (4),
   * options.stall: "wait" | "silence" (default "wait"), options.maxLagSeconds (0.5),
   * options.lowLatency (false; true: frames 143 ms after their audio instead of 1.3 s, at the
   * realism cost of docs/latency.md),
   * options.capacity: frames per frames() call (default 64).
   * options.faceScan (true): in focus on the partner the fixations move about the partner's
   *   face (eyes, between them, toward the mouth); false holds the partner's eye midpoint (the
   *   tool's --no-face-scan, s3gaze_options.face_scan = 0).
   */
  /** Decodes a WAV file (any PCM/float layout, channels averaged) at its own rate. */
  static async readWav(bytes) {
    const M = await loadModule();
    const path = `/s3gaze/wav${++sessionCounter}.wav`;
    M.FS.mkdirTree("/s3gaze");
    M.FS.writeFile(path, bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes));
    const n = M.lengthBytesUTF8(path) + 1;
    const str = M._malloc(n);
    M.stringToUTF8(path, str, n);
    const p = M._malloc(12); // float* samples, size_t n, int32 rate (wasm32: 4 bytes each)
    try {
      const st = M._s3gaze_read_wav(str, p, p + 4, p + 8);
      if (st !== 0) throw new S3GazeError(st, M.UTF8ToString(M._s3gaze_last_error()));
      const ptr = M.HEAPU32[p >> 2], count = M.HEAPU32[(p >> 2) + 1], rate = M.HEAP32[(p >> 2) + 2];
      const samples = new Float32Array(M.HEAPF32.buffer, ptr, count).slice();
      M._s3gaze_free(ptr);
      return { samples, sampleRate: rate };
    } finally {
      M._free(p);
      M._free(str);
      M.FS.unlink(path);
    }
  }

  static async create(options = {}) {
    const M = await loadModule();
    return new S3Gaze(M, options);
  }

  constructor(M, o) {
    this._M = M;
    if (o.scene === undefined) throw new S3GazeError(1, "S3Gaze.create: options.scene is missing");
    const text = typeof o.scene === "string" ? o.scene : JSON.stringify(o.scene);
    const dir = `/s3gaze/session${++sessionCounter}`;
    if (o.files) {
      M.FS.mkdirTree(dir);
      for (const [name, bytes] of Object.entries(o.files)) {
        if (name.includes("..")) throw new S3GazeError(1, `S3Gaze.create: file name ${name} must stay inside the scene folder`);
        const slash = name.lastIndexOf("/");
        if (slash > 0) M.FS.mkdirTree(`${dir}/${name.slice(0, slash)}`);
        M.FS.writeFile(`${dir}/${name}`, bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes));
      }
    }
    // One rate per agent slot (the library checks the scene; JSON errors are its messages).
    const rates = Array.isArray(o.sampleRate) ? o.sampleRate : new Array(8).fill(o.sampleRate || 16000);
    const cap = o.capacity || 64;
    const stall = o.stall === "silence" ? 1 : 0;
    if (o.faceScan !== undefined && typeof o.faceScan !== "boolean")
      throw new S3GazeError(1, `S3Gaze.create: options.faceScan must be true or false, not ${JSON.stringify(o.faceScan)}`);
    const faceScan = o.faceScan === false ? 0 : 1;
    const textPtr = this._str(text);
    const namePtr = this._str(o.files ? `${dir}/scene.json` : "scene.json");
    const ratesPtr = M._malloc(4 * 8);
    for (let a = 0; a < 8; ++a) M.HEAP32[(ratesPtr >> 2) + a] = rates[a] || 0;
    const g = M._s3gw_open(textPtr, namePtr, o.fps || 0, o.seed ?? 1, ratesPtr, Math.min(rates.length, 8),
      o.queueSeconds || 0, stall, o.maxLagSeconds || 0, cap, faceScan, o.lowLatency ? 1 : 0);
    M._free(textPtr);
    M._free(namePtr);
    M._free(ratesPtr);
    if (!g) throw this._error(S3GazeError.prototype, 2);
    this._g = g;
    this._s = M._s3gw_session(g);
    this.agentCount = M._s3gw_agents(g);
    this.capacity = cap;
    this.rates = rates.slice(0, this.agentCount);
    this.fps = M._s3gaze_fps(this._s);
    /** Seconds of audio the pipeline needs beyond a frame's time before it releases it. */
    this.latencySeconds = M._s3gaze_session_latency_seconds(this._s);
    this.agents = [];
    for (let a = 0; a < this.agentCount; ++a) this.agents.push(M.UTF8ToString(M._s3gaze_agent_name(this._s, a)));
    this.targets = [];
    for (let i = 0; i < M._s3gaze_target_count(this._s); ++i) this.targets.push(M.UTF8ToString(M._s3gaze_target_name(this._s, i)));
    // One input buffer in wasm memory, grown (rarely) to the largest block pushed.
    this._inCap = 0;
    this._inPtr = 0;
    this._ensureInput(4096);
    this._keyPtr = M._malloc(24);  // setAgentPose / setHotspot: position, facing (6 floats)
    this._framesOut = { count: 0, agents: this.agentCount, first: 0 };
    this._firstFrame = 0;
    this._views();
  }

  _str(s) {
    const M = this._M;
    const n = M.lengthBytesUTF8(s) + 1;
    const p = M._malloc(n);
    M.stringToUTF8(s, p, n);
    return p;
  }
  _error(_proto, fallback) {
    const M = this._M;
    const msg = M.UTF8ToString(M._s3gaze_last_error());
    return new S3GazeError(fallback, msg || "s3gaze: failed");
  }
  _check(st) {
    if (st !== 0) {
      const M = this._M;
      throw new S3GazeError(st, M.UTF8ToString(M._s3gaze_last_error()));
    }
  }
  _ensureInput(n) {
    if (n <= this._inCap) return;
    const M = this._M;
    if (this._inPtr) M._free(this._inPtr);
    this._inCap = Math.max(n, 2 * this._inCap);
    this._inPtr = M._malloc(4 * this._inCap);
  }
  _agent(a) {
    if (typeof a === "number") return a;
    const i = this.agents.indexOf(a);
    if (i < 0) throw new S3GazeError(1, `s3gaze: no agent named ${a}`);
    return i;
  }
  // Views over the session's per-field frame arrays; made again only if memory grew.
  _views() {
    const M = this._M;
    const buf = M.HEAPU8.buffer;
    if (this._buf === buf) return;
    this._buf = buf;
    const m = this.capacity * this.agentCount;
    const f = (i, T, w) => new T(buf, M._s3gw_field(this._g, i), m * w);
    const o = this._framesOut;
    o.head = f(0, Float32Array, 3);
    o.eyeLeft = f(1, Float32Array, 2);
    o.eyeRight = f(2, Float32Array, 2);
    o.lookAt = f(3, Float32Array, 3);
    o.blink = f(4, Float32Array, 1);
    o.pAvert = f(5, Float32Array, 1);
    o.speech = f(6, Float32Array, 1);
    o.state = f(7, Int32Array, 1);
    o.target = f(8, Int32Array, 1);
    o.lid = f(9, Float32Array, 2);
  }

  /**
   * Queues a block of one agent's audio (Float32Array in [-1, 1], at the rate declared for the
   * agent). Returns true, or false when the agent's queue is full (nothing consumed: read the
   * frames, or the other agents' audio has not reached this time). Throws S3GazeError on bad
   * input. Allocates nothing in JavaScript (after the first block of the largest size).
   */
  pushAudio(agent, samples, sampleRate) {
    const M = this._M;
    const a = this._agent(agent);
    const rate = sampleRate ?? this.rates[a];
    this._ensureInput(samples.length);
    M.HEAPF32.set(samples, this._inPtr >> 2);
    const st = M._s3gaze_push_f32(this._s, a, this._inPtr, samples.length, rate);
    if (st === QUEUE_FULL) return false;
    this._check(st);
    return true;
  }

  /** A word of an agent (in start order, seconds from the stream's start). */
  pushWord(agent, startSeconds, endSeconds, endsSentence = false) {
    this._check(this._M._s3gaze_push_word(this._s, this._agent(agent), startSeconds, endSeconds, endsSentence ? 1 : 0));
  }

  /**
   * A script tag while streaming: { kind: "avert-up" | ... | "look-at" | "nod" | ..., agent,
   * target (look-at: hotspot or agent name), start, end (seconds), amplitudeDeg, durationSeconds }.
   * Accepted iff start >= nextTagTime(); otherwise throws (status 7, out of range).
   */
  pushTag(t) {
    const kind = TAG_KINDS.indexOf(t.kind);
    if (kind < 0) throw new S3GazeError(1, `s3gaze: unknown tag kind ${t.kind} (one of ${TAG_KINDS.join(", ")})`);
    let hot = -1, ag = -1;
    if (t.target !== undefined) {
      const i = this.targets.indexOf(t.target);
      if (i < 0) throw new S3GazeError(1, `s3gaze: look-at target ${t.target} is neither an agent nor a hotspot`);
      if (i < this.agentCount) ag = i; else hot = i - this.agentCount;
    }
    const end = t.end ?? t.start;
    this._check(this._M._s3gw_push_tag(this._g, kind, this._agent(t.agent ?? 0), hot, ag, t.start, end,
      t.amplitudeDeg || 0, t.durationSeconds || 0));
  }
  /** Tags starting at or after this time (seconds) can still be pushed. */
  nextTagTime() { return this._M._s3gaze_next_tag_time(this._s); }

  /**
   * A scene that changes while live: agent `agent` (index or name) stands at `position`
   * ([x, y, z], eye midpoint, world metres) facing `facing` ([x, y, z], not zero) at stream time
   * `t` seconds - e.g. the user's camera as the partner agent. Appends a key to the agent's keys
   * (position interpolated linearly from the previous key, facing by normalised linear
   * interpolation); a key given before the stream decides past the previous key (nextSceneTime()
   * trails the audio by latencySeconds) gives exactly the frames of the same keys in the scene.
   * Throws S3GazeError: 1 unknown agent or zero facing, 7 time going backwards (before the last
   * key or nextSceneTime()), 4 the key list is full (update at most ~45 times a second). Allocates
   * nothing.
   */
  setAgentPose(agent, t, position, facing) {
    const M = this._M, p = this._keyPtr >> 2;
    for (let c = 0; c < 3; ++c) M.HEAPF32[p + c] = position[c], M.HEAPF32[p + 3 + c] = facing[c];
    this._check(M._s3gaze_set_agent_pose(this._s, this._agent(agent), t, this._keyPtr, this._keyPtr + 12));
  }
  /**
   * Hotspot `hotspot` (index or name) is at `position` ([x, y, z]; null = the previous key's) with
   * `salience` (0..1; omitted or negative = the previous key's) at stream time `t` seconds: a key
   * appended as setAgentPose's (same rule and errors; 1 also for an unknown hotspot).
   */
  setHotspot(hotspot, t, position, salience = -1) {
    const M = this._M, p = this._keyPtr >> 2;
    let h = hotspot;
    if (typeof hotspot !== "number") {
      const i = this.targets.indexOf(hotspot, this.agentCount);
      if (i < 0) throw new S3GazeError(1, `s3gaze: no hotspot named ${hotspot}`);
      h = i - this.agentCount;
    }
    if (position) for (let c = 0; c < 3; ++c) M.HEAPF32[p + c] = position[c];
    this._check(M._s3gaze_set_hotspot(this._s, h, t, position ? this._keyPtr : 0, salience));
  }
  /** Scene keys at or after this time (seconds) can still be given. */
  nextSceneTime() { return this._M._s3gaze_next_scene_time(this._s); }

  /**
   * The frames ready now (at most `capacity`; call again while count === capacity). The same
   * object and the same typed arrays every call; entries [k * agents + a] for k < count:
   * head (pitch, yaw, roll), eyeLeft/eyeRight (pitch, yaw), lookAt (x, y, z), blink, pAvert,
   * speech, state (0 focus, 1 averted), target (index into targets, -1 none), lid (left, right:
   * upper-lid closure, 0 level gaze, 1 closed, negative raised; it follows the eye's pitch and
   * includes the blink). `first` is the
   * index of frame 0 of this batch in the stream (its time is first / fps).
   */
  frames() {
    const n = this._M._s3gw_pull(this._g);
    if (n < 0) throw this._error(null, 10);
    this._views();
    const o = this._framesOut;
    o.first = this._firstFrame;
    o.count = n;
    this._firstFrame += n;
    return o;
  }
  /** Frames waiting to be read. */
  framesReady() { return this._M._s3gaze_frames_ready(this._s); }

  /** Ends the stream (pads the agents behind with silence, flushes): read frames() after. */
  finish() {
    for (;;) {
      const st = this._M._s3gaze_stream_finish(this._s);
      if (st !== QUEUE_FULL) { this._check(st); return; }
      throw new S3GazeError(st, "s3gaze: finish: read the ready frames with frames(), then call finish() again");
    }
  }
  /** Starts a new stream (allocates; not for the audio thread). */
  reset() {
    this._check(this._M._s3gaze_stream_reset(this._s));
    this._firstFrame = 0;
  }
  /** { samplesIn: [...], silenceFilled: [...], samplesDropped: [...], samplesProcessed, framesEmitted } */
  stats() {
    const M = this._M, g = this._g, n = this.agentCount;
    const per = (w) => Array.from({ length: n }, (_, a) => M._s3gw_stat(g, w, a));
    return { samplesIn: per(0), silenceFilled: per(1), samplesDropped: per(2), samplesProcessed: M._s3gw_stat(g, 3, 0),
      framesEmitted: M._s3gw_stat(g, 4, 0) };
  }
  close() {
    if (!this._g) return;
    this._M._s3gw_close(this._g);
    this._M._free(this._inPtr);
    this._M._free(this._keyPtr);
    this._g = 0;
  }
}

/**
 * A residual-echo gate for the microphone (in place; allocates nothing): when the character's
 * audio of the same block (`reference`, what the page plays) is louder than the microphone by
 * more than `marginDb` (default 12 dB), the microphone block is taken as the character's voice
 * leaking in and silenced. Call it per block before pushAudio of the user's agent; it needs the
 * two blocks time-aligned (the page's own playback, as viewer/live.html has them), and does not
 * help when the user talks over the character more than marginDb below it.
 * Returns true if the block was silenced.
 */
export function gateLeak(mic, reference, marginDb = 12) {
  let em = 0, er = 0;
  const n = Math.min(mic.length, reference.length);
  for (let i = 0; i < n; ++i) { em += mic[i] * mic[i]; er += reference[i] * reference[i]; }
  if (er > 1e-8 * n && em < er * Math.pow(10, -marginDb / 10)) { mic.fill(0); return true; }
  return false;
}

export { TAG_KINDS };
export default S3Gaze;
