"""Property-based (hypothesis): over random routes (straight or turning), terrains (flat, a box,
a ramp, stairs up or down), speeds 0.3-2.5 m/s and random style and step sliders, every case is
either a walk that passes the pre-bake self-check (no sole point more than 2 mm below the
terrain, no sole sliding over 1 mm, no one-frame jump over half a metre, no joint apart or bent
out of range, no feet through each other) with its planted heels
and balls still (drift ≤ 1 mm) and no sole sliding while it touches (DESIGN.md's slip ≤ 1 mm,
`metrics.slip`), or one clear error — a located one where the terrain is to blame.
Deterministic (derandomized), so CI sees the same cases every run; failing examples found along
the way stay as @example regressions."""

import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from rigs import RIGS

from walker.presets.loader import parameters
from walker.solvers import Engine, UnwalkableError, WalkerError, WalkRequest, WalkSettings
from walker.solvers.quality import checks
from walker.solvers.quality.metrics import planted_drift, slip
from walker.solvers.world.path import Path
from walker.solvers.world.terrain import Box, Flat, Ramp, Stairs, Union

STYLE = [n for n, p in parameters().items() if p.preset and p.group in ("middle", "low")]


def route(length, turn_deg):
    """A straight lead of 2 m, then an arc turning by `turn_deg` over the rest of `length`."""
    lead = np.stack([np.linspace(0, 2, 20), np.zeros(20), np.zeros(20)], 1)
    rest, turn = length - 2.0, np.radians(turn_deg)
    if abs(turn) < 1e-3:
        tail = np.stack([np.linspace(2, length, 40), np.zeros(40), np.zeros(40)], 1)
    else:
        r = rest / abs(turn)
        a = np.linspace(0, abs(turn), 60)
        tail = np.stack([2 + r * np.sin(a), np.sign(turn) * r * (1 - np.cos(a)), 0 * a], 1)
    return Path(np.concatenate([lead, tail[1:]]))


def terrain(kind, size):
    if kind == "box":
        return Union(Flat(), Box((3.0, 0.0), (0.3, 1.5), 0.05 + 0.25 * size))
    if kind == "ramp":
        return Ramp(12.0 * size, start=(2.5, 0.0), length=4.0)
    if kind == "stairs_up":
        return Stairs(0.12 + 0.08 * size, 0.28, 6, start=(2.5, 0.0))
    if kind == "stairs_down":
        return Stairs(-(0.12 + 0.08 * size), 0.28, 6, start=(2.5, 0.0), base=6 * (0.12 + 0.08 * size))
    return Flat()


def _slider(name):
    p = parameters()[name]
    return st.floats(p.min, p.max, allow_nan=False)


cases = st.fixed_dictionaries(
    {
        "length": st.floats(4.0, 9.0),
        "turn": st.sampled_from([0.0, 0.0, 30.0, -60.0, 90.0, -120.0]),
        "terrain": st.sampled_from(["flat", "box", "ramp", "stairs_up", "stairs_down"]),
        "size": st.floats(0.0, 1.0),
        "speed": st.floats(0.3, 2.5),
        "sliders": st.fixed_dictionaries(
            {},
            optional={
                **{n: _slider(n) for n in STYLE},
                "step_width": _slider("step_width"),
                "toe_out": _slider("toe_out"),
                "double_support": _slider("double_support"),
            },
        ),
    }
)


@settings(
    max_examples=60,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(cases)
@example({"length": 6.0, "turn": 0.0, "terrain": "box", "size": 0.4, "speed": 2.2, "sliders": {}})
@example({"length": 6.0, "turn": 90.0, "terrain": "flat", "size": 0.0, "speed": 1.33, "sliders": {}})
# found by a wider run: a swing foot skimming the floor (Clearance 3 mm, Swing Knee 20°) slid 30 mm
# over its first step and baked; the self-check now refuses it for its slip
@example(
    {
        "length": 8.0,
        "turn": -60.0,
        "terrain": "stairs_up",
        "size": 0.66,
        "speed": 0.93,
        "sliders": {"swing_knee": 20.0, "knee_stance": 9.8, "pelvic_rotation": 13.9, "clearance": 0.003},
    }
)
# and, up a ramp with Double Support 0.08 (then its least) and Swing Knee 20°, an ankle bent to
# -113° (the toes pointing back past the shin, 9 cm off the ramp) that baked; now refused
# (checks.bending), and Double Support starts at 0.1; here at its new least
@example(
    {
        "length": 4.0,
        "turn": 30.0,
        "terrain": "ramp",
        "size": 0.84,
        "speed": 1.48,
        "sliders": {"double_support": 0.1, "swing_knee": 20.0},
    }
)
def test_every_walk_is_sound_or_a_clear_error(rig, case):
    path, ground = route(case["length"], case["turn"]), terrain(case["terrain"], case["size"])
    try:
        request = WalkRequest(path, ground, rig, WalkSettings(speed=case["speed"], **case["sliders"]))
        motion = Engine().synthesize(request)
        checks.check_walk(motion, ground)
    except UnwalkableError as err:
        message = str(err)
        assert "\n" not in message and "at (" in message, message  # one line, located
        return
    except WalkerError as err:
        assert "\n" not in str(err) and str(err), err  # a setting out of range: one clear line
        return
    assert np.isfinite(motion.transforms).all()
    assert planted_drift(motion.transforms, rig, motion.plan, motion.times) <= 0.001
    worst = max(float(c.max(initial=0.0)) for c in slip(motion.transforms, rig, ground).values())
    assert worst <= 0.001, f"a sole slid {worst * 1000:.2f} mm while it touched"  # DESIGN.md's slip
    assert checks.stretching(motion) is None and checks.bending(motion) is None  # joints whole


def test_lifting_off_before_stairs_slides_at_most_1_mm():
    """Found by the suite above with other seeds: the stylised rig at 2.44 m/s lifting off just
    before stairs up (rise 0.12 m) slid its ball and toe tip 2.6 mm (its free swing pose moved
    the ball 15 mm back in the first frame after lift-off, past the 1 cm hold) and baked
    silently. The swing now holds the lifted-off ball up to swing.PIN_NEAR_LIFT (2 cm): the walk is
    sound (the self-check, slip included, passes) and slides at most 1 mm."""
    rig = RIGS["stylised"]()
    path, ground = route(5.0, 0.0), terrain("stairs_up", 0.0)
    motion = Engine().synthesize(WalkRequest(path, ground, rig, WalkSettings(speed=2.4375)))
    checks.check_walk(motion, ground, first_frame=1)
    worst = max(float(c.max(initial=0.0)) for c in slip(motion.transforms, rig, ground).values())
    assert worst <= 0.001, f"a sole slid {worst * 1000:.2f} mm while it touched"
