"""Latency of one style-slider change on a 20-step walk over a floor (re-synthesis and bake
through pipeline.generate_walk, as the live update runs it) beside a full first generate, in real
bpy, with what the pipeline's caches re-used.

    python bench/bench_live.py
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import Course, blender, blender_course, leave, median_time, ms, print_table  # noqa: E402

ROUTE = 14.0  # m of floor: 20 steps at 1.33 m/s
# an upper-body slider, a swing slider (stance feet and pelvis kept), one the whole lower body
# feels, and the speed (a re-plan over the kept terrain survey)
SLIDERS = ("arm_swing", "clearance", "knee_stance", "speed")
REPEAT = 9
FRAME_BUDGET = 1 / 30


def main():
    bpy = blender()
    from walker.walker_addon import pipeline
    from walker.walker_addon.output import bake

    rig = blender_course(bpy, Course(0, flat=ROUTE))
    scene = bpy.context.scene
    first_s, (motion, _) = median_time(
        lambda: pipeline.generate_walk(scene, rig), REPEAT, before=pipeline.clear_caches
    )
    inputs = pipeline.gather(scene, rig)
    bake_s, _ = median_time(
        lambda: bake.bake_motion(rig, motion, inputs.mapping, inputs.frame, rig.walker.frame_start), REPEAT
    )
    rows = [
        (
            f"first generate + bake ({motion.plan.steps} steps, {motion.frames} frames)",
            f"{ms(first_s)} ({first_s / FRAME_BUDGET:.1f} frames at 30 fps)",
        ),
        ("  of which the bake alone", ms(bake_s)),
    ]
    for name, (seconds, ran) in slider_changes(bpy, rig).items():
        rows.append(
            (
                f"'{name}' change: re-synthesis + bake",
                f"{ms(seconds)} "
                f"({seconds / FRAME_BUDGET:.2f} of a 30 fps frame, {first_s / seconds:.1f}x "
                "faster than the first)",
            )
        )
        rows.append((f"  ran again over {REPEAT} changes", describe(ran)))
    print_table(f"Live slider change on a {ROUTE:.0f} m walk (median of {REPEAT})", rows)
    leave(bpy)


def slider_rig(bpy):
    """A fresh scene with the 20-step walk of the slider measurements, generated once."""
    from walker.walker_addon import pipeline

    bpy.ops.wm.read_homefile(use_empty=True)
    rig = blender_course(bpy, Course(0, flat=ROUTE))
    pipeline.generate_walk(bpy.context.scene, rig)
    return rig


def slider_changes(bpy, rig) -> dict:
    """{slider: (median seconds of a change's re-synthesis + bake, {adapter or stage: runs})}
    over REPEAT changes of each of SLIDERS, as the live update makes them."""
    from walker.walker_addon import pipeline

    scene, settings, out = bpy.context.scene, rig.walker, {}
    for name in SLIDERS:
        before = counts(pipeline.cache_for(rig))
        values = iter([getattr(settings, name) * f for f in (0.6, 1.0) * REPEAT])

        def change(name=name, values=values):
            setattr(settings, name, next(values))

        seconds, _ = median_time(lambda: pipeline.generate_walk(scene, rig), REPEAT, before=change)
        out[name] = seconds, {k: v - before[k] for k, v in counts(pipeline.cache_for(rig)).items()}
    return out


def counts(cache) -> dict:
    """How often each adapter (route, terrain, rig) and engine stage has really run."""
    return {**{f"adapt {k}": v for k, v in cache.stats.items()}, **cache.engine.stats}


def describe(ran: dict) -> str:
    """What ran again and what was re-used."""
    kept = [
        k
        for k in ("adapt route", "adapt terrain", "adapt rig", "plan", "support", "swing")
        if ran.get(k) == 0
    ]
    done = ", ".join(f"{k} {v}" for k, v in ran.items() if v)
    return f"{done}; re-used: " + (", ".join(kept) if kept else "nothing")


if __name__ == "__main__":
    main()
