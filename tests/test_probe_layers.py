"""Probe volumes, Rendering Layers: a mask with no local volume gets one, and Clear removes the view layers and
collections they added; masks the recipe cannot use are refused before any change (docs/recipes.md,
probe_volume). The e-book's leak case in the demo room, measured against Cycles, is in tests/test_probe_volume.py,
which bakes that room once for all its measurements."""

import importlib

import bpy
import pytest

import helpers

@pytest.fixture
def module(urp):
    return importlib.import_module(f"{urp.__name__}.addon.impl.probe_volume")


@pytest.fixture
def masks(fresh, applying, registry):
    """A floor, a collection "Rendering Layers" holding the collections Mask 0 and Mask 1 (a box each, 3 m apart),
    the global volume applied at 9 m."""
    scene = fresh
    recipe = registry.get("probe_volume")
    helpers.mesh_object(scene, "Floor", "plane", size=20.0)
    parent = bpy.data.collections.new("Rendering Layers")
    scene.collection.children.link(parent)
    for i in range(2):
        child = bpy.data.collections.new(f"Mask {i}")
        parent.children.link(child)
        child.objects.link(helpers.mesh_object(scene, f"Box {i}", "cube", size=1.0, location=(i * 6.0, 0, 0.5)))
        scene.collection.objects.unlink(child.objects[0])
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"spacing": "9M"}))
    return scene, recipe, parent


def test_a_mask_without_a_local_volume_gets_one(masks, applying, module):
    scene, recipe, parent = masks
    message = applying.apply_recipe(recipe, scene, [], recipe.resolve({"spacing": "9M",
                                                                        "rendering_layers": parent.name}))
    assert "2 local volume(s) added around them" in message
    assert len(module.volumes(scene, "LOCAL")) == 4  # one per mask and scenario
    for i in range(2):
        coll = bpy.data.collections[f"Mask {i}"]
        own = [c for c in module._volume_collections(scene) if c.get(module.MASK_KEY) == coll]
        assert len(own) == 1 and len(own[0].objects) == 2  # its Day and Night volumes
    assert len(scene.view_layers) == 3
    assert bpy.ops.urp.clear(recipe="probe_volume") == {"FINISHED"}
    assert len(scene.view_layers) == 1 and not module._volume_collections(scene)


@pytest.mark.parametrize("case, match", [
    ("five masks", "at most 4 masks"),
    ("with blend", "not with Scenario Blend"),
    ("a holdout already", "is a Holdout in a view layer already"),
    ("excluded", "does not render"),
])
def test_masks_the_recipe_cannot_use_are_refused_before_any_change(masks, applying, registry, module, case, match):
    scene, recipe, parent = masks
    values = {"spacing": "9M", "rendering_layers": parent.name}
    if case == "five masks":
        for i in range(2, 5):
            parent.children.link(bpy.data.collections.new(f"Mask {i}"))
    elif case == "with blend":
        values["blend"] = 0.5
    elif case == "a holdout already":
        module._layer_collections(scene.view_layers[0], bpy.data.collections["Mask 1"])[0].holdout = True
    else:
        module._layer_collections(scene.view_layers[0], parent)[0].exclude = True
    names, layers = sorted(ob.name for ob in scene.objects), [v.name for v in scene.view_layers]
    collections = sorted(c.name for c in bpy.data.collections)
    with pytest.raises(registry.ParamError, match=match):
        applying.apply_recipe(recipe, scene, [], recipe.resolve(values))
    assert sorted(ob.name for ob in scene.objects) == names and [v.name for v in scene.view_layers] == layers
    assert sorted(c.name for c in bpy.data.collections) == collections
