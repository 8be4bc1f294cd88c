"""Footprint planning (§4.2) over real meshes: treads, rims, walls and slopes as Blender sees
them (heights checked by ray casts into the scene, not through the engine's own sampler)."""

import math
import re

import blender_setup
import bpy
import numpy as np
import pytest
import scenes
from mathutils import Vector


def plan_for(points):
    arm = scenes.walker_human(1.75)
    arm.walker.path = scenes.route(points)
    pipeline = blender_setup.walker_module("walker_addon.pipeline")
    return pipeline.plan_walk(bpy.context.scene, arm)


def ray_height(x, y):
    """Highest terrain surface under (x, y): a downward ray into every mesh but the character's."""
    best = float("nan")
    for obj in bpy.context.scene.objects:
        if obj.type != "MESH" or (obj.parent and obj.parent.type == "ARMATURE"):
            continue
        inv = obj.matrix_world.inverted()
        origin, direction = inv @ Vector((x, y, 10.0)), inv.to_3x3() @ Vector((0, 0, -1))
        hit, loc, *_ = obj.ray_cast(origin, direction)
        if hit:
            z = (obj.matrix_world @ loc).z
            best = z if math.isnan(best) else max(best, z)
    return best


def sole_heights(plan, k):
    """Scene heights under heel, ball and toe (and across the sole) of footprint k."""
    sole = plan.foot.samples()
    c, s = math.cos(plan.heading[k]), math.sin(plan.heading[k])
    x0, y0 = plan.position[k, :2]
    return np.array([ray_height(x0 + u * c - v * s, y0 + u * s + v * c) for u, v in sole])


@pytest.mark.parametrize("direction", ["up", "down"])
def test_every_footprint_wholly_on_one_tread(bpy_empty, direction):
    scenes.floor()
    scenes.stairs(0.17, 0.28, 6, x0=2.5)
    points = [(0, 0, 0), (5.5, 0, 0)] if direction == "up" else [(5.5, 0, 0), (0, 0, 0)]
    plan = plan_for(points)
    assert not plan.problems
    treads = set()
    for k in range(len(plan)):
        z = sole_heights(plan, k)
        assert z.max() - z.min() <= 0.005, f"footprint {k} straddles a nosing"
        assert abs(plan.position[k, 2] - z.mean()) <= 0.002  # and the plan knows its height
        treads.add(round(z.mean() / 0.17))
    assert treads == set(range(7))  # floor, six treads (the last is the landing)
    levels = np.round(plan.position[:, 2] / 0.17)
    assert np.abs(np.diff(levels)).max() <= 1  # one riser per step


def test_box_is_stepped_over_never_on_its_rim(bpy_empty):
    scenes.floor()
    scenes.box(3.0, 0.25, 1.2, 0.15)
    plan = plan_for([(0, 0, 0), (7, 0, 0)])
    assert not plan.problems
    for k in range(len(plan)):
        z = sole_heights(plan, k)
        assert z.max() - z.min() <= 0.005, f"footprint {k} is on the box rim"


def test_wall_is_reported_with_its_place(bpy_empty):
    scenes.floor()
    scenes.box(3.0, 0.2, 3.0, 1.0, name="Wall")
    plan = plan_for([(0, 0, 0), (7, 0, 0)])
    assert plan.problems
    problem = plan.problems[0]
    assert 2.85 <= problem.location[0] <= 3.15 and "1.00 m" in problem.message
    with pytest.raises(RuntimeError, match="too high"):
        bpy.ops.walker.generate()


def test_ramp_footprints_follow_the_surface(bpy_empty):
    scenes.floor()
    scenes.ramp(10.0, 2.0, 3.0)
    plan = plan_for([(0, 0, 0), (7, 0, 0)])
    on = (plan.position[:, 0] > 2.3) & (plan.position[:, 0] < 4.7)
    assert on.sum() >= 3
    for k in np.nonzero(on)[0]:
        assert abs(plan.position[k, 2] - ray_height(*plan.position[k, :2])) < 0.002
    tilt = np.degrees(np.arccos(plan.normal[on, 2]))
    assert np.allclose(tilt, 10.0, atol=0.5)


def test_a_slope_too_steep_to_climb_is_refused_as_a_slope_where_it_starts(bpy_empty):
    """A 40° ramp was reported as "a rise of 0.42 m is too high to climb (limit 0.42 m)"."""
    scenes.floor()
    scenes.ramp(40.0, 2.0, 2.0)
    arm = scenes.walker_human(1.75)
    arm.walker.path = scenes.route([(0, 0, 0), (7, 0, 0)])
    with pytest.raises(RuntimeError) as refused:
        bpy.ops.walker.generate()
    line = str(refused.value)
    said = re.search(
        r"the ground rises at (\d+)°, steeper than the 30° a walker can climb.* at \(([\d.]+), ", line
    )
    assert said and "\n" not in line.strip(), line
    assert 38 <= int(said[1]) <= 42 and 1.5 < float(said[2]) < 2.6  # at the foot of the ramp
    assert "too high to climb" not in line
    assert arm.animation_data is None or arm.animation_data.action is None
