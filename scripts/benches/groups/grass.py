"""sizes: blades (--blades N, 62,500 by default: the chapter's field)

objects, ...            the blades as separate objects, each with its own copy of the blade mesh (Unity:
                        a prefab instantiated per blade): create, evaluate (depsgraph), memory (RSS growth),
                        Cycles 64 x 64 at 1 sample
linked duplicates, ...  the same with every object sharing one mesh
                        anchors: the same figure for geometry-node instances (the recipe's modifier)
instances, re-evaluate  the instancer evaluated again (a parameter changed, or a frame of wind)
                        anchor: the target, 1 s (for 1,000,000 blades)
instances, memory       the RSS growth of the instanced field
                        anchor: 64 bytes per blade, the 4 x 4 float transform every instance stores
                        Each way runs in a fresh process of its own, so its memory is its own.
                        Above 250,000 blades only the instances are measured (objects would take minutes).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

from ..framework import BENCH, Context, Figure, timing
from ..framework import rss_mb as _rss_mb

ORDER = 50
RECIPES = ("grass_instancing",)
BLADES = 62_500  # the chapter's field

# Separate objects take minutes beyond this many blades (about 70 µs to create and 175 µs to evaluate each
# here): above it the grass group measures the instances alone, against the target.
GRASS_OBJECTS_MAX = 250_000
GRASS_EVAL_TARGET_S = 1.0  # the target for 1,000,000 instanced blades


def options(parser) -> None:
    parser.add_argument("--blades", type=int, default=BLADES, help="grass blades for the grass group (62,500)")
    parser.add_argument("--grass-variant", choices=("objects", "linked", "instances"), help=argparse.SUPPRESS)


def check(options) -> str | None:
    if options.blades < 1:
        return f"--blades must be at least 1, not {options.blades}"
    return None


def run(ctx: Context) -> list[Figure]:
    """The chapter's lesson: the same blades as (a) objects with their own mesh, (b) linked duplicates sharing one
    mesh, (c) geometry-node instances. Create, evaluate, memory and a small Cycles render, against (c)."""
    import math

    import bpy
    import numpy as np

    grass = ctx.source("addon.impl.grass")
    registry, applying = ctx.source("addon.registry"), ctx.applying()
    variant_only = getattr(ctx.options, "grass_variant", None)  # set in the child processes
    side = max(1, round(math.sqrt(getattr(ctx.options, "blades", BLADES))))
    blades = side * side
    size = 40.0
    sizes = {"blades": blades}

    def fresh():
        bpy.ops.wm.read_factory_settings(use_empty=True)
        scene = bpy.context.scene
        scene.render.engine = "CYCLES"
        scene.cycles.samples = 1
        scene.cycles.use_denoising = False
        scene.render.resolution_x = scene.render.resolution_y = 64
        cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
        cam.location = (0, -25, 8)
        cam.rotation_euler = (math.radians(72), 0, 0)
        scene.collection.objects.link(cam)
        scene.camera = cam
        scene.render.filepath = os.path.join(tempfile.gettempdir(), "urp_bench_grass.png")
        return scene

    def render(scene):
        start = time.perf_counter()
        bpy.ops.render.render(write_still=False, scene=scene.name)
        return time.perf_counter() - start

    def layout():
        rng = np.random.default_rng(0)
        cell = size / side
        i, j = np.meshgrid(np.arange(side), np.arange(side))
        xy = (np.stack([i.ravel(), j.ravel()], 1) + 0.5 + rng.uniform(-0.5, 0.5, (blades, 2))) * cell - size / 2
        return xy, rng.uniform(0, 2 * math.pi, blades)

    def as_objects(shared):
        scene = fresh()
        blade = grass.blade_object()
        xy, yaw = layout()
        rss = _rss_mb()
        start = time.perf_counter()
        coll = bpy.data.collections.new("Blades")
        for k in range(blades):
            ob = bpy.data.objects.new("Blade", blade.data if shared else blade.data.copy())
            ob.location = (xy[k, 0], xy[k, 1], 0.0)
            ob.rotation_euler = (0.0, 0.0, yaw[k])
            coll.objects.link(ob)
        scene.collection.children.link(coll)
        create = time.perf_counter() - start
        start = time.perf_counter()
        bpy.context.view_layer.update()
        evaluate = time.perf_counter() - start
        return create, evaluate, _rss_mb() - rss, render(scene)

    def as_instances():
        scene = fresh()
        builder = ctx.source("node_groups.builder")
        builder.build_all(registry.get(RECIPES[0]).groups())  # as the blade exists for (a) and (b)
        grass.blade_object()
        rss = _rss_mb()
        start = time.perf_counter()
        mesh = bpy.data.meshes.new("Ground")
        h = size / 2
        mesh.from_pydata([(-h, -h, 0), (h, -h, 0), (h, h, 0), (-h, h, 0)], [], [(0, 1, 2, 3)])
        ground = bpy.data.objects.new("Ground", mesh)
        scene.collection.objects.link(ground)
        recipe = registry.get(RECIPES[0])
        applying.apply_recipe(recipe, scene, [ground], recipe.resolve({"density": side, "field_size": size}))
        create = time.perf_counter() - start
        start = time.perf_counter()
        bpy.context.view_layer.update()
        evaluate = time.perf_counter() - start
        return create, evaluate, _rss_mb() - rss, render(scene)

    def reevaluate():
        ob = bpy.data.objects["Ground"]
        ob.update_tag()
        bpy.context.view_layer.update()

    if variant_only:  # a child process measuring one way alone (its memory is then its own)
        result = as_instances() if variant_only == "instances" else as_objects(variant_only == "linked")
        again = ctx.measure(reevaluate) if variant_only == "instances" else 0.0
        print(json.dumps({"variant": variant_only, "result": [*result, again]}), file=sys.stderr)
        return []

    def variant(name):
        """Run one way in a fresh process: memory (RSS growth) is only comparable between fresh processes."""
        child = subprocess.run([sys.executable, str(BENCH), "--only", "grass", "--repeat", str(ctx.repeat),
                                "--blades", str(blades), "--grass-variant", name], capture_output=True, text=True)
        for line in child.stderr.splitlines()[::-1]:
            if line.startswith('{"variant"'):
                return json.loads(line)["result"]
        raise RuntimeError(f"grass bench ({name}) failed:\n{child.stderr[-2000:]}")

    *inst, again = variant("instances")
    figures = []
    if blades <= GRASS_OBJECTS_MAX:
        for label, name in (("objects", "objects"), ("linked duplicates", "linked")):
            create, evaluate, memory, rendered, _ = variant(name)
            figures += [
                timing(f"{label}, create", create, "instances, create", inst[0], **sizes),
                timing(f"{label}, evaluate", evaluate, "instances, evaluate", inst[1], **sizes),
                Figure(f"{label}, memory", memory, "instances, memory", inst[2], "MB", sizes),
                timing(f"{label}, Cycles 64²", rendered, "instances, Cycles 64²", inst[3], **sizes),
            ]
    figures.append(timing("instances, re-evaluate", again, f"target {GRASS_EVAL_TARGET_S:g} s",
                          GRASS_EVAL_TARGET_S, **sizes))
    figures.append(Figure("instances, memory", inst[2], "64 bytes per blade (its 4 x 4 transform)",
                          blades * 64 / 2**20, "MB", sizes))
    return figures
