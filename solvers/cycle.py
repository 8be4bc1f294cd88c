"""Looping walk cycles for games: one or two strides of a level walk at a speed, in place, whose
last frame is its first.

The gait is eq. 1 and 2's for the speed (and the style's overrides), its step duration rounded so
a stride lasts a whole number of frames (the step length follows, so the speed holds). A straight
walk on flat ground long enough to reach its steady state is synthesised by the engine, and the
cycle cut from its middle, from a left heel strike: frames 0..N with frame N one stride (or two)
on. What is left of the difference between frame N and frame 0 carried one stride forward (the
engine's steady state repeats to ~1e-5) is spread evenly over the cycle, segment by segment, so
frame N is exactly frame 0 moved by the travel; then the travel is taken off (or handed to a
root: `Motion.root`), so the cycle walks in place where it started.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .engine import Engine, WalkRequest
from .errors import WalkerError
from .high.gait import gait_for
from .motion import Motion
from .settings import WalkSettings
from .shared.skeleton import SEGMENT_INDEX, RigGeometry
from .shared.transforms import apply, axis_angle, axis_angle_from_matrix, relative_rigid, rigid
from .world.path import Path
from .world.terrain import Flat

_LEAD, _TAIL = 8, 6  # steps walked before the cycle starts and after it ends


@dataclasses.dataclass
class Cycle:
    """A looping cycle: `motion` has N + 1 frames, the last the first again (in place, or moved
    by `travel` where the root keeps it: `motion.root`)."""

    motion: Motion
    speed: float
    strides: int
    travel: np.ndarray  # (3,) world displacement over one cycle, taken off the body
    walked: Motion  # the walk's frames the cycle is cut from, travelling: for the self-check
    ground: Flat  # the floor it walked on

    @property
    def frames(self) -> int:
        """Distinct frames of the loop (N: frame N repeats frame 0)."""
        return self.motion.frames - 1


def cycle_settings(settings: WalkSettings, rig: RigGeometry, fps: float, strides: int) -> WalkSettings:
    """The settings whose stride lasts a whole number of frames at `fps`, at the same speed."""
    if strides not in (1, 2):
        raise WalkerError(f"a cycle is one or two strides, not {strides}")
    gait = gait_for(settings, rig)
    frames = max(8, round(2 * strides * gait.step_duration * fps))
    step = frames / (2.0 * strides * fps)  # seconds per step
    return settings.replace(step_length=gait.speed * step, cadence=60.0 / step, speed=gait.speed)


def make_cycle(
    rig: RigGeometry,
    settings: WalkSettings,
    fps: float,
    strides: int = 1,
    start=(0.0, 0.0, 0.0),
    heading: float = -math.pi / 2,
    keep_travel: bool = False,
) -> Cycle:
    """A cycle of `strides` strides at `settings.speed`, standing at world `start` (the sole's
    height), facing `heading` (radians from +X; -π/2 faces -Y, the canonical rest facing).
    `keep_travel` leaves the travel on the body and gives it as `motion.root`."""
    settings = cycle_settings(settings, rig, fps, strides)
    gait = gait_for(settings, rig)
    forward = np.array([math.cos(heading), math.sin(heading), 0.0])
    start = np.asarray(start, float)
    length = (2 * strides + _LEAD + _TAIL) * gait.step_length
    path = Path(np.array([start, start + length * forward]))
    ground = Flat(float(start[2]))
    walk = Engine().synthesize(WalkRequest(path, ground, rig, settings, fps=fps))
    first = _first_frame(walk, 2 * strides, fps)
    N = round(2 * strides * gait.step_duration * fps)
    cut = slice(first, first + N + 1)
    T = _close_loop(walk.transforms[cut])
    pelvis = apply(T[:, SEGMENT_INDEX["pelvis"]], rig.head_of("pelvis"))  # the hip centre
    travel = (pelvis[-1] - pelvis[0]) * [1.0, 1.0, 0.0]
    so_far = np.outer(np.arange(N + 1) / N, travel)  # the travel at each frame
    home = np.dot(pelvis[0] - start, forward) * forward  # back to the start along the walk
    offset = home + (np.zeros_like(so_far) if keep_travel else so_far)  # (N + 1, 3)
    T[..., :3, 3] -= offset[:, None, :]
    t0 = walk.times[first]
    motion = Motion(
        fps,
        walk.times[cut] - t0,
        T,
        _shifted(walk.plan, t0),
        rig,
        walk.heel_down[cut],
        walk.ball_down[cut],
        {"cycle_first_frame": first},
    )
    if keep_travel:
        motion.root = rigid(np.broadcast_to(np.eye(3), (N + 1, 3, 3)), so_far)
    walked = dataclasses.replace(motion, transforms=walk.transforms[cut], diagnostics={}, root=None)
    return Cycle(motion, gait.speed, strides, travel, walked, ground)


def _first_frame(walk: Motion, steps: int, fps: float) -> int:
    """The frame of the left heel strike in the steady middle of the walk."""
    plan = walk.plan
    left = [k for k in range(len(plan)) if plan.side[k] == 0 and _LEAD - 2 <= k <= len(plan) - steps - _TAIL]
    if not left:
        raise WalkerError("the cycle's walk is too short to reach a steady stride")
    return int(round(plan.heel_strike[left[0]] * fps))


def _close_loop(T: np.ndarray) -> np.ndarray:
    """(N + 1, S, 4, 4) with frame N exactly frame 0 carried by the pelvis's travel: the
    residual of each segment spread evenly over the frames (rotation about its axis, translation
    along a line), so the loop closes without a jump."""
    N = len(T) - 1
    travel = T[-1, SEGMENT_INDEX["pelvis"], :3, 3] - T[0, SEGMENT_INDEX["pelvis"], :3, 3]
    travel[2] = 0.0
    shifted = T[0].copy()
    shifted[:, :3, 3] += travel
    error = relative_rigid(T[-1], shifted)  # (S, 4, 4): T_N · error = shifted start
    aa = axis_angle_from_matrix(error[:, :3, :3])  # (S, 4): angle, axis
    share = np.arange(N + 1)[:, None] / N  # (N + 1, 1)
    rot = axis_angle(aa[None, :, 1:], aa[None, :, 0] * share)  # (N + 1, S, 3, 3)
    fix = rigid(rot, error[None, :, :3, 3] * share[..., None])
    return T @ fix


def _shifted(plan, t0: float):
    """The plan with its contact times counted from `t0` (the cycle's first frame)."""
    times = ("heel_strike", "foot_flat", "heel_off", "toe_off")
    return dataclasses.replace(plan, **{k: getattr(plan, k) - t0 for k in times}, end_time=plan.end_time - t0)
