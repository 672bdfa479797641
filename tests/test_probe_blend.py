"""Probe volumes, scenario blending: Scenario Blend 0.5 renders between the renders at 0 and 1, block by block;
0 adds nothing (the render is the scenario's, byte for byte); Clear removes the view layer, the compositor nodes
and the scenario collections it added; a Blend Target equal to Scenario is refused before any change. EEVEE only:
the blend is of EEVEE's baked volumes (docs/recipes.md, probe_volume)."""

import importlib
import math

import bpy
import numpy as np
import pytest

import helpers


# The volumes at 9 m, each scenario's sky baked into its probes (Sky Occlusion off: with it on, EEVEE lights with
# the world of the render, the same in both layers, and the scenarios' probes differ by their lights alone).
BASE = {"spacing": "9M", "sky_occlusion": False}

@pytest.fixture
def module(urp):
    return importlib.import_module(f"{urp.__name__}.addon.impl.probe_volume")


@pytest.fixture
def corridor(fresh, applying, registry, module):
    """A floor and a wall lit by a sun past the wall's top (the Day scenario's light); Night has a red sky. Both
    scenarios baked at 9 m: behind the wall the floor is lit by the probes, so the scenarios differ there."""
    scene = fresh
    helpers.mesh_object(scene, "Floor", "plane", size=1.0, color=(0.8, 0.8, 0.8)).scale = (27.0, 6.0, 1.0)
    wall = helpers.mesh_object(scene, "Wall", "cube", size=1.0, location=(0, 1.5, 1.5), color=(0.9, 0.3, 0.2))
    wall.scale = (27.0, 0.3, 3.0)
    sun = helpers.sun(scene, (math.radians(-50), 0, 0), strength=4.0)
    world = helpers.compat.new_world("Sky")
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.3, 0.4, 0.6, 1.0)
    scene.world = world
    night = helpers.compat.new_world("Red Sky")
    night.node_tree.nodes["Background"].inputs["Color"].default_value = (2.0, 0.2, 0.1, 1.0)
    scene[module.WORLD_KEY + "DAY"], scene[module.WORLD_KEY + "NIGHT"] = world.name, night.name
    sun[module.SCENARIO_KEY] = "DAY"
    cam = helpers.ortho_camera(scene, (0, -8, 6), (math.radians(55), 0, 0), 12.0)
    cam.data.type, cam.data.lens = "PERSP", 30.0
    helpers.setup(scene, 48, 27)
    scene.render.film_transparent = False
    recipe = registry.get("probe_volume")
    params = recipe.resolve({**BASE, "samples": 32})
    applying.apply_recipe(recipe, scene, [], params)
    applying.run_bake(recipe, scene, params, report=lambda line: None)
    return scene, recipe


def blocks(image, size=9):
    h, w = image.shape[:2]
    return image[:h // size * size, :w // size * size, :3].reshape(h // size, size, w // size, size, 3).mean(axis=(1, 3))


def ours(module, scene):
    mix, shown = module._blend_nodes(scene)
    return (module._blend_layer(scene), mix, shown, list(module._scenario_collections(scene).values()))


def test_blend_half_lies_between_the_scenarios_zero_is_the_scenario_and_clear_removes_it(corridor, applying,
                                                                                          module):
    scene, recipe = corridor
    day = helpers.render(scene, "eevee", samples=1, name="probe_blend_day")
    layers, names = len(scene.view_layers), sorted(c.name for c in bpy.data.collections)
    images = {}
    for blend in (1.0, 0.5):
        message = applying.apply_recipe(recipe, scene, [], recipe.resolve({**BASE, "blend": blend}))
        assert f"blended {blend:.2f} towards Night" in message
        images[blend] = helpers.render(scene, "eevee", samples=1, name=f"probe_blend_{blend}")
    layer, mix, shown, collections = ours(module, scene)
    assert layer is not None and mix is not None and shown is not None and len(collections) == 2
    # The view layer of the main render sees the nearer scenario's volumes only (the viewport shows it).
    main = scene.view_layers[0]
    assert [c[module.SCENARIO_KEY] for c in collections if not module._layer_collection(main, c).exclude] == ["DAY"]
    a, b, half = blocks(day), blocks(images[1.0]), blocks(images[0.5])
    apart, off = np.abs(a - b).max(), np.abs(half - (a + b) / 2).max()
    print(f"scenario blend: blocks of Day and Night probes up to {apart:.4f} apart, at 0.5 up to {off:.4f} off "
          f"their mean")
    assert apart > 0.05  # the probes' scenarios differ: the test sees a blend
    assert off < 0.02
    assert (np.minimum(a, b) - 0.02 <= half).all() and (half <= np.maximum(a, b) + 0.02).all()
    # 0: nothing of the blend is left, the render is the scenario's.
    applying.apply_recipe(recipe, scene, [], recipe.resolve({**BASE, "blend": 0.0}))
    assert ours(module, scene)[0] is None and not any(ours(module, scene)[1:3]) and not ours(module, scene)[3]
    assert len(scene.view_layers) == layers and sorted(c.name for c in bpy.data.collections) == names
    assert np.array_equal(helpers.render(scene, "eevee", samples=1, name="probe_blend_zero"), day)
    # Clear removes what the blend added (and the bakes, as it always does).
    applying.apply_recipe(recipe, scene, [], recipe.resolve({**BASE, "blend": 0.3}))
    assert bpy.ops.urp.clear(recipe="probe_volume") == {"FINISHED"}
    assert ours(module, scene)[0] is None and not any(ours(module, scene)[1:3]) and not ours(module, scene)[3]
    assert len(scene.view_layers) == layers and sorted(c.name for c in bpy.data.collections) == names
    assert all(scene.collection in ob.users_collection for ob in module.volumes(scene))


def test_blend_towards_the_scenario_itself_is_refused_before_any_change(corridor, applying, registry, module):
    scene, recipe = corridor
    names = sorted(ob.name for ob in scene.objects)
    layers = [layer.name for layer in scene.view_layers]
    with pytest.raises(registry.ParamError, match="Blend Target"):
        applying.apply_recipe(recipe, scene, [], recipe.resolve({**BASE, "blend": 0.5, "blend_to": "DAY"}))
    assert sorted(ob.name for ob in scene.objects) == names and [v.name for v in scene.view_layers] == layers
    assert helpers.compat.compositor_tree(scene) is None and not module._scenario_collections(scene)
