"""The ssao recipe in both engines: the darkening of a contact crease the same in EEVEE and Cycles (perspective and
orthographic, each option), URP's split of the light (ambient darkened fully, the lights by Direct Lighting
Strength) and After Opaque (the image × (1 - occlusion)).

Each engine renders the box-on-a-floor scene of tests/test_ssao.py once per camera, with every pass the group
reads, into a multilayer EXR; each option then re-runs the compositor on those passes (the Render Layers node's
links moved to an Image node of the EXR, a 1-sample Cycles render under it), so one EEVEE render serves all
options. The default's replay is checked against its real render first.
"""


import bpy
import numpy as np
import pytest

import helpers
from test_ssao import BOX, box_on_a_floor, luma

SIZE = (64, 44)
# Each option of the recipe once (the default first): both methods of URP's SSAO, the engine's AO pass, After
# Opaque, and the blurs other than the default High.
OPTIONS = {
    "default": {},
    "blue_noise": {"method": "BLUE_NOISE"},
    "engine": {"method": "ENGINE"},
    "after_opaque": {"after_opaque": True},
    "blur_low": {"blur_quality": "LOW"},
    "blur_medium": {"blur_quality": "MEDIUM"},
    "strength_0": {"direct_lighting_strength": 0.0},
}
# EEVEE at 8 samples, a count a user renders at: its Depth pass is then a jittered sample's, not the pixel centre's
# as Cycles' is (compat.EEVEE_DEPTH_PASS_JITTERED; 1 sample gives the centre's, 16 a noisier occlusion:
# docs/performance.md, SSAO in both engines).
SAMPLES = {"eevee": 8, "cycles": 16}


def band(layers):
    """Floor pixels along the box's base, outside it (the crease), rows top first."""
    pos, normal = layers["Position"], layers["Normal"]
    floor = (normal[..., 2] > 0.99) & (np.abs(pos[..., 2]) < 0.01)
    x, y, sx, sy, _ = BOX
    outside = np.maximum(np.abs(pos[..., 0] - x) - sx / 2, np.abs(pos[..., 1] - y) - sy / 2)
    return floor & (outside > 0.0) & (outside < 0.15)


def darkening(image, before, mask):
    """Mean over ``mask`` of 1 - luma(image) / luma(before): what the recipe takes away at the crease."""
    return float((1 - luma(image) / np.maximum(luma(before), 1e-6))[mask].mean())


def _output_name(name):
    return {"Image": "Combined"}.get(name, name)


GEOMETRY = ("Depth", "Normal", "Ambient Occlusion", "AO")  # the passes the occlusion is computed from


def replay(scene, exr, geometry=None):
    """Move every link of the compositor's Render Layers node to an Image node of ``exr`` (its view layer), the
    occlusion's passes (``GEOMETRY``) to one of ``geometry`` if given: the next render composites those passes."""
    tree = helpers.compat.compositor_tree(scene)
    images = {key: bpy.data.images.load(str(path), check_existing=True)
              for key, path in (("light", exr), ("geometry", geometry or exr))}
    for layers in [n for n in tree.nodes if n.bl_idname == "CompositorNodeRLayers"]:
        nodes = {}
        for key, image in images.items():
            nodes[key] = node = tree.nodes.new("CompositorNodeImage")
            node.image = image
            node.layer = "ViewLayer"
        for link in [link for link in tree.links if link.from_node == layers]:
            name = _output_name(link.from_socket.name)
            short = helpers.compat._PASS_NAMES_4.get(name, name)
            node = nodes["geometry" if name in GEOMETRY else "light"]
            out = node.outputs.get(name) or node.outputs.get(short)
            if out is not None:  # EEVEE writes no Indirect pass: the input stays unlinked, 0
                tree.links.new(out, link.to_socket)
        tree.nodes.remove(layers)


def group_node(scene):
    tree = helpers.compat.compositor_tree(scene)
    return tree, next(n for n in tree.nodes if n.bl_idname == "CompositorNodeGroup")


def small(scene, ortho=False):
    box_on_a_floor(scene, ortho)
    scene.render.resolution_x, scene.render.resolution_y = SIZE


def unreplay(scene):
    """The Render Layers node's image back at the head of the chain, the replay's Image nodes gone."""
    tree, node = group_node(scene)
    for stale in [n for n in tree.nodes if n.bl_idname == "CompositorNodeImage" and n.image is not None
                  and n.image.filepath.endswith(".exr")]:
        tree.nodes.remove(stale)
    layers = next(n for n in tree.nodes if n.bl_idname == "CompositorNodeRLayers")
    tree.links.new(layers.outputs["Image"], node.inputs["Image"])


@pytest.fixture
def scenes(fresh, applying, registry):
    """render(engine, ortho, geometry=None) -> {option: (composite, occlusion)}, the passes: each option of OPTIONS
    composited on that engine's passes (rendered at the first call), the occlusion's passes those of the engine
    ``geometry`` if given, and its group's Occlusion output."""
    recipe = registry.get("ssao")
    built, rendered = [], {}

    def apply(**values):
        applying.apply_recipe(recipe, fresh, [], recipe.resolve(values))

    def render(engine, ortho, geometry=None):
        if not built:
            small(fresh, ortho)
            built.append(ortho)
        assert built[0] == ortho
        name = f"engines_{'ortho' if ortho else 'persp'}"
        if engine not in rendered:
            apply(method="ENGINE")  # Radius onto the engines' AO distance: the AO pass Method Engine reads
            apply()
            unreplay(fresh)
            rendered[engine] = helpers.render_layers(fresh, engine, name, samples=SAMPLES[engine])
        exr = helpers._OUT / f"{name}_{engine}.exr"
        other = helpers._OUT / f"{name}_{geometry}.exr" if geometry else None
        results = {}
        for option, values in OPTIONS.items():
            apply(**values)
            replay(fresh, exr, other)
            label = f"{name}_{engine}_{geometry or engine}_{option}"
            image = helpers.render_layers(fresh, "cycles", label, samples=1)["Composite"]
            tree, node = group_node(fresh)
            tree.links.new(node.outputs["Occlusion"], helpers.compat.compositor_output(tree).inputs[0])
            occlusion = helpers.render_layers(fresh, "cycles", f"{label}_occ", samples=1)["Composite"][..., 0]
            results[option] = image, occlusion
        apply()
        unreplay(fresh)
        return results, rendered[engine]

    return render


def old_lit_pass(passes, occlusion, strength=0.901):
    """The lit-pass apply before both engines agreed: direct = Diffuse Direct × colour + Glossy Direct × colour,
    the rest of the image darkened fully (on EEVEE's passes, whose Diffuse Light holds all of it, nearly
    everything counted as direct)."""
    direct = passes["Diffuse Direct"] * passes["Diffuse Color"] + passes["Glossy Direct"] * passes["Glossy Color"]
    image, emission = passes["Combined"][..., :3], passes["Emission"]
    occ = occlusion[..., None]
    return (image - direct - emission) * (1 - occ) + direct * (1 - strength * occ) + emission


def lights(passes, ambient):
    """The lights' share of the image as the group splits it: max(direct + indirect - ambient, 0) × colour for the
    diffuse and the glossy light (no indirect pass in EEVEE: its direct pass holds it)."""
    zero = np.zeros_like(passes["Diffuse Color"])
    out = 0
    for kind in ("Diffuse", "Glossy"):
        light = passes[f"{kind} Direct"] + passes.get(f"{kind} Indirect", zero)
        out = out + np.maximum(light - ambient, 0) * passes[f"{kind} Color"]
    return out


@pytest.mark.parametrize("ortho", [False, True], ids=["perspective", "orthographic"])
def test_the_crease_darkens_alike_in_both_engines_for_every_option(scenes, ortho):
    """The crease darkens alike in both engines, every option, within 0.03: on each engine's own passes, and with
    the same occlusion (EEVEE's light passes, its Diffuse Light holding direct and indirect light, composited with
    the occlusion of Cycles' Depth, Normal and AO passes) within 0.005. Cycles filters its Normal pass over the
    pixel, EEVEE does not; the group guides its High blur by one surface's normal per pixel and makes the normal
    unit length, so that both read alike (docs/performance.md, SSAO in both engines)."""
    cycles, passes_c = scenes("cycles", ortho)
    own, passes_e = scenes("eevee", ortho)
    eevee, _ = scenes("eevee", ortho, geometry="cycles")
    crease = band(passes_c) & band(passes_e)
    assert crease.sum() > 10
    before_c, before_e = passes_c["Combined"], passes_e["Combined"]
    # The default's replay is its real render.
    for engine, passes, results in (("cycles", passes_c, cycles), ("eevee", passes_e, own)):
        assert np.abs(results["default"][0][..., :3] - passes["Composite"][..., :3]).max() < 1e-4, engine
    print(f"\n{'orthographic' if ortho else 'perspective'}: crease darkening, {crease.sum()} pixels")
    found = {}
    for option in OPTIONS:
        occ = cycles[option][1]
        assert np.abs(eevee[option][1] - occ).max() < 1e-5  # the same occlusion
        dark_c = darkening(cycles[option][0], before_c, crease)
        dark_e = darkening(eevee[option][0], before_e, crease)
        dark_own = darkening(own[option][0], before_e, crease)
        line = (f"  {option:12s} cycles {dark_c:.3f}, eevee {dark_e:.3f} (|diff| {abs(dark_c - dark_e):.3f}); "
                f"eevee on its own passes {dark_own:.3f}")
        if not OPTIONS[option].get("after_opaque"):
            strength = OPTIONS[option].get("direct_lighting_strength", 0.901)
            old_c = darkening(old_lit_pass(passes_c, occ, strength), before_c, crease)
            old_e = darkening(old_lit_pass(passes_e, occ, strength), before_e, crease)
            line += f"; before: cycles {old_c:.3f}, eevee {old_e:.3f} (|diff| {abs(old_c - old_e):.3f})"
        print(f"{line}; occlusion {occ[crease].mean():.3f}, eevee's own {own[option][1][crease].mean():.3f}")
        found[option] = dark_c, dark_e, dark_own
    for option, (dark_c, dark_e, dark_own) in found.items():
        assert dark_c > 0.04 and dark_e > 0.04 and dark_own > 0.04, option  # the crease darkens
        assert abs(dark_c - dark_e) < 0.005, option
        # On each engine's own passes: Cycles' Normal pass is filtered over the pixel (a crease pixel's normal
        # blends the floor's and the wall's: compat.CYCLES_FILTERS_NORMAL_PASS), EEVEE's Depth pass at 8 samples is
        # a jittered sample's (compat.EEVEE_DEPTH_PASS_JITTERED). Method Engine reads each engine's AO pass, and
        # 4.5's EEVEE occludes a crease about half as much as 5.x's (compat.EEVEE_AO_PASS_CREASE_LIKE_CYCLES).
        if option == "engine" and not helpers.compat.EEVEE_AO_PASS_CREASE_LIKE_CYCLES:
            continue
        assert abs(dark_own - dark_c) < 0.03, option


def test_after_opaque_multiplies_the_image_and_the_lit_pass_spares_the_lights(scenes, fresh):
    """After Opaque: the composite is the image × (1 - occlusion), the group's own Occlusion output, within 1e-4.
    The lit pass: ambient darkened fully, the lights by Direct Lighting Strength; at Strength 0 a sunlit crease
    keeps its sunlight, which After Opaque darkens."""
    results, passes = scenes("cycles", False)
    image, occlusion = results["after_opaque"]
    before = passes["Combined"][..., :3]
    expected = before * (1 - occlusion[..., None])
    assert occlusion.max() > 0.2
    assert np.abs(image[..., :3] - expected).max() < 1e-4
    assert np.abs(image[..., 3] - passes["Combined"][..., 3]).max() < 1e-6
    # The lit pass's formula, on the same passes: the lights' share spared by 1 - Strength.
    background = fresh.world.node_tree.nodes["Background"].inputs
    ambient = np.array(background["Color"].default_value[:3]) * background["Strength"].default_value
    lit, occ = lights(passes, ambient), results["default"][1][..., None]
    emission = passes["Emission"]
    want = (before - emission - lit) * (1 - occ) + lit * (1 - 0.901 * occ) + emission
    assert np.abs(results["default"][0][..., :3] - want).max() < 1e-3
    # Direct Lighting Strength 0: a sunlit crease keeps its sunlight in the lit pass; After Opaque darkens it.
    crease = band(passes) & (luma(lit) > 0.3 * luma(before))
    assert crease.sum() > 5
    spared, occ = results["strength_0"][0][..., :3], results["strength_0"][1][..., None]
    assert np.abs(spared - ((before - emission - lit) * (1 - occ) + lit + emission)).max() < 1e-3
    lit_dark, opaque_dark = darkening(spared, passes["Combined"], crease), darkening(image, passes["Combined"], crease)
    print(f"\nsunlit crease ({crease.sum()} pixels), Strength 0: the lit pass darkens {lit_dark:.3f}, After Opaque "
          f"{opaque_dark:.3f}")
    assert opaque_dark > 1.5 * lit_dark and opaque_dark > lit_dark + 0.01
