"""Every walk checks itself before it is baked: a walk too fast for its obstacle (2.2 m/s over a
15 cm box: a toe through the box's edge, or a swing foot kicked half a metre in one frame as it
lands past it) is refused with where and when, and nothing is baked; the same walk at a walking
pace bakes. A walk that slides a foot past the slip limit (checks.SLIP, 1 mm; here the limit is
set below what this walk measurably slides) is refused in the status line naming the foot, the
millimetres, the frame and the time, and nothing is baked. Sliders that combine into no walk
(Double Support 0.01, step length × cadence 3.6 or 0.056 m/s) are refused in one line; the
Feminine preset's narrow steps, round a sharp corner, bake feet that never pass through each
other."""

import dataclasses
import re
from pathlib import Path

import blender_setup
import bpy
import numpy as np
import pytest
import scenes

checks = blender_setup.walker_module("solvers.quality.checks")
pipeline = blender_setup.walker_module("walker_addon.pipeline")
metrics = blender_setup.walker_module("solvers.quality.metrics")
SLID = (
    r"the walk would slide the (left|right) foot [\d.]+ mm while it touches the ground at "
    r"\((-?[\d.]+), (-?[\d.]+), -?[\d.]+\), frame (\d+) \(([\d.]+) s in\): not baked; try a lower speed"
)


@pytest.fixture
def over_box(bpy_empty):
    scenes.floor()
    scenes.box(3.0, 0.25, 1.2, 0.15)
    arm = scenes.walker_human(1.75)
    arm.walker.path = scenes.route([(0, 0, 0), (4, 0, 0), (8, 0, 0)])
    return arm


def test_a_walk_through_an_obstacle_edge_is_refused_with_where_and_nothing_baked(over_box):
    over_box.walker.speed = 2.2
    refusal = r"the walk would (sink the (left|right) \w+ \d+ mm into|move a foot or joint [\d.]+ m in one)"
    with pytest.raises(RuntimeError, match=refusal):
        bpy.ops.walker.generate()
    status = over_box.walker.status
    assert over_box.walker.status_error and "not baked" in status
    x, y = map(float, re.search(r"at \(([-\d.]+), ([-\d.]+), [-\d.]+\), frame \d+", status).groups())
    assert 2.8 < x < 4.0 and abs(y) < 0.15  # at the box (2.875-3.125) or the landing past it, on the route
    assert over_box.animation_data is None or over_box.animation_data.action is None


def test_the_same_route_at_a_walking_pace_bakes(over_box):
    over_box.walker.speed = 1.33
    assert bpy.ops.walker.generate() == {"FINISHED"}, over_box.walker.status
    frames, _ = scenes.keyed_frames(over_box)
    assert len(frames) > 24 * 5 and np.isfinite(frames).all()


def test_a_walk_past_blenders_last_frame_is_refused_before_anything_is_written(over_box):
    over_box.walker.frame_start = 2**31 - 10  # the property holds Blender's frames only
    assert over_box.walker.frame_start == 1_048_574
    with pytest.raises(RuntimeError, match=r"frames from frame 1048574 does not fit Blender's frames"):
        bpy.ops.walker.generate()
    assert over_box.animation_data is None or over_box.animation_data.action is None
    assert len(bpy.data.actions) == 0


def test_a_walk_sliding_past_the_slip_limit_is_refused_in_the_ui_and_nothing_baked(bpy_empty, monkeypatch):
    scenes.floor()
    arm = scenes.walker_human(1.75)
    arm.walker.path = scenes.route([(0, 0, 0), (3, 0.5, 0), (6, 0, 0)])
    arm.walker.frame_start = 10
    inputs = pipeline.gather(bpy.context.scene, arm)
    motion = inputs.cache.engine.synthesize(inputs.request)
    slid = max(
        float(c.max(initial=0.0))
        for c in metrics.slip(motion.transforms, motion.rig, inputs.request.terrain).values()
    )
    assert 0.0 < slid <= checks.SLIP  # this walk is sound: it slides, but within 1 mm
    monkeypatch.setattr(checks, "SLIP", 0.5 * slid)
    with pytest.raises(RuntimeError, match=SLID):
        bpy.ops.walker.generate()
    status = arm.walker.status
    assert arm.walker.status_error
    said = re.fullmatch(SLID + r".*", status)
    assert said, status
    frame, seconds = int(said[4]), float(said[5])
    assert 10 < frame < 10 + motion.frames and seconds == pytest.approx((frame - 10) / 24, abs=0.01)
    assert -0.5 < float(said[2]) < 6.5 and abs(float(said[3])) < 0.8  # on the route
    assert arm.animation_data is None or arm.animation_data.action is None
    assert len(bpy.data.actions) == 0
    monkeypatch.undo()  # the real limit: the same walk bakes
    assert bpy.ops.walker.generate() == {"FINISHED"}, arm.walker.status


@pytest.mark.parametrize(
    ("settings", "said"),
    [
        ({"double_support": 0.01}, r"Double Support = 0.01 is outside 0.1..0.4, or 0: from the speed"),
        ({"step_length": 1.2, "cadence": 180.0}, r"is 3.60 m/s, not a walking speed \(0.1 to 3 m/s\)"),
        ({"step_length": 0.4, "cadence": 8.4}, r"is 0.06 m/s, not a walking speed \(0.1 to 3 m/s\)"),
    ],
    ids=["double-support", "too-fast", "too-slow"],
)
def test_sliders_that_combine_into_no_walk_are_one_line_and_nothing_baked(over_box, settings, said):
    for name, value in settings.items():
        setattr(over_box.walker, name, value)
    with pytest.raises(RuntimeError, match=said) as refused:
        bpy.ops.walker.generate()
    assert "\n" not in str(refused.value).strip() and over_box.walker.status_error
    assert over_box.animation_data is None or over_box.animation_data.action is None


def test_the_feminine_preset_round_a_sharp_corner_bakes_feet_clear_of_each_other(bpy_empty):
    """Feminine's narrow steps clipped the feet in 28 of 166 frames, the final standing pose
    included; a 90° corner clipped them by 10-40 mm. Read back from the baked pose."""
    scenes.floor()
    arm = scenes.walker_human(1.75)
    arm.walker.path = scenes.route([(0, 0, 0), (3, 0, 0), (3, 3, 0)])
    bpy.context.view_layer.objects.active = arm
    feminine = Path(__file__).parents[2] / "presets" / "styles" / "feminine.toml"
    assert bpy.ops.walker.load_preset(filepath=str(feminine)) == {"FINISHED"}
    assert bpy.ops.walker.generate() == {"FINISHED"}, arm.walker.status
    inputs = pipeline.gather(bpy.context.scene, arm)
    motion = inputs.cache.engine.synthesize(inputs.request)
    frames = arm.walker.frame_start + np.arange(len(motion.times))
    baked = dataclasses.replace(
        motion, transforms=scenes.baked_transforms(arm, inputs.mapping, inputs.frame, frames)
    )
    assert checks.crossing(baked) is None
    gap = checks.foot_spheres(baked, "L")[0] - checks.foot_spheres(baked, "R")[0]
    assert np.linalg.norm(gap[..., :2], axis=-1).min() < 0.25  # the feet do come close


def test_a_leg_bent_past_the_joint_limits_is_refused_naming_the_joint(bpy_empty, monkeypatch):
    """checks.JOINT_RANGE, here with the knee's limit set below the walk's own swing peak: the
    status line names the knee, its angle and the limit, and nothing is baked."""
    scenes.floor()
    arm = scenes.walker_human(1.75)
    arm.walker.path = scenes.route([(0, 0, 0), (3, 0, 0), (6, 0, 0)])
    inputs = pipeline.gather(bpy.context.scene, arm)
    motion = inputs.cache.engine.synthesize(inputs.request)
    peak = max(float(a["knee"].max()) for a in metrics.joint_angles(motion.transforms, motion.rig).values())
    assert 50.0 < peak < checks.JOINT_RANGE["knee"][1]  # a sound swing knee
    limit = float(int(peak) - 10)
    monkeypatch.setitem(checks.JOINT_RANGE, "knee", (-15.0, limit))
    bent = rf"the walk would bend the (left|right) knee to \d+° \(limit -15° to {limit:g}°\) at \("
    with pytest.raises(RuntimeError, match=bent):
        bpy.ops.walker.generate()
    assert arm.walker.status_error and "not baked" in arm.walker.status
    assert arm.animation_data is None or arm.animation_data.action is None
