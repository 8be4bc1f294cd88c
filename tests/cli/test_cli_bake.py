"""`walker bake` on real walks: .blend files built with bpy in a subprocess (a floor, straight
routes, Walker Human rigs), baked by `python -m walker bake` subprocesses and by the Blender
door's function in-process; outputs are reopened and measured, inputs checked byte for byte."""

import re
import shutil
import sys
from pathlib import Path

import blender_setup
import bpy
import numpy as np
import pytest
from cli_checks import build_blend, error_line, sha256

BLENDER_TESTS = str(Path(__file__).parents[1] / "blender")  # scenes.py, shared with those tests
if BLENDER_TESTS not in sys.path:
    sys.path.append(BLENDER_TESTS)
import scenes  # noqa: E402

cli = blender_setup.walker_module("walker_addon.cli")

ROUTE_Y = {"A": 0.0, "B": 2.0}  # each rig walks its own straight route along +X
ROUTE_END_X = 4.0
WALL_X = 2.0  # centre of the 1 m box across B's route in wall.blend

BUILD = """
import os, sys
sys.path.insert(0, {scenes_dir!r})
import bpy
import walker
walker.register()
import scenes
bpy.ops.wm.read_homefile(use_empty=True)
scenes.floor(size=30.0)
for name, y in {routes!r}.items():
    route = scenes.route([(0, y, 0), ({end} / 2, y, 0), ({end}, y, 0)], name="Route " + name)
    rig = scenes.walker_human(location=(0, y, 0))
    rig.name = name
    rig.walker.path = route
if {wall!r}:
    wall = scenes.box({wall_x}, 1.0, 1.0, 1.0, name="Wall")
    wall.location.y = {routes!r}["B"]
bpy.ops.wm.save_as_mainfile(filepath={target!r})
sys.stdout.flush()
os._exit(0)  # bpy 4.x crashes in its exit destructors once Walker registered classes
"""


def build(target, wall, user):
    """Build a .blend in a bpy subprocess with its own Blender user folder."""
    script = BUILD.format(
        scenes_dir=BLENDER_TESTS,
        routes=ROUTE_Y,
        end=ROUTE_END_X,
        wall=wall,
        wall_x=WALL_X,
        target=str(target),
    )
    build_blend(script, target, user)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """two.blend (rigs A and B on their routes) and wall.blend (the same, a wall across B's)."""
    folder, user = tmp_path_factory.mktemp("built"), tmp_path_factory.mktemp("user")
    for name, wall in (("two.blend", False), ("wall.blend", True)):
        build(folder / name, wall, user)
    return folder


@pytest.fixture
def blend(built, tmp_path):
    """Copy a built file into this test's folder; return its path."""

    def copy(name="two.blend"):
        return Path(shutil.copy(built / name, tmp_path / name))

    return copy


def walk_of(rig):
    """(keyed frames, hip centre at the last one) of a rig's baked action in the open file."""
    frames = scenes.keyed_frames(rig)[0]
    return frames, scenes.hip_centre(rig, frames[-1])


def assert_walked(rig, expected_frames):
    """The rig's action keys every frame of its walk and leaves it standing at its route's end."""
    frames, hips = walk_of(rig)
    assert frames == list(range(1, expected_frames + 1))
    assert np.linalg.norm(hips[:2] - (ROUTE_END_X, ROUTE_Y[rig.name])) < 0.05


def baked_frames(stdout, name) -> int:
    return int(re.search(rf"^walker: {name}: baked frames 1-(\d+)$", stdout, re.M).group(1))


def test_two_armatures_bake_into_the_output(run_walker, blend, tmp_path):
    source = blend()
    before = sha256(source)
    result = run_walker(
        "bake", source.name, "--armature", "A", "--armature", "B", "--output", "out.blend", cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    frames = {name: baked_frames(result.stdout, name) for name in "AB"}
    assert frames["A"] > 24 * 2.5  # 4 m at 1.33 m/s
    assert f"baked 2 armature(s); wrote {tmp_path / 'out.blend'}" in result.stdout
    assert sha256(source) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.blend", "two.blend"]
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "out.blend"), load_ui=False)
    try:
        rigs = [bpy.data.objects[name] for name in "AB"]
        assert rigs[0].animation_data.action != rigs[1].animation_data.action
        for rig in rigs:
            assert_walked(rig, frames[rig.name])
    finally:
        blender_setup.reset_scene()


def test_missing_armature_name_fails_and_writes_nothing(run_walker, blend, tmp_path):
    source = blend()
    before = sha256(source)
    result = run_walker(
        "bake", source.name, "--armature", "A", "--armature", "Nope", "--output", "out.blend", cwd=tmp_path
    )
    assert result.returncode == 1
    assert error_line(result) == "walker: Nope: no armature object named 'Nope'"
    assert sha256(source) == before and sorted(p.name for p in tmp_path.iterdir()) == ["two.blend"]


def test_missing_path_curve(run_walker, blend, tmp_path):
    source = blend()
    before = sha256(source)
    result = run_walker("bake", source.name, "--path", "Nope", "--output", "out.blend", cwd=tmp_path)
    assert result.returncode == 1
    assert error_line(result) == "walker: no curve object named 'Nope'"
    assert sha256(source) == before and sorted(p.name for p in tmp_path.iterdir()) == ["two.blend"]


def test_corrupt_blend(run_walker, blend, tmp_path):
    source = blend()
    data = source.read_bytes()
    third = len(data) // 3
    source.write_bytes(data[:third] + bytes(third) + data[2 * third :])  # header intact
    before = sha256(source)
    result = run_walker("bake", source.name, "--output", "out.blend", cwd=tmp_path)
    assert result.returncode == 1
    assert error_line(result).startswith("walker: cannot read 'two.blend': Blender could not load")
    assert sha256(source) == before and sorted(p.name for p in tmp_path.iterdir()) == ["two.blend"]


def test_route_through_a_wall_names_the_armature_and_where(run_walker, blend, tmp_path):
    source = blend("wall.blend")
    before = sha256(source)
    result = run_walker("bake", source.name, "--output", "out.blend", cwd=tmp_path)
    assert result.returncode == 1
    line = error_line(result)
    assert line.startswith("walker: B: ") and "too high" in line
    x, y = map(float, re.search(r"at \(([-\d.]+), ([-\d.]+), [-\d.]+\)", line).groups())
    assert x == pytest.approx(WALL_X - 0.5, abs=0.05) and y == pytest.approx(ROUTE_Y["B"], abs=0.01)
    assert baked_frames(result.stdout, "A") > 0  # A walks, but all or nothing: no output
    assert "1 armature(s) failed; nothing written" in result.stdout
    assert sha256(source) == before and sorted(p.name for p in tmp_path.iterdir()) == ["wall.blend"]


def test_save_writes_over_the_input_atomically(run_walker, blend, tmp_path):
    source = blend()
    before = sha256(source)
    result = run_walker("bake", source.name, "--save", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert sha256(source) != before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["two.blend"]  # no .blend1, no temp
    bpy.ops.wm.open_mainfile(filepath=str(source), load_ui=False)
    try:
        for name in "AB":
            assert_walked(bpy.data.objects[name], baked_frames(result.stdout, name))
    finally:
        blender_setup.reset_scene()


def test_blender_door_bakes_the_loaded_file(blend, tmp_path, capsys):
    source = blend()
    before = sha256(source)
    out = tmp_path / "out.blend"
    bpy.ops.wm.open_mainfile(filepath=str(source), load_ui=False)
    try:
        assert cli.main(["bake", "--armature", "B", "--output", str(out)], blend_loaded=True) == 0
        frames = baked_frames(capsys.readouterr().out, "B")
        assert bpy.data.filepath == str(source)
        assert_walked(bpy.data.objects["B"], frames)  # baked in the loaded file
        assert bpy.data.objects["A"].animation_data is None
        bpy.ops.wm.open_mainfile(filepath=str(out), load_ui=False)
        assert_walked(bpy.data.objects["B"], frames)
    finally:
        blender_setup.reset_scene()
    assert sha256(source) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.blend", "two.blend"]


def test_blender_door_passes_speed_start_and_replace_on_and_writes_nothing(blend, tmp_path, capsys):
    """--speed, --frame-start and --replace-action reach the bake; without --output or --save
    the file on disk is left alone."""
    source = blend()
    before = sha256(source)
    bpy.ops.wm.open_mainfile(filepath=str(source), load_ui=False)
    try:
        rig = bpy.data.objects["A"]
        user = bpy.data.actions.new("Hand keyed")
        rig.animation_data_create().action = user
        assert cli.main(["bake", "--armature", "A", "--speed", "1.0"], blend_loaded=True) == 1
        assert "Hand keyed" in capsys.readouterr().err and rig.animation_data.action == user
        assert cli.main(["bake", "--armature", "A", "--replace-action"], blend_loaded=True) == 0
        default = baked_frames(capsys.readouterr().out, "A")
        assert user.use_fake_user and rig.animation_data.action != user  # kept, not overwritten
        args = ["bake", "--armature", "A", "--speed", "1.0", "--frame-start", "10"]
        assert cli.main(args, blend_loaded=True) == 0
        out = capsys.readouterr().out
        assert "nothing written (use --output or --save)" in out
        last = int(re.search(r"^walker: A: baked frames 10-(\d+)$", out, re.M).group(1))
        frames, _ = walk_of(rig)
        assert frames == list(range(10, last + 1))
        assert len(frames) > 1.15 * default  # 1.0 m/s takes longer than the 1.33 m/s default
    finally:
        blender_setup.reset_scene()
    assert sha256(source) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["two.blend"]
