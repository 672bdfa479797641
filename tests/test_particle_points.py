"""ParticleFun's points as the e-book draws them (Compute shaders > ParticleFun: PSIZE = _PointSize, 5 pixels):
each point spans Point Size pixels of the render wherever the camera is, at any resolution (pixels of the
render, so doubling the resolution keeps them Point Size pixels across, not twice that) and through an
orthographic camera; and its alpha is l = life × 0.25, blended: life 0 is invisible, life 4 (a respawn's)
opaque, in Cycles and EEVEE. The saved file renders the same without the add-on (tests/test_compute.py)."""

import importlib
import math

import bpy
import mathutils
import numpy as np
import pytest
from bpy_extras.object_utils import world_to_camera_view

import helpers

COUNT = 300  # a few hundred particles: the start sphere of 5 m, seen whole


def _system(scene):
    return next(ob for ob in scene.objects if ob.get("urp_recipe") == "particles" and ob.type == "MESH")


def _baked(scene, applying, registry, **values):
    recipe = registry.get("particles")
    params = recipe.resolve({"count": COUNT, "frame_end": 1, **values})
    applying.apply_recipe(recipe, scene, [], params)
    applying.run_bake(recipe, scene, params, report=lambda line: None)
    return _system(scene)


def _points(ob, frame):
    """The evaluated points at ``frame``: world positions (N, 3), life (N), radius (N) in the system's space."""
    scene = bpy.context.scene
    scene.frame_set(frame)
    geo = ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).evaluated_geometry()
    pc = geo.pointcloud
    n = len(pc.points)
    out = {}
    for name, width in (("position", 3), ("life", 1), ("radius", 1)):
        data = np.empty(n * width, np.float32)
        pc.attributes[name].data.foreach_get("vector" if width == 3 else "value", data)
        out[name] = data.reshape(n, width) if width == 3 else data
    m = np.array(ob.matrix_world)
    out["position"] = out["position"] @ m[:3, :3].T + m[:3, 3]
    return out


def _pixels(scene, positions):
    """Pixel coordinates (x right, y down, from the image's top left corner) and eye depths of world positions."""
    w = scene.render.resolution_x * scene.render.resolution_percentage // 100
    h = scene.render.resolution_y * scene.render.resolution_percentage // 100
    out = []
    for p in positions:
        v = world_to_camera_view(scene, scene.camera, mathutils.Vector(p))
        out.append((v.x * w, (1.0 - v.y) * h, v.z))
    return np.array(out)


def _id_material(compat):
    """An unlit, opaque material showing each point's life / 8 as its value: every pixel names the point it
    shows (lives are distinct floats), so a point's footprint is counted even where others lie beside it."""
    mat = compat.new_material("Life ID")
    tree = mat.node_tree
    tree.nodes.clear()
    attr = tree.nodes.new("ShaderNodeAttribute")
    attr.attribute_type, attr.attribute_name = "GEOMETRY", "life"
    scale = tree.nodes.new("ShaderNodeMath")
    scale.operation = "DIVIDE"
    scale.inputs[1].default_value = 8.0
    emit = tree.nodes.new("ShaderNodeEmission")
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    tree.links.new(attr.outputs["Fac"], scale.inputs[0])
    tree.links.new(scale.outputs[0], emit.inputs["Color"])
    tree.links.new(emit.outputs[0], out.inputs["Surface"])
    return mat


def _ident(mod, name):
    return next(it.identifier for it in mod.node_group.interface.items_tree
                if it.item_type == "SOCKET" and it.in_out == "INPUT" and it.name == name)


def _set_input(compat, ob, name, value):
    compat.set_modifier_input(ob.modifiers[0], _ident(ob.modifiers[0], name), value)
    ob.update_tag()


def _footprints(compat, scene, ob, name):
    """Diameters in pixels (2 √(area / π)) of the points no other point overlaps in front (nor crosses), whole in
    the frame, from a Cycles render sampling each pixel at its centre (one sample, a 0.01 px box filter)."""
    scene.cycles.pixel_filter_type, scene.cycles.filter_width = "BOX", 0.01
    image = helpers.render(scene, "cycles", samples=1, name=name)
    value = image[..., 0]
    pts = _points(ob, scene.frame_current)
    xy = _pixels(scene, pts["position"])
    size = compat.modifier_input(ob.modifiers[0], _ident(ob.modifiers[0], "Point Size"))
    h, w = value.shape
    ids = pts["life"] / 8.0
    found = []
    for i, (x, y, depth) in enumerate(xy):
        if not (size < x < w - size and size < y < h - size and depth > 0):
            continue
        near = np.hypot(xy[:, 0] - x, xy[:, 1] - y)
        # A point beside it in front, or close enough behind for the two spheres to cross (radius: world metres).
        nearer = (near < size + 1) & (xy[:, 2] < depth + pts["radius"][i] + pts["radius"])
        nearer[i] = False
        alike = np.abs(ids - ids[i]) < 2e-4
        alike[i] = False
        if nearer.any() or alike.any():
            continue
        area = np.count_nonzero(np.abs(value - ids[i]) < 1e-4)
        found.append(2.0 * math.sqrt(area / math.pi))
    return np.array(found)


@pytest.fixture
def points_scene(fresh, applying, registry, urp):
    scene = fresh
    helpers.setup(scene, 64, 64)
    helpers.black_world(scene)
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location = (0.0, 0.0, 8.0)  # 3 m above the sphere, which is wider than the view
    cam.data.lens = 60.0
    scene.collection.objects.link(cam)
    scene.camera = cam
    ob = _baked(scene, applying, registry)
    compat = importlib.import_module(f"{urp.__name__}.compat")
    _set_input(compat, ob, "Material", _id_material(compat))
    return scene, ob, compat


def test_points_span_point_size_pixels_at_any_distance_resolution_and_projection(points_scene):
    scene, ob, compat = points_scene
    cam = scene.camera
    near = _points(ob, 1)
    sizes = {}
    sizes["near"] = _footprints(compat, scene, ob, "points_near")
    cam.location.z = 16.0  # twice as far from the sphere's centre: every point's radius in metres grows with it
    far = _points(ob, 1)
    depth_near, depth_far = 8.0 - near["position"][:, 2], 16.0 - far["position"][:, 2]
    assert far["radius"] / depth_far == pytest.approx(near["radius"] / depth_near, rel=1e-4)
    assert near["radius"] / depth_near == pytest.approx(5.0 / (2 * 60.0 / 36.0 * 64), rel=1e-4)  # 5 px at 64
    sizes["far"] = _footprints(compat, scene, ob, "points_far")
    scene.render.resolution_x = scene.render.resolution_y = 128  # pixels of the render: still 5 of them across
    sizes["double resolution"] = _footprints(compat, scene, ob, "points_128")
    scene.render.resolution_x = scene.render.resolution_y = 64
    scene.render.resolution_percentage = 50  # a 32 px render
    _set_input(compat, ob, "Point Size", 3.0)
    sizes["half percentage, 3 px"] = _footprints(compat, scene, ob, "points_half")
    scene.render.resolution_percentage = 100
    _set_input(compat, ob, "Point Size", 5.0)
    cam.data.type, cam.data.ortho_scale = "ORTHO", 4.0  # 4 m across: a part of the sphere
    sizes["orthographic"] = _footprints(compat, scene, ob, "points_ortho")
    print({k: (len(v), np.round(v, 2).tolist()) for k, v in sizes.items()})
    for key, found in sizes.items():
        assert len(found) >= 5, (key, found)  # points to measure
        expected = 3.0 if key.endswith("3 px") else 5.0
        assert np.abs(found - expected).max() <= 1.0, (key, found)
        assert abs(np.median(found) - expected) <= 0.5, (key, found)


def _two_lives(sim):
    """A seed whose two particles' first lives end 1-3 frames apart (at 24 fps): at the frame before the second
    respawns, the first has just respawned (life 4 less at most 2 frames) and the second has less than a frame of
    life left, 3.5 m apart. Returns (seed, that frame, the index of the respawned one, of the dying one)."""
    for seed in range(3000):
        lives = sim.initial(2, seed).life
        ends = [2 + int(life * 24) for life in lives]  # the first frame whose step takes a life below 0
        first, second = np.argsort(ends)
        if not (1 <= ends[second] - ends[first] <= 3 and lives.max() < 3.0):
            continue
        state = sim.initial(2, seed)  # stepped as the bake steps it, towards a target at the origin
        for _ in range(ends[second] - 2):
            sim.step_numpy(state, (0.0, 0.0), 1 / 24)
        xy = np.stack([state.x, state.y], axis=1)
        if np.abs(xy).max() < 5.0 and np.hypot(*(xy[0] - xy[1])) > 3.5:  # apart, in the view
            return seed, ends[second] - 1, int(first), int(second)
    raise AssertionError("no seed with two lives ending close together")


def test_alpha_follows_life_life_0_invisible_life_4_opaque_in_both_engines(fresh, applying, registry, urp):
    """Two particles in one frame: one just respawned (life 4: l = 1) and one about to (life under a frame:
    l < 0.011). Blended with nothing behind them, the first covers the film, the second leaves it transparent,
    in Cycles and in EEVEE (one render each)."""
    sim = importlib.import_module(f"{urp.__name__}.addon.sim.particles")
    scene = fresh
    helpers.setup(scene, 32, 32)
    helpers.black_world(scene)
    scene.render.fps, scene.render.fps_base = 24, 1.0
    helpers.ortho_camera(scene, (0.0, 0.0, 20.0), (0.0, 0.0, 0.0), 13.0)
    seed, frame, fresh_one, dying = _two_lives(sim)
    ob = _baked(scene, applying, registry, count=2, seed=seed, frame_end=frame, point_size=6.0)
    shown = _points(ob, frame)
    assert shown["life"][fresh_one] > 3.9 and 0.0 <= shown["life"][dying] < 1 / 24, shown["life"]
    xy = _pixels(scene, shown["position"])
    assert ((xy[:, :2] > 3) & (xy[:, :2] < 29)).all() and np.hypot(*(xy[0, :2] - xy[1, :2])) > 8, xy
    (x, y), (dx, dy) = xy[fresh_one, :2].astype(int), xy[dying, :2].astype(int)
    alpha = min(shown["life"][fresh_one] / 4, 1.0)  # l = life × 0.25, blended over nothing (premultiplied)
    expected = np.clip([1.1 - shown["life"][fresh_one] / 4, 1.0, 1.0], 0, 1) * alpha
    for engine in ("cycles", "eevee"):
        image = helpers.render(scene, engine, samples=2, name="alpha")
        assert image[y, x, 3] == pytest.approx(alpha, abs=0.03) and alpha > 0.97, (engine, image[y, x, 3])
        assert image[y, x, :3] == pytest.approx(expected, abs=0.03), engine
        assert image[dy - 3:dy + 4, dx - 3:dx + 4, 3].max() < 0.02, (engine, image[dy - 3:dy + 4, dx - 3:dx + 4, 3])
