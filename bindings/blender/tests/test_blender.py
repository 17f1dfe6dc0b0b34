# SPDX-License-Identifier: MIT
"""Headless Blender test of the s3gaze add-on:
    blender -b --factory-startup --python-exit-code 1 --python test_blender.py -- TOOL DEMO_DIR WORK

Builds two Rigify-metarig-like armatures in Blender's Z-up world (bones spine, spine.004,
spine.006 = head, eye.L, eye.R; the head bone tilted and rolled, the eye bones rolled, the
armature objects turned to face each other), a mesh with eyeBlinkLeft/Right shape keys, a moving
hotspot (an animated empty) and a static one, the demo's speech, transcripts and script (as a
text block). Runs the add-on's Animate operator, then the s3gaze tool on the scene the add-on
built (it keeps it in the text block "s3gaze_scene.json"), and checks frame by frame:
  - head and eye rotations of the posed bones, expressed back in the character's s3gaze frame,
    equal the tool JSON's angles within 0.01 degrees (this covers the bone-space keys: they are
    what poses the bones);
  - each eye bone's ray (from its head along its axis) passes within 0.5 degrees of the JSON's
    look-at point on the frames where the JSON's own eye geometry does (saccades, vergence
    limits and microsaccades leave the eyes off the point on some frames, in the JSON too), and
    within 0.05 degrees of the JSON's own eye ray on every frame;
  - blink shape key keys equal the JSON's max(0, lid) (the upper lid, blink included);
  - the moving hotspot was resampled to at most 64 keys;
  - "Import s3gaze JSON" of the tool's file writes the same keys.
"""
import json
import math
import os
import subprocess
import sys

import bpy
from mathutils import Matrix, Vector

argv = sys.argv[sys.argv.index("--") + 1:]
TOOL, DEMO, WORK = argv[:3]
os.makedirs(WORK, exist_ok=True)
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
import s3gaze_blender as addon  # noqa: E402

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAILED:", what)


bpy.ops.wm.read_factory_settings(use_empty=True)
addon.register()
scene = bpy.context.scene
scene.render.fps = 30
scene.render.fps_base = 1.0
scene.frame_start = 1


def make_rig(name, location, turn_deg, head_roll, eye_rolls):
    arm = bpy.data.armatures.new(name)
    ob = bpy.data.objects.new(name, arm)
    scene.collection.objects.link(ob)
    ob.location = location
    ob.rotation_euler = (0.0, 0.0, math.radians(turn_deg))
    bpy.context.view_layer.objects.active = ob
    bpy.ops.object.mode_set(mode="EDIT")
    eb = arm.edit_bones
    spine = eb.new("spine"); spine.head = (0, 0, 1.0); spine.tail = (0, 0.01, 1.40)
    neck = eb.new("spine.004"); neck.head = (0, 0.01, 1.40); neck.tail = (0, 0.02, 1.52); neck.parent = spine
    neck.use_connect = True
    head = eb.new("spine.006"); head.head = (0, 0.02, 1.52); head.tail = (0.0, 0.05, 1.74); head.parent = neck
    head.roll = head_roll
    for side, x, roll in (("L", 0.031, eye_rolls[0]), ("R", -0.031, eye_rolls[1])):
        e = eb.new("eye." + side)
        e.head = (x, -0.085, 1.64)
        e.tail = (x, -0.105, 1.64)  # the metarig's eyes point forward (-Y)
        e.roll = roll
        e.parent = head
    bpy.ops.object.mode_set(mode="OBJECT")
    return ob


alice = make_rig("alice", (-0.6, 0.0, 0.0), 90.0, 0.35, (0.4, -0.25))   # faces +X
bob = make_rig("bob", (0.6, 0.0, 0.1), -90.0, -0.2, (0.7, 1.1))         # faces -X, 10 cm taller
for ob in (alice, bob):
    for bname in ("spine.006", "eye.L", "eye.R"):
        q = (ob.matrix_world @ ob.data.bones[bname].matrix_local).to_quaternion()
        check(q.angle > 0.1, "%s/%s has a non-identity rest orientation" % (ob.name, bname))

# a face mesh with blink shape keys, parented to alice
me = bpy.data.meshes.new("alice_face")
me.from_pydata([(0, 0, 0), (0.1, 0, 0), (0, 0.1, 0)], [], [(0, 1, 2)])
face = bpy.data.objects.new("alice_face", me)
scene.collection.objects.link(face)
face.parent = alice
face.shape_key_add(name="Basis")
face.shape_key_add(name="eyeBlinkLeft")
face.shape_key_add(name="eyeBlinkRight")

# hotspots: a static lamp, a poster that moves (animated empty)
lamp = bpy.data.objects.new("lamp", None)
scene.collection.objects.link(lamp)
lamp.location = (0.9, 0.6, 2.1)
poster = bpy.data.objects.new("poster", None)
scene.collection.objects.link(poster)
poster.location = (-1.0, -2.2, 1.9)
poster.keyframe_insert("location", frame=1)
poster.location = (1.0, -2.2, 1.5)
poster.keyframe_insert("location", frame=600)
poster["s3gaze_salience"] = 0.6

st = scene.s3gaze
for ob in (alice, bob):
    ch = st.characters.add()
    ch.object = ob
    ch.preset = "RIGIFY"
    ch.audio = os.path.join(DEMO, ob.name + ".wav")
    ch.transcript = os.path.join(DEMO, ob.name + ".json")
txt = bpy.data.texts.new("script")
txt.from_string(open(os.path.join(DEMO, "script.txt")).read())
st.script = "script"
st.seed = 1

for ob in scene.objects:
    ob.select_set(ob in (lamp, poster))
res = bpy.ops.s3gaze.animate()
check(res == {"FINISHED"}, "Animate finished: %s" % res)

scene_d = json.loads(bpy.data.texts["s3gaze_scene.json"].as_string())
check(len(scene_d.get("hotspots", [])) == 2, "two hotspots")
moving = [h for h in scene_d.get("hotspots", []) if "keys" in h]
check(len(moving) == 1 and 2 <= len(moving[0]["keys"]) <= 64, "the poster is a moving hotspot with <= 64 keys")
scene_path = os.path.join(WORK, "blender_scene.json")
with open(scene_path, "w") as f:
    json.dump(scene_d, f, indent=1)
tool_json = os.path.join(WORK, "blender_tool.json")
subprocess.run([TOOL, "animate", scene_path, "-o", tool_json, "--seed", "1"], check=True)
J = json.load(open(tool_json))
agents = {a["name"]: a for a in J["agents"]}
N = J["frame_count"]
check(N > 800 and set(agents) == {"alice", "bob"}, "the tool's JSON loaded (%d frames)" % N)


# ---- checks --------------------------------------------------------------------------------
def angles_of(R):
    """(pitch, yaw, roll) of R = Ry(yaw) Rx(pitch) Rz(roll), s3gaze coordinates (degrees)."""
    f = R @ Vector((0, 0, 1))
    yaw = math.atan2(f.x, f.z)
    pitch = math.atan2(-f.y, math.hypot(f.x, f.z))
    Rr = (addon.rot_s3(pitch, yaw, 0.0)).inverted() @ R
    roll = math.atan2(Rr[1][0], Rr[0][0])
    return math.degrees(pitch), math.degrees(yaw), math.degrees(roll)


def wrap(d):
    return (d + 180.0) % 360.0 - 180.0


T = addon.T_S3_FROM_B  # Blender -> s3gaze coordinates
worst = {"head": 0.0, "eye": 0.0, "ray_vs_json_ray": 0.0}
hits = {"blender": 0, "json": 0, "both": 0, "json_frames": 0}
fc_cache = {}
rigs = {r.name: r for r in (addon.Rig(ch) for ch in st.characters)}
for k in range(N):
    scene.frame_set(scene.frame_start + k)
    for name, ob in (("alice", alice), ("bob", bob)):
        r, a = rigs[name], agents[name]
        mw = ob.matrix_world
        C = r.C  # columns: the character's left, up, forward in Blender world
        def world_rot(bname):
            pb, b = ob.pose.bones[bname], ob.data.bones[bname]
            return ((mw @ pb.matrix).to_3x3().normalized() @ (mw @ b.matrix_local).to_3x3().normalized().inverted())
        Rh = world_rot("spine.006")
        ph, yh, rh = angles_of(C.transposed() @ Rh @ C)
        jh = a["head"][k]
        worst["head"] = max(worst["head"], abs(ph - jh[0]), abs(wrap(yh - jh[1])), abs(wrap(rh - jh[2])))
        look_b = addon.from_s3(a["look_at"][k])
        for side, key in (("L", "eye_left"), ("R", "eye_right")):
            Re = world_rot("eye." + side)
            pe, ye, re_ = angles_of(C.transposed() @ (Rh.inverted() @ Re) @ C)
            je = a[key][k]
            worst["eye"] = max(worst["eye"], abs(pe - je[0]), abs(wrap(ye - je[1])), abs(re_))
            pb = ob.pose.bones["eye." + side]
            origin = mw @ pb.head
            ray = ((mw @ pb.matrix).to_3x3() @ Vector((0, 1, 0))).normalized()
            to_pt = (look_b - origin).normalized()
            ang_b = math.degrees(ray.angle(to_pt, 0.0))
            # the JSON's own eye: pivot + R_head * offset; direction R_head * R_eye * forward (s3gaze frame)
            Cs = T @ C  # character frame in s3gaze world coordinates
            Rhead = addon.rot_s3(math.radians(jh[0]), math.radians(jh[1]), math.radians(jh[2]))
            Reye = addon.rot_s3(math.radians(je[0]), math.radians(je[1]))
            off = Vector(a["eye_left_offset" if side == "L" else "eye_right_offset"])
            eye_s = Vector(a["position"]) + Cs @ (Rhead @ off)
            dir_s = (Cs @ (Rhead @ (Reye @ Vector((0, 0, 1))))).normalized()
            ang_j = math.degrees(dir_s.angle((Vector(a["look_at"][k]) - eye_s).normalized(), 0.0))
            ray_s = (T @ ray).normalized()
            worst["ray_vs_json_ray"] = max(worst["ray_vs_json_ray"], math.degrees(ray_s.angle(dir_s, 0.0)),
                                           (T @ origin - eye_s).length / max(1e-6, (Vector(a["look_at"][k]) - eye_s).length) * 180 / math.pi)
            if ang_j <= 0.5:
                hits["json_frames"] += 1
                hits["both"] += ang_b <= 0.5
            hits["blender"] += ang_b <= 0.5
            hits["json"] += ang_j <= 0.5

print("worst |angle - JSON| in degrees: head %.5f, eyes %.5f; eye ray vs the JSON's own eye ray %.5f deg" %
      (worst["head"], worst["eye"], worst["ray_vs_json_ray"]))
print("eye rays within 0.5 deg of the JSON look-at point: Blender %d, JSON geometry %d of %d eye-frames; "
      "on the JSON's %d such eye-frames Blender's ray is within 0.5 deg on %d" %
      (hits["blender"], hits["json"], 4 * N, hits["json_frames"], hits["both"]))
check(worst["head"] < 0.01, "head angles within 0.01 deg")
check(worst["eye"] < 0.01, "eye angles within 0.01 deg")
check(worst["ray_vs_json_ray"] < 0.05, "eye rays within 0.05 deg of the JSON's eye rays")
check(hits["json_frames"] > 0.5 * 4 * N, "the JSON's eyes are on the look-at point on most frames")
check(hits["both"] == hits["json_frames"], "Blender's eye rays pass within 0.5 deg of the look-at point wherever the JSON's do")

# blink keys
kact = face.data.shape_keys.animation_data.action
for e, nm in enumerate(("eyeBlinkLeft", "eyeBlinkRight")):
    fc = kact.fcurves.find('key_blocks["%s"].value' % nm)
    check(fc is not None and len(fc.keyframe_points) == N, "%s keys" % nm)
    if fc is not None:
        # the upper lid (follows the eye's pitch, includes the blink): max(0, lid)
        d = max(abs(fc.keyframe_points[k].co[1] - max(0.0, agents["alice"]["lid"][k][e])) for k in range(N))
        check(d <= 0.5e-4 + 1e-6, "%s equals the JSON's max(0, lid) (max diff %g)" % (nm, d))
        check(max(agents["alice"]["blink"]) > 0.5, "alice blinks")
        check(max(fc.keyframe_points[k].co[1] for k in range(N)) > 0.99, "a blink closes the lid")


# Import s3gaze JSON: the tool's file gives the same keys
def keys_of(ob):
    out = {}
    for fc in ob.animation_data.action.fcurves:
        v = [0.0] * (2 * len(fc.keyframe_points))
        fc.keyframe_points.foreach_get("co", v)
        out[(fc.data_path, fc.array_index)] = v
    return out


before = {ob.name: keys_of(ob) for ob in (alice, bob)}
for ob in (alice, bob):
    ob.animation_data.action = None
res = bpy.ops.s3gaze.import_json(filepath=tool_json)
check(res == {"FINISHED"}, "Import s3gaze JSON finished")
for ob in (alice, bob):
    after = keys_of(ob)
    check(set(after) == set(before[ob.name]) and len(after) == 12, "%s: the same fcurves after import" % ob.name)
    diff = max(max(abs(x - y) for x, y in zip(after[k], before[ob.name][k])) for k in after)
    check(diff < 1e-6, "%s: imported keys equal the animated ones (max diff %g)" % (ob.name, diff))

# a bad scene: the operator reports the library's message instead of failing silently
st.characters[0].audio = os.path.join(WORK, "missing.wav")
try:
    res = bpy.ops.s3gaze.animate()
    check(False, "a missing WAV cancels Animate (got %s)" % res)
except RuntimeError as e:  # background mode turns the operator's ERROR report into an exception
    check("missing.wav" in str(e) and "cannot open" in str(e), "the report names the WAV: %s" % e)

# The README's example (section "### Blender add-on"), run in WORK with "examples" linked
readme = open(os.path.join(os.path.dirname(os.path.dirname(DEMO)), "..", "README.md")).read()
sec = readme.split("## Bindings", 1)[1].split("### Blender add-on", 1)[1]
code = sec.split("```python\n", 1)[1].split("```", 1)[0]
check(len(code.strip().splitlines()) <= 5, "the README's Blender example has five lines")
link = os.path.join(WORK, "examples")
if not os.path.exists(link):
    os.symlink(os.path.dirname(os.path.dirname(DEMO)), link)
os.chdir(WORK)
st.characters.clear()
st.script = ""
for ob in (alice, bob):
    ob.animation_data.action = None
    ob.select_set(False)
exec(compile(code, "README.md (Blender example)", "exec"), {})
for ob in (alice, bob):
    act = ob.animation_data.action if ob.animation_data else None
    check(act is not None and len(act.fcurves) == 12 and len(act.fcurves[0].keyframe_points) == N,
          "the README example keyed %s" % ob.name)

if failures:
    print("%d check(s) failed" % len(failures))
    sys.exit(1)
print("all Blender add-on checks passed")
