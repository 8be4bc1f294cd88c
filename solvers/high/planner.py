"""Footprint planning (paper §4.2): footprints and contact timings along the route over terrain.

The plan starts and ends standing (feet side by side), alternates feet at ± half the step width
with a small toe-out, and adapts each step's length to
  * direction change: past a heading-change threshold the step shortens, its duration unchanged;
  * terrain status: heights at heel, ball, toe (and across the sole) must lie on one plane, so no
    footprint straddles a stair nosing or a box rim; the footprint moves by lengthening or
    shortening the step;
  * locomotion strategy: two-step look-ahead, the step length interpolated from the previous,
    current (estimated) and next (estimated) steps.
On stairs each step crosses at most one rising and one falling edge, so the walker puts one foot
per tread (step-over-step). Rises, obstacles and gaps it cannot manage are reported with where
they are (`Plan.problems`), never walked through.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import WalkerError
from ..shared.skeleton import LEFT, RIGHT, SIDE_SIGN, RigGeometry
from ..world.path import Path
from .gait import GaitParams
from .options import PlanOptions
from .survey import FootGeometry, Survey, crossed_edges
from .timings import contact_timings


@dataclass
class Problem:
    kind: str  # 'rise', 'obstacle', 'gap', 'slope', 'start', 'end'
    s: float
    location: tuple
    message: str


@dataclass
class Plan:
    """Footprints in walking order with contact timings (seconds from the walk's start).

    Footprints 0 and 1 are the standing start (left, right); the last two the standing end.
    A foot leaves footprint k at `toe_off[k]` and lands on footprint k + 2 at `heel_strike[k+2]`.
    """

    side: np.ndarray
    s: np.ndarray
    position: np.ndarray  # (N, 3) sole point under the ankle, on the terrain
    heading: np.ndarray  # (N,) foot yaw, toe-out included
    normal: np.ndarray  # (N, 3) surface normal under the foot
    crosses_edge: np.ndarray  # (N,) bool: a stair edge lies between this footprint and a neighbour
    heel_strike: np.ndarray
    foot_flat: np.ndarray
    heel_off: np.ndarray
    toe_off: np.ndarray
    end_time: float
    gait: GaitParams
    foot: FootGeometry
    path: Path
    problems: list = field(default_factory=list)
    survey: Survey | None = field(default=None, repr=False, compare=False)  # for re-planning

    def __len__(self):
        return len(self.s)

    @property
    def step_lengths(self) -> np.ndarray:
        """Along-route distance between successive footprints (opposite feet)."""
        return np.diff(self.s)

    @property
    def duration(self) -> float:
        return self.end_time

    @property
    def steps(self) -> int:
        """Steps taken: every footprint after the standing start."""
        return len(self.s) - 2

    def outlines(self) -> np.ndarray:
        """(N, 4, 3) foot outlines on the terrain, for the overlay and overlap checks."""
        local = self.foot.outline()
        c, s = np.cos(self.heading), np.sin(self.heading)
        x = local[None, :, 0] * c[:, None] - local[None, :, 1] * s[:, None]
        y = local[None, :, 0] * s[:, None] + local[None, :, 1] * c[:, None]
        n = self.normal
        z = -(n[:, None, 0] * x + n[:, None, 1] * y) / n[:, None, 2]
        return self.position[:, None, :] + np.stack([x, y, z], -1)


def plan_footprints(
    path: Path,
    terrain,
    gait: GaitParams,
    rig: RigGeometry,
    opts: PlanOptions = PlanOptions(),
    survey: Survey | None = None,
) -> Plan:
    """The footprint plan for walking `path` over `terrain` (see module docstring). `survey`, a
    previous plan's, is re-used when it `serves` this one (it is most of a plan's cost)."""
    foot = FootGeometry.from_rig(rig)
    lateral = 0.5 * gait.step_width
    if survey is not None and survey.serves(path, terrain, foot, opts, lateral, gait.toe_out):
        sv = survey
    else:
        sv = Survey(path, terrain, foot, opts, lateral, gait.toe_out)
    stand_lateral = 0.5 * float(abs(rig.joint("ankle", "L")[0] - rig.joint("ankle", "R")[0]))
    # standing start: both feet at the first route point where they fit
    start = _stand(sv, stand_lateral, 0.0, 0.0, +1, min(0.5, 0.5 * path.length))
    if start is None:
        raise WalkerError(
            _problem(sv, "start", 0.0, "the route starts where the walker cannot stand").message
        )
    steps = _Steps(sv, gait, rig, opts, start)
    steps.walk()
    if not steps.problems:
        # the closing footprint: the trailing foot comes alongside the last one
        end = _stand(
            sv, lateral, gait.toe_out, steps.s_prev, -1, min(0.3, 0.5 * gait.step_length), sides=(steps.side,)
        )
        if end is None:
            steps.problems.append(
                _problem(sv, "end", steps.s_prev, "the route ends where the walker cannot stand")
            )
        else:
            steps.prints.append((steps.side, end))
            steps.durations.append(steps.durations[-1])
    timed = opts.speed_marks and len(steps.durations) == len(steps.prints)
    durations = steps.durations if timed else None
    return _assemble(
        steps.prints, sv, gait, foot, path, opts, lateral, stand_lateral, steps.problems, durations
    )


class _Steps:
    """The walking footprints of plan_footprints, placed one step at a time from the standing
    start: nominal length (eq. 1, shortened in turns), two-step look-ahead, and the nearest
    acceptable place on the survey."""

    def __init__(self, sv: Survey, gait: GaitParams, rig: RigGeometry, opts: PlanOptions, start: float):
        self.sv, self.opts, self.path = sv, opts, sv.path
        self.L0 = gait.step_length
        self.max_rise = opts.max_rise * rig.leg_length
        self.overrides = dict(opts.step_overrides)
        self.problems: list[Problem] = []
        self.prints = [(LEFT, start), (RIGHT, start)]
        self.s_prev_side = {LEFT: start, RIGHT: start}
        self.z_of = {0: sv.sides[LEFT]["z"][sv.index(start)], 1: sv.sides[RIGHT]["z"][sv.index(start)]}
        self.s_prev, self.L_prev, self.side, self.k = start, self.L0, LEFT, 2
        self.speeds = sorted((float(a), float(v)) for a, v in opts.speed_marks)
        self.v0, self.T0 = gait.speed, gait.step_duration
        self.Lv = self.L0  # eq. 1's length at the current speed (ramped), before turns shorten it
        self.durations = [self.T0, self.T0]  # per footprint: the step that lands on it
        self.threshold = math.radians(opts.turn_threshold_deg)
        # per step, what its look-ahead asks twice, and what the step before asked: its
        # look-ahead's next step is often this one (each keyed on everything it depends on)
        self._nominals, self._windows = _Recent(), _Recent()

    def walk(self):
        """Footprints until the route's end (or the first place no footprint fits)."""
        sv, s_end = self.sv, self.path.length
        while s_end - self.s_prev > 1e-6:
            side, k, s_prev = self.side, self.k, self.s_prev
            s_same = self.s_prev_side[side]
            z_prev, z_same = self.z_of[1 - (k % 2)], self.z_of[k % 2]
            target, final = self._target(side, k, s_prev, s_same, z_prev, z_same)
            s_k = self.snap(target, side, s_prev, s_same, z_prev, z_same)
            if s_k is None:
                self.problems.append(_diagnose(sv, side, s_prev, z_prev, self.max_rise, self.opts, self.L0))
                break
            self.prints.append((side, s_k))
            self._time_step(s_prev, s_k, k)
            self.z_of[k % 2] = sv.sides[side]["z"][sv.index(s_k)]
            self.s_prev_side[side] = s_k
            self.L_prev, self.s_prev, self.side, self.k = s_k - s_prev, s_k, 1 - side, k + 1
            self._nominals.step()
            self._windows.step()
            if final:
                break

    def _target(self, side, k, s_prev, s_same, z_prev, z_same):
        """Where footprint k should go, and whether it is the last walking footprint: the route's
        end when it is within reach, half the rest before it, else the look-ahead estimate
        (§4.2: previous, current and next step lengths)."""
        s_end = self.path.length
        length = self.nominal(s_prev, k)
        remaining = s_end - s_prev
        if remaining <= 1.05 * length:
            return s_end, True
        if remaining < 1.6 * length:
            return s_prev + 0.5 * remaining, False
        cur = self.snap(s_prev + length, side, s_prev, s_same, z_prev, z_same)
        if cur is None or k in self.overrides:
            return s_prev + length, False
        z_cur = self.sv.sides[side]["z"][self.sv.index(cur)]
        nxt = self.snap(cur + self.nominal(cur, k + 1), 1 - side, cur, s_prev, z_cur, z_prev)
        L_cur = cur - s_prev
        L_next = (nxt - cur) if nxt is not None else L_cur
        return s_prev + 0.25 * self.L_prev + 0.5 * L_cur + 0.25 * L_next, False

    def nominal(self, s_from, k) -> float:
        """Step k's length from `s_from`: an override, or eq. 1's shortened past the turn
        threshold by the heading change over the step (duration unchanged, §4.2)."""
        if k in self.overrides:
            return float(self.overrides[k])
        key = (s_from, k, self.Lv)
        if key in self._nominals:  # the look-ahead and the step's timing ask alike
            return self._nominals[key]
        path, opts, L0 = self.path, self.opts, self.speed_length(s_from)
        length, h0, end = L0, path.heading(s_from), path.length
        for _ in range(4):  # fixed point: a shorter step turns less
            turn = abs(float(path.heading(min(s_from + length, end)) - h0))
            target = L0 * max(opts.min_step, 1.0 - opts.turn_gain * max(0.0, turn - self.threshold))
            length = 0.5 * (length + target)
        self._nominals[key] = length
        return length

    def _time_step(self, s_prev, s_k, k):
        """The duration of step k under speed marks: eq. 2 with eq. 1 (T ∝ 1 / length) for the
        length it was given before turns shortened it (§4.2: a turn keeps the duration), kept
        within the speed ramp of the step's planned length."""
        lv = self.speed_length(s_prev)
        turned = self.nominal(s_prev, k) / lv
        ramp = self.opts.speed_ramp
        length = min(max((s_k - s_prev) / turned, lv / ramp), lv * ramp)
        self.Lv = lv
        self.durations.append(self.T0 * self.L0 / length)

    def speed_length(self, s_from) -> float:
        """Eq. 1's step length at the speed marked for `s_from` (L ∝ √S), changing from the
        previous step's by at most `speed_ramp`: the new speed is reached over the steps a
        walker needs (§4.2's step length adaptation, applied to a change of speed)."""
        if not self.speeds:
            return self.L0
        v = self.v0
        for at, speed in self.speeds:
            if s_from >= at:
                v = speed
        target = self.L0 * math.sqrt(v / self.v0)
        ramp = self.opts.speed_ramp
        return min(max(target, self.Lv / ramp), self.Lv * ramp)

    def snap(self, target, side, s_prev, s_same, z_prev, z_same):
        """Nearest acceptable route position to `target` for a foot on `side`, or None."""
        window = self._window(side, s_prev, s_same, z_prev, z_same)
        if window is None:
            return None
        i0, i1, ok, cand, s_cand = window
        # the candidate nearest the target, the earlier one of two as near (as argmin would)
        n = int(np.searchsorted(s_cand, target))
        if n == len(cand) or (n > 0 and abs(s_cand[n - 1] - target) <= abs(s_cand[n] - target)):
            n -= 1
        best = cand[n]
        # inside a run of acceptable samples the exact target is acceptable too
        it = math.floor(target / self.opts.sample_spacing)
        if i0 <= it < i1 and best in (it, it + 1) and ok[it - i0] and ok[it + 1 - i0]:
            return float(target)
        return float(self.sv.s[best])

    def _window(self, side, s_prev, s_same, z_prev, z_same):
        """The survey samples i0..i1 a foot on `side` may land on from there, as (i0, i1, ok,
        the samples where ok, their route positions), `ok` where a sample is of the most
        preferred kind among the reachable ones (survey: wholly on one plane with room behind
        the heel to land, on one plane, overhanging with room, ...); None where none is.
        Kept for the step: its target and its look-ahead ask for the same window."""
        key = (side, s_prev, s_same, z_prev, z_same, self.Lv)
        if key in self._windows:
            return self._windows[key]
        sv, opts, L0 = self.sv, self.opts, self.Lv
        lo = max(s_prev - 0.1 * L0, s_same + 0.15 * L0)  # each foot advances: no endless loop
        hi = min(self.path.length, s_prev + opts.max_step * L0)
        i0, i1 = sv.index(lo), sv.index(hi)
        window = None
        if i1 >= i0:
            d = sv.sides[side]
            reach = self._reachable(d, i0, i1, s_prev, s_same, z_prev, z_same)
            kind = np.where(reach, d["preference"][i0 : i1 + 1], 4)
            first = kind.min()
            if first < 4:
                ok = kind == first
                cand = np.flatnonzero(ok) + i0
                window = (i0, i1, ok, cand, sv.s[cand])
        self._windows[key] = window
        return window

    def _reachable(self, d, i0, i1, s_prev, s_same, z_prev, z_same):
        """Which survey samples i0..i1 a foot can step to: within the rise limit of the other
        foot, one riser at a time, nothing too high in the swing foot's lane."""
        sv, max_rise = self.sv, self.max_rise
        z = d["z"][i0 : i1 + 1]
        ok = np.abs(z - z_prev) <= max_rise
        # one riser at a time, counted between the balls of the feet (the ball always rests on
        # the foot's support, even where a long foot overhangs a nosing)
        ip = sv.index(s_prev + sv.foot.ball)
        ok &= sv.up_at_ball[i0 : i1 + 1] <= sv.up[ip] + 1
        ok &= sv.down_at_ball[i0 : i1 + 1] <= sv.down[ip] + 1
        # nothing in the swing foot's lane higher than it can step over (i0 >= isame: each
        # foot advances)
        isame = sv.index(s_same)
        peak = np.maximum.accumulate(d["lane_low"][isame : i1 + 1])[i0 - isame :]
        ok &= peak - np.maximum(z_same, z) <= max_rise
        return ok


class _Recent:
    """A cache of this step's entries and the step before's: a walk's steps ask for what their
    neighbours asked, never for what steps further back did (so it stays a few entries long)."""

    def __init__(self):
        self._now, self._before = {}, {}

    def __contains__(self, key):
        return key in self._now or key in self._before

    def __getitem__(self, key):
        if key not in self._now:
            self._now[key] = self._before[key]
        return self._now[key]

    def __setitem__(self, key, value):
        self._now[key] = value

    def step(self):
        """The next step: this step's entries become the step before's."""
        self._before, self._now = self._now, {}


def plan_from_footprints(
    path: Path,
    terrain,
    gait: GaitParams,
    rig: RigGeometry,
    sides,
    xy,
    headings,
    opts: PlanOptions = PlanOptions(),
) -> Plan:
    """A plan through footprints the user placed (edited footprint empties): heights and surface
    frames from the terrain, timings as for planned ones. Footprints that straddle an edge or
    have no ground are reported like planned ones, with where they are."""
    sides = np.asarray(sides, int)
    xy = np.asarray(xy, float).reshape(-1, 2)
    headings = np.asarray(headings, float)
    n = len(sides)
    if n < 4:
        raise WalkerError(
            "edited footprints: at least the two standing start and two standing end footprints are needed"
        )
    if np.any(sides[1:] == sides[:-1]):
        k = int(np.nonzero(sides[1:] == sides[:-1])[0][0]) + 1
        raise WalkerError(
            f"edited footprints: footprint {k} is on the same foot as the one before; feet must alternate"
        )
    foot = FootGeometry.from_rig(rig)
    sv = Survey(path, terrain, foot, opts, 0.5 * gait.step_width, gait.toe_out)
    fit = sv.fit(xy, headings)
    s, _ = path.project(xy)
    problems = []
    for k in np.nonzero(~(fit["ok"] | fit["overhang"]))[0]:
        what = "has no ground under it" if not fit["ground"][k] else "straddles an edge or is too steep"
        problems.append(_problem(sv, "edge", float(s[k]), f"edited footprint {k} {what}"))
    edge = crossed_edges(sv, s, foot.ball)
    return Plan(
        side=sides,
        s=np.maximum.accumulate(s),
        position=np.column_stack([xy, fit["z"]]),
        heading=headings,
        normal=fit["normal"],
        crosses_edge=edge,
        **contact_timings(n, gait, edge, opts),
        gait=gait,
        foot=foot,
        path=path,
        problems=problems,
    )


def _stand(sv: Survey, lateral, toe_out, s, direction, reach, sides=(LEFT, RIGHT)):
    """First route position from `s` in `direction` within `reach` where the given feet can stand
    at `lateral` from the route."""
    cand = np.arange(0.0, reach + 1e-9, sv.opts.sample_spacing) * direction + s
    cand = cand[(cand >= 0) & (cand <= sv.path.length)]
    ok = np.ones(len(cand), bool)
    for side in sides:
        ok &= sv.footprint(cand, side, lateral, toe_out)["ok"]
    return float(cand[np.argmax(ok)]) if ok.any() else None


def _problem(sv: Survey, kind, s, message):
    xy = sv.path.point(s)
    z = sv.centre[sv.index(s)]
    z = 0.0 if np.isnan(z) else float(z)
    where = f"at ({xy[0]:.2f}, {xy[1]:.2f}, {z:.2f}), {s:.2f} m along the route"
    return Problem(kind, float(s), (float(xy[0]), float(xy[1]), z), f"{message} {where}")


def _diagnose(sv: Survey, side, s_prev, z_prev, max_rise, opts, L0) -> Problem:
    """Why no footprint fits ahead of `s_prev`: the first rise, obstacle or gap in reach."""
    i0 = sv.index(s_prev + sv.foot.toe)
    i1 = sv.index(s_prev + opts.max_step * L0 + sv.foot.toe - sv.foot.heel)
    lane = sv.sides[side]["lane_max"][i0 : i1 + 1]
    centre = sv.centre[i0 : i1 + 1]
    for i in range(len(centre)):
        zc = centre[i]
        if np.isnan(zc) and np.isnan(lane[i]):
            return _problem(sv, "gap", sv.s[i0 + i], "no ground to step on (a gap wider than a step)")
        rise = np.nanmax([zc, lane[i]]) - z_prev
        if rise > max_rise and _steep(sv.sides[side], i0 + i, opts):
            return _problem(
                sv,
                "slope",
                sv.s[i0 + i],
                f"the ground rises at {sv.sides[side]['slope'][i0 + i]:.0f}°, "
                f"steeper than the {opts.max_slope_deg:.0f}° a walker can climb",
            )
        if rise > max_rise:
            # a wall (the surface beyond stays high) or an obstacle (it comes back down)
            beyond = centre[i:]
            kind = "rise" if np.all(beyond[~np.isnan(beyond)] - z_prev > max_rise) else "obstacle"
            what = (
                f"a rise of {rise:.2f} m is too high to climb"
                if kind == "rise"
                else f"an obstacle {rise:.2f} m high is too high to step over"
            )
            return _problem(sv, kind, sv.s[i0 + i], f"{what} (limit {max_rise:.2f} m)")
    d = sv.sides[side]
    j = slice(i0, i1 + 1)
    if not np.any(d["slope_ok"][j] & d["ground"][j]):
        return _problem(sv, "slope", s_prev, f"the ground is steeper than {opts.max_slope_deg:.0f}°")
    return _problem(sv, "edge", s_prev, "no flat place for the next foot within a step's reach")


def _steep(d, i, opts) -> bool:
    """Whether survey sample `i` is a slope too steep (the sole fits one plane there, and it is
    too steep), not a step up: a long steep slope outgrows the rise limit only gradually."""
    return bool(d["ground"][i] and d["flat"][i] and not d["slope_ok"][i])


def _clear_laterals(s, path: Path, foot: FootGeometry, lateral: float, toe_out: float) -> np.ndarray:
    """Each footprint's distance from the route: the step width's half, widened where the feet
    would pass through each other: never closer than the feet side by side allow, turned out by
    `toe_out` about the ankle (a narrow stance), and more in a turn, by the foot's width times the sine of
    half the heading change from the footprint before to the one after (the swing foot cuts
    the turn's corner across the stance foot). The least widening that clears the feet
    (solvers/quality/checks.py) on the test scenes, every style, both test rigs."""
    margin = 0.1 * foot.half_width
    # the ball is the foot's widest part, the heel and the toe tip about 0.6 of it
    # (checks._FOOT_SPHERES); turned out, the heels come closer, turned in, the toes
    end = -foot.heel if toe_out > 0 else foot.toe
    ends = 0.6 * foot.half_width + end * abs(np.sin(toe_out))
    side_by_side = max(foot.half_width * np.cos(toe_out), ends) + margin
    heading = path.heading(s)
    turn = np.zeros(len(s))
    if len(s) > 2:
        turn[1:-1] = np.abs(heading[2:] - heading[:-2])
    widen = 2.0 * foot.half_width * np.sin(0.5 * np.minimum(turn, np.pi))
    return np.maximum(lateral, side_by_side) + widen


def _assemble(
    prints,
    sv: Survey,
    gait: GaitParams,
    foot: FootGeometry,
    path: Path,
    opts: PlanOptions,
    lateral,
    stand_lateral,
    problems,
    durations=None,
) -> Plan:
    side = np.array([p[0] for p in prints])
    s = np.array([p[1] for p in prints])
    n = len(s)
    lat = _clear_laterals(s, path, foot, lateral, gait.toe_out)
    lat[:2] = stand_lateral  # the rest pose's stance; the walk ends at the walking step width
    toe_out = np.where(np.arange(n) < 2, 0.0, gait.toe_out)
    sign = SIDE_SIGN[side]
    fit = sv.fit(path.to_world_xy(s, sign * lat), path.heading(s) + sign * toe_out)
    xy, yaw, normal = fit["xy"], fit["yaw"], fit["normal"]
    position = np.column_stack([xy, fit["z"]])
    edge = crossed_edges(sv, s, foot.ball)
    return Plan(
        side=side,
        s=s,
        position=position,
        heading=yaw,
        normal=normal,
        crosses_edge=edge,
        **contact_timings(n, gait, edge, opts, durations),
        gait=gait,
        foot=foot,
        path=path,
        problems=problems,
        survey=sv,
    )
