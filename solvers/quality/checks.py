"""Every walk checks itself before it is baked: a walk that breaks one of these is refused with
where and why, never baked silently (DESIGN.md "Quality, measured").

* no sole point (heel, ball, toe tip, mid-sole) below the terrain by more than 2 mm;
* no sole sliding while it touches: DESIGN.md's slip (`metrics.contact_slips`: while any of a
  foot's heel, ball and toe tip is within 2 mm of the ground, the least horizontal motion among
  the touching points, summed over the contact) at most 1 mm;
* no body point (a joint or a sole point) moving more than half a metre in one frame
  (a kick, a lunge, a snap);
* the joints hold together: no joint comes apart by more than 1 mm (a leg stretched past its
  reach, a foot left behind by its shin);
* the legs do not bend as no leg can: hip flexion, knee flexion (signed: a knee bending
  backwards is negative) and ankle dorsiflexion within `JOINT_RANGE`. These are limits of a
  broken joint (a knee backwards, a thigh thrown up to the chest, a foot folded onto the shin),
  not of a person's comfortable range: sound walks of the engine reach hip -73..99°, knee
  -12..139° and ankle -93..88° (swing feet on stairs);
* the feet do not pass through each other: each foot is a chain of flattened ellipsoids along
  its sole (narrow at the heel and toe tip, widest at the ball, as wide as the rig's foot, as
  thick as a foot: a quarter of its width either side of their centre), lying on it.

The engine never grades itself (this is the quality package, which the engine does not import):
the Blender pipeline calls `check_walk` between synthesis and baking.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import UnwalkableError
from ..motion import Motion
from ..shared.skeleton import PARENT, SEGMENT_INDEX, SEGMENTS, SIDES
from ..shared.transforms import apply, normalize
from .metrics import contact_slips, leg_joints, sole_tracks

SINK = 0.002  # m a sole point may be below the terrain
SOLE = ("heel", "ball", "toe", "mid")  # the sole points checked (metrics.sole_tracks)
SLIP = 0.001  # m a touching foot may slide over one contact
TOUCH = 0.002  # m: a sole point within this of the ground touches it (metrics.slip's default)
JUMP = 0.5  # m a body point may move between two frames
REACH = 0.001  # m a joint may come apart (a leg stretched past its reach)
# degrees: (least, most) hip flexion, knee flexion beyond the rest bend, ankle dorsiflexion
JOINT_RANGE = {"hip": (-90.0, 135.0), "knee": (-15.0, 160.0), "ankle": (-100.0, 100.0)}
OVERLAP = 0.002  # m two feet may overlap (the ellipsoids' tolerance)
FLAT = 0.25  # the ellipsoids' vertical half-axis, as a share of the foot's width
# the foot's spheres: (segment, fraction from the heel to the toe tip, half-width share)
_FOOT_SPHERES = ((0.0, 0.30), (0.25, 0.38), (0.5, 0.45), (0.72, 0.5), (1.0, 0.30))


@dataclass(frozen=True)
class Violation:
    """One broken check: `what` says it, at `frame` (index into the motion), `where` (world)."""

    what: str
    frame: int
    where: tuple

    def sentence(self, motion: Motion, first_frame: int = 0) -> str:
        x, y, z = self.where
        t = motion.times[self.frame]
        return (
            f"the walk would {self.what} at ({x:.2f}, {y:.2f}, {z:.2f}), frame {first_frame + self.frame} "
            f"({t:.2f} s in): not baked; try a lower speed, other step settings or another route"
        )


def soles(motion: Motion, terrain) -> tuple[np.ndarray, np.ndarray]:
    """(F, 2, 4, 3) each side's sole points (SOLE order) and (F, 2, 4) the terrain's height under
    each: read once for `sinking` and `sliding`."""
    tracks = sole_tracks(motion.transforms, motion.rig)
    pts = np.stack([np.stack([tracks[s][n] for n in SOLE], axis=1) for s in SIDES], axis=1)
    return pts, terrain.height(pts[..., :2])


def sinking(motion: Motion, terrain, limit: float = SINK, read=None) -> Violation | None:
    """The deepest sole point below the terrain, if deeper than `limit` (`read`: `soles()`)."""
    pts, ground = soles(motion, terrain) if read is None else read
    depth = np.where(np.isfinite(ground), ground - pts[..., 2], 0.0).reshape(len(pts), -1)
    deepest = depth.max(axis=0)  # per (side, point), in SIDES x SOLE order
    k = int(np.argmax(deepest))
    if deepest[k] <= limit:
        return None
    f, (side, point) = int(np.argmax(depth[:, k])), divmod(k, len(SOLE))
    what = f"sink the {_side_word(SIDES[side])} {SOLE[point]} {deepest[k] * 1000:.0f} mm into the ground"
    return Violation(what, f, tuple(pts[f, side, point]))


def sliding(motion: Motion, terrain, limit: float | None = None, read=None) -> Violation | None:
    """The contact that slides the most (DESIGN.md's slip, `metrics.contact_slips`, over heel,
    ball and toe tip), if over `limit` (default SLIP): located at the frame by which it has slid
    more than `limit`, at that foot's ball (`read`: `soles()`)."""
    limit = SLIP if limit is None else limit
    pts, ground = soles(motion, terrain) if read is None else read
    pts, ground = pts[:, :, :3], ground[:, :, :3]  # heel, ball, toe tip
    contacts = contact_slips(pts, ground, TOUCH)  # per side, each contact's slip
    side = int(np.argmax([c.max(initial=0.0) for c in contacts]))
    if contacts[side].max(initial=0.0) <= limit:
        return None

    def so_far(frame):  # the slip of that foot's contacts up to `frame`, which only grows with it
        upto = slice(0, frame + 1)
        return contact_slips(pts[upto, side : side + 1], ground[upto, side : side + 1], TOUCH)[0]

    lo, hi = 0, len(pts) - 1  # bisect: the foot is within `limit` up to frame lo, not up to frame hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if so_far(mid).max(initial=0.0) <= limit else (lo, mid)
    slid = contacts[side][len(so_far(hi)) - 1]  # the whole of the contact that passed `limit` there
    what = f"slide the {_side_word(SIDES[side])} foot {slid * 1000:.1f} mm while it touches the ground"
    return Violation(what, hi, tuple(pts[hi, side, 1]))


def jumping(motion: Motion, limit: float = JUMP, read=None) -> Violation | None:
    """The largest one-frame move of a joint (each segment's head) or a sole point, if over
    `limit` (`read`: `soles()`, whose sole points are these)."""
    T = motion.transforms
    heads = np.concatenate([motion.rig.heads, np.ones((len(motion.rig.heads), 1))], axis=1)
    # each segment's rows on their own: the same dot products as one (F, 18, 4, 4) einsum, in half the time
    points = [np.stack([np.einsum("fij,j->fi", T[:, s, :3], h) for s, h in enumerate(heads)], axis=1)]
    if read is None:
        points += [np.stack(list(p.values()), axis=1) for p in sole_tracks(T, motion.rig).values()]
    else:
        points.append(read[0].reshape(len(T), -1, 3))  # sides in SIDES order, each in SOLE order
    pts = np.concatenate(points, axis=1)  # (F, P, 3)
    if len(pts) < 2:
        return None
    step = _lengths(np.diff(pts, axis=0))
    f, i = np.unravel_index(int(np.argmax(step)), step.shape)
    if step[f, i] <= limit:
        return None
    what = f"move a foot or joint {step[f, i]:.2f} m in one frame"
    return Violation(what, int(f + 1), tuple(pts[f + 1, i]))


def stretching(motion: Motion, tolerance: float = REACH) -> Violation | None:
    """The widest a joint comes apart, if wider than `tolerance`: a joint's pivot (the child's
    rest head) carried by the parent's and by the child's transform must meet. Of joints as
    wide, the first in SEGMENTS order; in a joint, its first frame that wide."""
    T, rig = motion.transforms, motion.rig
    child = np.array([i for i, name in enumerate(SEGMENTS) if PARENT[name] is not None])
    parent = np.array([SEGMENT_INDEX[PARENT[SEGMENTS[i]]] for i in child])
    by_child = _carried(T, child, rig.heads[child])
    gap = _lengths(by_child - _carried(T, parent, rig.heads[child]))  # (F, joints)
    frame = np.argmax(gap, axis=0)
    widest = gap[frame, np.arange(len(child))]
    apart = widest > tolerance
    if not apart.any():
        return None
    j = int(np.argmax(np.where(apart, widest, -np.inf)))
    name, f = SEGMENTS[child[j]], int(frame[j])
    base, _, side = name.partition(".")
    part = f"{_side_word(side)} leg" if base in ("thigh", "shin", "foot", "toe") else name
    what = f"stretch the {part} {widest[j] * 1000:.0f} mm past its reach (at its {name} joint)"
    return Violation(what, f, tuple(by_child[f, j]))


def _carried(T, segments, rest) -> np.ndarray:
    """(F, K, 3) rest points (K, 3) carried by `segments` (K,) at every frame: transforms.apply
    of each (one einsum per point: stacked into one, einsum takes twice as long, and written
    out as products and sums the numbers differ in the last bit)."""
    return np.stack([apply(T[:, s], p) for s, p in zip(segments, rest)], axis=1)


def _lengths(v) -> np.ndarray:
    """Lengths of vectors (..., 3), summed in the order np.linalg.norm sums them (it reduces
    a short axis several times slower)."""
    sq = v * v
    return np.sqrt(sq[..., 0] + sq[..., 1] + sq[..., 2])


def bending(motion: Motion, limits: dict | None = None) -> Violation | None:
    """The first leg joint bent out of `limits` (default JOINT_RANGE), the farthest out (the
    angles as metrics.joint_angles measures them)."""
    T, rig = motion.transforms, motion.rig
    limits = JOINT_RANGE if limits is None else limits
    worst = None
    for side in SIDES:
        leg, hip, knee, _, angles = leg_joints(T, rig, side)
        thigh, shin = T[:, SEGMENT_INDEX[f"thigh.{side}"]], T[:, SEGMENT_INDEX[f"shin.{side}"]]
        ankle = apply(shin, leg.ankle)  # where the shin ends: the knee's bend is measured to it
        hip_flex, knee_flex, ankle_flex = (np.degrees(a) for a in angles)
        bend = np.cross(normalize(knee - hip), normalize(ankle - knee))
        backwards = np.einsum("fi,fi->f", bend, thigh[:, :3, 0]) < 0  # about the thigh's lateral axis
        unsigned = knee_flex + np.degrees(leg.knee_rest)
        knee_signed = np.where(backwards, -unsigned, unsigned) - np.degrees(leg.knee_rest)
        at = {"hip": hip, "knee": knee, "ankle": ankle}
        measured = {"hip": hip_flex, "knee": knee_signed, "ankle": ankle_flex}
        for joint, value in measured.items():
            lo, hi = limits[joint]
            out = np.maximum(lo - value, value - hi)
            f = int(np.argmax(out))
            if out[f] > 0 and (worst is None or out[f] > worst[0]):
                what = f"bend the {_side_word(side)} {joint} to {value[f]:.0f}° (limit {lo:g}° to {hi:g}°)"
                worst = (out[f], Violation(what, f, tuple(at[joint][f])))
    return None if worst is None else worst[1]


def _side_word(side: str) -> str:
    return "left" if side == "L" else "right"


def foot_spheres(motion: Motion, side: str) -> tuple[np.ndarray, np.ndarray]:
    """((F, K, 3) centres, (K,) radii) of the ellipsoids standing in for one foot, as spheres in
    a space whose vertical is stretched by width / thickness."""
    rig = motion.rig
    sole = rig.sole_points(side)
    heel, ball, toe = sole["heel"], sole["ball"], sole["toe"]
    points, segments, stretch, radii = [], [], [], []
    thick = FLAT * rig.foot_width
    for along, share in _FOOT_SPHERES:
        r = share * rig.foot_width
        target = heel + along * (toe - heel)
        points.append([target[0], target[1], rig.sole_z + thick])
        past_ball = np.linalg.norm((target - heel)[:2]) > np.linalg.norm((ball - heel)[:2]) + 1e-9
        segments.append(SEGMENT_INDEX[f"{'toe' if past_ball else 'foot'}.{side}"])
        stretch.append([1.0, 1.0, r / thick])  # this ellipsoid as a sphere
        radii.append(r)
    centres = _carried(motion.transforms, np.array(segments), np.array(points, float))
    return centres * np.array(stretch), np.array(radii)


def crossing(motion: Motion, tolerance: float = OVERLAP) -> Violation | None:
    """The deepest overlap of the two feet, if over `tolerance`."""
    (cl, rl), (cr, rr) = (foot_spheres(motion, s) for s in SIDES)
    gap = _lengths(cl[:, :, None] - cr[:, None, :]) - (rl[:, None] + rr[None, :])
    f, i, j = np.unravel_index(int(np.argmin(gap)), gap.shape)
    if -gap[f, i, j] <= tolerance:
        return None
    where = 0.5 * (cl[f, i] + cr[f, j])
    return Violation(f"pass the feet {-gap[f, i, j] * 1000:.0f} mm through each other", int(f), tuple(where))


def violations(motion: Motion, terrain) -> list[Violation]:
    """Every check's worst violation, in the order sinking, sliding, jumping, stretching, bending,
    crossing."""
    return [v for v in _found(motion, terrain) if v is not None]


def _found(motion: Motion, terrain):
    """Each check's result in violations' order, one at a time (check_walk stops at the first
    broken one); the sole points are read once for all."""
    read = soles(motion, terrain)
    yield sinking(motion, terrain, read=read)
    yield sliding(motion, terrain, read=read)
    yield jumping(motion, read=read)
    yield stretching(motion)
    yield bending(motion)
    yield crossing(motion)


def check_walk(motion: Motion, terrain, first_frame: int = 0):
    """Raise UnwalkableError with where and why for the first broken check; else return."""
    found = next((v for v in _found(motion, terrain) if v is not None), None)
    if found is not None:
        raise UnwalkableError(found.sentence(motion, first_frame))
