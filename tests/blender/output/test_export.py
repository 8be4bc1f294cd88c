"""Exporting the baked walk (output.export), measured by reading each file back with Blender's own
importers: on Walker Human, a Mixamo rig as an FBX import leaves it (Y-up centimetres under a
rotated, scaled object, extra bones) and the Rigify metarig, each walking round a corner, the
joints of the re-imported armature are within 1 mm of the walk's on every frame, in FBX, GLB,
glTF and BVH (the mapped skeleton, foot and toe tips too). Only the walk is exported — not an
unrelated action of the file, also playing in the armature's NLA — with no leaf bones, deform
bones only where a rig has helpers; a failing export leaves the previous file and no temporary
file or data; errors are one sentence."""

import os
import subprocess
import sys

import addon_utils
import blender_setup
import bpy
import conventions
import pytest
import scenes
from reimport import (
    bvh_hierarchy,
    gltf_json,
    import_bvh,
    import_fbx,
    import_gltf,
    joints,
    the_walk,
    walk_frames,
    worst,
)

export = blender_setup.walker_module("walker_addon.output.export")
compat = blender_setup.walker_module("walker_addon.output.compat")
rig = blender_setup.walker_module("walker_addon.scene.rig")
WalkerError = blender_setup.walker_module("solvers.errors").WalkerError

CHARACTERS = {
    "walker_human": lambda: scenes.walker_human(),
    "mixamo": lambda: conventions.mixamo(prefix="mixamorig:").obj,
    "rigify_metarig": lambda: conventions.rigify_metarig().obj,
}
TURN = [(0, 0, 0), (2.5, 0, 0), (3.5, 1.0, 0), (3.5, 3.5, 0)]  # straight, then 90° left
TOLERANCE = 0.001  # metres


def walked(name):
    """A fresh scene: floor, the character walking the turn, and two unrelated actions of its
    bones in the file, one of them also playing on an NLA track (neither may reach an export)."""
    blender_setup.reset_scene()
    scenes.floor()
    arm = CHARACTERS[name]()
    arm.walker.path = scenes.route(TURN)
    bpy.context.view_layer.objects.active = arm
    assert bpy.ops.walker.generate(replace_action=True) == {"FINISHED"}, arm.walker.status
    track = arm.animation_data.nla_tracks.new()
    track.strips.new("Unrelated", 1, _unrelated_action(arm, "Unrelated"))
    _unrelated_action(arm, "Spare").use_fake_user = True
    return arm


def _unrelated_action(arm, name):
    """An action moving the armature's root and a leaf bone (one the walk may leave alone)."""
    action = bpy.data.actions.new(name)
    channels = compat.Channels(action)
    bones = [b.name for b in arm.data.bones]
    for bone in (bones[0], bones[-1]):
        for index in range(3):
            fc = channels.new(f'pose.bones["{bone}"].location', index, bone)
            fc.keyframe_points.insert(1, 0.0)
            fc.keyframe_points.insert(40, 0.3)
    return action


def file_names(folder):
    return sorted(p.name for p in folder.iterdir())


@pytest.fixture(params=sorted(CHARACTERS))
def character(request, bpy_empty):
    return walked(request.param)


# --- round trips --------------------------------------------------------------------------------


@pytest.mark.parametrize("ext", [".fbx", ".glb", ".gltf"])
def test_fbx_and_gltf_reimport_every_joint_within_a_millimetre(character, ext, tmp_path):
    arm = character
    bones = [b.name for b in arm.data.bones]
    expected = the_walk(arm, bones)
    nla_before = arm.animation_data.use_nla
    path = export.export_walk(str(tmp_path / f"walk{ext}"), [arm])
    assert arm.animation_data.use_nla == nla_before and arm.animation_data.action.name.endswith("Walk")
    arms, actions = import_fbx(path) if ext == ".fbx" else import_gltf(path)
    (back,) = arms.values()
    if ext == ".fbx":
        frames = walk_frames(arm)
    else:
        frames = [f - walk_frames(arm)[0] for f in walk_frames(arm)]  # time 0 is the first frame
        gltf = gltf_json(tmp_path / f"walk{ext}")
        (animation,) = gltf["animations"]
        assert animation["name"] == arm.animation_data.action.name
        targets = [(c["target"]["node"], c["target"]["path"]) for c in animation["channels"]]
        assert len(targets) == len(set(targets)) == 3 * len(bones)  # each bone's channels once
        keys = {gltf["accessors"][s["input"]]["count"] for s in animation["samplers"]}
        assert keys == {len(frames)}  # every frame, nothing simplified away
    assert len(actions) == 1, [a.name for a in actions]  # the walk only, no unrelated action
    assert sorted(b.name for b in back.data.bones) == sorted(bones)  # no leaf bones added
    error = worst(joints(back, frames, bones), expected)
    print(f"{ext} {arm.name}: {len(frames)} frames, {len(bones)} joints, worst {error * 1000:.4f} mm")
    assert error <= TOLERANCE
    expected_files = ["walk.bin", "walk.gltf"] if ext == ".gltf" else [f"walk{ext}"]
    assert file_names(tmp_path) == expected_files


def test_bvh_is_the_mapped_skeleton_and_reimports_within_a_millimetre(character, tmp_path):
    arm = character
    mapping = rig.bone_mapping(arm).mapping
    heads = list(mapping.values())
    tails = [mapping[s] for s in ("foot.L", "foot.R", "toe.L", "toe.R") if s in mapping]
    expected = the_walk(arm, heads, tails)
    counts = {k: len(getattr(bpy.data, k)) for k in ("objects", "armatures", "actions")}
    path = tmp_path / "walk.bvh"
    export.export_walk(str(path), [arm])
    assert {k: len(getattr(bpy.data, k)) for k in counts} == counts  # the temporary data is gone
    assert file_names(tmp_path) == ["walk.bvh"]
    hierarchy = bvh_hierarchy(path)
    assert set(hierarchy) == {export.bvh_name(b) for b in heads}  # exactly the mapped bones
    for bone in heads:  # each under its nearest mapped ancestor
        up = arm.data.bones[bone].parent
        while up is not None and up.name not in heads:
            up = up.parent
        assert hierarchy[export.bvh_name(bone)] == (export.bvh_name(up.name) if up else None)
    frames = walk_frames(arm)
    (back,) = import_bvh(path, frames[0])[0].values()
    names = {b: export.bvh_name(b) for b in heads}
    error = worst(joints(back, frames, heads, tails, names), expected)
    print(f".bvh {arm.name}: {len(frames)} frames, {len(heads)} joints, worst {error * 1000:.4f} mm")
    assert error <= TOLERANCE


def test_bvh_of_a_rig_with_spaces_in_its_names_and_a_moved_object(bpy_empty, tmp_path):
    """3ds Max Biped names ("Bip01 L Thigh") become one word each; the armature's own object
    transform is in the file's world positions."""
    scenes.floor()
    arm = conventions.biped().obj
    arm.location = (0.5, -1.0, 0.0)
    arm.rotation_euler = (0.0, 0.0, 0.6)
    arm.walker.path = scenes.route(TURN)
    bpy.context.view_layer.objects.active = arm
    assert bpy.ops.walker.generate() == {"FINISHED"}, arm.walker.status
    mapping = rig.bone_mapping(arm).mapping
    heads = list(mapping.values())
    expected = the_walk(arm, heads)
    path = tmp_path / "biped.bvh"
    export.export_walk(str(path), [arm])
    assert "Bip01_L_Thigh" in bvh_hierarchy(path)
    frames = walk_frames(arm)
    (back,) = import_bvh(path, frames[0])[0].values()
    assert worst(joints(back, frames, heads, names={b: export.bvh_name(b) for b in heads}), expected) <= 1e-3


# --- what is exported ---------------------------------------------------------------------------


def _with_helper_bone(arm):
    """Add a non-deform helper bone (an IK target) under the armature's root."""
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="EDIT")
    root = arm.data.edit_bones[0]
    helper = arm.data.edit_bones.new("IK_target")
    helper.head, helper.tail = root.head, root.tail
    helper.parent = root
    bpy.ops.object.mode_set(mode="OBJECT")
    arm.data.bones["IK_target"].use_deform = False


@pytest.mark.parametrize("ext", [".fbx", ".glb"])
def test_a_rig_with_helper_bones_exports_its_deform_bones_only(bpy_empty, ext, tmp_path):
    arm = walked("mixamo")
    _with_helper_bone(arm)
    deform = sorted(b.name for b in arm.data.bones if b.use_deform)
    path = export.export_walk(str(tmp_path / f"walk{ext}"), [arm])
    (back,) = (import_fbx(path) if ext == ".fbx" else import_gltf(path))[0].values()
    assert sorted(b.name for b in back.data.bones) == deform


def triangles(obj) -> int:
    return sum(len(p.vertices) - 2 for p in obj.data.polygons)


def test_meshes_the_armature_deforms_are_exported_with_it(bpy_empty, tmp_path):
    arm = walked("walker_human")
    other = scenes.box(5.0, 1.0, 1.0, 1.0, name="Unskinned")
    other.select_set(True)
    body = rig.skinned_meshes(arm)
    assert len(body) == 1
    for ext in (".fbx", ".glb"):
        before = set(bpy.data.objects)
        path = export.export_walk(str(tmp_path / f"walk{ext}"), [arm])
        if ext == ".fbx":
            bpy.ops.import_scene.fbx(filepath=path)
        else:
            bpy.ops.import_scene.gltf(filepath=path, disable_bone_shape=True)
        meshes = [o for o in bpy.data.objects if o not in before and o.type == "MESH"]
        assert [triangles(m) for m in meshes] == [triangles(body[0])]  # the body, not the box
        assert meshes[0].find_armature() is not None  # skinned to the exported armature


def test_export_leaves_the_scene_as_it_was(bpy_empty, tmp_path):
    arm = walked("walker_human")
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end, scene.frame_current = 5, 50, 17
    floor = bpy.data.objects["Floor"]
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj == floor)
    bpy.context.view_layer.objects.active = floor
    for ext in export.FORMATS:
        export.export_walk(str(tmp_path / f"walk{ext}"), [arm])
        assert (scene.frame_start, scene.frame_end, scene.frame_current) == (5, 50, 17)
        assert [o.name for o in bpy.context.view_layer.objects if o.select_get()] == ["Floor"]
        assert bpy.context.view_layer.objects.active == floor
        assert arm.animation_data.use_nla and bpy.context.mode == "OBJECT"
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="POSE")
    export.export_walk(str(tmp_path / "walk.fbx"), [arm])
    assert bpy.context.mode == "POSE" and bpy.context.view_layer.objects.active == arm
    bpy.ops.object.mode_set(mode="OBJECT")


def test_a_disabled_exporter_add_on_is_enabled_for_the_export(bpy_empty, tmp_path):
    """Blender's bundled exporters are on in a factory bpy on every line, but a user's
    preferences may turn one off: the export enables it, as the user would."""
    arm = walked("walker_human")
    addon_utils.disable("io_anim_bvh", default_set=True)
    try:
        assert not addon_utils.check("io_anim_bvh")[1]
        export.export_walk(str(tmp_path / "walk.bvh"), [arm])
        assert addon_utils.check("io_anim_bvh")[1] and (tmp_path / "walk.bvh").stat().st_size > 0
    finally:
        addon_utils.enable("io_anim_bvh", default_set=True)


# --- errors and atomicity ---------------------------------------------------------------------


def test_errors_are_one_sentence(bpy_empty, tmp_path, monkeypatch):
    arm = walked("walker_human")
    idle, keyed = (bpy.data.objects.new(n, bpy.data.armatures.new(n)) for n in ("Idle", "Keyed"))
    for obj in (idle, keyed):
        bpy.context.scene.collection.objects.link(obj)
    keyed.animation_data_create().action = bpy.data.actions.new("Hand keyed")  # not Walker's
    cases = [
        (str(tmp_path / "walk.obj"), [arm], "name a .fbx, .glb, .gltf or .bvh file"),
        (str(tmp_path / "no" / "walk.fbx"), [arm], "does not exist"),
        (str(tmp_path), [arm], "name a .fbx"),
        (str(tmp_path / "walk.fbx"), [idle], "'Idle' has no baked walk to export: generate its walk first"),
        (str(tmp_path / "walk.bvh"), [arm, arm], "a .bvh file holds one armature's walk, not 2"),
    ]
    cases.append((str(tmp_path / "walk.glb"), [keyed], "'Keyed' has no baked walk"))
    fbx = export.FORMATS[".fbx"]
    for path, arms, message in cases:
        with pytest.raises(WalkerError, match=message.replace(".", r"\.")) as err:
            export.export_walk(path, arms)
        assert "\n" not in str(err.value)
    monkeypatch.setitem(export.FORMATS, ".fbx", export.Format(fbx.label, "io_scene_walker_nowhere", ""))
    with pytest.raises(WalkerError, match="Blender's add-on 'io_scene_walker_nowhere' is not available"):
        export.export_walk(str(tmp_path / "walk.fbx"), [arm])
    assert file_names(tmp_path) == []


def _failing_after(writer):
    """`writer`, then a failure once the file is written (as a full disk would fail it)."""

    def write(tmp, *args):
        writer(tmp, *args)
        assert os.path.getsize(tmp) > 0
        raise OSError(28, "No space left on device")

    return write


@pytest.mark.parametrize("ext", list(export.FORMATS))
def test_a_failing_export_leaves_the_previous_file_and_no_temporary_one(ext, tmp_path, monkeypatch):
    arm = walked("walker_human")  # (a fresh scene)
    path = tmp_path / f"walk{ext}"
    export.export_walk(str(path), [arm])
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    counts = {k: len(getattr(bpy.data, k)) for k in ("objects", "armatures", "actions")}
    monkeypatch.setitem(export._WRITERS, ext, _failing_after(export._WRITERS[ext]))
    with pytest.raises(WalkerError, match=f"cannot export '{path}': .*No space left on device"):
        export.export_walk(str(path), [arm])
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before
    assert {k: len(getattr(bpy.data, k)) for k in counts} == counts


def test_bvh_temporary_data_is_removed_when_the_exporter_fails(bpy_empty, tmp_path, monkeypatch):
    arm = walked("mixamo")
    counts = {k: len(getattr(bpy.data, k)) for k in ("objects", "armatures", "actions")}
    monkeypatch.setattr(export, "BVH_ROTATION_ORDER", "no such order")  # the exporter refuses it
    with pytest.raises(TypeError):
        export.export_walk(str(tmp_path / "walk.bvh"), [arm])
    assert {k: len(getattr(bpy.data, k)) for k in counts} == counts
    assert file_names(tmp_path) == []
    assert bpy.context.view_layer.objects.active == arm


def test_a_gltf_and_its_bin_are_replaced_together_or_not_at_all(bpy_empty, tmp_path, monkeypatch):
    """Replacing the .gltf fails after its new .bin was moved in: the old .bin comes back."""
    arm = walked("walker_human")
    path = tmp_path / "walk.gltf"
    export.export_walk(str(path), [arm])
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    arm.walker.speed = 1.0  # another walk: other bytes
    arm.walker.mute_overrides = True  # the unrelated NLA track keys toe.R under the walk
    assert bpy.ops.walker.generate() == {"FINISHED"}, arm.walker.status
    replace = os.replace

    def failing(src, dst):
        if str(dst) == str(path):
            raise OSError(5, "Input/output error")
        replace(src, dst)

    monkeypatch.setattr(os, "replace", failing)
    with pytest.raises(WalkerError, match="Input/output error"):
        export.export_walk(str(path), [arm])
    monkeypatch.undo()
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before
    export.export_walk(str(path), [arm])  # and without the failure, both are new
    after = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert sorted(after) == ["walk.bin", "walk.gltf"] and after["walk.bin"] != before["walk.bin"]


# --- the operator ---------------------------------------------------------------------------------


def test_export_walk_operator_writes_the_active_armatures_walk(bpy_empty, tmp_path):
    arm = walked("walker_human")
    bpy.context.view_layer.objects.active = arm
    assert bpy.ops.walker.export_walk(filepath=str(tmp_path / "walk.glb")) == {"FINISHED"}
    assert bpy.ops.walker.export_walk(filepath=str(tmp_path / "bare"), file_format="BVH") == {"FINISHED"}
    assert file_names(tmp_path) == ["bare.bvh", "walk.glb"]
    idle = bpy.data.objects.new("Idle", bpy.data.armatures.new("Idle"))
    bpy.context.scene.collection.objects.link(idle)
    bpy.context.view_layer.objects.active = idle
    with pytest.raises(RuntimeError, match="'Idle' has no baked walk to export: generate its walk first"):
        bpy.ops.walker.export_walk(filepath=str(tmp_path / "idle.fbx"))
    assert file_names(tmp_path) == ["bare.bvh", "walk.glb"]


def test_export_walk_operator_keeps_the_extension_of_the_chosen_format():
    op = bpy.types.WALKER_OT_export_walk
    fake = type("Op", (), {"filepath": "/tmp/a/walk.fbx", "file_format": "GLTF"})()
    assert op.check(fake, None) and fake.filepath == "/tmp/a/walk.gltf"
    assert not op.check(fake, None)
    fake.filepath, fake.file_format = "/tmp/a/walk", "BVH"
    assert op.check(fake, None) and fake.filepath == "/tmp/a/walk.bvh"


class _Recorder:
    """A layout stand-in that records the operators drawn on it."""

    def __init__(self, drawn):
        self.drawn = drawn

    def operator(self, idname, **kw):
        self.drawn.append(idname)

    def __getattr__(self, name):
        return lambda *args, **kw: self


def test_export_walk_is_in_file_export_and_in_the_walker_panel(bpy_empty):
    walked("walker_human")
    ids = blender_setup.walker_module("walker_addon.ids")
    drawn = []
    bpy.types.WALKER_PT_main.draw(type("Panel", (), {"layout": _Recorder(drawn)})(), bpy.context)
    assert ids.EXPORT_WALK in drawn
    ours = [d for d in bpy.types.TOPBAR_MT_file_export._dyn_ui_initialize() if "walker" in d.__module__]
    assert len(ours) == 1  # registered once
    drawn = []
    ours[0](type("Menu", (), {"layout": _Recorder(drawn)})(), bpy.context)
    assert drawn == [ids.EXPORT_WALK]


CRASH_RETRIES = 2  # Blender 4.2 glTF importer aborts (a Blender bug), not the export under test
RIGIFY_ROUND_TRIP = """
import os, sys
sys.path[:0] = {paths!r}
import blender_setup
blender_setup.enable_walker()
import bpy, conventions, scenes
from reimport import import_bvh, import_fbx, import_gltf, joints, the_walk, walk_frames, worst
export = blender_setup.walker_module("walker_addon.output.export")
rig = blender_setup.walker_module("walker_addon.scene.rig")
arm = conventions.rigify_generated().obj
scenes.floor()
arm.walker.path = scenes.route({turn!r})
bpy.context.view_layer.objects.active = arm
assert bpy.ops.walker.generate() == {{"FINISHED"}}, arm.walker.status
frames, ext = walk_frames(arm), {ext!r}
if ext == ".bvh":
    bones = list(rig.bone_mapping(arm).mapping.values())
    expected = the_walk(arm, bones)
    (back,) = import_bvh(export.export_walk({folder!r} + "/walk.bvh", [arm]), frames[0])[0].values()
    got = joints(back, frames, bones, names={{b: export.bvh_name(b) for b in bones}})
else:
    bones = sorted(b.name for b in arm.data.bones if b.use_deform)
    expected = the_walk(arm, bones)
    path = export.export_walk({folder!r} + "/walk" + ext, [arm])
    (back,) = (import_fbx(path) if ext == ".fbx" else import_gltf(path))[0].values()
    names = {{b.name for b in back.data.bones}}  # the exporters keep a deform bone's parents
    assert set(bones) <= names and len(names) < 0.6 * len(arm.data.bones), len(names)
    if ext != ".fbx":
        frames = [f - frames[0] for f in frames]
    got = joints(back, frames, bones)
print("WORST", worst(got, expected))
sys.stdout.flush()
os._exit(0)
"""


@pytest.mark.parametrize("ext", [".fbx", ".glb", ".bvh"])
def test_the_generated_rigify_rig_exports_its_deform_skeleton(ext, tmp_path):
    """The rig Rigify generates (706 bones, most of them controls and mechanism): FBX and glTF
    carry its DEF- bones and the bones they hang from, BVH its mapped skeleton; each reads back
    within 1 mm. In a process of its own: after a long session of other tests, Blender 4.2's
    glTF exporter and importer crash on this rig (a Blender bug). Alone, its importer still
    aborts now and then after the export has finished ("double free or corruption", SIGABRT):
    a run killed by a signal is run again, at most CRASH_RETRIES times; a failed check is not."""
    here = os.path.dirname(os.path.abspath(__file__))
    paths = [os.path.dirname(os.path.dirname(here)), os.path.dirname(here)]
    script = RIGIFY_ROUND_TRIP.format(paths=paths, turn=TURN, ext=ext, folder=str(tmp_path))
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(tmp_path / "user"))
    for _ in range(1 + CRASH_RETRIES):
        done = subprocess.run(
            [sys.executable, "-c", script], capture_output=True, text=True, timeout=600, env=env
        )
        if done.returncode >= 0:  # finished, or failed a check: either way, this is the answer
            break
    lines = [line for line in done.stdout.splitlines() if line.startswith("WORST ")]
    assert done.returncode == 0 and lines, done.stderr[-2000:]
    assert float(lines[0].split()[1]) <= TOLERANCE
