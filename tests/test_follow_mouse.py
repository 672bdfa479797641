"""Follow Mouse (docs/simulations.md, "Follow Mouse"): the compute recipes' target moved under the mouse.

Background mode has no 3D View, so the operator's modal cannot run here: the projection (addon/impl/follow_mouse.py)
is tested with view matrices built in code, against bpy_extras.view3d_utils (the 3D View's own ray) and the point
drawn back to its pixel, on both planes, perspective and orthographic, and where the ray misses; the operator's
move step and its keying are run directly with a stand-in region, and the bake of the keyed path is the frames
Live showed while the mouse drew it."""

import importlib
import math
import types

import bpy
import mathutils
import numpy as np
import pytest
from bpy_extras import view3d_utils

SIZE = (200, 100)  # the region's pixels


@pytest.fixture
def fm(urp):
    return importlib.import_module(f"{urp.__name__}.addon.impl.follow_mouse")


@pytest.fixture
def tools(urp):
    return importlib.import_module(f"{urp.__name__}.addon.impl.compute_live_tools")


def _look_at(eye, centre, up=(0.0, 0.0, 1.0)):
    """The view matrix (world to view) of an eye at ``eye`` looking at ``centre``."""
    eye, centre, up = (np.asarray(v, np.float64) for v in (eye, centre, up))
    back = eye - centre
    back /= np.linalg.norm(back)
    right = np.cross(up, back)
    right /= np.linalg.norm(right)
    top = np.cross(back, right)
    world = np.eye(4)
    world[:3, 0], world[:3, 1], world[:3, 2], world[:3, 3] = right, top, back, eye
    return np.linalg.inv(world)


def _projection(perspective, near=0.1, far=100.0, aspect=2.0, scale=6.0):
    """An OpenGL projection as Blender's view uses (a 50 degree lens, or an orthographic box ``scale`` high)."""
    p = np.zeros((4, 4))
    if perspective:
        f = 1.0 / math.tan(math.radians(50.0) / 2)
        p[0, 0], p[1, 1] = f / aspect, f
        p[2, 2], p[2, 3], p[3, 2] = (far + near) / (near - far), 2 * far * near / (near - far), -1.0
    else:
        p[0, 0], p[1, 1] = 2.0 / (scale * aspect), 2.0 / scale
        p[2, 2], p[2, 3], p[3, 3] = -2.0 / (far - near), -(far + near) / (far - near), 1.0
    return p


def _view(perspective, eye=(3.0, -10.0, 6.0), centre=(0.5, 0.0, 0.0), up=(0.0, 0.0, 1.0)):
    view = _look_at(eye, centre, up)
    rv3d = types.SimpleNamespace(view_matrix=mathutils.Matrix(view.tolist()),
                                 perspective_matrix=mathutils.Matrix((_projection(perspective) @ view).tolist()),
                                 is_perspective=perspective, view_perspective="PERSP" if perspective else "ORTHO")
    return types.SimpleNamespace(width=SIZE[0], height=SIZE[1], x=0, y=0), rv3d


SYSTEM = mathutils.Matrix.LocRotScale((1.0, 2.0, 0.5), mathutils.Euler((0.3, -0.2, 0.7)), (1.0, 2.0, 0.5))
PIXELS = ((100, 50), (20, 80), (180, 10), (63.5, 41.25))


@pytest.mark.parametrize("perspective", (True, False), ids=("perspective", "orthographic"))
def test_the_ray_is_the_3d_views_and_the_point_lies_under_the_mouse(fm, perspective):
    region, rv3d = _view(perspective)
    for coord in PIXELS:
        origin, direction = fm.ray(SIZE, rv3d.view_matrix, rv3d.perspective_matrix, perspective, coord)
        # mathutils works in 32-bit floats: the same ray to their precision (an orthographic origin is 100 m back)
        np.testing.assert_allclose(origin, view3d_utils.region_2d_to_origin_3d(region, rv3d, coord), atol=1e-4)
        np.testing.assert_allclose(direction, view3d_utils.region_2d_to_vector_3d(region, rv3d, coord), atol=2e-5)
        # ParticleFun: on the system's z = 0 plane (rotated, moved, scaled unevenly), drawn at the mouse's pixel.
        point = fm.project(region, rv3d, coord, fm.system_plane(SYSTEM))
        assert abs((np.linalg.inv(np.array(SYSTEM, np.float64)) @ (*point, 1.0))[2]) < 1e-9
        np.testing.assert_allclose(fm.to_region(region, rv3d, point), coord, atol=1e-3)
        # A flock: on the plane through its position facing the view (at the same depth in view space).
        flock = (0.5, 3.0, 1.0)
        point = fm.project(region, rv3d, coord, fm.view_plane(flock, rv3d.view_matrix))
        view = np.array(rv3d.view_matrix, np.float64)
        assert abs((view @ (*point, 1.0))[2] - (view @ (*flock, 1.0))[2]) < 1e-6  # the view's 32 bits
        np.testing.assert_allclose(fm.to_region(region, rv3d, point), coord, atol=1e-3)


def test_a_ray_that_misses_the_plane_gives_none(fm):
    # Looking along the plane (a horizontal orthographic view, the z = 0 plane): parallel, every pixel misses.
    region, rv3d = _view(False, eye=(0.0, -10.0, 0.0), centre=(0.0, 0.0, 0.0))
    assert all(fm.project(region, rv3d, c, fm.system_plane(mathutils.Matrix())) is None for c in PIXELS)
    # A perspective view above the plane looking up: the plane is behind the eye.
    region, rv3d = _view(True, eye=(0.0, -1.0, 5.0), centre=(0.0, 0.0, 9.0))
    assert all(fm.project(region, rv3d, c, fm.system_plane(mathutils.Matrix())) is None for c in PIXELS)
    assert fm.hit((0, 0, 1), (0, 0, 1), (0, 0, 0), (0, 0, 1)) is None  # behind
    assert fm.hit((0, 0, 1), (1, 0, 0), (0, 0, 0), (0, 0, 1)) is None  # parallel
    np.testing.assert_allclose(fm.hit((0, 0, 1), (0, 0, -2), (0, 0, 0), (0, 0, 1)), (0, 0, 0))
    with pytest.raises(ValueError):
        fm.ray((0, 100), rv3d.view_matrix, rv3d.perspective_matrix, True, (1, 1))


def _system(scene):
    return next(ob for ob in scene.objects if ob.get("urp_recipe") == "particles" and ob.type == "MESH")


def _points(ob, frame):
    bpy.context.scene.frame_set(frame)
    geo = ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).evaluated_geometry()
    cloud = geo.pointcloud or geo.mesh  # the bake's points, or Live's mesh
    out = np.empty(len(cloud.attributes["position"].data) * 3, np.float32)
    cloud.attributes["position"].data.foreach_get("vector", out)
    return out


def test_the_target_follows_the_mouse_and_a_bake_replays_the_keyed_path(fresh, applying, registry, tools):
    scene = fresh
    recipe = registry.get("particles")
    params = recipe.resolve({"count": 200, "frame_end": 8})
    applying.apply_recipe(recipe, scene, [], params)
    ob = _system(scene)
    ob.matrix_world = SYSTEM  # a system turned and moved: the plane is its own z = 0
    target = tools.follow_target(scene, ob)
    assert target.name == "URP Particle Target"
    assert tools.follow_recipe(ob) == "particles" and tools.follow_recipe(target) is None
    region, rv3d = _view(True)
    assert bpy.ops.urp.follow_mouse.poll() is False  # no 3D View in background mode
    with pytest.raises(RuntimeError, match="3D View"):
        bpy.ops.urp.follow_mouse("INVOKE_DEFAULT")

    # The move step puts the target's origin under the mouse on the system's plane; its rotation stays.
    target.rotation_euler = (0.0, 0.0, 0.4)
    point = tools.follow_step(ob, target, region, rv3d, (40, 30))
    bpy.context.view_layer.update()
    local = SYSTEM.inverted() @ target.matrix_world.translation
    assert abs(local.z) < 1e-5 and abs(target.rotation_euler.z - 0.4) < 1e-6
    np.testing.assert_allclose(target.matrix_world.translation, point, atol=1e-5)
    np.testing.assert_allclose(tools._follow().to_region(region, rv3d, target.matrix_world.translation), (40, 30),
                               atol=1e-3)

    # Keying while the frames play: each frame's key is the point the mouse was at, and the simulation read it.
    before = _points(ob, 1)
    drawn, shown = {}, {}
    tools.follow_begin(target, keyframe=True)
    tools._handler_on(True)
    try:
        for frame in range(2, 9):
            drawn[frame] = tools.follow_step(ob, target, region, rv3d, (20 + 20 * frame, 30 + 5 * frame))
            shown[frame] = _points(ob, frame)
    finally:
        tools._handler_on(False)
        tools.follow_end(cancel=False)
    assert on_none(tools)
    assert not np.array_equal(shown[8], before)
    for frame in (5, 2, 8):
        scene.frame_set(frame)
        np.testing.assert_allclose(target.matrix_world.translation, drawn[frame], atol=1e-5)
    # Bake freezes the same frames: the keyed path reproduces what the mouse drew, bit for bit.
    applying.run_bake(recipe, scene, recipe.hooks.applied(scene), report=lambda line: None)
    for frame in (8, 3, 6):
        assert _points(ob, frame).tobytes() == shown[frame].tobytes(), frame

    # Cancelling (Esc, right-click) puts the target back and removes the keys it made; a key it replaced returns.
    scene.frame_set(4)
    location = tuple(target.location)
    tools.follow_begin(target, keyframe=True)
    tools._handler_on(True)
    try:
        for frame in (5, 9, 10):
            tools.follow_step(ob, target, region, rv3d, (150, 70))
            scene.frame_set(frame)
    finally:
        tools._handler_on(False)
        tools.follow_end(cancel=True)
    assert tuple(target.location) == pytest.approx(location)
    frames = sorted({round(k.co[0]) for fc in tools._location_curves(target).values() for k in fc.keyframe_points})
    assert frames == list(range(2, 9))
    scene.frame_set(5)
    np.testing.assert_allclose(target.matrix_world.translation, drawn[5], atol=1e-5)


def on_none(tools):
    """No Follow Mouse is left running: its state is empty and its frame handler gone."""
    return not tools.FOLLOW and tools.on_follow_frame not in bpy.app.handlers.frame_change_pre


def test_cancel_with_no_keys_removes_the_animation_it_made(fresh, applying, registry, tools):
    scene = fresh
    applying.apply_recipe(registry.get("particles"), scene, [], registry.get("particles").resolve({"count": 50}))
    ob = _system(scene)
    target = tools.follow_target(scene, ob)
    region, rv3d = _view(False)
    location = tuple(target.location)
    tools.follow_begin(target, keyframe=True)
    tools._handler_on(True)
    try:
        for frame in (2, 3):
            tools.follow_step(ob, target, region, rv3d, (30, 60))
            scene.frame_set(frame)
        assert target.animation_data is not None and target.animation_data.action is not None
    finally:
        tools._handler_on(False)
        tools.follow_end(cancel=True)
    assert on_none(tools)
    assert target.animation_data is None and tuple(target.location) == pytest.approx(location)


def _centre(ob, frame):
    bpy.context.scene.frame_set(frame)
    geo = ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).evaluated_geometry()
    held = geo.instances_pointcloud()
    if geo.pointcloud is None and held is not None and len(held.points):  # the bake's instances
        data = np.empty(len(held.attributes["instance_transform"].data) * 16, np.float32)
        held.attributes["instance_transform"].data.foreach_get("value", data)
        return data.reshape(-1, 4, 4)[:, 3, :3].mean(axis=0), data
    cloud = geo.pointcloud or geo.mesh
    data = np.empty(len(cloud.attributes["position"].data) * 3, np.float32)
    cloud.attributes["position"].data.foreach_get("vector", data)
    return data.reshape(-1, 3).mean(axis=0), data


def test_a_flock_follows_its_target_moved_on_the_view_plane_and_the_bake_replays_it(fresh, applying, registry,
                                                                                     tools):
    scene = fresh
    scene.render.fps, scene.render.fps_base = 24, 1.0
    target = bpy.data.objects.new("Flock Target", None)
    scene.collection.objects.link(target)
    recipe = registry.get("flocking")
    assert recipe.resolve({})["target"] == ""  # by default the flock orbits the system's origin
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"count": 60, "frame_end": 72, "target": target.name}))
    ob = next(o for o in scene.objects if o.get("urp_recipe") == "flocking" and o.type == "MESH")
    assert tools.follow_recipe(ob) == "flocking" and tools.follow_target(scene, ob) == target
    region, rv3d = _view(True)
    start, _ = _centre(ob, 1)
    assert np.linalg.norm(start) < 3.0  # spawned around the system's origin
    tools.follow_begin(target, keyframe=True)
    tools._handler_on(True)
    view = np.array(rv3d.view_matrix, np.float64)
    try:
        for frame in range(2, 73):  # the mouse drags the target to the right of the view, and holds it there
            depth = (view @ (*target.matrix_world.translation, 1.0))[2]
            point = tools.follow_step(ob, target, region, rv3d, (100 + 4 * min(frame, 20), 50))
            assert abs((view @ (*point, 1.0))[2] - depth) < 1e-4  # on the plane facing the view
            _centre(ob, frame)
    finally:
        tools._handler_on(False)
        tools.follow_end(cancel=False)
    end, shown = _centre(ob, 72)
    goal = np.array(target.matrix_world.translation)
    assert np.linalg.norm(goal) > 5.0
    # The flock moved towards its target (Unity's flockPosition), not around the origin.
    assert np.linalg.norm(end - goal) < np.linalg.norm(start - goal) - 3.0, (start, end, goal)
    applying.run_bake(recipe, scene, recipe.hooks.applied(scene), report=lambda line: None)
    assert _centre(ob, 72)[1].tobytes() == shown.tobytes()  # the bake replays the keyed path, bit for bit
