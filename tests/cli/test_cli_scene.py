"""`walker bake` reads the scene as Generate does (tests/blender/scene/test_scene_frame.py,
test_route_shapes.py, test_planning_meshes.py): in a file saved at frame 60, a route carried by
a moving object and animated ground are walked as they are at the Start Frame; a terrain
collection holding the character's own body bakes the same walk twice; a NURBS route is walked
as drawn, not as its control polygon; a 40° ramp is refused as a slope, in one located line."""

import re
import sys
from pathlib import Path

import blender_setup
import bpy
import numpy as np
from cli_checks import error_line, sha256

HERE = Path(__file__).parents[1] / "blender"
for folder in (HERE, HERE / "scene"):
    if str(folder) not in sys.path:
        sys.path.append(str(folder))
import scenes  # noqa: E402
from test_route_shapes import distance_to, drawn, nurbs  # noqa: E402


def _keyed(obj, frame, **values):
    for path, value in values.items():
        setattr(obj, path, value)
        obj.keyframe_insert(path, frame=frame)


def _rig(path):
    rig = scenes.walker_human()
    rig.name = "A"
    rig.walker.path = path
    return rig


def _save(tmp_path, name="scene.blend"):
    """The scene saved at frame 60 (where the animator left it), then a fresh scene."""
    bpy.context.scene.frame_set(60)
    source = tmp_path / name
    bpy.ops.wm.save_as_mainfile(filepath=str(source), copy=True)
    blender_setup.reset_scene()
    return source


def _bake(run_walker, tmp_path, source, out="out.blend"):
    done = run_walker("bake", source.name, "--output", out, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / out), load_ui=False)
    return bpy.data.objects["A"]


def test_a_moving_route_and_animated_ground_are_walked_as_at_the_start_frame(run_walker, tmp_path):
    blender_setup.reset_scene()
    floor = scenes.floor()
    _keyed(floor, 1, location=(0.0, 0.0, 0.0))
    _keyed(floor, 60, location=(0.0, 0.0, 0.5))  # the ground rises 0.5 m by frame 60
    carrier = bpy.data.objects.new("Carrier", None)
    bpy.context.scene.collection.objects.link(carrier)
    _keyed(carrier, 1, location=(0.0, 0.0, 0.0))
    _keyed(carrier, 60, location=(5.0, 3.0, 0.0))  # the route moves 5.8 m by frame 60
    route = scenes.route([(0, 0, 0), (1.5, 0, 0), (3, 0, 0)])
    route.parent = carrier
    _rig(route)
    source = _save(tmp_path)
    try:
        rig = _bake(run_walker, tmp_path, source)
        frames, _ = scenes.keyed_frames(rig)
        start, end = scenes.hip_centre(rig, frames[0]), scenes.hip_centre(rig, frames[-1])
        assert np.linalg.norm(start[:2]) < 0.1 and np.linalg.norm(end[:2] - (3.0, 0.0)) < 0.1
        bpy.context.scene.frame_set(frames[0])
        assert (rig.matrix_world @ rig.pose.bones["foot.L"].head).z < 0.15  # on the floor at frame 1
    finally:
        blender_setup.reset_scene()


def test_a_terrain_collection_holding_the_body_bakes_the_same_walk_twice(run_walker, tmp_path):
    blender_setup.reset_scene()
    ground = bpy.data.collections.new("Ground")
    bpy.context.scene.collection.children.link(ground)
    ground.objects.link(scenes.floor())
    rig = _rig(scenes.route([(0, 0, 0), (1.5, 0, 0), (3, 0, 0)]))
    for body in [o for o in bpy.data.objects if o.type == "MESH" and o.parent == rig]:
        ground.objects.link(body)
    rig.walker.terrain = ground
    source = _save(tmp_path)
    try:
        first = scenes.action_keys(_bake(run_walker, tmp_path, source).animation_data.action)
        blender_setup.reset_scene()
        again = _bake(run_walker, tmp_path, tmp_path / "out.blend", "again.blend")  # over its own walk
        keys = scenes.action_keys(again.animation_data.action)
        assert first.keys() == keys.keys() and all(np.allclose(first[k], keys[k]) for k in first)
    finally:
        blender_setup.reset_scene()


def test_a_nurbs_route_is_walked_as_drawn(run_walker, tmp_path):
    blender_setup.reset_scene()
    scenes.floor()
    shape = nurbs(
        control=[
            (x, 0.4 * y, z)
            for x, y, z in ((0, 0, 0), (1.5, 2, 0), (3, -1.5, 0), (4.5, 2, 0), (6, -1.5, 0), (7.5, 0, 0))
        ]
    )
    _rig(shape)
    source = _save(tmp_path)
    try:
        rig = _bake(run_walker, tmp_path, source)
        curve = drawn(bpy.data.objects["NURBS Route"])
        frames, _ = scenes.keyed_frames(rig)
        hips = np.array([scenes.hip_centre(rig, f) for f in frames[:: max(1, len(frames) // 40)]])
        hips[:, 2] = 0.0
        assert distance_to(hips, curve).max() < 0.08  # sway included, on the drawn curve
    finally:
        blender_setup.reset_scene()


def test_a_slope_too_steep_is_refused_as_a_slope_in_one_line(run_walker, tmp_path):
    blender_setup.reset_scene()
    scenes.floor()
    scenes.ramp(40.0, 2.0, 2.0)
    _rig(scenes.route([(0, 0, 0), (7, 0, 0)]))
    source = _save(tmp_path)
    before = sha256(source)
    refused = run_walker("bake", source.name, "--output", "out.blend", cwd=tmp_path)
    assert refused.returncode == 1
    line = error_line(refused)
    said = re.match(
        r"walker: A: the ground rises at (\d+)°, steeper than the 30° a walker can climb.* at \(([\d.]+), ",
        line,
    )
    assert said and 38 <= int(said[1]) <= 42 and 1.5 < float(said[2]) < 2.6, line
    assert sha256(source) == before and not (tmp_path / "out.blend").exists()
