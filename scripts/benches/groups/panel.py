"""sizes: recipes, sections (recipe sections drawn open), groups (URP groups in the file)

panel draw              one draw of the URP sidebar tab: VIEW3D_PT_urp with every recipe's section open, with
                        every recipe's node groups built in the file and their statuses cached (a redraw)
                        anchor: the same draw in a file with no URP groups
panel draw, first       the same draw right after the groups changed (the status cache empty, so every
                        group's status is worked out again)
                        anchor: the same draw in a file with no URP groups
panel draw, 20 recipes  the redraw with twenty recipes' worth of groups in the file (the recipes' groups
                        copied under other names) and twenty recipe sections drawn
                        anchor: the same draw in a file with no URP groups (the real recipes' sections)
                        The panels' draw functions run with a stand-in layout (as tests/test_ui.py does, so
                        this works in background mode): the figures are the add-on's Python side of a draw,
                        not Blender's layout and drawing.
"""

from __future__ import annotations

import dataclasses
from importlib import import_module

from ..framework import Context, Figure, all_specs, timing

ORDER = 30


class _Layout:
    """Stands in for a UILayout (as tests/test_ui.py's Recorder does): takes every call, shows nothing."""

    def __getattr__(self, name):
        if name in {"column", "row", "box", "split", "grid_flow", "column_flow"}:
            return lambda *a, **k: self
        if name == "operator":
            return lambda *a, **k: _OperatorProps()
        if name == "panel":
            return lambda *a, **k: (self, self)  # a section, open: (header, body)
        return lambda *a, **k: None

    def __setattr__(self, name, value):
        pass  # use_property_split and friends: layout flags


class _OperatorProps:
    def __setattr__(self, name, value):
        pass


TWENTY = 20


def run(ctx: Context) -> list[Figure]:
    import bpy
    import addon_utils

    module = ctx.extension()
    addon_utils.enable(module, default_set=True)
    try:
        bpy.ops.wm.read_homefile(use_empty=True)  # an empty file; the add-on stays enabled
        registry = import_module(f"{module}.addon.registry")
        operators = import_module(f"{module}.addon.operators")
        builder = import_module(f"{module}.node_groups.builder")
        ui = import_module(f"{module}.addon.ui")
        recipes = registry.recipes()
        panel = bpy.types.VIEW3D_PT_urp
        owner = type(panel.__name__, (), {"layout": _Layout()})()  # stands in for `self`
        context = bpy.context

        def draw():
            panel.draw(owner, context)

        draw()  # warm up (the add-on's spec cache)
        empty = ctx.measure(draw)
        specs = [spec for r in recipes for spec in r.groups()]
        for spec in specs:
            builder.build(spec)
        built = [s for s in all_specs(specs, builder) if builder.find(s) is not None]
        sizes = {"recipes": len(recipes), "sections": len(recipes), "groups": len(built)}
        draw()  # fills the status cache, as the first redraw after building does
        redraw = ctx.measure(draw)
        # The status cache is keyed on each group's pointer, version and counts: emptying it is what a change to
        # the groups does to the next draw.
        first = ctx.measure(draw, setup=operators._STATUS_CACHE.clear)

        # Twenty recipes: the recipes' groups copied under other names until there are twenty recipes' worth,
        # known to the add-on's spec table, built in the file, and a recipe section drawn per recipe.
        copies = -(-TWENTY // len(recipes))
        table = operators.group_specs()
        extra = {}
        for i in range(1, copies):
            for spec in all_specs(specs, builder):
                clone = dataclasses.replace(spec, name=f"{spec.name} (copy {i})")
                extra[clone.name] = clone
        table.update(extra)
        for spec in extra.values():
            builder.build(spec)
        more = (recipes * copies)[len(recipes):TWENTY]  # sections drawn again, up to twenty

        def draw_twenty():
            panel.draw(owner, context)
            for recipe in more:
                ui.draw_recipe(owner.layout, context, recipe, getattr(context.scene.urp, recipe.id))

        draw_twenty()
        twenty = ctx.measure(draw_twenty)
        twenty_sizes = {"recipes": TWENTY, "sections": len(recipes) + len(more), "groups": len(built) + len(extra)}
        for name in extra:
            del table[name]
    finally:
        addon_utils.disable(module, default_set=True)
    return [
        timing("panel draw", redraw, "panel draw, no URP groups", empty, **sizes),
        timing("panel draw, first", first, "panel draw, no URP groups", empty, **sizes),
        timing("panel draw, 20 recipes", twenty, "panel draw, no URP groups", empty, **twenty_sizes),
    ]
