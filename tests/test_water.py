"""Water measured on a scene that is not the demo: the stored depth against the true vertical distance to a
sloping bed, the rendered colour along a transect from the shore into deep water, and the motion with time."""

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
    apply()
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
    apply(displacement=0.0)
    assert np.allclose(_stored(water)[2], depth)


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


def test_bad_bed_is_refused_and_nothing_changes(pond, applying, registry):
    scene, water, _apply, _module = pond
    recipe = registry.get("water")
    before = (len(water.modifiers), [s.material for s in water.material_slots])
    with pytest.raises(registry.RecipeError, match="Bed: pick"):
        applying.apply_recipe(recipe, scene, [water], recipe.resolve({}))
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
