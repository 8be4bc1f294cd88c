"""Terrain status along the route (paper §4.2): the sole's fit to the ground at every route
position, for both feet, sampled once per plan on a fine grid.

A footprint is acceptable where the heights at heel, ball, toe and across the sole lie on one
plane (it does not straddle a stair nosing or a box rim), the plane is not too steep, and there
is ground under all of it; a foot longer than a tread may overhang a nosing. The survey also
counts the risers up and down along the route, so the planner puts one foot per tread.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..shared.skeleton import LEFT, RIGHT, SIDE_SIGN, RigGeometry
from ..world.path import Path
from .options import PlanOptions


@dataclass
class FootGeometry:
    """Sole points in the footprint frame (origin: the sole point under the ankle; x forward)."""

    heel: float
    ball: float
    toe: float
    half_width: float

    @classmethod
    def from_rig(cls, rig: RigGeometry) -> FootGeometry:
        pts = rig.sole_points("L")
        ankle = rig.joint("ankle", "L")
        fwd = (pts["toe"] - pts["heel"])[:2]
        fwd /= np.linalg.norm(fwd)
        along = {k: float(np.dot((v - ankle)[:2], fwd)) for k, v in pts.items()}
        return cls(along["heel"], along["ball"], along["toe"], 0.5 * rig.foot_width)

    def samples(self):
        """(K, 2) local sample points covering the sole: 7 along x 3 across."""
        u = np.linspace(self.heel, self.toe, 7)
        v = np.array([-0.9, 0.0, 0.9]) * self.half_width
        return np.stack(np.meshgrid(u, v, indexing="ij"), -1).reshape(-1, 2)

    def outline(self):
        """(4, 2) local corners, for drawing and overlap tests."""
        w = self.half_width
        return np.array([[self.heel, -w], [self.toe, -w], [self.toe, w], [self.heel, w]])


class Survey:
    """Terrain status along the route, sampled once per side on a fine grid of route positions."""

    def __init__(
        self, path: Path, terrain, foot: FootGeometry, opts: PlanOptions, lateral: float, toe_out: float
    ):
        self.path, self.terrain, self.opts, self.foot = path, terrain, opts, foot
        self._made_for = (foot, opts, float(lateral), float(toe_out))
        n = int(np.ceil(path.length / opts.sample_spacing)) + 1
        self.s = np.linspace(0.0, path.length, n)
        local = foot.samples()
        # least squares plane z = c0 + c1 u + c2 v over the fixed local sample layout
        design = np.column_stack([np.ones(len(local)), local])
        self._pinv = np.linalg.pinv(design)
        self._design = design
        # sample points behind the heel, across the foot
        u = foot.heel - opts.landing_room * np.array([0.34, 0.67, 1.0])
        v = np.array([-0.9, 0.0, 0.9]) * foot.half_width
        self._behind = np.stack(np.meshgrid(u, v, indexing="ij"), -1).reshape(-1, 2)
        self._rows = len(local) // 3, 3  # the sole's samples: rows along the foot, 3 across
        self._sole_axes = local[::3, 0], local[:3, 1]  # the grid's lines (samples' meshgrid)
        self._behind_axes = u, v
        self.sides = {side: self._survey(side, lateral, toe_out) for side in (LEFT, RIGHT)}
        at_ball = self.index(self.s + foot.ball)  # the sample under the ball of a foot at each
        centre = terrain.height(path.point(self.s))
        self.centre = centre
        dz = np.diff(np.nan_to_num(centre, nan=-10.0))
        self.up = np.concatenate([[0], np.cumsum(dz > opts.riser)])
        self.down = np.concatenate([[0], np.cumsum(dz < -opts.riser)])
        # the riser counts under the ball of a foot at each sample (int32: a long walk's memory)
        self.up_at_ball = self.up.take(at_ball).astype(np.int32)
        self.down_at_ball = self.down.take(at_ball).astype(np.int32)

    def serves(self, path: Path, terrain, foot: FootGeometry, opts: PlanOptions, lateral, toe_out) -> bool:
        """Whether this survey is the one those inputs would make: the same route and terrain
        (the same objects), foot, options, lateral offset and toe-out. A change of speed,
        step length, cadence or double support re-plans over the same survey."""
        made = (foot, opts, float(lateral), float(toe_out))
        return path is self.path and terrain is self.terrain and made == self._made_for

    def footprint(self, s, side, lateral, toe_out):
        """Plane fit of the sole at route positions `s` for one side: (ok, z, normal, xy, yaw,
        residual, slope_ok, ground)."""
        s = np.atleast_1d(np.asarray(s, float))
        sign = SIDE_SIGN[side]
        xy = self.path.to_world_xy(s, sign * lateral)
        yaw = self.path.heading(s) + sign * toe_out
        return self.fit(xy, yaw)

    CHUNK = 8192  # footprints fitted at once (the PIECEs bound the temporaries; kept because a
    # chunk of one row is fitted as numpy takes a single row, and the plans depend on it)
    PIECE = 4096  # ... in pieces of at most this many: a piece's temporaries (21 x 4096
    # doubles) are re-used by the allocator rather than mapped afresh, and its plane fit is a
    # product OpenBLAS makes on one thread

    def fit(self, xy, yaw):
        """The sole fitted at ground points `xy` (N, 2) with yaws (N,): see footprint. Fitted
        CHUNK footprints at a time, each chunk in pieces of at most PIECE; each row is fitted
        on its own (the plane's product is the same for a row in any matrix of two or more
        rows; a chunk of one row stays one, as numpy takes a single row another way)."""
        if len(xy) <= self.PIECE:
            return self._fit(xy, yaw)
        ends = []
        for start in range(0, len(xy), self.CHUNK):
            end = min(start + self.CHUNK, len(xy))
            cut = list(range(start + self.PIECE, end, self.PIECE))
            if cut and end - cut[-1] == 1:  # no piece of one row where the chunk had more
                cut[-1] -= 1
            ends += [*cut, end]
        parts = [self._fit(xy[i:j], yaw[i:j]) for i, j in zip([0, *ends[:-1]], ends)]
        return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}

    def _fit(self, xy, yaw):
        """`fit` of one chunk. The heights are (K, N), a sole sample a row, so every step is
        over the long axis of footprints (numpy's fast case); the plane's coefficients are the
        very products of the (N, K) layout (`zf.T` is that matrix, in Fortran order)."""
        c, sn = np.cos(yaw), np.sin(yaw)
        z = self.terrain.height_at(*_placed(xy, c, sn, *self._sole_axes))
        nan = np.isnan(z)
        ground = ~nan.any(axis=0)
        zf = np.where(nan, 0.0, z)
        coef = (zf.T @ self._pinv.T).T  # (3, N): the plane z = c0 + c1 u + c2 v of each sole
        above = zf - self._design @ coef
        top = above.max(axis=0)
        z_support = coef[0] + np.maximum(top, 0.0)  # the sole rests on its highest points
        slope = np.degrees(np.arctan(np.hypot(coef[1], coef[2])))
        gx = coef[1] * c - coef[2] * sn  # gradient back in world axes
        gy = coef[1] * sn + coef[2] * c
        normal = np.stack([-gx, -gy, np.ones_like(gx)], -1)
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        tol = self.opts.edge_tolerance
        flat = (top <= tol) & (above.min(axis=0) >= -tol)  # every height within tol of the plane
        slope_ok = slope <= self.opts.max_slope_deg
        ok = ground & flat & slope_ok
        off = np.nonzero(~ok)[0]
        overhang = np.zeros(len(xy), bool)
        overhang[off], z_support[off] = self._overhang(z.take(off, axis=1), zf.take(off, axis=1))
        room = np.zeros(len(xy), bool)
        on = np.nonzero(ok | overhang)[0]
        room[on] = self._room(xy[on], c[on], sn[on], z_support[on], coef[1:, on], ok[on])
        normal[overhang] = (0.0, 0.0, 1.0)
        return {
            "ok": ok,
            "overhang": overhang,
            "room": room,  # False where the sole is neither on one plane nor overhanging
            "z": z_support,
            "normal": normal,
            "xy": xy,
            "yaw": yaw,
            "ground": ground,
            "flat": flat,
            "slope_ok": slope_ok,
            "slope": slope,
        }

    def _overhang(self, z, zf):
        """(overhang, the highest sole height) of soles not on one plane, heights `z` (K, N)
        (NaN: no ground) and `zf` (0 there). A foot longer than the tread may overhang a
        nosing: its ball row and either its heel row (going down) or its toe row (going up)
        rest on the highest level, the rest of the sole is above lower ground (nothing pokes
        through)."""
        tol = self.opts.edge_tolerance
        low = np.where(np.isnan(z), -np.inf, z)
        top = low.max(axis=0)
        rows = (np.abs(zf - top) <= tol).reshape(*self._rows, -1).all(axis=1)  # rows on top
        ball_row = int(np.argmin(np.abs(np.linspace(self.foot.heel, self.foot.toe, 7) - self.foot.ball)))
        supported = rows[ball_row] & (rows[: ball_row + 1].all(0) | rows[ball_row:].all(0))
        return supported & (low <= top + tol).all(0) & (rows.sum(0) >= 4), top

    def _room(self, xy, c, sn, z_support, slopes, ok):
        """Room to land: no higher ground (a riser, a rim) just behind the heel, where the heel
        comes down from; preferred, not required (a tread may be no longer than the foot).
        `slopes` (2, N): the sole planes' c1, c2."""
        u, v = self._behind[:, 0:1], self._behind[:, 1:2]
        zb = self.terrain.height_at(*_placed(xy, c, sn, *self._behind_axes))
        plane = z_support + slopes[0] * u + slopes[1] * v * ok
        plane += self.opts.riser
        return ~np.any(zb > plane, axis=0)  # no ground (NaN) is never higher

    def _survey(self, side, lateral, toe_out):
        fit = self.footprint(self.s, side, lateral, toe_out)
        # highest terrain across the foot's lane, for obstacles under the swing foot
        sign = SIDE_SIGN[side]
        lanes = [
            self.terrain.height_at(*self.path.to_world(self.s, sign * lateral + d))
            for d in (-self.foot.half_width, 0.0, self.foot.half_width)
        ]
        fit["lane_max"] = np.fmax.reduce(np.stack(lanes), axis=0)  # NaN only where no lane has ground
        fit["lane_low"] = np.nan_to_num(fit["lane_max"], nan=-np.inf)  # no ground: nothing to clear
        # the planner's order of preference: 0 on one plane with room behind the heel to land,
        # 1 on one plane, 2 overhanging a nosing with room, 3 overhanging, 4 not acceptable
        fit["preference"] = np.select(
            [fit["ok"] & fit["room"], fit["ok"], fit["overhang"] & fit["room"], fit["overhang"]],
            [0, 1, 2, 3],
            4,
        )
        return fit

    def index(self, s):
        """The survey sample nearest route position(s) `s`."""
        if isinstance(s, (float, int)):  # one position (the planner's steps): no array set-up
            return min(max(int(round(s / self.opts.sample_spacing)), 0), len(self.s) - 1)
        return np.clip(np.round(np.asarray(s) / self.opts.sample_spacing).astype(int), 0, len(self.s) - 1)


def _placed(xy, c, sn, u, v):
    """World (x, y) components (I J, N) of the local points on the grid of `u` (I,) along the
    foot by `v` (J,) across it (a meshgrid, "ij": the order of `FootGeometry.samples`) of
    footprints at `xy` (N, 2) turned by the yaw whose cosine and sine are `c`, `sn` (N,):
    x + u c - v s and y + u s + v c, each product made once per grid line."""
    shape, u, v = (len(u) * len(v), len(xy)), u[:, None, None], v[None, :, None]
    x = (xy[:, 0] + u * c) - v * sn
    y = (xy[:, 1] + u * sn) + v * c
    return x.reshape(shape), y.reshape(shape)


def crossed_edges(survey: Survey, s, ball: float) -> np.ndarray:
    """(N,) bool per footprint at route positions `s`: a stair edge (a riser up or down) lies
    between it and a neighbour. Counted at the balls of the feet, which always rest on the
    foot's support (a long foot's heel or toe may overhang a nosing)."""
    ip = survey.index(np.asarray(s, float) + ball)
    edge = np.zeros(len(ip), bool)
    if len(ip) > 1:
        crossed = (np.diff(survey.up[ip]) + np.diff(survey.down[ip])) > 0
        edge[1:] |= crossed
        edge[:-1] |= crossed
    return edge
