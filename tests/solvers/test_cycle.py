"""Looping cycles (solvers/cycle.py) at 0.8, 1.33 and 2.0 m/s on both rigs, one and two strides:
the last frame is the first (1e-4 m, rad), the joints' velocities run on across the seam as they
do in the walk the cycle was cut from, the cycle walks in place (no net travel) at its speed, its
stride a whole number of frames, and its joint curves are that walk's."""

import numpy as np
import pytest

from walker.solvers import SEGMENTS, Engine, Flat, Path, WalkRequest, WalkSettings
from walker.solvers.cycle import cycle_settings, make_cycle
from walker.solvers.high.gait import gait_for
from walker.solvers.shared.transforms import apply, relative_rigid, rotation_angle

FPS = 24.0
SPEEDS = (0.8, 1.33, 2.0)


def joints(T, rig):
    """(F, 18, 3) world positions of every segment's head."""
    return np.stack([apply(T[:, i], rig.heads[i]) for i in range(len(SEGMENTS))], axis=1)


def source_walk(rig, speed, strides):
    """The straight walk make_cycle cuts its cycle from (same settings, same route)."""
    settings = cycle_settings(WalkSettings(speed=speed), rig, FPS, strides)
    length = (2 * strides + 14) * gait_for(settings, rig).step_length
    path = Path(np.array([[0.0, 0.0, 0.0], [0.0, -length, 0.0]]))
    return Engine().synthesize(WalkRequest(path, Flat(0.0), rig, settings, fps=FPS))


@pytest.mark.parametrize("strides", (1, 2))
@pytest.mark.parametrize("speed", SPEEDS)
def test_a_cycle_loops_seamlessly_in_place_at_its_speed(rig, speed, strides):
    cycle = make_cycle(rig, WalkSettings(speed=speed), FPS, strides)
    T = cycle.motion.transforms
    N = cycle.frames
    assert len(T) == N + 1
    seam = relative_rigid(T[0], T[-1])
    assert np.abs(seam[:, :3, 3]).max() <= 1e-4 and rotation_angle(seam[:, :3, :3]).max() <= 1e-4
    # the stride lasts a whole number of frames and the speed holds
    assert abs(np.linalg.norm(cycle.travel) / (N / FPS) - speed) <= 1e-6 * speed
    gait = gait_for(cycle_settings(WalkSettings(speed=speed), rig, FPS, strides), rig)
    assert abs(N - 2 * strides * gait.step_duration * FPS) < 1e-9
    # in place: the hips return to where they started and stay near the start point
    hips = joints(T, rig)[:, 0]
    assert np.abs(hips[-1] - hips[0]).max() <= 1e-6
    assert np.linalg.norm(hips[:, :2], axis=1).max() <= 0.12
    # across the seam the joints accelerate as the uncut walk does at the same moment
    walk = source_walk(rig, speed, strides)
    first = cycle.motion.diagnostics["cycle_first_frame"]
    P, Q = joints(T, rig), joints(walk.transforms, rig)
    looped = P[1] - 2 * P[0] + P[N - 1]
    natural = Q[first + N + 1] - 2 * Q[first + N] + Q[first + N - 1]
    assert np.abs(looped - natural).max() <= 1e-6


def test_a_cycle_is_the_walk_it_was_cut_from(rig):
    """Same joint curves (the pose of every segment relative to the pelvis, frame by frame): the
    cycle has the level walk's quality because it is the level walk."""
    cycle = make_cycle(rig, WalkSettings(speed=1.33), FPS, 1)
    walk = source_walk(rig, 1.33, 1)
    first = cycle.motion.diagnostics["cycle_first_frame"]
    W = walk.transforms[first : first + cycle.frames + 1]
    C = cycle.motion.transforms
    local = relative_rigid(C[:, :1], C)
    expected = relative_rigid(W[:, :1], W)
    assert np.abs(local - expected).max() <= 1e-4


def test_keeping_the_travel_hands_it_to_the_root(rig):
    cycle = make_cycle(rig, WalkSettings(speed=1.33), FPS, 1, keep_travel=True)
    root = cycle.motion.root
    assert root is not None and len(root) == cycle.motion.frames
    assert np.allclose(root[-1, :3, 3], cycle.travel) and np.allclose(root[0], np.eye(4))
    hips = joints(cycle.motion.transforms, rig)[:, 0]
    assert np.allclose(hips[-1] - hips[0], cycle.travel, atol=1e-6)
    assert np.abs(np.diff(root[:, :3, 3], 2, axis=0)).max() <= 1e-12  # a steady travel


def test_a_cycle_of_three_strides_is_refused(rig):
    from walker.solvers import WalkerError

    with pytest.raises(WalkerError, match="one or two strides"):
        make_cycle(rig, WalkSettings(speed=1.33), FPS, 3)


def test_closing_the_loop_spreads_what_is_left_evenly():
    """A sequence whose end is off its shifted start by a small turn and offset ends exactly on
    it, each frame corrected by its share of the residual."""
    from walker.solvers.cycle import _close_loop
    from walker.solvers.shared.transforms import axis_angle, rigid

    N, travel = 20, np.array([0.0, -1.4, 0.0])
    frames = np.arange(N + 1) / N
    base = rigid(
        axis_angle(np.array([0.0, 0.0, 1.0]), 0.3 * np.sin(2 * np.pi * frames)), np.outer(frames, travel)
    )
    T = np.repeat(base[:, None], 3, axis=1)
    T[-1] = T[-1] @ rigid(axis_angle(np.array([1.0, 0.0, 0.0]), 0.01), [0.002, 0.0, -0.001])
    closed = _close_loop(T)
    start = T[0].copy()
    start[:, :3, 3] += closed[-1, 0, :3, 3] - closed[0, 0, :3, 3]
    assert np.abs(closed[-1] - start).max() <= 1e-12
    assert np.abs(closed[0] - T[0]).max() <= 1e-12
    middle = relative_rigid(T[N // 2], closed[N // 2])
    assert abs(rotation_angle(middle[:, :3, :3]).max() - 0.005) <= 1e-6  # half of the residual turn


@pytest.mark.parametrize("speed", SPEEDS)
def test_the_self_check_sees_the_cycle_as_walked(rig, speed):
    """The pipeline checks `walked` (the cycle's frames in the travelling walk) before baking:
    it is the cycle frame for frame plus the travel, its feet planted; the in-place cycle itself
    slides its feet back by design, so it cannot be checked for slip."""
    from walker.solvers.quality import checks
    from walker.solvers.quality.metrics import slip

    cycle = make_cycle(rig, WalkSettings(speed=speed), FPS, 1)
    walked = cycle.walked
    assert walked.frames == cycle.motion.frames
    assert np.array_equal(walked.times, cycle.motion.times)
    pelvis = SEGMENTS.index("pelvis")
    hips = apply(walked.transforms[:, pelvis], rig.head_of("pelvis"))
    assert np.linalg.norm((hips[-1] - hips[0])[:2] - cycle.travel[:2]) <= 1e-3
    checks.check_walk(walked, cycle.ground, first_frame=1)  # sound: no located error

    def worst(T):
        return max(float(c.max(initial=0.0)) for c in slip(T, rig, cycle.ground).values())

    assert worst(walked.transforms) <= checks.SLIP < 0.1 < worst(cycle.motion.transforms)
