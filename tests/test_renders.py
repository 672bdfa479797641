""""Does it render?" asked the whole way: the object's own flag, every collection above it, the view layer's
exclusions and whether a layer renders at all (applying.renders), and each place the add-on decides by it: the
main light the toon recipes follow, decal receivers, the stencil's lens and see-through, probe volume bounds."""

import importlib
import math

import bpy
import pytest

import helpers
from conftest import MODULE


def _collection(scene, name, parent=None):
    coll = bpy.data.collections.new(name)
    (parent or scene.collection).children.link(coll)
    return coll


def _move(ob, coll):
    for c in list(ob.users_collection):
        c.objects.unlink(ob)
    coll.objects.link(ob)


def _layer_collection(layer, coll):
    stack = [layer.layer_collection]
    while stack:
        lc = stack.pop()
        if lc.collection == coll:
            return lc
        stack.extend(lc.children)
    raise KeyError(coll.name)


# Each way Blender keeps an object out of the render, applied to the object in collection Inner inside Outer.
def _hide_own_flag(scene, ob, inner, outer):
    ob.hide_render = True


def _hide_collection(scene, ob, inner, outer):
    inner.hide_render = True


def _hide_parent_collection(scene, ob, inner, outer):
    outer.hide_render = True


def _exclude_layer_collection(scene, ob, inner, outer):
    _layer_collection(scene.view_layers[0], outer).exclude = True


def _layer_not_rendered(scene, ob, inner, outer):
    """The only view layer that holds it does not render (Use for Rendering off); another layer does."""
    other = scene.view_layers.new("Other")
    _layer_collection(other, outer).exclude = True
    scene.view_layers[0].use = False


HIDERS = [_hide_own_flag, _hide_collection, _hide_parent_collection, _exclude_layer_collection, _layer_not_rendered]


def _nested(scene, ob):
    outer = _collection(scene, "Outer")
    inner = _collection(scene, "Inner", outer)
    _move(ob, inner)
    return inner, outer


@pytest.mark.parametrize("hide", HIDERS, ids=lambda f: f.__name__.strip("_"))
def test_renders_follows_blender(fresh, applying, hide):
    scene = fresh
    ob = helpers.mesh_object(scene, "Box", "cube")
    inner, outer = _nested(scene, ob)
    assert applying.renders(ob, scene)
    hide(scene, ob, inner, outer)
    assert not applying.renders(ob, scene)
    assert applying.rendered([ob], scene) == []


def test_an_object_in_a_second_collection_that_renders_still_renders(fresh, applying):
    scene = fresh
    ob = helpers.mesh_object(scene, "Box", "cube")
    inner, outer = _nested(scene, ob)
    outer.hide_render = True
    _collection(scene, "Shown").objects.link(ob)
    assert applying.renders(ob, scene)


def _lit_side(px):
    """-1 when the brightest pixels are on the image's left half, +1 when on the right."""
    bright = (px[..., 0] > 0.9) & (px[..., 3] > 0.999)
    cols = bright.nonzero()[1]
    return int(math.copysign(1, cols.mean() - px.shape[1] / 2))


@pytest.mark.parametrize("hide", [_hide_collection, _hide_parent_collection, _exclude_layer_collection],
                         ids=lambda f: f.__name__.strip("_"))
def test_toon_follows_the_strongest_sun_that_renders(fresh, registry, hide):
    """A stronger sun kept out of the render by its collection or the view layer is not the main light: the bands
    follow the weaker sun that renders (from +x, the image's right), as the rendered image is lit."""
    scene = fresh
    sphere = helpers.side_lit_sphere(scene, size=48)
    strong = helpers.sun(scene, (0.0, math.radians(-90), 0.0), strength=5.0)  # from -x, the image's left
    inner, outer = _nested(scene, strong)
    hide(scene, strong, inner, outer)
    recipe = registry.get("toon_simple")
    recipe.hooks.apply(scene, [sphere], recipe.resolve())
    assert _lit_side(helpers.render(scene, "cycles", samples=2, name=f"main_light_{hide.__name__}")) == 1


def test_decal_receivers_are_the_meshes_that_render(fresh, urp):
    decal = importlib.import_module(f"{MODULE}.addon.impl.decal")
    scene = fresh
    shown = helpers.mesh_object(scene, "Shown", "cube", location=(-0.6, 0, 0), size=1.0, color=(1, 1, 1))
    hidden = helpers.mesh_object(scene, "Hidden", "cube", location=(0.6, 0, 0), size=1.0, color=(1, 1, 1))
    inner, outer = _nested(scene, hidden)
    _exclude_layer_collection(scene, hidden, inner, outer)
    projector = decal.place_decal(scene, (0, 0, 0.5), (0, 0, 1), {"width": 3.0, "height": 3.0}, roll=0.0)
    assert list(projector["urp_receivers"]) == [shown.data.materials[0].name]
    assert not any("urp_decal" in n for n in hidden.data.materials[0].node_tree.nodes)


def _stencil_scene(scene):
    desk = _collection(scene, "Desk")
    box = helpers.mesh_object(scene, "Box", "cube")
    _move(box, desk)
    lens = helpers.mesh_object(scene, "Lens", "plane", location=(0, -2, 0))
    return lens, desk


@pytest.mark.parametrize("case, message", [
    ("lens", "Lens: 'Lens' is Disabled in Renders"),
    ("see_through", "See-Through: the collection 'Desk' does not render"),
    ("see_through_parent", "See-Through: the collection 'Desk' does not render"),
])
def test_stencil_refuses_a_lens_or_see_through_that_does_not_render(fresh, registry, applying, case, message):
    scene = fresh
    lens, desk = _stencil_scene(scene)
    if case == "lens":
        lens.hide_render = True
    elif case == "see_through":
        _layer_collection(scene.view_layers[0], desk).exclude = True
    else:
        room = _collection(scene, "Room")
        scene.collection.children.unlink(desk)
        room.children.link(desk)
        room.hide_render = True
    recipe = registry.get("stencil_xray")
    layers, collections = len(scene.view_layers), len(bpy.data.collections)
    with pytest.raises(registry.ParamError, match=message):
        applying.apply_recipe(recipe, scene, [], recipe.resolve({"lens": "Lens", "see_through": "Desk"}))
    assert (len(scene.view_layers), len(bpy.data.collections)) == (layers, collections)
    assert lens.users_collection[0].name != "URP Stencil Mask"


def test_probe_volume_fits_only_what_renders(fresh, urp):
    probes = importlib.import_module(f"{MODULE}.addon.impl.probe_volume")
    scene = fresh
    small = helpers.mesh_object(scene, "Small", "cube", size=2.0)
    big = helpers.mesh_object(scene, "Big", "cube", size=40.0)
    inner, outer = _nested(scene, big)
    _hide_parent_collection(scene, big, inner, outer)
    low, high = probes.scene_bounds(scene, [small, big])
    assert low == pytest.approx([-1, -1, -1]) and high == pytest.approx([1, 1, 1])
