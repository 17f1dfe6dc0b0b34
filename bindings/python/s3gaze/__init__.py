# SPDX-License-Identifier: MIT
"""s3gaze: speech, script and scene driven head and eye animation (Python binding).

A ctypes binding of the s3gaze C API (one module for any CPython 3: Debian's python3,
Blender's bundled Python, Maya's mayapy). Needs NumPy.

    import s3gaze
    anim = s3gaze.animate("scene.json", seed=1)        # or a dict in the scene schema
    alice = anim["alice"]                               # per-agent NumPy arrays, the JSON output's names
    alice["head"]          # (frames, 3) pitch, yaw, roll in degrees
    anim.export("out.glb")

Streaming:

    st = s3gaze.Stream("scene.json", sample_rates={"alice": 48000})
    st.push("alice", samples_48k, 48000); st.push("bob", samples_16k, 16000)
    new = st.frames()                                   # the frames that became ready
    st.finish(); rest = st.frames()

Angles are degrees and positions metres, in the library's frame (docs/conventions.md:
right-handed, Y up, characters face +Z, yaw + to the character's left, pitch + downward).
Errors raise s3gaze.Error with the library's message ("FILE: PLACE: PROBLEM") and its code.
"""
import ctypes as _C
import json as _json
import os as _os

import numpy as _np

from . import _lib

__all__ = ["animate", "Stream", "Animation", "features", "read_wav", "Error", "version", "library_path",
           "latency_seconds", "TAG_KINDS", "FORMATS"]

_L, library_path = _lib.load()

DEG = 57.29577951308232087680  # degrees per radian, as the exporters use it

FORMATS = ("json", "csv", "bvh", "gltf", "glb", "livelink", "arkit", "anim", "svg")
TAG_KINDS = ("avert-up", "avert-down", "avert-left", "avert-right", "no-aversion", "aversion", "look-at",
             "nod", "shake", "tilt", "eye-roll", "look-up")
STATUS_NAMES = ("ok", "invalid argument", "bad input", "i/o error", "capacity exceeded", "queue full",
                "non-finite value", "out of range", "wrong state", "out of memory", "internal error")

# The C structs, as NumPy dtypes / ctypes structures (the layouts of bindings/c/include/s3gaze.h).
FRAME_DTYPE = _np.dtype([("head", "<f4", (3,)), ("eye_left", "<f4", (2,)), ("eye_right", "<f4", (2,)),
                         ("look_at", "<f4", (3,)), ("p_avert", "<f4"), ("blink", "<f4"), ("speech", "<f4"),
                         ("state", "<i4"), ("target", "<i4")])
assert FRAME_DTYPE.itemsize == 60
FEATURE_DTYPE = _np.dtype([("mfcc", "<f4", (13,)), ("logfbank", "<f4", (26,)), ("ssc", "<f4", (26,)),
                           ("mel", "<f4", (64,)), ("energy_db", "<f4"), ("f0_hz", "<f4"), ("voiced", "<f4"),
                           ("speech", "<f4"), ("periodicity", "<f4")])


class _Options(_C.Structure):
    _fields_ = [("struct_size", _C.c_uint32), ("fps", _C.c_double), ("seed", _C.c_uint64),
                ("sample_rate", _C.c_int32 * 8), ("queue_seconds", _C.c_double), ("stall_rule", _C.c_int32),
                ("max_lag_seconds", _C.c_double), ("word_capacity", _C.c_uint32), ("tag_capacity", _C.c_uint32),
                ("pad_tracks", _C.c_int32), ("face_scan", _C.c_int32), ("low_latency", _C.c_int32)]


assert _C.sizeof(_Options) == 104


class _Tag(_C.Structure):
    _fields_ = [("kind", _C.c_int32), ("agent", _C.c_int32), ("target_hotspot", _C.c_int32),
                ("target_agent", _C.c_int32), ("start_s", _C.c_double), ("end_s", _C.c_double),
                ("amplitude_deg", _C.c_float), ("duration_s", _C.c_float)]


class _Audio(_C.Structure):
    _fields_ = [("tracks", _C.POINTER(_C.c_void_p)), ("samples", _C.c_size_t), ("sample_rate", _C.c_int32),
                ("sample_format", _C.c_int32)]


class _Stats(_C.Structure):
    _fields_ = [("samples_in", _C.c_uint64 * 8), ("silence_filled", _C.c_uint64 * 8),
                ("samples_dropped", _C.c_uint64 * 8), ("samples_processed", _C.c_uint64),
                ("frames_emitted", _C.c_uint64)]


_P = _C.c_void_p
_sz = _C.c_size_t


def _sig(name, res, *args):
    f = getattr(_L, name)
    f.restype = res
    f.argtypes = list(args)
    return f


_sig("s3gaze_version", _C.c_char_p)
_sig("s3gaze_last_error", _C.c_char_p)
_sig("s3gaze_latency_seconds", _C.c_double)
_sig("s3gaze_options_init", None, _C.POINTER(_Options))
# minor ABI 3: options of the 104-byte layout (face_scan); an older library fills the 96 bytes of its own
_HAS_FACE_SCAN = hasattr(_L, "s3gaze_options_init_sized")
if _HAS_FACE_SCAN:
    _sig("s3gaze_options_init_sized", _C.c_int, _C.POINTER(_Options), _C.c_uint32)
_sig("s3gaze_session_open", _C.c_int, _C.c_char_p, _C.POINTER(_Options), _C.POINTER(_P))
_sig("s3gaze_session_from_json", _C.c_int, _C.c_char_p, _C.c_char_p, _C.c_char_p, _C.POINTER(_Options), _C.POINTER(_P))
_sig("s3gaze_session_close", None, _P)
_sig("s3gaze_agent_count", _sz, _P)
_sig("s3gaze_fps", _C.c_double, _P)
_sig("s3gaze_agent_name", _C.c_char_p, _P, _sz)
_sig("s3gaze_target_count", _sz, _P)
_sig("s3gaze_target_name", _C.c_char_p, _P, _sz)
_sig("s3gaze_media_samples", _sz, _P)
_sig("s3gaze_frame_count_for", _sz, _P, _sz, _C.c_int32)
_sig("s3gaze_animate", _C.c_int, _P, _C.POINTER(_Audio), _P, _sz, _C.POINTER(_sz))
_sig("s3gaze_stream_reset", _C.c_int, _P)
_sig("s3gaze_push_f32", _C.c_int, _P, _sz, _P, _sz, _C.c_int32)
_sig("s3gaze_push_i16", _C.c_int, _P, _sz, _P, _sz, _C.c_int32)
_sig("s3gaze_push_word", _C.c_int, _P, _sz, _C.c_double, _C.c_double, _C.c_int)
_sig("s3gaze_push_tag", _C.c_int, _P, _C.POINTER(_Tag))
_sig("s3gaze_next_tag_time", _C.c_double, _P)
_F3 = _C.c_float * 3
if hasattr(_L, "s3gaze_abi_minor"):  # minor ABI 1: a scene that changes while live
    _sig("s3gaze_abi_minor", _C.c_uint32)
    _sig("s3gaze_set_agent_pose", _C.c_int, _P, _sz, _C.c_double, _C.POINTER(_C.c_float), _C.POINTER(_C.c_float))
    _sig("s3gaze_set_hotspot", _C.c_int, _P, _sz, _C.c_double, _C.POINTER(_C.c_float), _C.c_float)
    _sig("s3gaze_next_scene_time", _C.c_double, _P)
_sig("s3gaze_pull", _C.c_int, _P, _P, _sz, _C.POINTER(_sz))
_sig("s3gaze_frames_ready", _sz, _P)
_sig("s3gaze_stream_finish", _C.c_int, _P)
_sig("s3gaze_stream_get_stats", _C.c_int, _P, _C.POINTER(_Stats))
_sig("s3gaze_export", _C.c_int, _P, _P, _sz, _C.c_char_p, _C.c_char_p)
_sig("s3gaze_read_wav", _C.c_int, _C.c_char_p, _C.POINTER(_C.POINTER(_C.c_float)), _C.POINTER(_sz), _C.POINTER(_C.c_int32))
_sig("s3gaze_free", None, _P)
_sig("s3gaze_features", _C.c_int, _P, _sz, _C.c_int32, _P, _sz, _C.POINTER(_sz))

version = _L.s3gaze_version().decode()
latency_seconds = _L.s3gaze_latency_seconds()


class Error(Exception):
    """A failed s3gaze call: `code` (an s3gaze_status), `status` (its name) and the library's message."""

    def __init__(self, code, message):
        super().__init__(message)
        self.code = code
        self.status = STATUS_NAMES[code] if 0 <= code < len(STATUS_NAMES) else "unknown"
        self.message = message


class QueueFull(Error):
    """Streaming: no room now (pull frames, or push the other agents' audio first)."""


def _check(code):
    if code != 0:
        msg = (_L.s3gaze_last_error() or b"").decode("utf-8", "replace")
        raise (QueueFull if code == 5 else Error)(code, msg)


def _b(s):
    return None if s is None else _os.fsencode(s) if not isinstance(s, bytes) else s


def _options(seed, fps, sample_rates=None, queue_seconds=None, stall=None, max_lag_seconds=None, pad_tracks=False,
             face_scan=True):
    o = _Options()
    if _HAS_FACE_SCAN:
        _check(_L.s3gaze_options_init_sized(_C.byref(o), _C.sizeof(o)))
        o.face_scan = 1 if face_scan else 0
    else:
        _L.s3gaze_options_init(_C.byref(o))  # struct_size 96: face scanning, the library's only behaviour
        if not face_scan:
            raise Error(1, "face_scan=False needs a library of minor ABI 3 (s3gaze_options.face_scan); %s has none"
                        % library_path)
    o.seed = int(seed)
    o.fps = float(fps or 0.0)
    for i, r in enumerate(sample_rates or []):
        o.sample_rate[i] = int(r or 0)
    if queue_seconds is not None:
        o.queue_seconds = float(queue_seconds)
    if stall is not None:
        o.stall_rule = {"wait": 0, "silence": 1}[stall]
    if max_lag_seconds is not None:
        o.max_lag_seconds = float(max_lag_seconds)
    o.pad_tracks = 1 if pad_tracks else 0
    return o


class _Session:
    """Owns one C session (one thread at a time)."""

    def __init__(self, scene, options, base_dir=None):
        h = _P()
        if isinstance(scene, dict):
            text = _json.dumps(scene).encode()
            _check(_L.s3gaze_session_from_json(text, _b(base_dir or _os.getcwd()), b"<dict>", _C.byref(options), _C.byref(h)))
        elif isinstance(scene, (str, bytes, _os.PathLike)):
            _check(_L.s3gaze_session_open(_b(_os.fspath(scene)), _C.byref(options), _C.byref(h)))
        else:
            raise TypeError("scene must be a path or a dict in the scene schema (docs/scene-schema.md)")
        self.h = h
        self.n = _L.s3gaze_agent_count(h)
        self.fps = _L.s3gaze_fps(h)
        self.names = [_L.s3gaze_agent_name(h, i).decode() for i in range(self.n)]
        self.targets = [_L.s3gaze_target_name(h, i).decode() for i in range(_L.s3gaze_target_count(h))]

    def close(self):
        if self.h:
            _L.s3gaze_session_close(self.h)
            self.h = None

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def agent_index(self, agent):
        if isinstance(agent, str):
            if agent not in self.names:
                raise Error(1, "no agent named %r (agents: %s)" % (agent, ", ".join(self.names)))
            return self.names.index(agent)
        return int(agent)


def _tracks(frames, n, names):
    """(frames*n,) FRAME_DTYPE -> {name: {json field: array}} in degrees (as the JSON output)."""
    f = frames.reshape(-1, n) if n else frames.reshape(0, 0)
    out = {}
    for a, name in enumerate(names):
        c = f[:, a]
        out[name] = {
            "head": c["head"].astype(_np.float64) * DEG,
            "eye_left": c["eye_left"].astype(_np.float64) * DEG,
            "eye_right": c["eye_right"].astype(_np.float64) * DEG,
            "look_at": c["look_at"].astype(_np.float64),
            "state": (c["state"] != 0).astype(_np.int8),
            "p_avert": c["p_avert"].astype(_np.float64),
            "blink": c["blink"].astype(_np.float64),
            "target": c["target"].astype(_np.int32),
            "speech": c["speech"].astype(_np.float64),
            "lid": _lids(c),
        }
    return out


def _lids(c):
    """(frames, 2) upper-lid closure of the left and right eye: the law of include/s3gaze/motion/eyelid.hpp
    (docs/output-formats.md, "Eyelids") on the frames' eye pitch (radians) and blink, in float32."""
    f32 = _np.float32
    close, up_max = f32(0.87266463), f32(0.8) * f32(0.61086524) / f32(0.87266463)
    b = _np.clip(_np.nan_to_num(c["blink"].astype(f32)), f32(0), f32(1))
    out = _np.empty((len(c), 2), dtype=_np.float64)
    for e, key in enumerate(("eye_left", "eye_right")):
        p = c[key][:, 0].astype(f32) if len(c) else _np.zeros(0, f32)
        g = _np.where(p >= 0, _np.minimum(f32(1), f32(1.0) * p / close), _np.maximum(-up_max, f32(0.8) * p / close))
        out[:, e] = (g + (f32(1) - g) * b).astype(f32)
    return out


class Animation:
    """The frames of a run: `anim[name]` (or `anim.agents[name]`) is a dict of NumPy arrays named as
    in the JSON output (head, eye_left, eye_right in degrees; look_at in metres; state, p_avert,
    blink, target, speech, lid: (frames, 2) upper-lid closure per eye). `raw` keeps the C frames (radians), frame-major."""

    def __init__(self, session, raw):
        self._s = session
        self.raw = raw
        self.fps = session.fps
        self.agent_names = list(session.names)
        self.target_names = list(session.targets)
        self.frame_count = len(raw) // max(1, session.n)
        self.agents = _tracks(raw, session.n, session.names)

    def __getitem__(self, name):
        return self.agents[name]

    def __iter__(self):
        return iter(self.agent_names)

    def export(self, path, format=None):
        """Writes any export format (json, csv, bvh, gltf, glb, livelink, arkit, anim, svg; default: from
        the extension)."""
        raw = _np.ascontiguousarray(self.raw)
        _check(_L.s3gaze_export(self._s.h, raw.ctypes.data, self.frame_count, _b(_os.fspath(path)), _b(format)))


def _as_audio(samples):
    a = _np.asarray(samples)
    if a.dtype == _np.int16:
        return _np.ascontiguousarray(a), 1
    return _np.ascontiguousarray(a, dtype=_np.float32), 0


def animate(scene, seed=1, fps=None, audio=None, sample_rate=16000, base_dir=None, pad_tracks=False, face_scan=True):
    """Animates a scene offline. `scene`: a scene file path or a dict in the scene schema (its media
    paths relative to `base_dir`, default the current directory). `audio`: None (the scene's WAVs) or
    one array per agent (float in [-1, 1] or int16) at `sample_rate`. `face_scan` (default True): in
    focus on the partner the fixations move about the partner's face; False holds the partner's eye
    midpoint (the tool's --no-face-scan). Returns an Animation."""
    s = _Session(scene, _options(seed, fps, pad_tracks=pad_tracks, face_scan=face_scan), base_dir)
    au = None
    keep = []
    if audio is not None:
        if len(audio) != s.n:
            raise Error(1, "audio has %d tracks, the scene %d agents" % (len(audio), s.n))
        arrs = [_as_audio(x) for x in audio]
        fmts = {f for _, f in arrs}
        lens = {len(x) for x, _ in arrs}
        if len(fmts) != 1 or len(lens) != 1:
            raise Error(1, "audio tracks must share one dtype and one length")
        keep = [x for x, _ in arrs]
        ptrs = (_C.c_void_p * s.n)(*[x.ctypes.data for x in keep])
        au = _Audio(_C.cast(ptrs, _C.POINTER(_C.c_void_p)), lens.pop(), int(sample_rate), fmts.pop())
        count = _L.s3gaze_frame_count_for(s.h, au.samples, au.sample_rate)
    else:
        count = _L.s3gaze_frame_count_for(s.h, _L.s3gaze_media_samples(s.h), 16000)
    raw = _np.zeros(count * s.n, dtype=FRAME_DTYPE)
    got = _sz()
    _check(_L.s3gaze_animate(s.h, _C.byref(au) if au is not None else None, raw.ctypes.data, count, _C.byref(got)))
    return Animation(s, raw[: got.value * s.n])


class Stream:
    """Streaming session: push audio per agent as it arrives, pull the frames that became ready.

    `sample_rates`: a dict {agent name or index: Hz} or a list (default 16000). The first push of
    an agent at another rate, before any audio was pushed, re-declares it. `stall`: "wait"
    (default; a full queue raises QueueFull) or "silence" (an agent more than `max_lag_seconds`
    behind is assumed silent). `face_scan`: as for animate(). One thread at a time."""

    def __init__(self, scene, seed=1, fps=None, sample_rates=None, queue_seconds=None, stall=None,
                 max_lag_seconds=None, base_dir=None, face_scan=True):
        self._args = dict(seed=seed, fps=fps, queue_seconds=queue_seconds, stall=stall, max_lag_seconds=max_lag_seconds,
                          face_scan=face_scan)
        self._scene, self._base = scene, base_dir
        self._s = _Session(scene, _options(**self._args), base_dir)
        self.rates = [16000] * self._s.n
        for k, v in (sample_rates.items() if isinstance(sample_rates, dict) else enumerate(sample_rates or [])):
            self.rates[self._s.agent_index(k)] = int(v)
        if sample_rates:
            self._reopen()
        self._started = False
        self._chunks = []
        self._buf = _np.zeros(max(64, int(self._s.fps * 2)) * self._s.n, dtype=FRAME_DTYPE)
        self.agent_names = list(self._s.names)
        self.fps = self._s.fps

    def _reopen(self):
        self._s.close()
        self._s = _Session(self._scene, _options(sample_rates=self.rates, **self._args), self._base)

    def push(self, agent, samples, rate=16000):
        """Queues audio of one agent (float in [-1, 1] or int16 NumPy array) at `rate` Hz."""
        a = self._s.agent_index(agent)
        if not 0 <= a < self._s.n:
            raise Error(1, "agent %d out of range (%d agents)" % (a, self._s.n))
        if int(rate) != self.rates[a] and not self._started:
            self.rates[a] = int(rate)
            self._reopen()
        x, fmt = _as_audio(samples)
        fn = _L.s3gaze_push_i16 if fmt else _L.s3gaze_push_f32
        self._started = True
        _check(fn(self._s.h, a, x.ctypes.data, len(x), int(rate)))
        self._pull()

    def push_word(self, agent, start_s, end_s, ends_sentence=False):
        _check(_L.s3gaze_push_word(self._s.h, self._s.agent_index(agent), start_s, end_s, 1 if ends_sentence else 0))

    def push_tag(self, kind, agent, start_s, end_s=None, target=None, amplitude_deg=0.0, duration_s=0.0):
        """A script tag while streaming (kind: one of TAG_KINDS; target: a hotspot or agent name for look-at)."""
        t = _Tag(TAG_KINDS.index(kind), self._s.agent_index(agent), -1, -1, float(start_s),
                 float(start_s if end_s is None else end_s), float(amplitude_deg), float(duration_s))
        if target is not None:
            if target in self._s.names:
                t.target_agent = self._s.names.index(target)
            else:
                t.target_hotspot = self._s.targets.index(target) - self._s.n
        _check(_L.s3gaze_push_tag(self._s.h, _C.byref(t)))

    @property
    def next_tag_time(self):
        return _L.s3gaze_next_tag_time(self._s.h)

    def set_agent_pose(self, agent, t, position, facing):
        """A scene that changes while live: the agent's eye midpoint `position` and `facing`
        (world, metres) at stream time `t` s, appended as a key (docs/engines.md). Needs a library
        of minor ABI version >= 1. Raises Error: 1 unknown agent or zero facing, 7 time going
        backwards, 4 key list full."""
        self._minor1("s3gaze_set_agent_pose")
        self._started = True  # the sample rates stay as declared (no re-open after a key)
        _check(_L.s3gaze_set_agent_pose(self._s.h, self._s.agent_index(agent), float(t), _F3(*position), _F3(*facing)))

    def set_hotspot(self, hotspot, t, position=None, salience=-1.0):
        """Hotspot (index or name) at `position` (None: the previous key's) with `salience`
        (negative: the previous key's) at stream time `t` s, appended as a key."""
        self._minor1("s3gaze_set_hotspot")
        h = hotspot if isinstance(hotspot, int) else self._s.targets.index(hotspot, self._s.n) - self._s.n
        self._started = True
        pos = _F3(*position) if position is not None else None
        _check(_L.s3gaze_set_hotspot(self._s.h, h, float(t), pos, float(salience)))

    @property
    def next_scene_time(self):
        self._minor1("s3gaze_next_scene_time")
        return _L.s3gaze_next_scene_time(self._s.h)

    @staticmethod
    def _minor1(name):
        if not hasattr(_L, "s3gaze_abi_minor") or _L.s3gaze_abi_minor() < 1:
            raise Error(1, "%s: the loaded libs3gaze is older than minor ABI version 1" % name)

    def _pull(self):
        got = _sz()
        while True:
            cap = len(self._buf) // self._s.n
            _check(_L.s3gaze_pull(self._s.h, self._buf.ctypes.data, cap, _C.byref(got)))
            if got.value == 0:
                return
            self._chunks.append(self._buf[: got.value * self._s.n].copy())

    def finish(self):
        """Ends the stream (shorter agents padded with silence); the remaining frames become ready."""
        while True:
            code = _L.s3gaze_stream_finish(self._s.h)
            if code != 5:
                _check(code)
                break
            self._pull()
        self._pull()

    def frames(self):
        """The frames that became ready since the last call, as an Animation (possibly empty)."""
        self._pull()
        raw = _np.concatenate(self._chunks) if self._chunks else _np.zeros(0, dtype=FRAME_DTYPE)
        self._chunks = []
        return Animation(self._s, raw)

    def stats(self):
        st = _Stats()
        _check(_L.s3gaze_stream_get_stats(self._s.h, _C.byref(st)))
        n = self._s.n
        return {"samples_in": list(st.samples_in[:n]), "silence_filled": list(st.silence_filled[:n]),
                "samples_dropped": list(st.samples_dropped[:n]), "samples_processed": st.samples_processed,
                "frames_emitted": st.frames_emitted}

    def reset(self):
        """Starts a new stream with the same scene."""
        _check(_L.s3gaze_stream_reset(self._s.h))
        self._chunks = []

    def close(self):
        self._s.close()


def read_wav(path):
    """(samples float32 in [-1, 1], sample_rate) of a WAV (any PCM/float layout, channels averaged)."""
    p = _C.POINTER(_C.c_float)()
    n = _sz()
    r = _C.c_int32()
    _check(_L.s3gaze_read_wav(_b(_os.fspath(path)), _C.byref(p), _C.byref(n), _C.byref(r)))
    try:
        x = _np.ctypeslib.as_array(p, shape=(n.value,)).copy() if n.value else _np.zeros(0, _np.float32)
    finally:
        _L.s3gaze_free(p)
    return x, r.value


def features(wav_or_array, sample_rate=16000):
    """The audio front end's features at 100 frames/s, as `s3gaze features`: a dict with mfcc (F, 13),
    logfbank (F, 26), ssc (F, 26), mel (F, 64), energy_db, f0_hz, voiced, speech, periodicity.
    Accepts a WAV path or a float array (in [-1, 1]) at `sample_rate`."""
    if isinstance(wav_or_array, (str, bytes, _os.PathLike)):
        x, sample_rate = read_wav(wav_or_array)
    else:
        x = _np.asarray(wav_or_array)
        x = x.astype(_np.float32) / 32768.0 if x.dtype == _np.int16 else _np.ascontiguousarray(x, dtype=_np.float32)
    n = _sz()
    _check(_L.s3gaze_features(x.ctypes.data, len(x), int(sample_rate), None, 0, _C.byref(n)))
    out = _np.zeros(n.value, dtype=FEATURE_DTYPE)
    _check(_L.s3gaze_features(x.ctypes.data, len(x), int(sample_rate), out.ctypes.data, n.value, _C.byref(n)))
    out = out[: n.value]
    d = {k: _np.array(out[k]) for k in FEATURE_DTYPE.names}
    d["voiced"] = d["voiced"] != 0
    d["speech"] = d["speech"] != 0
    d["frame_rate"] = 100
    return d
