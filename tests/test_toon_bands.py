"""The toon ramp's bands (docs/recipes.md#toon_ramp): what a user sees of a ramp they give, in a render, and what the
sidebar, the operator and ``--set bands=...`` take and refuse before anything changes."""

import contextlib
import importlib
import io
import pathlib
import subprocess
import sys

import bpy
import numpy as np
import pytest

import helpers
from conftest import MODULE, _source_registry

# Today's three bands until this parameter (docs/reference-values.md#toon_ramp): ramp values from light levels on.
TODAY = ((0.0, 0.094), (0.118, 0.604), (0.656, 1.0))
FIVE = "0:#201018,0.15:#503028,0.35:#806040,0.55:#b09060,0.75:#f0e0c0"  # tinted, each band brighter in every channel
LUMA = np.array([0.2126, 0.7152, 0.0722])


def _source_toon():
    return importlib.import_module(_source_registry().__name__.rpartition(".addon")[0] + ".node_groups.toon")


def linear(hex_color: str) -> np.ndarray:
    srgb = np.array([int(hex_color[i:i + 2], 16) / 255.0 for i in (1, 3, 5)])
    return np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)


def srgb_bytes(value):
    value = np.asarray(value, dtype=float)
    srgb = np.where(value <= 0.0031308, value * 12.92, 1.055 * np.power(value, 1 / 2.4) - 0.055)
    return np.round(srgb * 255).astype(int)


def sphere_levels(size, margin, thresholds):
    """For helpers.side_lit_sphere at ``size`` px: each pixel's N·L (the sphere's x: the sun lights from +x) and a
    mask of the pixels well inside the sphere and farther than ``margin`` from every threshold."""
    centres = (np.arange(size) + 0.5) / size - 0.5
    x = np.tile(centres * 2.4, (size, 1))  # ortho scale 2.4 across the image, x to the right
    z = -np.tile(centres[:, None] * 2.4, (1, size))
    inside = np.hypot(x, z) < 1.0 - 2.4 / size * 1.5
    away = np.all(np.abs(x[..., None] - np.asarray(thresholds)[None, None, :]) > margin, axis=2)
    return x, inside & away


def flat(stops) -> list[float]:
    """Color Ramp stops [(position, RGBA)] as one list of numbers, to compare with pytest.approx."""
    return [v for position, color in stops for v in (position, *color)]


def band_of(levels, positions):
    """Index of the band each light level falls in (a level below the first stop: the first band)."""
    return np.clip(np.searchsorted(np.asarray(positions), np.clip(levels, 0.0, 1.0), side="right") - 1, 0, None)


# ----------------------------------------------------------------------------------------- what a user sees


@pytest.mark.parametrize("engine", ["cycles", "eevee"])
def test_five_stops_give_five_bands_of_their_colours(fresh, registry, engine):
    scene = fresh
    sphere = helpers.side_lit_sphere(scene, size=64)
    recipe = registry.get("toon_ramp")
    recipe.hooks.apply(scene, [sphere], recipe.resolve({"bands": FIVE}))
    px = helpers.render(scene, engine, samples=4, name="five_bands")[..., :3]
    stops = _source_toon().parse_bands(FIVE)
    positions = [p for p, _c in stops]
    colors = np.array([linear(c) for _p, c in stops])
    nl, mask = sphere_levels(64, 0.05, positions[1:])
    expected = colors[band_of(nl, positions)]  # white base, light colour 1: the band's colour itself
    assert np.abs(px[mask] - expected[mask]).max() < 0.01, "a pixel shows another colour than its band's"
    # Five luminance levels across the sphere, one per band, and nothing in between.
    luma = px[mask] @ LUMA
    found = helpers.levels(luma, tolerance=0.01, min_share=0.01)
    assert np.allclose(found, colors @ LUMA, atol=0.01), found
    assert helpers.share_near(luma, colors @ LUMA, tolerance=0.01) > 0.99


def test_the_default_is_todays_look(fresh, registry):
    """The default bands are today's three bands and thresholds: each pixel of a lit sphere has today's value to
    within the default's sRGB hex (under 0.001), the same byte in an 8-bit picture, and the edges where they were."""
    scene = fresh
    sphere = helpers.side_lit_sphere(scene, size=64)
    recipe = registry.get("toon_ramp")
    recipe.hooks.apply(scene, [sphere], recipe.resolve())
    px = helpers.render(scene, "cycles", samples=4, name="default_bands")[..., :3]
    positions, values = zip(*TODAY)
    nl, mask = sphere_levels(64, 0.05, positions[1:])
    today = np.asarray(values)[band_of(nl, positions)]
    assert np.abs(px[mask] - today[mask, None]).max() < 0.002
    assert (srgb_bytes(px[mask]) == srgb_bytes(today[mask, None])).all(), "an 8-bit pixel differs from today's"
    # Across the equator each band starts where today's did: the first pixel of each band lies past its threshold.
    row = px[32, :, 1]
    for position, value in TODAY[1:]:
        first = next(col for col in range(32, 64) if abs(row[col] - value) < 0.01)
        assert nl[32, first] > position - 2.4 / 64 and nl[32, first - 1] < position + 2.4 / 64, (position, first)


def test_a_ramp_edited_in_the_node_editor_renders_and_applying_writes_bands_again(fresh, registry):
    scene = fresh
    sphere = helpers.side_lit_sphere(scene, size=32)
    recipe = registry.get("toon_ramp")
    recipe.hooks.apply(scene, [sphere], recipe.resolve())
    toon = importlib.import_module(f"{MODULE}.addon.impl.toon")
    spec = importlib.import_module(f"{MODULE}.node_groups.toon")
    ramp = toon.bands_group().nodes["ramp"].color_ramp
    assert flat(toon.ramp_stops(ramp)) == pytest.approx(flat(spec.band_stops(spec.DEFAULT_BANDS)))
    assert ramp.interpolation == "CONSTANT"
    # Edited by hand: the last band green (no darker than the first). Both engines' outputs read this one ramp.
    ramp.elements[-1].color = (0.3, 1.0, 0.3, 1.0)
    px = helpers.render(scene, "cycles", samples=2, name="edited_ramp")
    lit = px[16, 27, :3]  # N·L 0.86: the last band
    assert np.allclose(lit, (0.3, 1.0, 0.3), atol=0.01), lit
    # Applying again writes the ramp from bands, and says it replaced the edit.
    message = recipe.hooks.apply(scene, [sphere], recipe.resolve({"bands": FIVE}))
    assert flat(toon.ramp_stops(ramp)) == pytest.approx(flat(spec.band_stops(FIVE)))
    assert "edited there is replaced" in message and "5 bands" in message, message
    message = recipe.hooks.apply(scene, [sphere], recipe.resolve({"bands": FIVE}))
    assert "replaced" not in message, message


def test_the_saved_file_renders_its_bands_without_the_add_on(fresh, registry, tmp_path):
    scene = fresh
    sphere = helpers.side_lit_sphere(scene, size=32)
    recipe = registry.get("toon_ramp")
    recipe.hooks.apply(scene, [sphere], recipe.resolve({"bands": FIVE}))
    here = helpers.render(scene, "cycles", samples=2, name="saved_bands")
    blend = tmp_path / "bands.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    run = subprocess.run([sys.executable, str(pathlib.Path(__file__).with_name("render_saved_file.py")), str(tmp_path),
                          f"{blend}=cycles"], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    there = helpers.read(tmp_path / "reopened_bands_cycles.exr")
    assert np.abs(there - here).max() < 1e-3
    assert len(np.unique(np.round(here[here[..., 3] > 0.999][:, :3] @ LUMA, 2))) >= 5


# ------------------------------------------------------------------------------- what is taken and refused


def test_the_default_is_written_once_and_is_todays_bands_in_8_bit(source):
    toon = _source_toon()
    param = source.get("toon_ramp").param("bands")
    assert param.type == "STRING" and param.default == toon.DEFAULT_BANDS and param.description
    stops = toon.parse_bands(param.default)
    assert [p for p, _c in stops] == [p for p, _v in TODAY]
    assert [int(srgb_bytes(linear(c))[0]) for _p, c in stops] == [int(srgb_bytes(v)) for _p, v in TODAY]
    assert all(np.abs(linear(c) - v).max() < 0.001 for (_p, c), (_q, v) in zip(stops, TODAY))
    ramp = toon.toon_bands().nodes["ramp"]
    assert ramp.ramp == toon.band_stops(param.default) and ramp.ramp_interpolation == "CONSTANT"


def test_set_bands_on_the_command_line(tmp_path):
    import render

    registry = importlib.import_module(f"{render._package.load().__name__}.addon").load()
    text = " 0:#202030, 0.45:#808080 ,0.8:#FFFFFF"
    args = render.parse(["--recipe", "toon_ramp", "--set", f"bands={text}", "--out", str(tmp_path / "x.png")],
                        registry)
    assert args.params["bands"] == text
    toon = _source_toon()
    assert toon.parse_bands(text) == [(0.0, "#202030"), (0.45, "#808080"), (0.8, "#ffffff")]
    assert toon.parse_bands("0.5:#000000") == [(0.5, "#000000")]  # one stop: one band everywhere
    eight = ",".join(f"{k / 8:g}:#{16 * k:02x}{16 * k:02x}{16 * k:02x}" for k in range(8))
    assert len(toon.parse_bands(eight)) == 8
    linear_stops = toon.band_stops("0:#000000,1:#ff8000")
    assert linear_stops[1][0] == 1.0 and linear_stops[1][1] == pytest.approx((1.0, 0.2158605, 0.0, 1.0))


BAD = [
    ("", "is empty"),
    ("   ", "is empty"),
    ("0:#202030,", "stop 2 ('') is no POSITION:#RRGGBB pair"),
    ("0.5", "is no POSITION:#RRGGBB pair"),
    ("0:#20203", "the colour must be #RRGGBB"),
    ("0:#20203g", "the colour must be #RRGGBB"),
    ("0:202030", "the colour must be #RRGGBB"),
    ("0:red", "the colour must be #RRGGBB"),
    ("half:#202030", "is no number in 0..1"),
    ("nan:#202030", "finite number in 0..1, not nan"),
    ("0:#202030,inf:#ffffff", "finite number in 0..1, not inf"),
    ("1.5:#202030", "in 0..1, not 1.5"),
    ("-0.1:#202030", "in 0..1, not -0.1"),
    ("0:#202030,0.8:#808080,0.45:#ffffff", "positions must increase, and 0.45 is not after 0.8"),
    ("0:#202030,0:#808080", "positions must increase"),
    (",".join(f"{k / 9:.3f}:#{20 * k:02x}{20 * k:02x}{20 * k:02x}" for k in range(9)), "has 9 stops"),
    ("0:#808080,0.5:#404040", "stop 2 (#404040 at 0.5) is darker in red, green, blue"),
    ("0:#202030,0.5:#ffff20", "is darker in blue"),
]


@pytest.mark.parametrize("text, message", BAD, ids=[f"{i}-{m[:24]}" for i, (_t, m) in enumerate(BAD)])
def test_bad_bands_are_refused_with_the_reason(source, text, message):
    recipe = source.get("toon_ramp")
    with pytest.raises(source.ParamError) as refused:
        recipe.resolve({"bands": text})
    assert isinstance(refused.value, ValueError)  # what every caller of resolve refuses as a bad value
    assert message in str(refused.value) and str(refused.value).startswith("bands")
    assert "\n" not in str(refused.value)


@pytest.mark.parametrize("text", ["0:#202030,0.45:#8080", "nan:#000000", "0:#ffffff,0.5:#000000"])
def test_cli_refuses_bad_bands_in_one_line_before_any_work(tmp_path, text):
    import render

    out = tmp_path / "x.png"
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = render.main(["render.py", "--recipe", "toon_ramp", "--engine", "cycles", "--set", f"bands={text}",
                            "--out", str(out)])
    lines = [line for line in stderr.getvalue().splitlines() if line.strip()]
    assert code == 2 and len(lines) == 1 and lines[0].startswith("render.py: error: bands"), stderr.getvalue()
    assert "[1/" not in stdout.getvalue() and not out.exists()


def test_operator_refuses_bad_bands_and_changes_nothing(fresh):
    scene = fresh
    helpers.sun(scene, (0.5, 0, 0))
    ob = helpers.mesh_object(scene, "Ball", "sphere", color=(1, 0, 0))
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob
    with pytest.raises(RuntimeError, match="bands: stop 2"):
        bpy.ops.urp.apply_toon_ramp(bands="0:#202030,0.45:#zz8080")
    assert ob.active_material.name == "Ball" and not bpy.data.node_groups
    assert bpy.ops.urp.apply_toon_ramp(bands=FIVE) == {"FINISHED"}
    toon = importlib.import_module(f"{MODULE}.addon.impl.toon")
    spec = importlib.import_module(f"{MODULE}.node_groups.toon")
    ramp = toon.bands_group().nodes["ramp"].color_ramp
    assert flat(toon.ramp_stops(ramp)) == pytest.approx(flat(spec.band_stops(FIVE)))
