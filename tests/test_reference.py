"""Each recipe's demo scene against a small reference image, per engine, compared like Blender's render
tests (OpenImageIO compare: per-pixel threshold, allowed failing fraction).

    UPDATE=1 python -m pytest tests/test_reference.py   rewrites the references on purpose
"""

import os
import pathlib

import bpy
import OpenImageIO as oiio
import pytest

import helpers

REFERENCE = pathlib.Path(__file__).parent / "reference"
FAIL = 0.06  # per channel, display values
FAIL_PERCENT = 1.5


def _cases():
    # Listed here because parametrisation happens before the add-on is installed; the test checks the registry.
    return [("toon_simple", "eevee"), ("toon_simple", "cycles"), ("toon_ramp", "eevee"), ("toon_ramp", "cycles"),
            ("outline_hull", "eevee"), ("outline_hull", "cycles")]


@pytest.mark.parametrize("recipe_id, engine", _cases())
def test_demo_matches_reference(fresh, registry, tmp_path, recipe_id, engine):
    recipe = registry.get(recipe_id)
    assert engine in recipe.engines
    scene = fresh
    recipe.build_demo(scene, recipe.resolve())
    scene.render.resolution_x, scene.render.resolution_y = 128, 72
    scene.render.engine = helpers.ENGINES[engine]
    scene.cycles.samples = 16
    scene.cycles.use_denoising = False
    scene.eevee.taa_render_samples = 8
    scene.render.image_settings.file_format = "PNG"
    scene.render.filepath = str(tmp_path / f"{recipe_id}_{engine}.png")
    scene.render.use_file_extension = False
    bpy.ops.render.render(write_still=True)
    reference = REFERENCE / f"{recipe_id}_{engine}.png"
    if os.environ.get("UPDATE") == "1" or not reference.exists():
        if os.environ.get("CI") and not reference.exists():
            pytest.fail(f"missing reference {reference.name}: run UPDATE=1 locally and commit it")
        oiio.ImageBuf(scene.render.filepath).write(str(reference))
        pytest.skip(f"wrote {reference.name}")
    result = oiio.ImageBufAlgo.compare(oiio.ImageBuf(scene.render.filepath), oiio.ImageBuf(str(reference)),
                                       FAIL, FAIL)
    assert result.nfail <= FAIL_PERCENT / 100 * 128 * 72, (
        f"{result.nfail} pixels differ by more than {FAIL} (max {result.maxerror:.3f}); "
        f"if the change is intended, run UPDATE=1"
    )
