"""The Sobel outline in Blender: a compositor stage over the simple toon demo."""

from __future__ import annotations

from .. import applying, kinds, stage
from ..recipes.sobel import OUTLINE_SOBEL, PASSES, STAGE, VIEW_PASSES
from ..recipes.toon import TOON_SIMPLE


def _demo(scene, params):
    shapes, ground = stage.demo_stage(scene)
    applying.apply_recipe(TOON_SIMPLE, scene, shapes + [ground], TOON_SIMPLE.resolve())
    applying.apply_recipe(OUTLINE_SOBEL, scene, [], params)


def _summary(params):
    mode = "over the image" if params["overlay"] else "on black"
    return f": {params['thickness']:.3g} px lines {mode}, from the colour and the Normal pass"


HOOKS = {
    OUTLINE_SOBEL.id: kinds.compositor_stage(OUTLINE_SOBEL, STAGE, passes=PASSES, view_passes=VIEW_PASSES,
                                             summary=_summary, build_demo=_demo),
}
