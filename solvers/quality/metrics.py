"""Quality metrics of a walk, measured from segment transforms (DESIGN.md "Quality, measured").

Everything here takes world transforms per frame (F, 18, 4, 4) and the rig, so the same code
measures the engine's Motion and, in the Blender tests, transforms read back from the baked
armature's pose bones.
"""

from __future__ import annotations

import numpy as np

from ..high.planner import Plan
from ..motion import Motion
from ..shared.ik import LegRest, leg_angles
from ..shared.skeleton import PARENT, SEGMENT_INDEX, SEGMENTS, SIDES, RigGeometry
from ..shared.transforms import apply, rotation_angle


def sole_tracks(transforms, rig: RigGeometry) -> dict:
    """{side: {'heel','ball','toe','mid'}: (F, 3)} world sole points."""
    out = {}
    for side in SIDES:
        pts = rig.sole_points(side)
        ankle = rig.joint("ankle", side)
        mid = np.array([ankle[0], ankle[1], rig.sole_z])
        foot = transforms[:, SEGMENT_INDEX[f"foot.{side}"]]
        toe = transforms[:, SEGMENT_INDEX[f"toe.{side}"]]
        out[side] = {
            "heel": apply(foot, pts["heel"]),
            "ball": apply(toe, pts["ball"]),
            "toe": apply(toe, pts["toe"]),
            "mid": apply(foot, mid),
        }
    return out


def contact_intervals(plan: Plan, times):
    """Per footprint: frame masks where its heel and its ball are planted."""
    heel, ball = [], []
    for k in range(len(plan)):
        on = (times >= plan.heel_strike[k]) & (times <= plan.toe_off[k])
        heel.append(on & (times <= plan.heel_off[k]))
        ball.append(on & (times >= plan.foot_flat[k]))
    return heel, ball


def planted_drift(transforms, rig: RigGeometry, plan: Plan, times) -> float:
    """Largest distance (m) a planted heel or ball moves during its contact."""
    tracks = sole_tracks(transforms, rig)
    heel, ball = contact_intervals(plan, times)
    worst = 0.0
    for k in range(len(plan)):
        side = SIDES[plan.side[k]]
        for mask, point in ((heel[k], "heel"), (ball[k], "ball")):
            if mask.sum() < 2:
                continue
            p = tracks[side][point][mask]
            worst = max(worst, float(np.linalg.norm(p - p[0], axis=1).max()))
    return worst


def slip(transforms, rig: RigGeometry, terrain, touch=0.002) -> dict:
    """Sliding of the soles: {side: (contacts,) metres} (see `contact_slips`). DESIGN.md: at most
    1 mm."""
    tracks = sole_tracks(transforms, rig)
    pts = np.stack([np.stack([tracks[s][n] for n in ("heel", "ball", "toe")], axis=1) for s in SIDES], axis=1)
    return dict(zip(SIDES, contact_slips(pts, terrain.height(pts[..., :2]), touch)))


def worst_slip(points, ground, touch=0.002) -> float:
    """The largest slip (m) of any contact: `points` (F, sides, sole points, 3) and the terrain's
    `ground` height under each (F, sides, sole points)."""
    return max((float(c.max(initial=0.0)) for c in contact_slips(points, ground, touch)), default=0.0)


def contact_slips(points, ground, touch=0.002) -> list:
    """Per side, the slip (m) of each contact. A sole point (heel, ball, toe tip) touches while it
    is within `touch` of the ground; while any point of a foot touches, each frame adds the least
    horizontal motion among its points touching at both ends of the frame (rolling about the
    heel, the ball or the toe tip moves none of them; translation moves all), summed over the
    contact."""
    out = []
    for side in range(points.shape[1]):
        pts = points[:, side]  # (F, points, 3)
        down = np.nan_to_num(pts[..., 2] - ground[:, side], nan=np.inf) <= touch  # (F, points)
        both = down[:-1] & down[1:]
        moved = np.linalg.norm(np.diff(pts[..., :2], axis=0), axis=-1)
        least = np.min(np.where(both, moved, np.inf), axis=1)
        least = np.where(np.isfinite(least), least, 0.0)
        any_down = down.any(axis=1)
        starts = np.nonzero(any_down & ~np.concatenate([[False], any_down[:-1]]))[0]
        ends = np.nonzero(any_down & ~np.concatenate([any_down[1:], [False]]))[0]
        out.append(np.array([least[a:b].sum() for a, b in zip(starts, ends)]))
    return out


def penetration(transforms, rig: RigGeometry, terrain) -> float:
    """Deepest (m) any sole point (heel, ball, toe tip, mid-sole) goes below the terrain."""
    tracks = sole_tracks(transforms, rig)
    worst = 0.0
    for side in SIDES:
        for p in tracks[side].values():
            ground = terrain.height(p[:, :2])
            depth = np.where(np.isnan(ground), 0.0, ground - p[:, 2])
            worst = max(worst, float(depth.max()))
    return worst


def swing_clearances(transforms, rig: RigGeometry, plan: Plan, times, terrain, middle=(0.2, 0.8)):
    """Per swing, the least height (m) of the forefoot (ball and toe tip, whichever is lower)
    above the terrain in the swing's middle part (minimum toe clearance, Winter 1992)."""
    tracks = sole_tracks(transforms, rig)
    out = []
    for k in range(len(plan) - 2):
        t0, t1 = plan.toe_off[k], plan.heel_strike[k + 2]
        if not np.isfinite(t0):
            continue
        tau = (times - t0) / (t1 - t0)
        mask = (tau >= middle[0]) & (tau <= middle[1])
        if not mask.any():
            continue
        side = SIDES[plan.side[k]]
        fore = np.concatenate([tracks[side]["toe"][mask], tracks[side]["ball"][mask]])
        out.append(float(np.min(fore[:, 2] - terrain.height(fore[:, :2]))))
    return np.array(out)


def route_distance(transforms, rig: RigGeometry, path) -> np.ndarray:
    """Horizontal distance (m) of the pelvis (midpoint of the hips) from the route, per frame."""
    pelvis = apply(transforms[:, SEGMENT_INDEX["pelvis"]], rig.hip_center)
    return path.distance(pelvis[:, :2])


def joint_angles(transforms, rig: RigGeometry) -> dict:
    """{side: {'hip','knee','ankle'}: (F,) degrees} flexion curves (see ik.leg_angles)."""
    out = {}
    for side in SIDES:
        h, k, a = leg_joints(transforms, rig, side)[4]
        out[side] = {"hip": np.degrees(h), "knee": np.degrees(k), "ankle": np.degrees(a)}
    return out


def leg_joints(transforms, rig: RigGeometry, side: str):
    """One leg's rest (LegRest), its hip, knee and ankle (F, 3) as thigh, shin and foot carry
    them, and their flexion (hip, knee, ankle; (F,) radians, ik.leg_angles)."""
    leg = LegRest.of(rig, side)
    hip = apply(transforms[:, SEGMENT_INDEX[f"thigh.{side}"]], leg.hip)
    knee = apply(transforms[:, SEGMENT_INDEX[f"shin.{side}"]], leg.knee)
    ankle = apply(transforms[:, SEGMENT_INDEX[f"foot.{side}"]], leg.ankle)
    foot_rot = transforms[:, SEGMENT_INDEX[f"foot.{side}"], :3, :3]
    pelvis_rot = transforms[:, SEGMENT_INDEX["pelvis"], :3, :3]
    return leg, hip, knee, ankle, leg_angles(leg, hip, knee, ankle, pelvis_rot, foot_rot)


def local_rotations(transforms) -> np.ndarray:
    """(F, 18, 3, 3) each segment's rotation relative to its parent (the pelvis: to the world)."""
    r = transforms[..., :3, :3]
    out = np.empty_like(r)
    for i, name in enumerate(SEGMENTS):
        parent = PARENT[name]
        out[:, i] = r[:, i] if parent is None else np.swapaxes(r[:, SEGMENT_INDEX[parent]], -1, -2) @ r[:, i]
    return out


def rotation_steps(transforms) -> np.ndarray:
    """(F-1, 18) rotation (degrees) of every joint between consecutive frames."""
    loc = local_rotations(transforms)
    rel = np.swapaxes(loc[:-1], -1, -2) @ loc[1:]
    return np.degrees(rotation_angle(rel))


def smoothness(transforms, exclude=()) -> dict:
    """Largest per-frame joint rotation change and its largest frame-to-frame jump (degrees).

    A pop shows as a jump: a frame whose rotation change differs sharply from its neighbours'.
    """
    steps = rotation_steps(transforms)
    keep = [i for i, n in enumerate(SEGMENTS) if n not in exclude]
    steps = steps[:, keep]
    jump = np.abs(np.diff(steps, axis=0)) if len(steps) > 1 else np.zeros((0, len(keep)))
    return {"max_step": float(steps.max(initial=0.0)), "max_jump": float(jump.max(initial=0.0))}


def step_lengths(plan: Plan) -> np.ndarray:
    """Along-route lengths of the walking steps, the standing start and end excluded."""
    return np.diff(plan.s)[1:-1]


def summary(motion: Motion, terrain) -> dict:
    """Every metric of the quality table for one motion (engine side)."""
    T, rig, plan, times = motion.transforms, motion.rig, motion.plan, motion.times
    angles = joint_angles(T, rig)
    return {
        "drift": planted_drift(T, rig, plan, times),
        "penetration": penetration(T, rig, terrain),
        "clearance": swing_clearances(T, rig, plan, times, terrain),
        "route_distance": float(route_distance(T, rig, plan.path).max()),
        "angles": angles,
        "smoothness": smoothness(T),
        "slip": max(float(v.max(initial=0.0)) for v in slip(T, rig, terrain).values()),
    }
