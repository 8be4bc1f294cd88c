"""Bake a Motion onto an armature: one Action, keys written with keyframe_points.add + foreach_set.

The engine gives, per frame and canonical segment, T: canonical rest space (metres, facing -Y)
-> world. A bone's armature-space deformation is D = Obj⁻¹ · T · G, with G = scale · to_canonical
(the armature's RigFrame) taking its armature rest space to the canonical one; its pose basis is
Rest⁻¹ · D_parent⁻¹ · D · Rest. Bones without a segment follow their nearest mapped ancestor
(identity basis), so any hierarchy works, and the object's own transform is compensated, never
changed. Root motion lands on the pelvis.

Where the keys go (a legacy action's F-Curves on 4.2, a slot's channelbag on 4.4 and newer) is
`compat`'s business, not the baker's.
"""

from __future__ import annotations

from dataclasses import dataclass

import bpy
import numpy as np

from ...solvers.errors import WalkerError
from ...solvers.motion import Motion
from ...solvers.shared.skeleton import SEGMENTS
from ...solvers.shared.transforms import (
    axis_angle_from_matrix,
    continuous_quaternions,
    euler_from_matrix,
    nearest_rotation,
    quaternion_from_matrix,
    relative_rigid,
    sandwich,
)
from . import compat, ownership, rigify, travel

ROLE_TAG = "walker_role"  # the name Walker made the action under: its walk, or a cycle
# m: a bone whose pose translation stays below this is not moved (Blender's float32 bone matrices
# leave ~1e-7 m of rounding in a rotation-only bone's basis, more or less by Blender version)
STILL = 1e-5
_BATCH = 1 << 16  # rotations converted at once: a long walk's temporaries stay small
# frames posed at once: a block's temporaries (a few hundred kB) are memory the process already
# has, where whole-walk ones (MBs on a long walk) are fresh pages on every bake
_BLOCK = 384


def walk_action_name(obj) -> str:
    return f"{obj.name}Walk"


def segment_deformations(armature, motion: Motion, frame, frames=slice(None), segments=slice(None)):
    """(F, 18, 4, 4) armature-space deformation D = Obj⁻¹ · T · G of each canonical segment: a
    rest point of the armature moves to D · point when it moves with that segment (of the
    motion's `frames` and `segments` only, when given: each matrix is computed the same way)."""
    G = np.eye(4)
    G[:3, :3] = frame.scale * frame.to_canonical
    obj_inv = np.linalg.inv(np.array(armature.matrix_world))
    return sandwich(obj_inv, motion.transforms[frames, segments], G)


@dataclass(frozen=True)
class _Bones:
    """Which column of the deformations each bone of an armature follows (`source`) and its
    parent's (`parent_source`, -1 for a root): a bone with a column of its own follows it, one
    without follows its parent (bones are listed parents first), a root without one stays put."""

    names: list
    rest: np.ndarray  # (B, 4, 4) armature space
    rest_inv: np.ndarray
    source: np.ndarray
    parent_source: np.ndarray

    @classmethod
    def of(cls, armature, sources: dict):
        bones = list(armature.data.bones)
        names = [b.name for b in bones]
        rest = np.array([np.array(b.matrix_local) for b in bones])
        index = {n: i for i, n in enumerate(names)}
        source = np.full(len(bones), -1)
        for i, b in enumerate(bones):
            if b.name in sources:
                source[i] = sources[b.name]
            elif b.parent is not None:
                source[i] = source[index[b.parent.name]]
        parent = np.array([index[b.parent.name] if b.parent else -1 for b in bones])
        parent_source = np.where(parent >= 0, source[np.maximum(parent, 0)], -1)
        return cls(names, rest, np.linalg.inv(rest), source, parent_source)

    def pose(self, deform: np.ndarray, basis: np.ndarray):
        """Write into `basis` (F, B, 4, 4) the pose bases rest⁻¹ · D_parent⁻¹ · D · rest of the
        (F, S, 4, 4) deformations `deform` (D_parent: identity for a root), all moving bones at
        once, bone-major so each bone's two products with its rest matrices are one large
        product; rotations made orthonormal over batches of bones. A bone that moves with its
        parent (a finger, a twist bone: the same column) keeps the identity, computed for no
        frame (and exact: nearest_rotation leaves it as it is)."""
        moving = np.nonzero(self.source != self.parent_source)[0]
        basis[:, self.source == self.parent_source] = np.eye(4)
        by_bone = deform.transpose(1, 0, 2, 3)  # (S, F, 4, 4)
        parent, own = self.parent_source[moving], self.source[moving]
        child = parent >= 0
        D = np.empty((len(moving), len(deform), 4, 4))
        D[child] = relative_rigid(by_bone[parent[child]], by_bone[own[child]])
        D[~child] = by_bone[own[~child]]
        # each bone's rows times its rest, then its columns times its rest⁻¹ (transposed)
        rows = (D.reshape(len(moving), -1, 4) @ self.rest[moving]).reshape(D.shape)
        left = np.swapaxes(self.rest_inv[moving], -1, -2)
        cols = np.swapaxes(rows, -1, -2).reshape(len(moving), -1, 4) @ left
        basis[:, moving] = np.swapaxes(cols.reshape(D.shape), -1, -2).transpose(1, 0, 2, 3)
        per_batch = max(1, _BATCH // max(len(deform), 1))
        for k in range(0, basis.shape[1], per_batch):
            basis[:, k : k + per_batch, :3, :3] = nearest_rotation(basis[:, k : k + per_batch, :3, :3])


def pose_bases(armature, deform: np.ndarray, sources: dict):
    """(bone names, (F, B, 4, 4) pose basis matrices) for every bone of the armature, from the
    (F, S, 4, 4) armature-space deformations `deform` and {bone: its column in `deform`}."""
    return _bases(armature, sources, len(deform), lambda block: deform[block])


def _bases(armature, sources: dict, frames: int, deform_of):
    """pose_bases of `frames` frames in blocks of at most _BLOCK, `deform_of(block)` giving the
    deformations of a block's frames."""
    bones = _Bones.of(armature, sources)
    basis = np.empty((frames, len(bones.names), 4, 4))
    for block in _blocks(frames):
        bones.pose(deform_of(block), basis[block])
    return bones.names, basis


def _segment_sources(mapping: dict) -> dict:
    """{bone: its segment's column in segment_deformations} of a {segment: bone} mapping."""
    return {bone: SEGMENTS.index(seg) for seg, bone in mapping.items()}


def _blocks(frames: int) -> list:
    """Slices of at most _BLOCK frames, all but the last as long, covering `frames` frames in as
    few blocks as there must be."""
    size = -(-frames // max(1, -(-frames // _BLOCK)))
    return [slice(a, a + size) for a in range(0, frames, max(size, 1))]


def walk_bases(armature, motion: Motion, mapping: dict, frame, root: str | None = None):
    """`pose_bases` of the walk: each mapped bone follows its segment; with `root` (a bone above
    the pelvis bone, see travel.check_root) the travel and heading go on that bone. Block by
    block of frames from the motion on: no deformation of the whole walk is made."""
    sources, moved = _segment_sources(mapping), None
    if root is not None:
        pelvis = segment_deformations(armature, motion, frame, segments=slice(0, 1))
        moved = travel.root_deformation(armature, motion, pelvis, mapping, frame)
        sources[root] = len(SEGMENTS)

    def deform_of(block):
        deform = segment_deformations(armature, motion, frame, block)
        return deform if moved is None else np.concatenate([deform, moved[block, None]], axis=1)

    return _bases(armature, sources, motion.frames, deform_of)


def foreign_action(armature):
    """The action the armature plays if it is the user's (ownership.users_reason: not made by
    Walker, edited since, a copy, or played by others too), else None."""
    anim = armature.animation_data
    action = anim.action if anim is not None else None
    return action if action is not None and not ownership.is_walkers(action, armature) else None


def replace_question(armature) -> str:
    """What the operator asks before baking over the user's action (empty when it need not)."""
    action = foreign_action(armature)
    if action is None:
        return ""
    why = ownership.users_reason(action, armature)
    return f"'{armature.name}' plays {why}: keep it (fake user) and bake the walk into a new action?"


def bake_motion(
    armature,
    motion: Motion,
    mapping: dict,
    frame,
    frame_start: int,
    replace_action: bool = False,
    overwrite=None,
    keying=None,
):
    """Write the motion as the armature's walk action; return the action. `frame` is the
    armature's scene.rig.RigFrame; `keying` (a Keying, default: travel on the hips, Rigify's IK
    controls) says where the travel goes and which controls of a Rigify rig are keyed.

    `overwrite(names, basis) -> basis`, when given, changes the pose bases before keys are
    written (motion modules, output.modules).

    A walk action Walker made before is reused (its keys replaced); an action of the user's
    (output.ownership: not Walker's, edited, copied or shared) is never overwritten: without
    `replace_action` this is an error, with it the user's action is kept (fake user) and a new
    walk action assigned. The keys written are fingerprinted on the action.
    """
    keying = keying or Keying()
    generated = rigify.is_generated(armature)
    if generated:
        rigify.check(armature)
    elif keying.root is not None:
        travel.check_root(armature, keying.root, mapping["pelvis"])
    action = _target_action(armature, replace_action, keying.action)
    frames = frame_start + np.arange(motion.frames, dtype=np.float64)
    channels = compat.Channels(action, armature)
    channels.clear()
    ownership.mark(action)  # an empty walk is still Walker's if the bake below fails
    action.use_fake_user = False
    compat.assign_action(armature, action, channels.slot)  # a Rigify rig is solved playing it
    if generated:
        _bake_rigify(armature, motion, mapping, frame, frames, channels, overwrite, keying)
    else:
        _bake_bones(armature, motion, mapping, frame, frames, channels, overwrite, keying)
    ownership.mark(action, channels.written)
    return action


def _bake_bones(armature, motion, mapping, frame, frames, channels, overwrite, keying):
    """Key every driven bone of a plain armature (the mapped bones and the root)."""
    names, basis = walk_bases(armature, motion, mapping, frame, keying.root)
    if overwrite is not None:
        basis = overwrite(names, basis)
    driven = set(mapping.values()) | {keying.root}
    moves = {mapping["pelvis"], keying.root}  # location keyed even where it stays at rest
    keyed = [j for j, name in enumerate(names) if name in driven]  # the others keep what they had
    quaternions = _quaternions(armature, names, basis, keyed)
    for j in keyed:
        name = names[j]
        loc = name in moves or np.abs(basis[:, j, :3, 3]).max() > STILL
        _write_bone(channels, armature.pose.bones[name], basis[:, j], frames, loc, quaternions.get(name))


def _quaternions(armature, names, basis, keyed) -> dict:
    """{bone: (F, 4) continuous quaternions} of the keyed bones in quaternion mode, converted
    in batches of bones (all of them at once on a walk of a few thousand frames)."""
    pose = armature.pose.bones
    quat = [j for j in keyed if pose[names[j]].rotation_mode == "QUATERNION"]
    out, per_batch = {}, max(1, _BATCH // len(basis))
    for k in range(0, len(quat), per_batch):
        batch = quat[k : k + per_batch]
        q = continuous_quaternions(quaternion_from_matrix(basis[:, batch, :3, :3]))
        out.update({names[j]: q[:, i] for i, j in enumerate(batch)})
    return out


@dataclass(frozen=True)
class Keying:
    """Where the walk's keys go: `root` is the root bone carrying the travel (None: the hips
    carry it), `rigify_target` the leg controls keyed on a Rigify rig ('IK' or 'FK'), `scene`
    the scene whose frames a Rigify rig is evaluated on (default: the context's), `action` the
    name of the action (default: the armature's walk)."""

    root: str | None = None
    rigify_target: str = "IK"
    scene: object = None
    action: str | None = None


def _bake_rigify(armature, motion, mapping, frame, frames, channels, overwrite, keying):
    """Key a Rigify rig's controls and switches (output.rigify), solved on `keying.scene`."""
    pose = armature.pose.bones
    deform = segment_deformations(armature, motion, frame)
    if overwrite is not None:
        names, basis = pose_bases(armature, deform, _segment_sources(mapping))
        moved = _deformations(armature, overwrite(names, basis))
        deform = moved[:, [names.index(mapping[s]) for s in SEGMENTS]]
    by_name = {seg: deform[:, i] for i, seg in enumerate(SEGMENTS)}
    if keying.root is not None:
        by_name["root"] = travel.root_deformation(armature, motion, deform, mapping, frame)
    wanted = [c for c in rigify.controls(keying.root is not None) if c.bone in pose]
    goal = rigify.targets(armature, by_name, mapping, wanted)
    switch = {
        (bone, prop): value
        for (bone, prop), value in rigify.switches(keying.rigify_target).items()
        if bone in pose and prop in pose[bone]
    }
    ends = np.unique(frames[[0, -1]])
    # every control's location is keyed unless it cannot move (connected, or locked on all axes)
    fixed = [armature.data.bones[c.bone].use_connect or all(pose[c.bone].lock_location) for c in wanted]
    for c, still in zip(wanted, fixed):
        if still:
            pose[c.bone].location = (0.0, 0.0, 0.0)

    def key(basis):
        channels.clear()
        for (bone, prop), value in switch.items():
            path = f'pose.bones["{bone}"]["{prop}"]'
            write_keys(channels, path, np.full((len(ends), 1), value), ends, bone)
        for i, c in enumerate(wanted):
            if fixed[i]:
                basis[:, i, :3, 3] = 0.0
            _write_bone(channels, pose[c.bone], basis[:, i], frames, not fixed[i])

    scene = keying.scene or bpy.context.scene
    current = scene.frame_current
    try:
        evaluate = rigify.evaluator(armature, scene, frames, [c.bone for c in wanted])
        rigify.solve(goal, wanted, evaluate, key)
    finally:
        scene.frame_set(current)


def _deformations(armature, basis) -> np.ndarray:
    """(F, B, 4, 4) armature-space deformation of every bone posed by `basis` (forward
    kinematics: each bone's pose is its parent's, times its rest offset, times its basis)."""
    bones = list(armature.data.bones)
    rest = np.array([np.array(b.matrix_local) for b in bones])
    index = {b.name: i for i, b in enumerate(bones)}
    pose = np.empty_like(basis)
    for i, b in enumerate(bones):  # parents come first
        if b.parent is None:
            pose[:, i] = rest[i] @ basis[:, i]
        else:
            p = index[b.parent.name]
            pose[:, i] = pose[:, p] @ (np.linalg.inv(rest[p]) @ rest[i]) @ basis[:, i]
    return pose @ np.linalg.inv(rest)[None]


def _target_action(armature, replace_action: bool, name: str | None = None):
    """The action to bake into (`name`, default the armature's walk: `walk_action_name`): the
    one Walker made under that name before, or a new one. The user's own action is refused, or
    with `replace_action` kept with a fake user; a Walker action of another name the armature
    plays (its walk, while a cycle is made) is kept with a fake user too."""
    anim = armature.animation_data or armature.animation_data_create()
    users = foreign_action(armature)
    if users is not None:
        if not replace_action:
            raise WalkerError(
                f"'{armature.name}' plays the action {ownership.users_reason(users, armature)}; "
                "allow replacing it (Replace Action, --replace-action: it is kept) or clear it"
            )
        users.use_fake_user = True
    name = name or walk_action_name(armature)
    playing = anim.action
    if playing is not None and users is None:
        if playing.get(ROLE_TAG, walk_action_name(armature)) == name:
            return playing
        playing.use_fake_user = True
    return _walk_action(armature, name)


def _write_bone(channels, pose_bone, basis, frames, location: bool, quaternions=None):
    """Key one driven bone's (F, 4, 4) pose bases: its location if `location`, its rotation in
    the bone's own rotation mode, continuous from frame to frame (`quaternions`: already
    converted, see _quaternions)."""
    name = pose_bone.name
    loc, rot = basis[:, :3, 3], basis[:, :3, :3]
    if location:
        write_keys(channels, f'pose.bones["{name}"].location', loc, frames, name)
    mode = pose_bone.rotation_mode
    if quaternions is not None:
        path, values = "rotation_quaternion", quaternions
    elif mode == "QUATERNION":
        path, values = "rotation_quaternion", continuous_quaternions(quaternion_from_matrix(rot))
    elif mode == "AXIS_ANGLE":
        path, values = "rotation_axis_angle", axis_angle_from_matrix(rot)
    else:
        path, values = "rotation_euler", euler_from_matrix(rot, mode)
    write_keys(channels, f'pose.bones["{name}"].{path}', values, frames, name)


def _walk_action(armature, name: str):
    """Walker's action `name`: the one it made before if nothing plays it and it is still as
    Walker baked it (ownership), else a new one."""
    old = bpy.data.actions.get(name)
    if old is not None and old.users == int(old.use_fake_user) and ownership.is_walkers(old):
        old.use_fake_user = False
        return old
    action = bpy.data.actions.new(name)
    ownership.mark(action)
    action[ROLE_TAG] = name
    return action


def write_keys(channels, data_path, values, frames, group):
    """One F-Curve per component, all keys at once (linear: the samples are every frame). The
    keys are float32 in Blender: handed over as float32 they are copied, not converted one
    Python float at a time."""
    n = len(frames)
    mode = np.full(n, compat.LINEAR, np.int32)
    for index in range(values.shape[1]):
        fc = channels.linear(data_path, index, group, n)
        co = np.empty(2 * n, np.float32)
        co[0::2], co[1::2] = frames, values[:, index]
        fc.keyframe_points.foreach_set("co", co)
        fc.update()
        channels.written[(data_path, index)] = (co, mode)
