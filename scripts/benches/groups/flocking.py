"""sizes: boids, formed steps, neighbours (the mean count within reach); the bakes' frames and count

flocking N, grid        ms per compiled step (the grid) after the flock has formed (300 steps or 30 s), at
                        1,000, 5,000, 20,000 and 100,000 boids
                        anchors: Blender's legacy particle boids (ms per frame_set, the same count), the O(N²)
                        reference (one step); at 100,000 the 100 ms target
flocking N, numpy grid  the numpy fallback (the same grid in numpy); anchor: legacy particle boids
flocking, bake ...      the flocking recipe's bake of 100 frames, 1,000 boids (benches/bakes.py: the figures
                        and anchors of the particles' bake, the simulation process's peak among them)
flocking_skinned, bake ...
                        the skinned birds' bake of 100 frames, 2,000 birds
                        Nothing without numba (the add-on's compiled module unavailable).
"""

from __future__ import annotations

import time

from ..bakes import bake_figures
from ..framework import Context, Figure, timing

ORDER = 90
RECIPES = ("flocking", "flocking_skinned")


FLOCK_COUNTS = (1000, 5000, 20_000, 100_000)
FLOCK_FORMING = 300  # steps before measuring: neighbour counts rise and fall as the flock forms
FLOCK_FORMING_SECONDS = 30.0  # ... or this long, whichever comes first (100,000 boids)


def _legacy_boids(count: int, frames: int = 20) -> float:
    """Seconds per frame_set of Blender's own particle boids, ``count`` of them, after a few frames."""
    import bpy

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    mesh = bpy.data.meshes.new("Emitter")
    mesh.from_pydata([(-10, -10, 0), (10, -10, 0), (10, 10, 0), (-10, 10, 0)], [], [(0, 1, 2, 3)])
    emitter = bpy.data.objects.new("Emitter", mesh)
    scene.collection.objects.link(emitter)
    settings = emitter.modifiers.new("Boids", "PARTICLE_SYSTEM").particle_system.settings
    settings.count, settings.physics_type = count, "BOIDS"
    settings.frame_start = settings.frame_end = 1
    settings.lifetime = 100_000
    scene.frame_end = frames + 10
    for frame in range(1, 6):
        scene.frame_set(frame)
    start = time.perf_counter()
    for frame in range(6, 6 + frames):
        scene.frame_set(frame)
    return (time.perf_counter() - start) / frames


def run(ctx: Context) -> list[Figure]:
    """Flocking ms per step after the flock has formed, compiled (the grid) and the numpy fallback (the same
    grid in numpy), against Blender's legacy particle boids (ms per frame_set, the same count) and the O(N²)
    reference (one step; not at 100,000)."""
    flocking, compiled = ctx.source("addon.sim.flocking"), ctx.source("addon.sim.compiled")
    if not compiled.available():
        return []
    figures = []
    counts = FLOCK_COUNTS if ctx.wants("flocking") else ()  # the flocking recipe's figures (and its bake below)
    for count in counts:
        flock = flocking.initial(count, seed=1)
        compiled.step_flock(flock, 1 / 60)  # compile (or load the cache) first
        start, formed = time.perf_counter(), 0
        while formed < FLOCK_FORMING and time.perf_counter() - start < FLOCK_FORMING_SECONDS:
            compiled.step_flock(flock, 1 / 60)
            formed += 1
        took = ctx.measure(lambda: compiled.step_flock(flock, 1 / 60))
        sizes = {"boids": count, "formed steps": formed,
                 "neighbours": round(float(compiled.flock_sums(flock)[-1].mean()) - 1, 1)}
        if count <= 20_000:
            legacy = _legacy_boids(count)
            figures.append(timing(f"flocking {count}, grid", took, "legacy particle boids", legacy, **sizes))
            fallback = flock.copy()
            numpy_took = ctx.measure(lambda: flocking.step_numpy(fallback, 1 / 60))
            figures.append(timing(f"flocking {count}, numpy grid", numpy_took, "legacy particle boids", legacy,
                                  **sizes))
            reference = flock.copy()
            start = time.perf_counter()
            flocking.step_reference(reference, 1 / 60)
            figures.append(timing(f"flocking {count}, grid", took, "brute force O(N²)", time.perf_counter() - start,
                                  **sizes))
        else:
            figures.append(timing(f"flocking {count}, grid", took, "target 100 ms", 0.100, **sizes))
    if ctx.wants("flocking"):
        figures += bake_figures(ctx, "flocking", {"count": 1000}, point_bytes=24)  # position, heading
    if ctx.wants("flocking_skinned"):
        figures += bake_figures(ctx, "flocking_skinned", {"count": 2000}, point_bytes=28)  # and frame
    return figures
