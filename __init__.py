"""Walker: human walking for Blender armatures, after Chung & Hahn, "Animation of Human Walking
in Virtual Environments".

This file is both the Blender extension's entry point and the package `walker` that the bpy
module imports. It imports no bpy at module level, so `import walker` and the numpy-only engine
(`walker.solvers`) work without Blender.
"""


def register():
    from . import operators, walker_addon

    walker_addon.register()
    operators.register()


def unregister():
    from . import operators, walker_addon

    operators.unregister()
    walker_addon.unregister()
