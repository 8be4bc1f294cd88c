"""`walker bake` on interiors (issue #14), as tests/blender/scene/test_interiors.py checks the
operator: a ceiling slab over the route is walked under, on the floor; a wall of one vertical
plane is one located error line with nothing written; a floor plane 20 km wide bakes."""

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


def _mesh(name, verts, faces, scale=(1.0, 1.0, 1.0)):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    obj = bpy.data.objects.new(name, mesh)
    obj.scale = scale
    bpy.context.scene.collection.objects.link(obj)
    return obj


def _saved(tmp_path, build, floor=True):
    """interior.blend: `build()`'s meshes (over a floor), Walker Human "A" on a 6 m route."""
    blender_setup.reset_scene()
    if floor:
        scenes.floor()
    build()
    rig = scenes.walker_human()
    rig.name = "A"
    rig.walker.path = scenes.route([(0, 0, 0), (3, 0, 0), (6, 0, 0)])
    source = tmp_path / "interior.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(source), copy=True)
    blender_setup.reset_scene()
    return source


def _baked_hips(path):
    """(frames, 3) world hip centres of the baked "A", every third keyed frame."""
    bpy.ops.wm.open_mainfile(filepath=str(path), load_ui=False)
    try:
        rig = bpy.data.objects["A"]
        frames = scenes.keyed_frames(rig)[0]
        assert len(frames) > 48
        return np.array([scenes.hip_centre(rig, f) for f in frames[::3]])
    finally:
        blender_setup.reset_scene()


def test_a_ceiling_over_the_route_is_walked_under_on_the_floor(run_walker, tmp_path):
    def ceiling():
        slab = scenes.box(3.0, 12.0, 6.0, 0.2, name="Ceiling")
        slab.location.z = 2.5

    source = _saved(tmp_path, ceiling)
    done = run_walker("bake", source.name, "--output", "out.blend", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    hips = _baked_hips(tmp_path / "out.blend")
    assert hips[:, 2].max() < 1.1  # on the floor (hips 0.93 m), not on the roof (3.6 m before)
    assert hips[:, 2].min() > 0.8 and hips[-1, 0] > 5.5


def test_a_wall_of_one_plane_is_one_located_line_and_nothing_written(run_walker, tmp_path):
    def wall():
        _mesh("Wall", [(3, -2, 0), (3, 2, 0), (3, 2, 2.5), (3, -2, 2.5)], [[0, 1, 2, 3]])

    source = _saved(tmp_path, wall)
    before = sha256(source)
    refused = run_walker("bake", source.name, "--output", "out.blend", cwd=tmp_path)
    assert refused.returncode != 0
    line = error_line(refused)
    # where the wall is: its height, and its place on the route
    located = r"walker: A: an obstacle 2\.50 m high .* at \((2\.9\d|3\.0\d), .*along the route"
    assert re.fullmatch(located, line), line
    assert sha256(source) == before and not (tmp_path / "out.blend").exists()


def test_a_20_km_floor_plane_bakes(run_walker, tmp_path):
    def plane():  # Blender's default plane scaled 10 000: 20 km wide
        _mesh("Plane", [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [[0, 1, 2, 3]], (1e4, 1e4, 1.0))

    source = _saved(tmp_path, plane, floor=False)
    done = run_walker("bake", source.name, "--output", "out.blend", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    hips = _baked_hips(tmp_path / "out.blend")
    assert abs(hips[0, 2] - 0.93) < 0.1 and hips[-1, 0] > 5.5


@pytest.mark.parametrize("z0", [2.0, 4.0], ids=["lintel", "bridge"])
def test_a_lintel_or_a_bridge_overhead_is_walked_under(run_walker, tmp_path, z0):
    def overhead():  # a slab 0.3 m thick across the route, 2 m up (a lintel) or 4 m (a bridge deck)
        slab = scenes.box(3.1, 0.6 if z0 < 3 else 2.2, 1.2 if z0 < 3 else 4.0, 0.3, name="Overhead")
        slab.location.z = z0

    source = _saved(tmp_path, overhead)
    done = run_walker("bake", source.name, "--output", "out.blend", cwd=tmp_path)
    assert done.returncode == 0, done.stderr  # it was refused as a 2-3 m obstacle
    hips = _baked_hips(tmp_path / "out.blend")
    assert 0.8 < hips[:, 2].min() and hips[:, 2].max() < 1.05 and hips[-1, 0] > 5.5


def test_a_low_board_across_the_route_is_stepped_over(run_walker, tmp_path):
    source = _saved(tmp_path, lambda: scenes.box(3.01, 0.02, 2.0, 0.1, name="Board"))  # 2 cm x 10 cm
    done = run_walker("bake", source.name, "--output", "out.blend", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "out.blend"), load_ui=False)
    try:
        rig = bpy.data.objects["A"]
        frames = scenes.keyed_frames(rig)[0]
        ends = [
            (f"{b}.{side}", end)
            for side in "LR"
            for b, end in (("foot", "head"), ("toe", "head"), ("toe", "tail"))
        ]
        tracks = []  # (frames, points, 3): ankle, ball and toe tip of both feet at every baked frame
        for f in frames:
            bpy.context.scene.frame_set(int(f))
            tracks.append([tuple(rig.matrix_world @ getattr(rig.pose.bones[b], end)) for b, end in ends])
        tracks = np.array(tracks)
        over = []  # each point's height where it passes over the board's middle (x = 3.01)
        for p in np.moveaxis(tracks, 1, 0):
            for i in np.nonzero((p[:-1, 0] < 3.01) & (p[1:, 0] >= 3.01))[0]:
                w = (3.01 - p[i, 0]) / (p[i + 1, 0] - p[i, 0])
                over.append((1 - w) * p[i, 2] + w * p[i + 1, 2])  # the chord: below a rising arc
        assert frames[-1] - frames[0] > 48 and len(over) == 6  # both feet crossed it once
        assert min(over) >= 0.1 - 0.002, f"a foot {1000 * (0.1 - min(over)):.0f} mm into the board"
    finally:
        blender_setup.reset_scene()


def test_a_nan_vertex_is_named_in_one_line_and_nothing_written(run_walker, tmp_path):
    def broken_floor():
        scenes.floor(name="Ground").data.vertices[0].co = (float("nan"), 0.0, 0.0)

    source = _saved(tmp_path, broken_floor, floor=False)
    refused = run_walker("bake", source.name, "--output", "out.blend", cwd=tmp_path)
    assert refused.returncode == 1
    line = error_line(refused)
    assert re.match(r"walker: A: .*'Ground' has 1 vertex.*NaN", line) and "no ground" not in line, line
    assert not (tmp_path / "out.blend").exists()
