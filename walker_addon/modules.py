"""Motion modules (paper §6.2): Actions that overwrite a body subset after the basic walk."""
from __future__ import annotations


def apply_modules(obj, motion, inputs):
    """The motion with the armature's enabled motion modules applied (none: unchanged)."""
    active = [m for m in obj.walker.modules if m.enabled and m.action is not None and m.influence > 0]
    if not active:
        return motion
    raise NotImplementedError("motion modules")
