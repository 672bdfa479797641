"""sizes: groups (the recipe's, nested included), objects (in its demo)

RECIPE, groups          building the node groups an apply of its defaults builds, in an empty file
                        (Recipe.groups_for; a tree older than it: every group)
RECIPE, demo            building its demo scene (groups, objects, materials, the apply)
                        anchor: building the toon demo stage with no recipe
RECIPE, Cycles 160x90   a Cycles render of its demo at 4 samples (warm)
                        anchor: the same render of the bare demo stage
                        One row each for every recipe in the registry; --recipe limits them to those named.
"""

from __future__ import annotations

import os
import tempfile

from ..framework import Context, Figure, all_specs, timing

ORDER = 100


RECIPE_RENDER = (160, 90)


def run(ctx: Context) -> list[Figure]:
    """Every recipe: building its node groups in an empty file, building its demo, and a Cycles render of the
    demo at 160 x 90 with 4 samples, each against the same step for an empty demo (no recipe)."""
    import bpy

    registry, builder, applying = ctx.source("addon.registry"), ctx.source("node_groups.builder"), ctx.applying()
    demo_stage = ctx.stage().demo_stage

    def empty():
        bpy.ops.wm.read_factory_settings(use_empty=True)
        return bpy.context.scene

    def render(scene):
        scene.render.engine = "CYCLES"
        scene.cycles.samples = 4
        scene.cycles.use_denoising = False
        scene.render.resolution_x, scene.render.resolution_y = RECIPE_RENDER
        scene.render.resolution_percentage = 100
        scene.render.filepath = os.path.join(tempfile.gettempdir(), "urp_bench_recipe.png")
        bpy.ops.render.render(write_still=False, scene=scene.name)

    def stage_only():  # the anchor: the toon demo stage with no recipe applied
        scene = empty()
        demo_stage(scene)
        return scene

    stage_build = ctx.measure(stage_only)
    stage = stage_only()
    render(stage)
    stage_render = ctx.measure(lambda: render(stage))
    figures = []
    for recipe in [r for r in registry.recipes() if ctx.wants(r.id)]:
        # What an apply of the defaults builds: a method's groups only for that method (an older tree: all).
        specs = recipe.groups_for(recipe.resolve()) if hasattr(recipe, "groups_for") else recipe.groups()
        groups = ctx.measure(lambda: builder.build_all(specs), setup=empty)
        demo = ctx.measure(lambda: applying.build_demo(recipe, bpy.context.scene, recipe.resolve()), setup=empty)
        render(bpy.context.scene)  # first render: BVH, shaders and bakes warm
        rendered = ctx.measure(lambda: render(bpy.context.scene))
        sizes = {"groups": len(all_specs(specs, builder)), "objects": len(bpy.context.scene.objects)}
        figures += [
            timing(f"{recipe.id}, groups", groups, "demo stage, build", stage_build, **sizes),
            timing(f"{recipe.id}, demo", demo, "demo stage, build", stage_build, **sizes),
            timing(f"{recipe.id}, Cycles {RECIPE_RENDER[0]}x{RECIPE_RENDER[1]}", rendered, "demo stage, render",
                   stage_render, **sizes),
        ]
    return figures
