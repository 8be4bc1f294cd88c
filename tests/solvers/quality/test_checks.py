"""The pre-bake self-check (solvers/quality/checks.py) reads a sound walk as sound and, on the same
walk broken on purpose, names each break with the foot or joint, the frame and the place: a
planted foot sliding 3 mm (DESIGN.md's slip), a leg stretched 3 cm past its reach, a hip, a knee
and an ankle bent out of a person's range (the knee backwards)."""

import dataclasses
import re

import numpy as np
import pytest
from rigs import RIGS
from scenes import SCENES

from walker.solvers import Engine, UnwalkableError, WalkRequest
from walker.solvers.quality import checks
from walker.solvers.quality import metrics as M
from walker.solvers.shared.ik import LegRest
from walker.solvers.shared.skeleton import SEGMENT_INDEX
from walker.solvers.shared.transforms import about_point, apply, axis_angle

LEG = ("thigh", "shin", "foot", "toe")


@pytest.fixture(scope="module", params=sorted(RIGS))
def walk(request):
    path, ground = SCENES["flat"]
    return Engine().synthesize(WalkRequest(path, ground, RIGS[request.param]())), ground


def _broken(motion, side, frames, below, angle_deg=0.0, shift=(0.0, 0.0, 0.0)):
    """`motion` with the leg segments from `below` down (e.g. "shin": shin, foot, toe) on `frames`
    turned by `angle_deg` about the thigh's lateral axis through that segment's pivot (positive
    turns it backwards: the thigh back, the shin back, the toes down), then moved by `shift` (m,
    (3,) or (len(frames), 3))."""
    T = motion.transforms.copy()
    rig, names = motion.rig, [f"{s}.{side}" for s in LEG[LEG.index(below) :]]
    pivot_rest = rig.heads[SEGMENT_INDEX[names[0]]]
    for f, d in zip(frames, np.broadcast_to(np.asarray(shift, float), (len(frames), 3))):
        pivot = apply(T[f, SEGMENT_INDEX[names[0]]], pivot_rest)
        lateral = T[f, SEGMENT_INDEX[f"thigh.{side}"], :3, 0]
        turn = about_point(axis_angle(lateral, np.radians(angle_deg)), pivot, pivot)
        turn[:3, 3] += d
        for name in names:
            T[f, SEGMENT_INDEX[name]] = turn @ T[f, SEGMENT_INDEX[name]]
    return dataclasses.replace(motion, transforms=T)


def _planted(motion, side_index, which=None):
    """Frames of one foot's contact (`which`: its index among that foot's; default the middle
    one), heel strike to toe-off."""
    plan, times = motion.plan, motion.times
    own = np.nonzero(plan.side == side_index)[0]
    k = own[len(own) // 2 if which is None else which]
    return np.nonzero((times >= plan.heel_strike[k]) & (times <= plan.toe_off[k]))[0]


def test_a_sound_walk_passes_every_check(walk):
    motion, ground = walk
    assert checks.violations(motion, ground) == []
    checks.check_walk(motion, ground)


def test_a_planted_foot_sliding_3_mm_is_refused_with_the_foot_the_frame_and_the_place(walk):
    motion, ground = walk
    frames = _planted(motion, 0)
    slide = np.zeros((len(frames), 3))
    slide[:, 0] = np.linspace(0.0, 0.003, len(frames))  # 3 mm forward over the contact
    broken = _broken(motion, "L", frames, "thigh", shift=slide)
    measured = M.slip(broken.transforms, broken.rig, ground)["L"].max()
    assert 0.0028 < measured < 0.0031  # the metric reads the break
    found = checks.sliding(broken, ground)
    assert found is not None and found.what.startswith("slide the left foot 3.0 mm while it touches")
    # located where the slide has passed 1 mm: a third of the way into the contact
    assert abs(found.frame - frames[len(frames) // 3]) <= 1
    ball = M.sole_tracks(broken.transforms, broken.rig)["L"]["ball"][found.frame]
    assert np.allclose(found.where, ball)
    with pytest.raises(UnwalkableError) as refused:
        checks.check_walk(broken, ground, first_frame=100)
    line = str(refused.value)
    assert f"frame {100 + found.frame} ({motion.times[found.frame]:.2f} s in)" in line
    assert "not baked; try a lower speed" in line and "\n" not in line
    assert checks.sliding(motion, ground) is None


def test_of_two_sliding_contacts_the_first_past_the_limit_is_named_with_its_own_mm(walk):
    motion, ground = walk
    broken = motion
    for which, mm in ((1, 1.5), (-2, 3.0)):  # an early contact slides 1.5 mm, a late one 3 mm
        frames = _planted(broken, 0, which)
        slide = np.zeros((len(frames), 3))
        slide[:, 1] = np.linspace(0.0, mm / 1000, len(frames))
        broken = _broken(broken, "L", frames, "thigh", shift=slide)
    found = checks.sliding(broken, ground)
    early = _planted(motion, 0, 1)
    assert found.what.startswith("slide the left foot 1.5 mm") and early[0] < found.frame <= early[-1]


def test_a_leg_stretched_past_its_reach_is_refused_at_its_joint(walk):
    motion, ground = walk
    frames = np.arange(40, 46)
    broken = _broken(motion, "R", frames, "foot", shift=(0.0, 0.0, -0.03))  # the foot pulled off the shin
    found = checks.stretching(broken)
    assert found is not None
    assert found.what == "stretch the right leg 30 mm past its reach (at its foot.R joint)"
    assert found.frame in frames
    assert checks.stretching(motion) is None


@pytest.mark.parametrize(
    ("below", "angle", "said"),
    [
        ("thigh", -160.0, r"bend the left hip to 1[4-9]\d°"),  # the thigh thrown up past 135°
        ("shin", -50.0, r"bend the left knee to -[2-5]\d°"),  # the shin forward: the knee backwards
        ("foot", 120.0, r"bend the left ankle to -1[0-4]\d°"),  # the toes pointed past 100°
    ],
)
def test_a_leg_joint_out_of_its_range_is_refused_naming_it(walk, below, angle, said):
    motion, ground = walk
    planted = _planted(motion, 0)
    frames = planted[len(planted) // 2 :][:1]  # mid-stance
    broken = _broken(motion, "L", frames, below, angle_deg=angle)
    assert checks.stretching(broken) is None  # turned about its own joint: nothing comes apart
    found = checks.bending(broken)
    assert found is not None and found.frame == frames[0], found
    assert re.match(said, found.what), found.what
    leg = LegRest.of(motion.rig, "L")
    joint = {"thigh": leg.hip, "shin": leg.knee, "foot": leg.ankle}[below]
    segment = {"thigh": "thigh.L", "shin": "shin.L", "foot": "shin.L"}[below]
    assert np.allclose(found.where, apply(broken.transforms[frames[0], SEGMENT_INDEX[segment]], joint))
    assert checks.bending(motion) is None
