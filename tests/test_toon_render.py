"""What a user sees: toon bands, cast shadows in the darkest band, an outline rim, in EEVEE and Cycles.

The toon ramp's own bands (a ramp the user gives): tests/test_toon_bands.py."""

import importlib
import math

import bpy
import numpy as np
import pytest

import helpers
from conftest import MODULE

ENGINES = ["cycles", "eevee"]


def sphere_values(pixels):
    """Brightness of the sphere's fully covered pixels (edge pixels mix with the background)."""
    mask = pixels[..., 3] > 0.999
    return pixels[..., 0][mask]


@pytest.mark.parametrize("engine", ENGINES)
def test_toon_simple_shows_shades_levels_and_no_gradient(fresh, registry, engine):
    scene = fresh
    sphere = helpers.side_lit_sphere(scene)
    recipe = registry.get("toon_simple")
    counts = {}
    for shades in (3, 5):
        recipe.hooks.apply(scene, [sphere], recipe.resolve({"shades": shades}))
        values = sphere_values(helpers.render(scene, engine, samples=4, name=f"simple{shades}"))
        expected = [k / shades for k in range(shades + 1)]
        # Unity's graph: level = round(remap(N·L) * Shades) / Shades. Lit levels are the non-black ones.
        assert helpers.share_near(values, expected) > 0.9, "smooth gradient between the toon steps"
        lit = [v for v in helpers.levels(values, min_share=0.03) if v > 0.5 / shades]
        assert np.allclose(lit, expected[1:], atol=0.02), (shades, lit)
        counts[shades] = len(lit)
    assert counts == {3: 3, 5: 5}


def _band_colors(spec, bands):
    """The linear RGB of each band of ``bands`` text (node_groups/toon.py)."""
    return [np.array(color[:3]) for _position, color in spec.band_stops(bands)]


# The default, and a tinted ramp: shadows fall in the first, darkest band whatever the ramp.
RAMPS = {"default": None, "tinted": "0:#3a2850,0.3:#8a6a9a,0.7:#f0e0d0"}


@pytest.mark.parametrize("ramp", RAMPS)
@pytest.mark.parametrize("engine", ENGINES)
def test_toon_ramp_cast_shadow_in_darkest_band(fresh, registry, engine, ramp):
    scene = fresh
    ground, ball = helpers.ball_over_ground(scene, sun_color=(1.0, 0.9, 0.8))
    recipe = registry.get("toon_ramp")
    params = recipe.resolve({"bands": RAMPS[ramp]} if RAMPS[ramp] else {})
    recipe.hooks.apply(scene, [ground, ball], params)
    samples = 16 if engine == "cycles" else 4  # EEVEE's samples cost seconds each here; its jitter repeats
    px = helpers.render(scene, engine, samples=samples, name=f"ramp_{ramp}")
    spec = importlib.import_module(f"{MODULE}.node_groups.toon")
    colors = _band_colors(spec, params["bands"])
    first, last = colors[0], colors[-1]
    assert all((c >= first).all() for c in colors) and not np.allclose(first, last)

    def at(x, y):  # world x, y on the ground -> pixel (the camera sees x, y in [-3, 3])
        return px[int((3 - y) / 6 * 96), int((x + 3) / 6 * 96), :3]

    light = np.array([1.0, 0.9, 0.8])  # colour x strength / pi
    base = np.array([0.8, 0.8, 0.8])
    # Ground N·L = cos 30° = 0.87: the last band. The ball's shadow falls 1.5 tan 30° = 0.87 along +y.
    lit = at(2.0, -2.0)
    shadow = at(0.0, 1.1)
    assert np.allclose(lit, base * light * last, atol=0.03), lit
    assert np.allclose(shadow, base * light * first, atol=0.015), shadow
    # Around the ball the ground shows the lit band and the shadow band only: no gradient, no middle band.
    yy, xx = np.mgrid[0:96, 0:96] + 0.5
    ground_px = px[..., 1][np.hypot(xx - 48, yy - 48) > 9]
    bands = base[1] * light[1] * np.array([first[1], last[1]])
    assert helpers.share_near(ground_px, bands) > 0.97
    assert helpers.share_near(ground_px, bands[:1]) > 0.01, "no shadow on the ground"


def _outline_scene(scene, registry, thickness, engine):
    sphere = helpers.mesh_object(scene, "Sphere", "sphere")
    mat = helpers.compat.new_material("White")
    tree = mat.node_tree
    tree.nodes.clear()
    emit = tree.nodes.new("ShaderNodeEmission")
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    tree.links.new(emit.outputs[0], out.inputs[0])
    sphere.data.materials.append(mat)
    helpers.black_world(scene)
    helpers.sun(scene, (math.radians(45), 0, math.radians(30)))
    helpers.ortho_camera(scene, (0, -10, 0), (math.radians(90), 0, 0), 4.0)
    helpers.setup(scene, 160, 160)  # 40 px per object unit
    plain = helpers.render(scene, engine, samples=4, name="no_outline")
    recipe = registry.get("outline_hull")
    recipe.hooks.apply(scene, [sphere], recipe.resolve({"thickness": thickness}))
    return sphere, plain, helpers.render(scene, engine, samples=4, name="outline")


@pytest.mark.parametrize("engine", ENGINES)
def test_outline_hull_rim_width_matches_thickness(fresh, registry, engine):
    thickness = 0.1
    sphere, plain, outlined = _outline_scene(fresh, registry, thickness, engine)
    px_per_unit = 40.0
    r_plain = math.sqrt((plain[..., 3] > 0.5).sum() / math.pi)
    r_outlined = math.sqrt((outlined[..., 3] > 0.5).sum() / math.pi)
    assert r_outlined - r_plain == pytest.approx(thickness * px_per_unit, abs=0.6)

    yy, xx = np.mgrid[0:160, 0:160] + 0.5
    r = np.hypot(xx - 80, yy - 80)
    # Cycles' pixel filter is 1.5 px wide: a pixel nearer the silhouette than that mixes in what lies beyond it.
    rim = (r > r_plain + 1.5) & (r < r_outlined - 1.5)
    assert outlined[rim][:, 3].min() > 0.95 and outlined[rim][:, :3].max() < 0.05, "rim is not solid black"
    face = r < r_plain - 2
    assert np.abs(outlined[face] - plain[face]).max() < 0.02, "the outline shows across the object's face"
    # The mesh itself is untouched: the shell exists only in the evaluated mesh.
    assert len(sphere.data.vertices) == 64 * 31 + 2
    evaluated = sphere.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    assert len(evaluated.vertices) == 2 * len(sphere.data.vertices)


@pytest.mark.parametrize("engine", ENGINES)
def test_outline_shell_casts_no_shadow(fresh, registry, engine):
    scene = fresh
    ground, ball = helpers.ball_over_ground(scene)
    ramp = registry.get("toon_ramp")
    ramp.hooks.apply(scene, [ground, ball], ramp.resolve())
    samples = 16 if engine == "cycles" else 4  # EEVEE's samples cost seconds each here; its jitter repeats
    without = helpers.render(scene, engine, samples=samples, name="shell_off")
    outline = registry.get("outline_hull")
    outline.hooks.apply(scene, [ball], outline.resolve({"thickness": 0.1}))
    with_outline = helpers.render(scene, engine, samples=samples, name="shell_on")
    yy, xx = np.mgrid[0:96, 0:96] + 0.5
    beyond_rim = np.hypot(xx - 48, yy - 48) > (0.5 + 0.1) / 6 * 96 + 1
    changed = np.abs(with_outline - without)[..., :3].max(axis=2)[beyond_rim] > 0.1
    # The ball's shadow on the ground keeps its size: the shell is transparent to shadow rays.
    assert changed.mean() < 0.005, f"{changed.sum()} ground pixels changed"


def test_toon_keeps_the_original_base_color_texture(fresh, registry):
    scene = fresh
    sphere = helpers.side_lit_sphere(scene, size=64)
    image = bpy.data.images.new("Leaf", 8, 8)
    image.pixels.foreach_set(np.tile([0.1, 0.8, 0.2, 1.0], 64).astype(np.float32))
    image.pack()
    mat = helpers.compat.new_material("Leaf")
    tex = mat.node_tree.nodes.new("ShaderNodeTexImage")
    tex.image = image
    mat.node_tree.links.new(tex.outputs["Color"], mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
    sphere.data.materials.append(mat)
    recipe = registry.get("toon_simple")
    recipe.hooks.apply(scene, [sphere], recipe.resolve())
    px = helpers.render(scene, "cycles", samples=4, name="textured")
    brightest = px[px[..., 3] > 0.999][:, :3]
    brightest = brightest[brightest.sum(axis=1) > 0.9 * brightest.sum(axis=1).max()]
    # The lit band shows the texture's colour: its sRGB pixels, linearised as Blender reads them.
    srgb = np.array(image.pixels[:3])
    linear = np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)
    assert np.allclose(np.median(brightest, axis=0), linear, atol=0.02)


def _lit_side(px):
    """-1 when the brightest pixels are on the image's left half, +1 when on the right."""
    bright = (px[..., 0] > 0.9) & (px[..., 3] > 0.999)
    cols = np.nonzero(bright)[1]
    return int(np.sign(cols.mean() - px.shape[1] / 2))


def test_toon_follows_the_strongest_sun_live(fresh, registry):
    scene = fresh
    sphere = helpers.side_lit_sphere(scene, size=64)  # a strength-pi sun lighting from +x (image right)
    strong = helpers.sun(scene, (0.0, math.radians(-90), 0.0), strength=5.0)  # lights from -x (image left)
    recipe = registry.get("toon_simple")
    recipe.hooks.apply(scene, [sphere], recipe.resolve())
    assert _lit_side(helpers.render(scene, "cycles", samples=2, name="strongest")) == -1
    # The light direction is driven: turning the sun turns the bands, with no re-apply.
    strong.rotation_euler = (0.0, math.radians(90), 0.0)
    assert _lit_side(helpers.render(scene, "cycles", samples=2, name="turned")) == 1
