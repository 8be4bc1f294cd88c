"""Live update: while an armature's Live toggle is on, a changed setting regenerates its walk,
debounced so dragging a slider stays fluid."""
from __future__ import annotations


def setting_changed(settings, context):
    """Property update callback (see props._on_change)."""
    if not getattr(settings, "live", False):
        return
