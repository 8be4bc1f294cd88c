"""What the CLI tests share: building a .blend and running `python -m walker` in bpy
subprocesses, and what they check of a run: the input's bytes, and the one-line error of a
failure.
(A module of its own: `from conftest import ...` would find tests/blender's conftest first when
both folders run together.)"""

import hashlib
import os
import subprocess
import sys
from pathlib import Path


def walker_runner(user_dir):
    """A function running `python -m walker ARGS` in `cwd` with `user_dir` as its Blender user
    folder; returns the finished process."""
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(user_dir))

    def run(*args, cwd):
        return subprocess.run(
            [sys.executable, "-m", "walker", *map(str, args)],
            cwd=cwd,
            env=env,
            capture_output=True,
            text=True,
            timeout=120,
        )

    return run


def build_blend(script: str, target, user_dir):
    """Run `script` (it saves `target`) in a bpy subprocess with `user_dir` as its Blender user
    folder; asserts it finished and wrote `target`."""
    done = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        timeout=120,
        env=dict(os.environ, BLENDER_USER_RESOURCES=str(user_dir)),
    )
    assert done.returncode == 0 and Path(target).exists(), done.stderr


def sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def error_line(result):
    """The single stderr line of a failed run (and no traceback)."""
    assert "Traceback" not in result.stderr + result.stdout
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    return lines[0]
