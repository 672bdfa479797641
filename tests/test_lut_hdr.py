"""LUT colour grading's HDR mode (Grading Mode HDR): the LUT grades the scene-linear image encoded as ACEScc (Academy
S-2014-003, on AP1 primaries), so highlights above 1 keep their grade where LDR clips them; an identity LUT changes
nothing; a grade equals a numpy reference (AP1, ACEScc encode, colour-science's trilinear, decode); Export LUT's
HDR LUT, read back in HDR mode, grades the same.

The compositor runs on a float image (no Render Layers node, no samples), 16 x 16, read back from the EXR it writes
in scene linear (an EXR is written without the view transform).
"""

import importlib
import os

import bpy
import colour
import numpy as np
import pytest

import helpers

SIZE = 16


@pytest.fixture(scope="module")
def recipe_module(urp):
    return importlib.import_module(urp.__name__ + ".addon.impl.lut")


@pytest.fixture(scope="module")
def config(ociomod):
    """Blender's own OpenColorIO config, through the OpenColorIO Blender ships."""
    ocio = ociomod.module()
    path = os.path.join(bpy.utils.system_resource("DATAFILES"), "colormanagement", "config.ocio")
    return ocio, ocio.Config.CreateFromFile(path)


def _convert(config, rgb, src, dst):
    ocio, cfg = config
    out = np.ascontiguousarray(rgb, dtype=np.float32).reshape(-1, 3).copy()
    cfg.getProcessor(src, dst).getDefaultCPUProcessor().applyRGB(out)
    return out.reshape(np.shape(rgb)).astype(np.float64)


# ACEScc as Academy S-2014-003 writes it (sections 4.4, 4.5), written here apart from the add-on's.
def _acescc(lin):
    lin = np.asarray(lin, dtype=np.float64)
    with np.errstate(divide="ignore"):
        return np.where(lin <= 0, (np.log2(2.0**-16) + 9.72) / 17.52,
                        np.where(lin < 2.0**-15, (np.log2(2.0**-16 + np.maximum(lin, 0) * 0.5) + 9.72) / 17.52,
                                 (np.log2(np.maximum(lin, 1e-30)) + 9.72) / 17.52))


def _acescc_inverse(cc):
    cc = np.asarray(cc, dtype=np.float64)
    return np.where(cc <= (9.72 - 15) / 17.52, (2.0 ** (cc * 17.52 - 9.72) - 2.0**-16) * 2.0,
                    np.where(cc < (np.log2(65504) + 9.72) / 17.52, 2.0 ** (cc * 17.52 - 9.72), 65504.0))


def _reference(config, table, linear, contribution):
    """The HDR grade in numpy: Rec.709 linear -> AP1 -> ACEScc, colour-science's trilinear over ACEScc [0, 1]
    (plus how far a colour lies beyond it: the grade goes on past the LUT's edges), lerped by contribution in
    ACEScc, decoded, back to Rec.709."""
    cc = _acescc(_convert(config, linear, "Linear Rec.709", "ACEScg"))
    inside = np.clip(cc, 0.0, 1.0)
    looked = colour.LUT3D(table).apply(inside, interpolator=colour.algebra.table_interpolation_trilinear)
    graded = cc + contribution * (looked + (cc - inside) - cc)
    return _convert(config, _acescc_inverse(graded), "ACEScg", "Linear Rec.709")


def _image():
    """16 x 16 scene-linear colours: greys 2.0 and 6.0 (the highlights), a grey ramp from 0 to 8 stops above 1,
    darks down to 0, and random colours up to 4."""
    rng = np.random.default_rng(5)
    linear = rng.random((SIZE, SIZE, 3)) * 4.0
    linear[0, :8] = 2.0
    linear[0, 8:] = 6.0
    linear[1] = np.geomspace(1e-4, 256.0, SIZE)[:, None]
    linear[2, :4] = 0.0
    linear[2, 4:] = np.geomspace(1e-6, 1e-2, SIZE - 4)[:, None]
    return linear


def _image_scene(scene, linear, tmp_path):
    path = tmp_path / "input.exr"
    helpers.write_exr(path, linear[::-1])  # file rows top first, Blender rows bottom first
    image = bpy.data.images.load(str(path))
    tree = helpers.compat.new_compositor_tree(scene, "User Compositing")
    source = tree.nodes.new("CompositorNodeImage")
    source.image = image
    tree.links.new(source.outputs["Image"], helpers.compat.compositor_output(tree).inputs[0])
    helpers.setup(scene, SIZE, SIZE)
    scene.render.film_transparent = False


def _grade(scene, applying, registry, values, name):
    recipe = registry.get("lut_grading")
    applying.apply_recipe(recipe, scene, [], recipe.resolve(values))
    return helpers.render(scene, "cycles", samples=1, name=name)[::-1, :, :3]


def test_acescc_formula_is_blenders_acescc_colour_space(config):
    """The spec's formula (as the group computes it) against Blender's own ACEScc colour space, where its config
    has one (5.2, 5.3: compat.ACESCC_COLOR_SPACE; 4.5 has ACEScg only)."""
    linear = np.concatenate([np.geomspace(1e-5, 6e4, 200), [0.0, 2.0, 6.0]])[:, None].repeat(3, axis=1)
    linear[:, 1] *= 0.7
    ap1 = _convert(config, linear, "Linear Rec.709", "ACEScg")
    assert np.abs(_acescc_inverse(_acescc(ap1)) / np.maximum(ap1, 1e-30) - 1)[ap1 > 0].max() < 1e-12
    if helpers.compat.ACESCC_COLOR_SPACE is None:
        assert helpers.compat.ACESCC_COLOR_SPACE not in [s.getName() for s in config[1].getColorSpaces()]
        pytest.skip("this Blender's OpenColorIO config has no ACEScc colour space (4.5)")
    ocio_cc = _convert(config, linear, "Linear Rec.709", helpers.compat.ACESCC_COLOR_SPACE)
    print(f"ACEScc formula vs OpenColorIO: max difference {np.abs(ocio_cc - _acescc(ap1)).max():.2e}")
    assert np.abs(ocio_cc - _acescc(ap1)).max() < 1e-5


def test_highlights_keep_their_grade_in_hdr_and_clip_in_ldr(fresh, applying, registry, tmp_path):
    linear = _image()
    _image_scene(fresh, linear, tmp_path)
    ldr = _grade(fresh, applying, registry, {"look": "NIGHT", "contribution": 1.0}, "ldr")
    assert fresh.view_settings.view_transform == "Standard"
    hdr = _grade(fresh, applying, registry, {"look": "NIGHT", "contribution": 1.0, "grading_mode": "HDR"}, "hdr")
    assert fresh.view_settings.view_transform == helpers.compat.HDR_VIEW_TRANSFORM  # Standard clips: given AgX
    two, six = hdr[0, 0], hdr[0, -1]
    print(f"HDR Night: 2.0 -> {np.round(two, 4)}, 6.0 -> {np.round(six, 4)}; LDR: {np.round(ldr[0, 0], 4)}, "
          f"{np.round(ldr[0, -1], 4)}")
    assert (six > 1.5 * two).all() and (two > 0).all()  # distinct, in their order: the grade kept above 1
    assert np.abs(hdr[0, :8] - two).max() < 1e-5 and np.abs(hdr[0, 8:] - six).max() < 1e-5
    assert np.abs(two - linear[0, 0]).max() > 0.1  # the look did grade them (darker, bluer)
    assert np.abs(ldr[0, 0] - ldr[0, -1]).max() < 1e-5  # LDR: both clip to display white, then one colour
    ramp = hdr[1].sum(axis=-1)
    assert (np.diff(ramp) > 0).all()  # the grey ramp up to 256 stays in order through the HDR grade


def test_identity_lut_in_hdr_changes_nothing(fresh, applying, registry, tmp_path):
    linear = _image()
    _image_scene(fresh, linear, tmp_path)
    fresh.view_settings.view_transform = "Filmic"  # a view transform that maps highlights is kept
    graded = _grade(fresh, applying, registry, {"look": "NEUTRAL", "contribution": 1.0, "grading_mode": "HDR"},
                    "identity")
    assert fresh.view_settings.view_transform == "Filmic"
    error = np.abs(graded - linear)
    relative = (error / np.maximum(linear, 1.0)).max()
    print(f"identity in HDR: max abs error {error.max():.2e} (at {linear.reshape(-1, 3)[error.max(-1).argmax()]}), "
          f"relative {relative:.2e}; up to 8: {error[linear.max(-1) <= 8].max():.2e}; at 2.0 and 6.0: "
          f"{error[0, 0].max():.2e}, {error[0, -1].max():.2e}")
    assert error[linear.max(-1) <= 8].max() <= 1e-4  # the highlights 2.0 and 6.0 among them
    assert relative <= 1e-4  # up to 256: float32's log and exp, a few of its steps


def _smooth_table(size=17):
    """A smooth non-trivial grade of ACEScc values: a cross-channel wave and a lift, mostly inside [0, 1]."""
    rng = np.random.default_rng(3)
    table = colour.LUT3D.linear_table(size)
    phases = rng.random((3, 2)) * 2 * np.pi
    for c in range(3):
        table[..., c] += 0.06 * np.sin(2 * np.pi * table[..., (c + 1) % 3] + phases[c, 0]) * np.cos(
            np.pi * table[..., (c + 2) % 3] + phases[c, 1]) - 0.03
    return table


def test_hdr_grade_matches_a_numpy_reference(fresh, applying, registry, config, tmp_path):
    table = _smooth_table()
    path = tmp_path / "acescc.cube"
    colour.io.write_LUT(colour.LUT3D(table, name="ACEScc wave"), str(path))
    linear = _image()
    _image_scene(fresh, linear, tmp_path)
    graded = _grade(fresh, applying, registry, {"lut": str(path), "grading_mode": "HDR"}, "numpy")
    expected = _reference(config, table, linear, contribution=0.743)  # the default Contribution
    error = np.abs(graded - expected)
    bright = expected.max(-1) > 8  # the ramp's top, up to 256: relative there
    print(f"HDR grade vs numpy: max abs error {error[~bright].max():.2e} (up to 8), relative "
          f"{(error / expected.clip(1e-6))[bright].max():.2e} above; 2.0 -> {np.round(graded[0, 0], 4)}, "
          f"6.0 -> {np.round(graded[0, -1], 4)}")
    assert error[~bright].max() <= 1e-3
    assert (error / expected.clip(1e-6))[bright].max() <= 1e-3
    assert np.abs(expected - linear).max() > 0.05  # the LUT does change the image


@pytest.mark.parametrize("ext", ["cube", "exr"])
def test_export_lut_in_hdr_reads_back_as_the_same_grade(fresh, applying, registry, recipe_module, lutmod, tmp_path,
                                                        ext):
    path = tmp_path / f"night_hdr.{ext}"
    assert bpy.ops.urp.export_lut(filepath=str(path), look="NIGHT", size="32", grading_mode="HDR") == {"FINISHED"}
    table = lutmod.look_table("NIGHT", 32, "HDR")
    assert np.abs(recipe_module.read_table(str(path)) - table).max() < 1e-6
    assert table.min() < 0.0  # an ACEScc table, beyond what a display LUT holds
    if ext == "cube":
        assert "ACEScc in, ACEScc out" in path.read_text().splitlines()[0]  # the encoding, named in its comment
    linear = _image()
    _image_scene(fresh, linear, tmp_path)
    look = _grade(fresh, applying, registry, {"look": "NIGHT", "grading_mode": "HDR"}, "look")
    read = _grade(fresh, applying, registry, {"lut": str(path), "grading_mode": "HDR"}, "read")
    error = (np.abs(read - look) / np.maximum(look, 1.0)).max()
    print(f"HDR Night .{ext} round trip: max difference {error:.2e} (relative above 1)")
    assert error <= 1e-4


def test_an_hdr_lut_is_not_written_to_an_8_bit_png(fresh, tmp_path):
    path = tmp_path / "night_hdr.png"
    with pytest.raises(RuntimeError, match=r"night_hdr\.png: the HDR LUT's ACEScc values .* \.exr"):
        bpy.ops.urp.export_lut(filepath=str(path), look="NIGHT", size="32", grading_mode="HDR")
    assert not path.exists()
    neutral = tmp_path / "neutral_hdr.png"  # the identity holds [0, 1]: it may be an 8-bit strip
    assert bpy.ops.urp.export_lut(filepath=str(neutral), look="NEUTRAL", size="16", grading_mode="HDR") == {"FINISHED"}
