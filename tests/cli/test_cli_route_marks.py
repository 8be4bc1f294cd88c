"""`walker bake` walks the route marks and sharp corners saved in the .blend: a file built with
bpy in a subprocess (a floor, a rig on a route that doubles back, a 2 s stop on the way out),
baked by `python -m walker bake`, reopened and measured."""

import re
import sys
from pathlib import Path

import blender_setup
import bpy
import numpy as np
from cli_checks import build_blend

BLENDER_TESTS = str(Path(__file__).parents[1] / "blender")
if BLENDER_TESTS not in sys.path:
    sys.path.append(BLENDER_TESTS)
import scenes  # noqa: E402

BUILD = """
import os, sys
sys.path.insert(0, {scenes_dir!r})
import bpy
import walker
walker.register()
import scenes
bpy.ops.wm.read_homefile(use_empty=True)
scenes.floor(size=30.0)
route = scenes.route([(0, 0, 0), (5, 0, 0), (1, 0, 0)], name="Route")
for bp in route.data.splines[0].bezier_points:
    bp.handle_left_type = bp.handle_right_type = "VECTOR"
rig = scenes.walker_human()
rig.name = "A"
rig.walker.path = route
if {stop!r}:
    mark = rig.walker.marks.add()
    mark.kind, mark.distance, mark.duration = "STOP", 2.5, 2.0
bpy.ops.wm.save_as_mainfile(filepath={target!r})
sys.stdout.flush()
os._exit(0)  # bpy 4.x crashes in its exit destructors once Walker registered classes
"""


def _build(target, stop, user):
    script = BUILD.format(scenes_dir=BLENDER_TESTS, stop=stop, target=str(target))
    build_blend(script, target, user)


def _bake(run_walker, tmp_path, stop):
    source = tmp_path / f"{'stop' if stop else 'plain'}.blend"
    _build(source, stop, tmp_path / "user")
    result = run_walker("bake", source.name, "--output", "out.blend", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    return int(re.search(r"^walker: A: baked frames 1-(\d+)$", result.stdout, re.M).group(1))


def test_bake_walks_the_marks_and_the_cusp_saved_in_the_file(run_walker, tmp_path):
    plain = _bake(run_walker, tmp_path, stop=False)
    frames = _bake(run_walker, tmp_path, stop=True)
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "out.blend"), load_ui=False)
    try:
        rig = bpy.data.objects["A"]
        keyed = scenes.keyed_frames(rig)[0]
        assert keyed == list(range(1, frames + 1))
        hips = np.array([scenes.hip_centre(rig, f) for f in range(1, frames + 1)])
        assert np.linalg.norm(hips[-1, :2] - [1.0, 0.0]) < 0.1  # back where the route ends
        assert hips[:, 0].max() > 4.8  # after turning on the spot at its far end
        still = np.linalg.norm(np.diff(hips, axis=0), axis=1) < 5e-5
        assert still.sum() >= 2.0 * 24 - 1  # the stop, read from the file
        assert frames - plain >= 2.0 * 24  # the stop's 2 s are walked on top of the same route
    finally:
        blender_setup.reset_scene()
