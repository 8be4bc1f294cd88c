import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import blender_setup  # noqa: E402  (must precede bpy)
import pytest  # noqa: E402

blender_setup.enable_walker()


@pytest.fixture
def bpy_empty():
    """A fresh empty scene; returns bpy."""
    blender_setup.reset_scene()
    import bpy

    return bpy
