# SPDX-License-Identifier: MIT
"""s3gaze for Blender: head and eye animation of talking characters from their speech.

Panel (3D View > Sidebar > s3gaze): the characters (armatures with head and eye bones, or plain
objects), each one's speech (a WAV file or a sound strip of the sequencer; or one mix + an RTTM
diarization), an optional Whisper transcript per character, the hotspots (the objects selected
when you press Animate; animated ones become moving hotspots), an optional script text block;
fps from the scene. "Animate" runs s3gaze and writes keyframes on the head and eye bones (names
from a preset: Rigify metarig, Mixamo, Ready Player Me / ARKit, or your own) and on blink shape
keys where a mesh of the character has them. "Import s3gaze JSON" applies an animation file
written by the s3gaze tool to the characters (matched by name).

Axes: s3gaze is Y up with characters facing +Z (docs/conventions.md); Blender is Z up. A Blender
point (x, y, z) is the s3gaze point (x, z, -y). A character's forward direction is its object's
-Y axis by default (Blender's front view; Rigify, Mixamo and Ready Player Me rigs face -Y), set
per character. The head and eye rotations are applied as rotations of the bones relative to
their rest pose, about each bone's head (the head bone's head is the s3gaze head pivot: the
add-on gives s3gaze the rig's eye positions and pivot, so the rays meet).

Moving hotspots: s3gaze holds at most s3gaze.MAX_HOTSPOT_KEYS (64) keys per hotspot; an
animated object is RESAMPLED to that many evenly spaced keys over the animation (fewer if it
has fewer frames).

Needs the s3gaze Python module (bindings/python) importable by Blender's Python: install it
with Blender's pip, or set the add-on preference "s3gaze module folder" (the folder holding the
s3gaze package, e.g. <repo>/bindings/python), and the C API library (S3GAZE_LIBRARY or packed).
"""
bl_info = {
    "name": "s3gaze",
    "author": "s3gaze",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > s3gaze",
    "description": "Head and eye animation of talking characters from speech, script and scene",
    "category": "Animation",
}

import json
import math
import os
import sys
import tempfile

import bpy
from mathutils import Matrix, Quaternion, Vector

MAX_HOTSPOT_KEYS = 64

# Bone names and blink shape keys per rig family.
PRESETS = {
    "RIGIFY": {"head": "spine.006", "eye_l": "eye.L", "eye_r": "eye.R", "blink_l": "eyeBlinkLeft", "blink_r": "eyeBlinkRight"},
    "RIGIFY_GENERATED": {"head": "head", "eye_l": "MCH-eye.L", "eye_r": "MCH-eye.R", "blink_l": "eyeBlinkLeft", "blink_r": "eyeBlinkRight"},
    "MIXAMO": {"head": "mixamorig:Head", "eye_l": "mixamorig:LeftEye", "eye_r": "mixamorig:RightEye",
               "blink_l": "Blink_Left", "blink_r": "Blink_Right"},
    "RPM": {"head": "Head", "eye_l": "LeftEye", "eye_r": "RightEye", "blink_l": "eyeBlinkLeft", "blink_r": "eyeBlinkRight"},
}
PRESET_ITEMS = [("AUTO", "Auto", "First preset whose head bone the armature has"),
                ("RIGIFY", "Rigify metarig", "spine.006, eye.L, eye.R"),
                ("RIGIFY_GENERATED", "Rigify rig", "head, MCH-eye.L, MCH-eye.R"),
                ("MIXAMO", "Mixamo", "mixamorig:Head, mixamorig:LeftEye, mixamorig:RightEye"),
                ("RPM", "Ready Player Me / ARKit", "Head, LeftEye, RightEye; eyeBlinkLeft/Right"),
                ("CUSTOM", "Custom", "the bone names below")]
BLINK_FALLBACKS = [("eyeBlinkLeft", "eyeBlinkRight"), ("Blink_Left", "Blink_Right"), ("blink.L", "blink.R"),
                   ("EyeBlink_L", "EyeBlink_R")]
AXES = {"-Y": (0, -1, 0), "+Y": (0, 1, 0), "-X": (-1, 0, 0), "+X": (1, 0, 0)}


def _import_s3gaze():
    try:
        import s3gaze  # noqa: F401
    except ImportError:
        prefs = None
        try:
            prefs = bpy.context.preferences.addons[__name__].preferences
        except (KeyError, AttributeError):
            pass
        folder = getattr(prefs, "module_folder", "") if prefs else ""
        if folder and folder not in sys.path:
            sys.path.insert(0, bpy.path.abspath(folder))
        import s3gaze  # noqa: F401
    return sys.modules["s3gaze"]


# ---- axes -------------------------------------------------------------------------------------

def to_s3(v):
    """Blender world point/direction (Z up) -> s3gaze world (Y up)."""
    return (v[0], v[2], -v[1])


def from_s3(v):
    return Vector((v[0], -v[2], v[1]))


def rot_s3(pitch, yaw, roll=0.0):
    """s3gaze's R = Ry(yaw) Rx(pitch) Rz(roll) (radians), as a 3x3 Matrix in s3gaze coordinates."""
    def rx(a):
        c, s = math.cos(a), math.sin(a)
        return Matrix(((1, 0, 0), (0, c, -s), (0, s, c)))

    def ry(a):
        c, s = math.cos(a), math.sin(a)
        return Matrix(((c, 0, s), (0, 1, 0), (-s, 0, c)))

    def rz(a):
        c, s = math.cos(a), math.sin(a)
        return Matrix(((c, -s, 0), (s, c, 0), (0, 0, 1)))
    return ry(yaw) @ rx(pitch) @ rz(roll)


T_S3_FROM_B = Matrix(((1, 0, 0), (0, 0, 1), (0, -1, 0)))  # to_s3 as a matrix


def character_frame(forward_b):
    """C: columns left, up, forward of the character, in Blender world coordinates (its s3gaze frame)."""
    f = Vector((forward_b[0], forward_b[1], 0.0))
    if f.length < 1e-6:
        f = Vector((0, -1, 0))
    f.normalize()
    up = Vector((0, 0, 1))
    left = up.cross(f)  # s3gaze: left = Y x forward; mapped to Blender it is Z x forward
    return Matrix((left, up, f)).transposed()


# ---- characters -------------------------------------------------------------------------------

def bone_names(ch):
    ob = ch.object
    if ch.preset == "CUSTOM":
        return {"head": ch.head_bone, "eye_l": ch.eye_l_bone, "eye_r": ch.eye_r_bone, "blink_l": ch.blink_l, "blink_r": ch.blink_r}
    if ch.preset != "AUTO":
        return dict(PRESETS[ch.preset])
    if ob and ob.type == "ARMATURE":
        for p in PRESETS.values():
            if p["head"] in ob.data.bones:
                return dict(p)
    return dict(PRESETS["RPM"])


class Rig:
    """What the add-on reads from one character: its bones (or the object), rest geometry."""

    def __init__(self, ch):
        self.ch = ch
        self.ob = ch.object
        if self.ob is None:
            raise ValueError("a character has no object")
        self.name = ch.agent_name or self.ob.name
        self.names = bone_names(ch)
        mw = self.ob.matrix_world
        self.forward = (mw.to_3x3() @ Vector(AXES[ch.forward_axis])).normalized()
        self.C = character_frame(self.forward)
        self.head = self.eye_l = self.eye_r = None
        if self.ob.type == "ARMATURE":
            bones = self.ob.data.bones
            if self.names["head"] not in bones:
                raise ValueError("%s: no head bone '%s' (preset %s)" % (self.ob.name, self.names["head"], ch.preset))
            self.head = bones[self.names["head"]]
            self.eye_l = bones.get(self.names["eye_l"])
            self.eye_r = bones.get(self.names["eye_r"])
            self.pivot = mw @ self.head.head_local
            if self.eye_l and self.eye_r:
                el, er = mw @ self.eye_l.head_local, mw @ self.eye_r.head_local
                self.eyes = (el + er) / 2
                self.interocular = (el - er).length
            else:
                self.eyes = mw @ self.head.tail_local
                self.interocular = 0.063
        else:
            self.pivot = mw.translation.copy()
            self.eyes = mw.translation.copy()
            self.interocular = 0.063

    def agent(self):
        """The agent entry of the s3gaze scene (positions in s3gaze coordinates)."""
        # pivot_from_eyes in the character frame (left, up, forward)
        d = self.C.transposed() @ (self.pivot - self.eyes)
        a = {"name": self.name, "position": list(to_s3(self.eyes)), "facing": list(to_s3(self.forward)),
             "rig": {"pivot_from_eyes": [d[0], d[1], d[2]], "interocular": self.interocular}}
        return a


def _sound_path(scene, ch):
    if ch.audio:
        return bpy.path.abspath(ch.audio)
    if ch.sound_strip and scene.sequence_editor:
        s = scene.sequence_editor.sequences_all.get(ch.sound_strip)
        if s and s.type == "SOUND":
            return bpy.path.abspath(s.sound.filepath)
        raise ValueError("no sound strip named '%s'" % ch.sound_strip)
    return ""


def build_scene(context, hotspot_objects=None, duration_s=None):
    """The s3gaze scene dict for the panel's settings (absolute media paths)."""
    scene = context.scene
    st = scene.s3gaze
    rigs = [Rig(ch) for ch in st.characters]
    if not rigs:
        raise ValueError("no characters: add them in the s3gaze panel")
    agents = []
    for r in rigs:
        a = r.agent()
        audio = _sound_path(scene, r.ch)
        if audio:
            a["audio"] = audio
        if r.ch.transcript:
            a["transcript"] = bpy.path.abspath(r.ch.transcript)
        if r.ch.rttm_speaker:
            a["rttm_speaker"] = r.ch.rttm_speaker
        agents.append(a)
    d = {"fps": scene.render.fps / scene.render.fps_base, "agents": agents}
    if st.mix:
        d["mix"] = bpy.path.abspath(st.mix)
        d["rttm"] = bpy.path.abspath(st.rttm)
    if st.script:
        txt = bpy.data.texts.get(st.script)
        if txt is None:
            raise ValueError("no text block named '%s'" % st.script)
        path = os.path.join(tempfile.gettempdir(), "s3gaze_script_%s.txt" % bpy.path.clean_name(txt.name))
        with open(path, "w") as f:
            f.write(txt.as_string())
        d["script"] = path
    chars = {r.ob for r in rigs}
    hs = []
    for ob in hotspot_objects or []:
        if ob in chars:
            continue
        hs.append(hotspot(context, ob, duration_s))
    if hs:
        d["hotspots"] = hs
    return rigs, d


def hotspot(context, ob, duration_s):
    """A hotspot from an object: static, or (animated) resampled to at most MAX_HOTSPOT_KEYS keys."""
    sal = float(ob.get("s3gaze_salience", 0.5))
    animated = ob.animation_data is not None and ob.animation_data.action is not None
    if not animated or not duration_s:
        return {"name": ob.name, "position": list(to_s3(ob.matrix_world.translation)), "salience": sal}
    scene = context.scene
    fps = scene.render.fps / scene.render.fps_base
    frames = max(1, int(round(duration_s * fps)))
    n = min(MAX_HOTSPOT_KEYS, frames + 1)
    keep = scene.frame_current
    keys = []
    for i in range(n):
        t = duration_s * i / (n - 1) if n > 1 else 0.0
        scene.frame_set(scene.frame_start + int(math.floor(t * fps)), subframe=t * fps - math.floor(t * fps))
        keys.append({"t": t, "position": list(to_s3(ob.matrix_world.translation)), "salience": sal})
    scene.frame_set(keep)
    return {"name": ob.name, "keys": keys}


# ---- applying an animation ----------------------------------------------------------------------

def _fcurve(action, path, index, group):
    fc = action.fcurves.find(path, index=index)
    if fc is not None:
        action.fcurves.remove(fc)
    return action.fcurves.new(path, index=index, action_group=group)


def _write(action, path, values, frame0, group, index_count):
    """values: list over frames of tuples (index_count) -> one fcurve per index, keys at frame0 + k."""
    for i in range(index_count):
        fc = _fcurve(action, path, i, group)
        fc.keyframe_points.add(len(values))
        co = []
        for k, v in enumerate(values):
            co += (frame0 + k, v[i] if index_count > 1 else v)
        fc.keyframe_points.foreach_set("co", co)
        for kp in fc.keyframe_points:
            kp.interpolation = "LINEAR"
        fc.update()


def _continuous(quats):
    out, prev = [], None
    for q in quats:
        if prev is not None and prev.dot(q) < 0:
            q = -q
        out.append(q)
        prev = q
    return out


def bone_basis(rig, bone, R_char):
    """Pose-bone rotation (bone space) that turns the bone by R_char (s3gaze character frame)
    relative to its rest pose, about its head, when its parents are at their rest pose (the eye
    bones: relative to the posed head, which the same rule gives)."""
    A = rig.ob.matrix_world.to_3x3().normalized()
    R_world = rig.C @ R_char @ rig.C.transposed()
    R_arm = A.inverted() @ R_world @ A
    M = bone.matrix_local.to_3x3().normalized()
    return (M.inverted() @ R_arm @ M).to_quaternion()


def apply_animation(context, rigs, anim):
    """anim: {agent name: {"head": (N,3) deg, "eye_left": (N,2), "eye_right": (N,2), "blink": (N,),
    optional "lid": (N,2)}}. Blink shape keys: max(0, lid) per eye (the upper lid, which follows
    the eye's pitch and includes the blink; docs/output-formats.md, "Eyelids"), else the blink.
    Writes keyframes from the scene's start frame. Returns {agent: frames written}."""
    frame0 = context.scene.frame_start
    d2r = math.pi / 180.0
    done = {}
    for r in rigs:
        if r.name not in anim:
            raise ValueError("the animation has no agent named '%s' (it has: %s)" % (r.name, ", ".join(anim)))
        a = anim[r.name]
        head = [tuple(x) for x in a["head"]]
        el = [tuple(x) for x in a["eye_left"]]
        er = [tuple(x) for x in a["eye_right"]]
        n = len(head)
        ob = r.ob
        if ob.animation_data is None:
            ob.animation_data_create()
        act = ob.animation_data.action
        if act is None:
            act = bpy.data.actions.new(ob.name + "_s3gaze")
            ob.animation_data.action = act
        if ob.type == "ARMATURE":
            jobs = [(r.head, [rot_s3(p * d2r, y * d2r, ro * d2r) for p, y, ro in head])]
            if r.eye_l:
                jobs.append((r.eye_l, [rot_s3(p * d2r, y * d2r) for p, y in el]))
            if r.eye_r:
                jobs.append((r.eye_r, [rot_s3(p * d2r, y * d2r) for p, y in er]))
            for bone, Rs in jobs:
                pb = ob.pose.bones[bone.name]
                pb.rotation_mode = "QUATERNION"
                qs = _continuous([bone_basis(r, bone, R) for R in Rs])
                _write(act, 'pose.bones["%s"].rotation_quaternion' % bone.name, [tuple(q) for q in qs], frame0, bone.name, 4)
        else:
            ob.rotation_mode = "QUATERNION"
            rest = ob.matrix_world.to_3x3().normalized()
            qs = _continuous([((r.C @ rot_s3(p * d2r, y * d2r, ro * d2r) @ r.C.transposed()) @ rest).to_quaternion()
                              for p, y, ro in head])
            _write(act, "rotation_quaternion", [tuple(q) for q in qs], frame0, "s3gaze", 4)
        # blink shape keys on the character's meshes (the object itself or its children)
        names = bone_names(r.ch)
        pairs = [(names.get("blink_l"), names.get("blink_r"))] + BLINK_FALLBACKS
        meshes = [o for o in [ob] + list(ob.children_recursive) if o.type == "MESH" and o.data.shape_keys]
        for m in meshes:
            kb = m.data.shape_keys.key_blocks
            for lname, rname in pairs:
                if lname in kb or rname in kb:
                    key = m.data.shape_keys
                    if key.animation_data is None:
                        key.animation_data_create()
                    kact = key.animation_data.action or bpy.data.actions.new(m.name + "_s3gaze_blink")
                    key.animation_data.action = kact
                    lid = a.get("lid")
                    for e, nm in enumerate((lname, rname)):
                        if nm in kb:
                            vals = ([max(0.0, float(x[e])) for x in lid] if lid is not None
                                    else [float(b) for b in a["blink"]])
                            _write(kact, 'key_blocks["%s"].value' % nm, vals, frame0, "blink", 1)
                    break
        done[r.name] = n
    scene = context.scene
    scene.frame_end = max(scene.frame_end, frame0 + max(done.values()) - 1)
    return done


def animation_from_json(path):
    with open(path) as f:
        j = json.load(f)
    if j.get("format") != "s3gaze-animation":
        raise ValueError("%s is not an s3gaze animation JSON" % path)
    return {a["name"]: a for a in j["agents"]}, j


def run_animate(context, hotspot_objects):
    """Builds the scene, runs s3gaze, writes the keys. Returns (scene dict, Animation)."""
    s3gaze = _import_s3gaze()
    st = context.scene.s3gaze
    rigs, d = build_scene(context)
    # the duration (for moving hotspots) is the audio's
    duration = None
    wav = d.get("mix") or (d["agents"][0].get("audio") if d["agents"] else None)
    if wav and any(o.animation_data for o in hotspot_objects or []):
        x, rate = s3gaze.read_wav(wav)
        duration = len(x) / float(rate)
    rigs, d = build_scene(context, hotspot_objects, duration)
    anim = s3gaze.animate(d, seed=st.seed)
    txt = bpy.data.texts.get("s3gaze_scene.json") or bpy.data.texts.new("s3gaze_scene.json")
    txt.from_string(json.dumps(d, indent=1))
    apply_animation(context, rigs, {n: anim[n] for n in anim.agent_names})
    return d, anim


# ---- UI -----------------------------------------------------------------------------------------

class S3GazeCharacter(bpy.types.PropertyGroup):
    object: bpy.props.PointerProperty(name="Character", type=bpy.types.Object)
    agent_name: bpy.props.StringProperty(name="Name", description="Agent name (default: the object's)")
    audio: bpy.props.StringProperty(name="Speech WAV", subtype="FILE_PATH")
    sound_strip: bpy.props.StringProperty(name="Sound strip", description="A sound strip of the sequencer (instead of a WAV)")
    transcript: bpy.props.StringProperty(name="Transcript", subtype="FILE_PATH", description="Whisper JSON (optional)")
    rttm_speaker: bpy.props.StringProperty(name="RTTM speaker", description="This character's label in the mix's RTTM")
    preset: bpy.props.EnumProperty(name="Rig", items=PRESET_ITEMS, default="AUTO")
    forward_axis: bpy.props.EnumProperty(name="Faces", items=[(k, k, "object axis the character faces") for k in AXES], default="-Y")
    head_bone: bpy.props.StringProperty(name="Head bone")
    eye_l_bone: bpy.props.StringProperty(name="Left eye bone")
    eye_r_bone: bpy.props.StringProperty(name="Right eye bone")
    blink_l: bpy.props.StringProperty(name="Blink L shape key", default="eyeBlinkLeft")
    blink_r: bpy.props.StringProperty(name="Blink R shape key", default="eyeBlinkRight")


class S3GazeSettings(bpy.types.PropertyGroup):
    characters: bpy.props.CollectionProperty(type=S3GazeCharacter)
    active: bpy.props.IntProperty()
    mix: bpy.props.StringProperty(name="Mix WAV", subtype="FILE_PATH", description="One recording of everyone (with an RTTM)")
    rttm: bpy.props.StringProperty(name="RTTM", subtype="FILE_PATH")
    script: bpy.props.StringProperty(name="Script text", description="Text block with the tagged script (optional)")
    seed: bpy.props.IntProperty(name="Seed", default=1, min=0)


class S3GAZE_OT_add_character(bpy.types.Operator):
    bl_idname = "s3gaze.add_character"
    bl_label = "Add selected as characters"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        st = context.scene.s3gaze
        have = {c.object for c in st.characters}
        for ob in context.selected_objects:
            if ob not in have:
                st.characters.add().object = ob
        return {"FINISHED"}


class S3GAZE_OT_remove_character(bpy.types.Operator):
    bl_idname = "s3gaze.remove_character"
    bl_label = "Remove character"
    bl_options = {"REGISTER", "UNDO"}
    index: bpy.props.IntProperty()

    def execute(self, context):
        context.scene.s3gaze.characters.remove(self.index)
        return {"FINISHED"}


class S3GAZE_OT_animate(bpy.types.Operator):
    """Run s3gaze on the characters' speech and write head, eye and blink keyframes"""
    bl_idname = "s3gaze.animate"
    bl_label = "Animate"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        try:
            hs = [o for o in context.selected_objects]
            d, anim = run_animate(context, hs)
        except Exception as e:  # s3gaze.Error carries "FILE: PLACE: PROBLEM"
            self.report({"ERROR"}, "s3gaze: %s" % e)
            return {"CANCELLED"}
        self.report({"INFO"}, "s3gaze: %d frames for %s" % (anim.frame_count, ", ".join(anim.agent_names)))
        return {"FINISHED"}


class S3GAZE_OT_import_json(bpy.types.Operator):
    """Apply an s3gaze animation JSON (written by the s3gaze tool) to the characters, by name"""
    bl_idname = "s3gaze.import_json"
    bl_label = "Import s3gaze JSON"
    bl_options = {"REGISTER", "UNDO"}
    filepath: bpy.props.StringProperty(subtype="FILE_PATH")
    filter_glob: bpy.props.StringProperty(default="*.json", options={"HIDDEN"})

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        try:
            anim, _ = animation_from_json(bpy.path.abspath(self.filepath))
            rigs = [Rig(ch) for ch in context.scene.s3gaze.characters]
            apply_animation(context, rigs, anim)
        except Exception as e:
            self.report({"ERROR"}, "s3gaze: %s" % e)
            return {"CANCELLED"}
        return {"FINISHED"}


class S3GAZE_PT_panel(bpy.types.Panel):
    bl_label = "s3gaze"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "s3gaze"

    def draw(self, context):
        st = context.scene.s3gaze
        lay = self.layout
        lay.operator("s3gaze.add_character", icon="ADD")
        for i, ch in enumerate(st.characters):
            box = lay.box()
            row = box.row()
            row.prop(ch, "object", text="")
            row.operator("s3gaze.remove_character", text="", icon="X").index = i
            box.prop(ch, "agent_name")
            box.prop(ch, "audio")
            box.prop(ch, "sound_strip")
            box.prop(ch, "transcript")
            box.prop(ch, "rttm_speaker")
            box.prop(ch, "preset")
            box.prop(ch, "forward_axis")
            if ch.preset == "CUSTOM":
                for p in ("head_bone", "eye_l_bone", "eye_r_bone", "blink_l", "blink_r"):
                    box.prop(ch, p)
        lay.prop(st, "mix")
        lay.prop(st, "rttm")
        lay.prop_search(st, "script", bpy.data, "texts")
        lay.prop(st, "seed")
        lay.label(text="Hotspots: the selected objects")
        lay.label(text="fps: %g (scene)" % (context.scene.render.fps / context.scene.render.fps_base))
        lay.operator("s3gaze.animate", icon="PLAY")
        lay.operator("s3gaze.import_json", icon="IMPORT")


class S3GazePreferences(bpy.types.AddonPreferences):
    bl_idname = __name__
    module_folder: bpy.props.StringProperty(name="s3gaze module folder", subtype="DIR_PATH",
                                            description="Folder holding the s3gaze Python package (e.g. <repo>/bindings/python)")

    def draw(self, context):
        self.layout.prop(self, "module_folder")


CLASSES = (S3GazeCharacter, S3GazeSettings, S3GAZE_OT_add_character, S3GAZE_OT_remove_character, S3GAZE_OT_animate,
           S3GAZE_OT_import_json, S3GAZE_PT_panel, S3GazePreferences)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)
    bpy.types.Scene.s3gaze = bpy.props.PointerProperty(type=S3GazeSettings)


def unregister():
    del bpy.types.Scene.s3gaze
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
