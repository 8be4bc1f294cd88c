"""An edited walk is the user's action: Walker rewrites only the keys it wrote itself. A walk edited
by hand, a copy of a walk, and a walk two rigs share (Alt+D) are refused without Replace Action,
and with it kept untouched (fake user) while the new walk goes into a new action."""

import blender_setup
import bpy
import numpy as np
import pytest
import scenes

bake = blender_setup.walker_module("walker_addon.output.bake")
compat = blender_setup.walker_module("walker_addon.output.compat")
ownership = blender_setup.walker_module("walker_addon.output.ownership")


def _same(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


@pytest.fixture
def walked(bpy_empty):
    """Walker Human with a baked walk along a short straight route."""
    scenes.floor()
    arm = scenes.walker_human(1.75)
    arm.walker.path = scenes.route([(0, 0, 0), (1.5, 0, 0), (3, 0, 0)])
    assert bpy.ops.walker.generate() == {"FINISHED"}, arm.walker.status
    return arm


def _refused_then_kept(arm, mine, reason):
    """Generate is refused naming `mine` and `reason`; with replace_action the walk goes into a
    new action and `mine` is kept with a fake user, every key as it was."""
    before = scenes.action_keys(mine)
    with pytest.raises(RuntimeError, match=f"'{mine.name}'.*{reason}"):
        bpy.ops.walker.generate()
    assert arm.animation_data.action == mine and _same(scenes.action_keys(mine), before)
    assert bpy.ops.walker.generate(replace_action=True) == {"FINISHED"}, arm.walker.status
    new = arm.animation_data.action
    assert new != mine and mine.name in bpy.data.actions and mine.use_fake_user
    assert _same(scenes.action_keys(mine), before)
    assert bpy.ops.walker.generate() == {"FINISHED"}  # the new walk is Walker's: no question
    assert arm.animation_data.action == new
    return new


def test_the_fingerprint_of_the_keys_handed_over_is_the_one_read_back(walked):
    walk = walked.animation_data.action  # marked from the baker's own buffers, not read back
    assert walk[ownership.FINGERPRINT] == ownership.fingerprint(walk)
    curve = compat.played_fcurves(walked)[0]
    curve.keyframe_points[3].interpolation = "BEZIER"  # an edit of the mode alone shows
    assert walk[ownership.FINGERPRINT] != ownership.fingerprint(walk)


def test_an_unedited_walk_is_regenerated_without_asking_even_after_reload(walked, tmp_path):
    path = str(tmp_path / "walk.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path, load_ui=False)
    arm = bpy.data.objects["Walker Human"]
    walk = arm.animation_data.action
    assert bake.replace_question(arm) == ""
    arm.walker.speed = 1.0
    assert bpy.ops.walker.generate() == {"FINISHED"}, arm.walker.status
    assert arm.animation_data.action == walk and len(bpy.data.actions) == 1


def test_a_walk_edited_by_hand_is_the_users(walked):
    walk = walked.animation_data.action
    curve = next(fc for fc in compat.played_fcurves(walked) if "thigh.L" in fc.data_path)
    curve.keyframe_points[12].co.y += 0.2  # the animator tweaks one key
    curve.update()
    assert "edited" in bake.replace_question(walked)
    _refused_then_kept(walked, walk, "edited")


def test_keys_read_once_by_an_asking_operator_are_read_again_after_walker_writes(walked):
    """Generate Walk's invoke asks, then bakes at once inside ownership.read_once: the keys are
    read back once for both checks, and once Walker has written keys (mark) an edit made after
    is caught again, inside the block as outside it."""
    walk = walked.animation_data.action
    reads = []
    real = ownership.fingerprint
    ownership.fingerprint = lambda action: reads.append(action) or real(action)
    try:
        with ownership.read_once():
            assert bake.replace_question(walked) == "" and ownership.is_walkers(walk, walked)
            assert len(reads) == 1
            ownership.mark(walk)  # Walker wrote the keys again
            curve = next(fc for fc in compat.played_fcurves(walked) if "thigh.L" in fc.data_path)
            curve.keyframe_points[12].co.y += 0.2
            curve.update()
            assert "edited" in bake.replace_question(walked)
    finally:
        ownership.fingerprint = real
    assert "edited" in bake.replace_question(walked)


def test_a_copy_of_a_walk_is_the_users(walked):
    walk = walked.animation_data.action
    mine = walk.copy()  # what the action editor's "new action" (duplicate) does
    compat.assign_action(walked, mine)
    assert "copy" in bake.replace_question(walked)
    _refused_then_kept(walked, mine, "copy of Walker's")
    assert bpy.data.actions[walk.name] is not None  # Walker's original is still in the file


def test_a_walk_shared_by_alt_d_is_not_overwritten_for_the_other_rig(walked):
    a = walked
    walk = a.animation_data.action
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj == a)
    bpy.context.view_layer.objects.active = a
    bpy.ops.object.duplicate(linked=True)  # Alt+D
    b = bpy.context.active_object
    assert b != a and b.animation_data.action == walk
    b.walker.path = scenes.route([(0, 2, 0), (2, 2, 0), (4, 2, 0)], name="Route B")
    _refused_then_kept(b, walk, f"'{a.name}' also plays")
    assert a.animation_data.action == walk  # A still plays its walk, as Walker baked it
    assert bake.replace_question(a) == ""


def test_an_edited_walk_left_unplayed_is_not_reused_either(walked):
    """The edited walk, unassigned, still carries Walker's tag and name: it is kept, not
    rewritten, when Walker makes the walk again."""
    walk = walked.animation_data.action
    walk.use_fake_user = True
    curve = compat.played_fcurves(walked)[0]
    curve.keyframe_points[3].co.y -= 0.1
    before = scenes.action_keys(walk)
    walked.animation_data.action = None
    assert bpy.ops.walker.generate() == {"FINISHED"}, walked.walker.status
    assert walked.animation_data.action != walk and _same(scenes.action_keys(walk), before)
