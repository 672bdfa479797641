"""Stylised wood: the rendered colour against a numpy transcription of the chapter's 17 steps, fed the UV and
noise the same camera ray saw (an AOV), in both engines; the presets change the look."""

import math

import bpy
import numpy as np
import pytest

import helpers


@pytest.fixture
def board(fresh, builder, urp):
    import importlib

    specs = importlib.import_module(urp.__name__ + ".node_groups.wood")
    scene = fresh
    helpers.black_world(scene)
    plane = helpers.mesh_object(scene, "Board", "plane", size=2.0)  # UV 0..1 across it
    helpers.ortho_camera(scene, (0, 0, 5), (0, 0, 0), 1.9)
    helpers.setup(scene, 48, 48)
    scene.render.film_transparent = False
    scene.view_layers[0].aovs.add().name = "wood"
    group = builder.build(specs.wood_stylised())
    mat = helpers.compat.new_material("Wood test")
    tree = mat.node_tree
    tree.nodes.clear()
    node = tree.nodes.new("ShaderNodeGroup")
    node.node_tree = group
    emit = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(node.outputs["Color"], emit.inputs["Color"])
    tree.links.new(emit.outputs[0], tree.nodes.new("ShaderNodeOutputMaterial").inputs["Surface"])
    uvn = tree.nodes.new("ShaderNodeCombineXYZ")
    split = tree.nodes.new("ShaderNodeSeparateXYZ")
    tree.links.new(node.outputs["UV"], split.inputs[0])
    tree.links.new(split.outputs["X"], uvn.inputs["X"])
    tree.links.new(split.outputs["Y"], uvn.inputs["Y"])
    tree.links.new(node.outputs["Noise"], uvn.inputs["Z"])
    aov = tree.nodes.new("ShaderNodeOutputAOV")
    aov.aov_name = "wood"
    tree.links.new(uvn.outputs[0], aov.inputs["Color"])
    plane.data.materials.append(mat)
    return scene, node, specs


def chapter_formula(u, v, noise, a, b, frequency=2.0, noise_scale=6.0, pattern=0.6, contrast=4.0):
    """Steps 5-16 in numpy."""
    f = np.mod(v * frequency + noise * noise_scale, 1.0)
    t = u + (f * (1.0 - f) * contrast) ** pattern
    return a + t[..., None] * (b - a)


@pytest.mark.parametrize("engine", ["eevee", "cycles"])
def test_rendered_wood_matches_the_chapters_formula(board, engine):
    scene, node, specs = board
    layers = helpers.render_layers(scene, engine, "wood", samples=1)  # colour and AOV from the same ray
    colour = layers["Combined"][..., :3]
    u, v, noise = (layers["wood"][..., i] for i in range(3))
    expected = chapter_formula(u, v, noise, np.array(specs.COLOR_A[:3]), np.array(specs.COLOR_B[:3]))
    assert 0.2 < u.mean() < 0.8 and noise.std() > 0.01  # the board fills the view with varying noise
    error = np.abs(colour - expected).max()
    print(f"{engine}: max |render - formula| = {error:.2e}, 99th percentile {np.percentile(np.abs(colour - expected), 99):.2e}, mean {np.abs(colour - expected).mean():.2e}")
    if engine == "cycles":
        assert error < 1e-5
    else:
        # EEVEE's passes hold half floats: the AOV's noise is rounded to about 5e-4, which moves the steep edge
        # of a ring (the power 0.6 near 0) by up to 0.02 at a few pixels.
        assert error < 0.05 and np.percentile(np.abs(colour - expected), 99) < 0.01
    rings = np.abs(np.diff(np.mod(v * 2.0 + noise * 6.0, 1.0), axis=0)) > 0.5
    assert rings.sum() > 20  # several rings cross the board


@pytest.fixture
def lit_board(fresh):
    """A grey 2 m board under a sun straight above, filling a 32 x 32 top view."""
    scene = fresh
    helpers.black_world(scene)
    board = helpers.mesh_object(scene, "Board", "plane", size=2.0, color=(0.5, 0.5, 0.5))
    helpers.sun(scene, (0, 0, 0), strength=math.pi)
    helpers.ortho_camera(scene, (0, 0, 5), (0, 0, 0), 1.9)
    helpers.setup(scene, 32, 32)
    return scene, board


def test_presets_change_the_look(lit_board, applying, registry):
    scene, board = lit_board
    recipe = registry.get("wood_stylised")
    shots = {}
    for preset in ("CUSTOM", "LIGHT", "DARK"):
        applying.apply_recipe(recipe, scene, [board], recipe.resolve({"preset": preset}))
        node = board.active_material.node_tree.nodes["URP"]
        expected = {"LIGHT": 11.5, "DARK": 30.0}.get(preset, 2.0)
        assert node.inputs["Frequency"].default_value == pytest.approx(expected)
        shots[preset] = helpers.render(scene, "cycles", samples=2, name=f"wood_{preset}")[..., :3]
    assert np.abs(shots["LIGHT"] - shots["CUSTOM"]).mean() > 0.01
    assert np.abs(shots["DARK"] - shots["LIGHT"]).mean() > 0.01


@pytest.fixture
def plank(fresh, builder, urp):
    """A 2 x 2 m board in the x-z plane seen straight on: the realistic wood's colour as emission, its pattern
    value (the one the colours are picked by) in an AOV from the same ray."""
    import importlib

    specs = importlib.import_module(urp.__name__ + ".node_groups.wood")
    scene = fresh
    helpers.black_world(scene)
    board = helpers.mesh_object(scene, "Board", "plane", size=2.0)
    board.rotation_euler = (math.radians(90), 0, 0)  # object z runs up the image, object x across it
    helpers.ortho_camera(scene, (0, -5, 0), (math.radians(90), 0, 0), 1.9)
    helpers.setup(scene, 64, 64)
    scene.render.film_transparent = False
    scene.view_layers[0].aovs.add().name = "pattern"
    scene.view_layers[0].aovs[-1].type = "VALUE"
    mat = helpers.compat.new_material("Realistic wood test")
    tree = mat.node_tree
    tree.nodes.clear()
    node = tree.nodes.new("ShaderNodeGroup")
    node.node_tree = builder.build(specs.wood_realistic())
    emit = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(node.outputs["Color"], emit.inputs["Color"])
    tree.links.new(emit.outputs[0], tree.nodes.new("ShaderNodeOutputMaterial").inputs["Surface"])
    aov = tree.nodes.new("ShaderNodeOutputAOV")
    aov.aov_name = "pattern"
    tree.links.new(node.outputs["Pattern"], aov.inputs["Value"])
    board.data.materials.append(mat)
    return scene, node, specs


def realistic_palette(pattern, grain, wood, light):
    """The chapter's last two lines in numpy: two remapped lerps, then the 0.4545 gamma."""
    t1 = np.clip((pattern - 0.19) / (0.56 - 0.19), 0, 1)[..., None]
    t2 = np.clip((pattern - 0.56) / (1.0 - 0.56), 0, 1)[..., None]
    return (((grain + (wood - grain) * t1) * (1 - t2) + light * t2)) ** 0.4545


@pytest.mark.parametrize("engine", ["eevee", "cycles"])
def test_realistic_wood_colours_follow_the_pattern(plank, engine):
    scene, node, specs = plank
    layers = helpers.render_layers(scene, engine, "wood_realistic", samples=1)
    colour, pattern = layers["Combined"][..., :3], layers["pattern"]
    if pattern.ndim == 3:
        pattern = pattern[..., 0]
    expected = realistic_palette(pattern, *(np.array(c[:3]) for c in (specs.GRAIN_COLOR, specs.BASE_COLOR,
                                                                        specs.LIGHT_COLOR)))
    error = np.abs(colour - expected)
    print(f"{engine}: pattern {pattern.min():.3f}..{pattern.max():.3f}, max |render - palette| {error.max():.2e}")
    assert pattern.std() > 0.02  # the pattern varies over the board
    assert error.max() < (1e-4 if engine == "cycles" else 5e-3)  # EEVEE's AOV is a half float


def test_realistic_wood_grain_runs_along_z(plank):
    """The fibres run along the object's z (the chapter's 7.8 : 1.17 stretch and the 500 : 1 grain): neighbours
    up the board (z, image rows) are more alike than neighbours across it (x, image columns). The musgrave fBm
    of n1 adds a fine speckle, the same both ways, which anti-aliasing averages."""
    scene, _node, _specs = plank
    luma = helpers.render(scene, "cycles", samples=16, name="wood_grain")[4:-4, 4:-4, :3].mean(axis=-1)
    for lag in (1, 2, 3, 4):  # pixels apart (3 cm each)
        along = 1 - np.corrcoef(luma[lag:].ravel(), luma[:-lag].ravel())[0, 1]
        across = 1 - np.corrcoef(luma[:, lag:].ravel(), luma[:, :-lag].ravel())[0, 1]
        print(f"{lag} px apart: decorrelation across the grain {across:.3f}, along it {along:.3f}")
        assert across > 1.3 * along


def test_realistic_wood_colours_change_the_look(lit_board, applying, registry):
    scene, board = lit_board
    recipe = registry.get("wood_realistic")
    shots = {}
    for name, wood in (("default", None), ("green", (0.05, 0.4, 0.05))):
        applying.apply_recipe(recipe, scene, [board], recipe.resolve({"wood_color": wood} if wood else {}))
        shots[name] = helpers.render(scene, "cycles", samples=2, name=f"wood_realistic_{name}")[..., :3]
    green_shift = (shots["green"] - shots["default"]).mean(axis=(0, 1))
    assert green_shift[1] > 0.05 and green_shift[0] < 0  # more green, less red where the wood colour shows
