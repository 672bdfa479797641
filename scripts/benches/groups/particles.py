"""sizes: particles (1,000,000); the bake's frames (100) and count

particles, numpy step   one step of ParticleFun in numpy
                        anchor: the memory floor, the 7 float32 arrays read and written once (56 MB) at the
                        bandwidth of a numpy copy measured here
particles, compiled step
                        the same step compiled (numba, warm); anchor: the memory floor
particles, full frame (step + attribute API)
                        a compiled step plus writing positions and lives into a point cloud
                        anchor: the 15 ms target
particles, bake ...     the recipe's bake of 100 frames (benches/bakes.py): time, .blend size, Blender's
                        memory while baking, the simulation process's own peak (and beyond its fixed cost:
                        Python, numpy, numba, the kernels)
                        anchors: numpy writing the same bytes, the baked arrays' bytes, one frame in the file,
                        its peak over 2 frames, its fixed cost + the state + one frame (the state + one frame)
                        The compiled figures need numba (the add-on's compiled module available).
"""

from __future__ import annotations

from ..bakes import bake_figures
from ..framework import Context, Figure, timing

ORDER = 80
RECIPES = ("particles",)


PARTICLE_COUNT = 1_000_000


def run(ctx: Context) -> list[Figure]:
    """ParticleFun at 1,000,000 particles: ms per step in numpy and compiled (numba, warm), against the memory
    floor: the 7 float32 arrays read and written once (56 MB) at the bandwidth of a numpy copy measured here."""
    import numpy as np

    particles, compiled = ctx.source("addon.sim.particles"), ctx.source("addon.sim.compiled")
    state = particles.initial(PARTICLE_COUNT, seed=1)
    moved = 7 * 4 * PARTICLE_COUNT * 2  # bytes read and written per step
    src, dst = np.ones(moved // 8, np.float32), np.empty(moved // 8, np.float32)  # a copy moving as many bytes
    floor = ctx.measure(lambda: np.copyto(dst, src))
    targets = iter([(np.cos(i / 30), np.sin(i / 30)) for i in range(100_000)])
    figures = [timing("particles, numpy step", ctx.measure(lambda: particles.step_numpy(state, next(targets), 1 / 60)),
                      "memory floor (56 MB moved)", floor, particles=PARTICLE_COUNT)]
    if compiled.available():
        compiled.step_particles(state, (0.0, 0.0), 1 / 60)  # compile (or load the cache) first
        figures.append(timing("particles, compiled step",
                              ctx.measure(lambda: compiled.step_particles(state, next(targets), 1 / 60)),
                              "memory floor (56 MB moved)", floor, particles=PARTICLE_COUNT))
        figures.append(timing("particles, full frame (step + attribute API)", _attribute_frame(ctx, state, targets),
                              "target 15 ms", 0.015, particles=PARTICLE_COUNT))
    figures += bake_figures(ctx, RECIPES[0], {"count": PARTICLE_COUNT}, point_bytes=16)  # position, life
    return figures


def _attribute_frame(ctx, state, targets) -> float:
    """Seconds for a step plus writing positions and lives into a point cloud through the attribute API."""
    import bpy
    import numpy as np

    compiled = ctx.source("addon.sim.compiled")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    mesh = bpy.data.meshes.new("Points")
    mesh.vertices.add(state.count)
    ob = bpy.data.objects.new("Points", mesh)
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    ob.select_set(True)
    bpy.ops.object.convert(target="POINTCLOUD")  # Python cannot resize a point cloud: convert a mesh
    cloud = bpy.context.view_layer.objects.active.data
    position, life = cloud.attributes["position"], cloud.attributes.new("life", "FLOAT", "POINT")
    xyz = np.empty((state.count, 3), np.float32)

    def frame():
        compiled.step_particles(state, next(targets), 1 / 60)
        xyz[:, 0], xyz[:, 1], xyz[:, 2] = state.x, state.y, state.z
        position.data.foreach_set("vector", xyz.ravel())
        life.data.foreach_set("value", state.life)

    return ctx.measure(frame)
