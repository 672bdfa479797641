"""Probe volumes, Adaptive Placement (APV's bricks: probes densest where the most geometry is): on a room in a wide
open yard the nested local volumes cover the room and nothing of the empty yard, their probes within EEVEE's volume
pool; a re-apply without it and Clear remove them; a pool too small drops the finest level, or refuses before any
change; and, baked, the adaptive placement's GI error against Cycles is below a regular grid's with the same probe
count (docs/performance.md, Accuracy)."""

import importlib
import math

import bpy
import numpy as np
import pytest
from mathutils import Vector

import helpers
import fingerprint
import hostile_cases


@pytest.fixture
def module(urp):
    return importlib.import_module(f"{urp.__name__}.addon.impl.probe_volume")


def room(scene, t=0.2):
    """A room 8 x 8 x 3 m inside, walls ``t`` thick, a 2 m opening in its south wall, a table (as the demo's)."""
    boxes = [("Floor", (0, 0, -t / 2), (8, 8, t)), ("Ceiling", (0, 0, 3 + t / 2), (8, 8, t)),
             ("North", (0, 4 + t / 2, 1.5), (8 + 2 * t, t, 3 + 2 * t)),
             ("West", (-4 - t / 2, 0, 1.5), (t, 8, 3 + 2 * t)),
             ("East", (4 + t / 2, 0, 1.5), (t, 8, 3 + 2 * t)),
             ("South West", (-2.5, -4 - t / 2, 1.5), (3 + 2 * t, t, 3 + 2 * t)),
             ("South East", (2.5, -4 - t / 2, 1.5), (3 + 2 * t, t, 3 + 2 * t)),
             ("Table", (-1.8, 1.8, 0.4), (1.6, 1.0, 0.8))]
    for name, location, size in boxes:
        helpers.mesh_object(scene, name, "cube", size=1.0, location=location, color=(0.8, 0.78, 0.74)).scale = size
    for mesh in bpy.data.meshes:  # no UV map: on 4.5 two fingerprints in a row differ at uv_layer_stencil
        while mesh.uv_layers:
            mesh.uv_layers.remove(mesh.uv_layers[0])


@pytest.fixture
def yard(fresh, registry):
    """The room in one part of a 60 m yard (a plane, the rest empty), a sun through the opening, a sky, the demo's
    camera in the room's corner."""
    scene = fresh
    room(scene)
    helpers.mesh_object(scene, "Yard", "plane", size=1.0, location=(0, 0, -0.2), color=(0.5, 0.5, 0.45)).scale = (
        60.0, 60.0, 1.0)
    yard_mesh = scene.objects["Yard"].data
    while yard_mesh.uv_layers:
        yard_mesh.uv_layers.remove(yard_mesh.uv_layers[0])
    helpers.sun(scene, (math.radians(55), 0, math.radians(20)), strength=5.0)
    world = helpers.compat.new_world("Sky")
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.45, 0.6, 0.9, 1.0)
    scene.world = world
    cam = helpers.ortho_camera(scene, (3.3, 3.3, 2.4), (math.radians(72), 0, math.radians(135)), 1.0)
    cam.data.type, cam.data.lens = "PERSP", 16.0
    helpers.setup(scene, 48, 27)
    scene.render.film_transparent = False
    scene.eevee.shadow_pool_size = "128"
    return scene, registry.get("probe_volume")


def _inside(ob, point):
    return all(abs(c) <= 1.0 for c in ob.matrix_world.inverted() @ point)


def test_adaptive_volumes_cover_the_room_not_the_yard_and_go_with_clear(yard, applying, module):
    scene, recipe = yard
    params = recipe.resolve({"spacing": "9M", "local_spacing": "1M", "adaptive": True})
    message = applying.apply_recipe(recipe, scene, [], params)
    print(message)
    bpy.context.view_layer.update()
    adaptive = [ob for ob in module.volumes(scene, "LOCAL", "DAY") if module.ADAPTIVE_KEY in ob]
    assert sorted({ob[module.ADAPTIVE_KEY] for ob in adaptive}) == [1.0, 3.0]  # 9 m -> 3 m -> 1 m
    assert len(module.volumes(scene, "LOCAL", "NIGHT")) == len(adaptive)  # every scenario has them
    # The room's surfaces lie in a 1 m volume: the floor, a wall's inner face, the table's top, the ceiling.
    for point in ((0, 0, 0.05), (-3.95, 0, 1.5), (-1.8, 1.8, 0.85), (0, 3.95, 2.9), (2, -2, 2.95)):
        assert any(_inside(ob, Vector(point)) for ob in adaptive if ob[module.ADAPTIVE_KEY] == 1.0), point
    # None reaches into the empty yard: every adaptive volume lies within a few metres of the room.
    for ob in adaptive:
        far = [abs(c) + s for c, s in zip(ob.location, ob.scale)]
        assert far[0] <= 9.0 + 1e-4 and far[1] <= 9.0 + 1e-4, (ob.name, far)  # the room reaches 4.2 m
    for point in ((20, 20, 0.05), (-20, 5, 1.0), (0, -15, 0.05)):
        assert not any(_inside(ob, Vector(point)) for ob in adaptive), point
    counts = [math.prod((ob.data.resolution_x, ob.data.resolution_y, ob.data.resolution_z)) for ob in adaptive]
    shown = module.volumes(scene, "GLOBAL", "DAY") + adaptive
    used = sum(module.bricks((ob.data.resolution_x, ob.data.resolution_y, ob.data.resolution_z)) for ob in shown)
    print(f"adaptive: {len(adaptive)} volumes, {sum(counts)} probes, {used} of {module.pool_bricks(scene)} bricks")
    assert used <= module.pool_bricks(scene) and len(shown) <= module.GRID_MAX
    assert f"{sum(counts)} probes" in message
    # Applying again unchanged keeps them (their names, so their bakes); without Adaptive they go, data and all.
    names = sorted(ob.name for ob in scene.objects)
    applying.apply_recipe(recipe, scene, [], params)
    assert sorted(ob.name for ob in scene.objects) == names
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"spacing": "9M"}))
    assert not [ob for ob in scene.objects if module.ADAPTIVE_KEY in ob]
    assert len(bpy.data.lightprobes) == 2  # the global volume of each scenario
    # Clear removes them too (the next apply refits them).
    applying.apply_recipe(recipe, scene, [], params)
    assert bpy.ops.urp.clear(recipe="probe_volume") == {"FINISHED"}
    assert not [ob for ob in scene.objects if module.ADAPTIVE_KEY in ob] and len(bpy.data.lightprobes) == 2
    # An Add Local volume stays what it was: adaptive ones neither count for its number nor replace it.
    applying.apply_recipe(recipe, scene, [], params)
    message = module.add_local(scene, [scene.objects["Table"]], params)
    own = [ob[module.TAG_KEY] for ob in module.volumes(scene, "LOCAL", "DAY") if module.ADAPTIVE_KEY not in ob]
    assert own == [" 1"]
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"spacing": "9M"}))
    assert [ob[module.TAG_KEY] for ob in module.volumes(scene, "LOCAL", "DAY")] == [" 1"]
    # With Rendering Layers and Scenario Blend: a mask takes an Add Local volume (never a refitted adaptive one),
    # the adaptive volumes render with the rest, and both scenarios' adaptive volumes go into their collections.
    furniture = bpy.data.collections.new("Furniture")
    scene.collection.children.link(furniture)
    table = scene.objects["Table"]
    furniture.objects.link(table)
    scene.collection.objects.unlink(table)
    message = applying.apply_recipe(recipe, scene, [], recipe.resolve({**params, "rendering_layers": "Furniture"}))
    assert "Rendering Layers: 'Furniture'" in message
    rest = [c for c in bpy.data.collections if c.name.endswith("[Default]")][0]
    assert all(rest in ob.users_collection for ob in scene.objects if module.ADAPTIVE_KEY in ob)
    applying.apply_recipe(recipe, scene, [], recipe.resolve({**params, "blend": 0.5}))
    for ob in module.volumes(scene):
        assert [c.get(module.SCENARIO_KEY) for c in ob.users_collection] == [ob[module.SCENARIO_KEY]], ob.name


def test_a_small_pool_drops_the_finest_level_or_refuses_and_nothing_changes(yard, applying, module, registry):
    scene, recipe = yard
    params = recipe.resolve({"spacing": "27M", "local_spacing": "1M", "adaptive": True})
    applying.apply_recipe(recipe, scene, [], params)
    full = sorted({ob[module.ADAPTIVE_KEY] for ob in scene.objects if module.ADAPTIVE_KEY in ob})
    assert full == [1.0, 3.0, 9.0]
    need = sum(module.bricks((ob.data.resolution_x, ob.data.resolution_y, ob.data.resolution_z))
               for ob in module.volumes(scene, scenario="DAY"))
    print(f"27 m -> 1 m: {need} bricks of {module.pool_bricks(scene)}")
    real = module.pool_bricks
    try:
        module.pool_bricks = lambda scene: need - 1  # one brick short: the 1 m level goes, with a message
        message = applying.apply_recipe(recipe, scene, [], params)
        assert "the 1 m level dropped" in message
        assert sorted({ob[module.ADAPTIVE_KEY] for ob in scene.objects if module.ADAPTIVE_KEY in ob}) == [3.0, 9.0]
        module.pool_bricks = lambda scene: 1  # not even the first level: refused before anything changes
        before = fingerprint.take()
        with pytest.raises(registry.RecipeError, match="not even the 9 m level fits"):
            applying.apply_recipe(recipe, scene, [], params)
        assert not fingerprint.diff(before, fingerprint.take())
    finally:
        module.pool_bricks = real
    before = fingerprint.take()
    with pytest.raises(registry.ParamError, match="Local Spacing .* must be finer"):
        applying.apply_recipe(recipe, scene, [], recipe.resolve({"spacing": "1M", "adaptive": True,
                                                                 "recalculate": True}))
    assert not fingerprint.diff(before, fingerprint.take())


def test_hostile_values_of_adaptive_come_from_the_registry(registry):
    cases = [c for c in hostile_cases.cases(registry) if c.recipe == "probe_volume" and c.param == "adaptive"]
    assert {c.cls for c in cases} >= {"nan", "wrong type", "empty"}
    assert registry.get("probe_volume").param("adaptive").default is False


def test_adaptive_beats_a_regular_grid_of_as_many_probes_against_cycles(yard, applying, module):
    scene, recipe = yard
    reference = helpers.render(scene, "cycles", samples=64, name="adaptive_cycles")[..., :3]
    params = recipe.resolve({"spacing": "9M", "local_spacing": "1M", "adaptive": True, "samples": 16,
                             "normal_bias": 0.6, "view_bias": 0.5})  # the demo's biases

    def bake_day():
        for ob in module.volumes(scene, scenario="DAY"):
            module._bake_one(ob)

    applying.apply_recipe(recipe, scene, [], params)
    shown = module.volumes(scene, scenario="DAY")
    count = sum(ob.data.resolution_x * ob.data.resolution_y * ob.data.resolution_z for ob in shown)
    bake_day()
    adaptive = helpers.render(scene, "eevee", samples=2, name="adaptive_eevee")[..., :3]
    # A regular grid: the global volume alone, fitted to the same bounds as the recipe fits it, at the spacing
    # (any, not only APV's) whose probe count comes closest to the adaptive set's.
    applying.apply_recipe(recipe, scene, [], recipe.resolve({**params, "adaptive": False}))
    bounds = module.scene_bounds(scene, scene.objects)
    spacing = min(np.arange(0.5, 9.0, 0.01), key=lambda s: abs(math.prod(module.fit(*bounds, s)[2]) - count))
    centre, half, grid = module.fit(*bounds, spacing)
    day = module.volumes(scene, "GLOBAL", "DAY")[0]
    day.location, day.scale = centre, half
    day.data.resolution_x, day.data.resolution_y, day.data.resolution_z = grid
    bake_day()
    regular = helpers.render(scene, "eevee", samples=2, name="regular_eevee")[..., :3]
    errors = [np.abs(image - reference).mean() for image in (adaptive, regular)]
    print(f"GI error against Cycles: adaptive {errors[0]:.4f} ({count} probes in {len(shown)} volumes), regular "
          f"grid {errors[1]:.4f} ({math.prod(grid)} probes, {' x '.join(map(str, grid))} at {spacing:.2f} m)")
    assert abs(math.prod(grid) - count) < 0.15 * count
    assert errors[0] < 0.8 * errors[1]


def test_box_merge_covers_the_bricks_exactly_then_in_at_most_six_boxes(module):
    mask = np.zeros((6, 5, 4), dtype=bool)
    mask[:, 0, 0] = mask[0, :, 0] = mask[2:4, 2:4, 1:3] = True  # an L on the floor and a block
    boxes = module.merge_boxes(mask)
    covered = np.zeros_like(mask, dtype=int)
    for lo, hi in boxes:
        covered[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]] += 1
    assert np.array_equal(covered, mask.astype(int)) and len(boxes) == 3  # exact, disjoint
    scattered = np.zeros((20, 20, 20), dtype=bool)
    scattered[::3, ::3, ::3] = True  # 343 single bricks
    boxes = module.merge_boxes(scattered)
    assert len(boxes) <= module.ADAPTIVE_MAX_BOXES
    for cell in np.argwhere(scattered):
        assert any(all(l <= c < h for c, l, h in zip(cell, lo, hi)) for lo, hi in boxes)
    # A level whose bricks span too big a grid is not looked into: the levels above it stay.
    points, areas = np.array([[0.5, 0.5, 0.5], [30.5, 30.5, 30.5]]), np.array([500.0, 500.0])  # two far corners
    levels, short = module.adaptive_levels(points, areas, (0, 0, 0), 9.0, (4, 4, 4), 1.0, most_cells=64)
    assert [s for s, _ in levels] == [3.0] and short == 1.0  # the 3 m bricks' box spans 12³ cells at 1 m
    levels, short = module.adaptive_levels(points, areas, (0, 0, 0), 9.0, (4, 4, 4), 1.0)
    assert [s for s, _ in levels] == [3.0, 1.0] and short is None
    # the 3 m bricks holding the surfaces, which get the 1 m probes
    assert sorted(tuple(lo) + tuple(hi) for lo, hi in levels[1][1]) == [(0, 0, 0, 3, 3, 3), (30, 30, 30, 33, 33, 33)]
