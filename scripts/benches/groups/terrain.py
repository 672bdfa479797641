"""sizes: samples (256 x 256)

terrain, regenerate     the Perlin terrain evaluated again after its Scale changed (the e-book's Update())
                        anchor: the 50 ms target
terrain vs numpy        the same time
                        anchor: numpy computing sin x · cos y on the same grid
"""

from __future__ import annotations

from ..framework import Context, Figure, timing
from ..framework import compat as _compat

ORDER = 60
RECIPES = ("terrain_heightmap",)


def run(ctx: Context) -> list[Figure]:
    """The Perlin terrain's regeneration after a parameter change (the e-book's Update()), 256 x 256 samples."""
    import bpy
    import numpy as np

    registry, applying, builder = ctx.source("addon.registry"), ctx.applying(), ctx.source("node_groups.builder")
    compat = _compat()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    ob = bpy.data.objects.new("Terrain", bpy.data.meshes.new("Terrain"))
    scene.collection.objects.link(ob)
    recipe = registry.get(RECIPES[0])
    applying.apply_recipe(recipe, scene, [ob], recipe.resolve())
    bpy.context.view_layer.update()
    mod = ob.modifiers[0]
    ids = builder.socket_identifiers(mod.node_group)
    res = compat.modifier_input(mod, ids["Resolution"])
    scales = iter(np.linspace(5.0, 60.0, 10_000))

    def regenerate():
        compat.set_modifier_input(mod, ids["Scale"], float(next(scales)))  # a new value each time, as dragging the slider does
        ob.update_tag()  # what the UI does when a modifier input changes
        bpy.context.view_layer.update()

    took = ctx.measure(regenerate)

    def numpy_heights():  # the e-book's loop, vectorised: the same 256² samples of a noise-free surface
        x = np.arange(res) / res * 20.0
        return np.sin(x)[:, None] * np.cos(x)[None, :]

    anchor = ctx.measure(numpy_heights)
    return [timing("terrain, regenerate", took, "target 50 ms", 0.050, samples=res * res),
            timing("terrain vs numpy", took, "numpy sin·cos of the same grid", anchor, samples=res * res)]
