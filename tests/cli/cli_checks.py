"""What the CLI tests check of a run: the input's bytes, and the one-line error of a failure.
(A module of its own: `from conftest import ...` would find tests/blender's conftest first when
both folders run together.)"""
import hashlib
from pathlib import Path


def sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def error_line(result):
    """The single stderr line of a failed run (and no traceback)."""
    assert "Traceback" not in result.stderr + result.stdout
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    return lines[0]
