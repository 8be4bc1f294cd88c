"""`walker bake` / `walker demo` usage: exit codes, one-line errors, the input never touched.

Subprocess tests run `python -m walker` exactly as a user does; in-process tests call the function
that `bpy.utils.register_cli_command` registered for `blender -b IN.blend -c walker ...` (the bpy
module cannot dispatch `-c` itself), on a file that is already loaded.
"""
import hashlib
import importlib
import sys
import types
from pathlib import Path

import blender_setup
import bpy
import pytest
CLI_MODULE = blender_setup.MODULE + ".walker_addon.cli"
PIPELINE_MODULE = blender_setup.MODULE + ".walker_addon.pipeline"
WalkerError = importlib.import_module(blender_setup.MODULE + ".solvers.errors").WalkerError


def sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def error_line(result):
    """The single stderr line of a failed run (and no traceback)."""
    assert "Traceback" not in result.stderr + result.stdout
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    return lines[0]


# --- `python -m walker` ---------------------------------------------------------------------

def test_no_arguments_is_a_usage_error(run_walker, tmp_path):
    result = run_walker(cwd=tmp_path)
    assert result.returncode == 2
    assert "COMMAND" in error_line(result) and "--help" in error_line(result)


@pytest.mark.parametrize("args, expected", [(["--help"], "demo"), (["bake", "--help"], "--armature"),
                                            (["demo", "--help"], "--no-render")])
def test_help(run_walker, tmp_path, args, expected):
    result = run_walker(*args, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("usage: walker") and expected in result.stdout
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("args", [["--bogus"], ["bake", "x.blend", "--bogus"],
                                  ["bake", "x.blend", "--frame-start", "soon"]])
def test_unknown_option_or_bad_value_is_a_usage_error(run_walker, tmp_path, args):
    result = run_walker(*args, cwd=tmp_path)
    assert result.returncode == 2
    assert error_line(result).startswith("walker")


def test_missing_input(run_walker, tmp_path):
    result = run_walker("bake", "missing.blend", cwd=tmp_path)
    assert result.returncode == 1
    assert error_line(result) == "walker: cannot read 'missing.blend': no such file"


def test_directory_input(run_walker, tmp_path):
    (tmp_path / "d.blend").mkdir()
    result = run_walker("bake", "d.blend", cwd=tmp_path)
    assert result.returncode == 1
    assert error_line(result).startswith("walker: cannot read 'd.blend': ")


def test_garbage_input_is_left_alone(run_walker, tmp_path):
    bad = tmp_path / "x.blend"
    bad.write_bytes(bytes(range(256)) * 4)
    before = sha256(bad)
    result = run_walker("bake", "x.blend", "--save", cwd=tmp_path)
    assert result.returncode == 1
    assert error_line(result) == "walker: cannot read 'x.blend': not a .blend file"
    assert sha256(bad) == before and sorted(p.name for p in tmp_path.iterdir()) == ["x.blend"]


def test_truncated_blend_gets_blenders_reason_in_one_line(run_walker, tmp_path,
                                                          one_armature_blend):
    blend = one_armature_blend()
    blend.write_bytes(blend.read_bytes()[:1500])
    result = run_walker("bake", blend.name, cwd=tmp_path)
    assert result.returncode == 1
    assert error_line(result).startswith(f"walker: cannot read '{blend.name}': Blender could not")


@pytest.mark.parametrize("speed", ["-1", "0", "3.5"])
def test_speed_out_of_range_is_a_usage_error(run_walker, tmp_path, one_armature_blend, speed):
    blend = one_armature_blend(route=True)
    before = sha256(blend)
    result = run_walker("bake", blend.name, "--speed", speed, "--save", cwd=tmp_path)
    assert result.returncode == 2
    assert "--speed" in error_line(result)
    assert sha256(blend) == before


@pytest.mark.parametrize("name", ["Nope", "Route"])
def test_unknown_or_non_armature_name(run_walker, tmp_path, one_armature_blend, name):
    blend = one_armature_blend(route=True)
    before = sha256(blend)
    result = run_walker("bake", blend.name, "--armature", name, "--output", "out.blend",
                        cwd=tmp_path)
    assert result.returncode == 1
    assert error_line(result) == f"walker: {name}: no armature object named '{name}'"
    assert sha256(blend) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [blend.name]


def test_no_armature_with_a_route(run_walker, tmp_path, one_armature_blend):
    blend = one_armature_blend(route=False)
    before = sha256(blend)
    result = run_walker("bake", blend.name, cwd=tmp_path)
    assert result.returncode == 1
    assert "has a Walker route" in error_line(result)
    assert sha256(blend) == before


def test_output_over_the_input_is_a_usage_error(run_walker, tmp_path, one_armature_blend):
    blend = one_armature_blend(route=True)
    before = sha256(blend)
    result = run_walker("bake", blend.name, "--output", str(blend), cwd=tmp_path)
    assert result.returncode == 2
    assert "--save" in error_line(result)
    assert sha256(blend) == before


# --- the Blender door (`blender -b IN.blend -c walker ...`), in-process ---------------------

@pytest.fixture
def cli():
    return sys.modules[CLI_MODULE]


@pytest.fixture
def loaded(one_armature_blend):
    """one.blend (rig with a route) opened as the current file, as Blender does before -c."""
    blend = one_armature_blend(route=True)
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    yield blend
    blender_setup.reset_scene()


@pytest.fixture
def fake_pipeline(monkeypatch):
    """A stand-in `walker_addon.pipeline` whose generate_walk records its call and marks the rig
    (the engine has its own tests; these are about the command around it)."""
    calls = []

    def generate_walk(scene, obj, *, path, speed, frame_start, replace_action):
        calls.append(dict(scene=scene.name, obj=obj.name, path=path.name, speed=speed,
                          frame_start=frame_start, replace_action=replace_action))
        if fake.error:
            raise WalkerError(fake.error)
        obj["baked_speed"] = speed

    fake = types.SimpleNamespace(generate_walk=generate_walk, calls=calls, error=None)
    monkeypatch.setitem(sys.modules, PIPELINE_MODULE, fake)
    return fake


def test_cli_command_is_registered(cli):
    assert cli._cli_handle is not None


def test_blender_door_reports_in_one_line_and_leaves_the_file(cli, loaded, capsys):
    before = sha256(loaded)
    assert cli._blender_door(["bake", "--armature", "Nope"]) == 1
    assert capsys.readouterr().err == "walker: Nope: no armature object named 'Nope'\n"
    assert cli._blender_door(["bake", "--speed", "-1"]) == 2
    assert len(capsys.readouterr().err.splitlines()) == 1
    assert sha256(loaded) == before


def test_blender_door_without_the_engine(cli, loaded, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, PIPELINE_MODULE, None)  # import fails as if missing
    assert cli.main(["bake"], blend_loaded=True) == 1
    assert "pipeline is missing" in capsys.readouterr().err


def test_bake_to_output(cli, loaded, fake_pipeline, tmp_path, capsys):
    before = sha256(loaded)
    out = tmp_path / "out.blend"
    assert cli.main(["bake", "--output", str(out)], blend_loaded=True) == 0
    assert fake_pipeline.calls == [dict(scene="Scene", obj="Rig", path="Route",
                                        speed=pytest.approx(1.33), frame_start=1,
                                        replace_action=False)]
    assert "wrote" in capsys.readouterr().out
    assert sha256(loaded) == before and bpy.data.filepath == str(loaded)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["one.blend", "out.blend"]
    bpy.ops.wm.open_mainfile(filepath=str(out))
    assert bpy.data.objects["Rig"]["baked_speed"] == pytest.approx(1.33)


def test_bake_and_save_over_the_input(cli, loaded, fake_pipeline, tmp_path):
    before = sha256(loaded)
    args = ["bake", "--save", "--speed", "1.1", "--frame-start", "10", "--replace-action"]
    assert cli.main(args, blend_loaded=True) == 0
    assert fake_pipeline.calls[0]["frame_start"] == 10 and fake_pipeline.calls[0]["replace_action"]
    assert sha256(loaded) != before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["one.blend"]  # no .blend1, no temp
    bpy.ops.wm.open_mainfile(filepath=str(loaded))
    assert bpy.data.objects["Rig"]["baked_speed"] == pytest.approx(1.1)


def test_bake_without_output_writes_nothing(cli, loaded, fake_pipeline, tmp_path, capsys):
    before = sha256(loaded)
    assert cli.main(["bake", "--armature", "Rig", "--path", "Route"], blend_loaded=True) == 0
    assert "nothing written (use --output or --save)" in capsys.readouterr().out
    assert sha256(loaded) == before and sorted(p.name for p in tmp_path.iterdir()) == ["one.blend"]


def test_engine_error_is_one_line_and_writes_nothing(cli, loaded, fake_pipeline, tmp_path, capsys):
    fake_pipeline.error = "the route leaves the terrain 3.20 m along it"
    before = sha256(loaded)
    assert cli.main(["bake", "--save"], blend_loaded=True) == 1
    assert capsys.readouterr().err == "walker: Rig: the route leaves the terrain 3.20 m along it\n"
    assert sha256(loaded) == before and sorted(p.name for p in tmp_path.iterdir()) == ["one.blend"]


def test_unknown_path_curve(cli, loaded, fake_pipeline, capsys):
    assert cli.main(["bake", "--path", "Nowhere"], blend_loaded=True) == 1
    assert capsys.readouterr().err == "walker: no curve object named 'Nowhere'\n"
    assert fake_pipeline.calls == []


def test_armature_without_a_route(cli, one_armature_blend, fake_pipeline, capsys):
    bpy.ops.wm.open_mainfile(filepath=str(one_armature_blend(route=False)))
    assert cli.main(["bake", "--armature", "Rig"], blend_loaded=True) == 1
    assert capsys.readouterr().err == "walker: Rig: no route (set its Walker route or use --path)\n"
    assert fake_pipeline.calls == []
    blender_setup.reset_scene()
