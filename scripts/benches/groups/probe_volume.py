"""sizes: probes (the volumes' samples)

probe_volume, build and bake
                        building the demo room and baking every scenario (the 3 m global and the 1 m local
                        volume); anchor: the Cycles reference render of the same view (160 x 90)
probe_volume, GI error baked
                        mean |EEVEE - Cycles| with the global volume alone baked; anchor: the same unbaked
probe_volume, GI error with the leak fix
                        the same with the local volume (the leak fix); anchor: baked (the global volume alone)
probe_volume, GI error APV vs light probes
                        the leak fix's error; anchor: the e-book's light probes (8 probes at the room's corners)
"""

from __future__ import annotations

import pathlib
import shutil
import tempfile

from ..framework import Context, Figure, timing
from ..framework import compat as _compat

ORDER = 70
RECIPES = ("probe_volume",)


def run(ctx: Context) -> list[Figure]:
    """The probe volume demo: building and baking it (both scenarios, the 3 m global and the 1 m local
    volume), and the GI error of EEVEE against a Cycles render of the same view (160 x 90): unbaked, baked
    (the global volume alone), baked with the leak fix (the local volume), and the e-book's light probes
    (8 probes at the room's corners) against the APV volumes."""
    import time

    import bpy
    import numpy as np

    registry, applying = ctx.source("addon.registry"), ctx.applying()
    module = ctx.source("addon.impl.probe_volume")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    recipe = registry.get(RECIPES[0])
    start = time.perf_counter()
    applying.build_demo(recipe, scene, recipe.resolve())  # builds the room and bakes every scenario
    build_and_bake = time.perf_counter() - start
    scene.render.resolution_x, scene.render.resolution_y = 160, 90
    folder = pathlib.Path(tempfile.mkdtemp(prefix="urp_bench_probes_"))  # removed at the end

    def render(engine, samples, name):
        scene.render.engine = engine
        scene.cycles.samples, scene.eevee.taa_render_samples = samples, samples
        scene.render.image_settings.file_format = "OPEN_EXR"
        scene.render.filepath = str(folder / f"{name}.exr")
        bpy.ops.render.render(write_still=True)
        image = bpy.data.images.load(scene.render.filepath)
        pixels = np.array(image.pixels[:], dtype=np.float32).reshape(image.size[1], image.size[0], 4)[..., :3]
        bpy.data.images.remove(image)
        return pixels

    start = time.perf_counter()
    reference = render("CYCLES", 64, "cycles")
    cycles_time = time.perf_counter() - start
    fixed = render(_compat().EEVEE, 16, "fixed")
    local = module.volumes(scene, "LOCAL")
    for ob in local:
        ob.hide_render = True
    leaking = render(_compat().EEVEE, 16, "leaking")
    for ob in module.volumes(scene):
        ob.hide_render = True
    unbaked = render(_compat().EEVEE, 16, "unbaked")
    errors = {name: float(np.abs(image - reference).mean()) for name, image in
              (("unbaked", unbaked), ("baked", leaking), ("baked with the leak fix", fixed))}
    # The e-book's "light probes vs APV": a few probes placed by hand (one at each corner of the room, a
    # 2 x 2 x 2 volume) against the fitted volumes.
    for ob in module.volumes(scene):
        ob.hide_render = True
    sparse = module.light_probes(scene, [ob for ob in scene.objects if ob.type == "MESH" and not ob.animation_data],
                                 recipe.param("samples").default)
    errors["light probes"] = float(np.abs(render(_compat().EEVEE, 16, "sparse") - reference).mean())
    bpy.data.objects.remove(sparse)
    module.set_scenario(scene, "DAY")
    shutil.rmtree(folder, ignore_errors=True)
    probes = sum(ob.data.resolution_x * ob.data.resolution_y * ob.data.resolution_z for ob in module.volumes(scene))
    return [timing("probe_volume, build and bake", build_and_bake, "Cycles reference render", cycles_time,
                   probes=probes),
            Figure("probe_volume, GI error baked", errors["baked"], "unbaked", errors["unbaked"],
                   "mean |EEVEE - Cycles|"),
            Figure("probe_volume, GI error with the leak fix", errors["baked with the leak fix"], "baked",
                   errors["baked"], "mean |EEVEE - Cycles|"),
            Figure("probe_volume, GI error APV vs light probes", errors["baked with the leak fix"],
                   "8 hand-placed probes", errors["light probes"], "mean |EEVEE - Cycles|")]
