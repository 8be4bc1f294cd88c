"""The swing foot's least-energy choice (paper §5.3) as a small linear programme per swing: the
two in-between heights of the swing curve, as low as collision avoidance, reach and the knee's
fold allow. Solved exactly in y and on a refined grid in x, vectorised over all swings."""

from __future__ import annotations

import numpy as np

SURE = 1e-6  # a row is dropped only when it misses the binding range by more than this


def least_cost(B, G1, G2, w1, w2, x_range, y_range, levels=5, n=9):
    """Per row: minimise w1·x + w2·y subject to G1·x + G2·y >= B, x and y within their ranges.

    For a given x the feasible y form an interval (rows with G2 > 0 bound it below, G2 < 0
    above), so the best y is explicit; x is found on a grid refined `levels` times (the cost is
    convex in x: a minimum over y of a linear objective under linear constraints). Where no
    (x, y) is feasible, the one that violates the constraints least is returned.
    """
    S = len(B)
    a, b = np.full(S, float(x_range[0])), np.full(S, float(x_range[1]))
    pos, neg = G2 > 1e-9, G2 < -1e-9
    lower, upper, free = (
        _Rows(B, G1, G2, mask, x_range, kind, initial)
        for mask, kind, initial in (
            (pos, "lower", y_range[0]),
            (neg, "upper", y_range[1]),
            (~(pos | neg), "free", 0.0),
        )
    )

    def best_y(x):
        lo, hi, violation = lower.extreme(x), upper.extreme(x), free.extreme(x)
        violation = np.maximum(violation, 0.0) + np.maximum(lo - hi, 0.0)
        y = np.clip(np.where(w2[:, None] >= 0, lo, hi), y_range[0], y_range[1])
        return y, violation

    for _ in range(levels):
        x = a[:, None] + (b - a)[:, None] * np.linspace(0.0, 1.0, n)[None]
        y, violation = best_y(x)
        cost = w1[:, None] * x + w2[:, None] * y + 1e6 * violation
        best = np.argmin(cost, axis=1)
        step = (b - a) / (n - 1)
        centre = x[np.arange(S), best]
        a, b = np.maximum(centre - step, x_range[0]), np.minimum(centre + step, x_range[1])
    y, _ = best_y(centre[:, None])
    return centre, y[:, 0]


class _Rows:
    """The rows of one kind ("lower" bounds on y, "upper" bounds, rows "free" of y) of every
    swing, packed swing by swing: only those that can bind somewhere in x's range, after one
    neutral row per swing (its bound is `initial`, the range's end, or 0 for free rows: the
    reduction's start), and of the bounds on y only those no other row dominates (see
    _dominated). Maxima and minima do not depend on the rows' order: the result is exactly that
    of every row."""

    def __init__(self, B, G1, G2, mask, x_range, kind, initial):
        self.kind = kind
        with np.errstate(divide="ignore", invalid="ignore"):
            ends = np.stack([self._value(B, G1, G2, x) for x in (x_range[0] - SURE, x_range[1] + SURE)])
        if kind == "upper":
            useful = ends.min(axis=0) < initial + SURE
        else:
            useful = ends.max(axis=0) > initial - SURE
        keep = np.concatenate([np.ones((len(B), 1), bool), mask & useful & (B > -np.inf)], axis=1)
        swing, col = np.nonzero(keep)
        neutral = col == 0
        col = np.maximum(col - 1, 0)
        b, g1 = np.where(neutral, initial, B[swing, col]), np.where(neutral, 0.0, G1[swing, col])
        g2 = np.where(neutral, 1.0, G2[swing, col])
        if kind != "free":  # free rows cross each other: seldom one beneath another
            at_ends = np.where(neutral[:, None], initial, ends[:, swing, col].T)
            scale = (np.abs(b) + np.abs(g1) * (max(abs(x_range[0]), abs(x_range[1])) + SURE)) / np.abs(g2)
            starts = np.searchsorted(swing, np.arange(len(B)))
            live = neutral | ~_dominated(at_ends * (-1.0 if kind == "upper" else 1.0), scale, swing, starts)
            swing, b, g1, g2 = swing[live], b[live], g1[live], g2[live]
        self.swing, self.B, self.G1, self.G2 = swing, b[:, None], g1[:, None], g2[:, None]
        self.starts = np.searchsorted(self.swing, np.arange(len(B)))

    def _value(self, B, G1, G2, x):
        """The row's bound on y at x (B - G1·x) / G2, or for free rows its excess B - G1·x."""
        lhs = B - G1 * x
        return lhs if self.kind == "free" else lhs / G2

    def extreme(self, x):
        """At x (S, m) per swing: the highest lower bound, the lowest upper bound, or the free
        rows' worst excess (at least 0)."""
        value = self._value(self.B, self.G1, self.G2, x.take(self.swing, axis=0))
        reduce = np.minimum if self.kind == "upper" else np.maximum
        return reduce.reduceat(value, self.starts, axis=0)


def _dominated(at_ends, scale, swing, starts):
    """Rows (R,) beneath another row of their swing at both ends of x's range (widened by SURE)
    by far more than rounding (1e-12 of the rows' `scale`, the size of the terms their values
    are computed from): a line beneath another at both ends is beneath it all between, so it is
    never its swing's extreme. `at_ends` (R, 2), signed so that the higher binds; each row is
    tested against its swing's highest row at either end."""
    rows = np.arange(len(swing))
    dominated = np.zeros(len(swing), bool)
    for end in (0, 1):
        v = at_ends[:, end]
        top = np.maximum.reduceat(v, starts).take(swing)
        champion = np.minimum.reduceat(np.where(v == top, rows, len(rows)), starts).take(swing)
        below = at_ends.take(champion, axis=0) - at_ends
        margin = 1e-12 * (scale.take(champion) + scale)
        dominated |= (below[:, 0] > margin) & (below[:, 1] > margin)
    return dominated
