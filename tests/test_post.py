"""Post-processing recipes measured in renders of a scene that is not their demo: the Sobel outline against the
true depth and normal discontinuities of the render's own passes, ambient occlusion, the stencil lens, and the
three chained in URP's order.

Each render writes a multilayer EXR (the composite and the view layer's passes) read with OpenImageIO.
"""

import math

import bpy
import numpy as np
import pytest

import helpers

SIZE = (96, 64)


def objects_on_a_floor(scene):
    """Not the demo: a rotated cube and a ball on a floor, a perspective camera and a sun."""
    helpers.black_world(scene)
    floor = helpers.mesh_object(scene, "Floor", "plane", size=12, color=(0.6, 0.6, 0.6))
    cube = helpers.mesh_object(scene, "Box", "cube", location=(-0.9, 0.4, 0.6), size=1.2, color=(0.8, 0.3, 0.2))
    cube.rotation_euler = (math.radians(12), 0, math.radians(30))  # a top face parallel to the floor has the
    # same normal, and a Sobel on normals and colour (the e-book's) cannot see that depth edge
    ball = helpers.mesh_object(scene, "Ball", "sphere", location=(1.0, -0.2, 0.7), size=0.7, color=(0.2, 0.5, 0.8))
    helpers.sun(scene, (math.radians(40), 0, math.radians(30)), strength=3.0)
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location = (0, -6.5, 3.2)
    cam.rotation_euler = (math.radians(66), 0, 0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    helpers.setup(scene, *SIZE)
    scene.render.film_transparent = False
    scene.view_layers[0].use_pass_z = True  # the tests' ground truth; the recipes enable what they need
    return floor, cube, ball


def _dilate(mask, r=1):
    out = mask.copy()
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            out |= np.roll(np.roll(mask, dy, 0), dx, 1)
    return out


def _discontinuities(depth, normal, depth_jump=0.03, normal_jump=0.2):
    """Pixels on either side of a true depth or normal discontinuity, and the depth (silhouette) ones."""
    z = np.minimum(depth, 1e4)
    edge = np.zeros(depth.shape, bool)
    silhouette = np.zeros(depth.shape, bool)
    for axis in (0, 1):
        a = np.take(z, range(0, z.shape[axis] - 1), axis)
        b = np.take(z, range(1, z.shape[axis]), axis)
        jump_z = np.abs(a - b) / np.minimum(a, b) > depth_jump
        na = np.take(normal, range(0, z.shape[axis] - 1), axis)
        nb = np.take(normal, range(1, z.shape[axis]), axis)
        jump_n = np.linalg.norm(na - nb, axis=-1) > normal_jump
        for jump, target in ((jump_z | jump_n, edge), (jump_z, silhouette)):
            pad = [(0, 0), (0, 0)]
            pad[axis] = (0, 1)
            target |= np.pad(jump, pad)
            pad[axis] = (1, 0)
            target |= np.pad(jump, pad)
    return edge, silhouette


@pytest.fixture
def sobel(fresh, applying, registry):
    objects_on_a_floor(fresh)
    recipe = registry.get("outline_sobel")

    def apply(**values):
        applying.apply_recipe(recipe, fresh, [], recipe.resolve(values))
        return fresh

    return apply


@pytest.mark.parametrize("engine", ["eevee", "cycles"])
def test_sobel_lines_follow_true_discontinuities(sobel, engine):
    scene = sobel(overlay=False, outline_color=(1, 1, 1))
    layers = helpers.render_layers(scene, engine, "sobel1")
    lines = layers["Composite"][..., 0]
    on = lines > 0.5
    # Overlay off: the outline colour on lines and black everywhere else, nothing in between.
    assert np.all((np.abs(lines) < 1e-6) | (np.abs(lines - 1) < 1e-6))
    edge, silhouette = _discontinuities(layers["Depth"], layers["Normal"])
    assert on.sum() > 100
    near_edge = _dilate(edge)[on].mean()
    outlined = _dilate(on)[silhouette].mean()
    print(f"{engine}: {on.sum()} line px, {near_edge:.1%} within 1 px of a discontinuity, {outlined:.1%} of "
          f"the silhouette outlined")
    assert near_edge >= 0.9
    assert outlined >= 0.9

    # Applied again with Thickness 2: the same node, wider lines.
    wide = helpers.render_layers(sobel(overlay=False, outline_color=(1, 1, 1), thickness=2.0), engine, "sobel2")
    assert (wide["Composite"][..., 0] > 0.5).sum() > 1.4 * on.sum()


@pytest.mark.parametrize("engine", ["cycles"])
def test_sobel_overlay_draws_lines_over_the_image(sobel, engine):
    layers = helpers.render_layers(sobel(outline_color=(1, 0, 0)), engine, "sobel_overlay")
    composite, image = layers["Composite"][..., :3], layers["Combined"][..., :3]
    red = np.all(np.abs(composite - [1, 0, 0]) < 1e-5, axis=-1)
    assert red.sum() > 100
    assert np.abs(composite - image)[~red].max() < 1e-5


@pytest.fixture
def ssao(fresh, applying, registry):
    floor, cube, ball = objects_on_a_floor(fresh)
    world = fresh.world.node_tree.nodes["Background"]
    world.inputs["Color"].default_value = (0.5, 0.5, 0.5, 1.0)
    world.inputs["Strength"].default_value = 1.0  # ambient light for the occlusion to take away
    fresh.view_layers[0].use_pass_position = True
    recipe = registry.get("ssao")

    def apply(engine, name, samples=16, **values):
        applying.apply_recipe(recipe, fresh, [], recipe.resolve(values))
        layers = helpers.render_layers(fresh, engine, name, samples=samples)
        luma = lambda rgb: rgb[..., :3] @ [0.2126, 0.7152, 0.0722]  # noqa: E731
        darkening = 1 - luma(layers["Composite"]) / np.maximum(luma(layers["Combined"]), 1e-6)
        return layers, darkening

    return apply


# URP's SSAO (the default method) in both engines is tests/test_ssao.py's; here each engine's own AO pass too.
@pytest.mark.parametrize("engine, method", [("eevee", "engine"), ("cycles", "engine"),
                                            ("cycles", "interleaved_gradient")])
def test_ssao_darkens_contacts_not_open_floor_and_intensity_zero_is_identity(ssao, engine, method):
    layers, dark = ssao(engine, f"ao_{method}", radius=0.5, method=method)
    pos, normal = layers["Position"], layers["Normal"]
    floor = (normal[..., 2] > 0.99) & (np.abs(pos[..., 2]) < 0.01)
    from_ball = np.hypot(pos[..., 0] - 1.0, pos[..., 1] + 0.2)
    from_box = np.hypot(pos[..., 0] + 0.9, pos[..., 1] - 0.4)
    contact = floor & (from_ball > 0.02) & (from_ball < 0.5)  # under the ball, less than Radius below it
    open_floor = floor & (from_ball > 2.5) & (from_box > 2.5)
    assert contact.sum() > 10 and open_floor.sum() > 200
    print(f"{engine}, {method}: darkening at the ball's contact {dark[contact].mean():.3f}, open floor "
          f"{dark[open_floor].mean():.3f}")
    assert dark[contact].mean() > dark[open_floor].mean() + 0.15
    # EEVEE's horizon scan reads an open floor as about 0.99 open, × Intensity 4.02: 0.032 darker on 4.5, 0.056 on
    # 5.2 and 5.3 (measured here; the contact 0.54 and 0.74); Cycles' AO rays and URP's SSAO as open (0.000).
    assert dark[open_floor].mean() < (0.06 if method == "engine" else 0.01)

    # One sample: the identity holds at any count (EEVEE costs about 1 s a sample here).
    layers, dark = ssao(engine, f"ao_off_{method}", samples=1, radius=0.5, intensity=0.0, method=method)
    assert np.abs(layers["Composite"][..., :3] - layers["Combined"][..., :3]).max() < 1e-4


@pytest.mark.parametrize("engine", ["cycles"])
def test_ssao_does_nothing_beyond_the_falloff_distance(ssao, engine):
    # The ball (about 6.9 m from the camera) is inside the falloff distance, the box (7.5 m) and the floor
    # behind it are beyond it.
    layers, dark = ssao(engine, "ao_falloff", radius=0.5, falloff_distance=7.3)
    depth = layers["Depth"]
    near = depth < 7.3
    far = (depth > 7.6) & (depth < 1e3)
    assert far.sum() > 200 and near.sum() > 200
    assert np.abs(layers["Composite"][..., :3] - layers["Combined"][..., :3])[far].max() < 1e-4
    assert dark[near].max() > 0.05


@pytest.fixture
def desk(fresh):
    """Top view: a green desk plate over a red block, a lens disc above the desk's left half. The view spans
    x, y in [-2, 2] over 64 x 64 pixels (16 px per metre)."""
    scene = fresh
    helpers.black_world(scene)
    desk = bpy.data.collections.new("Desk")
    room = bpy.data.collections.new("Room")
    scene.collection.children.link(desk)
    scene.collection.children.link(room)
    helpers.plate(scene, "Desk Top", desk, 3.0, (0, 0, 1.0), (0.0, 0.8, 0.0))
    helpers.plate(scene, "Block", room, 2.0, (0, 0, 0.3), (0.9, 0.0, 0.0))
    lens = helpers.plate(scene, "Lens", room, 1.2, (-0.8, 0, 2.0), (1.0, 1.0, 1.0))
    helpers.ortho_camera(scene, (0, 0, 10), (0, 0, 0), 4.0)
    helpers.setup(scene, 64, 64)
    scene.render.film_transparent = False
    return scene, lens


def _regions(lens_x):
    """Pixel masks (rows top first) well inside the lens square and well outside it, over the red block."""
    x = (np.arange(64) + 0.5) / 16 - 2
    gx, gy = np.meshgrid(x, -x)
    over_block = (np.abs(gx) < 0.9) & (np.abs(gy) < 0.9)
    inside = (np.abs(gx - lens_x) < 0.5) & (np.abs(gy) < 0.5)
    outside = over_block & ((np.abs(gx - lens_x) > 0.7) | (np.abs(gy) > 0.7))
    return inside & over_block, outside


@pytest.mark.parametrize("engine", ["eevee", "cycles"])
def test_stencil_lens_reveals_inside_and_follows_the_lens(desk, applying, registry, engine):
    scene, lens = desk
    recipe = registry.get("stencil_xray")

    def look(name, **values):
        applying.apply_recipe(recipe, scene, [], recipe.resolve({"lens": "Lens", "see_through": "Desk", **values}))
        return helpers.render(scene, engine, samples=1, name=name)[::-1, :, :3]  # emitters, edges left out

    red, green = np.array([0.9, 0, 0]), np.array([0, 0.8, 0])
    near = lambda px, c: np.abs(px - c).max(axis=-1) < 0.05  # noqa: E731

    image = look("stencil_ne")
    inside, outside = _regions(-0.8)
    assert near(image[inside], red).mean() > 0.95  # the hidden block shows through the lens, no desk
    assert near(image[outside], green).mean() > 0.95  # elsewhere the desk covers it
    assert not near(image, [1, 1, 1]).any()  # the lens itself never shows
    if engine == "eevee":
        # What is EEVEE's own (its mask layer's Cryptomatte, its view layers) shows above; Equal and a moved lens are
        # the compositor's and the scene's, the same for both engines, and each look costs three EEVEE renders.
        return

    image = look("stencil_eq", compare="equal")
    assert near(image[inside], green).mean() > 0.95  # Equal: the desk only inside the lens
    assert near(image[outside], red).mean() > 0.95

    lens.location.x = 0.8  # moving the lens moves the hole
    image = look("stencil_moved")
    inside, outside = _regions(0.8)
    assert near(image[inside], red).mean() > 0.95
    assert near(image[outside], green).mean() > 0.95


def test_stencil_clear_restores_the_scene(desk, applying, registry):
    scene, lens = desk
    before = helpers.render(scene, "cycles", samples=2, name="stencil_before")
    homes = [c.name for c in lens.users_collection]
    layers = [layer.name for layer in scene.view_layers]
    recipe = registry.get("stencil_xray")
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"lens": "Lens", "see_through": "Desk"}))
    assert len(scene.view_layers) == 3
    bpy.ops.urp.clear(recipe="stencil_xray")
    assert [c.name for c in lens.users_collection] == homes
    assert [layer.name for layer in scene.view_layers] == layers
    assert "URP Stencil Mask" not in bpy.data.collections
    after = helpers.render(scene, "cycles", samples=2, name="stencil_after")
    assert np.abs(after - before).max() < 1e-5


def test_stencil_clear_sends_the_lens_home_whatever_its_collections_are_called(desk, applying, registry):
    """The lens goes back to the collections it was in, kept by reference: one renamed meanwhile is still its home,
    and a collection of the user's named like the scene's own ("Scene Collection") never is. A file from a version
    that kept their names still sends it home, the scene's own collection first."""
    scene, lens = desk
    recipe = registry.get("stencil_xray")
    scene.collection.objects.link(lens)  # in Room and in the scene's own collection
    mine = bpy.data.collections.new(scene.collection.name)
    scene.collection.children.link(mine)
    assert mine.name == scene.collection.name

    def homes():
        return {c.as_pointer() for c in lens.users_collection}

    expected = {scene.collection.as_pointer(), bpy.data.collections["Room"].as_pointer()}
    assert homes() == expected
    params = recipe.resolve({"lens": "Lens", "see_through": "Desk"})
    applying.apply_recipe(recipe, scene, [], params)
    bpy.data.collections["Room"].name = "Study"
    assert bpy.ops.urp.clear(recipe="stencil_xray") == {"FINISHED"}
    assert homes() == expected and len(mine.objects) == 0
    applying.apply_recipe(recipe, scene, [], params)
    lens[recipe.implementation.HOME_KEY] = ["Study", scene.collection.name]  # as an older version kept them
    assert bpy.ops.urp.clear(recipe="stencil_xray") == {"FINISHED"}
    assert homes() == expected and len(mine.objects) == 0 and recipe.implementation.HOME_KEY not in lens


def test_stencil_leaves_the_users_view_layers_of_its_names_alone(desk, applying, registry):
    """View layers of the user's named as ours ("URP Stencil Mask", "URP See-Through Hidden") are neither taken over
    by Apply nor removed by Clear: the recipe knows its own by their marker, and makes them beside the user's."""
    scene, lens = desk
    recipe = registry.get("stencil_xray")
    names = [recipe.implementation.HIDDEN_LAYER, recipe.implementation.MASK_LAYER]
    for name in names:
        layer = scene.view_layers.new(name)
        layer.use, layer.samples, layer["mine"] = False, 7, name

    def users():
        return [(layer.name, layer.use, layer.samples, layer.get("mine"), layer.material_override,
                 layer.use_pass_cryptomatte_object) for layer in scene.view_layers if "mine" in layer]

    before = users()
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"lens": "Lens", "see_through": "Desk"}))
    assert users() == before and len(scene.view_layers) == 5
    image = helpers.render(scene, "cycles", samples=1, name="stencil_beside_users")[::-1, :, :3]
    inside, outside = _regions(-0.8)
    assert (np.abs(image[inside] - [0.9, 0, 0]).max(axis=-1) < 0.05).mean() > 0.95  # the lens still reveals
    assert bpy.ops.urp.clear(recipe="stencil_xray") == {"FINISHED"}
    assert users() == before and len(scene.view_layers) == 3


def test_stencil_clears_the_unmarked_layers_of_an_older_file(desk, applying, registry):
    """A file from a version that marked no view layer: Clear finds them through the recipe's marked compositor
    nodes that name them, and removes them."""
    scene, lens = desk
    recipe = registry.get("stencil_xray")
    names = [layer.name for layer in scene.view_layers]
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"lens": "Lens", "see_through": "Desk"}))
    for layer in scene.view_layers:
        for key in ("urp_recipe", recipe.implementation.ROLE_KEY):
            if key in layer:
                del layer[key]
    assert len(scene.view_layers) == 3
    assert bpy.ops.urp.clear(recipe="stencil_xray") == {"FINISHED"}
    assert [layer.name for layer in scene.view_layers] == names


def test_stencil_refuses_a_lens_inside_what_it_sees_through(desk, applying, registry):
    scene, lens = desk
    bpy.data.collections["Room"].objects.unlink(lens)
    bpy.data.collections["Desk"].objects.link(lens)
    recipe = registry.get("stencil_xray")
    with pytest.raises(registry.RecipeError, match="must be outside"):
        applying.apply_recipe(recipe, scene, [], recipe.resolve({"lens": "Lens", "see_through": "Desk"}))
    assert len(scene.view_layers) == 1 and helpers.compat.compositor_tree(scene) is None
    with pytest.raises(registry.RecipeError, match="no collection named 'Drawers'"):
        applying.apply_recipe(recipe, scene, [], recipe.resolve({"lens": "Lens", "see_through": "Drawers"}))
    with pytest.raises(registry.RecipeError, match="Lens: pick"):
        applying.apply_recipe(recipe, scene, [], recipe.resolve({"see_through": "Desk"}))


def test_ao_sobel_and_lut_chain_in_urps_order_and_survive_removal(fresh, applying, registry, urp):
    import importlib

    lut = importlib.import_module(urp.__name__ + ".addon.color.lut")
    objects_on_a_floor(fresh)
    world = fresh.world.node_tree.nodes["Background"]
    world.inputs["Color"].default_value = (0.5, 0.5, 0.5, 1.0)
    world.inputs["Strength"].default_value = 1.0
    night = lut.look_table("NIGHT", 32)

    def grade(linear):  # the LUT recipe's grade done in numpy: display space, trilinear, contribution 1
        display = colour_encode(linear[..., :3])
        return lut.apply_trilinear(night, display)

    def apply(recipe_id, **values):
        recipe = registry.get(recipe_id)
        applying.apply_recipe(recipe, fresh, [], recipe.resolve(values))

    def shot(name):
        return helpers.render(fresh, "cycles", samples=8, name=name)

    # Applied in the reverse of URP's order, they still run AO -> outline -> grading.
    apply("lut_grading", contribution=1.0)
    apply("outline_sobel")
    apply("ssao", radius=0.5)
    full = shot("chain_full")
    bpy.ops.urp.clear(recipe="lut_grading")
    ao_sobel = shot("chain_ao_sobel")
    assert np.abs(colour_encode(full[..., :3]) - grade(ao_sobel)).max() < 2 / 255

    apply("lut_grading", contribution=1.0)
    bpy.ops.urp.clear(recipe="outline_sobel")  # the other two keep working
    ao_lut = shot("chain_ao_lut")
    bpy.ops.urp.clear(recipe="lut_grading")
    ao = shot("chain_ao")
    assert np.abs(colour_encode(ao_lut[..., :3]) - grade(ao)).max() < 2 / 255
    lines = np.all(ao_sobel[..., :3] < 1e-6, axis=-1) & ~np.all(ao[..., :3] < 1e-6, axis=-1)
    assert lines.sum() > 50  # the outline drew over the occluded image


def colour_encode(linear):
    import colour

    return colour.cctf_encoding(np.clip(linear, 0, None), function="sRGB")


def test_ssao_downsampled_still_darkens_contacts(ssao):
    full, dark_full = ssao("cycles", "ao_full", radius=0.5)
    half, dark_half = ssao("cycles", "ao_half", radius=0.5, downsample=True)
    pos, normal = half["Position"], half["Normal"]
    floor = (normal[..., 2] > 0.99) & (np.abs(pos[..., 2]) < 0.01)
    from_ball = np.hypot(pos[..., 0] - 1.0, pos[..., 1] + 0.2)
    contact, open_floor = floor & (from_ball > 0.02) & (from_ball < 0.5), floor & (from_ball > 2.5)
    assert dark_half[contact].mean() > dark_half[open_floor].mean() + 0.15
    assert 0.01 < np.abs(dark_half - dark_full).max()  # computed at half resolution: not the same pixels
    assert np.abs(dark_half - dark_full).mean() < 0.05  # but the same occlusion
