"""Probe volumes, fast: the global volume's 81 m spacing covers the bounds, and the debug views: Probes turns on
EEVEE's own probe display and renders an emissive sphere at each probe's projected position, coloured by validity;
Probe Sampling weights the probes around the 3D cursor; None and Clear remove them. (Scenario blending:
tests/test_probe_blend.py.)"""

import importlib
import math

import bpy
import numpy as np
import pytest
from bpy_extras.object_utils import world_to_camera_view

import helpers


@pytest.fixture
def module(urp):
    return importlib.import_module(f"{urp.__name__}.addon.impl.probe_volume")


def test_fit_at_81_m_covers_the_bounds(module, registry):
    spacing = registry.get("probe_volume").param("spacing")
    assert "81M" in [c[0] for c in spacing.choices]
    assert "81M" not in [c[0] for c in registry.get("probe_volume").param("local_spacing").choices]
    low, high = (-41.0, -16.4, 0.0), (41.3, 16.4, 60.6)  # about the sample project's global volume (82 x 33 x 61 m)
    centre, half, probes = module.fit(low, high, 81.0)
    assert probes == [3, 2, 2]
    for c, h, n, lo, hi in zip(centre, half, probes, low, high):
        first, last = c - h + h / n, c + h - h / n  # the outermost probe centres, 81 m apart
        assert last - first == pytest.approx(81.0 * (n - 1))
        assert first <= lo + 1e-9 and last >= hi - 1e-9


@pytest.fixture
def yard(fresh, registry):
    """A 20 m grey floor with a block on it (probes at x, y = -9, 0, 9 and z = -2.5, 6.5), seen from above by an orthographic camera: 32 x 32 px, 1 px = 1 m."""
    scene = fresh
    helpers.mesh_object(scene, "Floor", "plane", size=1.0, color=(0.3, 0.3, 0.3)).scale = (18.0, 18.0, 1.0)
    helpers.mesh_object(scene, "Block", "cube", size=1.0, location=(0, 0, 2.0), color=(0.3, 0.3, 0.3)).scale = (
        4.0, 4.0, 4.0)
    helpers.sun(scene, (math.radians(20), 0, 0), strength=1.0)
    helpers.ortho_camera(scene, (0, 0, 40), (0, 0, 0), 32.0)
    helpers.setup(scene, 32, 32)
    return scene, registry.get("probe_volume")


def test_debug_probes_shows_blender_display_and_renders_spheres_at_the_probes(yard, applying, module):
    scene, recipe = yard
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"spacing": "9M"}))
    plain = helpers.render(scene, "eevee", samples=1, name="probe_debug_none")[..., :3]
    message = applying.apply_recipe(recipe, scene, [], recipe.resolve({"spacing": "9M", "debug": "PROBES"}))
    day = module.volumes(scene, "GLOBAL", "DAY")[0]
    assert day.data.use_data_display and not module.volumes(scene, "GLOBAL", "NIGHT")[0].data.use_data_display
    n = day.data.resolution_x * day.data.resolution_y * day.data.resolution_z
    assert (day.data.resolution_x, day.data.resolution_y, day.data.resolution_z) == (3, 3, 2) and f"{n} probes shown" in message
    shown = helpers.render(scene, "eevee", samples=1, name="probe_debug_probes")[..., :3]
    # The top layer of probes, above everything: each one's pixel, projected by the camera, is a sphere's colour.
    top = [p for p in module.probe_positions(day) if p.z > 4.5]
    assert len(top) == 9
    brighter, elsewhere = [], np.ones((32, 32), bool)
    for p in top:
        uv = world_to_camera_view(scene, scene.camera, p)
        x, y = int(uv.x * 32), int((1 - uv.y) * 32)  # rows top first
        brighter.append((shown[y, x] - plain[y, x]).max())
        elsewhere[max(0, y - 2):y + 3, max(0, x - 2):x + 3] = False
        assert shown[y, x, 1] > shown[y, x, 0]  # green: nothing around the top probes is a back face
    off = np.abs(shown - plain).max(axis=2)[elsewhere]
    print(f"debug spheres: least change at a probe {min(brighter):.3f}, most change away from them {off.max():.3f}")
    assert min(brighter) > 0.2 and off.max() < 0.05
    # The probe under the floor's middle sees the floor's underside (a back face) in part of its upper half.
    below = [p for p in module.probe_positions(day) if abs(p.x) < 1 and abs(p.y) < 1 and p.z < 0]
    assert len(below) == 1 and 0.5 <= module.validity(module.scene_tree(scene), below[0], module._directions()) < 0.75
    # None removes the spheres, their collection and the display.
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"spacing": "9M", "debug": "NONE"}))
    assert not module.debug_objects(scene) and not day.data.use_data_display
    assert not [c for c in bpy.data.collections if c.get(module.DEBUG_KEY)]
    assert np.array_equal(helpers.render(scene, "eevee", samples=1, name="probe_debug_off")[..., :3], plain)
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"spacing": "9M", "debug": "PROBES"}))
    assert bpy.ops.urp.clear(recipe="probe_volume") == {"FINISHED"}
    assert not module.debug_objects(scene) and not day.data.use_data_display


def test_debug_sampling_weights_the_eight_probes_around_the_cursor(yard, applying, module):
    scene, recipe = yard
    scene.cursor.location = (1.0, -2.0, 3.0)
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"spacing": "9M", "debug": "SAMPLING"}))
    day = module.volumes(scene, "GLOBAL", "DAY")[0]
    weights = module.sampling_weights(day, scene.cursor.location)
    assert sum(weights) == pytest.approx(1.0) and sum(w > 0 for w in weights) == 8
    # The weighted mean of the probes' positions is the cursor: the trilinear weights.
    positions = module.probe_positions(day)
    mean = sum((p * w for p, w in zip(positions, weights)), start=positions[0] * 0)
    assert tuple(mean) == pytest.approx((1.0, -2.0, 3.0), abs=1e-6)
    mesh = module.debug_objects(scene)[0].data
    colours = np.empty(len(mesh.vertices) * 4, np.float32)
    mesh.attributes[module.DEBUG_KEY].data.foreach_get("color", colours)
    lit = colours.reshape(-1, 4)[:, 0] > 0
    assert lit.sum() == 8 * len(mesh.vertices) // len(positions)  # the 8 probes' spheres, each the same size


def test_too_many_probes_to_show_is_refused_before_any_change(yard, applying, registry, module):
    scene, recipe = yard
    scene.objects["Floor"].scale = (80.0, 80.0, 1.0)  # 81 x 81 x 5 probes at 1 m
    names = sorted(ob.name for ob in scene.objects)
    with pytest.raises(registry.RecipeError, match="too many to show"):
        applying.apply_recipe(recipe, scene, [], recipe.resolve({"spacing": "1M", "debug": "PROBES"}))
    assert sorted(ob.name for ob in scene.objects) == names and not bpy.data.lightprobes


def test_sky_occlusion_follows_a_changed_sky_with_no_new_bake(fresh, applying, registry):
    """Sky Occlusion (EEVEE: Capture World off) bakes what of the sky each probe sees and lights with the world as
    it is: a floor under a roof, its sky turned from blue to red after the bake, renders as a new bake does. (With
    Capture World on, the old mapping, the old sky's light stayed in the probes: 0.19 mean off a new bake,
    docs/performance.md, Accuracy.)"""
    scene = fresh
    helpers.mesh_object(scene, "Floor", "cube", size=1.0, location=(0, 0, -0.1)).scale = (12.0, 12.0, 0.2)
    helpers.mesh_object(scene, "Roof", "cube", size=1.0, location=(0, 0, 3.1)).scale = (12.0, 12.0, 0.2)
    helpers.mesh_object(scene, "Wall", "cube", size=1.0, location=(0, 3.0, 1.5)).scale = (12.0, 0.2, 3.0)
    cam = helpers.ortho_camera(scene, (0, -9, 1.5), (math.radians(90), 0, 0), 12.0)
    cam.data.type = "PERSP"
    world = helpers.compat.new_world("Sky")
    sky = world.node_tree.nodes["Background"].inputs["Color"]
    sky.default_value = (0.2, 0.4, 1.0, 1.0)
    scene.world = world
    helpers.setup(scene, 32, 24)
    scene.render.film_transparent = False
    recipe = registry.get("probe_volume")
    params = recipe.resolve({"spacing": "3M", "samples": 16})  # Sky Occlusion on, the default
    applying.apply_recipe(recipe, scene, [], params)
    applying.run_bake(recipe, scene, params, report=lambda line: None)
    blue = helpers.render(scene, "eevee", samples=1, name="probe_sky_blue")[..., :3]
    sky.default_value = (1.0, 0.2, 0.1, 1.0)
    changed = helpers.render(scene, "eevee", samples=1, name="probe_sky_red")[..., :3]
    applying.run_bake(recipe, scene, params, report=lambda line: None)
    rebaked = helpers.render(scene, "eevee", samples=1, name="probe_sky_rebaked")[..., :3]
    print(f"\nsky occlusion: the changed sky against a new bake, max {np.abs(changed - rebaked).max():.6f} (the "
          f"two skies' renders {np.abs(blue - rebaked).mean():.4f} apart)")
    assert np.abs(blue - rebaked).mean() > 0.1  # the sky lights the floor
    assert np.abs(changed - rebaked).max() < 1e-4
