"""A file saved with the recipes renders the same in a fresh process with the add-on absent."""

import subprocess
import sys

import bpy
import OpenImageIO as oiio

import helpers
from conftest import ROOT


def test_saved_file_renders_the_same_without_the_addon(fresh, registry, tmp_path):
    scene = fresh
    from importlib import import_module

    kit = import_module(registry.__name__.rsplit(".", 1)[0] + ".kit")
    shapes, ground = kit.demo_stage(scene)
    sphere, torus, monkey = shapes
    registry.get("toon_ramp").apply(scene, [sphere, ground], registry.get("toon_ramp").resolve())
    registry.get("toon_simple").apply(scene, [torus, monkey], registry.get("toon_simple").resolve({"shades": 4}))
    registry.get("outline_hull").apply(scene, shapes, registry.get("outline_hull").resolve({"thickness": 0.04}))
    helpers.setup(scene, 128, 72)
    scene.render.film_transparent = False
    scene.cycles.samples = 8
    scene.cycles.use_denoising = False
    scene.eevee.taa_render_samples = 8
    settings = scene.render.image_settings
    settings.file_format = "OPEN_EXR"
    settings.color_depth = "32"
    scene.render.use_file_extension = False
    before = {}
    for engine in ("cycles", "eevee"):
        scene.render.engine = helpers.ENGINES[engine]
        scene.render.filepath = str(tmp_path / f"saved_{engine}.exr")
        bpy.ops.render.render(write_still=True)
        before[engine] = scene.render.filepath
    blend = tmp_path / "toon.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))

    run = subprocess.run(
        [sys.executable, str(ROOT / "tests" / "render_saved_file.py"), str(blend), str(tmp_path), "cycles", "eevee"],
        capture_output=True, text=True, timeout=600,
    )
    assert run.returncode == 0 and "RENDERED" in run.stdout, run.stdout[-2000:] + run.stderr[-2000:]
    for engine, path in before.items():
        result = oiio.ImageBufAlgo.compare(
            oiio.ImageBuf(str(tmp_path / f"reopened_{engine}.exr")), oiio.ImageBuf(path), 0.02, 0.02
        )
        # Blender's render tests: per-pixel threshold, and at most 1 % of the pixels over it.
        assert result.nfail <= 0.01 * 128 * 72, (engine, result.nfail, result.maxerror)
