"""What the benchmarks share: the stairs course (analytic, as triangles and as a Blender scene),
median timing and the printed table."""

from __future__ import annotations

import os
import shlex
import statistics
import sys
import tempfile
import time

import numpy as np

from walker.solvers.world.path import Path
from walker.solvers.world.terrain import Stairs, Terrain

RISE, TREAD, TREADS = 0.17, 0.28, 8  # every flight: 8 risers of 0.17 m, 0.28 m treads
FLAT, LANDING, WIDTH = 4.0, 2.0, 1.6  # m of floor before each flight up, landing, stair width


class Course(Terrain):
    """Floor with `flights` flights of stairs up and down along +X, `flat` m of floor before each
    flight up and after the last: the sum of the engine's analytic up and down `Stairs`."""

    def __init__(self, flights: int, flat: float = FLAT):
        self.parts, x = [], flat
        for _ in range(flights):
            down = x + (TREADS - 1) * TREAD + LANDING
            self.parts += [
                Stairs(RISE, TREAD, TREADS, start=(x, 0.0)),
                Stairs(-RISE, TREAD, TREADS, start=(down, 0.0)),
            ]
            x = down + (TREADS - 1) * TREAD + flat
        self.length = x  # the route's end

    def height(self, xy):
        return sum((part.height(xy) for part in self.parts), np.zeros(np.shape(xy)[:-1]))

    def triangles(self) -> np.ndarray:
        """(M, 3, 3) treads, landings and floor as a mesh 1.6 m wide (risers are not ground)."""
        edges = sorted({p.start[0] + k * TREAD for p in self.parts for k in range(TREADS)})
        xs = [-2.0, *edges, self.length + 2.0]
        y0, y1 = -WIDTH / 2, WIDTH / 2
        tris = []
        for xa, xb in zip(xs, xs[1:]):
            z = float(self.height(np.array([0.5 * (xa + xb), 0.0])))
            tris += [[(xa, y0, z), (xb, y0, z), (xb, y1, z)], [(xa, y0, z), (xb, y1, z), (xa, y1, z)]]
        return np.array(tris)

    def pieces(self) -> list:
        """triangles() as the separate objects a set-dresser would make: each stretch of floor,
        each flight up, each landing and each flight down its own (M_i, 3, 3) triangles."""
        tris = self.triangles()
        ends = sorted({x for p in self.parts for x in (p.start[0], p.start[0] + (TREADS - 1) * TREAD)})
        piece = np.searchsorted(ends, tris[:, :, 0].mean(axis=1))
        return [tris[piece == i] for i in np.unique(piece)]

    def route(self) -> Path:
        return Path(np.array([[0.0, 0.0, 0.0], [self.length, 0.0, 0.0]]))


def median_time(fn, repeat: int = 5, before=None):
    """(median seconds of `fn()` over `repeat` runs, its last result); `before()` runs untimed
    ahead of each run."""
    times, result = [], None
    for _ in range(repeat):
        if before is not None:
            before()
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def ms(seconds: float) -> str:
    return f"{seconds * 1e3:.1f} ms"


def print_table(title: str, rows):
    """A titled two-column table, then the command that produced it."""
    width = max(len(label) for label, _ in rows)
    print(f"\n{title}")
    for label, value in rows:
        print(f"  {label:<{width}}  {value}")
    print(f"  ({' '.join(shlex.quote(a) for a in [sys.executable, *sys.argv])})")


def print_columns(title: str, rows):
    """A titled table of columns (the first row the header), then the command that produced it."""
    widths = [max(len(str(r[i])) for r in rows) for i in range(len(rows[0]))]
    print(f"\n{title}")
    for r in rows:
        print("  " + "  ".join(f"{str(c):>{w}}" for c, w in zip(r, widths)))
    print(f"  ({' '.join(shlex.quote(a) for a in [sys.executable, *sys.argv])})")


def blender():
    """bpy with Walker registered as the extension would be, in a throw-away user folder."""
    os.environ["BLENDER_USER_RESOURCES"] = tempfile.mkdtemp(prefix="walker-bench-")
    import bpy

    import walker

    walker.register()
    bpy.ops.wm.read_homefile(use_empty=True)
    return bpy


def blender_course(bpy, course: Course, split: bool = False):
    """The course as a mesh (or, `split`, as one object per piece of it: Course.pieces), a
    straight route along it and a Walker Human set to walk it; returns the armature."""
    for tris in course.pieces() if split else [course.triangles()]:
        mesh = bpy.data.meshes.new("Course")
        mesh.from_pydata(tris.reshape(-1, 3).tolist(), [], np.arange(len(tris) * 3).reshape(-1, 3).tolist())
        bpy.context.scene.collection.objects.link(bpy.data.objects.new("Course", mesh))
    end = course.length
    curve = bpy.data.curves.new("Route", "CURVE")
    spline = curve.splines.new("POLY")
    spline.points.add(1)
    spline.points[0].co, spline.points[1].co = (0, 0, 0, 1), (end, 0, 0, 1)
    route = bpy.data.objects.new("Route", curve)
    bpy.context.scene.collection.objects.link(route)
    bpy.context.scene.cursor.location = (0, 0, 0)
    bpy.ops.walker.add_rig(height=1.75)
    rig = bpy.context.active_object
    rig.walker.path = route
    return rig


def leave(bpy):
    """Exit now where the bpy module would crash on its way out (walker_addon.compat)."""
    from walker.walker_addon.output.compat import leave_bpy_module

    leave_bpy_module(0)
