"""Cubic Bézier segments and eq. 4's re-timing by a generic displacement-time profile.

Eq. 4: t_new = ∫₀^t f / ∫₀¹ f, with f the generic motion-captured speed pattern (paper §5.2
and §5.3, Appendix A/B). The profile is stored as its integral, displacement D(phase), so a
segment covering phases [a, b] of the profile is re-timed by W(τ) = (D(a + τ(b-a)) - D(a)) /
(D(b) - D(a)). Handles are placed so the curve's *time* velocity at each end is the one asked
for (`handles`), which makes adjacent segments C1 in time as well as in shape (collinear
control points, as the paper requires).
"""

from __future__ import annotations

import numpy as np

from ...presets.loader import load_profile


def cubic(p0, p1, p2, p3, u):
    """Points of cubic Béziers: control points (..., d), parameters u (...,) broadcast."""
    u = np.asarray(u, float)[..., None]
    v = 1.0 - u
    return v**3 * p0 + 3 * v * v * u * p1 + 3 * v * u * u * p2 + u**3 * p3


class Profile:
    """A generic displacement-time pattern D(phase), both normalised to [0, 1]."""

    def __init__(self, phase, displacement):
        self.phase = np.asarray(phase, float)
        self.disp = np.asarray(displacement, float)
        self.speed = np.gradient(self.disp, self.phase)

    @classmethod
    def named(cls, name: str) -> Profile:
        return cls(*load_profile(name))

    def D(self, phase):
        return np.interp(phase, self.phase, self.disp)

    def f(self, phase):
        """Relative speed at `phase` (mean 1 over the whole profile)."""
        return np.interp(phase, self.phase, self.speed)

    def retime(self, a, b, tau):
        """Eq. 4 for a segment covering profile phases [a, b]: normalised time -> parameter."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        tau = np.asarray(tau, float)
        da, db = self.D(a), self.D(b)
        return (self.D(a + tau * (b - a)) - da) / (db - da)

    def end_slopes(self, a, b):
        """dW/dτ at τ = 0 and τ = 1 of `retime(a, b, τ)`."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        span = (b - a) / (self.D(b) - self.D(a))
        return self.f(a) * span, self.f(b) * span


LINEAR = Profile([0.0, 1.0], [0.0, 1.0])


def handles(p0, v0, p3, v3, duration, slope0=1.0, slope3=1.0):
    """Inner control points so that the segment leaves p0 with time velocity v0 and reaches p3
    with v3, given the re-timing slopes dW/dτ at its ends."""
    duration = np.asarray(duration, float)[..., None]
    p1 = p0 + np.asarray(v0) * duration / (3.0 * np.asarray(slope0, float)[..., None])
    p2 = p3 - np.asarray(v3) * duration / (3.0 * np.asarray(slope3, float)[..., None])
    return p1, p2


def hermite_basis(x):
    """Cubic Hermite basis functions h00, h10, h01, h11 at x in [0, 1]."""
    x2, x3 = x * x, x * x * x
    return 2 * x3 - 3 * x2 + 1, x3 - 2 * x2 + x, -2 * x3 + 3 * x2, x3 - x2


def hermite(knots, values, slopes, t):
    """C1 piecewise-cubic Hermite curve through (knots, values) with the given slopes, at t.

    `knots` (K,); `values` and `slopes` (..., K) broadcasting with t[..., None] (one curve for
    all of t, or one per leading index); outside the knots the end values hold."""
    knots = np.asarray(knots, float)
    t = np.clip(np.asarray(t, float), knots[0], knots[-1])
    i = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, len(knots) - 2)
    a, b = knots[i], knots[i + 1]
    h00, h10, h01, h11 = hermite_basis((t - a) / (b - a))
    values, slopes = np.broadcast_arrays(np.asarray(values, float), np.asarray(slopes, float))
    if values.ndim == 1:  # one curve for all of t: plain indexing

        def take(arr, j):
            return arr[j]
    else:
        values = np.broadcast_to(values, t.shape + values.shape[-1:])
        slopes = np.broadcast_to(slopes, values.shape)

        def take(arr, j):
            return np.take_along_axis(arr, j[..., None], axis=-1)[..., 0]

    return (
        h00 * take(values, i)
        + h10 * (b - a) * take(slopes, i)
        + h01 * take(values, i + 1)
        + h11 * (b - a) * take(slopes, i + 1)
    )


def catmull_slopes(times, values):
    """Central-difference slopes (zero at both ends: start and end at rest)."""
    times = np.asarray(times, float)
    values = np.asarray(values, float)
    slopes = np.zeros_like(values)
    if len(times) > 2:
        dt = (times[2:] - times[:-2]).reshape((-1,) + (1,) * (values.ndim - 1))
        slopes[1:-1] = (values[2:] - values[:-2]) / dt
    return slopes


def smoothstep(x):
    x = np.clip(np.asarray(x, float), 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)
