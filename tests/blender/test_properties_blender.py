"""Property-based, through Blender (fewer cases than the engine's tests/solvers/test_properties.py):
random routes over a floor with a box, random speeds and sliders, generated with the operator.
Each case either bakes a walk that, read back from the posed armature at every frame, has no sole
point more than 2 mm below the terrain, no sole sliding more than 1 mm while it touches
(DESIGN.md's slip), no body point moving over half a metre in one frame, no joint apart or bent
past a leg's limits and no feet through each other, or is refused with one located line and
nothing baked."""

import dataclasses
import math
import re

import blender_setup
import bpy
import numpy as np
import scenes
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from walker.solvers.quality import checks
from walker.solvers.quality import metrics as M

cases = st.fixed_dictionaries(
    {
        "bend": st.floats(-1.5, 1.5),
        "box": st.floats(0.0, 0.3),
        "speed": st.floats(0.3, 2.5),
        "arm_swing": st.floats(0.0, 40.0),
        "step_width": st.floats(0.05, 0.25),
    }
)


@settings(max_examples=8, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(cases)
# the left foot lifting off the box at 2.1 m/s slid 2.3 mm: its leg could not reach the ball still
# held on the box in the swing's first frame (the pelvis now comes down there, legs.LIFT_REACH)
@example({"bend": 0.0, "box": 0.109375, "speed": 2.1142802952989634, "arm_swing": 0.0, "step_width": 0.125})
def test_generate_bakes_a_sound_walk_or_refuses_with_where(bpy_empty, case):
    bpy.ops.wm.read_homefile(use_empty=True)
    scenes.floor()
    if case["box"] > 0.02:
        scenes.box(3.0, 0.3, 1.5, case["box"])
    arm = scenes.walker_human(1.75)
    arm.walker.path = scenes.route([(0, 0, 0), (3, case["bend"], 0), (6, 0, 0)])
    arm.walker.speed = case["speed"]
    arm.walker.arm_swing = math.radians(case["arm_swing"])
    arm.walker.step_width = case["step_width"]
    try:
        bpy.ops.walker.generate()
    except RuntimeError as err:
        line = str(err).strip().removeprefix("Error: ")
        assert "\n" not in line and re.search(r"at \(-?[\d.]+, -?[\d.]+, -?[\d.]+\)", line), line
        assert arm.animation_data is None or arm.animation_data.action is None
        return
    inputs = blender_setup.walker_module("walker_addon.pipeline").gather(bpy.context.scene, arm)
    motion = inputs.cache.engine.synthesize(inputs.request)  # the walk just baked: its times, rig
    frames = arm.walker.frame_start + np.arange(len(motion.times))
    baked = dataclasses.replace(
        motion, transforms=scenes.baked_transforms(arm, inputs.mapping, inputs.frame, frames)
    )
    rig, ground = motion.rig, inputs.request.terrain
    assert M.penetration(baked.transforms, rig, ground) <= 0.002
    worst = max(float(c.max(initial=0.0)) for c in M.slip(baked.transforms, rig, ground).values())
    assert worst <= 0.001, f"a sole slid {worst * 1000:.2f} mm while it touched"
    assert checks.jumping(baked) is None and checks.crossing(baked) is None
    assert checks.stretching(baked) is None and checks.bending(baked) is None
