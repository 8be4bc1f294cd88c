"""The route: a polyline projected on the ground plane, arc-length parametrised (paper §4.1: the
user designs the global path on the horizontal plane; §4.2 maps it onto the terrain)."""

from __future__ import annotations

import numpy as np

from ..errors import WalkerError

CUSP_ANGLE_DEG = 150.0  # a turn sharper than this between neighbouring samples is a reversal


class Path:
    """Arc-length parametrised 2D route. `s` is the distance along the route in metres.

    Tangents are smoothed over `smoothing` metres so the polyline's own kinks (a Bézier evaluated
    at its resolution) do not show up as heading jumps in the footprints.
    """

    def __init__(self, points, spacing: float = 0.01, smoothing: float = 0.05, reversals: bool = False):
        pts = np.asarray(points, float)
        if pts.ndim != 2 or pts.shape[1] not in (2, 3) or len(pts) == 0:
            raise WalkerError("the route has no points")
        xy = pts[:, :2]
        keep = np.ones(len(xy), bool)
        keep[1:] = np.linalg.norm(np.diff(xy, axis=0), axis=1) > 1e-6
        xy = xy[keep]
        if len(xy) < 2:
            raise WalkerError("the route has only one point (it needs a start and an end)")
        seg = np.linalg.norm(np.diff(xy, axis=0), axis=1)
        total = float(seg.sum())
        if total < 0.05:
            raise WalkerError(f"the route is {total * 100:.1f} cm long: too short to walk")
        if not reversals:  # a directed walk turns on the spot there (solvers/directing.py)
            self._check_reversals(xy)
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        n = max(2, int(np.ceil(total / spacing)) + 1)
        self.s = np.linspace(0.0, total, n)
        self.xy = np.stack([np.interp(self.s, cum, xy[:, 0]), np.interp(self.s, cum, xy[:, 1])], 1)
        self.length = total
        self.spacing = total / (n - 1)
        d = np.gradient(self.xy, self.s, axis=0)
        k = max(1, int(round(smoothing / self.spacing)))
        if k > 1 and n > 2 * k:
            kernel = np.ones(2 * k + 1) / (2 * k + 1)
            d = np.stack([np.convolve(np.pad(d[:, i], k, mode="edge"), kernel, "valid") for i in range(2)], 1)
        self._tangent = d / np.linalg.norm(d, axis=1, keepdims=True)
        self._point_tangent = None  # (4, N): x, y and the tangent, for to_world_xy
        self._transposed = {}
        self._heading = np.unwrap(np.arctan2(self._tangent[:, 1], self._tangent[:, 0]))

    @staticmethod
    def _check_reversals(xy):
        d = np.diff(xy, axis=0)
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        cos = np.sum(d[1:] * d[:-1], axis=1)
        bad = np.nonzero(cos < np.cos(np.radians(CUSP_ANGLE_DEG)))[0]
        if len(bad):
            x, y = xy[bad[0] + 1]
            raise WalkerError(
                f"the route doubles back on itself at ({x:.2f}, {y:.2f}): "
                "a walker cannot turn on the spot; round the corner"
            )

    def _lookup(self, table, s):
        """Linear interpolation of a per-sample table (N,) or (N, k) at route positions `s`."""
        if isinstance(s, (float, int)):  # one position (the planner's steps): no array set-up
            f = min(max(float(s), 0.0), self.length) / self.spacing
            i = min(int(f), len(self.s) - 2)
            w = f - i
            if table.ndim == 1:  # as Python floats: a float, the same arithmetic, no numpy scalars
                return table.item(i) * (1 - w) + table.item(i + 1) * w
            return table[i] * (1 - w) + table[i + 1] * w
        if table.ndim == 1:
            return self._blend(table, s)
        return np.moveaxis(self._blend(self._columns(table), s), 0, -1)

    def _blend(self, columns, s):
        """`_lookup` of (N,) or (k, N) columns, giving (...) or (k, ...): each component on its
        own, so no arithmetic broadcasts over a short last axis (slow in numpy)."""
        f = np.clip(np.asarray(s, float), 0.0, self.length)
        f /= self.spacing  # in place from here on: the valley search's batches are megabytes
        i = f.astype(int)
        np.minimum(i, len(self.s) - 2, out=i)
        w = f
        w -= i
        lo, hi = columns.take(i, axis=-1), columns.take(i + 1, axis=-1)
        lo *= 1 - w
        hi *= w
        lo += hi
        return lo

    def _columns(self, table):
        """The (k, N) transposed copy of a (N, k) table, made once."""
        found = self._transposed.get(id(table))
        if found is None or found[0] is not table:
            found = self._transposed[id(table)] = (table, np.ascontiguousarray(table.T))
        return found[1]

    def point(self, s):
        return self._lookup(self.xy, s)

    def tangent(self, s):
        t = self._lookup(self._tangent, s)
        return t / np.linalg.norm(t, axis=-1, keepdims=True)

    def heading(self, s):
        """Unwrapped heading (radians, counter-clockwise from +X) of the smoothed tangent."""
        return self._lookup(self._heading, s)

    def left(self, s):
        t = self.tangent(s)
        return np.stack([-t[..., 1], t[..., 0]], -1)

    def to_world_xy(self, s, lateral):
        """Point `lateral` metres to the left of the route at distance `s`."""
        return np.stack(self.to_world(s, lateral), axis=-1)

    def to_world(self, s, lateral):
        """to_world_xy as its (x, y) components (one table lookup for point and tangent: the
        valley search calls this on every candidate)."""
        if self._point_tangent is None:
            self._point_tangent = np.concatenate([self.xy, self._tangent], axis=1).T.copy()
        if isinstance(s, (float, int)):
            x, y, tx, ty = self._lookup(self._point_tangent.T, s)
        else:
            x, y, tx, ty = self._blend(self._point_tangent, s)
        k = np.asarray(lateral, float) / np.sqrt(tx * tx + ty * ty)
        return x - k * ty, y + k * tx

    def distance(self, xy):
        """Horizontal distance from each point (..., 2) to the route polyline."""
        q = np.asarray(xy, float)[..., :2].reshape(-1, 2)
        a, b = self.xy[:-1], self.xy[1:]
        ab = b - a
        best = np.full(len(q), np.inf)
        for start in range(0, len(q), 256):  # chunks keep memory small on long walks
            p = q[start : start + 256, None, :]
            t = np.clip(np.sum((p - a) * ab, -1) / np.maximum(np.sum(ab * ab, -1), 1e-12), 0, 1)
            d = np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)
            best[start : start + 256] = d.min(axis=1)
        return best.reshape(np.shape(xy)[:-1])

    def project(self, xy):
        """(s, lateral) of the nearest route sample to each point (..., 2): for metrics."""
        q = np.asarray(xy, float)[..., :2].reshape(-1, 2)
        s = np.empty(len(q))
        for start in range(0, len(q), 256):
            d = np.linalg.norm(q[start : start + 256, None, :] - self.xy[None], axis=-1)
            s[start : start + 256] = self.s[np.argmin(d, axis=1)]
        s = s.reshape(np.shape(xy)[:-1])
        lateral = np.sum((np.asarray(xy)[..., :2] - self.point(s)) * self.left(s), -1)
        return s, lateral
