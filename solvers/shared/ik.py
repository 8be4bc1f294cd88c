"""Leg inverse kinematics and the joint angles eq. 3 and the metrics measure.

Analytic two-bone IK (thigh, shin) with the knee in the walking plane: the plane through hip and
ankle that contains the foot's forward direction. All lengths and rest directions come from the
target rig's measured geometry, so the same code drives any armature.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from .skeleton import RigGeometry
from .transforms import dot, normalize

REST_FORWARD = np.array([0.0, -1.0, 0.0])
REST_UP = np.array([0.0, 0.0, 1.0])
MAX_REACH = 0.9999  # of thigh + shin: a locked-straight knee is a singular, popping pose


@dataclass
class LegRest:
    """Rest joints and hinge frames of one leg."""

    hip: np.ndarray
    knee: np.ndarray
    ankle: np.ndarray
    thigh: float
    shin: float
    thigh_frame: np.ndarray  # (3, 3) columns: bone direction, hinge axis, their cross product
    shin_frame: np.ndarray
    knee_rest: float  # rest knee flexion (radians), measured
    ankle_rest: float

    @classmethod
    def of(cls, rig: RigGeometry, side: str) -> LegRest:
        hip, knee, ankle = (rig.joint(k, side) for k in ("hip", "knee", "ankle"))
        t, s = normalize(knee - hip), normalize(ankle - knee)
        hinge = _hinge(normalize(ankle - hip), REST_FORWARD)
        leg = cls(
            hip,
            knee,
            ankle,
            float(np.linalg.norm(knee - hip)),
            float(np.linalg.norm(ankle - knee)),
            _frame(t, hinge),
            _frame(s, hinge),
            0.0,
            0.0,
        )
        leg.knee_rest = float(np.arccos(np.clip(np.dot(t, s), -1, 1)))
        leg.ankle_rest = float(np.arctan2(-np.dot(s, REST_FORWARD), -np.dot(s, REST_UP)))
        return leg

    @property
    def reach(self) -> float:
        return MAX_REACH * (self.thigh + self.shin)


def legs_by_side(legs, side):
    """The two legs' lengths and rest angles as arrays picked by `side` (0 left, 1 right, any
    shape), for two_bone and leg_angles_axes on many targets of both legs at once."""
    return SimpleNamespace(
        **{
            name: np.array([getattr(leg, name) for leg in legs])[side]
            for name in ("thigh", "shin", "reach", "knee_rest", "ankle_rest")
        }
    )


def _hinge(u, forward):
    """Knee hinge axis: normal of the plane through the hip-ankle line and `forward`."""
    w = normalize(forward - dot(forward, u)[..., None] * u)
    return normalize(np.cross(u, w))


def _frame(direction, hinge):
    hinge = normalize(hinge - dot(hinge, direction)[..., None] * direction)
    return np.stack([direction, hinge, np.cross(direction, hinge)], axis=-1)


def knee_direction(foot_rotation):
    """Where the knee should point for a foot of the given rest -> world rotation: the foot's
    heading, taken from its lateral axis so it stays defined when the foot is pitched steeply
    (a foot pointing straight down still has a heading)."""
    lateral = np.asarray(foot_rotation, float)[..., :, 0]
    x, y = lateral[..., 0], lateral[..., 1]
    return normalize(np.stack([y, -x, x * 0.0 - y * 0.0], -1))  # lateral × up, as np.cross gives it


def soft_reach(d, reach, start):
    """Hip-ankle distance a leg actually takes: `d` up to `start` (a share of the reach), then
    easing exponentially towards the reach, C1 and never beyond it. Used for swinging legs so
    the knee slows down as it straightens instead of stopping dead ("soft IK")."""
    knee = start * reach
    room = np.maximum(reach - knee, 1e-9)
    eased = knee + room * (1.0 - np.exp(-np.maximum(d - knee, 0.0) / room))
    return np.where(d <= knee, d, eased)


def knee_position(leg: LegRest, hip, ankle, forward, soft=1.0):
    """Knee position for hip and ankle targets, the knee pointing towards `forward` (the foot's
    heading); also the leg's hinge axis, the hip-ankle direction, the distance the leg takes and
    whether the ankle is reached exactly. `soft` (< 1, per target) lets the leg ease into full
    extension from that share of its reach on (swing legs, see soft_reach)."""
    return two_bone(leg.thigh, leg.shin, leg.reach, hip, ankle, forward, soft)


def two_bone(a, b, reach, hip, ankle, forward, soft=1.0):
    """knee_position with the thigh, shin and reach given (scalars or arrays broadcasting with
    the targets' leading axes)."""
    hip, ankle, forward = (_parts(x) for x in (hip, ankle, forward))
    knee, u, w, dc, reached = two_bone_parts(a, b, reach, hip, ankle, forward, soft)
    hinge = np.stack([u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]], -1)
    return np.stack(knee, axis=-1), hinge, np.stack(u, axis=-1), dc, reached


def two_bone_parts(a, b, reach, hip, ankle, forward, soft=1.0):
    """two_bone on components (lists [x, y, z] of arrays; numpy broadcasts over a last axis of 3
    slowly, and the valley search calls this on every candidate sample): the knee's components,
    the unit hip-ankle direction u and the unit w across it towards `forward`, the distance the
    leg takes and whether the ankle is reached exactly."""
    a, b, reach = (np.asarray(x, float) for x in (a, b, reach))
    v = [ankle[i] - hip[i] for i in range(3)]
    d = np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    d_leg = soft_reach(d, reach, np.asarray(soft, float))
    reached = d_leg >= d - 1e-9
    dc = np.clip(d_leg, np.abs(a - b) + 1e-6, reach)
    inv = np.maximum(d, 1e-9)
    u = [c / inv for c in v]
    f = forward
    along = f[0] * u[0] + f[1] * u[1] + f[2] * u[2]
    w = [f[i] - along * u[i] for i in range(3)]  # towards forward, across hip-ankle
    length = np.maximum(np.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]), 1e-12)
    w = [c / length for c in w]
    cos_b = np.clip((a * a + dc * dc - b * b) / (2 * a * dc), -1.0, 1.0)
    sin_b = np.sqrt(1 - cos_b**2)
    knee = [hip[i] + a * (cos_b * u[i] + sin_b * w[i]) for i in range(3)]
    return knee, u, w, dc, reached


def _parts(x):
    """Components [x, y, z] of vectors (..., 3); a list of components as it is."""
    if isinstance(x, list):
        return x
    x = np.asarray(x, float)
    return [x[..., i] for i in range(3)]


def solve_leg(leg: LegRest, hip, ankle, forward, soft=1.0):
    """Knee position and thigh/shin rotations (rest -> world) for hip and ankle targets.

    Returns (knee, R_thigh, R_shin, reached) with `reached` False where the ankle was not
    reached exactly (out of reach, or eased); see knee_position.
    """
    hip, ankle, forward = (np.asarray(x, float) for x in (hip, ankle, forward))
    knee, hinge, u, dc, reached = knee_position(leg, hip, ankle, forward, soft)
    ankle_reached = hip + dc[..., None] * u
    thigh_dir = normalize(knee - hip)
    shin_dir = normalize(ankle_reached - knee)
    r_thigh = _frame(thigh_dir, hinge) @ leg.thigh_frame.T
    r_shin = _frame(shin_dir, hinge) @ leg.shin_frame.T
    return knee, r_thigh, r_shin, reached


def leg_angles(leg: LegRest, hip, knee, ankle, pelvis_rot, foot_rot):
    """(hip flexion, knee flexion, ankle dorsiflexion) in radians; knee and ankle are 0 at the
    rest pose.

    Hip flexion is the thigh's angle from the pelvis' down axis in its sagittal plane (forward
    positive), as a gait lab measures it: a rig whose rest thigh leans forward reads that lean at
    rest. Knee flexion is the angle between thigh and shank beyond the rest one; ankle
    dorsiflexion the shank's angle in the foot's sagittal plane beyond the rest one (toes
    towards the shin positive).
    """
    return leg_angles_axes(leg, hip, knee, ankle, *body_axes(pelvis_rot), *body_axes(foot_rot))


def body_axes(rotation):
    """World forward and up axes of bodies with the given rest -> world rotations."""
    return rotation @ REST_FORWARD, rotation @ REST_UP


def leg_angles_axes(leg, hip, knee, ankle, pelvis_fwd, pelvis_up, foot_fwd, foot_up):
    """leg_angles with the pelvis' and the foot's forward and up axes given (hot path: per
    component, as two_bone; hip, knee and ankle as vectors or as two_bone_parts' component
    lists); `leg` needs only knee_rest and ankle_rest (scalars or arrays)."""
    hip, knee, ankle = (_parts(x) for x in (hip, knee, ankle))
    thigh = _unit([knee[i] - hip[i] for i in range(3)])
    shank = _unit([ankle[i] - knee[i] for i in range(3)])
    hip_flex = np.arctan2(_dot(thigh, pelvis_fwd), -_dot(thigh, pelvis_up))
    knee_flex = np.arccos(np.clip(_dot(thigh, shank), -1.0, 1.0)) - leg.knee_rest
    ankle_dorsi = np.arctan2(-_dot(shank, foot_fwd), -_dot(shank, foot_up)) - leg.ankle_rest
    return hip_flex, knee_flex, ankle_dorsi


def _unit(v):
    """Components [x, y, z] divided by their length."""
    length = np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return [c / length for c in v]


def _dot(u, other):
    """Dot product of components [x, y, z] with components, or with vectors (..., 3)."""
    if not isinstance(other, list):
        other = np.asarray(other, float)
        other = [other[..., i] for i in range(3)]
    return u[0] * other[0] + u[1] * other[1] + u[2] * other[2]


def knee_hip_distance(leg: LegRest, knee_flexion):
    """Hip-ankle distance for a knee flexion (radians): law of cosines."""
    a, b = leg.thigh, leg.shin
    return np.sqrt(a * a + b * b + 2 * a * b * np.cos(knee_flexion + leg.knee_rest))
