"""The one place that knows how Blender's animation API moved between the supported lines.

* 4.2 LTS: legacy actions only: `Action.fcurves`, `fcurves.new(path, index, action_group=...)`.
* 4.4 / 4.5 LTS: layered ("slotted") actions: keys live in a slot's channelbag
  (`action.layers[0].strips[0].channelbag(slot)`); `channelbag.fcurves.new(path, index)` takes
  no group, so the group is made with `channelbag.groups.new(name)` and assigned.
* 5.0: `Action.fcurves` is gone; `channelbag.fcurves.new` also accepts `group_name`, and
  `channelbag.fcurves.new_from_fcurve(source, data_path=...)` copies an F-Curve, keys and all.

Everything is feature-detected (attributes and call signatures), never read off version
numbers. The baker, the motion-module reader and the tests use these functions; nothing else
spells out a version difference.
"""

from __future__ import annotations

import numpy as np

LINEAR = 1  # Keyframe.interpolation enum value of 'LINEAR'


def is_layered(action) -> bool:
    """Whether the action keeps its F-Curves in slots and layers (Blender 4.4 and newer)."""
    return hasattr(action, "slots") and hasattr(action, "layers")


def _channelbag(action, slot, ensure: bool):
    """The channelbag of `slot` in the action's first keyframe strip (made when `ensure`)."""
    if not len(action.layers):
        if not ensure:
            return None
        action.layers.new("Layer")
    layer = action.layers[0]
    if not len(layer.strips):
        if not ensure:
            return None
        layer.strips.new(type="KEYFRAME")
    return layer.strips[0].channelbag(slot, ensure=ensure)


class Channels:
    """Writable F-Curves of one object's animation in an action: `fcurves` (iterate), `clear()`
    and `new(data_path, index, group)`, which makes an F-Curve in the named group. Without an
    object (an action made for no one yet) the keys go to a new object slot. `written` holds
    what the baker keyed since the last `clear()` (for ownership.mark)."""

    def __init__(self, action, obj=None):
        self.action = action
        self.slot = None
        if is_layered(action):
            self.slot = object_slot(action, obj)
            self._bag = _channelbag(action, self.slot, ensure=True)
            self.fcurves = self._bag.fcurves
        else:
            self._bag = None
            self.fcurves = action.fcurves
        self._groups = {}
        self._linear = {}  # {(array index, key count): an F-Curve `linear` made}
        self.written = {}

    def clear(self):
        """Remove every F-Curve and its group."""
        self.fcurves.clear()
        self.written = {}
        self._linear = {}
        groups = (self._bag or self.action).groups
        for group in list(groups):
            groups.remove(group)
        self._groups.clear()

    def new(self, data_path: str, index: int, group: str):
        if self._bag is None:
            return self.fcurves.new(data_path, index=index, action_group=group)
        fcurve = self.fcurves.new(data_path, index=index)
        fcurve.group = self._group(group)
        return fcurve

    def linear(self, data_path: str, index: int, group: str, count: int):
        """A new F-Curve in the named group with `count` linear keys, their frames and values
        left for the caller to set. Where Blender can copy an F-Curve (5.0:
        `fcurves.new_from_fcurve`), one made here before with the same index and count is
        copied: its keys are already linear, which spares adding them and setting each key's
        interpolation (a fifth of the bake)."""
        source = self._linear.get((index, count))
        if source is not None:
            fcurve = self.fcurves.new_from_fcurve(source, data_path=data_path)
            fcurve.group = self._group(group)
            return fcurve
        fcurve = self.new(data_path, index, group)
        fcurve.keyframe_points.add(count)
        fcurve.keyframe_points.foreach_set("interpolation", np.full(count, LINEAR, np.int32))
        if hasattr(self.fcurves, "new_from_fcurve"):
            self._linear[(index, count)] = fcurve
        return fcurve

    def _group(self, name: str):
        group = self._groups.get(name)
        if group is None:
            group = next((g for g in self._bag.groups if g.name == name), None)
            group = self._groups[name] = group or self._bag.groups.new(name)
        return group


def object_slot(action, obj):
    """The action's slot for `obj`: the one it already plays, else the first object slot, else
    a new one named after it (or after the action, without an object)."""
    if obj is None:
        return action.slots.new(id_type="OBJECT", name=action.name)
    anim = obj.animation_data
    playing = getattr(anim, "action_slot", None) if anim is not None and anim.action == action else None
    if playing is not None:
        return playing
    for slot in action.slots:
        if slot.target_id_type in ("OBJECT", "UNSPECIFIED"):
            return slot
    return action.slots.new(id_type="OBJECT", name=obj.name)


def assign_action(obj, action, slot=None):
    """Make `obj` play `action`; on layered actions in `slot` (the one its keys were written
    to), by default the slot `object_slot` picks."""
    anim = obj.animation_data or obj.animation_data_create()
    if is_layered(action) and slot is None:
        slot = object_slot(action, obj)
    anim.action = action
    if slot is not None:
        anim.action_slot = slot
    return anim


def played_fcurves(obj) -> list:
    """The F-Curves that animate `obj` now: the channelbag of the slot its action plays on
    layered actions, the action's F-Curves on legacy ones; [] when it plays nothing."""
    anim = obj.animation_data
    action = anim.action if anim is not None else None
    if action is None:
        return []
    if not is_layered(action):
        return list(action.fcurves)
    slot = getattr(anim, "action_slot", None)
    bag = _channelbag(action, slot, ensure=False) if slot is not None else None
    return list(bag.fcurves) if bag is not None else []


def action_fcurves(action) -> list:
    """Every F-Curve of an action for reading (a motion module made for any object): on layered
    actions the first object slot with keys (object slots first)."""
    if not is_layered(action):
        return list(action.fcurves)
    if not len(action.layers) or not len(action.layers[0].strips):
        return []
    strip = action.layers[0].strips[0]
    for slot in sorted(action.slots, key=lambda s: s.target_id_type != "OBJECT"):
        bag = strip.channelbag(slot)
        if bag is not None and len(bag.fcurves):
            return list(bag.fcurves)
    return []


def all_fcurves(action) -> list:
    """Every F-Curve of an action, in every layer, strip and slot (legacy: its F-Curves). Each
    channelbag is taken from `strip.channelbag(slot)`: an F-Curve reached through it reads its
    keys (foreach_get) 3-4 times faster than one reached through `strip.channelbags`, whose
    longer chain of parent pointers every key's pointer carries (bpy 5.0)."""
    if not is_layered(action):
        return list(action.fcurves)
    return [
        fc
        for layer in action.layers
        for strip in layer.strips
        for bag in getattr(strip, "channelbags", ())
        for fc in _short(strip, bag).fcurves
    ]


def _short(strip, bag):
    """`bag` as `strip.channelbag(slot)` returns it (see all_fcurves), where it has a slot."""
    slot = getattr(bag, "slot", None)
    return strip.channelbag(slot) if slot is not None else bag


def leave_bpy_module(code: int):
    """End the process now with `code` where the bpy module would crash on its way out: bpy 4.x
    dies (SIGSEGV, exit 139) in its C++ exit destructors once any class with Python callbacks was
    registered, even after unregistering it. Nothing on the module says whether it will, so this
    is the one check made on the version. Blender's session temp folder, which that teardown
    would have removed, is removed here. Returns (does nothing) on bpy 5.0 and newer."""
    import os
    import shutil
    import sys

    bpy = sys.modules.get("bpy")
    if bpy is None or bpy.app.version >= (5, 0, 0):
        return
    sys.stdout.flush()
    sys.stderr.flush()
    shutil.rmtree(bpy.app.tempdir, ignore_errors=True)
    os._exit(code)
