"""Where a generate's time goes: cProfile over Generate Walk through the operator (a re-plan on
bench's 103-step stairs course, and the first Generate in a fresh file) and over each 20-step
slider change of bench_live, printing each one's costliest Walker functions (own time and with
what they call, per run). Issue #13 asks for these before and after.

    python bench/profile_generate.py [--top 12]
"""

import argparse
import cProfile
import pstats
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_live  # noqa: E402
from bench_bake import FLIGHTS, fresh_course  # noqa: E402
from common import Course, blender, blender_course, leave  # noqa: E402

RUNS = 5
ROOT = str(Path(__file__).resolve().parent.parent)  # the repository: Walker's own functions
# calls that only pass the work on (the operator, the pipeline, the engine's stage loop)
PASSING = {
    "__call__",
    "execute",
    "run",
    "generate_walk",
    "walk_motion",
    "direct",
    "synthesize",
    "_run",
    "<lambda>",
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--top", type=int, default=12, help="functions per profile")
    args = parser.parse_args()
    bpy = blender()
    from walker.walker_addon import pipeline

    rig = blender_course(bpy, Course(FLIGHTS))
    bpy.ops.walker.generate()
    speeds = iter([rig.walker.speed * f for f in (0.98, 1.0) * RUNS])
    replan = profile(bpy.ops.walker.generate, lambda: setattr(rig.walker, "speed", next(speeds)))
    report("re-plan (speed changed), 103 steps", replan, args.top)
    report(
        "first Generate in a fresh file",
        profile(bpy.ops.walker.generate, lambda: fresh_course(bpy)),
        args.top,
    )
    rig = bench_live.slider_rig(bpy)
    for name in bench_live.SLIDERS:
        values = iter([getattr(rig.walker, name) * f for f in (0.6, 1.0) * RUNS])
        change = profile(
            lambda: pipeline.generate_walk(bpy.context.scene, rig),
            lambda n=name, v=values: setattr(rig.walker, n, next(v)),
        )
        report(f"'{name}' slider change, 20 steps", change, args.top)
    leave(bpy)


def profile(fn, before) -> pstats.Stats:
    """cProfile of RUNS calls of fn, `before()` untimed ahead of each."""
    pr = cProfile.Profile()
    for _ in range(RUNS):
        before()
        pr.enable()
        fn()
        pr.disable()
    return pstats.Stats(pr)


def report(title: str, stats: pstats.Stats, top: int):
    """The `top` Walker functions by time with what they call, then by their own time (ms per run)."""
    rows = [(key, value) for key, value in stats.stats.items() if key[0].startswith(ROOT)]
    total = max(value[3] for _, value in rows) / RUNS
    rows = [(key, value) for key, value in rows if key[2] not in PASSING and "/.venv" not in key[0]]
    print(f"\n{title}: {total * 1e3:.0f} ms per run under the profiler")
    for label, index in (("with callees", 3), ("own time", 2)):
        print(f"  {label}:")
        for (path, line, name), value in sorted(rows, key=lambda r: -r[1][index])[:top]:
            where = path[len(ROOT) + 1 :]
            print(f"    {value[index] / RUNS * 1e3:7.1f} ms  {name} ({where}:{line})")


if __name__ == "__main__":
    main()
