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
from walker.solvers.shared.skeleton import PARENT, SEGMENT_INDEX, SEGMENTS
from walker.solvers.shared.transforms import about_point, apply, axis_angle, normalize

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


# --- the checks as they were before they were vectorised, kept as the reference they must equal --


def _jumping_before(motion, read):
    T = motion.transforms
    heads = np.concatenate([motion.rig.heads, np.ones((len(motion.rig.heads), 1))], axis=1)
    pts = np.concatenate(
        [np.einsum("fsij,sj->fsi", T, heads)[..., :3], read[0].reshape(len(T), -1, 3)], axis=1
    )
    step = np.linalg.norm(np.diff(pts, axis=0), axis=-1)
    f, i = np.unravel_index(int(np.argmax(step)), step.shape)
    if step[f, i] <= checks.JUMP:
        return None
    return checks.Violation(
        f"move a foot or joint {step[f, i]:.2f} m in one frame", int(f + 1), tuple(pts[f + 1, i])
    )


def _stretching_before(motion):
    T, rig, worst = motion.transforms, motion.rig, None
    for i, name in enumerate(SEGMENTS):
        if PARENT[name] is None:
            continue
        by_child = apply(T[:, i], rig.heads[i])
        gap = np.linalg.norm(by_child - apply(T[:, SEGMENT_INDEX[PARENT[name]]], rig.heads[i]), axis=1)
        f = int(np.argmax(gap))
        if gap[f] > checks.REACH and (worst is None or gap[f] > worst[0]):
            base, _, side = name.partition(".")
            part = f"{checks._side_word(side)} leg" if base in LEG else name
            what = f"stretch the {part} {gap[f] * 1000:.0f} mm past its reach (at its {name} joint)"
            worst = (gap[f], checks.Violation(what, f, tuple(by_child[f])))
    return None if worst is None else worst[1]


def _bending_before(motion):
    T, rig, worst = motion.transforms, motion.rig, None
    angles = M.joint_angles(T, rig)
    for side in ("L", "R"):
        leg = LegRest.of(rig, side)
        thigh, shin = T[:, SEGMENT_INDEX[f"thigh.{side}"]], T[:, SEGMENT_INDEX[f"shin.{side}"]]
        hip, knee, ankle = apply(thigh, leg.hip), apply(shin, leg.knee), apply(shin, leg.ankle)
        bend = np.cross(normalize(knee - hip), normalize(ankle - knee))
        backwards = np.einsum("fi,fi->f", bend, thigh[:, :3, 0]) < 0
        unsigned = angles[side]["knee"] + np.degrees(leg.knee_rest)
        knee_signed = np.where(backwards, -unsigned, unsigned) - np.degrees(leg.knee_rest)
        at = {"hip": hip, "knee": knee, "ankle": ankle}
        for joint, value in {
            "hip": angles[side]["hip"],
            "knee": knee_signed,
            "ankle": angles[side]["ankle"],
        }.items():
            lo, hi = checks.JOINT_RANGE[joint]
            out = np.maximum(lo - value, value - hi)
            f = int(np.argmax(out))
            if out[f] > 0 and (worst is None or out[f] > worst[0]):
                word = checks._side_word(side)
                what = f"bend the {word} {joint} to {value[f]:.0f}° (limit {lo:g}° to {hi:g}°)"
                worst = (out[f], checks.Violation(what, f, tuple(at[joint][f])))
    return None if worst is None else worst[1]


def _crossing_before(motion):
    spheres = []
    for side in ("L", "R"):
        rig, centres, radii = motion.rig, [], []
        sole = rig.sole_points(side)
        heel, ball, toe = sole["heel"], sole["ball"], sole["toe"]
        thick = checks.FLAT * rig.foot_width
        for along, share in checks._FOOT_SPHERES:
            r = share * rig.foot_width
            target = heel + along * (toe - heel)
            point = np.array([target[0], target[1], rig.sole_z + thick])
            past_ball = np.linalg.norm((target - heel)[:2]) > np.linalg.norm((ball - heel)[:2]) + 1e-9
            centre = apply(
                motion.transforms[:, SEGMENT_INDEX[f"{'toe' if past_ball else 'foot'}.{side}"]], point
            )
            centres.append(centre * np.array([1.0, 1.0, r / thick]))
            radii.append(r)
        spheres.append((np.stack(centres, axis=1), np.array(radii)))
    (cl, rl), (cr, rr) = spheres
    gap = np.linalg.norm(cl[:, :, None] - cr[:, None, :], axis=-1) - (rl[:, None] + rr[None, :])
    f, i, j = np.unravel_index(int(np.argmin(gap)), gap.shape)
    if -gap[f, i, j] <= checks.OVERLAP:
        return None
    where = 0.5 * (cl[f, i] + cr[f, j])
    return checks.Violation(
        f"pass the feet {-gap[f, i, j] * 1000:.0f} mm through each other", int(f), tuple(where)
    )


def _breaks(motion):
    """The walk broken in a dozen ways, some several at once (checks that tie, or fire together)."""
    planted = _planted(motion, 0)
    mid = planted[len(planted) // 2 : len(planted) // 2 + 1]
    slide = np.zeros((len(planted), 3))
    slide[:, 0] = np.linspace(0.0, 0.003, len(planted))
    yield _broken(motion, "L", planted, "thigh", shift=slide)  # slides
    yield _broken(motion, "R", np.arange(40, 46), "foot", shift=(0.0, 0.0, -0.03))  # stretches and sinks
    yield _broken(motion, "L", mid, "thigh", angle_deg=-160.0)  # bends the hip
    yield _broken(motion, "L", mid, "shin", angle_deg=-50.0)  # the knee backwards
    yield _broken(motion, "L", mid, "foot", angle_deg=120.0)  # the ankle
    frames = np.arange(30, 34)
    left, right = (
        apply(motion.transforms[frames, SEGMENT_INDEX[f"foot.{s}"]], motion.rig.joint("ankle", s))
        for s in "LR"
    )
    yield _broken(motion, "L", frames, "foot", shift=right - left + [0.0, 0.06, 0.0])  # into the other foot
    yield _broken(motion, "R", np.arange(50, 51), "thigh", shift=(0.7, 0.0, 0.0))  # a one-frame jump
    twice = _broken(motion, "L", np.arange(40, 41), "toe", shift=(0.0, 0.0, 0.02))  # the same stretch twice
    yield _broken(twice, "R", np.arange(60, 61), "toe", shift=(0.0, 0.0, 0.02))
    both = _broken(motion, "L", mid, "shin", angle_deg=-50.0)
    yield _broken(both, "R", np.arange(45, 50), "foot", shift=(0.0, 0.1, -0.01))
    yield _broken(motion, "R", np.arange(20, 80), "shin", angle_deg=25.0, shift=(0.01, 0.02, -0.004))


def test_each_check_finds_what_it_found_before_it_was_vectorised_on_broken_walks(walk):
    motion, ground = walk
    fired = set()
    for broken in _breaks(motion):
        read = checks.soles(broken, ground)
        before = [
            checks.sinking(broken, ground, read=read),
            checks.sliding(broken, ground, read=read),
            _jumping_before(broken, read),
            _stretching_before(broken),
            _bending_before(broken),
            _crossing_before(broken),
        ]
        now = [
            checks.sinking(broken, ground),
            checks.sliding(broken, ground),
            checks.jumping(broken),
            checks.stretching(broken),
            checks.bending(broken),
            checks.crossing(broken),
        ]
        assert now == before  # the same kind, frame, sentence and place, to the bit
        fired |= {i for i, v in enumerate(before) if v is not None}
        assert checks.violations(broken, ground) == [v for v in before if v is not None]
        first = next(v for v in before if v is not None)
        with pytest.raises(UnwalkableError, match=re.escape(first.sentence(broken, 7))):
            checks.check_walk(broken, ground, first_frame=7)
    assert fired == set(range(6))  # every check was broken by one of them
