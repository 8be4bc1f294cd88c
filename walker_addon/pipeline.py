"""Generate a walk for an armature from its Walker settings: the one path the operators, the live
update and the CLI share.

    gather (scene adapters -> WalkRequest) -> engine (Motion) -> self-check -> motion modules
    -> bake (Action)

Per armature an `Engine` and the adapted inputs are cached: a style change re-uses the route, the
terrain sampler and the footprint plan (the engine decides what a change touches). Every cached
input is keyed on its content (the route's points, the rig's bones, the terrain's fingerprint)
and held, so the engine's identity-keyed stages see the same objects while nothing changed.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, field

import bpy
import numpy as np

from ..solvers import directing
from ..solvers.cycle import make_cycle
from ..solvers.engine import Engine, WalkRequest
from ..solvers.errors import WalkerError
from ..solvers.high.gait import gait_for
from ..solvers.high.planner import Plan
from ..solvers.quality import checks
from ..solvers.settings import WalkSettings
from ..solvers.shared.skeleton import SEGMENTS
from ..solvers.world.path import Path
from . import props
from .output import bake, cycle, modules, rigify
from .scene import footprints, marks, rig, rig_state, route, terrain


@dataclass
class _Cache:
    """What one armature's last generation adapted from the scene, each with the key it was made
    for: {name: (key, value)}; `stats` counts how often each was made."""

    engine: Engine = field(default_factory=Engine)
    pieces: list = field(default_factory=list)  # the Engines of a directed walk's later pieces
    made: dict = field(default_factory=dict)
    stats: dict = field(default_factory=lambda: {"route": 0, "terrain": 0, "rig": 0})

    def get(self, name: str, key, make):
        """The cached `name` if it was made for `key`, else `make()` (cached under `key`)."""
        old = self.made.get(name)
        if old is not None and _same_key(old[0], key):
            return old[1]
        value = make()
        self.made[name] = (key, value)
        if name in self.stats:
            self.stats[name] += 1
        return value


def _same_key(a, b) -> bool:
    """Keys are tuples of plain values (numbers, strings, bytes, frozen dataclasses: compared by
    value) and of engine objects (route, terrain, rig: the same objects, which the cache holds,
    so an equal id can never be a new object)."""
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(_same_key(x, y) for x, y in zip(a, b))
    params = getattr(a, "__dataclass_params__", None)
    if isinstance(a, (str, bytes, int, float, np.generic, type(None))) or (
        params is not None and params.frozen
    ):
        return type(a) is type(b) and a == b
    return a is b


_CACHES: dict[int, _Cache] = {}


def check_frames(start: int, frames: int):
    """A WalkerError, before anything is written, when the walk's frames would not all be
    Blender frames."""
    if not (props.MIN_FRAME <= start and start + frames - 1 <= props.MAX_FRAME):
        raise WalkerError(
            f"a walk of {frames} frames from frame {start} does not fit Blender's frames "
            f"({props.MIN_FRAME} to {props.MAX_FRAME}): choose another Start Frame"
        )


def cache_for(obj) -> _Cache:
    cache = _CACHES.get(obj.session_uid)
    if cache is None:  # made only when missing: a new Engine loads the eq. 4 profiles
        cache = _CACHES[obj.session_uid] = _Cache()
    return cache


def clear_caches():
    _CACHES.clear()


@dataclass
class Inputs:
    """A walk request adapted from the scene, and what the baker needs to key the armature."""

    request: WalkRequest
    mapping: dict  # canonical segment -> the armature's bone
    frame: rig.RigFrame
    cache: _Cache
    root: str | None = None  # the root bone, where the rig has one
    marks: tuple = ()  # the route marks (solvers.directing.Mark)


def gather(scene, obj, path=None, speed=None, frame=None) -> Inputs:
    """Adapt the scene for `obj` (an armature with Walker settings), re-using what has not changed.
    `path` and `speed` replace the armature's own route and speed (the CLI's options). With
    `frame` (the walk's first), the route and the terrain are read as they are on that frame,
    whatever frame is current: a route carried by a moving object or animated ground is where
    the walk starts. Without it, as they are now (the viewport overlay, which must not change
    the frame from its depsgraph handler)."""
    if obj is None or obj.type != "ARMATURE":
        raise WalkerError("select an armature to walk")
    rig_state.check_editable(obj)
    rig_state.load_edit_mode(obj)
    if frame is None:
        return _gather(scene, obj, path, speed)
    with _at_frame(scene, frame):
        return _gather(scene, obj, path, speed)


@contextmanager
def _at_frame(scene, frame: int):
    """Evaluate the scene at `frame` inside the block; the current frame comes back after."""
    current = scene.frame_current, scene.frame_subframe
    if current == (frame, 0.0):
        yield
        return
    scene.frame_set(frame)
    try:
        yield
    finally:
        scene.frame_set(current[0], subframe=current[1])


def _gather(scene, obj, path, speed) -> Inputs:
    settings = obj.walker
    curve = path if path is not None else settings.path
    bpy.context.view_layer.update()  # transforms set by a script are evaluated first
    cache = cache_for(obj)
    points = route.route_points(curve)
    route_key = (curve.name, points.tobytes())
    walk_path = cache.get("route", route_key, lambda: Path(points, reversals=True))  # cusps: turned
    geometry, found, frame = _rig(obj, settings, cache)
    level = float(np.median(points[:, 2]))
    ground = _terrain(scene, obj, curve, settings, cache, (route_key, geometry.height, level), walk_path)
    values = props.setting_values(settings)
    if speed is not None:
        values["speed"] = speed
    fps = scene.render.fps / scene.render.fps_base
    request = WalkRequest(walk_path, ground, geometry, WalkSettings(**values), fps=fps)
    request.plan = _edited_plan(settings, cache, request)
    route_marks = marks.route_marks(settings, curve, walk_path)
    return Inputs(request, found.mapping, frame, cache, found.root, route_marks)


def _rig(obj, settings, cache):
    """(RigGeometry, bone mapping, RigFrame) of the armature, made again when its bones, its
    skinned meshes, its mapping settings or its transform change; the panel's mapping report
    says how it was mapped and what it lacks."""
    key = (
        obj.data.name,
        settings.bone_map,
        settings.sole_offset,
        tuple(getattr(settings.bones, rig.field_name(s)) for s in SEGMENTS),
        settings.bones.root,
        np.round(np.array(obj.matrix_world), 6).tobytes(),
        _bones_key(obj.data.bones),
        tuple(
            (m.name, len(m.data.vertices), np.round(np.array(m.matrix_world), 6).tobytes())
            for m in rig.skinned_meshes(obj)
        ),
    )

    def make():
        found = rig.bone_mapping(obj)
        geometry, frame = rig.rig_geometry(obj, found)
        return geometry, found, frame

    geometry, found, frame = cache.get("rig", key, make)
    props.set_mapping_report(settings, found)
    return geometry, found, frame


def _bones_key(bones) -> tuple:
    """The bones' names and rest heads and tails, read in two batches (one key, not 18 tuples)."""
    ends = np.empty((2, len(bones) * 3), np.float32)
    bones.foreach_get("head_local", ends[0])
    bones.foreach_get("tail_local", ends[1])
    return tuple(b.name for b in bones), ends.tobytes()


def _terrain(scene, obj, curve, settings, cache, walk_key, walk_path):
    """The MeshTerrain under the route, made again when the ground meshes, the route or the
    walker's height change (`walk_key`: the route's key, the standing height, the route's
    height)."""
    objs = terrain.terrain_objects(scene, bpy.context.view_layer, obj, curve, settings.terrain)
    meshes = terrain.read_meshes(objs, bpy.context.evaluated_depsgraph_get())  # once per generation
    key = (terrain.fingerprint(meshes), walk_key)
    _, headroom, level = walk_key
    return cache.get("terrain", key, lambda: terrain.build_terrain(meshes, walk_path.xy, headroom, level))


def _edited_plan(settings, cache, request):
    """A plan through the user's edited footprint empties, or None when there are none. The same
    Plan object while the empties and the planning inputs are unchanged, so the engine's caches
    (keyed on the plan) keep the lower body across style changes."""
    if settings.footprints is None:
        return None
    empties = footprints.read_empties(settings.footprints)
    key = (
        tuple(a.tobytes() for a in empties),
        request.path,
        request.terrain,
        request.rig,
        gait_for(request.settings, request.rig),
        request.plan_options,
    )
    return cache.get("edited", key, lambda: footprints.plan_from_empties(empties, request))


def _directed(inputs: Inputs):
    """The pieces of the walk its route marks and sharp corners make (solvers/directing.py),
    kept while what they are planned from is unchanged; None for edited footprints (the user's
    footprints are the steps)."""
    req = inputs.request
    if req.plan is not None:
        return None
    key = (req.path, req.terrain, req.rig, gait_for(req.settings, req.rig), req.plan_options, inputs.marks)
    return inputs.cache.get("directed", key, lambda: directing.pieces(req, inputs.marks))


def walk_motion(inputs: Inputs, progress=None):
    """The motion: the engine's walk, directed by the route marks (each piece its own Engine)."""
    cache = inputs.cache
    planned = _directed(inputs)
    if planned is None:
        return cache.engine.synthesize(inputs.request, progress=progress)

    def engine_for(i):
        while len(cache.pieces) < i:
            cache.pieces.append(Engine())
        return cache.engine if i == 0 else cache.pieces[i - 1]

    return directing.direct(inputs.request, inputs.marks, engine_for, planned, progress)


def plan_walk(scene, obj, frame=None) -> Plan:
    """The footprint plan only (Plan Footprints, the overlay): the steps the route marks and
    corners make included; `frame` as in gather."""
    inputs = gather(scene, obj, frame=frame)
    planned = _directed(inputs)
    if planned is None:
        return inputs.cache.engine.plan(inputs.request)
    return directing.directed_plan(inputs.request, inputs.marks, inputs.cache.engine, planned)


def _travel_root(obj, root: str | None, travel: str) -> str | None:
    """The root bone that carries the travel, or None when the hips do (Travel: Hips)."""
    if travel != "ROOT":
        return None
    if root is None:
        raise WalkerError(
            f"Travel on the root bone needs a root bone in '{obj.name}': pick it under Bone Mapping"
        )
    return root


def _overrides(obj, mapping: dict, root: str | None, mute: bool | None) -> list:
    """What would override the bones the walk keys (scene.rig_state), checked before the walk
    is made: an error naming them unless muting them is asked for (`mute`, default the
    armature's Mute Overrides). A Rigify rig's own constraints are how its controls work."""
    if rigify.is_generated(obj):
        return []
    mute = obj.walker.mute_overrides if mute is None else mute
    return rig_state.check_overrides(obj, set(mapping.values()) | {root}, mute)


def generate_walk(
    scene,
    obj,
    path=None,
    speed=None,
    frame_start=None,
    replace_action=False,
    progress=None,
    travel=None,
    rigify_target=None,
    mute_overrides=None,
):
    """Synthesise and bake `obj`'s walk; return (motion, action). Raises WalkerError with a
    one-sentence message on bad input or unwalkable terrain (naming where); the callers show it
    in the status line. `path`, `speed`, `frame_start`, `travel`, `rigify_target` and
    `mute_overrides` replace the armature's own settings for this bake (the CLI's options)."""
    start = obj.walker.frame_start if frame_start is None else frame_start
    inputs = gather(scene, obj, path=path, speed=speed, frame=start)
    root = _travel_root(obj, inputs.root, travel or obj.walker.travel)
    found = _overrides(obj, inputs.mapping, root, mute_overrides)
    motion = walk_motion(inputs, progress)
    check_frames(start, motion.frames)
    checks.check_walk(motion, inputs.request.terrain, start)  # refused with where, never baked
    overwrite = modules.overwriter(obj, inputs.mapping)
    keying = bake.Keying(root, rigify_target or obj.walker.rigify_target, scene)
    rig_state.mute_overrides(obj, found)
    action = bake.bake_motion(
        obj, motion, inputs.mapping, inputs.frame, start, replace_action, overwrite=overwrite, keying=keying
    )
    if obj.walker.set_frame_range:
        scene.frame_start, scene.frame_end = start, start + motion.frames - 1
    muted = f"; muted {rig_state.describe(found)}" if found else ""
    props.set_status(
        obj.walker,
        f"{motion.plan.steps} steps, {motion.times[-1]:.1f} s ({motion.frames} frames from {start}){muted}",
    )
    return motion, action


def cycle_action_name(obj, speed: float) -> str:
    return f"{obj.name}Cycle{speed:.2f}"


def generate_cycle(
    scene,
    obj,
    speed=None,
    strides=None,
    travel=None,
    rigify_target=None,
    replace_action=False,
    mute_overrides=None,
):
    """Make and bake `obj`'s looping in-place cycle (solvers/cycle.py) at `speed` (default: its
    Cycle Speed) of `strides` strides, into the action `<name>Cycle<speed>`; the walk action it
    played is kept. Returns (cycle, action)."""
    if obj is None or obj.type != "ARMATURE":
        raise WalkerError("select an armature to make a cycle for")
    settings = obj.walker
    rig_state.check_editable(obj)
    rig_state.load_edit_mode(obj)
    bpy.context.view_layer.update()
    geometry, found, frame = _rig(obj, settings, cache_for(obj))
    values = props.setting_values(settings) | {"speed": settings.cycle_speed if speed is None else speed}
    root = _travel_root(obj, found.root, travel or settings.travel)
    overrides = _overrides(obj, found.mapping, root, mute_overrides)
    start, heading = _standing_place(obj, geometry, frame)
    fps = scene.render.fps / scene.render.fps_base
    made = make_cycle(
        geometry,
        WalkSettings(**values),
        fps,
        int(strides or settings.cycle_strides),
        start,
        heading,
        root is not None,
    )
    keying = bake.Keying(
        root, rigify_target or settings.rigify_target, scene, cycle_action_name(obj, made.speed)
    )
    first = settings.frame_start
    check_frames(first, made.frames)
    checks.check_walk(made.walked, made.ground, first)  # the cycle's frames as walked, before the cut
    rig_state.mute_overrides(obj, overrides)
    action = bake.bake_motion(
        obj,
        made.motion,
        found.mapping,
        frame,
        first,
        replace_action,
        modules.overwriter(obj, found.mapping),
        keying,
    )
    cycle.finish(action, made, first)
    if settings.set_frame_range:
        scene.frame_start, scene.frame_end = first, first + made.frames - 1
    props.set_status(
        settings, f"cycle of {made.strides} stride(s) at {made.speed:.2f} m/s: {made.frames} frames"
    )
    return made, action


def _standing_place(obj, geometry, frame) -> tuple:
    """(world point on the sole under the hips, heading in radians) of the armature at rest."""
    hips = geometry.head_of("pelvis")
    canonical = np.array([hips[0], hips[1], geometry.sole_z])
    local = frame.to_canonical.T @ canonical / frame.scale
    world = np.array(obj.matrix_world)
    forward = world[:3, :3] @ (frame.to_canonical.T @ np.array([0.0, -1.0, 0.0]))
    return world[:3, :3] @ local + world[:3, 3], float(np.arctan2(forward[1], forward[0]))
