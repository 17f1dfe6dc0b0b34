# SPDX-License-Identifier: MIT
"""pytest suite of the Python binding (run by CTest: "bindings: python pytest").

Environment (set by bindings/python/tests.cmake): S3GAZE_LIBRARY, S3GAZE_DEMO_DIR, S3GAZE_TOOL,
S3GAZE_WORK, S3GAZE_README.
"""
import json
import os
import re
import subprocess

import numpy as np
import pytest

import s3gaze

DEMO = os.environ["S3GAZE_DEMO_DIR"]
TOOL = os.environ["S3GAZE_TOOL"]
SCENE = os.path.join(DEMO, "scene.json")
JSON_TOL = 0.5e-4 + 1e-9  # the JSON output has 4 decimals


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("s3gaze")


@pytest.fixture(scope="module")
def tool_json(work):
    out = work / "tool.json"
    subprocess.run([TOOL, "animate", SCENE, "-o", str(out), "--seed", "3"], check=True)
    with open(out) as f:
        return json.load(f), out


@pytest.fixture(scope="module")
def anim():
    return s3gaze.animate(SCENE, seed=3)


def test_animate_equals_tool_json(anim, tool_json):
    j, _ = tool_json
    assert j["frame_count"] > 800 and len(j["agents"]) == 2  # the reference loaded
    assert anim.frame_count == j["frame_count"]
    assert anim.fps == pytest.approx(j["fps"])
    assert anim.target_names == j["targets"]
    for ja in j["agents"]:
        a = anim[ja["name"]]
        for key in ("head", "eye_left", "eye_right", "look_at", "p_avert", "blink", "speech", "lid"):
            ref = np.asarray(ja[key], dtype=np.float64)
            assert a[key].shape == ref.shape, key
            assert np.max(np.abs(a[key] - ref)) <= JSON_TOL, key
        for key in ("state", "target"):
            assert np.array_equal(a[key], np.asarray(ja[key])), key
        assert a["state"].any() and (a["state"] == 0).any()  # the demo has both states


def test_export_json_is_the_tools_file(anim, tool_json, work):
    _, tool_path = tool_json
    out = work / "py.json"
    anim.export(out)
    # the tool names the WAVs relative to the output; so does the exporter: same directory
    assert out.read_bytes() == tool_path.read_bytes()
    anim.export(work / "py.gltf")
    assert (work / "py.bin").stat().st_size > 0
    anim.export(work / "py_any", format="bvh")
    assert (work / "py_any").read_text().startswith("HIERARCHY")


def test_dict_scene_equals_path(anim):
    with open(SCENE) as f:
        d = json.load(f)
    b = s3gaze.animate(d, seed=3, base_dir=DEMO)
    assert b.raw.tobytes() == anim.raw.tobytes()


def _stream(st, tracks, blocks, rate):
    pos = [0] * len(tracks)
    got = []
    while any(p < len(t) for p, t in zip(pos, tracks)):
        for a, t in enumerate(tracks):
            if pos[a] >= len(t):
                continue
            x = t[pos[a]:pos[a] + blocks[a]]
            try:
                st.push(a, x, rate)
            except s3gaze.QueueFull:
                continue
            pos[a] += len(x)
            got.append(st.frames().raw)
    st.finish()
    got.append(st.frames().raw)
    return np.concatenate(got)


def test_streaming_equals_offline(anim):
    tracks = [s3gaze.read_wav(os.path.join(DEMO, n + ".wav"))[0] for n in ("alice", "bob")]
    st = s3gaze.Stream(SCENE, seed=3)
    raw = _stream(st, tracks, [320, 1111], 16000)
    assert len(raw) == len(anim.raw)
    assert raw.tobytes() == anim.raw.tobytes()
    assert st.stats()["samples_in"] == [len(tracks[0]), len(tracks[1])]


def test_face_scan_off_is_the_tools_no_face_scan(anim, tool_json, work):
    # face_scan=False gives the tool's --no-face-scan output byte for byte; offline and streamed
    out = work / "tool_noscan.json"
    subprocess.run([TOOL, "animate", SCENE, "-o", str(out), "--seed", "3", "--no-face-scan"], check=True)
    off = s3gaze.animate(SCENE, seed=3, face_scan=False)
    mine = work / "py_noscan.json"
    off.export(mine)
    assert mine.read_bytes() == out.read_bytes()
    assert mine.read_bytes() != tool_json[1].read_bytes()  # not the default's (face scanning)
    assert s3gaze.animate(SCENE, seed=3, face_scan=True).raw.tobytes() == anim.raw.tobytes()
    # in focus on the partner: the look-at point is the partner's eye midpoint with it off, and
    # more than 2 mm away from it on most such frames with it on (at 100 fps: one frame per
    # decision tick; at other rates a frame can blend two ticks' points)
    eyes = {"alice": np.array([-0.6, 1.6, 0.0]), "bob": np.array([0.6, 1.7, 0.0])}
    off100 = s3gaze.animate(SCENE, seed=3, fps=100, face_scan=False)
    on100 = s3gaze.animate(SCENE, seed=3, fps=100)
    for name, partner in (("alice", "bob"), ("bob", "alice")):
        p = anim.target_names.index(partner)
        for a, check in ((off100, "off"), (on100, "on")):
            t = a[name]
            focus = (t["state"] == 0) & (t["target"] == p)
            d = np.linalg.norm(t["look_at"][focus] - eyes[partner], axis=1)
            assert focus.sum() > 100
            if check == "off":
                assert d.max() < 1e-4
            else:
                assert (d > 2e-3).sum() > focus.sum() / 2
    tracks = [s3gaze.read_wav(os.path.join(DEMO, n + ".wav"))[0] for n in ("alice", "bob")]
    raw = _stream(s3gaze.Stream(SCENE, seed=3, face_scan=False), tracks, [480, 777], 16000)
    assert raw.tobytes() == off.raw.tobytes()


def test_live_scene_updates_equal_keys_in_the_scene():
    # The user's camera (agent "user") and a hotspot move; given while streaming, each key
    # before the stream decides past the previous one, they give the frames of the same keys
    # in the scene dict.
    user = [{"t": 0.0 if i == 0 else 0.9 * i + 0.013, "position": [0.1 * (i % 3) - 0.1, 1.6, 1.2],
             "facing": [-1.0, 0.0, 0.0] if i % 4 == 3 else [0.0, 0.0, -1.0]} for i in range(7)]
    cam = [{"t": 0.8 * i, "position": [-0.8 + 0.2 * i, 1.3, 0.6], "salience": 0.9 if i == 4 else 0.2} for i in range(7)]

    def scene(n):
        return {"fps": 30, "agents": [{"name": "user", "keys": user[:n]},
                                      {"name": "avatar", "position": [0, 1.65, 0], "facing": [0, 0, 1]}],
                "hotspots": [{"name": "screen", "keys": cam[:n]}]}
    t = np.arange(16000 * 6) / 16000.0
    tracks = [np.where((t // 1.6) % 2 == a, 0.3 * np.sin(2 * np.pi * (120 + 70 * a) * t), 0.0).astype(np.float32)
              for a in range(2)]
    full = s3gaze.animate(scene(len(user)), seed=4, audio=tracks, sample_rate=16000)
    still = s3gaze.animate(scene(1), seed=4, audio=tracks, sample_rate=16000)
    assert full.raw.tobytes() != still.raw.tobytes()
    st = s3gaze.Stream(scene(1), seed=4)
    lat = s3gaze.latency_seconds
    nu = nc = 1
    got = []
    for off in range(0, len(t), 160):
        reach = (off + 160) / 16000.0
        while nu < len(user) and reach > user[nu - 1]["t"] + lat - 0.02:
            assert st.next_scene_time <= user[nu - 1]["t"]
            st.set_agent_pose("user", user[nu]["t"], user[nu]["position"], user[nu]["facing"])
            nu += 1
        while nc < len(cam) and reach > cam[nc - 1]["t"] + lat - 0.02:
            st.set_hotspot("screen", cam[nc]["t"], cam[nc]["position"], cam[nc]["salience"])
            nc += 1
        for a in range(2):
            st.push(a, tracks[a][off:off + 160], 16000)
        got.append(st.frames().raw)
    st.finish()
    got.append(st.frames().raw)
    assert nu == len(user) and nc == len(cam)
    assert np.concatenate(got).tobytes() == full.raw.tobytes()
    with pytest.raises(s3gaze.Error) as e:
        st.set_agent_pose("user", 1.0, [0, 1.6, 1], [0, 0, -1])
    assert e.value.code == 8  # after finish: no stream


def test_streaming_int16_and_resampled_equals_offline():
    # 12 s of the demo at 48 kHz (sample-and-hold upsampling: any signal will do), int16
    tracks = []
    for n in ("alice", "bob"):
        x, _ = s3gaze.read_wav(os.path.join(DEMO, n + ".wav"))
        tracks.append(np.round(np.repeat(x[:16000 * 12], 3) * 32767).astype(np.int16))
    off = s3gaze.animate(SCENE, seed=9, fps=25, audio=tracks, sample_rate=48000)
    assert off.frame_count == 300
    st = s3gaze.Stream(SCENE, seed=9, fps=25, sample_rates={"alice": 48000, "bob": 48000})
    raw = _stream(st, tracks, [4800, 777], 48000)
    assert raw.tobytes() == off.raw.tobytes()


def test_stream_redeclares_rate_on_first_push():
    x, _ = s3gaze.read_wav(os.path.join(DEMO, "alice.wav"))
    st = s3gaze.Stream(SCENE)
    st.push("alice", np.repeat(x[:16000], 2), 32000)  # first push: the rate is re-declared
    assert st.rates == [32000, 16000]
    with pytest.raises(s3gaze.Error) as e:
        st.push("alice", x[:160], 44100)  # later: refused with the library's message
    assert "44100" in e.value.message and "declared" in e.value.message


def test_bad_scene_raises_with_file_and_place(tmp_path):
    bad = tmp_path / "bad_scene.json"
    bad.write_text('{\n  "agents": [\n    {"name": "a", "position": [0, 1.6, 0], "facing": [0, 0, 1], "salience": 2}\n  ]\n}\n')
    with pytest.raises(s3gaze.Error) as e:
        s3gaze.animate(bad)
    msg = str(e.value)
    assert str(bad) in msg and "/agents/0" in msg, msg
    assert e.value.status == "bad input"
    bad.write_text('{\n  "agents": [\n    {"name": "a",, }\n  ]\n}\n')
    with pytest.raises(s3gaze.Error) as e:
        s3gaze.animate(bad)
    assert str(bad) in str(e.value) and "line 3" in str(e.value), str(e.value)
    with pytest.raises(s3gaze.Error) as e:
        s3gaze.animate(str(tmp_path / "nope.json"))
    assert e.value.status == "i/o error" and "nope.json" in str(e.value)
    with pytest.raises(s3gaze.Error) as e:
        s3gaze.animate({"agents": [{"name": "a", "position": [0, 1.6, 0], "facing": [0, 0, 1], "audio": "gone.wav"}]},
                       base_dir=str(tmp_path))
    assert "gone.wav" in str(e.value)


def test_features_equal_the_tool(work):
    wav = os.path.join(DEMO, "bob.wav")
    out = work / "bob.features.json"
    subprocess.run([TOOL, "features", wav, "-o", str(out)], check=True)
    with open(out) as f:
        j = json.load(f)
    a = s3gaze.features(wav)
    assert len(a["mfcc"]) == j["num_frames"] > 1000
    for key in ("mfcc", "logfbank", "ssc", "mel", "energy_db", "f0_hz"):
        assert np.array_equal(a[key], np.asarray(j[key], dtype=np.float32)), key
    assert np.array_equal(a["voiced"], np.asarray(j["voiced"])) and np.array_equal(a["speech"], np.asarray(j["speech"]))
    x, rate = s3gaze.read_wav(wav)
    b = s3gaze.features(x, rate)
    assert np.array_equal(b["mfcc"], a["mfcc"])


def test_readme_example(tmp_path):
    text = open(os.environ["S3GAZE_README"]).read()
    sec = text.split("## Bindings", 1)[1].split("\n## ", 1)[0]
    m = re.search(r"### Python.*?```python\n(.*?)```", sec, re.S)
    assert m, "README has no Python example under ## Bindings"
    code = m.group(1)
    assert len(code.strip().splitlines()) <= 6
    os.symlink(os.path.dirname(os.path.dirname(os.path.dirname(DEMO))) + "/examples", tmp_path / "examples")
    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(os.path.abspath(s3gaze.__file__))))
    r = subprocess.run([os.sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split()[0] == "906", r.stdout  # the demo's frame count at 30 fps
    assert (tmp_path / "demo.bvh").read_text().startswith("HIERARCHY")
