"""Every recipe in the registry, found by itself: its demo renders to a non-flat image matching its reference in
each engine it lists, its groups build idempotently, and its saved demo renders the same without the add-on.

A new recipe gets these tests without editing this file. Budget: about 15 s per recipe on 2 cores (one 128 x 72
render per engine here, one in the add-on-free process, a group build), so twenty recipes stay near 5 minutes.

    UPDATE=1 python -m pytest tests/test_recipes.py   rewrites the reference images on purpose

The references in tests/reference/ are rendered on the current release (REFERENCE_VERSION). Where another
supported version really renders a demo differently (Cycles' sampling pattern changed after 4.5, EEVEE changed
between releases), its own image lies in tests/reference/<version>/ and tests/reference/README.md says why; the
tolerance is the same everywhere. On another version, UPDATE=1 writes an image of its own only where the
current release's does not match, and removes one that is no longer needed.
"""

import os
import pathlib
import subprocess
import sys

import bpy
import numpy as np
import OpenImageIO as oiio
import pytest

import helpers
from conftest import RECIPE_ENGINES, RECIPE_IDS, ROOT

REFERENCE = pathlib.Path(__file__).parent / "reference"
REFERENCE_VERSION = "5.3"  # the release the shared references are rendered on (the README's test platform)
VERSION = "{}.{}".format(*bpy.app.version[:2])
SIZE = (128, 72)
FAIL = 0.06  # per channel, display values
FAIL_PERCENT = 1.5


@pytest.fixture(scope="session")
def demos(urp, registry, kit, tmp_path_factory):
    """Each recipe's demo built once, rendered in each of its engines, saved, and re-rendered in a fresh
    process without the add-on (one process for all, so EEVEE compiles its shaders once)."""
    out = tmp_path_factory.mktemp("demos")
    rendered, blends = {}, []
    for recipe in registry.recipes():
        bpy.ops.wm.read_homefile(use_empty=True)
        scene = bpy.context.scene
        kit.build_demo(recipe, scene, recipe.resolve())
        scene.render.resolution_x, scene.render.resolution_y = SIZE
        scene.render.resolution_percentage = 100
        scene.cycles.samples = 16
        scene.cycles.use_denoising = False
        scene.cycles.seed = 0
        scene.eevee.taa_render_samples = 8
        scene.render.image_settings.file_format = "PNG"
        scene.render.use_file_extension = False
        for engine in recipe.engines:
            scene.render.engine = helpers.ENGINES[engine]
            scene.render.filepath = str(out / f"{recipe.id}_{engine}.png")
            bpy.ops.render.render(write_still=True)
            rendered[recipe.id, engine] = pathlib.Path(scene.render.filepath)
        blend = out / f"{recipe.id}.blend"
        bpy.ops.wm.save_as_mainfile(filepath=str(blend))
        blends.append((blend, recipe.engines))
    jobs = [f"{blend}={','.join(engines)}" for blend, engines in blends]
    run = subprocess.run([sys.executable, str(ROOT / "tests" / "render_saved_file.py"), str(out), *jobs],
                         capture_output=True, text=True, timeout=1200)
    bpy.ops.wm.read_homefile(use_empty=True)
    return rendered, out, run


def _compare(a, b, fail=FAIL):
    return oiio.ImageBufAlgo.compare(oiio.ImageBuf(str(a)), oiio.ImageBuf(str(b)), fail, fail)


def _matches(image, reference) -> bool:
    return _compare(image, reference).nfail <= FAIL_PERCENT / 100 * SIZE[0] * SIZE[1]


@pytest.mark.parametrize("recipe_id, engine", RECIPE_ENGINES)
def test_demo_renders_and_matches_reference(demos, recipe_id, engine):
    rendered, _, _ = demos
    image = rendered[recipe_id, engine]
    pixels = helpers.read(image)[..., :3]
    assert pixels.std() > 0.02 and np.unique(np.round(pixels, 2).reshape(-1, 3), axis=0).shape[0] > 8, \
        "the demo renders a flat image"
    name = f"{recipe_id}_{engine}.png"
    shared, own = REFERENCE / name, REFERENCE / VERSION / name
    reference = own if own.exists() and VERSION != REFERENCE_VERSION else shared
    if os.environ.get("UPDATE") == "1" or not shared.exists():
        if os.environ.get("CI") and not shared.exists():
            pytest.fail(f"missing reference {shared.name}: run UPDATE=1 locally and commit it")
        if VERSION == REFERENCE_VERSION or not shared.exists():
            oiio.ImageBuf(str(image)).write(str(shared))
            pytest.skip(f"wrote {shared.name}")
        if _matches(image, shared):
            own.unlink(missing_ok=True)
            pytest.skip(f"{name} matches the {REFERENCE_VERSION} reference on {VERSION}: no image of its own")
        own.parent.mkdir(exist_ok=True)
        oiio.ImageBuf(str(image)).write(str(own))
        pytest.skip(f"wrote {VERSION}/{name}: say why in tests/reference/README.md")
    result = _compare(image, reference)
    assert _matches(image, reference), (
        f"{result.nfail} pixels differ by more than {FAIL} (max {result.maxerror:.3f}); "
        f"if the change is intended, run UPDATE=1"
    )


@pytest.mark.parametrize("recipe_id, engine", RECIPE_ENGINES)
def test_saved_demo_renders_the_same_without_the_addon(demos, recipe_id, engine):
    rendered, out, run = demos
    assert run.returncode == 0 and "RENDERED" in run.stdout, run.stdout[-2000:] + run.stderr[-2000:]
    result = _compare(out / f"reopened_{recipe_id}_{engine}.png", rendered[recipe_id, engine], 0.02)
    # Blender's render tests: per-pixel threshold, and at most 1 % of the pixels over it.
    assert result.nfail <= 0.01 * SIZE[0] * SIZE[1], (result.nfail, result.maxerror)


@pytest.mark.parametrize("recipe_id", RECIPE_IDS)
def test_groups_build_once_and_again_change_nothing(fresh, registry, builder, recipe_id):
    specs = registry.get(recipe_id).groups()
    first = builder.build_all(specs)
    state = [(g.as_pointer(), builder.fingerprint(g), len(g.nodes)) for g in first]
    names = sorted(bpy.data.node_groups.keys())
    second = builder.build_all(specs)
    assert [(g.as_pointer(), builder.fingerprint(g), len(g.nodes)) for g in second] == state
    assert sorted(bpy.data.node_groups.keys()) == names
    assert all(builder.status(g, s) == "current" for g, s in zip(second, specs))
    [builder.build(s, force=True) for s in specs]  # a forced rebuild reuses the datablocks too
    assert sorted(bpy.data.node_groups.keys()) == names
