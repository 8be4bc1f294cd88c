"""Make Cycle in real bpy, on Walker Human and a Mixamo rig, and with root motion on the Unreal
mannequin: the cycle's own action loops over its frame range (its last frame is its first, every
F-Curve repeats past the end), walks in place, marks its contacts; the walk action the armature
played is kept; `walker cycle` bakes one action per speed."""

import json

import blender_setup
import bpy
import conventions
import numpy as np
import pytest
import scenes

COMPAT = blender_setup.walker_module("walker_addon.output.compat")
PIPELINE = blender_setup.walker_module("walker_addon.pipeline")
CHARACTERS = {
    "walker_human": lambda: scenes.walker_human(),
    "mixamo": lambda: conventions.mixamo(prefix="mixamorig:").obj,
}


def heads(arm, frame):
    """World heads of every bone at `frame`."""
    bpy.context.scene.frame_set(frame)
    world = np.array(arm.matrix_world)
    return np.array([world[:3, :3] @ np.array(pb.head) + world[:3, 3] for pb in arm.pose.bones])


@pytest.fixture(params=sorted(CHARACTERS))
def cycled(request, bpy_empty):
    """The character walked along a route first, then cycled at 1.33 m/s."""
    scenes.floor()
    arm = CHARACTERS[request.param]()
    arm.walker.path = scenes.route([(0, 0, 0), (3, 0, 0)])
    bpy.context.view_layer.objects.active = arm
    assert bpy.ops.walker.generate(replace_action=True) == {"FINISHED"}, arm.walker.status
    walk = arm.animation_data.action
    walk_keys = sum(len(fc.keyframe_points) for fc in COMPAT.played_fcurves(arm))
    arm.walker.cycle_speed = 1.33
    assert bpy.ops.walker.make_cycle() == {"FINISHED"}, arm.walker.status
    return arm, walk, walk_keys


def test_the_cycle_loops_in_place_and_marks_its_contacts(cycled):
    arm, walk, walk_keys = cycled
    action = arm.animation_data.action
    assert action.name == f"{arm.name}Cycle1.33" and action != walk
    first, last = (int(f) for f in action.frame_range)
    assert action.use_cyclic and arm.walker.frame_start == first
    assert np.abs(heads(arm, last) - heads(arm, first)).max() <= 1e-5
    assert np.abs(heads(arm, last + 3) - heads(arm, first + 3)).max() <= 1e-5  # it keeps looping
    hips = np.array([heads(arm, f)[0] for f in range(first, last + 1)])
    assert np.ptp(hips[:, :2], axis=0).max() <= 0.12, "the cycle travels"
    contacts = json.loads(action["walker_contacts"])
    assert set(contacts) == {"L", "R"} and all(len(v) == 1 for v in contacts.values())
    names = sorted(m.name for m in action.pose_markers)
    assert names == ["L down", "L up", "R down", "R up"]
    assert all(first <= m.frame < last for m in action.pose_markers)
    # the walk is kept, keys and all
    assert walk.use_fake_user and walk.name in bpy.data.actions
    assert sum(len(fc.keyframe_points) for fc in COMPAT.action_fcurves(walk)) == walk_keys


def test_generating_the_walk_again_keeps_the_cycle(cycled):
    arm, walk, _ = cycled
    cycle = arm.animation_data.action
    assert bpy.ops.walker.generate() == {"FINISHED"}
    assert arm.animation_data.action == walk and cycle.use_fake_user
    assert cycle.use_cyclic and len(COMPAT.action_fcurves(cycle)) > 0


def test_a_root_motion_cycle_moves_the_root_and_loops_the_body(bpy_empty):
    scenes.floor()
    arm = conventions.unreal().obj
    arm.walker.travel = "ROOT"
    bpy.context.view_layer.objects.active = arm
    made, action = PIPELINE.generate_cycle(bpy.context.scene, arm, speed=1.33)
    first, last = (int(f) for f in action.frame_range)
    root = [heads(arm, f)[0] for f in (first, last)]
    assert np.linalg.norm(root[1] - root[0]) == pytest.approx(np.linalg.norm(made.travel), abs=1e-4)
    body = [heads(arm, f) - heads(arm, f)[0] for f in (first, last)]  # relative to the root
    assert np.abs(body[1] - body[0]).max() <= 1e-4


def test_make_cycle_checks_itself_before_baking(bpy_empty, monkeypatch):
    """A cycle is refused like a walk (solvers/quality/checks.py): with the slip limit below the
    fraction of a millimetre Walker Human's sound cycle slides, Make Cycle says where and when and
    bakes nothing; the walk it played stays on; at the real limit the same cycle bakes."""
    checks = blender_setup.walker_module("solvers.quality.checks")
    scenes.floor()
    arm = scenes.walker_human()
    arm.walker.path = scenes.route([(0, 0, 0), (3, 0, 0)])
    bpy.context.view_layer.objects.active = arm
    assert bpy.ops.walker.generate(replace_action=True) == {"FINISHED"}, arm.walker.status
    walk, actions = arm.animation_data.action, set(bpy.data.actions)
    monkeypatch.setattr(checks, "SLIP", 1e-6)
    with pytest.raises(RuntimeError, match=r"the walk would slide the (left|right) foot .* frame \d+ "):
        bpy.ops.walker.make_cycle()
    assert arm.walker.status_error and "not baked" in arm.walker.status
    assert arm.animation_data.action == walk and set(bpy.data.actions) == actions
    monkeypatch.undo()
    assert bpy.ops.walker.make_cycle() == {"FINISHED"}, arm.walker.status
    assert arm.animation_data.action.name == f"{arm.name}Cycle{arm.walker.cycle_speed:.2f}"
