"""The scene adapters: curves to routes, meshes to terrain, armatures to rig geometry — and
every bad input a clear error that changes nothing."""

import math

import blender_setup
import bpy
import numpy as np
import pytest
import rigs
import scenes


def WalkerError():
    return blender_setup.walker_module("solvers.errors").WalkerError


def _curve(kind="BEZIER", points=(), cyclic=False, name="Route"):
    data = bpy.data.curves.new(name, "CURVE")
    spline = data.splines.new(kind)
    if kind == "BEZIER":
        spline.bezier_points.add(max(0, len(points) - 1))
        for bp, p in zip(spline.bezier_points, points):
            bp.co = p
            bp.handle_left_type = bp.handle_right_type = "AUTO"
    else:
        spline.points.add(max(0, len(points) - 1))
        for pt, p in zip(spline.points, points):
            pt.co = (*p, 1.0)
    spline.use_cyclic_u = cyclic
    obj = bpy.data.objects.new(name, data)
    bpy.context.scene.collection.objects.link(obj)
    return obj


@pytest.fixture
def walker_scene(bpy_empty):
    scenes.floor()
    arm = scenes.walker_human()
    return arm


@pytest.mark.parametrize(
    "kind, points, message",
    [
        ("BEZIER", [(1.0, 2.0, 0.0)], "one point"),
        ("POLY", [(1.0, 2.0, 0.0), (1.0, 2.0, 0.0)], "one point"),
        ("BEZIER", [(0.0, 0.0, 0.0), (0.02, 0.0, 0.0)], "too short"),
    ],
)
def test_degenerate_routes_are_refused_with_a_clear_message(walker_scene, kind, points, message):
    arm = walker_scene
    arm.walker.path = _curve(kind, points)
    with pytest.raises(RuntimeError, match=message):  # bpy.ops raises on an ERROR report
        bpy.ops.walker.generate()
    assert message in arm.walker.status and arm.walker.status_error
    assert arm.animation_data is None or arm.animation_data.action is None  # nothing made


def test_curve_without_splines_and_non_curve_route(walker_scene):
    arm = walker_scene
    empty_curve = bpy.data.objects.new("Empty Curve", bpy.data.curves.new("c", "CURVE"))
    bpy.context.scene.collection.objects.link(empty_curve)
    with pytest.raises(WalkerError(), match="no points"):
        blender_setup.walker_module("walker_addon.pipeline").gather(bpy.context.scene, arm, path=empty_curve)
    mesh_obj = bpy.data.objects["Floor"]
    with pytest.raises(WalkerError(), match="not a curve"):
        blender_setup.walker_module("walker_addon.pipeline").gather(bpy.context.scene, arm, path=mesh_obj)
    with pytest.raises(RuntimeError, match="route"):  # no route set at all
        bpy.ops.walker.generate()


def test_route_applies_object_transform_splines_in_order_and_closes_cyclic(walker_scene):
    points = [(0, 0, 0), (1, 0, 0), (1, 1, 0)]
    curve = _curve("POLY", points)
    curve.location = (5.0, 2.0, 1.0)
    curve.rotation_euler = (0.0, 0.0, math.pi / 2)
    bpy.context.view_layer.update()
    pts = blender_setup.walker_module("walker_addon.scene.route").route_points(curve)
    assert np.allclose(pts[0], [5, 2, 1]) and np.allclose(pts[-1], [4, 3, 1])
    second = curve.data.splines.new("POLY")
    second.points.add(1)
    second.points[0].co, second.points[1].co = (2, 1, 0, 1), (3, 1, 0, 1)
    pts = blender_setup.walker_module("walker_addon.scene.route").route_points(curve)
    assert len(pts) == 5 and np.allclose(pts[3], [4, 4, 1])  # the second spline follows
    loop = _curve("POLY", [(0, 0, 0), (2, 0, 0), (2, 2, 0)], cyclic=True, name="Loop")
    pts = blender_setup.walker_module("walker_addon.scene.route").route_points(loop)
    assert np.allclose(pts[0], pts[-1])  # walked once round, back to the start


def test_bezier_route_follows_its_resolution(walker_scene):
    curve = _curve(points=[(0, 0, 0), (3, 2, 0), (6, 0, 0)])
    curve.data.resolution_u = 4
    coarse = len(blender_setup.walker_module("walker_addon.scene.route").route_points(curve))
    curve.data.resolution_u = 24
    fine = blender_setup.walker_module("walker_addon.scene.route").route_points(curve)
    assert len(fine) > coarse
    # the points lie on Blender's own evaluation of the curve
    depsgraph = bpy.context.evaluated_depsgraph_get()
    mesh = curve.evaluated_get(depsgraph).to_mesh()
    blender = np.array([v.co for v in mesh.vertices])
    curve.evaluated_get(depsgraph).to_mesh_clear()
    d = np.linalg.norm(fine[:, None, :] - blender[None], axis=-1).min(axis=1)
    assert d.max() < 0.01


def test_terrain_is_visible_meshes_with_modifiers_not_the_character(walker_scene):
    arm = walker_scene
    route = scenes.route([(0, 0, 0), (6, 0, 0)])
    arm.walker.path = route
    box = scenes.box(3.0, 0.5, 1.0, 0.1, name="Low Box")
    disp = box.modifiers.new("Lift", "DISPLACE")
    disp.strength, disp.direction, disp.mid_level = 0.05, "Z", 0.0  # +5 cm everywhere
    hidden = scenes.box(1.5, 0.4, 1.0, 0.5, name="Hidden Block")
    hidden.hide_set(True)
    terrain_adapter = blender_setup.walker_module("walker_addon.scene.terrain")
    objs = terrain_adapter.terrain_objects(bpy.context.scene, bpy.context.view_layer, arm, route)
    names = {o.name for o in objs}
    assert names == {"Floor", "Low Box"}  # not the body mesh, not the hidden block
    meshes = terrain_adapter.read_meshes(objs, bpy.context.evaluated_depsgraph_get())
    terrain = terrain_adapter.build_terrain(meshes, np.array([[0, 0], [6, 0]]))
    assert terrain.height(np.array([[3.0, 0.0]]))[0] == pytest.approx(0.15, abs=1e-4)
    assert terrain.height(np.array([[1.5, 0.0]]))[0] == pytest.approx(0.0, abs=1e-6)
    # a terrain collection overrides the default choice
    coll = bpy.data.collections.new("Only Floor")
    coll.objects.link(bpy.data.objects["Floor"])
    arm.walker.terrain = coll
    objs = terrain_adapter.terrain_objects(bpy.context.scene, bpy.context.view_layer, arm, route, coll)
    assert [o.name for o in objs] == ["Floor"]


def test_another_character_on_the_route_is_not_terrain(walker_scene):
    # a second character stands in the walk's way: its body (deformed by its own armature) is
    # not ground, so the walk stays on the floor; a terrain collection may still name it
    arm = walker_scene
    route = scenes.route([(0, 0, 0), (6, 0, 0)])
    other = scenes.walker_human(location=(3.0, 0.0, 0.0))
    arm.walker.path = route
    bpy.context.view_layer.objects.active = arm
    terrain_adapter = blender_setup.walker_module("walker_addon.scene.terrain")
    objs = terrain_adapter.terrain_objects(bpy.context.scene, bpy.context.view_layer, arm, route)
    assert {o.name for o in objs} == {"Floor"}
    motion, _ = blender_setup.walker_module("walker_addon.pipeline").generate_walk(bpy.context.scene, arm)
    assert np.abs(motion.plan.position[:, 2]).max() < 1e-6  # every footprint on the floor
    body = next(o for o in other.children if o.type == "MESH")
    coll = bpy.data.collections.new("Floor and Body")
    for o in (bpy.data.objects["Floor"], body):
        coll.objects.link(o)
    chosen = terrain_adapter.terrain_objects(bpy.context.scene, bpy.context.view_layer, arm, route, coll)
    assert {o.name for o in chosen} == {"Floor", body.name}


def test_no_terrain_under_the_route_is_reported(bpy_empty):
    arm = scenes.walker_human()
    arm.walker.path = scenes.route([(0, 0, 0), (5, 0, 0)])
    with pytest.raises(RuntimeError, match="no terrain"):
        bpy.ops.walker.generate()


def test_rig_with_missing_bones_is_refused_naming_them(bpy_empty):
    scenes.floor()
    arm = scenes.walker_human()
    arm.walker.path = scenes.route([(0, 0, 0), (5, 0, 0)])
    bpy.ops.object.mode_set(mode="EDIT")
    arm.data.edit_bones.remove(arm.data.edit_bones["toe.L"])
    arm.data.edit_bones.remove(arm.data.edit_bones["shin.R"])
    bpy.ops.object.mode_set(mode="OBJECT")
    # a toe is optional (the foot bends as one); a shin is not, and the message says which, in
    # the words of the Bone Mapping panel where it can be picked
    with pytest.raises(RuntimeError, match="no right shin"):
        bpy.ops.walker.generate()
    assert "pick it under Bone Mapping" in arm.walker.status and "toe" not in arm.walker.status


def test_unevenly_scaled_rig_is_refused(bpy_empty):
    scenes.floor()
    arm = scenes.walker_human()
    arm.walker.path = scenes.route([(0, 0, 0), (5, 0, 0)])
    arm.scale = (1.0, 1.0, 1.3)
    with pytest.raises(RuntimeError, match="apply its scale"):
        bpy.ops.walker.generate()


def test_rig_geometry_measured_from_rest_pose_in_canonical_frame(bpy_empty):
    arm = rigs.mixamo_like(1.8)
    rig_adapter = blender_setup.walker_module("walker_addon.scene.rig")
    found = rig_adapter.bone_mapping(arm)
    mapping = found.mapping
    assert mapping["thigh.L"] == "mixamorig:LeftUpLeg" and mapping["head"] == "mixamorig:Head"
    rig, frame = rig_adapter.rig_geometry(arm, found)
    assert frame.scale == pytest.approx(0.01) and rig.height == pytest.approx(1.8, rel=1e-3)
    assert rig.joint("hip", "L")[0] > 0 > rig.joint("hip", "R")[0]  # left at +X
    assert rig.joint("toe", "L")[1] < rig.joint("ankle", "L")[1]  # facing -Y
    assert rig.sole_z == pytest.approx(0.0, abs=1e-6)
