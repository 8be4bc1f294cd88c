"""`walker bake` reads the rig's state: an IK constraint left on a shin or an NLA strip keying the
pelvis' scale is named in one line and nothing is written; with --mute-overrides it is muted and
the walk bakes. A linked armature without a library override is refused with the hint to make
one (its walk would be lost on saving), and its override bakes."""

import sys
from contextlib import contextmanager
from pathlib import Path

import blender_setup
import bpy
from cli_checks import error_line, sha256

BLENDER_TESTS = str(Path(__file__).parents[1] / "blender")
if BLENDER_TESTS not in sys.path:
    sys.path.append(BLENDER_TESTS)
import scenes  # noqa: E402


def _walker_a():
    """A floor and Walker Human "A" on a 3 m route, in a fresh scene."""
    blender_setup.reset_scene()
    scenes.floor()
    rig = scenes.walker_human()
    rig.name = "A"
    rig.walker.path = scenes.route([(0, 0, 0), (1.5, 0, 0), (3, 0, 0)])
    return rig


def _saved(path):
    """The scene saved as `path`, then a fresh scene; returns (path, its sha256)."""
    bpy.ops.wm.save_as_mainfile(filepath=str(path), copy=True)
    blender_setup.reset_scene()
    return path, sha256(path)


@contextmanager
def _refused_then_muted(run_walker, tmp_path, source, before):
    """`walker bake SOURCE` exits 1 writing nothing, then bakes with --mute-overrides; yields
    (the refusal's line, the baked "A" opened from the output)."""
    refused = run_walker("bake", source.name, "--output", "out.blend", cwd=tmp_path)
    assert refused.returncode == 1
    line = error_line(refused)
    assert sha256(source) == before and not (tmp_path / "out.blend").exists()
    done = run_walker("bake", source.name, "--mute-overrides", "--output", "out.blend", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "out.blend"), load_ui=False)
    try:
        baked = bpy.data.objects["A"]
        assert len(scenes.keyed_frames(baked)[0]) > 48
        yield line, baked
    finally:
        blender_setup.reset_scene()


def test_an_overriding_constraint_is_named_or_muted_when_asked(run_walker, tmp_path):
    rig = _walker_a()
    target = bpy.data.objects.new("Knee Target", None)
    bpy.context.scene.collection.objects.link(target)
    ik = rig.pose.bones["shin.R"].constraints.new("IK")
    ik.target, ik.chain_count = target, 2
    with _refused_then_muted(run_walker, tmp_path, *_saved(tmp_path / "ik.blend")) as (line, baked):
        assert line == (
            "walker: A: shin.R's IK constraint 'IK' would override the walk on 'A': turn on Mute "
            "Overrides (--mute-overrides) or remove them"
        )
        assert not baked.pose.bones["shin.R"].constraints["IK"].enabled


def test_an_nla_strip_keying_the_pelvis_scale_is_named_then_muted_when_asked(run_walker, tmp_path):
    rig = _walker_a()
    rig.pose.bones["pelvis"].scale = (0.8, 0.8, 0.8)
    rig.keyframe_insert('pose.bones["pelvis"].scale', frame=1)
    squash = rig.animation_data.action
    rig.animation_data.action = None
    rig.animation_data.nla_tracks.new().strips.new("Squash", 1, squash)
    rig.pose.bones["pelvis"].scale = (1.0, 1.0, 1.0)
    with _refused_then_muted(run_walker, tmp_path, *_saved(tmp_path / "nla.blend")) as (line, baked):
        assert line.startswith("walker: A: ") and "NLA" in line and "--mute-overrides" in line, line
        assert all(track.mute for track in baked.animation_data.nla_tracks)
        bpy.context.scene.frame_set(30)
        assert abs(baked.pose.bones["pelvis"].matrix.to_scale().z - 1.0) < 1e-4  # no leak under the walk


def test_a_linked_armature_is_refused_with_the_hint_and_its_override_bakes(run_walker, tmp_path):
    blender_setup.reset_scene()
    rig = scenes.walker_human()
    rig.name = "A"
    library = tmp_path / "character.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(library), copy=True)
    blender_setup.reset_scene()
    scenes.floor()
    scenes.route([(0, 0, 0), (1.5, 0, 0), (3, 0, 0)])
    with bpy.data.libraries.load(str(library), link=True) as (_, linked):
        linked.objects = ["A"]
    bpy.context.scene.collection.objects.link(linked.objects[0])
    source = tmp_path / "shot.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(source), copy=True)
    before = sha256(source)

    args = ("--armature", "A", "--path", "Route", "--output", "out.blend")
    refused = run_walker("bake", source.name, *args, cwd=tmp_path)
    assert refused.returncode == 1
    line = error_line(refused)
    assert line.startswith("walker: A: ") and "linked from" in line, line
    assert "make a library override" in line, line
    assert sha256(source) == before and not (tmp_path / "out.blend").exists()

    linked.objects[0].override_create(remap_local_usages=True)
    bpy.ops.wm.save_as_mainfile(filepath=str(source), copy=True)
    blender_setup.reset_scene()
    done = run_walker("bake", source.name, *args, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "out.blend"), load_ui=False)
    try:
        baked = next(o for o in bpy.data.objects if o.name == "A" and o.library is None)
        assert len(scenes.keyed_frames(baked)[0]) > 48  # the walk is the override's, kept in the file
    finally:
        blender_setup.reset_scene()
