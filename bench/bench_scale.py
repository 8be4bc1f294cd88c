"""How Generate Walk's cost grows with the route: generate + bake (cold caches) of straight walks
of about 25, 100 and 500 steps over a floor mesh in real bpy, the exponent of time against steps
fitted over them (1.0 is linear), and the peak memory (tracemalloc) of a 2000-step walk.

    python bench/bench_scale.py
"""

import sys
import tracemalloc
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np  # noqa: E402
from common import Course, blender, blender_course, leave, median_time, ms, print_table  # noqa: E402

STEP = 0.74  # m per step at the default speed (eq. 1)
STEPS = (25, 100, 500)
LONG = 2000
REPEAT = 3


def main():
    bpy = blender()
    rows = scale_rows(bpy)
    print_table(f"Generate + bake against route length, flat floor (median of {REPEAT})", rows)
    leave(bpy)


def scale_rows(bpy) -> list:
    """Rows: each of STEPS' generate + bake, the exponent over them and the LONG walk's peak."""
    from walker.walker_addon import pipeline

    rows, steps, seconds = [], [], []
    for n in STEPS:
        rig = _walk(bpy, n)
        s, (motion, _) = median_time(
            lambda r=rig: pipeline.generate_walk(bpy.context.scene, r), REPEAT, before=pipeline.clear_caches
        )
        steps.append(motion.plan.steps)
        seconds.append(s)
        rows.append((f"{motion.plan.steps} steps", f"{ms(s)} ({motion.plan.steps / s:,.0f} steps/s)"))
    slope = np.polyfit(np.log(steps), np.log(seconds), 1)[0]
    rows.append((f"exponent of time against steps ({steps[0]} -> {steps[-1]})", f"{slope:.2f} (goal <= 1.1)"))
    rig = _walk(bpy, LONG)
    pipeline.clear_caches()
    tracemalloc.start()
    motion, _ = pipeline.generate_walk(bpy.context.scene, rig)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    rows.append((f"peak memory, {motion.plan.steps} steps (tracemalloc)", f"{peak / 2**20:,.0f} MiB"))
    return rows


def _walk(bpy, steps: int):
    """A fresh scene with a floor and a straight route of about `steps` steps; the armature."""
    bpy.ops.wm.read_homefile(use_empty=True)
    return blender_course(bpy, Course(0, flat=steps * STEP))


if __name__ == "__main__":
    main()
