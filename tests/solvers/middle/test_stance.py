"""The stance foot (paper §5.1): compass-gait estimate, the heel and then the ball planted while
the foot rolls (linear foot-ground angle between the events), and the refined angles that put the
ankle at the user's angle at heel strike."""

import numpy as np
import pytest
from scenes import SCENES

from walker.solvers import Engine, WalkRequest, WalkSettings
from walker.solvers.middle.stance import CORNER, LANDING_KNEE, StanceModel
from walker.solvers.middle.support import build_support
from walker.solvers.shared.curves import Profile
from walker.solvers.shared.ik import knee_hip_distance, leg_angles, solve_leg


def plan_of(rig, scene="flat"):
    path, terrain = SCENES[scene]
    return Engine().plan(WalkRequest(path, terrain, rig))


def test_compass_estimate_is_the_symmetric_compass_gait(rig):
    plan = plan_of(rig)
    stance = StanceModel.compass(plan, rig)
    leg = rig.thigh_length + rig.shin_length
    theta = np.arcsin(0.5 * np.diff(plan.s) / leg)
    assert np.allclose(stance.place_on[2:], theta[1:]) and np.allclose(stance.lift_off[:-1], theta)
    assert np.all(stance.place_on[:2] == 0.0)  # the standing start has no heel strike


@pytest.mark.parametrize("scene", ["flat", "ramp_up", "stairs_down"])
def test_heel_then_ball_stay_planted_while_the_foot_rolls(rig, scene):
    stance = build_support(plan_of(rig, scene), rig, WalkSettings(), Profile.named("pelvis")).stance
    plan = stance.plan
    for k in range(2, len(plan) - 2):
        side = plan.side[k]
        foot = stance.feet[side]
        # heel strike to foot flat: the foot rotates about its heel
        t = np.linspace(plan.heel_strike[k], plan.foot_flat[k], 25)
        kk = np.full(len(t), k)
        t_foot, _ = stance.transforms(kk, stance.angle(kk, t))
        heel = np.einsum("fij,j->fi", t_foot[:, :3, :3], foot.heel) + t_foot[:, :3, 3]
        assert np.abs(heel - heel[0]).max() < 1e-9
        # heel off to toe off: about the ball joint, the toe segment flat and planted
        t = np.linspace(plan.heel_off[k] + 1e-6, plan.toe_off[k], 25)
        kk = np.full(len(t), k)
        phi = stance.angle(kk, t)
        assert np.all(phi <= 1e-12) and phi[-1] == pytest.approx(-stance.lift_off[k])
        _, t_toe = stance.transforms(kk, phi)
        for point in (foot.ball, foot.toe):
            world = np.einsum("fij,j->fi", t_toe[:, :3, :3], point) + t_toe[:, :3, 3]
            assert np.abs(world - world[0]).max() < 1e-9
        # flat between the two, away from the rounded corners (where the leg's reach moved the
        # events past each other there is no flat phase)
        if plan.heel_off[k] - plan.foot_flat[k] > 2 * CORNER:
            mid = np.linspace(plan.foot_flat[k] + CORNER, plan.heel_off[k] - CORNER, 9)
            assert np.abs(stance.angle(np.full(9, k), mid)).max() < 1e-12


@pytest.mark.parametrize("scene", ["flat", "stairs_up"])
def test_the_reach_searches_hip_ankle_distance_is_the_ankles_own(rig, scene):
    # the heel-rise bisection and the event search measure the hip-ankle distance as
    # a + b cos φ + c sin φ; it must be the ankle transform's, about the heel and about the ball
    stance = build_support(plan_of(rig, scene), rig, WalkSettings(), Profile.named("pelvis")).stance
    rng = np.random.default_rng(3)
    k = rng.integers(0, len(stance.plan), (40, 7))
    phi = rng.uniform(-1.2, 0.6, k.shape)
    hip = stance.plan.position[k] + rng.normal(0.0, 0.5, k.shape + (3,)) + [0.0, 0.0, 0.9]
    measured = stance.distance2(stance.hip_terms(k, hip), phi)
    assert np.allclose(measured, np.sum((hip - stance.ankle(k, phi)) ** 2, axis=-1), rtol=0, atol=1e-12)


@pytest.mark.parametrize("target", [0.0, 8.0])
def test_refined_place_on_puts_the_ankle_at_the_users_angle_or_the_leg_at_its_reach(rig, target):
    """Stage 2 (figure 3b): the ankle at the user's angle at heel strike where the leg reaches
    that foot angle; otherwise the reachable angle nearest to it, the leg at its reach limit."""
    settings = WalkSettings(ankle_place_on=target)
    support = build_support(plan_of(rig), rig, settings, Profile.named("pelvis"))
    stance, model, plan = support.stance, support.model, support.plan
    steps = np.arange(3, len(plan) - 3)
    t = plan.heel_strike[steps]
    (pos, rot), _ = model.state(t)
    hips = model.hips(pos, rot)
    phi = stance.angle(steps, t)
    ankle = stance.ankle(steps, phi)
    for side in (0, 1):
        m = plan.side[steps] == side
        leg = support.legs[side]
        t_foot, _ = stance.transforms(steps[m], phi[m])
        forward = np.cross(t_foot[:, :3, :3] @ np.array([1.0, 0, 0]), [0, 0, 1.0])
        knee, _, _, reached = solve_leg(leg, hips[m, side], ankle[m], forward)
        dorsi = np.degrees(leg_angles(leg, hips[m, side], knee, ankle[m], rot[m], t_foot[:, :3, :3])[2])
        straight = knee_hip_distance(leg, LANDING_KNEE)  # the landing leg's length limit
        at_limit = np.linalg.norm(hips[m, side] - ankle[m], axis=1) >= straight - 0.002
        assert np.all((np.abs(dorsi - target) < 1.0) | at_limit), dorsi
