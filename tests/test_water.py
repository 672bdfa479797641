"""Water measured on a scene that is not the demo: the stored depth against the true distance to a sloping bed,
along the camera's view (the e-book's DepthFade: eye depths) and straight down, the fade a render shows where the
two differ, the rendered colour along a transect from the shore into deep water, the motion with time, and a
normal map of the user's."""

import math

import bpy
import numpy as np
import pytest

import helpers

SLOPE = 1.0  # the bed falls 1 m per metre along +x: z = -0.5 - x


@pytest.fixture
def water_module(urp):
    import importlib

    return importlib.import_module(f"{urp.__name__}.addon.impl.water")


@pytest.fixture
def pond(fresh, applying, registry, water_module):
    scene = fresh
    helpers.black_world(scene)
    mesh = bpy.data.meshes.new("Bed")
    mesh.from_pydata([(x, y, -0.5 - SLOPE * x) for x, y in ((-12, -3), (12, -3), (12, 3), (-12, 3))], [],
                     [(0, 1, 2, 3)])
    mat = helpers.compat.new_material("Grey")
    mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.5, 0.5, 0.5, 1.0)
    mesh.materials.append(mat)
    scene.collection.objects.link(bpy.data.objects.new("Bed", mesh))
    water = bpy.data.objects.new("Pond", water_module.water_plane("Pond", 16.0, 96))
    scene.collection.objects.link(water)
    water.location, water.rotation_euler, water.scale = (0, 0, 1.0), (0, 0, math.radians(30)), (0.75,) * 3
    recipe = registry.get("water")

    def apply(**values):
        applying.apply_recipe(recipe, scene, [water], recipe.resolve({"bed": "Bed", **values}))
        bpy.context.view_layer.update()

    return scene, water, apply, water_module


def _stored(water):
    """(world x, world y, stored depth) of the evaluated water's vertices."""
    mesh = water.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    try:
        n = len(mesh.vertices)
        co = np.empty(n * 3, np.float32)
        mesh.vertices.foreach_get("co", co)
        depth = np.empty(n, np.float32)
        mesh.attributes["urp_water_depth"].data.foreach_get("value", depth)
    finally:
        water.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh_clear()
    world = np.array(water.matrix_world)
    xy = co.reshape(-1, 3) @ world[:3, :3].T + world[:3, 3]
    return xy[:, 0], xy[:, 1], depth


def test_stored_depth_is_the_vertical_distance_to_the_bed(pond):
    scene, water, apply, module = pond
    apply(vertical_depth=True)
    x, y, depth = _stored(water)
    over_bed = np.abs(y) < 2.9
    true = np.maximum(0.0, 1.5 + SLOPE * x)
    error = np.abs(depth[over_bed] - true[over_bed])
    print(f"{over_bed.sum()} vertices over the bed: largest depth error {error.max():.2e} m")
    assert error.max() < 1e-3
    assert (depth[over_bed & (x < -1.6)] == 0).all() and (depth[over_bed & (x > 4)] > 5.4).all()
    beyond = np.abs(y) > 3.1  # no bed below: open water, all deep colour
    assert beyond.any() and (depth[beyond] == module.specs.OPEN_WATER).all()
    # The swell moves the vertices; the depth stays that of the surface at rest.
    apply(displacement=0.0, vertical_depth=True)
    assert np.allclose(_stored(water)[2], depth)


def _camera(scene, kind, location, rotation):
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.data.type = kind
    cam.location, cam.rotation_euler = location, rotation
    scene.collection.objects.link(cam)
    scene.camera = cam
    return cam


def _eye_depths(cam, x, y, z=1.0):
    """The e-book's DepthFade at world points (x, y, z) of the water over the bed plane x + z + 0.5 = 0: the eye
    depth of the bed along the camera's ray through each point minus the point's own, and whether the ray meets
    the bed (|y| < 3) beyond the point (away from its edges), and whether it surely misses it; 0 where the bed
    lies above the point."""
    m = np.array(cam.matrix_world)
    forward = -m[:3, 2] / np.linalg.norm(m[:3, 2])
    p = np.stack([x, y, np.full_like(x, z)], axis=-1).astype(np.float64)
    d = np.broadcast_to(forward, p.shape) if cam.data.type == "ORTHO" else p - m[:3, 3]
    n = np.array([1.0, 0.0, 1.0])
    t = -(p @ n + 0.5) / (d @ n)
    hit = p + t[:, None] * d
    depth = (hit - p) @ forward
    under = p @ n + 0.5 < 0  # the bed's plane is above the point
    dry = under & (np.abs(y) < 2.9)
    above = p @ n + 0.5 > 0.05  # clear of the shore line, where the bed meets the surface
    misses = above & ((np.abs(hit[:, 1]) > 3.1) | (t <= 0)) | under & (np.abs(y) > 3.1) & (np.abs(hit[:, 1]) > 3.1)
    return np.where(dry, 0.0, depth), (np.abs(hit[:, 1]) < 2.9) & (t > 0) & ~under | dry, misses


@pytest.mark.parametrize("kind", ["PERSP", "ORTHO"])
@pytest.mark.parametrize("bed", ["Bed", ""])
def test_stored_depth_is_the_eye_depth_along_the_cameras_view(pond, kind, bed):
    """Along the view, from a camera 35 degrees above the horizon, the depth is the bed's eye depth minus the
    surface's: twice and more the vertical distance. With no Bed picked, the scene's other meshes are the ground."""
    scene, water, apply, module = pond
    cam = _camera(scene, kind, (0.0, -30.0, 22.0), (math.radians(55), 0, 0))
    apply(bed=bed)
    x, y, depth = _stored(water)
    expected, over_bed, misses = _eye_depths(cam, x, y)
    error = np.abs(depth[over_bed] - expected[over_bed])
    vertical = np.maximum(0.0, 1.5 + SLOPE * x)
    wet = over_bed & (vertical > 0.5)
    print(f"{kind}, bed {bed!r}: {over_bed.sum()} vertices, largest error {error.max():.2e} m; view / vertical "
          f"depth {np.median(depth[wet] / vertical[wet]):.2f}")
    assert error.max() < 2e-3
    assert np.median(depth[wet] / vertical[wet]) > 1.5  # not the vertical distance
    assert misses.sum() > 100 and (depth[misses] == module.specs.OPEN_WATER).all()
    if not bed:
        (ground,) = [c for c in bpy.data.collections if c.get("urp_recipe") == "water"]
        assert [o.name for o in ground.objects] == ["Bed"]
        assert ground not in list(scene.collection.children_recursive)  # the meshes render where they are
    # The camera moved: the depth follows it (the active camera is the group's input, no apply needed).
    cam.location.z = 40.0
    bpy.context.view_layer.update()
    x, y, depth = _stored(water)
    expected, over_bed, _misses = _eye_depths(cam, x, y)
    assert np.abs(depth[over_bed] - expected[over_bed]).max() < 2e-3


def _fade_material(water):
    """The water's material showing the URP Water group's Fade (saturate(depth / Depth)) as emitted light."""
    tree = water.active_material.node_tree
    group = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeGroup")
    emit = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(group.outputs["Fade"], emit.inputs["Color"])
    tree.links.new(emit.outputs["Emission"], tree.get_output_node("ALL").inputs["Surface"])


@pytest.mark.parametrize("engine", ["cycles", "eevee"])
def test_a_render_fades_by_the_depth_along_the_view(fresh, applying, registry, water_module, engine):
    """A flat bed 2 m under the water seen by an orthographic camera 30 degrees above the horizon: the view's
    depth is 4 m, twice the vertical; with Depth 8 the rendered fade is 0.5 (straight down it would be 0.25)."""
    scene = fresh
    helpers.black_world(scene)
    bed = helpers.mesh_object(scene, "Floor", "plane", location=(0, 0, -2.0), size=60)
    water = bpy.data.objects.new("Sea", water_module.water_plane("Sea", 40.0, 8))
    scene.collection.objects.link(water)
    _camera(scene, "ORTHO", (0.0, -20.0, 20 * math.tan(math.radians(30))), (math.radians(60), 0, 0))
    scene.camera.data.ortho_scale = 4.0
    recipe = registry.get("water")
    applying.apply_recipe(recipe, scene, [water], recipe.resolve({"depth": 8.0, "displacement": 0.0}))
    _fade_material(water)
    helpers.setup(scene, 16, 16)
    scene.render.film_transparent = False
    scene.view_settings.view_transform = "Standard"
    fade = helpers.render(scene, engine, samples=1, name=f"water_fade_{engine}")[4:12, 4:12, 0]
    srgb = lambda v: 1.055 * v ** (1 / 2.4) - 0.055  # noqa: E731  the render is linear; the value was emitted
    print(engine, f"fade {fade.mean():.4f} (min {fade.min():.4f}, max {fade.max():.4f})")
    assert np.abs(fade - 0.5).max() <= 0.02, srgb(fade.mean())
    assert bed.name == "Floor"


@pytest.mark.parametrize("engine", ["eevee", "cycles"])
def test_colour_runs_from_shallow_to_deep_and_moves_with_time(pond, engine):
    scene, water, apply, _module = pond
    apply()
    helpers.sun(scene, (math.radians(25), 0, math.radians(60)), strength=2.0)
    helpers.ortho_camera(scene, (0, 0, 20), (0, 0, 0), 12.0)
    helpers.setup(scene, 96, 96)
    scene.frame_set(1)
    # EEVEE's samples cost seconds each on a machine without a GPU: 2 for the transect's averages, 1 for the motion.
    cycles = engine == "cycles"
    first = helpers.render(scene, engine, samples=8 if cycles else 2, name="water_transect")[..., :3]
    # Transect along x through the middle rows (|y| < 1 m): columns of world x from the shore line at x = -1.5
    # (depth 0) to x = 4.5 (depth 6), averaged over the rows and over 0.5 m steps.
    px = (np.arange(96) + 0.5) / 96 * 12.0 - 6.0
    rows = np.abs(px) < 1.0  # image rows are y, top first (symmetric band)
    red = first[rows].mean(axis=0)[..., 0]
    steps = np.arange(-1.5, 4.51, 0.5)
    profile = np.array([red[(px >= a) & (px < a + 0.5)].mean() for a in steps[:-1]])
    print(engine, "red along the transect (shallow -> deep):", np.round(profile, 4))
    # Deeper water: more of the deep colour (less red) at a higher alpha, monotonically.
    assert (np.diff(profile) < 0.004).all()
    assert profile[0] - profile[-1] > 0.1
    # Motion, seen close up (a 1.5 m view, so the 50 and 100 tiles across the water are several pixels wide:
    # EEVEE filters finer ones away) in the sun's reflection (the sun overhead), where the slight tilts of the
    # wavelets show most; from above, the swell only lifts the surface.
    scene.camera.location.x, scene.camera.data.ortho_scale = 3.0, 1.5
    bpy.data.objects["Sun"].rotation_euler = (0, 0, 0)
    now = helpers.render(scene, engine, samples=4 if cycles else 1, name="water_frame1")[..., :3]
    again = helpers.render(scene, engine, samples=4 if cycles else 1, name="water_frame1_again")[..., :3]
    scene.frame_set(1 + round(scene.render.fps / scene.render.fps_base))
    later = helpers.render(scene, engine, samples=4 if cycles else 1, name="water_frame1s")[..., :3]
    assert np.array_equal(now, again)  # one frame rendered twice is the same image
    moved = np.abs(later - now).mean()
    print(engine, f"mean change over one second: {moved:.4f}")
    assert moved > 0.002


def test_the_bed_as_the_water_is_refused_and_nothing_changes(pond, applying, registry):
    scene, water, _apply, _module = pond
    recipe = registry.get("water")
    before = (len(water.modifiers), [s.material for s in water.material_slots])
    with pytest.raises(registry.RecipeError, match="the bed"):
        applying.apply_recipe(recipe, scene, [bpy.data.objects["Bed"]], recipe.resolve({"bed": "Bed"}))
    assert (len(water.modifiers), [s.material for s in water.material_slots]) == before


def test_a_bed_that_is_missing_or_no_mesh_is_refused(pond, applying, registry):
    scene, water, _apply, _module = pond
    recipe = registry.get("water")
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    before = (len(water.modifiers), [s.material for s in water.material_slots], len(bpy.data.node_groups))
    with pytest.raises(registry.RecipeError, match="Bed: no object named 'Nothing'"):
        applying.apply_recipe(recipe, scene, [water], recipe.resolve({"bed": "Nothing"}))
    with pytest.raises(registry.RecipeError, match="Bed: 'Camera' is a camera"):
        applying.apply_recipe(recipe, scene, [water], recipe.resolve({"bed": "Camera"}))
    assert (len(water.modifiers), [s.material for s in water.material_slots], len(bpy.data.node_groups)) == before


def _normal_png(path, rgba):
    import OpenImageIO as oiio

    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), oiio.ImageSpec(rgba.shape[1], rgba.shape[0], 4, oiio.UINT8))
    assert out.write_image(np.ascontiguousarray((np.clip(rgba, 0, 1) * 255).round().astype(np.uint8)))
    out.close()


def test_a_normal_map_of_the_users_is_sampled_by_both_normal_map_textures(pond, tmp_path):
    """A tilted normal map (every texel the same slope) replaces the generated wavelets in both moving samples and
    changes the sun's reflection; applying again without it brings the wavelets back."""
    scene, water, apply, module = pond
    rgba = np.ones((8, 8, 4))
    rgba[..., :3] = (0.85, 0.5, 0.85)  # a normal tilted 22 degrees towards +x
    path = tmp_path / "tilt.png"
    _normal_png(path, rgba)
    helpers.sun(scene, (math.radians(20), 0, math.radians(90)), strength=2.0)
    helpers.ortho_camera(scene, (3, 0, 20), (0, 0, 0), 1.5)
    helpers.setup(scene, 32, 32)
    strong = {"normal_strength": 1.0, "edge_distance": 0.1}  # the wavelets at full strength everywhere
    apply(**strong)
    generated = helpers.render(scene, "cycles", samples=16, name="water_wavelets")[..., :3]
    apply(normal_map=str(path), **strong)
    textures = [n for n in water.active_material.node_tree.nodes if n.bl_idname == "ShaderNodeTexImage"]
    assert len(textures) == 2 and all(t.image.filepath == str(path) for t in textures)
    assert all(t.image.colorspace_settings.name == "Non-Color" for t in textures)
    tilted = helpers.render(scene, "cycles", samples=16, name="water_tilted")[..., :3]
    ripple = lambda img: np.abs(np.diff(img, axis=1)).mean() + np.abs(np.diff(img, axis=0)).mean()  # noqa: E731
    print(f"generated wavelets: ripple {ripple(generated):.4f}; a uniform tilt: ripple {ripple(tilted):.4f}, mean "
          f"change {np.abs(tilted - generated).mean():.4f}")
    assert ripple(tilted) < 0.5 * ripple(generated)  # one slope everywhere: no wavelets, pixel to pixel
    assert np.abs(tilted - generated).mean() > 0.005
    apply()
    assert all(t.image.get("urp_water_normal_map") == "water" for t in textures)


@pytest.mark.parametrize("case", ["1 x N", "NaN pixel"])
def test_a_normal_map_that_is_no_texture_is_refused_and_nothing_changes(pond, applying, registry, tmp_path, case):
    import OpenImageIO as oiio

    scene, water, apply, module = pond
    apply()
    path = tmp_path / ("strip.png" if case == "1 x N" else "nan.exr")
    if case == "1 x N":
        _normal_png(path, np.full((16, 1, 4), 0.5))
    else:
        pixels = np.full((4, 4, 4), 0.5, dtype=np.float32)
        pixels[1, 2, 0] = np.nan
        out = oiio.ImageOutput.create(str(path))
        assert out.open(str(path), oiio.ImageSpec(4, 4, 4, oiio.FLOAT)) and out.write_image(pixels)
        out.close()
    recipe = registry.get("water")
    before = (len(bpy.data.images), [s.material for s in water.material_slots],
              [n.image for n in water.active_material.node_tree.nodes if n.bl_idname == "ShaderNodeTexImage"])
    with pytest.raises(registry.ParamError, match="1 x 16 pixels: a normal map needs at least 2 x 2"
                       if case == "1 x N" else r"1 pixel\(s\) hold a value that is not a finite number"):
        applying.apply_recipe(recipe, scene, [water], recipe.resolve({"bed": "Bed", "normal_map": str(path)}))
    assert before == (len(bpy.data.images), [s.material for s in water.material_slots],
                      [n.image for n in water.active_material.node_tree.nodes if n.bl_idname == "ShaderNodeTexImage"])
