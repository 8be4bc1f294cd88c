"""From route, terrain, rig and settings to a Motion: the paper's levels as one explicit list of
stages, run in order, each cached on exactly what it reads.

    plan     §4     gait parameters (eq. 1, 2) and the footprint plan        high/planner.py
    support  §5.1-2 stance feet, pelvis summits and eq. 3 valleys            middle/support.py
    swing    §5.3   collision-free swing feet, then the legs by IK           middle/legs.py
    upper    §6     trunk, head and arms (gait determinants are in the pelvis) low/upper_body.py

Motion modules (§6.2) overwrite the result afterwards, at baking. A stage's cache key is the
previous stage's result and the request's inputs it reads (held, and compared by identity, so an
input that was freed can never pass for a new one at the same address), the values it reads
(compared by value) and the settings whose `stage` column in presets/parameters.toml names it.
A change to a setting therefore re-runs its stage and every later one, and nothing before.
`Engine.stats` counts how often each stage really ran (the tests and the live update rely on it).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from .errors import UnwalkableError
from .high.gait import gait_for
from .high.options import PlanOptions
from .high.planner import Plan, plan_footprints
from .low.upper_body import with_upper_body
from .middle.legs import build_lower_body
from .middle.support import build_support
from .motion import Motion
from .settings import WalkSettings
from .shared.curves import Profile
from .shared.skeleton import RigGeometry
from .world.path import Path


@dataclass
class WalkRequest:
    path: Path
    terrain: object
    rig: RigGeometry
    settings: WalkSettings = field(default_factory=WalkSettings)
    fps: float = 24.0
    plan_options: PlanOptions = field(default_factory=PlanOptions)
    plan: Plan | None = None  # a ready (e.g. user-edited) plan replaces the planner


@dataclass(frozen=True)
class Stage:
    """One stage: `run(request, previous stage's result, profiles, its own last result)`; `holds`
    the request fields it reads that are compared by identity, `values` those compared by value.
    The last result is for re-using inner work that still applies, which the stage checks."""

    name: str
    run: Callable
    holds: tuple = ()
    values: tuple = ()


def _plan(req: WalkRequest, _previous, _profiles, last: Plan | None) -> Plan:
    """The plan; a gait change (speed, cadence, ...) re-plans over the last plan's survey when
    route, terrain, foot, step width and toe-out are unchanged (the survey checks)."""
    if req.plan is not None:
        return req.plan
    gait = gait_for(req.settings, req.rig)
    survey = last.survey if last is not None else None
    return plan_footprints(req.path, req.terrain, gait, req.rig, req.plan_options, survey)


def _support(req: WalkRequest, plan, profiles, _last):
    return build_support(plan, req.rig, req.settings, profiles["pelvis"])


def _swing(req: WalkRequest, support, profiles, last):
    """The swing feet and legs; a clearance change re-fits the swings on the last fit's rows."""
    return build_lower_body(support, req.terrain, req.settings, req.fps, profiles["swing"], last)


def _upper(req: WalkRequest, lower, _profiles, _last) -> Motion:
    return with_upper_body(lower, req.rig, req.settings, req.fps)


STAGES = (
    Stage("plan", _plan, holds=("path", "terrain", "rig", "plan"), values=("plan_options",)),
    Stage("support", _support, holds=("rig",)),
    Stage("swing", _swing, holds=("terrain",), values=("fps",)),
    Stage("upper", _upper, holds=("rig",), values=("fps",)),
)


class _Cache:
    """The last result of one stage and the key it was computed for."""

    def __init__(self):
        self.held, self.values, self.result = None, None, None

    def hit(self, held: tuple, values: tuple) -> bool:
        return (
            self.held is not None
            and len(held) == len(self.held)
            and all(a is b for a, b in zip(held, self.held))
            and values == self.values
        )


class Engine:
    """Synthesises walks stage by stage (STAGES), re-running only what a change touches."""

    def __init__(self):
        self._caches = {stage.name: _Cache() for stage in STAGES}
        self.stats = {**{stage.name: 0 for stage in STAGES}, "syntheses": 0}
        self._profiles = {"pelvis": Profile.named("pelvis"), "swing": Profile.named("swing")}

    def _run(self, stage: Stage, req: WalkRequest, previous):
        held = (previous, *(getattr(req, name) for name in stage.holds))
        values = (*(getattr(req, name) for name in stage.values), req.settings.of_stage(stage.name))
        cache = self._caches[stage.name]
        if not cache.hit(held, values):
            cache.result = stage.run(req, previous, self._profiles, cache.result)
            cache.held, cache.values = held, values
            self.stats[stage.name] += 1
        return cache.result

    def plan(self, req: WalkRequest) -> Plan:
        """The footprint plan only (Plan Footprints, the overlay)."""
        return self._run(STAGES[0], req, None)

    def synthesize(self, req: WalkRequest, progress=None) -> Motion:
        """The walk. Raises UnwalkableError where the plan found terrain it cannot walk."""
        result = None
        for i, stage in enumerate(STAGES):
            result = self._run(stage, req, result)
            if stage.name == "plan" and result.problems:
                raise UnwalkableError(result.problems[0].message, result.problems)
            if progress is not None:
                progress((i + 1) / len(STAGES))
        self.stats["syntheses"] += 1
        return result


def synthesize(req: WalkRequest) -> Motion:
    """Convenience: a fresh Engine, one motion."""
    return Engine().synthesize(req)
