"""Footprint planning of a 100-step route over stairs, engine only: on the analytic stairs, on a
MeshTerrain built from the same course's triangles, and on the course built as a modeller builds
stairs (every step a closed box standing on a floor); the terrain survey (a first plan) apart from
a re-plan over the kept survey (a speed change); plus the whole synthesis for scale.

    python bench/bench_planning.py
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np  # noqa: E402
from common import TREAD, TREADS, WIDTH, Course, median_time, ms, print_table  # noqa: E402

from walker.solvers import (  # noqa: E402
    Engine,
    MeshTerrain,
    RigGeometry,
    WalkRequest,
    gait_for,
    plan_footprints,
)

FLIGHTS = 4  # 4 × (floor, 8 up, landing, 8 down): about 100 steps
REPEAT = 7


def main():
    course = Course(FLIGHTS)
    path, rig = course.route(), RigGeometry.walker_human(1.75)
    build_s, mesh = median_time(lambda: MeshTerrain(course.triangles()), REPEAT)
    rows, plans = [("MeshTerrain build", f"{ms(build_s)} ({len(mesh.normals)} triangles)")], []
    for name, terrain in (("analytic stairs", course), ("MeshTerrain", mesh)):
        request = WalkRequest(path, terrain, rig)
        gait = gait_for(request.settings, rig)
        seconds, plan = median_time(lambda t=terrain, g=gait: plan_footprints(path, t, g, rig), REPEAT)
        assert not plan.problems, plan.problems[0].message
        plans.append(plan)
        rows.append(
            (
                f"plan, {name}",
                f"{ms(seconds)} per plan, {plan.steps / seconds:,.0f} steps/s ({plan.steps} steps)",
            )
        )
        seconds, motion = median_time(lambda r=request: Engine().synthesize(r), 3)
        rows.append(
            (
                f"synthesis (plan + motion), {name}",
                f"{ms(seconds)}, {plan.steps / seconds:,.0f} steps/s ({motion.frames} frames)",
            )
        )
    same = len(plans[0]) == len(plans[1])
    gap = abs(plans[0].position - plans[1].position).max() * 1e3 if same else float("nan")
    rows.append(
        ("analytic vs mesh footprints", f"{len(plans[0])} vs {len(plans[1])}, max {gap:.2f} mm apart")
    )
    rows += survey_rows(course, path, rig)
    print_table(
        f"Planning {plan.steps} steps over {2 * FLIGHTS} flights of stairs "
        f"({course.length:.1f} m; median of {REPEAT}; the paper: 3.75 steps/s)",
        rows,
    )


def survey_rows(course, path, rig):
    """A first plan (terrain built as the add-on builds it, then surveyed) and a re-plan over
    its survey, on the course as one mesh of treads and as closed boxes on a floor."""
    bounds = (path.xy.min(axis=0) - 3.0, path.xy.max(axis=0) + 3.0)  # scene/terrain.py's corridor
    rows = []
    for name, tris in (("treads", course.triangles()), ("closed boxes", boxes_triangles(course))):

        def first(t=tris):
            terrain = MeshTerrain(t, bounds=bounds, headroom=rig.height, level=0.0)
            return plan_footprints(
                path, terrain, gait_for(WalkRequest(path, terrain, rig).settings, rig), rig
            )

        first_s, plan = median_time(first, REPEAT)
        replan_s, _ = median_time(
            lambda p=plan: plan_footprints(path, p.survey.terrain, p.gait, rig, survey=p.survey), REPEAT
        )
        rows.append(
            (
                f"{name}: build + survey + plan / re-plan",
                f"{ms(first_s)} / {ms(replan_s)} ({len(tris)} triangles, {plan.steps} steps)",
            )
        )
    return rows


def boxes_triangles(course) -> np.ndarray:
    """(M, 3, 3) the course as a modeller builds stairs: a floor plane and, for every tread and
    landing above it, a closed box (top, bottom and sides) from the floor up to it."""
    edges = sorted({p.start[0] + k * TREAD for p in course.parts for k in range(TREADS)})
    end = course.length + 2.0
    tris = [
        [(-2.0, -3.0, 0.0), (end, -3.0, 0.0), (end, 3.0, 0.0)],
        [(-2.0, -3.0, 0.0), (end, 3.0, 0.0), (-2.0, 3.0, 0.0)],
    ]
    faces = [(0, 2, 6, 4), (1, 5, 7, 3), (0, 4, 5, 1), (2, 3, 7, 6), (0, 1, 3, 2), (4, 6, 7, 5)]
    for xa, xb in zip(edges, edges[1:]):
        z = float(course.height(np.array([0.5 * (xa + xb), 0.0])))
        if z > 1e-9:
            v = [(x, y, h) for x in (xa, xb) for y in (-WIDTH / 2, WIDTH / 2) for h in (0.0, z)]
            tris += [[v[a], v[b], v[c]] for a, b, c, _ in faces] + [
                [v[a], v[c], v[d]] for a, _, c, d in faces
            ]
    return np.array(tris)


if __name__ == "__main__":
    main()
