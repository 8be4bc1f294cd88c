"""The Blender side of Walker: settings, panel, scene adapters, rig builder, baker, overlay, CLI.

`register()`/`unregister()` are called by the extension entry point (the repository root's
`__init__.py`) and by the CLI; both are idempotent so enable → disable → enable is clean.
"""
from . import cli, live, menus, modules_ui, overlay, panel, pipeline, presets_ui, props

_MODULES = (props, panel, presets_ui, modules_ui, menus, pipeline, overlay, live, cli)


def register():
    for module in _MODULES:
        module.register()


def unregister():
    for module in reversed(_MODULES):
        module.unregister()
