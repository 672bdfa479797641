"""The toon recipes in Blender: two material recipes lit by the main sun, and the outline modifier."""

from __future__ import annotations

from ...node_groups import builder
from .. import applying, kinds, shading, stage
from ..recipes.toon import OUTLINE_HULL, OUTLINE_MATERIAL, OUTLINE_MODIFIER, TOON_RAMP, TOON_SIMPLE


def _demo(recipe):
    def build_demo(scene, params):
        shapes, ground = stage.demo_stage(scene)
        if recipe is OUTLINE_HULL:
            # As in the e-book's Simple Toon Shading scene: the outline is a second look over simple toon.
            applying.apply_recipe(TOON_SIMPLE, scene, shapes + [ground], TOON_SIMPLE.resolve())
            applying.apply_recipe(OUTLINE_HULL, scene, shapes, params)
        else:
            applying.apply_recipe(recipe, scene, shapes + [ground], params)

    return build_demo


def _outline_material(scene, ob, params):
    """The shell's material (one for every outlined object), drawn back faces only."""
    surface = builder.build_all(OUTLINE_HULL.groups())[1]
    mat, _node = shading.group_material(OUTLINE_MATERIAL, surface, OUTLINE_HULL.id, {"ALL": "Shader"})
    mat.use_backface_culling = True  # EEVEE and the viewport skip the shell's front side outright
    mat.use_backface_culling_shadow = True
    mat.use_transparent_shadow = True
    mat.surface_render_method = "DITHERED"
    mat.diffuse_color = (0.0, 0.0, 0.0, 1.0)
    return {"Material": mat}


HOOKS = {
    TOON_SIMPLE.id: kinds.material(TOON_SIMPLE, light=True, needs=("Base Color",), build_demo=_demo(TOON_SIMPLE)),
    TOON_RAMP.id: kinds.material(TOON_RAMP, light=True, needs=("Base Color",),
                                 outputs={"EEVEE": "EEVEE", "CYCLES": "Cycles"}, build_demo=_demo(TOON_RAMP)),
    OUTLINE_HULL.id: kinds.modifier(OUTLINE_HULL, OUTLINE_MODIFIER, inputs=_outline_material,
                                    summary=lambda params: f", thickness {params['thickness']:.3g}",
                                    build_demo=_demo(OUTLINE_HULL)),
}
