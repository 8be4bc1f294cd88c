"""Walker's settings, stored on armature objects as `Object.walker` (saved with the .blend)."""
import bpy
from bpy.props import FloatProperty, IntProperty, PointerProperty


def _is_curve(self, obj):
    return obj.type == "CURVE"


class WalkerSettings(bpy.types.PropertyGroup):
    path: PointerProperty(
        name="Route", type=bpy.types.Object, poll=_is_curve,
        description="Curve the walker follows, from its first point to its last")
    terrain: PointerProperty(
        name="Terrain", type=bpy.types.Collection,
        description="Meshes to walk on. Empty: every visible mesh that is not part of the character")
    speed: FloatProperty(
        name="Speed", default=1.33, min=0.2, max=3.0, soft_min=0.4, soft_max=2.2, unit="VELOCITY",
        description="Walking speed of the torso. Step length and cadence follow from it (eq. 1, 2)")
    frame_start: IntProperty(
        name="Start Frame", default=1, description="Frame on which the walk starts, standing")
    body_height: FloatProperty(
        name="Body Height", default=0.0, min=0.0, soft_max=2.5, unit="LENGTH",
        description="Standing height used in eq. 1. 0 measures it from the armature's rest pose")


CLASSES = (WalkerSettings,)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Object.walker = PointerProperty(type=WalkerSettings)


def unregister():
    if hasattr(bpy.types.Object, "walker"):
        del bpy.types.Object.walker
    for cls in reversed(CLASSES):
        if cls.is_registered:
            bpy.utils.unregister_class(cls)
