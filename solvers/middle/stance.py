"""Stance foot trajectory (paper §5.1).

The support phase starts at heel strike with the foot at the place-on angle θ1 to the ground;
the foot rotates about the heel to foot-flat, stays flat, and after heel-off rotates about the
ball (the metatarsophalangeal joint, so the toe segment stays flat and planted) to the lift-off
angle θ2 at toe-off. Between the events the foot-ground angle is interpolated linearly (its
corners rounded over a few hundredths of a second so foot and toe do not snap); the push-off
has one more event, the other foot's heel strike, so the heel rises slowly at first and fast in
pre-swing as in normal gait.
Angles are against the local surface (slopes, treads), whose frame comes from the plan.

Two stages give θ1 and θ2 (figure 3): a symmetric compass gait first (legs straight, ankle
neutral: θ0 = asin(L/2 / leg)); once the pelvis is known, the angles are refined so that at heel
strike and toe-off the ankle sits at the user's ankle angle (neutral by default, [37]), the hip and
knee following from inverse kinematics, the landing knee no straighter than LANDING_KNEE allows.
The same stage samples the trailing heel's rise the leg's reach needs from heel-off to toe-off
(§6.1, Saunders' foot and ankle determinant): the foot angle is the lower of it and the profile.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..high.planner import Plan
from ..shared.ik import knee_direction, knee_hip_distance, legs_by_side, two_bone_parts
from ..shared.skeleton import SIDES, RigGeometry
from ..shared.transforms import about_point, body_rotation, norm, rot_x, rotate, surface_angles

REACH_MARGIN = 0.99  # contact events keep the leg this far inside its reach
# At heel strike the knee is nearly straight (normative about 5°, Schwartz et al. 2008): the
# place-on angle keeps the landing leg no longer than this knee flexion allows.
LANDING_KNEE = np.radians(8.0)
# The heel rises slowly at first: at the other foot's heel strike the foot has reached a tenth of
# its lift-off angle (about 6° at 50 % of the cycle, unless the reach needs more); the rest comes
# in pre-swing (a faster early rise bent the knee in terminal stance beyond the norm's 6-10°).
PUSH_AT_OPPOSITE_STRIKE = 0.1
TRAILING_KNEE = np.radians(6.0)  # the trailing knee the heel rise keeps in terminal stance
# the steepest heel strike (toes up): on level ground about the 20-25° of normal gait (a steeper
# one plantarflexes too far in the heel rocker), elsewhere what stairs and slopes need
PLACE_ON_MAX = np.radians(25.0)
PLACE_ON_MAX_CLIMBING = np.radians(35.0)
LEVEL_SLOPE = np.radians(3.0)
LEVEL_RISE = 0.02  # m
RISE_SAMPLES = 24
CORNER = 0.01  # s: half-width of the rounded corners between linear pieces


def level_steps(plan: Plan, trail, lead) -> np.ndarray:
    """True for steps between two footprints on the same level plane (no stair edge, no rise, a
    surface within LEVEL_SLOPE of horizontal): there the level-walking rules hold (the summit's
    place, the valley's depth and the landing knee); stairs and slopes keep their own shape."""
    flat = plan.normal[:, 2] >= np.cos(LEVEL_SLOPE)
    same = np.abs(plan.position[lead, 2] - plan.position[trail, 2]) < LEVEL_RISE
    edge = plan.crosses_edge[lead] | plan.crosses_edge[trail]
    return flat[lead] & flat[trail] & same & ~edge


def _round_ramp(x, delta):
    """max(x, 0) with its corner rounded by a parabola over [-delta, delta]; and its slope."""
    delta = np.maximum(delta, 1e-9)
    inner = (x + delta) ** 2 / (4 * delta)
    value = np.where(x <= -delta, 0.0, np.where(x >= delta, x, inner))
    slope = np.where(x <= -delta, 0.0, np.where(x >= delta, 1.0, (x + delta) / (2 * delta)))
    return value, slope


@dataclass
class FootRest:
    """Rest points of one foot: sole origin under the ankle, heel, ball joint, toe tip, ankle."""

    origin: np.ndarray
    heel: np.ndarray
    mtp: np.ndarray
    ball: np.ndarray  # sole point under the MTP joint (on the toe segment)
    toe: np.ndarray
    ankle: np.ndarray

    @classmethod
    def of(cls, rig: RigGeometry, side: str) -> FootRest:
        ankle = rig.joint("ankle", side)
        sole = rig.sole_points(side)
        origin = np.array([ankle[0], ankle[1], rig.sole_z])
        return cls(origin, sole["heel"], rig.joint("ball", side), sole["ball"], sole["toe"], ankle)


@dataclass
class StanceModel:
    """Per-footprint surface frame and foot angles; evaluates foot and toe transforms."""

    plan: Plan
    feet: tuple  # FootRest for L, R
    yaw: np.ndarray
    pitch: np.ndarray
    roll: np.ndarray
    place_on: np.ndarray  # θ1 per footprint (radians)
    lift_off: np.ndarray  # θ2 per footprint (radians, positive = heel up)
    rise: np.ndarray | None = None  # (n, RISE_SAMPLES) heel-up angle reach needs, heel-off to toe-off

    @classmethod
    def compass(cls, plan: Plan, rig: RigGeometry, max_angle=np.radians(35)) -> StanceModel:
        """Stage 1: symmetric compass gait."""
        pitch, roll = surface_angles(plan.normal, plan.heading)
        leg = rig.thigh_length + rig.shin_length
        steps = np.abs(np.diff(plan.s))
        theta = np.arcsin(np.clip(0.5 * steps / leg, 0.0, np.sin(max_angle)))
        n = len(plan)
        place_on, lift_off = np.zeros(n), np.zeros(n)
        place_on[1:] = theta
        lift_off[:-1] = theta
        place_on[:2] = 0.0  # standing start: no heel strike
        feet = tuple(FootRest.of(rig, side) for side in SIDES)
        return cls(plan, feet, plan.heading.copy(), pitch, roll, place_on, lift_off)

    # --- evaluation --------------------------------------------------------------------------
    def _push_knot(self, k, ho):
        """Time and share of the lift-off angle of the push-off's middle event: the other foot's
        heel strike (opposite initial contact), or none (share 0 at heel-off) if it is not
        inside the push-off."""
        p = self.plan
        to = p.toe_off[k]
        nxt = np.minimum(np.asarray(k) + 1, len(p) - 1)
        t_knot = p.heel_strike[nxt]
        inside = np.isfinite(to) & (t_knot > ho) & (t_knot < to)
        return np.where(inside, t_knot, ho), np.where(inside, PUSH_AT_OPPOSITE_STRIKE, 0.0)

    def _profiles(self, k, t, events=None):
        """Heel-rocker share r(t) of θ1 and push-off share q(t) of θ2, with time derivatives.

        Linear between the events as in the paper, with each corner but heel strike rounded over
        a few hundredths of a second (parabolic blends), so foot and toe do not snap at foot-flat,
        heel-off or the other foot's heel strike; toe-off keeps the last rate, which the swing
        continues."""
        p = self.plan
        hs, ff, ho, to = p.heel_strike[k], p.foot_flat[k], p.heel_off[k], p.toe_off[k]
        if events is not None:  # trial event times (foot flat, heel off), broadcast with k
            ff, ho = events
        tk, share = self._push_knot(k, ho)
        with np.errstate(invalid="ignore", divide="ignore"):
            t_rock = np.where(ff > hs, ff - hs, 1.0)
            d_rock_corner = np.minimum(CORNER, 0.3 * t_rock)
            ramp_ff, dramp_ff = _round_ramp(t - ff, d_rock_corner)
            rock = np.clip(1.0 - (t - hs) / t_rock + ramp_ff / t_rock, 0.0, 1.0)
            d_rock = np.where((t >= hs) & (ff > hs), (-1.0 + dramp_ff) / t_rock, 0.0)
            finite = np.isfinite(to)
            has_knot = tk > ho
            h1 = np.where(has_knot, tk - ho, 1.0)
            h2 = np.where(finite, to - np.where(has_knot, tk, ho), 1.0)
            s1 = np.where(has_knot, share / h1, 0.0)
            s2 = (1.0 - share) / h2
            r_ho, dr_ho = _round_ramp(t - ho, np.minimum(CORNER, 0.3 * h1))
            r_tk, dr_tk = _round_ramp(t - tk, np.minimum(CORNER, 0.3 * np.minimum(h1, h2)))
            push = np.where(has_knot, s1 * r_ho + (s2 - s1) * r_tk, s2 * r_ho)
            d_push = np.where(has_knot, s1 * dr_ho + (s2 - s1) * dr_tk, s2 * dr_ho)
        push = np.where(finite, np.clip(push, 0.0, 1.0), 0.0)
        d_push = np.where(finite & (t < to), d_push, 0.0)
        return rock, d_rock, push, d_push, ff, ho

    def angle(self, k, t, events=None):
        """Foot-ground angle φ (toe up positive) of footprint(s) k at time(s) t, during stance
        (with the plan's events, or trial (foot flat, heel off) times)."""
        rock, _, push, _, ff, ho = self._profiles(k, t, events)
        pushed = -self.lift_off[k] * push
        if self.rise is not None:  # the heel rises at least as fast as the reach needs
            pushed = np.minimum(pushed, self._needed(k, t, ho))
        return np.where(t < ff, self.place_on[k] * rock, np.where(t > ho, pushed, 0.0))

    def _needed(self, k, t, ho):
        """The reach-driven heel-up angle of footprint(s) k at time(s) t (see reach_rise)."""
        to = self.plan.toe_off[k]
        q = self.rise.shape[1] - 1
        with np.errstate(invalid="ignore"):
            x = np.clip(np.nan_to_num((t - ho) / (to - ho), nan=0.0, posinf=0.0, neginf=0.0), 0.0, 1.0) * q
        i = np.minimum(np.floor(x).astype(int), q - 1)
        w = x - i
        return (1.0 - w) * self.rise[k, i] + w * self.rise[k, i + 1]

    def angle_rate(self, k, t):
        """dφ/dt at time t (used for C1 joins with the swing)."""
        _, d_rock, push, d_push, ff, ho = self._profiles(k, t)
        pushing = -self.lift_off[k] * d_push
        if self.rise is not None:  # where the reach-driven rise leads, its (one-sided) rate
            h = 1e-5
            needed = self._needed(k, t, ho)
            lead = needed < -self.lift_off[k] * push
            pushing = np.where(lead, (needed - self._needed(k, t - h, ho)) / h, pushing)
        return np.where(t < ff, self.place_on[k] * d_rock, np.where(t > ho, pushing, 0.0))

    def plane_rotation(self, k):
        if getattr(self, "_planes", None) is None or len(self._planes) != len(self.yaw):
            self._planes = body_rotation(self.yaw, self.pitch, self.roll)
        return self._planes[k]

    def _rest(self, k, name):
        """Rest point `name` of footprint(s) k's foot (origin, heel, mtp, ankle; arm: the ankle
        from the heel and from the ball joint; pivot: those from the origin), from per-footprint
        tables made once."""
        tables = getattr(self, "_tables", None)
        if tables is None or len(tables["origin"]) != len(self.plan):
            left = (self.plan.side == 0)[:, None]
            names = ("origin", "heel", "mtp", "ankle")
            tables = {n: np.where(left, getattr(self.feet[0], n), getattr(self.feet[1], n)) for n in names}
            pivots = np.stack([tables["heel"], tables["mtp"]], 1)
            tables["arm"] = tables["ankle"][:, None] - pivots
            tables["pivot"] = pivots - tables["origin"][:, None]
            self._tables = tables
        return tables[name][np.asarray(k)]

    def transforms(self, k, phi):
        """(T_foot, T_toe) rest -> world for footprint(s) k with foot angle(s) φ: the foot is the
        footprint's plane rotation times a pitch about its rest lateral axis (rot_x(-φ)), pivoting
        about the heel (φ >= 0) or the ball joint (φ < 0); the toe stays flat while φ < 0."""
        k = np.asarray(k)
        origin_rest, heel, mtp = (self._rest(k, n) for n in ("origin", "heel", "mtp"))
        plane = self.plane_rotation(k)
        origin = self.plan.position[k]
        r_foot = plane @ rot_x(-np.asarray(phi, float))
        pivot = np.where((phi >= 0)[..., None], heel, mtp)
        pivot_w = origin + rotate(plane, pivot - origin_rest)
        t_foot = about_point(r_foot, pivot, pivot_w)
        mtp_w = origin + rotate(plane, mtp - origin_rest)
        t_toe_flat = about_point(plane, mtp, mtp_w)
        t_toe = np.where((phi < 0)[..., None, None], t_toe_flat, t_foot)
        return t_foot, t_toe

    def ankle(self, k, phi):
        """World ankle of footprint(s) k at foot angle(s) φ, k broadcasting with φ (the
        transforms' hot path)."""
        k, phi = np.asarray(k), np.asarray(phi, float)
        arm, pivot = self._rest(k, "arm"), self._rest(k, "pivot")  # gathered at k's own shape
        about_ball = (phi < 0)[..., None]  # pivot: heel (φ >= 0) or ball joint
        r = np.where(about_ball, arm[..., 1, :], arm[..., 0, :])
        c, s = np.cos(phi), np.sin(phi)  # rot_x(-φ) applied to r
        pitched = np.stack([r[..., 0], c * r[..., 1] + s * r[..., 2], -s * r[..., 1] + c * r[..., 2]], -1)
        local = np.where(about_ball, pivot[..., 1, :], pivot[..., 0, :]) + pitched
        return self.plan.position[k] + (self.plane_rotation(k) @ local[..., None])[..., 0]

    def hip_terms(self, k, hip):
        """For a hip fixed at `hip` while footprint(s) k's foot turns: per pivot (heel, ball
        joint; last axis) the terms (a, b, c) of the squared hip-ankle distance
        a + b cos φ + c sin φ (the ankle runs on a circle about the pivot in the foot's
        sagittal plane). The reach searches try many angles for one hip."""
        k = np.asarray(k)
        arm, pivot = self._rest(k, "arm"), self._rest(k, "pivot")  # (..., 2, 3)
        away = hip - self.plan.position[k]
        q = np.einsum("...ji,...j->...i", self.plane_rotation(k), away)  # hip in the plane's frame
        e = q[..., None, :] - pivot
        a = (e * e).sum(-1) + (arm * arm).sum(-1) - 2 * e[..., 0] * arm[..., 0]
        b = -2 * (e[..., 1] * arm[..., 1] + e[..., 2] * arm[..., 2])
        c = -2 * (e[..., 1] * arm[..., 2] - e[..., 2] * arm[..., 1])
        return a, b, c

    @staticmethod
    def distance2(terms, phi):
        """Squared hip-ankle distance at foot angle(s) φ from hip_terms (pivot: heel for φ >= 0,
        ball joint for φ < 0)."""
        ball = phi < 0
        a, b, c = (np.where(ball, t[..., 1], t[..., 0]) for t in terms)
        return a + b * np.cos(phi) + c * np.sin(phi)

    # --- contact events driven by reach ------------------------------------------------------
    def with_reach_events(self, legs, hip_at, samples: int = 24, candidates: int = 24) -> StanceModel:
        """Move each footprint's heel-off earlier and foot-flat later where the leg could not
        otherwise reach the ankle: the heel rises when the hip has moved too far ahead for a
        flat foot, and the foot comes flat only once the hip is near enough (the paper's event
        times with linear interpolation between them, the times chosen by reach). Returns a
        model on a copy of the plan with the adjusted events."""
        p = self.plan
        heel_off, foot_flat = p.heel_off.copy(), p.foot_flat.copy()
        pushing = np.nonzero(np.isfinite(p.toe_off) & np.isfinite(p.heel_off))[0]
        if len(pushing):
            heel_off[pushing] = self._latest_event(legs, hip_at, pushing, samples, candidates, "push")
        landing = np.nonzero(p.foot_flat > p.heel_strike)[0]
        if len(landing):
            foot_flat[landing] = self._latest_event(legs, hip_at, landing, samples, candidates, "land")
        plan = replace(p, heel_off=heel_off, foot_flat=foot_flat)
        return replace(self, plan=plan)

    def _latest_event(self, legs, hip_at, k, samples, candidates, which):
        """Heel-off: the latest time in [mid-stance, planned heel-off] for which the leg reaches
        the ankle all the way to toe-off. Foot-flat: the earliest time in [planned foot-flat,
        mid-stance] for which it reaches from heel strike on."""
        p = self.plan
        hs, to = p.heel_strike[k], p.toe_off[k]
        mid = np.where(np.isfinite(to), 0.5 * (hs + to), p.foot_flat[k] + 0.3)
        if which == "push":
            lo, hi = mid, p.heel_off[k]
            options = hi[:, None] - (hi - lo)[:, None] * np.linspace(0.0, 1.0, candidates)  # latest first
            span_a, span_b = lo, to
        else:
            lo, hi = p.foot_flat[k], np.maximum(mid, p.foot_flat[k])
            options = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, candidates)  # earliest first
            span_a, span_b = hs, hi
        t = span_a[:, None] + (span_b - span_a)[:, None] * np.linspace(0.0, 1.0, samples)
        hip, _ = hip_at(np.repeat(k, samples), t.ravel())
        hip = hip.reshape(len(k), 1, samples, 3)
        reach = REACH_MARGIN * legs_by_side(legs, p.side[k]).reach
        # every candidate at once: (footprints, candidates, samples), by broadcasting
        kk, tt, trial = k[:, None, None], t[:, None, :], options[:, :, None]
        events = (p.foot_flat[kk], trial) if which == "push" else (trial, p.heel_off[kk])
        terms = tuple(t[:, None] for t in self.hip_terms(k[:, None], hip[:, 0]))
        excess = np.sqrt(np.max(self.distance2(terms, self.angle(kk, tt, events)), axis=-1)) - reach[:, None]
        ok = excess <= 1e-9
        # the first feasible option; where none is, the one that overreaches least
        pick = np.where(ok.any(axis=1), np.argmax(ok, axis=1), np.argmin(excess, axis=1))
        return options[np.arange(len(k)), pick]

    # --- stage 2 -----------------------------------------------------------------------------
    def refined(self, legs, hip_at, ankle_place_on=0.0, ankle_lift_off=0.0):
        """Stage 2: θ1, θ2 such that the ankle angle at heel strike / toe-off equals the given
        values (radians) with the hip where the pelvis curve puts it. `hip_at(k, t)` returns
        (hip position, pelvis rotation) of footprint k's leg at time t."""
        p = self.plan
        n = len(p)
        place_on, lift_off = self.place_on.copy(), self.lift_off.copy()
        landing = np.arange(2, n)
        leaving = np.nonzero(np.isfinite(p.toe_off))[0]
        stairs = p.crosses_edge
        if len(landing):
            level = level_steps(p, landing - 1, landing)
            bounds = np.where(
                stairs[landing], np.radians(8.0), np.where(level, PLACE_ON_MAX, PLACE_ON_MAX_CLIMBING)
            )
            straight = np.array([knee_hip_distance(leg, LANDING_KNEE) / leg.reach for leg in legs])
            place_on[landing] = self._solve(
                legs,
                hip_at,
                landing,
                p.heel_strike[landing],
                ankle_place_on,
                0.0,
                bounds,
                straight[p.side[landing]][:, None],
            )
        if len(leaving):
            lift_off[leaving] = -self._solve(
                legs,
                hip_at,
                leaving,
                p.toe_off[leaving],
                ankle_lift_off,
                -np.radians(75.0),
                0.0,
                REACH_MARGIN,
            )
        refined = replace(self, place_on=place_on, lift_off=lift_off)
        return replace(refined, rise=refined.reach_rise(legs, hip_at))

    def reach_rise(self, legs, hip_at, samples: int = RISE_SAMPLES):
        """The trailing heel's rise the leg's reach needs (§6.1, Saunders' foot and ankle
        determinant: heel rise and plantarflexion lengthen the trailing leg, so the pelvis need
        not come down for it): per footprint, at `samples` times from heel-off to toe-off, the
        foot angle (<= 0) at which the hip is the length of a TRAILING_KNEE knee from the ankle,
        0 where the flat foot is near enough. The stance angle is the lower of it and the
        push-off profile."""
        p = self.plan
        table = np.zeros((len(p), samples))
        k = np.nonzero(np.isfinite(p.toe_off) & np.isfinite(p.heel_off))[0]
        if not len(k):
            return table
        u = np.linspace(0.0, 1.0, samples)
        t = p.heel_off[k][:, None] + (p.toe_off[k] - p.heel_off[k])[:, None] * u
        kk = np.repeat(k[:, None], samples, axis=1)
        hip, _ = hip_at(kk.ravel(), t.ravel())
        hip = hip.reshape(len(k), samples, 3)
        d = np.array([knee_hip_distance(leg, TRAILING_KNEE) for leg in legs])[p.side[k]][:, None]
        table[k] = self._heel_up_for(kk, hip, d, -self.lift_off[k][:, None])
        return table

    def _heel_up_for(self, k, hip, d, lowest, iterations: int = 18):
        """Foot angles (<= 0, >= `lowest`) of footprints k rotating about the ball joint until
        the ankle is at distance `d` from `hip` (0 where the flat foot already is; `lowest` where
        even that is too far): bisection, vectorised over every target."""
        k, d, lowest = np.broadcast_arrays(np.asarray(k), np.asarray(d, float), np.asarray(lowest, float))
        terms, d2 = self.hip_terms(k, hip), d * d
        far = self.distance2(terms, np.zeros(k.shape)) > d2
        lo, hi = lowest.copy(), np.zeros(k.shape)
        for _ in range(iterations):
            mid = 0.5 * (lo + hi)
            too_far = self.distance2(terms, mid) > d2
            hi = np.where(too_far, mid, hi)
            lo = np.where(too_far, lo, mid)
        return np.where(far, hi, 0.0)

    def _solve(self, legs, hip_at, k, t, target, lo, hi, margin, grid=48, refinements=1):
        """φ in [lo, hi] with the ankle dorsiflexion at `target`, among the angles at which the
        leg reaches the ankle (tilting the foot about the heel or ball brings the ankle nearer
        the hip, so reachability bounds φ on one side); the reachable angle closest to the target
        if there is no root. Solved on a grid refined around the answer (vectorised)."""
        lo = np.broadcast_to(np.asarray(lo, float), k.shape).copy()
        hi = np.broadcast_to(np.asarray(hi, float), k.shape).copy()
        hip, _ = hip_at(k, t)
        h = hip[:, None]
        hip_c = [h[..., i] for i in range(3)]
        leg = legs_by_side(legs, self.plan.side[k][:, None])
        rows = np.arange(len(k))
        # the foot turns about its lateral axis: the knee's direction stays its plane's, and its
        # forward and up axes are -cos φ·y + sin φ·z and cos φ·z + sin φ·y of the plane (y, z)
        plane = self.plane_rotation(k)[:, None]
        forward = [knee_direction(plane)[..., i] for i in range(3)]
        y, z = ([plane[..., i, j] for i in range(3)] for j in (1, 2))

        def measure(phi):  # phi (n, G) -> residual, overreach (n, G)
            ankle_v = self.ankle(k[:, None], phi)
            ankle = [ankle_v[..., i] for i in range(3)]
            knee = two_bone_parts(leg.thigh, leg.shin, leg.reach, hip_c, ankle, forward)[0]
            shank = [ankle[i] - knee[i] for i in range(3)]
            on_y = shank[0] * y[0] + shank[1] * y[1] + shank[2] * y[2]
            on_z = shank[0] * z[0] + shank[1] * z[1] + shank[2] * z[2]
            c, s = np.cos(phi), np.sin(phi)
            dorsi = np.arctan2(c * on_y - s * on_z, -(c * on_z + s * on_y)) - leg.ankle_rest  # as leg_angles
            return dorsi - target, norm(h - ankle_v) - margin * leg.reach

        best = 0.5 * (lo + hi)
        for _ in range(refinements + 1):
            phi = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, grid)
            resid, over = measure(phi)
            ok = over <= 0
            # a root: consecutive reachable samples with opposite residual signs
            crossing = ok[:, :-1] & ok[:, 1:] & (np.sign(resid[:, :-1]) != np.sign(resid[:, 1:]))
            cost = np.where(ok, np.abs(resid), np.inf)
            j = np.argmin(cost, axis=1)
            if crossing.any():
                c = np.argmax(crossing, axis=1)
                r0, r1 = resid[rows, c], resid[rows, c + 1]
                root = phi[rows, c] + (phi[rows, c + 1] - phi[rows, c]) * r0 / np.where(
                    r0 != r1, r0 - r1, 1.0
                )
                best = np.where(crossing.any(axis=1), root, phi[rows, j])
            else:
                best = phi[rows, j]
            # nothing reachable: the nearest-to-reach end of the interval
            none = ~ok.any(axis=1)
            best = np.where(none, phi[rows, np.argmin(over, axis=1)], best)
            step = (hi - lo) / (grid - 1)
            lo, hi = np.maximum(best - step, lo), np.minimum(best + step, hi)
        return best
