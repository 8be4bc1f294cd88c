"""Swing foot trajectory (paper §5.3).

In world coordinates, from lift-off at footprint n to heel strike at footprint n + 2.

* Along the ground the ankle progresses by the generic swing profile (eq. 4, Appendix B: slow at
  lift-off and heel strike, fastest in mid-swing), corrected at the ends so the velocity continues
  the stance foot's rotation (about the ball at lift-off, about the heel at strike); at heel
  strike it also comes in along the leg as fast as the hip closes in, so the landing leg never
  overreaches (and pulls the pelvis down) just before contact.
* Its height is a chain of cubic Bézier segments (written in Hermite form) through two in-between
  points: the fold point, 25 % into the swing, where normal gait folds the knee most (about 60°
  at 72 % of the cycle, Winter) and the foot is highest; and the low point, 60 % in, where the
  toe passes closest to the ground (minimum toe clearance).
* Collision avoidance first, least energy second: the in-between points are raised until toe,
  ball, heel and mid-sole clear the terrain under them by the clearance margin along the whole
  curve, the hip reaches the ankle throughout, and the knee has folded to the "knee in swing"
  angle at the fold point; among the curves that satisfy all that, the one with the least total
  toe and heel clearance is taken. Every sample's height is linear in the two heights, so this is
  a small linear programme per swing, solved vectorised over all swings.

Near the ground the sole does not slide (DESIGN.md's slip): while its lowest point is within a few
millimetres of the terrain, the ball stays where it lifted off (the foot and toe roll up about it)
and the heel where it will land (it comes straight down onto it), letting go smoothly as the sole
rises; the ankle curve's own acceleration would otherwise drag the flat toe 2-10 mm forward in
the first frame of the swing on ramps and stairs.

The foot's orientation interpolates the two footprints' surface frames; its angle to the surface
runs by a cubic Hermite from the lift-off angle, leaving with the push-off's angular rate, to the
place-on angle, arriving steadily (heel strike is an impact), eased out so the foot comes up
early (EASE); the toe straightens from its push-off bend over the swing.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..shared.curves import Profile, hermite, hermite_basis, smoothstep
from ..shared.ik import knee_hip_distance
from ..shared.transforms import body_rotation, rigid, rot_x, rotate
from .stance import StanceModel, _round_ramp, level_steps
from .swing_lp import least_cost

SAMPLES = 48
# sweep points a terrain query is given at once: their stacked sub-samples stay a few MB on a
# long walk (MeshTerrain answers in blocks of its own; one call for all ran no faster)
QUERY_BATCH = 20000
FOLD_AT, LOW_AT = 0.25, 0.6  # shares of the swing of the two in-between points
# the clearance margin applies fully between these shares of the swing; it grows from nothing
# after lift-off and shrinks to nothing before heel strike (near contact: just no penetration)
LIFT_RAMP = (0.05, 0.3)
LAND_RAMP = (0.75, 0.95)
FLIGHT = (0.04, 0.96)  # outside, the foot is at contact: no reach constraint, just no penetration
CONTACT_TOLERANCE = 0.001  # m the sole may graze the ground right at lift-off and heel strike
STEP_UP = 0.03  # m: ground ahead this much above the lift-off sole makes the foot rise first
ROLL_ON = 0.75  # share of the push-off's angular rate the foot keeps after lift-off
ROLL_SETTLE = 0.15  # share of the swing over which the foot's rate settles from all to ROLL_ON of it
# the foot angle's Hermite runs on 1 - (1 - t)^EASE (leaving at the push-off's rate, arriving at
# rest as before) on level ground: the foot comes up early in the swing, and a gait lab's ankle
# is near neutral in terminal swing (it was 10-15° plantarflexed at 72-86 % of the cycle)
EASE = 1.1
WARP = 0.25  # share of the swing spent rising in place (step up) or descending in place (step down)
WARP_ROUND = 0.3  # how much of that share rounds the start and stop of the forward motion
# near the ground the sole does not slide: until its lowest point is PIN_TOUCH above the terrain
# the ball stays where it lifted off (after lift-off) and the sole point nearest its landing (the
# heel; a turning step's forefoot) where it lands; the hold lets go smoothly by PIN_RELEASE (the
# toe pivots up off the ground, the heel comes straight down onto it)
PIN_TOUCH, PIN_RELEASE = 0.003, 0.01
PIN_BLEND = 0.001  # m: how much nearer the ground one sole point must be to be held alone
PIN_NEAR, PIN_FAR = 0.01, 0.03  # m the held point may be from its free place: held fully, let go
# the same for the ball just after lift-off: stepping up, the foot leaves without forward speed
# and its free pose swings the ball 15 mm back in the first frame (2.6-6 mm slid at 2.4 m/s)
PIN_NEAR_LIFT, PIN_FAR_LIFT = 0.02, 0.04
RAISE_RANGE = (-0.1, 0.6)  # metres the in-between points may move from the higher end's level
FOLD_REACH = 0.6  # the fold applies while the ankle is within this share of the folded leg behind the hip
REACH_FROM, REACH_UNTIL = 0.15, LOW_AT  # reach is a constraint between these shares of the swing:
# right after lift-off the in-between points barely move the foot, and later the pelvis, dropping
# into its valley, closes in; there the swinging leg eases into extension instead (ik.soft_reach)


def _rest_of(feet, side, *names):
    """(..., len(names), 3) the rest points `names` of each footprint's foot (FootRest, one per
    side), gathered at `side` (...)."""
    return np.stack([[getattr(f, n) for n in names] for f in feet]).take(side, axis=0)


def _reach_samples(t0, t1):
    """Where reach can bind (the fit's samples in the reach window, the fold point among them):
    (their times (S, C), their columns, the fold's column and its place among them, which are
    in the window); the hips are found there alone."""
    tau = np.linspace(0.0, 1.0, SAMPLES)
    at_fold = int(np.argmin(np.abs(tau - FOLD_AT)))
    window = (tau >= REACH_FROM) & (tau <= REACH_UNTIL)
    cols = np.nonzero(window | (np.arange(SAMPLES) == at_fold))[0]
    t = (t0[:, None] + (t1 - t0)[:, None] * tau)[:, cols]
    return t, cols, at_fold, int(np.searchsorted(cols, at_fold)), window[cols]


def _above_plane(plan, k, pts, ground):
    """Height of the ground samples above the plane of footprint k, extended."""
    n = plan.normal[k]
    o = plan.position[k]
    plane = (
        o[:, None, 2]
        - (n[:, None, 0] * (pts[..., 0] - o[:, None, 0]) + n[:, None, 1] * (pts[..., 1] - o[:, None, 1]))
        / n[:, None, 2]
    )
    return np.max(np.where(np.isnan(ground), -np.inf, ground - plane), axis=1)


def _steps_up(stance: StanceModel, terrain, first, land):
    """Swings whose first stretch of ground (the toe's next third of the way) rises STEP_UP
    above the plane of the sole they lift off from: a stair riser or a rim just ahead of the toe
    (a ramp continues the plane and does not count)."""
    plan = stance.plan
    a, b = plan.position[first, :2], plan.position[land, :2]
    toe = stance.feet[0].origin[1] - stance.feet[0].toe[1]  # rest forward is -Y
    heading = np.stack([np.cos(plan.heading[first]), np.sin(plan.heading[first])], -1)
    share = np.linspace(0.0, 1.0 / 3.0, 12)
    pts = (a + toe * heading)[:, None] + share[None, :, None] * (b - a)[:, None]
    return _above_plane(plan, first, pts, terrain.height(pts)) > STEP_UP


def _steps_down(stance: StanceModel, terrain, first, land):
    """Swings whose last stretch of ground (the heel's last third of the way) stands STEP_UP
    above the plane of the sole they land on."""
    plan = stance.plan
    a, b = plan.position[first, :2], plan.position[land, :2]
    heel = stance.feet[0].origin[1] - stance.feet[0].heel[1]  # negative: behind the ankle
    heading = np.stack([np.cos(plan.heading[land]), np.sin(plan.heading[land])], -1)
    share = np.linspace(0.0, 1.0 / 3.0, 12)
    pts = (b + heel * heading)[:, None] - share[None, :, None] * (b - a)[:, None]
    return _above_plane(plan, land, pts, terrain.height(pts)) > STEP_UP


@dataclass
class SwingLP:
    """The swings' linear programme (see SwingModel.constraints): per swing (rows) and
    constraint (columns)."""

    bounds: np.ndarray
    g_fold: np.ndarray
    g_low: np.ndarray
    w_fold: np.ndarray
    w_low: np.ndarray
    clearance: np.ndarray  # (S, Q, 4) sole clearance at the unraised level
    fold_basis: np.ndarray  # (S, Q) how the ankle rises with the fold height
    low_basis: np.ndarray  # (S, Q) ... and with the low point's


@dataclass
class SwingRows:
    """What the swings' linear programme holds that the clearance margin does not change (the
    sole clearance at the unraised level, the reach and fold bounds, the height bases): a
    clearance change re-fits the swings with these kept."""

    clearance: np.ndarray  # (S, Q, 4)
    reach_b: np.ndarray  # (S, Q)
    fold_b: np.ndarray  # (S, Q)
    g_fold: np.ndarray  # (S, Q)
    g_low: np.ndarray  # (S, Q)


CLOSING_EPS = 1e-3  # s before heel strike the hip's approach is measured from


def _leg_hips(hip_at, side, times):
    """hip_at at each swing's `times` (a list of arrays, each (S, ...)), one call per leg for
    all of them (the swings of `side` (S,) 0 or 1); a list of (S, ..., 3)."""
    out = [np.empty(t.shape + (3,)) for t in times]
    for s_idx in (0, 1):
        rows = np.nonzero(side == s_idx)[0]
        if not len(rows):
            continue
        parts = [t[rows] for t in times]
        hips = hip_at(s_idx, np.concatenate([p.ravel() for p in parts]))
        for o, p, h in zip(out, parts, np.split(hips, np.cumsum([p.size for p in parts])[:-1])):
            o[rows] = h.reshape(p.shape + (3,))
    return out


def _closing_speed(hip, hip_before, a3, v3, eps=CLOSING_EPS):
    """(S, 3) velocity to add to the ankle's arrival so the hip (at heel strike, and `eps`
    before it), still closing in on the landing ankle, stays within the leg's reach just before
    heel strike: the ankle comes in along the leg at least as fast as the hip approaches it (no
    overreach that would pull the pelvis down, and the knee can land nearly straight)."""
    u = a3 - hip
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v_hip = (hip - hip_before) / eps
    deficit = np.maximum(np.sum((v_hip - v3) * u, axis=1), 0.0)
    return deficit[:, None] * u


def _swing_ends(stance: StanceModel, terrain, first, land, down, t0, t1, strike_hips=None):
    """The swings' end conditions: ((A0, v0, A3, v3, duration), the push-off's angular rate at
    lift-off, the warp shares). The ankle leaves and arrives with the stance foot's velocity;
    stepping up (a stair riser or a rim just ahead of the toe) the foot rises before it moves
    forward, so it leaves without forward speed; stepping down past a nosing just behind the
    heel it comes down last, so it arrives without forward speed. `strike_hips`: the hips at
    heel strike and CLOSING_EPS before it, where the ankle comes in as fast as they close."""
    eps = 1e-4
    phi0, phi1 = -stance.lift_off[first], stance.place_on[land]
    # one call each for lift-off and heel strike (and the ankle just before and after)
    rate0, rate1 = np.split(
        stance.angle_rate(np.concatenate([first, land]), np.concatenate([t0 - 1e-6, t1 + 1e-6])), 2
    )
    k = np.concatenate([first, first, land, land])
    a0, before, a3, after = np.split(stance.ankle(k, np.concatenate([phi0, phi0 - eps, phi1, phi1 + eps])), 4)
    v0 = (a0 - before) / eps * rate0[:, None]
    v3 = (after - a3) / eps * rate1[:, None]
    up = _steps_up(stance, terrain, first, land)
    v0[up, :2] = 0.0
    v3[down, :2] = 0.0
    if strike_hips is not None:
        v3 = v3 + _closing_speed(*strike_hips, a3, v3) * ~down[:, None]
    warp = np.column_stack([np.where(up, WARP, 0.0), np.where(down, WARP, 0.0)])
    return (a0, v0, a3, v3, t1 - t0), rate0, warp


@dataclass
class SwingModel:
    stance: StanceModel
    profile: Profile
    first: np.ndarray  # footprint the foot leaves (it lands on first + 2)
    t0: np.ndarray
    t1: np.ndarray
    ends: tuple  # (A0, v0, A3, v3, duration): ankle and velocity at lift-off and heel strike
    warp: np.ndarray  # (S, 2) shares of the swing spent rising before / descending after moving on
    heights: np.ndarray  # (S, 2) ankle heights at the fold and the low point
    phi: np.ndarray  # (S, 4) Hermite of the foot angle: φ0, dφ0/dτ, φ1, dφ1/dτ
    mtp: np.ndarray  # (S, 2) toe bend at lift-off and its rate in τ
    clearance: np.ndarray  # (S,) least sole clearance over the swing's middle (diagnostic)
    terrain: object = None  # the ground the soles are held on near contact (see _pinned)
    rows: SwingRows | None = None  # the fit's margin-free rows (see constraints)
    refits: dict = field(default_factory=dict, repr=False)  # `kept` values, shared with re-fits

    @classmethod
    def build(
        cls,
        stance: StanceModel,
        legs,
        hip_at,
        terrain,
        margin: float,
        fold_knee: float,
        profile: Profile | None = None,
        kept: SwingModel | None = None,
    ) -> SwingModel:
        """`hip_at(side, t)` gives world hip positions of one leg at times t; `fold_knee` is the
        knee flexion (radians) the leg folds to early in the swing; `kept`, a last model built
        on the same stance, hips, terrain, profile and fold, is re-fitted on its rows (only the
        margin changed).

        The model's `stance` is `stance` with no heel rocker where the foot steps down past an
        edge (stair nosing, box rim) just behind its heel: a toe-up landing would swing the heel
        back into it, so the foot lands flat, as people do going down stairs."""
        if kept is not None:
            model = replace(kept, heights=kept._unraised())
            model._fit(legs, hip_at, terrain, margin, fold_knee, kept.rows)
            return model
        plan = stance.plan
        first = np.nonzero(np.isfinite(plan.toe_off))[0]
        first = first[first + 2 < len(plan)]
        land = first + 2
        down = _steps_down(stance, terrain, first, land)  # depends on the plan and feet only
        place_on = stance.place_on.copy()
        place_on[land[down]] = 0.0
        stance = replace(stance, place_on=place_on)
        t0, t1 = plan.toe_off[first], plan.heel_strike[land]
        # the hips the ends and the reach rows need, one call per leg (a swing lands on its own side)
        hips = _leg_hips(hip_at, plan.side[first], [t1, t1 - CLOSING_EPS, _reach_samples(t0, t1)[0]])
        ends, rate0, warp = _swing_ends(stance, terrain, first, land, down, t0, t1, hips[:2])
        dur = ends[4]
        phi0, phi1 = -stance.lift_off[first], stance.place_on[land]
        S = len(first)
        model = cls(
            stance,
            profile or Profile.named("swing"),
            first,
            t0,
            t1,
            ends,
            warp,
            None,  # heights: set unraised below, then fitted
            # the foot angle leaves with part of the push-off's rate (all of it would
            # roll the foot past vertical); at heel strike it arrives steadily (the
            # slap that follows is an impact, not a continuation)
            np.column_stack([phi0, ROLL_ON * rate0 * dur, phi1, np.zeros(S)]),
            np.column_stack([stance.lift_off[first], -ROLL_ON * rate0 * dur]),
            np.zeros(S),
            terrain,
        )
        model.heights = model._unraised()
        model._fit(legs, hip_at, terrain, margin, fold_knee, reach_hips=hips[2])
        return model

    def _unraised(self):
        """(S, 2) both in-between heights at the higher end's level: the fit raises them."""
        level = np.maximum(self.ends[0][:, 2], self.ends[2][:, 2])
        return np.column_stack([level, level])

    # --- the curve ---------------------------------------------------------------------------
    def _terms(self):
        """Per swing, the terms its fixed parts are made of (gathered at each sample by _fixed):
        the same operations on the same numbers as at every sample, done once a swing."""
        a0, v0, a3, v3, dur = self.ends
        st, k0 = self.stance, self.first
        lead, trail = self.warp[:, 0], self.warp[:, 1]
        span = 1.0 - lead - trail
        delta = (a3 - a0)[:, :2]
        d0 = self.profile.f(0.0) * np.where(lead > 0, 0.0, 1.0 / span)
        d1 = self.profile.f(1.0) * np.where(trail > 0, 0.0, 1.0 / span)
        ease = np.where(level_steps(st.plan, k0, k0 + 2), EASE, 1.0)  # stairs and slopes: not eased
        angles = {n: getattr(st, n)[k0] for n in ("yaw", "pitch", "roll")}
        return {
            **angles,
            **{"d" + n: getattr(st, n)[k0 + 2] - v for n, v in angles.items()},
            **{"a0": a0[:, :2], "delta": delta, "lead": lead, "span": span},
            **{"lead_round": WARP_ROUND * lead, "landing": 1.0 - trail, "trail_round": WARP_ROUND * trail},
            **{"c0": v0[:, :2] * dur[:, None] - delta * d0[:, None]},
            **{"c1": v3[:, :2] * dur[:, None] - delta * d1[:, None]},
            **{"z0": a0[:, 2], "z3": a3[:, 2], "m0": v0[:, 2] * dur, "m3": v3[:, 2] * dur},
            **{"ease": ease, "scale": (1.0 - trail) / ease, "phi": self.phi, "mtp": self.mtp},
            "early": (1.0 - ROLL_ON) / ROLL_ON * self.phi[:, 1],
        }

    def _ground_path(self, g, tau, h10, h11):
        """Ankle xy: the profile's progress (delayed when the foot must rise first, finished
        early when it must come down last) plus Hermite corrections matching the end velocities
        (`g`: the swings' _terms at the samples, h10 and h11 the Hermite basis at tau)."""
        r_in, _ = _round_ramp(tau - g["lead"], g["lead_round"])
        r_out, _ = _round_ramp(tau - g["landing"], g["trail_round"])
        w = np.clip((r_in - r_out) / g["span"], 0.0, 1.0)  # 0 .. 1, flat before `lead` and after 1 - `trail`
        base = g["a0"] + g["delta"] * self.profile.D(w)[..., None]
        return base + h10[..., None] * g["c0"] + h11[..., None] * g["c1"]

    @staticmethod
    def _height_basis(g, tau):
        """Ankle height = base + fold height · g_fold + low height · g_low (all (..., )): the
        Hermite chain through lift-off, fold, low point and heel strike, level at the two
        in-between points (the foot's highest and lowest) and with the stance velocities at the
        ends (`g`: the swings' _terms at the samples). The three chains are one Hermite
        evaluation over a leading axis of three (where a chain has no end values, they are
        those values times 0, as they always were)."""
        knots = np.array([0.0, FOLD_AT, LOW_AT, 1.0])
        z0, z3, m0, m3 = g["z0"], g["z3"], g["m0"], g["m3"]
        zero, one = np.zeros_like(z0), np.ones_like(z0)
        z0_, z3_, m0_, m3_ = z0 * 0.0, z3 * 0.0, m0 * 0.0, m3 * 0.0
        values = np.stack(
            [
                np.stack([z0, zero, zero, z3], axis=-1),
                np.stack([z0_, one, zero, z3_], axis=-1),
                np.stack([z0_, zero, one, z3_], axis=-1),
            ]
        )
        slopes = np.stack(
            [
                np.stack([m0, zero, zero, m3], axis=-1),
                np.stack([m0_, zero, zero, m3_], axis=-1),
                np.stack([m0_, zero, zero, m3_], axis=-1),
            ]
        )
        base, g_fold, g_low = hermite(knots, values, slopes, np.broadcast_to(tau, values.shape[:-1]))
        return base, g_fold, g_low

    def _fixed(self, i, tau):
        """What the pose of swings i at normalised times tau takes from the swing's fixed parts
        (not its in-between heights): the ankle's ground path and height bases, the foot and
        toe rotations."""
        g = {name: v.take(i, axis=0) for name, v in self.kept("terms", self._terms).items()}
        # stepping down past an edge the foot is set in its landing attitude before it drops
        t_or = np.clip(tau / g["landing"], 0.0, 1.0)
        blend = smoothstep(t_or)
        yaw, pitch, roll = (g[n] + g["d" + n] * blend for n in ("yaw", "pitch", "roll"))
        p = g["phi"]
        t_phi = 1.0 - (1.0 - t_or) ** g["ease"]  # the foot comes up early in the swing
        h00, h10, h01, h11 = hermite_basis(t_phi)
        scale = g["scale"]  # Hermite slopes per unit of the eased interval
        phi = h00 * p[..., 0] + h10 * p[..., 1] * scale + h01 * p[..., 2] + h11 * p[..., 3] * scale
        # the foot leaves with all of the push-off's rate (so the ball joint and the flat toe stay
        # put as the ankle continues its motion: no slide at lift-off) and settles to ROLL_ON of it
        # over the first ROLL_SETTLE of the swing; the toe keeps its own attitude meanwhile
        early = g["early"] * tau * np.exp(-tau / ROLL_SETTLE)
        phi = phi + early
        h00, h10, h01, h11 = hermite_basis(tau)
        m = g["mtp"]
        bend = h00 * m[..., 0] + h10 * m[..., 1] - early  # from the push-off bend, continuing its rate, to 0
        plane = body_rotation(yaw, pitch, roll)  # the foot's plane, made once for foot and toe
        return (
            self._ground_path(g, tau, h10, h11),
            self._height_basis(g, tau),
            plane @ rot_x(-phi),
            plane @ rot_x(-(phi + bend)),
        )

    def _pose(self, i, tau, fixed=None):
        """Ankle position and foot/toe rotations of swings i at normalised times tau (`fixed`:
        their _fixed parts, if known)."""
        xy, (base, g_fold, g_low), r_foot, r_toe = self._fixed(i, tau) if fixed is None else fixed
        heights = self.heights.take(i, axis=0)
        z = base + heights[..., 0] * g_fold + heights[..., 1] * g_low
        return np.concatenate([xy, z[..., None]], axis=-1), r_foot, r_toe

    def kept(self, key, make):
        """A value that does not depend on the in-between heights (the swing's fixed parts, or
        the support's), made once and kept by the model's re-fits (`refits`)."""
        if key not in self.refits:
            if len(self.refits) > 8:  # frames at other rates
                self.refits.clear()
            self.refits[key] = make()
        return self.refits[key]

    def transforms(self, i, t):
        """(T_foot, T_toe) of swings i at times t (same shapes)."""
        tau = np.clip((t - self.t0[i]) / (self.t1[i] - self.t0[i]), 0.0, 1.0)
        fixed = self.kept((np.asarray(i).tobytes(), tau.tobytes()), lambda: self._fixed(i, tau))
        t_foot, t_toe = self._attach(i, *self._pose(i, tau, fixed))
        return (t_foot, t_toe) if self.terrain is None else self._pinned(i, tau, t_foot, t_toe)

    def _pinned(self, i, tau, t_foot, t_toe):
        """The transforms shifted horizontally so no sole point slides while one touches: near
        lift-off the ball keeps its lift-off place (the toe rolls up about it), near heel strike
        the heel its landing place (it comes down onto it), fully while the lowest sole point is
        within PIN_TOUCH of the terrain (free or held) and the hold is short of PIN_NEAR, letting
        go smoothly by PIN_RELEASE / PIN_FAR (DESIGN.md's slip: rolling allowed, translation not)."""
        side = self._side(i)
        pts = self.sole_points(t_foot, t_toe, side)[..., :3, :]
        early = tau < 0.5
        ends = self.kept("contact", self._contact_soles)[i, np.where(early, 0, 1)]
        # after lift-off the ball; before strike whichever of heel, ball and toe tip is nearest
        # its landing (the heel, or the forefoot of a turning step), blended by height
        shifts = ends[..., :3, :2] - pts[..., :2]  # (..., 3, 2)
        above = pts[..., 2] - ends[..., :3, 2]
        weight = np.exp(-(above - above.min(axis=-1, keepdims=True)) / PIN_BLEND)
        landing = np.sum(weight[..., None] * shifts, axis=-2) / weight.sum(axis=-1)[..., None]
        full = np.where(early[..., None], shifts[..., 1, :], landing)
        free = pts[..., :2]
        ground = self.terrain.height(np.stack([free, free + full[..., None, :]]))  # free and held
        low = np.min(np.where(np.isnan(ground), np.inf, pts[..., 2] - ground), axis=-1)
        low = np.minimum(low[0], low[1])
        near_m, far_m = np.where(early, PIN_NEAR_LIFT, PIN_NEAR), np.where(early, PIN_FAR_LIFT, PIN_FAR)
        near = smoothstep((far_m - np.linalg.norm(full, axis=-1)) / (far_m - near_m))
        hold = (1.0 - smoothstep((low - PIN_TOUCH) / (PIN_RELEASE - PIN_TOUCH))) * near
        t_foot, t_toe = t_foot.copy(), t_toe.copy()
        t_foot[..., :2, 3] += hold[..., None] * full
        t_toe[..., :2, 3] += hold[..., None] * full
        return t_foot, t_toe

    def _contact_soles(self):
        """Sole points (S, 2, 4, 3) of every swing at lift-off (τ = 0) and at heel strike (τ = 1)
        (where the in-between heights have no part: their bases are 0)."""
        i = np.repeat(np.arange(len(self.first))[:, None], 2, axis=1)
        tau = np.broadcast_to(np.array([0.0, 1.0]), i.shape)
        return self._soles(self._side(i), self._carried(i, *self._pose(i, tau)))

    def _side(self, i):
        """The foot (0 left, 1 right) of swings i."""
        return self.stance.plan.side.take(self.first.take(i))

    def _attach(self, i, ankle, r_foot, r_toe):
        """(T_foot, T_toe) of swings i: the foot turned about its ankle, the toe about its ball
        joint (as transforms.about_point makes them)."""
        return tuple(rigid(r, t) for r, t in self._carried(i, ankle, r_foot, r_toe))

    def _carried(self, i, ankle, r_foot, r_toe):
        """The rotations and translations of _attach's transforms, ((r_foot, t), (r_toe, t)):
        the sole points are found from these without making the 4 x 4 matrices."""
        rest = _rest_of(self.stance.feet, self._side(i), "ankle", "mtp")
        foot_t = ankle - rotate(r_foot, rest[..., 0, :])
        toe_t = (rotate(r_foot, rest[..., 1, :]) + foot_t) - rotate(r_toe, rest[..., 1, :])
        return (r_foot, foot_t), (r_toe, toe_t)

    def sole_points(self, t_foot, t_toe, side):
        """World heel, ball, toe tip and mid-sole (under the ankle) for the given transforms."""
        return self._soles(
            side, ((t_foot[..., :3, :3], t_foot[..., :3, 3]), (t_toe[..., :3, :3], t_toe[..., :3, 3]))
        )

    def _soles(self, side, carried):
        """sole_points of the foot and toe carried as (rotation, translation) pairs (_carried)."""
        (r_foot, foot_t), (r_toe, toe_t) = carried
        rest = _rest_of(self.stance.feet, side, "heel", "ball", "toe", "origin")
        by = ((r_foot, foot_t), (r_toe, toe_t), (r_toe, toe_t), (r_foot, foot_t))
        return np.stack([rotate(r, rest[..., n, :]) + t for n, (r, t) in enumerate(by)], axis=-2)

    # --- collision avoidance and least energy ------------------------------------------------
    @staticmethod
    def _swept_ground(terrain, pts, sub=4):
        """Highest terrain under each sole point over the stretch it sweeps around each sample
        (half way to its neighbours), so a stair nosing or box rim between two samples is seen.
        The ways to the neighbours are taken once, contiguous (strided xy made it slow), and
        the sub-samples go to the terrain about QUERY_BATCH points a call."""
        xy0 = np.ascontiguousarray(pts[..., :2])
        to_a = np.concatenate([xy0[:, :1], xy0[:, :-1]], axis=1) - xy0
        to_b = np.concatenate([xy0[:, 1:], xy0[:, -1:]], axis=1) - xy0
        fractions = np.linspace(-0.5, 0.5, 2 * sub + 1)
        per_call = max(1, QUERY_BATCH // max(1, xy0.size // 2))
        highest = np.full(pts.shape[:-1], -np.inf)
        for first in range(0, len(fractions), per_call):
            xy = np.stack(
                [xy0 + abs(f) * (to_a if f < 0 else to_b) for f in fractions[first : first + per_call]]
            )
            z = terrain.height(xy)
            highest = np.fmax(highest, np.where(np.isnan(z), -np.inf, z).max(axis=0))
        return np.where(np.isfinite(highest), highest, np.nan)

    def _fit(self, legs, hip_at, terrain, margin, fold_knee, rows=None, reach_hips=None):
        """Raise the in-between points as little as collision, reach and the fold allow (the
        module docstring): one small linear programme per swing, all swings at once."""
        if len(self.first) == 0:
            return
        self.rows = rows or self.margin_free_rows(legs, hip_at, terrain, fold_knee, reach_hips)
        lp = self.constraints(legs, hip_at, terrain, margin, fold_knee, self.rows)
        dx, dy = least_cost(lp.bounds, lp.g_fold, lp.g_low, lp.w_fold, lp.w_low, RAISE_RANGE, RAISE_RANGE)
        level = self.heights[:, 0].copy()
        self.heights = np.column_stack([level + dx, level + dy])
        tau = np.linspace(0.0, 1.0, SAMPLES)
        mid = (tau >= LIFT_RAMP[1]) & (tau <= LAND_RAMP[0])
        final = lp.clearance + (dx[:, None] * lp.fold_basis + dy[:, None] * lp.low_basis)[:, :, None]
        self.clearance = final[:, mid].min(axis=(1, 2))

    def margin_free_rows(self, legs, hip_at, terrain, fold_knee, reach_hips=None) -> SwingRows:
        """The linear programme's rows that do not depend on the clearance margin (`reach_hips`:
        the hips at _reach_samples, if known)."""
        S = len(self.first)
        tau = np.linspace(0.0, 1.0, SAMPLES)
        i = np.repeat(np.arange(S)[:, None], SAMPLES, axis=1)
        taus = np.broadcast_to(tau, i.shape)
        fixed = self._fixed(i, taus)
        _, g_fold, g_low = fixed[1]
        # sole points with both in-between heights at `level`; each rises one-for-one with the ankle
        ankle, r_foot, r_toe = self._pose(i, taus, fixed)
        pts = self._soles(self._side(i), self._carried(i, ankle, r_foot, r_toe))
        # the samples at tau 0 and 1 are the contact soles (_contact_soles): there the heights' bases are 0
        self.kept("contact", lambda: pts[:, [0, -1]])
        clearance = self._clearance(terrain, pts)
        reach_b, fold_b = self._reach_rows(legs, hip_at, fold_knee, ankle, reach_hips)
        return SwingRows(clearance, reach_b, fold_b, g_fold, g_low)

    def constraints(self, legs, hip_at, terrain, margin, fold_knee, rows=None) -> SwingLP:
        """The linear programme of every swing, for the in-between heights both at the higher
        end's level: raise (x, y) so that g_fold·x + g_low·y >= bounds, at the least cost
        w_fold·x + w_low·y (the total heel and toe height over the samples)."""
        r = rows or self.margin_free_rows(legs, hip_at, terrain, fold_knee)
        g_fold, g_low = r.g_fold, r.g_low
        clear_b = self._clearance_bounds(margin, np.linspace(0.0, 1.0, SAMPLES), r.clearance)
        B = np.concatenate([clear_b, r.reach_b, r.fold_b], axis=1)
        GF = np.concatenate([np.repeat(g_fold, 4, axis=1), g_fold, g_fold], axis=1)
        GL = np.concatenate([np.repeat(g_low, 4, axis=1), g_low, g_low], axis=1)
        # right at the contacts the in-between points barely move the foot: constraints there
        # cannot be helped by the choice and would only skew it
        B = np.where(np.abs(GF) + np.abs(GL) < 0.02, -np.inf, B)
        live = np.isfinite(B).any(axis=0)  # drop rows that bind no swing at all
        return SwingLP(
            B[:, live],
            GF[:, live],
            GL[:, live],
            2 * g_fold.sum(axis=1),
            2 * g_low.sum(axis=1),
            r.clearance,
            g_fold,
            g_low,
        )

    def _clearance(self, terrain, pts):
        """Clearance (S, Q, 4) of heel, ball, toe and mid-sole (`pts`, (S, Q, 4, 3)) over the
        swept ground at every sample."""
        ground = self._swept_ground(terrain, pts)
        return pts[..., 2] - np.where(np.isnan(ground), -np.inf, ground)

    @staticmethod
    def _clearance_bounds(margin, tau, clearance):
        """The bounds (S, Q·4) the raise must meet: the margin in flight (ramped in after
        lift-off and out before heel strike), no penetration at the contacts."""
        need = margin * (
            smoothstep((tau - LIFT_RAMP[0]) / (LIFT_RAMP[1] - LIFT_RAMP[0]))
            * smoothstep((LAND_RAMP[1] - tau) / (LAND_RAMP[1] - LAND_RAMP[0]))
        )
        flight = (tau > FLIGHT[0]) & (tau < FLIGHT[1])
        inner = (tau > 0.0) & (tau < 1.0)
        need = np.where(flight, need, -CONTACT_TOLERANCE)
        bounds = np.where(inner[None, :, None], need[None, :, None] - clearance, -np.inf)
        return bounds.reshape(len(clearance), -1)

    def _reach_rows(self, legs, hip_at, fold_knee, ankle, hips=None):
        """Bounds (S, Q) on the raise for the hip to reach the ankle all along the flight, and
        for the knee to have folded to `fold_knee` at the fold point (`hips`: at
        _reach_samples, if known)."""
        S = len(self.first)
        side = self.stance.plan.side[self.first]
        reach_b = np.full((S, SAMPLES), -np.inf)
        fold_b = np.full((S, SAMPLES), -np.inf)
        t, cols, at_fold, fold_col, window = _reach_samples(self.t0, self.t1)
        ankle = ankle[:, cols]
        if hips is None:
            hips = _leg_hips(hip_at, side, [t])[0]
        for s_idx, leg in enumerate(legs):
            rows = np.nonzero(side == s_idx)[0]
            if not len(rows):
                continue
            hip, at = hips[rows], ankle[rows]
            horiz2 = np.sum((hip[..., :2] - at[..., :2]) ** 2, axis=-1)
            room = leg.reach**2 - horiz2
            reach_b[np.ix_(rows, cols)] = np.where(
                window & (room >= 0),
                hip[..., 2] - at[..., 2] - np.sqrt(np.maximum(room, 0.0)),
                -np.inf,
            )
            d = float(knee_hip_distance(leg, fold_knee))
            # the knee folds where the shank hangs behind a near-upright thigh; in a long stride
            # (the ankle far behind the hip) folding it fully would throw the foot up instead
            horiz = np.sqrt(horiz2[:, fold_col])
            fold_room = d * d - horiz2[:, fold_col]
            fold_b[rows, at_fold] = np.where(
                horiz <= FOLD_REACH * d,
                hip[:, fold_col, 2] - at[:, fold_col, 2] - np.sqrt(np.maximum(fold_room, 0.0)),
                -np.inf,
            )
        return reach_b, fold_b
