"""The figures of a simulation recipe's bake (the particles and flocking groups use them)."""

from __future__ import annotations

import os
import shutil
import tempfile
import time

from .framework import Figure, rss_mb, timing

BAKE_FRAMES = 100


def bake_figures(ctx, recipe_id: str, values: dict, point_bytes: int) -> list[Figure]:
    """The recipe's bake of BAKE_FRAMES frames into the .blend: seconds (against numpy writing as many bytes),
    saved-file megabytes (against the baked arrays' own bytes, ``point_bytes`` per point and frame), Blender's
    memory growth while the simulation runs (peak RSS beyond its start; against one frame in the file), and the
    simulation process's peak memory over BAKE_FRAMES frames against its peak over 2 (flat: it holds no more
    frames however long the bake), and the bake's time against the estimate a bake is refused by
    (addon/sim/budget.py: the figure's ratio says how far the estimate is off on this machine)."""
    import bpy

    registry, applying = ctx.source("addon.registry"), ctx.applying()
    recipe = registry.get(recipe_id)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    params = recipe.resolve({**values, "frame_end": BAKE_FRAMES})
    applying.apply_recipe(recipe, scene, [], params)
    short = []  # the last progress line of a 2-frame bake (also the warm-up: numba's cache, the page cache)
    applying.run_bake(recipe, scene, recipe.resolve({**params, "frame_end": 2}), report=short.append)
    base, peak, lines = rss_mb(), [0.0], []

    def report(line):
        peak[0] = max(peak[0], rss_mb())
        lines.append(line)

    start = time.perf_counter()
    applying.run_bake(recipe, scene, params, report=report)
    took = time.perf_counter() - start
    estimate = ctx.source("addon.impl.compute")._estimate(recipe, params)
    folder = tempfile.mkdtemp(prefix="urp_bench_bake_")
    blend = os.path.join(folder, "bake.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    size = os.path.getsize(blend) / 1e6
    shutil.rmtree(folder, ignore_errors=True)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    per_frame = size / BAKE_FRAMES
    sizes = {"frames": BAKE_FRAMES, **values}
    # The anchor of the bake time: writing as many bytes to a file with numpy, frame by frame.
    import numpy as np

    chunk = np.ones(max(int(per_frame * 1e6) // 4, 1), np.float32)
    start = time.perf_counter()
    with tempfile.TemporaryFile() as out:
        for _ in range(BAKE_FRAMES):
            chunk.tofile(out)
        out.flush()
    written = time.perf_counter() - start
    return [
        timing(f"{recipe_id}, bake {BAKE_FRAMES} frames", took, "numpy writing the same bytes", written, **sizes),
        timing(f"{recipe_id}, bake {BAKE_FRAMES} frames against its estimate", took, "the estimate",
               estimate.seconds, **sizes),
        Figure(f"{recipe_id}, .blend size, {BAKE_FRAMES} frames", size, "the baked arrays' bytes",
               values["count"] * point_bytes * BAKE_FRAMES / 1e6, "MB", sizes),
        Figure(f"{recipe_id}, Blender's memory while baking", max(peak[0] - base, 0.0), "one frame in the file",
               per_frame, "MB", sizes),
        *([Figure(f"{recipe_id}, simulation process peak, {BAKE_FRAMES} frames", _peak(lines[-1]),
                  "its peak over 2 frames", _peak(short[-1]), "MB", sizes)] if _peak(lines[-1]) else []),
    ]


def _peak(line: str) -> float | None:
    """The simulation process's peak memory from its progress line ("..., 123 MB peak"), if it gave one."""
    import re

    found = re.search(r"([\d.]+) MB peak", line)
    return float(found.group(1)) if found else None
