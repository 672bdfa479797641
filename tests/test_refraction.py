"""Refraction measured in renders. Method Traced: the stripes behind a sphere are bent (not at IOR 1, more at a higher
IOR), the tint follows Opacity, a normal map bends by Snell's law at Normal Strength. Method Screen: tilted quads show
the wall behind at the UV offset the e-book's formula predicts (both engines), Normal Strength adds the normal map's
x, y to it, Opacity lerps to Color; Clear takes away the view layer, the AOV and the compositor nodes."""

import math

import bpy
import numpy as np
import OpenImageIO as oiio
import pytest

import helpers


def _ruler_wall(scene):
    """An 8 m wall 3 m behind the origin, facing -Y, in a black world, with an empty material "Ruler" of its own
    whose tree holds the object coordinates split into x, y, z: (wall, tree, coordinates node, split node)."""
    helpers.black_world(scene)
    wall = helpers.mesh_object(scene, "Wall", "plane", location=(0, 3, 0), size=8)
    wall.rotation_euler = (math.radians(90), 0, 0)
    mat = helpers.compat.new_material("Ruler")
    wall.data.materials.append(mat)
    tree = mat.node_tree
    tree.nodes.clear()
    return wall, tree, tree.nodes.new("ShaderNodeTexCoord"), tree.nodes.new("ShaderNodeSeparateXYZ")


@pytest.fixture
def stripes(fresh, applying, registry):
    """A wall 3 m behind a unit sphere, seen straight on by an orthographic camera, emitting its own x position
    ((x + 4) / 8): each pixel's value says which point of the wall its ray reached."""
    scene = fresh
    wall, tree, coords, split = _ruler_wall(scene)
    ruler = tree.nodes.new("ShaderNodeMapRange")
    ruler.inputs["From Min"].default_value, ruler.inputs["From Max"].default_value = -4.0, 4.0
    emit = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(coords.outputs["Object"], split.inputs[0])
    tree.links.new(split.outputs["X"], ruler.inputs["Value"])
    tree.links.new(ruler.outputs["Result"], emit.inputs["Color"])
    tree.links.new(emit.outputs[0], tree.nodes.new("ShaderNodeOutputMaterial").inputs[0])
    ball = helpers.mesh_object(scene, "Ball", "sphere", size=1.0, color=(1, 1, 1))
    helpers.ortho_camera(scene, (0, -5, 0), (math.radians(90), 0, 0), 3.0)
    helpers.setup(scene, 48, 48)
    scene.render.film_transparent = False
    recipe = registry.get("refraction")

    def shot(engine, name, **values):
        applying.apply_recipe(recipe, scene, [ball], recipe.resolve({"normal_strength": 0.0, **values}))
        return helpers.render(scene, engine, samples=8 if engine == "cycles" else 2, name=name)[..., :3]

    y, x = np.mgrid[0:48, 0:48]
    inside = np.hypot(x - 23.5, y - 23.5) < 0.6 * 16  # well inside the sphere's 16-pixel radius
    straight = ((x + 0.5) / 48 * 3.0 - 1.5)[inside]  # the wall x a ray reaches without the sphere
    return shot, inside, straight


@pytest.mark.parametrize("engine", ["eevee", "cycles"])
def test_background_is_displaced_more_with_a_higher_ior(stripes, engine):
    shot, inside, straight = stripes

    def displacement(ior):
        seen = shot(engine, f"ior{ior}", ior=ior)[..., 0][inside] * 8.0 - 4.0
        return float(np.abs(seen - straight).mean())

    moved = {ior: displacement(ior) for ior in (1.0, 1.36, 3.0)}
    print(engine, "mean displacement on the wall (m):", {k: round(v, 3) for k, v in moved.items()})
    # IOR 1: straight through. EEVEE traces refraction in screen space through a sphere-thickness model, so
    # even IOR 1 moves a ray a little (about 0.085 m here).
    assert moved[1.0] < (0.01 if engine == "cycles" else 0.15)
    assert moved[1.36] > moved[1.0] + 0.1
    assert moved[3.0] > moved[1.36]


def test_tint_follows_opacity(stripes):
    shot, inside, _straight = stripes
    redness = []
    for opacity in (0.0, 0.5, 1.0):
        image = shot("cycles", f"tint{opacity}", opacity=opacity, color=(1.0, 0.0, 0.0))
        redness.append(float(image[inside][:, 0].mean() - image[inside][:, 1].mean()))
    assert redness[0] < 0.05 < redness[1] < redness[2]
    assert redness[2] == pytest.approx(1.0, abs=0.02)  # Opacity 1: only Color


# ------------------------------------------------------------------------------------------------ Method Screen

SIZE = 48
IOR = 1.5
EEVEE_SAMPLES = 4


def _layers(path) -> dict:
    """A multilayer EXR as {view layer or 'Composite': {pass: array}}, rows top first."""
    out: dict = {}
    inp = oiio.ImageInput.open(str(path))
    try:
        index = 0
        while inp.seek_subimage(index, 0):  # 5.x writes a part per pass, 4.5 one part with every channel
            names = inp.spec().channelnames
            pixels = inp.read_image(index, 0, 0, len(names), oiio.FLOAT)
            for channel, name in enumerate(names):
                layer, kind, part = name.rsplit(".", 2) if name.count(".") >= 2 else ("Composite", *name.split("."))
                out.setdefault(layer, {}).setdefault(kind, {})[part] = pixels[..., channel]
            index += 1
    finally:
        inp.close()
    return {layer: {kind: np.stack([parts[c] for c in "RGBA" if c in parts] or list(parts.values()), axis=-1)
                    for kind, parts in passes.items()} for layer, passes in out.items()}


def _render_layers(scene, engine, name):
    scene.render.engine = helpers.ENGINES[engine]
    scene.cycles.samples, scene.cycles.use_denoising, scene.cycles.seed = 16, False, 0
    scene.cycles.device = "CPU"
    scene.eevee.taa_render_samples = EEVEE_SAMPLES
    settings = scene.render.image_settings
    helpers.compat.set_file_format(settings, "OPEN_EXR_MULTILAYER")
    settings.color_depth = "32"
    path = helpers._OUT / f"{name}_{engine}.exr"
    scene.render.filepath, scene.render.use_file_extension = str(path), False
    bpy.ops.render.render(write_still=True, scene=scene.name)
    return _layers(path)


def e_book_offset(quad, ior, strength=0.0, normal=(0.0, 0.0, 1.0), view=(0.0, -1.0, 0.0)):
    """The e-book's UV offset for a flat quad seen by an orthographic camera looking along +y: Transform(World ->
    Tangent, Direction)(Refract(normalize(View Direction), normalize(Normal), 1 / IOR)).xy + Normal Strength
    (Normal Map).xy, with View Direction from the surface to the camera and GLSL's refract."""
    m = np.array(quad.matrix_world.to_3x3().normalized())
    n, t = m @ (0.0, 0.0, 1.0), m @ (1.0, 0.0, 0.0)  # the plane's UVs run along its local x and y
    b = np.cross(n, t)
    view = np.asarray(view)
    eta = 1.0 / ior
    cos = n @ view
    k = 1.0 - eta * eta * (1.0 - cos * cos)
    refracted = eta * view - (eta * cos + math.sqrt(k)) * n if k >= 0 else np.zeros(3)
    return np.array((t @ refracted, b @ refracted)) + strength * np.asarray(normal[:2])


def _bilinear(image, u, v):
    """``image`` (rows top first) at UV (0..1 from the bottom left) as the compositor's Map UV reads it: bilinear
    between texel centres, extended at the edges."""
    h, w = image.shape[:2]
    x = np.clip(u * w - 0.5, 0, w - 1)
    y = np.clip((1.0 - v) * h - 0.5, 0, h - 1)
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    x1, y1 = np.minimum(x0 + 1, w - 1), np.minimum(y0 + 1, h - 1)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    top = image[y0, x0] * (1 - fx) + image[y0, x1] * fx
    bottom = image[y1, x0] * (1 - fx) + image[y1, x1] * fx
    return top * (1 - fy) + bottom * fy


@pytest.fixture
def wall(fresh, applying, registry):
    """A wall 3 m behind two 1 m quads (left and right of the middle), seen straight on by an orthographic camera 3 m
    across (16 pixels a metre). The wall emits (a checkerboard of 0.5 m squares, (x + 1.5) / 3, (z + 1.5) / 3): where
    it is seen straight, green is a pixel's window u and blue its window v, so in a quad green and blue say at which
    UV the compositor sampled the scene behind. Returns (scene, (left, right), apply(objects, **values))."""
    scene = fresh
    plane, tree, coords, split = _ruler_wall(scene)
    checker = tree.nodes.new("ShaderNodeTexChecker")
    checker.inputs["Scale"].default_value = 2.0
    checker.inputs["Color1"].default_value, checker.inputs["Color2"].default_value = (1, 1, 1, 1), (0, 0, 0, 1)
    color = tree.nodes.new("ShaderNodeCombineXYZ")
    emit = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(coords.outputs["Object"], split.inputs[0])
    tree.links.new(coords.outputs["Object"], checker.inputs["Vector"])
    tree.links.new(checker.outputs["Fac"], color.inputs["X"])
    for axis, target in (("X", "Y"), ("Y", "Z")):
        ruler = tree.nodes.new("ShaderNodeMapRange")
        ruler.clamp = False
        ruler.inputs["From Min"].default_value, ruler.inputs["From Max"].default_value = -1.5, 1.5
        tree.links.new(split.outputs[axis], ruler.inputs["Value"])
        tree.links.new(ruler.outputs["Result"], color.inputs[target])
    tree.links.new(color.outputs[0], emit.inputs["Color"])
    tree.links.new(emit.outputs[0], tree.nodes.new("ShaderNodeOutputMaterial").inputs[0])
    quads = tuple(helpers.mesh_object(scene, name, "plane", location=(x, 0, 0), size=1.0, color=(1, 1, 1))
                  for name, x in (("Left", -0.7), ("Right", 0.7)))
    helpers.ortho_camera(scene, (0, -5, 0), (math.radians(90), 0, 0), 3.0)
    helpers.setup(scene, SIZE, SIZE)
    scene.render.film_transparent = False
    recipe = registry.get("refraction")

    def apply(objects, **values):
        values = {"method": "SCREEN", "ior": IOR, "normal_strength": 0.0, **values}
        return applying.apply_recipe(recipe, scene, list(objects), recipe.resolve(values))

    return scene, quads, apply


def _window():
    y, x = np.mgrid[0:SIZE, 0:SIZE]
    return (x + 0.5) / SIZE, 1.0 - (y + 0.5) / SIZE


def _inside(weight, quad, opacity=0.0):
    """The pixels of ``quad``'s side of the frame that it covers whole, as their neighbours (no edge pixel, whose
    UV is a filtered mix): where the AOV's weight is the whole 1 - Opacity."""
    covered = weight > 0.999 * (1.0 - opacity)
    full = covered.copy()
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            full = full & np.roll(np.roll(covered, dy, 0), dx, 1)
    left = _window()[0] < 0.5
    return full & (left if quad.location.x < 0 else ~left)


SCENE_COLOR, AOV = "URP Scene Color", "URP Refraction"
# How far (pixels) the UV a pixel samples the scene behind at may lie from the e-book's: EEVEE's 4 TAA samples
# average to a point 0.1-0.2 px off the pixel's centre (its window coordinates and the scene behind both come from
# those positions; 0.05 px at 16 samples), Cycles' 16 samples of its 1.5 px filter to within about 0.05 px.
# Measured on 5.3: EEVEE 0.22 px at most, Cycles 0.09 px.
UV_TOLERANCE = {"eevee": 0.35, "cycles": 0.15}


def _shot(scene, engine, name):
    """(composite RGB, the Scene Color layer's RGB, the AOV's weight) of one render."""
    layers = _render_layers(scene, engine, name)
    main = scene.view_layers[0].name
    return (layers["Composite"]["Combined"][..., :3], layers[SCENE_COLOR]["Combined"][..., :3],
            layers[main][AOV][..., 2])


def _tilt(quads):
    """The left quad turned 25° about z, the right one 20° about x and 15° about z: offsets of 8-14 pixels."""
    quads[0].rotation_euler = (math.radians(90), 0, math.radians(-25))
    quads[1].rotation_euler = (math.radians(90 - 20), 0, math.radians(15))
    bpy.context.view_layer.update()


def _measure(image, behind, weight, quad, offset, engine):
    """Inside ``quad``: the largest distance (pixels) between the UV the image shows the wall at and the UV the
    e-book's ``offset`` predicts, the checkerboard's largest and mean difference from the scene behind sampled
    there, and the mean offset seen (pixels)."""
    u, v = _window()
    inside = _inside(weight, quad)
    assert inside.sum() > 80, f"{quad.name}: {inside.sum()} pixels inside"
    expected = _bilinear(behind, u + offset[0], v + offset[1])
    uv_error = np.abs(image[..., 1:] - expected[..., 1:])[inside].max() * SIZE
    checker = np.abs(image[..., 0] - expected[..., 0])[inside]
    seen = np.stack([image[..., 1] - u, image[..., 2] - v], -1)[inside].mean(0) * SIZE
    print(f"{engine} {quad.name}: e-book offset {np.round(offset * SIZE, 2)} px, seen {np.round(seen, 2)} px; "
          f"UV within {uv_error:.3f} px, checkerboard within {checker.max():.3f} (mean {checker.mean():.4f})")
    return uv_error, checker.max(), checker.mean(), seen


@pytest.mark.parametrize("engine", ["eevee", "cycles"])
def test_screen_shows_the_checkerboard_displaced_as_the_e_books_formula_predicts(wall, engine):
    """Method Screen, Normal Strength 0: inside each tilted quad the image is the scene behind (the Scene Color view
    layer, which shows the wall straight, without the quads) sampled at the pixel's screen UV plus the e-book's
    Transform(World -> Tangent)(Refract(view, normal, 1 / IOR)).xy."""
    scene, quads, apply = wall
    _tilt(quads)
    apply(quads)
    image, behind, weight = _shot(scene, engine, "screen")
    u, v = _window()
    straight = max(np.abs(behind[..., 1] - u).max(), np.abs(behind[..., 2] - v).max()) * SIZE
    assert straight < UV_TOLERANCE[engine], f"the Scene Color layer shows the wall moved {straight:.2f} px"
    for quad in quads:
        offset = e_book_offset(quad, IOR)
        assert np.abs(offset).max() * SIZE > 8  # a wrong convention (eta = IOR, or the view reversed) is far off
        uv_error, checker_max, checker_mean, seen = _measure(image, behind, weight, quad, offset, engine)
        assert uv_error < UV_TOLERANCE[engine]
        # The checkerboard's squares are anti-aliased over a pixel: a UV off by t pixels changes an edge pixel by t.
        assert checker_max < 1.2 * UV_TOLERANCE[engine] and checker_mean < 0.05
        reversed_view = e_book_offset(quad, IOR, view=(0.0, 1.0, 0.0))
        assert np.abs(seen - reversed_view * SIZE).max() > 5  # Shader Graph's View Direction: towards the camera


def _normal_png(path, rgb8):
    """A 4 x 4 normal map of one colour (8-bit values): a tangent-space normal (2 c / 255 - 1) everywhere."""
    pixels = np.zeros((4, 4, 3), np.uint8)
    pixels[...] = rgb8
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(4, 4, 3, oiio.UINT8))
    out.write_image(pixels)
    out.close()
    return path


NORMAL_RGB8 = (150, 115, 250)  # the normal (0.176, -0.098, 0.961)


def test_screen_normal_strength_adds_the_normal_maps_xy_to_the_offset(wall, tmp_path):
    """Unity's Normal Strength node scales the map's x and y, which the e-book adds to the refracted offset: at
    Normal Strength 0 the map does nothing, at 0.5 and 1 the offset moves by half and all of its x, y (Cycles: the
    material and the compositor are the same for both engines, whose agreement the test above measures)."""
    scene, quads, apply = wall
    _tilt(quads)
    normal = 2.0 * np.array(NORMAL_RGB8) / 255.0 - 1.0
    path = _normal_png(tmp_path / "normal.png", NORMAL_RGB8)
    seen = {}
    for strength in (0.0, 0.5, 1.0):
        apply(quads, normal_map=str(path), normal_strength=strength)
        image, behind, weight = _shot(scene, "cycles", f"strength{strength}")
        for quad in quads:
            offset = e_book_offset(quad, IOR, strength, normal)
            uv_error, _, checker_mean, seen[quad.name, strength] = _measure(image, behind, weight, quad, offset,
                                                                          "cycles")
            assert uv_error < UV_TOLERANCE["cycles"] and checker_mean < 0.05
    for quad in quads:
        moved = seen[quad.name, 1.0] - seen[quad.name, 0.0]
        assert moved == pytest.approx(normal[:2] * SIZE, abs=UV_TOLERANCE["cycles"])
        assert seen[quad.name, 0.5] - seen[quad.name, 0.0] == pytest.approx(moved / 2, abs=UV_TOLERANCE["cycles"])


def test_screen_tint_is_the_lerp_from_scene_color_to_color(wall):
    """lerp(Scene Color(UV), Color, Opacity): at Opacity 0.4 the quads show 0.6 of the scene behind at the e-book's
    UV and 0.4 of Color."""
    scene, quads, apply = wall
    _tilt(quads)
    apply(quads, opacity=0.4, color=(1.0, 0.0, 0.0))
    image, behind, weight = _shot(scene, "cycles", "tint")
    u, v = _window()
    for quad in quads:
        inside = _inside(weight, quad, opacity=0.4)
        assert inside.sum() > 80
        offset = e_book_offset(quad, IOR)
        expected = 0.6 * _bilinear(behind, u + offset[0], v + offset[1]) + 0.4 * np.array((1.0, 0.0, 0.0))
        error = np.abs(image - expected)[inside]
        print(f"{quad.name}: green, blue within {error[:, 1:].max() * SIZE / 0.6:.3f} px of the UV, red within "
              f"{error[:, 0].max():.3f} (mean {error[:, 0].mean():.4f})")
        assert error[:, 1:].max() < 0.6 * UV_TOLERANCE["cycles"] / SIZE  # the ramps at 0.6: a UV error times 0.6
        assert error[:, 0].max() < 0.6 * 1.2 * UV_TOLERANCE["cycles"] and error[:, 0].mean() < 0.03


def test_traced_bends_by_the_normal_map_at_normal_strength(wall, tmp_path):
    """Method Traced with a normal map file: the Refraction BSDF's normal is the map's (the Normal Map node at
    Normal Strength), so a quad facing the camera shows the wall straight at Normal Strength 0 and, at 1, moved by
    Snell's law through the map's normal, the ray going on from the quad to the wall 3 m behind (Cycles)."""
    scene, quads, apply = wall
    for quad in quads:
        quad.rotation_euler = (math.radians(90), 0, 0)
    bpy.context.view_layer.update()
    path = _normal_png(tmp_path / "normal.png", NORMAL_RGB8)
    tangent = 2.0 * np.array(NORMAL_RGB8) / 255.0 - 1.0
    t, b, n = np.array((1.0, 0, 0)), np.array((0, 0, 1.0)), np.array((0, -1.0, 0))
    bent = tangent[0] * t + tangent[1] * b + tangent[2] * n
    bent /= np.linalg.norm(bent)
    ray, eta = np.array((0, 1.0, 0)), 1.0 / IOR
    cos = bent @ ray
    refracted = eta * ray - (eta * cos + math.sqrt(1 - eta * eta * (1 - cos * cos))) * bent
    predicted = refracted[[0, 2]] / refracted[1] * 3.0 * SIZE / 3.0  # 3 m on to the wall, 16 pixels a metre
    u, v = _window()
    for strength, expected in ((0.0, np.zeros(2)), (1.0, predicted)):
        message = apply(quads, method="TRACED", normal_map=str(path), normal_strength=strength)
        assert "URP Refraction:" in message
        image = helpers.render(scene, "cycles", samples=16, name=f"traced{strength}")[..., :3]
        inside = np.zeros(u.shape, bool)
        for quad in quads:
            x = (quad.location.x + 1.5) / 3.0
            inside |= (np.abs(u - x) < 0.35 / 3) & (np.abs(v - 0.5) < 0.35 / 3)
        seen = np.stack([image[..., 1] - u, image[..., 2] - v], -1)[inside].mean(0) * SIZE
        print(f"Traced, Normal Strength {strength}: Snell's law {np.round(expected, 2)} px, seen {np.round(seen, 2)}")
        assert seen == pytest.approx(expected, abs=0.2)


def _ours(scene, urp):
    """What Method Screen adds to the scene: (its view layers, the view layers holding its AOV, its compositor
    nodes)."""
    ownership, compat = urp.addon.ownership, helpers.compat
    tree = compat.compositor_tree(scene)
    layers = ownership.find_all(scene.view_layers, "refraction")
    aovs = [layer.name for layer in scene.view_layers if layer.aovs.get(AOV) is not None]
    nodes = [n.name for n in tree.nodes if ownership.is_ours(n, "refraction")
             or str(n.get("urp_helper", "")).startswith("refraction:")] if tree is not None else []
    return [layer.name for layer in layers], aovs, nodes


def test_clear_removes_the_view_layer_the_aov_and_the_compositor_nodes(wall, urp):
    scene, quads, apply = wall
    main = scene.view_layers[0]
    message = apply(quads)
    assert "view layer 'URP Scene Color'" in message
    added = _ours(scene, urp)
    assert added[0] == [SCENE_COLOR] and added[1] == [main.name] and len(added[2]) == 2
    assert scene.view_layers[SCENE_COLOR][urp.node_groups.refraction.SCENE_COLOR_PROPERTY] == 1.0
    apply(quads)  # again: nothing more
    assert _ours(scene, urp) == added and len(scene.view_layers) == 2 and len(main.aovs) == 1
    assert bpy.ops.urp.clear(recipe="refraction") == {"FINISHED"}
    assert _ours(scene, urp) == ([], [], []) and len(scene.view_layers) == 1
    tree = helpers.compat.compositor_tree(scene)
    feeding = helpers.compat.compositor_output(tree).inputs[0].links[0].from_node
    assert feeding.bl_idname == "CompositorNodeRLayers" and feeding.layer == main.name  # the chain closed again
    # Method Traced on every object of Method Screen: its view layer, AOV and compositor stage go with it.
    apply(quads)
    message = apply(quads, method="TRACED")
    assert "removed its view layer, AOV and compositor stage" in message
    assert _ours(scene, urp) == ([], [], [])
    # An AOV of that name the user made is the user's: used, and kept by Clear.
    aov = main.aovs.add()
    aov.name = AOV
    apply(quads)
    assert bpy.ops.urp.clear(recipe="refraction") == {"FINISHED"}
    assert main.aovs.get(AOV) is not None and len(scene.view_layers) == 1


def test_each_method_adds_only_its_own_node_groups(wall):
    """Method Traced adds the one group it uses to the file (the Add > Group menu shows no Screen group); Method
    Screen adds its shader and compositor groups beside it."""
    scene, quads, apply = wall
    apply(quads, method="TRACED")
    assert sorted(bpy.data.node_groups.keys()) == ["URP Refraction"]
    apply(quads)
    assert {"URP Refraction Scene Color", "URP Screen Space Refraction"} <= set(bpy.data.node_groups.keys())


def test_screen_refuses_what_it_cannot_do_and_changes_nothing(wall, registry):
    import fingerprint

    scene, quads, apply = wall
    flat = bpy.data.meshes.new("No UVs")  # a mesh made from its faces alone has no UV map
    flat.from_pydata([(-0.5, -0.5, 0), (0.5, -0.5, 0), (0.5, 0.5, 0), (-0.5, 0.5, 0)], [], [(0, 1, 2, 3)])
    quads[0].data = flat
    fingerprint.take()  # 4.5 fills a mesh's uv_layer_stencil selection data the first time it is read
    before = fingerprint.take()
    with pytest.raises(registry.RecipeError, match="has none: add one"):
        apply(quads)
    assert fingerprint.diff(before, fingerprint.take()) == ""
    value = scene.view_layers[0].aovs.add()
    value.name, value.type = AOV, "VALUE"
    before = fingerprint.take()
    with pytest.raises(registry.RecipeError, match="of type Value"):
        apply(quads[1:])
    assert fingerprint.diff(before, fingerprint.take()) == ""


def test_the_add_ons_normal_map_tiles_with_unit_normals_up_to_45_degrees(urp):
    rgba = urp.addon.impl.refraction.ripples()
    n = rgba[..., :3] * 2.0 - 1.0
    assert rgba.shape[:2] == (128, 128) and np.allclose(np.linalg.norm(n, axis=-1), 1.0, atol=1e-5)
    assert n[..., 2].min() == pytest.approx(math.cos(math.radians(45)), abs=1e-5)  # the steepest slope
    inner = np.abs(np.diff(n, axis=0)).max()
    assert np.abs(n[0] - n[-1]).max() < 1.5 * inner and np.abs(n[:, 0] - n[:, -1]).max() < 1.5 * inner  # seamless


def test_the_window_pane_demo_shows_the_wall_through_the_normal_map(fresh, applying, registry):
    """Method Screen's demo: the e-book's single quad with a normal map, which shows the wall behind moved (its
    pixels differ from the Scene Color layer's, where there is no pane), and the gallery's view of it on Method
    Traced's demo goes again with everything it added."""
    recipe = registry.get("refraction")
    scene = fresh
    applying.build_demo(recipe, scene, recipe.resolve({"method": "SCREEN"}))
    pane = scene.objects["Window Pane"]
    assert pane.material_slots[0].material.node_tree.nodes["URP"].node_tree.name == "URP Screen Space Refraction"
    scene.render.resolution_x, scene.render.resolution_y = 96, 54
    layers = _render_layers(scene, "cycles", "pane")
    image, behind = layers["Composite"]["Combined"][..., :3], layers[SCENE_COLOR]["Combined"][..., :3]
    weight = layers[scene.view_layers[0].name][AOV][..., 2]
    inside = weight > 0.999
    assert inside.mean() > 0.2 and np.isfinite(image).all()
    assert np.abs(image - behind)[inside].mean() > 0.02
    assert np.abs(image - behind)[weight == 0].max() < 1e-4  # outside the pane the image is the scene

    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    applying.build_demo(recipe, scene, recipe.resolve())
    ((label, engine, prepare),) = recipe.hooks.views(scene)
    assert engine == "eevee" and "screen" in label
    counts = {name: len(getattr(bpy.data, name)) for name in ("objects", "meshes", "materials", "images")}
    restore = prepare()
    assert scene.objects["Sphere"].hide_render and "Window Pane" in scene.objects and len(scene.view_layers) == 2
    restore()
    assert not scene.objects["Sphere"].hide_render and "Window Pane" not in scene.objects
    assert len(scene.view_layers) == 1
    assert {name: len(getattr(bpy.data, name)) for name in counts} == counts
