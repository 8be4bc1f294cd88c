#!/usr/bin/env python3
"""Walker's developer entry point: builds its own environments, then runs the demo or the tests.

    python3 dev.py demo [--output DIR]   build the demo scene, bake the walk, render previews
    python3 dev.py test [PYTEST ARGS]    engine tests, Blender tests on bpy 5.0.1 and on 4.2 LTS
    python3 dev.py bench                 print the benchmark and quality figures the README quotes
    python3 dev.py build                 the extension zip for Blender's Install from Disk (build/)

Needs only Python 3.11 and pip: each environment is a venv beside this file, created on first use
and refreshed when its pinned requirements change.
"""
import hashlib
import os
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent

# name -> pinned requirements. ".venv" is the main one (demo, CLI, engine and Blender tests);
# ".venv-bpy42" re-runs the Blender tests on the 4.2 LTS wheel so API slips fail CI.
ENVIRONMENTS = {
    ".venv": ["bpy==5.0.1", "numpy==1.26.4", "pytest==9.2.0"],
    ".venv-bpy42": ["bpy==4.2.*", "numpy==1.26.4", "pytest==9.2.0"],
}


def _python(env_dir: Path) -> Path:
    return env_dir / ("Scripts/python.exe" if os.name == "nt" else "bin/python")


def ensure_env(name: str) -> Path:
    """Create or refresh the venv `name`; return its interpreter."""
    env_dir = ROOT / name
    requirements = ENVIRONMENTS[name]
    stamp = env_dir / ".walker-requirements"
    wanted = hashlib.sha256("\n".join(requirements).encode()).hexdigest()
    python = _python(env_dir)
    if python.exists() and stamp.exists() and stamp.read_text() == wanted:
        return python
    print(f"[dev] setting up {name}: {' '.join(requirements)}", flush=True)
    if not python.exists():
        venv.EnvBuilder(with_pip=True).create(env_dir)
    pip = [str(python), "-m", "pip", "install", "--disable-pip-version-check", "-q"]
    subprocess.run(pip + requirements, check=True)
    # `walker` is the repository root itself (see pyproject.toml), installed in editable mode.
    subprocess.run(pip + ["--no-deps", "-e", str(ROOT)], check=True)
    stamp.write_text(wanted)
    return python


def run(cmd, **kw) -> int:
    print("[dev] " + " ".join(str(c) for c in cmd), flush=True)
    return subprocess.run([str(c) for c in cmd], cwd=ROOT, **kw).returncode


def cmd_demo(args) -> int:
    python = ensure_env(".venv")
    if "--output" not in args:
        args = ["--output", str(ROOT / "demo_output")] + list(args)
    return run([python, "-m", "walker", "demo", *args])


def cmd_test(args) -> int:
    main = ensure_env(".venv")
    legacy = ensure_env(".venv-bpy42")
    failures = []
    stages = [
        ("engine tests (numpy only)", main, ["tests/solvers"]),
        ("Blender and CLI tests on bpy 5.0.1", main, ["tests/blender", "tests/cli"]),
        ("Blender and CLI tests on bpy 4.2 LTS", legacy, ["tests/blender", "tests/cli"]),
    ]
    for title, python, paths in stages:
        print(f"\n[dev] === {title} ===", flush=True)
        if run([python, "-m", "pytest", "-q", *paths, *args]) != 0:
            failures.append(title)
    if failures:
        print("\n[dev] FAILED: " + "; ".join(failures))
        return 1
    print("\n[dev] all test stages passed")
    return 0


def cmd_bench(args) -> int:
    python = ensure_env(".venv")
    status = 0
    for script in [*sorted((ROOT / "bench").glob("bench_*.py")), ROOT / "bench" / "quality.py"]:
        status |= run([python, script, *args])
    return status


def cmd_build(args) -> int:
    python = ensure_env(".venv")
    out = ROOT / "build"
    script = ("import sys, bpy\nfrom bl_pkg import bl_extension_cli\n"
              "sys.exit(bl_extension_cli.cli_extension_handler(sys.argv[1:]))")
    return run([python, "-c", script, "build", "--source-dir", ROOT, "--output-dir", out, *args])


COMMANDS = {"demo": cmd_demo, "test": cmd_test, "bench": cmd_bench, "build": cmd_build}


def main(argv) -> int:
    if not argv or argv[0] not in COMMANDS:
        print(__doc__.strip())
        return 2
    return COMMANDS[argv[0]](argv[1:])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
