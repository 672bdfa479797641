"""Probe volumes: the fit follows the APV spacing and covers the bounds; a bake changes the EEVEE render of the
indirectly lit room, survives save and reload exactly, and clearing restores the unbaked image; the baked
room is closer to Cycles than the unbaked one; switching scenario changes the render and switching back
restores it."""

import importlib
import math

import bpy
import numpy as np
import pytest

import helpers


@pytest.fixture
def module(urp):
    return importlib.import_module(f"{urp.__name__}.addon.impl.probe_volume")


def test_fit_follows_the_spacing_and_covers_the_box(module):
    centre, half, probes = module.fit((0, 0, 0), (27, 27, 27), 9.0)
    assert probes == [4, 4, 4]  # a 27 m box at 9 m: spacing x (n - 1) = 27 covers it
    assert centre == [13.5] * 3 and half == [18.0] * 3  # probes at cell centres: 13.5 -/+ (18 - 4.5)
    centre, half, probes = module.fit((-1, 0, 0), (11.5, 3, 1), 3.0)
    assert probes == [6, 2, 2]
    for c, h, n, lo, hi in zip(centre, half, probes, (-1, 0, 0), (11.5, 3, 1)):
        first, last = c - h + h / n, c + h - h / n  # the outermost probe centres
        assert first <= lo + 1e-9 and last >= hi - 1e-9


def test_fit_walls_puts_probes_on_both_walls_and_a_layer_beyond(module):
    centre, half, probes = module.fit_walls((-4.1, -4.1, -0.1), (4.1, 4.1, 3.1), 1.0)
    assert probes == [12, 12, 7]  # 10 x 10 x 5 from wall to wall (8.2 m at most 1 m apart), one more each side
    for c, h, n, lo, hi in zip(centre, half, probes, (-4.1, -4.1, -0.1), (4.1, 4.1, 3.1)):
        step = 2 * h / n
        centres = [c - h + step * (i + 0.5) for i in range(n)]
        assert centres[1] == pytest.approx(lo) and centres[-2] == pytest.approx(hi)  # probes in the walls
        assert step <= 1.0 + 1e-9
        assert min(lo - (c - h), (c + h) - hi) >= 1.25 * step  # EEVEE blends volumes within 1.25 probes of a side


def room(scene, thickness=0.2, opening=True):
    """A closed room 8 x 8 x 3 m inside, its walls ``thickness`` thick, a 2 m opening in its south wall."""
    t = thickness
    boxes = [("Floor", (0, 0, -t / 2), (8, 8, t)), ("Ceiling", (0, 0, 3 + t / 2), (8, 8, t)),
             ("North", (0, 4 + t / 2, 1.5), (8 + 2 * t, t, 3 + 2 * t)), ("West", (-4 - t / 2, 0, 1.5), (t, 8, 3 + 2 * t)),
             ("East", (4 + t / 2, 0, 1.5), (t, 8, 3 + 2 * t))]
    boxes += ([("South West", (-2.5, -4 - t / 2, 1.5), (3 + 2 * t, t, 3 + 2 * t)),
               ("South East", (2.5, -4 - t / 2, 1.5), (3 + 2 * t, t, 3 + 2 * t))] if opening else
              [("South", (0, -4 - t / 2, 1.5), (8 + 2 * t, t, 3 + 2 * t))])
    made = []
    for name, location, size in boxes:
        ob = helpers.mesh_object(scene, name, "cube", size=1.0, location=location)
        ob.scale = size
        made.append(ob)
    table = helpers.mesh_object(scene, "Table", "cube", size=1.0, location=(-1.8, 1.8, 0.4))
    table.scale = (1.6, 1.0, 0.8)
    return made + [table]


def test_walls_finds_the_middle_of_each_wall_past_an_opening_and_a_table(fresh, module):
    objects = room(fresh, thickness=0.4)
    bpy.context.view_layer.update()
    low, high, sides = module.walls(objects, *module.scene_bounds(fresh, objects))
    assert sides == 6
    assert low == pytest.approx([-4.2, -4.2, -0.2], abs=1e-4) and high == pytest.approx([4.2, 4.2, 3.2], abs=1e-4)


def test_walls_of_a_solid_or_an_open_side_keep_the_bounds(fresh, module):
    cube = helpers.mesh_object(fresh, "Block", "cube", size=2.0)
    bpy.context.view_layer.update()
    bounds = module.scene_bounds(fresh, [cube])
    low, high, sides = module.walls([cube], *bounds)  # rays from its middle start inside the solid
    assert sides == 0 and (low, high) == (bounds[0], bounds[1])
    floor = room(fresh)[0]  # a floor alone encloses nothing: no side has a wall on both ends
    bounds = module.scene_bounds(fresh, [floor])
    assert module.walls([floor], *bounds)[2] == 0


@pytest.fixture
def corridor(fresh, applying, registry):
    """A floor and a wall 27 m long, lit by a sun past the wall's top: the floor behind it is lit indirectly."""
    scene = fresh
    helpers.mesh_object(scene, "Floor", "plane", size=1.0, color=(0.8, 0.8, 0.8)).scale = (27.0, 6.0, 1.0)
    wall = helpers.mesh_object(scene, "Wall", "cube", size=1.0, location=(0, 1.5, 1.5), color=(0.9, 0.3, 0.2))
    wall.scale = (27.0, 0.3, 3.0)
    helpers.sun(scene, (math.radians(-50), 0, 0), strength=4.0)
    world = helpers.compat.new_world("Sky")
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.3, 0.4, 0.6, 1.0)
    scene.world = world
    cam = helpers.ortho_camera(scene, (0, -8, 6), (math.radians(55), 0, 0), 12.0)
    cam.data.type, cam.data.lens = "PERSP", 30.0
    helpers.setup(scene, 64, 36)
    scene.render.film_transparent = False
    recipe = registry.get("probe_volume")
    return scene, recipe


def test_applied_volume_covers_the_scene_at_the_spacing(corridor, applying, module):
    scene, recipe = corridor
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"spacing": "9M"}))
    vols = module.volumes(scene, "GLOBAL")
    assert sorted(ob[module.SCENARIO_KEY] for ob in vols) == ["DAY", "NIGHT"]
    day = module.volumes(scene, "GLOBAL", "DAY")[0]
    assert (day.data.resolution_x, day.data.resolution_y, day.data.resolution_z) == (4, 2, 2)
    assert tuple(day.scale) == pytest.approx((18.0, 9.0, 9.0))  # 27 m at 9 m: 4 probes spanning 27 m
    assert day.data.validity_threshold == pytest.approx(0.75)
    assert not day.hide_render and module.volumes(scene, "GLOBAL", "NIGHT")[0].hide_render


def test_bake_changes_the_render_survives_reload_and_clears(corridor, applying, module, tmp_path):
    scene, recipe = corridor
    params = recipe.resolve({"spacing": "3M", "samples": 16})
    applying.apply_recipe(recipe, scene, [], params)
    unbaked = helpers.render(scene, "eevee", samples=1, name="probe_unbaked")
    lines = []
    applying.run_bake(recipe, scene, params, report=lines.append)
    assert lines[-1].startswith("[2/2]")  # one step per scenario's volume
    baked = helpers.render(scene, "eevee", samples=1, name="probe_baked")
    change = np.abs(baked - unbaked)[..., :3].mean()
    print(f"mean change from the bake {change:.4f}")
    assert change > 0.005
    path = str(tmp_path / "probes.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    scene = bpy.context.scene
    assert np.array_equal(helpers.render(scene, "eevee", samples=1, name="probe_reloaded"), baked)
    assert bpy.ops.urp.clear(recipe="probe_volume") == {"FINISHED"}
    assert np.array_equal(helpers.render(scene, "eevee", samples=1, name="probe_cleared"), unbaked)


def test_cancelled_bake_keeps_the_previous_one(corridor, applying, module):
    scene, recipe = corridor
    params = recipe.resolve({"spacing": "9M", "samples": 32})
    applying.apply_recipe(recipe, scene, [], params)
    applying.run_bake(recipe, scene, params, report=lambda line: None)
    before = helpers.render(scene, "eevee", samples=1, name="probe_before")
    names = sorted(ob.name for ob in scene.objects)
    steps = recipe.hooks.bake(scene, recipe.resolve({"spacing": "9M", "samples": 32, "sky_occlusion": False}))
    next(steps)  # one volume rebaked (into a copy) ...
    steps.close()  # ... then Esc
    assert sorted(ob.name for ob in scene.objects) == names
    assert np.array_equal(helpers.render(scene, "eevee", samples=1, name="probe_after"), before)


# EEVEE's samples of the room's renders: they cost seconds each on llvmpipe, and the GI errors below move by under
# 0.002 between 1 and 8 samples (docs/performance.md, Accuracy; at 1: 0.0331 for the fix, 0.0294 with Rendering
# Layers, 0.0437 for the 8 light probes; at 2: 0.0315, 0.0280, 0.0417).
ROOM_SAMPLES = 1


@pytest.fixture(scope="module")
def demo_room(urp, registry, applying):
    """The demo room, baked, with a Cycles reference of the same view."""
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    recipe = registry.get("probe_volume")
    applying.build_demo(recipe, scene, recipe.resolve({}))
    helpers.setup(scene, 96, 54)
    scene.render.film_transparent = False
    scene.view_settings.view_transform = "Standard"
    reference = helpers.render(scene, "cycles", samples=64, name="probe_room_cycles")[..., :3]
    return scene, recipe, reference


def test_baked_room_is_closer_to_cycles_the_local_volume_fixes_leaks_and_scenarios_switch(demo_room, module, applying):
    scene, recipe, reference = demo_room
    module.set_scenario(scene, "DAY")
    fixed = helpers.render(scene, "eevee", samples=ROOM_SAMPLES, name="probe_room_fixed")[..., :3]
    local = module.volumes(scene, "LOCAL", "DAY")
    for ob in local:
        ob.hide_render = True  # the global 3 m volume alone: its probes outside the walls leak in
    leaking = helpers.render(scene, "eevee", samples=ROOM_SAMPLES, name="probe_room_leaking")[..., :3]
    for ob in module.volumes(scene):
        ob.hide_render = True  # no probes: EEVEE lights the room from the world
    unbaked = helpers.render(scene, "eevee", samples=2, name="probe_room_unbaked")[..., :3]  # far off anyway
    for ob in local:
        ob.hide_render = False  # the local volume alone: the same image, it wins wherever it reaches
    local_only = helpers.render(scene, "eevee", samples=ROOM_SAMPLES, name="probe_room_local")[..., :3]
    for ob in local:
        ob.hide_render = True
    # The e-book's comparison: 8 probes placed by hand at the room's corners instead of the fitted volumes.
    probes = module.light_probes(scene, [ob for ob in scene.objects if ob.type == "MESH" and not ob.animation_data],
                                 recipe.param("samples").default)
    light_probes = helpers.render(scene, "eevee", samples=ROOM_SAMPLES, name="probe_room_light_probes")[..., :3]
    bpy.data.objects.remove(probes)
    module.set_scenario(scene, "DAY")
    errors = [np.abs(image - reference).mean() for image in (unbaked, leaking, fixed, light_probes)]
    print("GI error against Cycles: unbaked {:.4f}, baked {:.4f}, baked with the leak fix {:.4f}, "
          "8 light probes {:.4f}".format(*errors))
    assert errors[2] < errors[1] < errors[0]
    assert errors[2] < 0.8 * errors[3]  # the fitted volumes with the leak fix beat the hand-placed probes
    # The local volume wins wherever it reaches: hiding the global one changes (almost) nothing, while hiding
    # the local one brings the leaks back. (Pixels at the edge of its influence may blend in a trace of the
    # global one, and with Sky Occlusion EEVEE weighs the volumes' baked sky visibility too: a few per cent.)
    without_global, without_local = np.abs(local_only - fixed).mean(), np.abs(leaking - fixed).mean()
    print(f"mean change hiding the global volume {without_global:.5f}, hiding the local one {without_local:.5f}")
    assert without_global < 0.05 * without_local
    baked = fixed
    # Switching as the CLI does (--set scenario=night, and the demo's own biases): applying again, no bake.
    demo = {k: getattr(local[0].data, k) for k in ("normal_bias", "view_bias")}
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"scenario": "NIGHT", **demo}))
    night = helpers.render(scene, "eevee", samples=2, name="probe_room_night")[..., :3]
    print(f"night against day: mean difference {np.abs(night - baked).mean():.4f}")
    assert np.abs(night - baked).mean() > 0.02
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"scenario": "DAY", **demo}))
    assert np.array_equal(helpers.render(scene, "eevee", samples=ROOM_SAMPLES, name="probe_room_day")[..., :3], baked)


def _demo_params(module, scene, recipe, **values):
    local = module.volumes(scene, "LOCAL", "DAY")[0]
    return recipe.resolve({"scenario": "DAY", **{k: getattr(local.data, k) for k in ("normal_bias", "view_bias")},
                           **values})


def test_rendering_layers_light_the_room_from_its_own_probes_no_worse_than_the_local_volume(demo_room, applying,
                                                                                           module):
    """Rendering Layers in the e-book's leak case: the room's objects (and the ball) one mask, lit only by the local
    volume around them, the rest only by the global one: the GI error against Cycles is at most the local-volume
    fix's; applying again without them renders the fix again; Clear removes the view layer, the compositor nodes
    and the collections they added."""
    scene, recipe, reference = demo_room
    room, ball = bpy.data.collections["Room"], scene.objects["Ball"]
    parent = bpy.data.collections.new("Rendering Layers")  # the mask: the Room collection, the ball moved in
    scene.collection.children.link(parent)
    parent.children.link(room)
    scene.collection.children.unlink(room)
    room.objects.link(ball)
    scene.collection.objects.unlink(ball)
    applying.apply_recipe(recipe, scene, [], _demo_params(module, scene, recipe))
    fixed = helpers.render(scene, "eevee", samples=ROOM_SAMPLES, name="probe_layers_fixed")[..., :3]
    layers, collections = len(scene.view_layers), sorted(c.name for c in bpy.data.collections)
    message = applying.apply_recipe(recipe, scene, [], _demo_params(module, scene, recipe,
                                                                    rendering_layers="Rendering Layers"))
    assert "Rendering Layers: 'Room'" in message
    mask = module.ownership.find(scene.view_layers, recipe.id, **{module.ROLE_KEY: module.MASK_LAYER_ROLE})
    assert mask is not None and len(scene.view_layers) == layers + 1
    main = scene.view_layers[0]
    assert all(lc.holdout for lc in module._layer_collections(main, bpy.data.collections["Room"]))
    masked = helpers.render(scene, "eevee", samples=ROOM_SAMPLES, name="probe_layers_masked")[..., :3]
    # The main layer alone: the room's objects are holdouts there, so it is the sky through the opening only.
    fixed_error, masked_error = np.abs(fixed - reference).mean(), np.abs(masked - reference).mean()
    print(f"GI error against Cycles: the local-volume fix {fixed_error:.4f}, with Rendering Layers "
          f"{masked_error:.4f}; mean change {np.abs(masked - fixed).mean():.5f}")
    assert masked_error <= fixed_error + 0.0005
    # Without them again: the fix's render, and nothing of theirs is left.
    applying.apply_recipe(recipe, scene, [], _demo_params(module, scene, recipe))
    assert len(scene.view_layers) == layers and sorted(c.name for c in bpy.data.collections) == collections
    assert not any(lc.holdout for lc in module._layer_collections(main, bpy.data.collections["Room"]))
    assert np.array_equal(helpers.render(scene, "eevee", samples=ROOM_SAMPLES, name="probe_layers_off")[..., :3], fixed)
    applying.apply_recipe(recipe, scene, [], _demo_params(module, scene, recipe, rendering_layers="Rendering Layers"))
    tree = helpers.compat.compositor_tree(scene)
    assert bpy.ops.urp.clear(recipe="probe_volume") == {"FINISHED"}
    assert len(scene.view_layers) == layers and sorted(c.name for c in bpy.data.collections) == collections
    assert not [n for n in tree.nodes if module.ownership.is_ours(n, recipe.id)]
    assert all(scene.collection in ob.users_collection for ob in module.volumes(scene))


def test_lights_follow_their_scenario(corridor, applying, module):
    scene, recipe = corridor
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"spacing": "9M"}))
    sun = scene.objects["Sun"]
    with bpy.context.temp_override(selected_objects=[sun]):
        assert bpy.ops.urp.assign_lighting_scenario(scenario="NIGHT") == {"FINISHED"}
    assert sun.hide_render  # the Day scenario is shown: the sun is now Night's
    assert bpy.ops.urp.set_lighting_scenario(scenario="NIGHT") == {"FINISHED"}
    assert not sun.hide_render and module.volumes(scene, "GLOBAL", "DAY")[0].hide_render
    with bpy.context.temp_override(selected_objects=[sun]):
        assert bpy.ops.urp.assign_lighting_scenario(scenario="ALL") == {"FINISHED"}
    bpy.ops.urp.set_lighting_scenario(scenario="DAY")
    assert not sun.hide_render and module.SCENARIO_KEY not in sun


def test_nothing_to_fit_or_bake_is_refused_and_nothing_changes(fresh, applying, registry, module):
    scene = fresh
    recipe = registry.get("probe_volume")
    helpers.sun(scene, (0, 0, 0))
    names = sorted(ob.name for ob in scene.objects)
    with pytest.raises(registry.RecipeError, match="No mesh in the scene"):
        applying.apply_recipe(recipe, scene, [], recipe.resolve({}))
    with pytest.raises(registry.RecipeError, match="No probe volume to bake"):
        applying.run_bake(recipe, scene, recipe.resolve({}))
    with pytest.raises(registry.RecipeError, match="Select the meshes"):
        module.add_local(scene, list(scene.objects), recipe.resolve({}))
    helpers.mesh_object(scene, "Floor", "plane", size=4.0)
    with bpy.context.temp_override(selected_objects=[]):
        with pytest.raises(registry.RecipeError, match="No mesh selected"):
            applying.apply_recipe(recipe, scene, [], recipe.resolve({"fit": "SELECTION"}))
    assert sorted(ob.name for ob in scene.objects) == sorted(names + ["Floor"]) and not bpy.data.lightprobes
