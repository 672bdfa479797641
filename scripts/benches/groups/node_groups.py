"""sizes: recipes, groups (nested groups included), nodes

node groups, cold       building every recipe's node groups in an empty file
                        anchor: copying the same finished groups (Blender's own datablock copy)
node groups, warm       building them again when they are current (the no-op path every apply takes)
                        anchor: node groups, cold
"""

from __future__ import annotations

from ..framework import Context, Figure, all_specs, timing

ORDER = 10


def run(ctx: Context) -> list[Figure]:
    import bpy

    registry = ctx.source("addon.registry")
    builder = ctx.source("node_groups.builder")
    recipes = registry.recipes()
    specs = [spec for r in recipes for spec in r.groups()]
    every = all_specs(specs, builder)
    sizes = {"recipes": len(recipes), "groups": len(every), "nodes": sum(len(s.nodes) for s in every)}

    def build():
        for spec in specs:
            builder.build(spec)

    cold = ctx.measure(build, setup=lambda: bpy.ops.wm.read_factory_settings(use_empty=True))
    warm = ctx.measure(build)
    originals = [bpy.data.node_groups[s.name] for s in every]

    def drop_copies():
        for g in [g for g in bpy.data.node_groups if g not in originals]:
            bpy.data.node_groups.remove(g)

    copy = ctx.measure(lambda: [g.copy() for g in originals], setup=drop_copies)
    drop_copies()
    return [
        timing("node groups, cold", cold, "copy of the same groups", copy, **sizes),
        timing("node groups, warm", warm, "node groups, cold", cold, **sizes),
    ]
