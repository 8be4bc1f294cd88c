"""The synthesised walk meets DESIGN.md's "Quality, measured" targets, on every scene, on two
rigs of different build (measured from the motion's segment transforms)."""

import numpy as np
import pytest
from scenes import LEVEL, SCENES, straight

from walker.solvers import Engine, WalkRequest, WalkSettings
from walker.solvers.high.gait import eq1_step_length
from walker.solvers.quality import metrics as M
from walker.solvers.quality import normative as N
from walker.solvers.shared.ik import LegRest
from walker.solvers.world.terrain import Flat

_CACHE = {}


def walk(rig, scene):
    key = (id(rig), scene)
    if key not in _CACHE:
        path, terrain = SCENES[scene]
        _CACHE[key] = (Engine().synthesize(WalkRequest(path, terrain, rig)), terrain)
    return _CACHE[key]


@pytest.fixture(scope="module")
def rigs():
    from rigs import RIGS

    return {name: make() for name, make in RIGS.items()}


@pytest.mark.parametrize("scene", sorted(SCENES))
@pytest.mark.parametrize("rig_name", ["walker_human", "stylised"])
def test_feet_stay_planted_and_above_ground(rigs, rig_name, scene):
    rig = rigs[rig_name]
    m, terrain = walk(rig, scene)
    assert M.planted_drift(m.transforms, rig, m.plan, m.times) < 0.001  # < 1 mm
    assert M.penetration(m.transforms, rig, terrain) <= 0.002  # never more than 2 mm
    assert M.route_distance(m.transforms, rig, m.plan.path).max() <= 0.05


@pytest.mark.parametrize("scene", sorted(SCENES))
def test_no_pops(rigs, scene):
    for rig in rigs.values():
        m, _ = walk(rig, scene)
        sm = M.smoothness(m.transforms)
        # off level ground the swing knee straightens fast to reach a lower tread or over the
        # box (it must reach the landing exactly: no foot snap at touch-down)
        limit_step, limit_jump = (30.0, 25.0) if scene in LEVEL else (45.0, 40.0)
        assert sm["max_step"] <= limit_step, f"a joint turns {sm['max_step']:.0f}° in one frame"
        assert sm["max_jump"] <= limit_jump, f"a joint's rate jumps {sm['max_jump']:.0f}° per frame"


@pytest.mark.parametrize("scene", LEVEL)
def test_swing_toe_clearance_on_level_ground(rigs, scene):
    for rig in rigs.values():
        m, terrain = walk(rig, scene)
        clearance = M.swing_clearances(m.transforms, rig, m.plan, m.times, terrain)[1:-1]
        assert clearance.min() >= 0.01 - 0.001 and clearance.max() <= 0.03


def test_step_length_from_the_motion_matches_eq1(rigs):
    rig = rigs["walker_human"]
    m, _ = walk(rig, "flat")
    heel = M.sole_tracks(m.transforms, rig)
    # where each heel is planted, along the route
    steps = []
    for k in range(2, len(m.plan) - 2):
        frame = np.searchsorted(m.times, m.plan.foot_flat[k] + 0.01)
        side = "LR"[m.plan.side[k]]
        steps.append(m.plan.path.project(heel[side]["heel"][frame : frame + 1, :2])[0][0])
    lengths = np.diff(steps)[1:-2]
    expected = eq1_step_length(1.33, rig.height)
    assert np.all(np.abs(lengths / expected - 1) < 0.03)


@pytest.mark.parametrize("rig_name", ["walker_human", "stylised"])
def test_joint_ranges_in_level_walking(rigs, rig_name):
    rig = rigs[rig_name]
    m, _ = walk(rig, "flat")
    steady = (m.times > 2.0) & (m.times < m.times[-1] - 2.0)
    angles = M.joint_angles(m.transforms, rig)
    for side in "LR":
        knee, hip = angles[side]["knee"][steady], angles[side]["hip"][steady]
        assert 55.0 <= knee.max() <= 70.0  # peak knee flexion in swing
        rest_bend = np.degrees(LegRest.of(rig, side).knee_rest)
        assert knee.min() >= -rest_bend - 0.5  # never straighter than a straight leg
        # normative hip range is about -10..+35 (gait-lab pelvis frame); Walker's rest-relative
        # hip measure reaches further into extension at toe-off (see README, "Quality")
        assert -32.0 <= hip.min() <= -5.0 and 30.0 <= hip.max() <= 48.0


def test_speed_changes_cadence_and_step_as_eq1_says():
    from walker.solvers.shared.skeleton import RigGeometry

    rig = RigGeometry.walker_human(1.75)
    slow = Engine().synthesize(WalkRequest(straight(10.0), Flat(), rig, WalkSettings(speed=1.0)))
    fast = Engine().synthesize(WalkRequest(straight(10.0), Flat(), rig, WalkSettings(speed=1.6)))
    assert fast.plan.gait.step_length > slow.plan.gait.step_length
    assert fast.times[-1] < slow.times[-1]


@pytest.mark.parametrize("scene", sorted(SCENES))
def test_swing_foot_lands_without_a_snap(rigs, scene):
    """The frame before heel strike the swing foot is where its trajectory puts it, within 2 mm:
    a swing leg eased short of its landing would make the foot jump onto the footprint."""
    for rig in rigs.values():
        m, _ = walk(rig, scene)
        shortfall = m.diagnostics["swing_shortfall"]
        for k in range(2, len(m.plan)):
            before = int(np.ceil(m.plan.heel_strike[k] * m.fps)) - 1
            assert shortfall[before, m.plan.side[k]] <= 0.002, (k, shortfall[before].max())


@pytest.mark.parametrize("rig_name", ["walker_human", "stylised"])
@pytest.mark.parametrize("scene", ["flat", "turn", "s_curve"])
def test_level_gait_cycle_against_the_norm(rigs, rig_name, scene):
    """Issue #12: the mean gait cycle of the steady steps against Schwartz et al. 2008 (free
    speed): the knee nearly straight at heel strike (24-27° before), a heel rocker right after
    it, knee, hip and ankle shaped as the norm, a pelvis rising and falling 3-5 cm."""
    m, _ = walk(rigs[rig_name], scene)
    curves = N.mean_cycles(M.joint_angles(m.transforms, m.rig), m.times, m.plan)
    cmp, ev = N.compare(curves), N.key_events(curves)
    # bounds just outside what both rigs reach (README "Quality": 5.5-9.7° at heel strike, a
    # 17-25° loading peak, knee r 0.968-0.990 with 92-100 % within ±2 SD, ankle r 0.935-0.956
    # with 92-100 %; the targets are 10°, 12-25°, 0.95 / 90 % and 0.85 / 85 %)
    assert ev["knee_hs"] <= 10.0
    assert 16.5 <= ev["knee_lr_peak"] <= 25.5
    assert ev["ankle_rocker"] <= -4.5 and ev["ankle_rocker_at"] <= 8
    assert cmp["knee"]["r"] >= 0.96 and cmp["knee"]["within"] >= 0.9
    assert cmp["hip"]["r"] >= 0.96
    assert cmp["ankle"]["r"] >= 0.93 and cmp["ankle"]["within"] >= 0.9
    steady = (m.times > 2.0) & (m.times < m.times[-1] - 2.0)
    z = m.transforms[steady, 0, 2, 3]
    assert 0.035 <= z.max() - z.min() <= 0.055  # the norm: 3.5-5.5 cm


@pytest.mark.parametrize("rig_name", ["walker_human", "stylised"])
@pytest.mark.parametrize("scene", sorted(SCENES))
def test_soles_do_not_slide_while_they_touch(rigs, rig_name, scene):
    """DESIGN.md's slip (every sole point, toe-off included) is at most 1 mm on every scene: the
    flat toe slid 7-24 mm in its last contact frame before issue #12, and 2-10 mm off level
    ground after its first round (ramps, stairs), until the swing held the ball where it lifted
    off and the heel where it lands while the sole is near the ground (now 0.1-0.25 mm)."""
    m, terrain = walk(rigs[rig_name], scene)
    slips = np.concatenate(list(M.slip(m.transforms, m.rig, terrain).values()))
    assert slips.max() <= 0.001
