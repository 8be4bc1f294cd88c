"""The swing foot (paper §5.3): its least-energy fit is the least-clearance feasible curve (checked
against a brute-force grid of the same linear programme, as the pelvis search is checked against
its exhaustive grid), it clears the ground by the margin, stays within reach, and joins the
stance foot without a jump in position or velocity."""

import numpy as np
import pytest
from scenes import SCENES

from walker.solvers import Engine, WalkRequest, WalkSettings
from walker.solvers.middle.support import build_support
from walker.solvers.middle.swing import RAISE_RANGE, SwingModel
from walker.solvers.middle.swing_lp import _Rows, least_cost
from walker.solvers.shared.curves import Profile


def swing_of(rig, scene, **settings):
    """(SwingModel, its support, terrain, settings) of a walk, built as the swing stage does."""
    path, terrain = SCENES[scene]
    st = WalkSettings(**settings)
    plan = Engine().plan(WalkRequest(path, terrain, rig, st))
    support = build_support(plan, rig, st, Profile.named("pelvis"))
    model = support.model

    def hip_at(side, t):
        (pos, rot), _ = model.state(t)
        return model.hips(pos, rot)[..., side, :]

    swing = SwingModel.build(
        support.stance,
        support.legs,
        hip_at,
        terrain,
        st.clearance,
        np.radians(st.swing_knee),
        Profile.named("swing"),
    )
    return swing, support, terrain, st, hip_at


@pytest.mark.parametrize("scene", ["flat", "box", "stairs_up", "stairs_down"])
def test_the_fit_is_the_brute_force_optimum_of_its_linear_programme(rig, scene):
    swing, support, terrain, st, hip_at = swing_of(rig, scene)
    lp = swing.constraints(support.legs, hip_at, terrain, st.clearance, np.radians(st.swing_knee))
    x, y = least_cost(lp.bounds, lp.g_fold, lp.g_low, lp.w_fold, lp.w_low, RAISE_RANGE, RAISE_RANGE)
    grid = np.linspace(*RAISE_RANGE, 141)  # 5 mm cells
    gx, gy = (g.ravel() for g in np.meshgrid(grid, grid, indexing="ij"))
    for s in range(len(x)):
        lhs = lp.g_fold[s][None] * gx[:, None] + lp.g_low[s][None] * gy[:, None]
        feasible = np.all(lhs >= lp.bounds[s][None] - 1e-9, axis=1)
        if not feasible.any():
            continue  # nothing feasible: the fit takes the least violation instead
        best = np.min(lp.w_fold[s] * gx[feasible] + lp.w_low[s] * gy[feasible])
        cost = lp.w_fold[s] * x[s] + lp.w_low[s] * y[s]
        assert np.all(lp.g_fold[s] * x[s] + lp.g_low[s] * y[s] >= lp.bounds[s] - 1e-6), s  # feasible
        # no grid point does better by more than half a millimetre of raise (the solver refines a
        # grid to 0.34 mm; the brute force's cells are 5 mm)
        per_metre = abs(lp.w_fold[s]) + abs(lp.w_low[s])
        assert best - per_metre * (grid[1] - grid[0]) <= cost <= best + per_metre * 5e-4, (s, cost, best)


def test_the_linear_programme_drops_only_rows_that_cannot_bind():
    # minimise -x + y over rows x + y >= 0.2, x <= 0.5 (a row free of y), and two that never
    # bind within the ranges (x + y >= -5, y <= 5)
    B, G1, G2 = (
        np.array([r]) for r in ([0.2, -1.0, -5.0, -5.0], [1.0, -2.0, 1.0, 0.0], [1.0, 0.0, 1.0, -1.0])
    )
    w1, w2 = np.array([-1.0]), np.array([1.0])

    def solve(cols):
        x, y = least_cost(B[:, cols], G1[:, cols], G2[:, cols], w1, w2, RAISE_RANGE, RAISE_RANGE)
        return x[0], y[0]

    assert solve([0, 1, 2, 3]) == solve([0, 1])  # exactly: the idle rows change nothing
    assert solve([0, 1]) == pytest.approx((0.5, -0.1), abs=1e-3)
    assert solve([0, 2, 3]) == pytest.approx((0.6, -0.1), abs=1e-3)  # without the binding x <= 0.5


def test_rows_beneath_another_at_both_ends_of_the_range_are_dropped_and_change_nothing():
    # lower bounds on y: x + y >= 0.2 binds; x + y >= 0.1 and 1.5 x + y >= 0.05 lie beneath it
    # all over x's range; a row a rounding error beneath it is not dropped (nor need it be)
    B, G1, G2 = (
        np.array([r]) for r in ([0.2, 0.1, 0.05, 0.2 - 1e-16], [1.0, 1.0, 1.5, 1.0], [1.0, 1.0, 1.0, 1.0])
    )
    w1, w2 = np.array([1.0]), np.array([1.0])
    rows = _Rows(B, G1, G2, G2 > 0, RAISE_RANGE, "lower", RAISE_RANGE[0])
    assert len(rows.swing) == 1 + 2  # the neutral row, the binding one and its near twin

    def solve(cols):
        return least_cost(B[:, cols], G1[:, cols], G2[:, cols], w1, w2, RAISE_RANGE, RAISE_RANGE)

    assert solve([0, 1, 2, 3]) == solve([0]) == solve([0, 3])


@pytest.mark.parametrize("scene", ["flat", "s_curve", "box", "stairs_up"])
def test_every_swing_clears_the_ground_by_the_margin_in_its_middle(rig, scene):
    swing, *_ = swing_of(rig, scene)
    # over the swing's middle the sole keeps the clearance margin above the swept ground
    assert swing.clearance.min() >= 0.015 - 1e-6


def test_a_higher_clearance_setting_raises_every_swing():
    from rigs import RIGS

    low, *_ = swing_of(RIGS["walker_human"](), "flat", clearance=0.01)
    high, *_ = swing_of(RIGS["walker_human"](), "flat", clearance=0.04)
    assert np.all(high.clearance >= 0.04 - 1e-6) and np.all(high.heights >= low.heights - 1e-9)


def test_the_swing_joins_the_stance_foot_in_position_and_velocity(rig):
    swing, *_ = swing_of(rig, "flat")
    stance = swing.stance

    def stance_ankle(k, t):
        k, t = np.array([k]), np.array([t])
        return stance.ankle(k, stance.angle(k, t))[0]

    def swing_ankle(i, t):
        t_foot = swing.transforms(np.array([i]), np.array([t]))[0][0]
        rest = stance.feet[stance.plan.side[swing.first[i]]].ankle
        return t_foot[:3, :3] @ rest + t_foot[:3, 3]

    h = 1e-5
    for i in range(len(swing.first)):
        k0, k1, t0, t1 = swing.first[i], swing.first[i] + 2, swing.t0[i], swing.t1[i]
        assert np.allclose(swing_ankle(i, t0), stance_ankle(k0, t0), atol=1e-6)
        assert np.allclose(swing_ankle(i, t1), stance_ankle(k1, t1), atol=1e-6)
        before = (stance_ankle(k0, t0) - stance_ankle(k0, t0 - h)) / h
        after = (swing_ankle(i, t0 + h) - swing_ankle(i, t0)) / h
        assert np.allclose(before, after, atol=0.02), i  # lift-off continues the push-off's velocity
