"""The figures of a simulation recipe's bake (the particles and flocking groups use them)."""

from __future__ import annotations

import os
import shutil
import tempfile
import time

from .framework import Figure, rss_mb, timing

BAKE_FRAMES = 100
FIXED_COUNT = 1000  # points in the bake whose peak is the simulation process's fixed cost (the same kernels)


def bake_figures(ctx, recipe_id: str, values: dict, point_bytes: int) -> list[Figure]:
    """The recipe's bake of BAKE_FRAMES frames into the .blend: seconds (against numpy writing as many bytes),
    saved-file megabytes (against the baked arrays' own bytes, ``point_bytes`` per point and frame), Blender's
    memory growth while the simulation runs (peak RSS beyond its start; against one frame in the file), the
    bake's time against the estimate a bake is refused by (addon/sim/budget.py: the figure's ratio says how far
    the estimate is off on this machine), and the simulation process's peak memory (its own: ``memory.peak_mb``)
    over BAKE_FRAMES frames against its peak over 2 (flat: it holds no more frames however long the bake),
    against its fixed cost plus its state and one frame (1: it holds nothing else), and beyond that fixed cost
    against the state and one frame. The fixed cost (Python, numpy, numba, the compiled kernels loaded) is the
    peak of a 2-frame bake of at most FIXED_COUNT points, whose state and frame are a few kB. The peaks are read
    from the progress lines, to the MB: a flock's state and frame (under 1 MB) are below that."""
    import bpy

    registry, applying = ctx.source("addon.registry"), ctx.applying()
    recipe = registry.get(recipe_id)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    params = recipe.resolve({**values, "frame_end": BAKE_FRAMES})
    applying.apply_recipe(recipe, scene, [], params)
    short = []  # the last progress line of a 2-frame bake (also the warm-up: numba's cache, the page cache)
    applying.run_bake(recipe, scene, recipe.resolve({**params, "frame_end": 2}), report=short.append)
    base, grown, lines = rss_mb(), [0.0], []

    def report(line):
        grown[0] = max(grown[0], rss_mb())
        lines.append(line)

    start = time.perf_counter()
    applying.run_bake(recipe, scene, params, report=report)
    took = time.perf_counter() - start
    compute = ctx.source("addon.impl.compute")
    estimate = compute._estimate(recipe, params)
    job = compute._job(recipe, scene, compute.system(scene, recipe_id), params,
                       range(params["frame_start"], params["frame_end"] + 1))
    held = (ctx.source("addon.sim.worker").state_bytes(job) + estimate.frame_bytes) / 2**20  # MB as memory.peak_mb's
    fixed = _fixed_peak(compute, job)
    folder = tempfile.mkdtemp(prefix="urp_bench_bake_")
    blend = os.path.join(folder, "bake.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    size = os.path.getsize(blend) / 1e6
    shutil.rmtree(folder, ignore_errors=True)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    per_frame = size / BAKE_FRAMES
    sizes = {"frames": BAKE_FRAMES, **values}
    peak = _peak(lines[-1])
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
        Figure(f"{recipe_id}, Blender's memory while baking", max(grown[0] - base, 0.0), "one frame in the file",
               per_frame, "MB", sizes),
        *(_peak_figures(recipe_id, peak, _peak(short[-1]), fixed, held, sizes) if peak and fixed else []),
    ]


def _peak_figures(recipe_id, peak, short, fixed, held, sizes) -> list[Figure]:
    """The simulation process's peak (MB) against its peak over 2 frames, its fixed cost plus ``held`` (the state
    and one frame, MB), and beyond its fixed cost against ``held``."""
    sizes = {**sizes, "fixed cost MB": round(fixed), "state and frame MB": round(held, 2)}
    name = f"{recipe_id}, simulation process peak, {BAKE_FRAMES} frames"
    return [Figure(name, peak, "its peak over 2 frames", short, "MB", sizes),
            Figure(name, peak, "fixed cost + state + one frame", fixed + held, "MB", sizes),
            Figure(f"{name}, beyond its fixed cost", max(peak - fixed, 0.0), "state + one frame", held, "MB", sizes)]


def _fixed_peak(compute, job) -> float | None:
    """The simulation process's fixed cost: the peak of ``job`` cut to 2 frames of at most FIXED_COUNT points
    (the same kernels, a state of a few kB), run as the bake runs it."""
    staging = tempfile.mkdtemp(prefix="urp_bench_fixed_")
    small = {**job, "count": min(job["count"], FIXED_COUNT), "frames": job["frames"][:2], "staging": staging}
    if "targets" in job:
        small["targets"] = job["targets"][:2]
    try:
        process, errors = compute._worker(small)
        lines = [line for line in process.stdout if line.startswith("FRAME ")]
        process.wait()
        process.stdout.close()
        errors.close()
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return _peak(lines[-1]) if process.returncode == 0 and lines else None


def _peak(line: str) -> float | None:
    """The simulation process's peak memory from its progress line ("..., 123 MB peak"), if it gave one."""
    import re

    found = re.search(r"([\d.]+) MB peak", line)
    return float(found.group(1)) if found else None
