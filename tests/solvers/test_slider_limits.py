"""Sliders that combine into something unwalkable are limited together, and every walk checks
itself: step length × cadence is held to the Speed slider's range, a derived cadence to the
Cadence slider's, Double Support to the range where the swing foot does not kick (at 0.001-0.02
it flew 0.6-1.5 m high and sank 54 mm into the floor), and the feet do not pass through each
other (narrow styles, sharp turns) because the planner widens the stance where they would."""

import tomllib
from pathlib import Path

import numpy as np
import pytest
from scenes import SCENES

from walker.solvers import Engine, WalkerError, WalkRequest, WalkSettings
from walker.solvers.high.gait import SPEED, gait_parameters
from walker.solvers.quality import checks
from walker.solvers.shared.skeleton import SEGMENT_INDEX

STYLES = Path(__file__).parents[2] / "presets" / "styles"


@pytest.fixture(scope="module")
def rigs():
    from rigs import RIGS

    return {name: make() for name, make in RIGS.items()}


def style(name) -> dict:
    return tomllib.loads((STYLES / f"{name}.toml").read_text())["values"]


@pytest.mark.parametrize(("length", "cadence"), [(1.2, 180.0), (0.4, 8.4)])
def test_step_length_and_cadence_together_stay_a_walking_speed(length, cadence):
    with pytest.raises(WalkerError, match=r"m/s, not a walking speed \(0.1 to 3 m/s\)"):
        gait_parameters(1.33, 1.75, step_length=length, step_frequency=cadence / 60)
    inside = gait_parameters(1.33, 1.75, step_length=0.7, step_frequency=2.0)
    assert SPEED.min <= inside.speed <= SPEED.max


def test_a_short_step_at_speed_is_refused_for_its_cadence():
    with pytest.raises(WalkerError, match=r"steps/min, faster than walking \(at most 180\)"):
        gait_parameters(3.0, 1.75, step_length=0.3)


@pytest.mark.parametrize("value", [0.001, 0.01, 0.02, 0.08, 0.45])
def test_double_support_outside_its_walkable_range_is_refused_in_one_line(value):
    with pytest.raises(WalkerError, match=rf"Double Support = {value:g} is outside 0.1..0.4"):
        WalkSettings(double_support=value)


@pytest.mark.parametrize("scene", ["flat", "stairs_up", "box"])
@pytest.mark.parametrize("value", [0.1, 0.4])
def test_double_support_at_its_limits_walks_without_a_kick(rigs, scene, value):
    path, terrain = SCENES[scene]
    motion = Engine().synthesize(
        WalkRequest(path, terrain, rigs["walker_human"], WalkSettings(double_support=value))
    )
    assert checks.violations(motion, terrain) == []


@pytest.mark.parametrize("scene", ["flat", "turn", "s_curve"])
@pytest.mark.parametrize("name", ["feminine", "normal", "tired"])
@pytest.mark.parametrize("rig_name", ["walker_human", "stylised"])
def test_feet_never_pass_through_each_other(rigs, rig_name, scene, name):
    """The Feminine preset's narrow steps clipped the feet in 28 of 166 frames, the final
    standing pose included; a 90° turn of 1 m radius clipped them by 10-40 mm."""
    path, terrain = SCENES[scene]
    motion = Engine().synthesize(WalkRequest(path, terrain, rigs[rig_name], WalkSettings(**style(name))))
    assert checks.crossing(motion) is None


def test_the_check_refuses_with_where_and_why(rigs):
    """The checks can fail: feet planned through each other (no widening: a plan of footprints
    on the route itself) and a walk through a raised floor are refused naming the frame and place."""
    path, terrain = SCENES["flat"]
    motion = Engine().synthesize(WalkRequest(path, terrain, rigs["walker_human"]))

    class Raised:  # the ground 5 cm higher than the walk was made for
        def height(self, xy):
            return terrain.height(xy) + 0.05

    with pytest.raises(WalkerError, match=r"sink the (left|right) \w+ 5\d mm into the ground at \("):
        checks.check_walk(motion, Raised(), first_frame=10)
    rig = rigs["walker_human"]
    shift = np.eye(4)
    shift[:3, 3] = rig.joint("ankle", "L") - rig.joint("ankle", "R")
    for part in ("foot", "toe"):  # the right foot moved onto the left one
        motion.transforms[:, SEGMENT_INDEX[f"{part}.R"]] = (
            motion.transforms[:, SEGMENT_INDEX[f"{part}.L"]] @ shift
        )
    found = checks.crossing(motion)
    assert found is not None and "through each other" in found.sentence(motion)
