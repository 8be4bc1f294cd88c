"""`walker bake` checks every walk before it is baked, as Generate does
(tests/blender/test_self_check.py): a walk too fast for its obstacle (2.2 m/s over a 15 cm box)
and a walk sliding a foot past the slip limit or bending a knee past its limit (here each
limit set below what the walk measurably does) each exit 1 with one located line naming the
armature, and write nothing; the input is left byte for byte. So do sliders that combine into
no walk (Double Support 0.01, step length × cadence 3.6 m/s). The Feminine preset round a
sharp corner bakes feet that never pass through each other."""

import dataclasses
import re
import sys
from pathlib import Path

import blender_setup
import bpy
import numpy as np
import pytest
from cli_checks import error_line, sha256

BLENDER_TESTS = str(Path(__file__).parents[1] / "blender")
if BLENDER_TESTS not in sys.path:
    sys.path.append(BLENDER_TESTS)
import scenes  # noqa: E402

cli = blender_setup.walker_module("walker_addon.cli")
checks = blender_setup.walker_module("solvers.quality.checks")
metrics = blender_setup.walker_module("solvers.quality.metrics")
pipeline = blender_setup.walker_module("walker_addon.pipeline")
WHERE = r"at \((-?[\d.]+), (-?[\d.]+), -?[\d.]+\), frame \d+ \([\d.]+ s in\): not baked; try a lower speed"


def _saved(tmp_path, speed, box=True, **settings):
    """walk.blend: a floor (and a 15 cm box across the route), Walker Human "A" on a 6 m route
    with its `settings`."""
    blender_setup.reset_scene()
    scenes.floor()
    if box:
        scenes.box(3.0, 0.25, 1.2, 0.15)
    rig = scenes.walker_human()
    rig.name = "A"
    rig.walker.path = scenes.route([(0, 0, 0), (3, 0, 0), (6, 0, 0)])
    rig.walker.speed = speed
    for name, value in settings.items():
        setattr(rig.walker, name, value)
    source = tmp_path / "walk.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(source), copy=True)
    return source


def test_a_walk_through_an_obstacle_edge_exits_1_with_where_and_writes_nothing(run_walker, tmp_path):
    source = _saved(tmp_path, 2.2)
    blender_setup.reset_scene()
    before = sha256(source)
    refused = run_walker("bake", source.name, "--output", "out.blend", cwd=tmp_path)
    assert refused.returncode == 1
    line = error_line(refused)
    said = re.fullmatch(
        r"walker: A: the walk would (sink the (left|right) \w+ \d+ mm into the ground|move a foot or "
        r"joint [\d.]+ m in one frame) " + WHERE + r".*",
        line,
    )
    assert said, line
    assert 2.8 < float(said[3]) < 4.0 and abs(float(said[4])) < 0.15  # at the box or just past it
    assert sha256(source) == before and not (tmp_path / "out.blend").exists()


def _tighter_slip(motion, terrain, monkeypatch) -> str:
    """SLIP set to half what the walk slides; returns the refusal expected."""
    slips = metrics.slip(motion.transforms, motion.rig, terrain)
    slid = max(float(c.max(initial=0.0)) for c in slips.values())
    assert 0.0 < slid <= checks.SLIP  # a sound walk: it slides, within 1 mm
    monkeypatch.setattr(checks, "SLIP", 0.5 * slid)
    return r"slide the (left|right) foot [\d.]+ mm while it touches the ground"


def _tighter_knee(motion, terrain, monkeypatch) -> str:
    """The knee's limit set 10° below the walk's swing peak; returns the refusal expected."""
    peak = max(float(a["knee"].max()) for a in metrics.joint_angles(motion.transforms, motion.rig).values())
    assert 50.0 < peak < checks.JOINT_RANGE["knee"][1]  # a sound swing knee
    limit = float(int(peak) - 10)
    monkeypatch.setitem(checks.JOINT_RANGE, "knee", (-15.0, limit))
    return rf"bend the (left|right) knee to \d+° \(limit -15° to {limit:g}°\)"


@pytest.mark.parametrize("tighter", [_tighter_slip, _tighter_knee], ids=["slip", "knee"])
def test_a_walk_past_a_checks_limit_exits_1_and_writes_nothing(tmp_path, capsys, monkeypatch, tighter):
    """The limit set below what this sound walk does, through the Blender door's function."""
    source = _saved(tmp_path, 1.33, box=False)
    try:
        inputs = pipeline.gather(bpy.context.scene, bpy.data.objects["A"])
        motion = inputs.cache.engine.synthesize(inputs.request)
    finally:
        blender_setup.reset_scene()
    before = sha256(source)
    refusal = tighter(motion, inputs.request.terrain, monkeypatch)
    out = tmp_path / "out.blend"
    try:
        assert cli.main(["bake", str(source), "--output", str(out)]) == 1
    finally:
        blender_setup.reset_scene()
    err = capsys.readouterr().err.strip()
    said = re.fullmatch(r"walker: A: the walk would " + refusal + " " + WHERE + r".*", err)
    assert said and "\n" not in err, err
    assert sha256(source) == before and not out.exists()
    monkeypatch.undo()  # at the real limits the same file bakes
    try:
        assert cli.main(["bake", str(source), "--output", str(out)]) == 0
    finally:
        blender_setup.reset_scene()
    assert out.exists()


@pytest.mark.parametrize(
    ("settings", "said"),
    [
        ({"double_support": 0.01}, "Double Support = 0.01 is outside 0.1..0.4, or 0: from the speed"),
        ({"step_length": 1.2, "cadence": 180.0}, "is 3.60 m/s, not a walking speed (0.1 to 3 m/s)"),
    ],
    ids=["double-support", "too-fast"],
)
def test_sliders_that_combine_into_no_walk_exit_1_in_one_line(run_walker, tmp_path, settings, said):
    source = _saved(tmp_path, 1.33, box=False, **settings)
    blender_setup.reset_scene()
    before = sha256(source)
    refused = run_walker("bake", source.name, "--output", "out.blend", cwd=tmp_path)
    assert refused.returncode == 1
    line = error_line(refused)
    assert line.startswith("walker: A: ") and said in line, line
    assert sha256(source) == before and not (tmp_path / "out.blend").exists()


def test_the_feminine_preset_round_a_sharp_corner_bakes_feet_clear_of_each_other(run_walker, tmp_path):
    blender_setup.reset_scene()
    scenes.floor()
    rig = scenes.walker_human()
    rig.name = "A"
    rig.walker.path = scenes.route([(0, 0, 0), (3, 0, 0), (3, 3, 0)])
    bpy.context.view_layer.objects.active = rig
    feminine = Path(__file__).parents[2] / "presets" / "styles" / "feminine.toml"
    assert bpy.ops.walker.load_preset(filepath=str(feminine)) == {"FINISHED"}
    source = tmp_path / "walk.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(source), copy=True)
    blender_setup.reset_scene()
    done = run_walker("bake", source.name, "--output", "out.blend", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "out.blend"), load_ui=False)
    try:
        rig = bpy.data.objects["A"]
        inputs = pipeline.gather(bpy.context.scene, rig)
        motion = inputs.cache.engine.synthesize(inputs.request)
        frames = rig.walker.frame_start + np.arange(len(motion.times))
        baked = scenes.baked_transforms(rig, inputs.mapping, inputs.frame, frames)
    finally:
        blender_setup.reset_scene()
    assert checks.crossing(dataclasses.replace(motion, transforms=baked)) is None
