"""`python -m walker ...`: the batch CLI for the bpy module (same code as `blender -c walker`)."""
import sys

from .walker_addon.cli import main

sys.exit(main(sys.argv[1:]))
