"""Whose action is it: Walker rewrites only the keys it wrote itself, for the armature that plays them.

When the baker has written an action's keys it stores, on the action, a fingerprint of them (a
hash of every F-Curve's path, index, key frames, values and interpolation) and the action's name.
An action is Walker's to rewrite for an armature only while all of these hold:

* it carries Walker's tag and its keys still match the fingerprint (an edited walk is the user's);
* its name is the one it was baked under (a copy keeps the tag but gets a new name: the user's);
* nothing else plays it: no other object, NLA strip or slot user (Alt+D shares it: the user's).

Anything else is the user's: the operator asks first, the CLI refuses without --replace-action,
and when replacing is allowed the user's action is kept with a fake user and the walk goes into a
new action.
"""

from __future__ import annotations

import hashlib
from contextlib import contextmanager

import bpy
import numpy as np

from . import compat

WALKER_TAG = "walker_generated"  # custom property on actions Walker made
FINGERPRINT = "walker_keys"  # hash of the keys Walker wrote last
BAKED_NAME = "walker_action"  # the name the action had when Walker wrote them
_READ = None  # inside read_once: {(action's session uid, its stored fingerprint): keys unchanged}


def fingerprint(action) -> str:
    """A hash of every key of every F-Curve of the action (all slots), in a stable order."""
    curves = []
    for fc in compat.all_fcurves(action):
        points = fc.keyframe_points
        co = np.empty(2 * len(points), np.float32)  # as Blender stores them: no conversion
        mode = np.empty(len(points), np.int32)
        points.foreach_get("co", co)
        points.foreach_get("interpolation", mode)
        curves.append((fc.data_path, fc.array_index, co, mode))
    return _digest(curves)


def _digest(curves) -> str:
    """The fingerprint of (data path, index, float32 co pairs, int32 interpolations) curves."""
    digest = hashlib.sha1()
    for path, index, co, mode in sorted(curves, key=lambda c: (c[0], c[1])):
        digest.update(f"{path}[{index}]:{len(mode)};".encode())
        digest.update(co.tobytes())
        digest.update(mode.tobytes())
    return digest.hexdigest()


@contextmanager
def read_once():
    """Inside the block each action's keys are read back (fingerprint, about 8 ms for a 100-step
    walk) at most once until Walker writes keys again (mark): for an operator that asks whether
    the action is the user's and then bakes at once, with nothing between that could edit keys."""
    global _READ
    outer, _READ = _READ, {}
    try:
        yield
    finally:
        _READ = outer


def _keys_unchanged(action) -> bool:
    """Whether the action's keys are still those Walker fingerprinted (read_once: read once)."""
    stored = action.get(FINGERPRINT)
    if _READ is None:
        return stored == fingerprint(action)
    key = (action.session_uid, stored)
    if key not in _READ:
        _READ[key] = stored == fingerprint(action)
    return _READ[key]


def mark(action, written=None):
    """Record that Walker wrote the action's keys as they are now. `written` ({(data path,
    index): (co, interpolation)} as the baker handed them to Blender, compat.Channels) spares
    reading every key back (about 20 ms for a 100-step walk) when it is exactly the action's
    F-Curves; anything else is read."""
    if _READ is not None:
        _READ.clear()
    action[WALKER_TAG] = True
    action[FINGERPRINT] = _written_digest(action, written) or fingerprint(action)
    action[BAKED_NAME] = action.name


def _written_digest(action, written) -> str | None:
    """The fingerprint of the keys `written`, or None unless they are all the action has."""
    if not written:
        return None
    have = {(fc.data_path, fc.array_index): len(fc.keyframe_points) for fc in compat.all_fcurves(action)}
    if have != {key: len(mode) for key, (_, mode) in written.items()}:
        return None
    return _digest([(*key, co, mode) for key, (co, mode) in written.items()])


def players(action, armature=None) -> list[str]:
    """Names of the objects other than `armature` that play the action or hold it in an NLA strip."""
    found = []
    for obj in bpy.data.objects:
        anim = obj.animation_data
        if obj == armature or anim is None:
            continue
        strips = (s.action for t in anim.nla_tracks for s in t.strips)
        if anim.action == action or any(a == action for a in strips):
            found.append(obj.name)
    return found


def users_reason(action, armature=None) -> str | None:
    """Why the action is the user's and not Walker's to rewrite for `armature` (one clause naming
    it), or None when it is Walker's: made by Walker, unedited, not a copy, played by no other."""
    name = f"'{action.name}'"
    if not action.get(WALKER_TAG):
        return f"{name}, which Walker did not make"
    if action.get(BAKED_NAME) != action.name:
        made = action.get(BAKED_NAME)
        return f"{name}, a copy of Walker's '{made}'" if made else f"{name}, which Walker cannot verify"
    others = players(action, armature)
    plays = armature is not None and armature.animation_data is not None
    own = 1 if plays and armature.animation_data.action == action else 0
    if others or action.users - int(action.use_fake_user) - own > 0:
        who = ", ".join(f"'{o}'" for o in others) or "another user"
        return f"{name}, which {who} also plays"
    if not _keys_unchanged(action):
        return f"{name}, whose keys were edited since Walker baked them"
    return None


def is_walkers(action, armature=None) -> bool:
    """Whether Walker may rewrite the action's keys for `armature` (see users_reason)."""
    return users_reason(action, armature) is None
