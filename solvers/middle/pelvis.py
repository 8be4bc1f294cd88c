"""Pelvis trajectory (paper §5.2): summits at mid-stance, optimised valleys, Bézier segments,
eq. 4 re-timing.

The pelvis reference point is the midpoint of the hip joints. Its curve lives in route
coordinates (s along the route, lateral offset, height), so it follows the drawn route through
turns. Keys, in time order: standing start, then alternately MS (mid-stance of each single
support) and MDS (mid double support, halfway in time between two MSs), then the standing end.

* Summit (MS): above the stance foot (the hip a little ahead of the ankle on level ground, towards
  the ball on stairs and slopes), at the height where the support knee has the
  "knee at mid-stance" flexion (bounciness).
* Valley (MDS): anywhere in area A between the two summits, placed by the eq. 3 search
  (valley.py); here it starts halfway between them.
* Segments: cubic Béziers between keys whose handles give C1 joins, in shape (collinear control
  points) and in time; each is re-timed by eq. 4 with the generic pelvis profile.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..high.planner import Plan
from ..low.determinants import END, MDS, MS, START, Determinants
from ..shared.curves import Profile, cubic, handles
from ..shared.ik import knee_hip_distance
from ..shared.skeleton import SIDE_SIGN, RigGeometry
from ..shared.transforms import body_rotation, rotate
from .stance import StanceModel, level_steps

# where along the stance foot (heel 0, toe 1) the summit lies: on level ground with the hip a
# little ahead of the ankle, as in normal gait at mid-stance (Schwartz et al. 2008: hip ~11°,
# knee ~10°, ankle ~9° dorsiflexed at 30 % of the cycle); on stairs and slopes further on, towards
# the ball, which lets the leading leg reach the next tread
SUMMIT_ALONG_FOOT = 0.57
SUMMIT_ALONG_FOOT_CLIMBING = 0.8
STANDING_KNEE = np.radians(2.0)  # not locked straight: a locked knee is a singular pose


@dataclass
class PelvisKeys:
    t: np.ndarray
    s: np.ndarray
    lat: np.ndarray
    z: np.ndarray
    kind: np.ndarray
    foot: np.ndarray  # support footprint (MS) / leading footprint (MDS); -1 at the ends
    side: np.ndarray  # +1 left, -1 right, 0 at the ends


class PelvisCurve:
    """Chain of cubic Béziers through the keys in (s, lateral, z), re-timed by eq. 4."""

    def __init__(self, keys: PelvisKeys, profile: Profile, g_ms: float, g_mds: float):
        self.keys, self.profile = keys, profile
        k = keys
        n = len(k.t)
        pos = np.column_stack([k.s, k.lat, k.z])
        vel = np.zeros((n, 3))
        ms = np.nonzero(k.kind == MS)[0]
        # MS: neighbouring summits (or the standing ends) set the slope; lateral extreme
        anchors = np.concatenate([[0], ms, [n - 1]])
        a, b = anchors[:-2], anchors[2:]
        dt = k.t[b] - k.t[a]
        vel[ms, 0] = g_ms * (k.s[b] - k.s[a]) / dt
        vel[ms, 2] = (k.z[b] - k.z[a]) / dt
        i = np.nonzero(k.kind == MDS)[0]
        dt = k.t[i + 1] - k.t[i - 1]
        vel[i, 0] = g_mds * (k.s[i + 1] - k.s[i - 1]) / dt
        vel[i, 1] = 0.5 * np.pi * (k.lat[i + 1] - k.lat[i - 1]) / dt
        vel[i, 2] = (k.z[i + 1] - k.z[i - 1]) / dt
        phases = np.zeros((n - 1, 2))
        phases[:, 1] = 1.0
        into = (k.kind[:-1] == MS) & (k.kind[1:] == MDS)  # the first half of a double support
        out = (k.kind[:-1] == MDS) & (k.kind[1:] == MS)  # and the second
        phases[into] = (0.0, 0.5)
        phases[out] = (0.5, 1.0)
        linear = ~(into | out)
        s0, s1 = np.ones(n - 1), np.ones(n - 1)
        if (~linear).any():
            s0[~linear], s1[~linear] = profile.end_slopes(phases[~linear, 0], phases[~linear, 1])
        dur = np.diff(k.t)
        p1, p2 = handles(pos[:-1], vel[:-1], pos[1:], vel[1:], dur, s0, s1)
        self.control = np.stack([pos[:-1], p1, p2, pos[1:]], axis=1)  # (n-1, 4, 3)
        self.phases, self.linear = phases, linear

    def locate(self, t):
        """Segment index and Bézier parameter for times t."""
        kt = self.keys.t
        t = np.clip(np.asarray(t, float), kt[0], kt[-1])
        i = np.clip(np.searchsorted(kt, t, side="right") - 1, 0, len(kt) - 2)
        tau = (t - kt[i]) / (kt[i + 1] - kt[i])
        u = np.where(self.linear[i], tau, self.profile.retime(self.phases[i, 0], self.phases[i, 1], tau))
        return i, u

    def evaluate(self, t):
        """(s, lateral, z) at times t: shape t.shape + (3,)."""
        return self.point(*self.locate(t))

    def point(self, i, u):
        """(s, lateral, z) on segments i at Bézier parameters u (as `locate` gives them)."""
        c = self.control[i]
        return cubic(c[..., 0, :], c[..., 1, :], c[..., 2, :], c[..., 3, :], u)


@dataclass
class PelvisModel:
    """The pelvis: its curve, orientation (gait determinants) and world transforms."""

    curve: PelvisCurve
    determinants: Determinants
    plan: Plan
    hip_center: np.ndarray  # rest
    hip_offsets: np.ndarray  # (2, 3) rest hip joints minus hip centre, L and R

    def state(self, t):
        """World pelvis point (..., 3), rotation (..., 3, 3) and route coordinates at t."""
        slz = self.curve.evaluate(t)
        return self.world(slz, t), slz

    def world(self, slz, t):
        path = self.plan.path
        xy = path.to_world_xy(slz[..., 0], slz[..., 1])
        pos = np.concatenate([xy, slz[..., 2:3]], axis=-1)
        yaw = path.heading(slz[..., 0]) + self.determinants.yaw_offset(t)
        rot = body_rotation(yaw, 0.0, self.determinants.roll(t))
        return pos, rot

    def hips(self, pos, rot):
        """(..., 2, 3) world hip joints for pelvis points and rotations."""
        return pos[..., None, :] + np.einsum("...ij,kj->...ki", rot, self.hip_offsets)


def build_keys(plan: Plan, stance: StanceModel, rig: RigGeometry, legs, style, dets_for) -> PelvisKeys:
    """Standing ends and the summits (MS), with MDS keys placed at a provisional mid position."""
    keys = _key_layout(plan, style)
    _set_heights(keys, plan, stance, rig, legs, style, dets_for(keys))
    return keys


def _key_layout(plan: Plan, style) -> PelvisKeys:
    """Times, route positions and lateral offsets of every key (heights still 0)."""
    n = len(plan)
    if n < 4:
        raise ValueError("a plan needs its standing start and end")
    hs, to = plan.heel_strike, plan.toe_off
    ms_feet = np.arange(1, n - 1)
    ms_t = 0.5 * (to[ms_feet - 1] + hs[ms_feet + 1])
    # over the stance foot (SUMMIT_ALONG_FOOT), except the last summit, where the walker slows
    # down into standing
    level = level_steps(plan, ms_feet - 1, ms_feet) & level_steps(plan, ms_feet, ms_feet + 1)
    level[0] = False  # the first step out of standing keeps the hip further on, as it speeds up
    along = np.where(level, SUMMIT_ALONG_FOOT, SUMMIT_ALONG_FOOT_CLIMBING)
    ms_s = plan.s[ms_feet] + plan.foot.heel + along * (plan.foot.toe - plan.foot.heel)
    ms_s[-1] = plan.s[-2] - 0.15 * (plan.s[-2] - plan.s[-3])
    ms_s = np.maximum.accumulate(np.minimum(ms_s, plan.s[-1]))
    side = SIDE_SIGN[plan.side]
    amp = style.lateral_displacement * style.lateral_scale
    count = 2 + len(ms_feet) + (len(ms_feet) - 1)
    t = np.empty(count)
    kind = np.empty(count, int)
    foot = np.full(count, -1)
    t[0], kind[0] = 0.0, START
    t[-1], kind[-1] = plan.end_time, END
    t[1:-1:2], kind[1:-1:2], foot[1:-1:2] = ms_t, MS, ms_feet
    t[2:-1:2], kind[2:-1:2], foot[2:-1:2] = 0.5 * (ms_t[:-1] + ms_t[1:]), MDS, ms_feet[1:]
    key_side = np.where(foot >= 0, side[np.maximum(foot, 0)], 0.0)
    s = np.empty(count)
    lat = np.zeros(count)
    s[0], s[-1] = plan.s[0], plan.s[-1]
    s[1:-1:2], lat[1:-1:2] = ms_s, side[ms_feet] * amp
    s[2:-1:2] = 0.5 * (ms_s[:-1] + ms_s[1:])
    return PelvisKeys(t, s, lat, np.zeros(count), kind, foot, key_side)


def _set_heights(keys: PelvisKeys, plan: Plan, stance, rig, legs, style, dets):
    """Summit heights: the support hip at the mid-stance knee-flexion distance from the flat
    ankle, at mid-stance and still when the heel starts to rise (the pelvis has moved on by then;
    the lower of the two keeps the leg within reach while the foot is flat); the standing ends
    with nearly straight knees; each valley provisionally at its lower summit."""
    n, kind, foot = len(plan), keys.kind, keys.foot
    count = len(keys.t)
    knee_ms = np.radians(style.knee_stance)
    ms_idx = np.nonzero(kind == MS)[0]
    leg_side, ms_foot = plan.side[foot[ms_idx]], foot[ms_idx]
    at_ms = _support_height(plan, stance, rig, legs, dets, keys, ms_idx, leg_side, ms_foot, knee_ms)
    ahead = PelvisKeys(keys.t.copy(), keys.s.copy(), keys.lat, keys.z, kind, foot, keys.side)
    lag = np.maximum(plan.heel_off[ms_foot] - keys.t[ms_idx], 0.0)
    ahead.s[ms_idx] = np.minimum(keys.s[ms_idx] + plan.gait.speed * lag, plan.s[-1])
    ahead.t[ms_idx] = keys.t[ms_idx] + lag
    at_heel_off = _support_height(plan, stance, rig, legs, dets, ahead, ms_idx, leg_side, ms_foot, knee_ms)
    keys.z[ms_idx] = np.minimum(at_ms, at_heel_off)
    # the standing ends: the lower of the two legs' heights with nearly straight knees
    ends, feet = np.array([0, 0, count - 1, count - 1]), np.array([0, 1, n - 2, n - 1])
    z_end = _support_height(plan, stance, rig, legs, dets, keys, ends, plan.side[feet], feet, STANDING_KNEE)
    keys.z[ends[::2]] = np.minimum(z_end[::2], z_end[1::2])
    keys.z[2:-1:2] = np.minimum(keys.z[1:-2:2], keys.z[3::2])


def _support_height(plan, stance, rig, legs, dets, keys, idx, leg_side, foot, knee_flexion):
    """Pelvis height at keys `idx` putting the hip of `leg_side` at the distance that gives
    `knee_flexion` to the flat foot on footprint `foot`."""
    path = plan.path
    t = keys.t[idx]
    xy = path.to_world_xy(keys.s[idx], keys.lat[idx])
    rot = body_rotation(path.heading(keys.s[idx]) + dets.yaw_offset(t), 0.0, dets.roll(t))
    offset = rotate(rot, rig.hip_offsets[leg_side])
    ankle = stance.ankle(foot, np.zeros(len(idx)))
    d = np.array([float(knee_hip_distance(leg, knee_flexion)) for leg in legs])[leg_side]
    horiz = np.linalg.norm(xy + offset[:, :2] - ankle[:, :2], axis=-1)
    hip_z = ankle[:, 2] + np.sqrt(np.maximum(d * d - horiz * horiz, (0.5 * d) ** 2))
    return hip_z - offset[:, 2]
