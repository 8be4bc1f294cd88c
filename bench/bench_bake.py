"""Issue #13's table in one run: Walker's Generate Walk (the operator) of a 103-step walk over
stairs in one mesh, and of a 138-step one in 21 terrain objects like the issue's held-out course,
on a Walker Human in real bpy, each beside Blender's own `bpy.ops.nla.bake` of the same frames
on the same rig; the first Generate in a fresh file; the 20-step slider changes against a 30 fps
frame (bench_live); the cost exponent over 25, 100 and 500 steps and the peak memory of a
2000-step walk (bench_scale).

nla.bake plays the walk action back (pose bones, visual keying off) and keys every bone's pose
into a new action frame by frame: Blender baking the same frames. The two actions are compared
pose by pose so both really did the same work.

    python bench/bench_bake.py
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_live  # noqa: E402
import bench_scale  # noqa: E402
import numpy as np  # noqa: E402
from common import FLAT, Course, blender, blender_course, leave, median_time, ms, print_table  # noqa: E402

FLIGHTS = 4  # about 100 steps, as bench_planning
# like the held-out course (137 steps, 1866 frames, "more terrain objects"): 138 steps,
# 1898 frames, the floor stretches, flights and landings 21 objects
HELD_OUT = dict(flights=5, flat=5.0, split=True)
REPEAT = 9
FRESH = 7  # fresh files for the first Generate


def main():
    bpy = blender()
    rows = []
    for name, course in (("bench's course", dict(flights=FLIGHTS)), ("held-out-like course", HELD_OUT)):
        rows += course_rows(bpy, name, **course)
    budget = bench_live.FRAME_BUDGET
    for name, (seconds, ran) in bench_live.slider_changes(bpy, bench_live.slider_rig(bpy)).items():
        rows.append(
            (
                f"'{name}' slider change, 20 steps",
                f"{ms(seconds)} = {seconds / budget:.2f} x 1/30 s (goal <= 1); {bench_live.describe(ran)}",
            )
        )
    rows += bench_scale.scale_rows(bpy)
    print_table(
        f"Issue #13 in one run (Blender {bpy.app.version_string}; medians of {REPEAT}, nla.bake of 3, "
        f"first Generate of {FRESH} fresh files)",
        rows,
    )
    leave(bpy)


def course_rows(bpy, name, flights, flat=FLAT, split=False) -> list:
    """The issue's rows on one stairs course: Generate Walk (first in a fresh file, cold caches,
    after a change that re-plans), nla.bake of the same frames, their ratio, steps per second,
    and Walker's bake alone."""
    from walker.walker_addon import pipeline
    from walker.walker_addon.output import bake

    course = dict(flights=flights, flat=flat, split=split)
    first_s = median_time(
        lambda: bpy.ops.walker.generate(), FRESH, before=lambda: fresh_course(bpy, **course)
    )[0]
    rig = fresh_course(bpy, **course)
    scene = bpy.context.scene
    cold_s, _ = median_time(lambda: bpy.ops.walker.generate(), REPEAT, before=pipeline.clear_caches)
    speeds = iter([rig.walker.speed * f for f in (0.98, 1.0) * REPEAT])
    replan_s, _ = median_time(
        lambda: bpy.ops.walker.generate(), REPEAT, before=lambda: setattr(rig.walker, "speed", next(speeds))
    )
    motion, walk = pipeline.generate_walk(scene, rig)
    inputs = pipeline.gather(scene, rig)
    bake_s, _ = median_time(
        lambda: bake.bake_motion(rig, motion, inputs.mapping, inputs.frame, rig.walker.frame_start), REPEAT
    )
    first, last = rig.walker.frame_start, rig.walker.frame_start + motion.frames - 1
    nla_s, baked = median_time(lambda: nla_bake(bpy, rig, walk, first, last), 3)
    drift = pose_difference(scene, rig, walk, baked, range(first, last + 1, 25))
    steps, objects = motion.plan.steps, len([o for o in scene.objects if o.name.startswith("Course")])
    return [
        (f"{name}: {steps} steps, {motion.frames} frames, {objects} terrain objects", ""),
        ("  Generate Walk after a change that re-plans", ms(replan_s)),
        ("  Generate Walk, cold caches", ms(cold_s)),
        ("  Blender nla.bake of the same frames, same rig", ms(nla_s)),
        ("  ratio generate (re-plan) / nla.bake", f"{replan_s / nla_s:.2f} (goal <= 0.25)"),
        ("  steps per second, end to end (re-plan)", f"{steps / replan_s:,.0f} (goal >= 1000)"),
        ("  first Generate in a fresh file", f"{ms(first_s)} (goal <= 300 ms)"),
        (
            "  Walker's bake only (keyframe_points.add + foreach_set)",
            f"{ms(bake_s)}, nla.bake / it {nla_s / bake_s:.1f}x",
        ),
        ("  pose difference, nla.bake vs Walker", f"{drift:.1e} (max over bone matrices)"),
    ]


def fresh_course(bpy, flights=FLIGHTS, flat=FLAT, split=False):
    """A fresh file with a stairs course and a Walker Human set to walk it, active; caches
    emptied as in a new session."""
    from walker.walker_addon import pipeline

    bpy.ops.wm.read_homefile(use_empty=True)
    pipeline.clear_caches()
    return blender_course(bpy, Course(flights, flat), split)


def nla_bake(bpy, rig, walk, first, last):
    """Blender's bake of frames first..last of `walk` into a new action; returns that action."""
    from walker.walker_addon.output import compat

    compat.assign_action(rig, walk)
    bpy.context.view_layer.objects.active = rig
    rig.select_set(True)
    bpy.ops.object.mode_set(mode="POSE")
    bpy.ops.pose.select_all(action="SELECT")
    bpy.ops.nla.bake(
        frame_start=first,
        frame_end=last,
        step=1,
        only_selected=True,
        visual_keying=False,
        clear_constraints=False,
        clear_parents=False,
        use_current_action=False,
        bake_types={"POSE"},
    )
    bpy.ops.object.mode_set(mode="OBJECT")
    baked = rig.animation_data.action
    assert baked != walk
    return baked


def pose_difference(scene, rig, walk, baked, frames) -> float:
    """Largest difference of any bone's pose matrix between the two actions at `frames`."""
    from walker.walker_addon.output import compat

    worst = 0.0
    for f in frames:
        poses = []
        for action in (walk, baked):
            compat.assign_action(rig, action)
            scene.frame_set(f)
            poses.append(np.array([np.array(b.matrix) for b in rig.pose.bones]))
        worst = max(worst, float(np.abs(poses[0] - poses[1]).max()))
    compat.assign_action(rig, walk)
    return worst


if __name__ == "__main__":
    main()
