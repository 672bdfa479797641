"""Mode Silhouette of the stencil recipe, measured in renders: a character behind a wall drawn in a flat colour
where the wall hides it, its own shading where it shows, the wall untouched elsewhere, the outline ring's width,
the mask following the character, both engines; Clear giving the scene back; bad input refused with nothing
changed.

The scene, seen from above by an orthographic camera over x, y in [-2, 2] at 48 x 48 pixels (12 px per metre),
every surface an emitter (its colour is its pixel value): a grey floor, a red character square over x, y in
[-1, 1] and a green wall over the left half (x < 0) above it. The character's left half is hidden (columns 12 to
23, rows 12 to 35), its right half shows (columns 24 to 35).
"""

import bpy
import numpy as np
import pytest

import fingerprint
import helpers

SIZE = 48
PX = SIZE // 4  # pixels per metre
FLOOR, CHARACTER, WALL = (0.3, 0.3, 0.3), (0.9, 0.1, 0.05), (0.05, 0.7, 0.1)
FILL, RING = (0.0, 0.2, 1.0), (1.0, 1.0, 0.0)


@pytest.fixture
def yard(fresh):
    scene = fresh
    helpers.black_world(scene)
    colls = {}
    for name in ("Room", "Walls", "Character"):
        colls[name] = bpy.data.collections.new(name)
        scene.collection.children.link(colls[name])
    helpers.plate(scene, "Floor", colls["Room"], 6.0, (0, 0, 0), FLOOR)
    character = helpers.plate(scene, "Hero", colls["Character"], 2.0, (0, 0, 1.0), CHARACTER)
    helpers.plate(scene, "Wall", colls["Walls"], 4.0, (-2.0, 0, 2.0), WALL)  # x in [-4, 0]
    helpers.ortho_camera(scene, (0, 0, 10), (0, 0, 0), 4.0)
    helpers.setup(scene, SIZE, SIZE)
    scene.render.film_transparent = False
    return scene, character


def _apply(registry, applying, scene, **values):
    recipe = registry.get("stencil_xray")
    values = {"mode": "SILHOUETTE", "silhouette": "Character", "color": FILL, "outline": 0, "outline_color": RING,
              **values}
    return applying.apply_recipe(recipe, scene, [], recipe.resolve(values))


def _near(px, color, tol=0.03):
    return np.abs(px - np.asarray(color)).max(axis=-1) < tol


def _render(scene, engine, name):
    return helpers.render(scene, engine, samples=1, name=name)[::-1, :, :3]  # rows top first


def _regions():
    """(hidden part, seen part, the wall beside the character, the floor beside it) as pixel masks, each a pixel
    clear of the edges."""
    rows, cols = np.mgrid[0:SIZE, 0:SIZE]
    inside_rows = (rows >= 13) & (rows <= 34)
    hidden = inside_rows & (cols >= 13) & (cols <= 22)
    seen = inside_rows & (cols >= 25) & (cols <= 34)
    wall = (cols <= 22) & ((cols <= 10) | (rows <= 10) | (rows >= 37))
    floor = (cols >= 25) & ((cols >= 37) | (rows <= 10) | (rows >= 37))
    return hidden, seen, wall, floor


@pytest.mark.parametrize("engine", ["eevee", "cycles"])
def test_the_hidden_part_is_flat_the_seen_part_its_own_the_wall_untouched(yard, registry, applying, engine):
    scene, character = yard
    message = _apply(registry, applying, scene)
    assert "Silhouette" in message and "hide" not in message  # nothing lies above the character's collection
    image = _render(scene, engine, f"silhouette_{engine}")
    hidden, seen, wall, floor = _regions()
    shares = [_near(image[hidden], FILL).mean(), _near(image[seen], CHARACTER).mean(),
              _near(image[wall], WALL).mean(), _near(image[floor], FLOOR).mean()]
    print(f"{engine}: share flat {shares[0]:.3f}, seen {shares[1]:.3f}, wall {shares[2]:.3f}, floor {shares[3]:.3f};"
          f" hidden mean {image[hidden].mean(axis=0).round(3)}")
    assert shares[0] > 0.97  # the hidden half is the flat colour
    assert shares[1] > 0.97  # the seen half is its own shading
    assert shares[2] > 0.99 and shares[3] > 0.99  # the wall and floor elsewhere untouched
    assert _near(image, FILL, 0.1)[:, 25:].sum() == 0  # none where the character shows
    if engine == "eevee":
        return  # the outline and the moved character are the compositor's and the scene's, the same in both

    character.location.x = 1.5  # out from behind the wall: x in [0.5, 2.5]
    image = _render(scene, engine, "silhouette_moved")
    assert _near(image, FILL, 0.1).sum() == 0  # no silhouette anywhere
    rows, cols = np.mgrid[0:SIZE, 0:SIZE]
    shown = (rows >= 13) & (rows <= 34) & (cols >= 31) & (cols <= 46)
    assert _near(image[shown], CHARACTER).mean() > 0.97
    assert _near(image[(cols <= 22)], WALL).mean() > 0.99


def _nearest(image, colors):
    """Each pixel's index in ``colors``: the one nearest to it (an edge pixel, a mix, goes to the larger share)."""
    return np.argmin([np.abs(image - np.asarray(c)).sum(axis=-1) for c in colors], axis=0)


@pytest.mark.parametrize("width", [1, 3])
def test_the_outline_ring_has_its_width_in_pixels(yard, registry, applying, width):
    scene, _ = yard
    _apply(registry, applying, scene, outline=width)
    image = _render(scene, "cycles", f"silhouette_ring{width}")
    kind = _nearest(image, (RING, FILL, WALL, CHARACTER, FLOOR))
    ring = kind == 0
    # Along the middle rows, across the hidden half (columns 10 to 23: its left edge at 12): the ring, then the fill
    # up to the wall's edge, where there is no ring (the character goes on, seen). Down the middle columns, the same
    # from the top edge (row 12) and the bottom one (row 35).
    across = [int(ring[row, 10:24].sum()) for row in range(17, 31)]
    down = [int(ring[10:24, col].sum()) for col in range(17, 22)] + \
        [int(ring[24:38, col].sum()) for col in range(17, 22)]
    print(f"outline {width} px: ring across the rows {across}, down the columns {down}")
    assert all(abs(r - width) <= 1 for r in across + down)
    assert (kind[17:31, 12 + width + 1:22] == 1).all()  # the fill inside the ring
    assert ring[16:32, 23:].sum() == 0 and ring[:, 25:].sum() == 0  # none at the wall's edge, none where seen


def _without_users(print_):
    """A fingerprint with the scene's user count left out."""
    key = f"scenes['{bpy.context.scene.name}']"
    items = fingerprint._split(print_[key])
    items[print_.fields[key].index("users")] = "0"
    return {**print_, key: "[" + ", ".join(items) + "]"}


def test_outline_zero_draws_no_ring_and_clear_gives_the_scene_back(yard, registry, applying):
    scene, _ = yard
    picture = _render(scene, "cycles", "silhouette_before")
    homes = {ob.name: [c.name for c in ob.users_collection] for ob in scene.objects}
    _apply(registry, applying, scene, outline=0)
    assert len(scene.view_layers) == 3
    image = _render(scene, "cycles", "silhouette_no_ring")
    assert _near(image, RING, 0.1).sum() == 0
    assert _near(image[13:35, 13:23], FILL).mean() > 0.97
    assert bpy.ops.urp.clear(recipe="stencil_xray") == {"FINISHED"}
    assert {ob.name: [c.name for c in ob.users_collection] for ob in scene.objects} == homes
    assert len(scene.view_layers) == 1
    # What the recipe keeps on purpose, as mode Lens does (its groups, its mask material, the compositor tree with
    # its chain empty again), is there now: another apply and Clear leave every datablock as it was.
    # Blender's count of the scene's users only grows with each Cryptomatte node made and removed (it is right
    # again once the file is saved and reloaded): the one line left out.
    fingerprint.take()
    before = _without_users(fingerprint.take())
    _apply(registry, applying, scene, outline=2)
    assert bpy.ops.urp.clear(recipe="stencil_xray") == {"FINISHED"}
    changed = fingerprint.diff(before, _without_users(fingerprint.take()))
    assert not changed, changed
    after = _render(scene, "cycles", "silhouette_after")
    assert np.abs(after - picture).max() < 1e-5


def test_switching_modes_leaves_only_the_last(yard, registry, applying):
    """A lens applied, then the silhouette: the lens goes home and its layers go; and back again."""
    scene, _ = yard
    lens = helpers.plate(scene, "Lens", bpy.data.collections["Room"], 1.0, (1.0, 1.0, 3.0), (1.0, 1.0, 1.0))
    recipe = registry.get("stencil_xray")
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"lens": "Lens", "see_through": "Walls"}))
    assert lens.users_collection[0].name == "URP Stencil Mask"
    _apply(registry, applying, scene)
    assert [c.name for c in lens.users_collection] == ["Room"]
    assert sorted(layer.name for layer in scene.view_layers[1:]) == ["URP Silhouette Full", "URP Silhouette Seen"]
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"lens": "Lens", "see_through": "Walls"}))
    assert sorted(layer.name for layer in scene.view_layers[1:]) == ["URP See-Through Hidden", "URP Stencil Mask"]
    tree = helpers.compat.compositor_tree(scene)
    assert not any("Matte" in str(n.get("urp_helper", "")) and "Lens" not in str(n.get("urp_helper", ""))
                   for n in tree.nodes)
    assert bpy.ops.urp.clear(recipe="stencil_xray") == {"FINISHED"}
    assert len(scene.view_layers) == 1 and [c.name for c in lens.users_collection] == ["Room"]


@pytest.mark.parametrize("case, match", [
    ("none", "Silhouette: pick the collection"),
    ("missing", "Silhouette: no collection named"),
    ("empty", "holds no object that renders"),
    ("hidden", "does not render"),
    ("elsewhere", "is not in the scene"),
    ("camera", "has no camera"),
    ("comma", "holds a comma"),
])
def test_bad_input_is_refused_with_nothing_changed(yard, registry, applying, case, match):
    scene, character = yard
    values = {}
    if case == "none":
        values["silhouette"] = ""
    elif case == "missing":
        values["silhouette"] = "Nobody"
    elif case == "empty":
        bpy.data.collections["Character"].objects.unlink(character)
        bpy.data.collections["Room"].objects.link(character)
    elif case == "hidden":
        scene.view_layers[0].layer_collection.children["Character"].exclude = True
    elif case == "elsewhere":
        scene.collection.children.unlink(bpy.data.collections["Character"])
        bpy.data.collections.new("Other").children.link(bpy.data.collections["Character"])
    elif case == "camera":
        scene.camera = None
    elif case == "comma":
        character.name = "Hero, the"
    fingerprint.take()
    before = fingerprint.take()
    with pytest.raises(registry.RecipeError, match=match) as caught:
        _apply(registry, applying, scene, **values)
    assert "\n" not in str(caught.value)
    assert not fingerprint.diff(before, fingerprint.take()), fingerprint.diff(before, fingerprint.take())


def test_an_object_above_the_character_collection_is_said(yard, registry, applying):
    scene, _ = yard
    crate = helpers.mesh_object(scene, "Crate", "cube", location=(1.5, 1.5, 0.5), size=0.3)  # in the scene's own
    message = _apply(registry, applying, scene)
    assert "'Crate'" in message and "no silhouette shows behind" in message
    assert crate.name in scene.collection.objects


def test_the_demo_view_draws_the_character_behind_the_wall_and_puts_the_lens_back(fresh, registry, applying):
    recipe = registry.get("stencil_xray")
    scene = fresh
    applying.build_demo(recipe, scene, recipe.resolve())
    ((label, engine, prepare),) = recipe.hooks.views(scene)
    assert "silhouette" in label
    counts = {name: len(getattr(bpy.data, name)) for name in ("objects", "meshes", "collections")}
    layers = sorted(layer.name for layer in scene.view_layers)
    restore = prepare()
    assert sorted(layer.name for layer in scene.view_layers[1:]) == ["URP Silhouette Full", "URP Silhouette Seen"]
    scene.render.resolution_x, scene.render.resolution_y = 64, 36
    image = _render(scene, "cycles", "silhouette_demo")
    fill = _near(image, next(p.default for p in recipe.params if p.id == "color"), 0.05)
    print(f"demo view: {fill.sum()} flat pixels of {fill.size}")
    assert fill.sum() > 20  # the character's hidden part
    restore()
    assert {name: len(getattr(bpy.data, name)) for name in counts} == counts
    assert sorted(layer.name for layer in scene.view_layers) == layers
    assert scene.objects["Lens"].users_collection[0].name == "URP Stencil Mask"
