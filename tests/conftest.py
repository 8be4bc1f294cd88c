"""Shared by every test folder."""
import atexit
import os
import shutil
import sys


def pytest_sessionfinish(session, exitstatus):
    """bpy 4.x crashes (SIGSEGV) in its C++ exit destructors once an add-on registered classes
    with Python callbacks, even unregistered, which turns a passing run into exit 139: leave
    with pytest's own status instead (as `python -m walker` does, see walker_addon.cli)."""
    bpy = sys.modules.get("bpy")
    if bpy is not None and bpy.app.version < (5, 0, 0):
        atexit.register(_exit_now, int(exitstatus), bpy.app.tempdir)


def _exit_now(status, tempdir):
    sys.stdout.flush()
    sys.stderr.flush()
    shutil.rmtree(tempdir, ignore_errors=True)
    os._exit(status)
