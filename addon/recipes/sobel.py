"""Chapter "Toon and outline shading" > Outlining: the Sobel-style full-screen outline as a compositor group.

It reads the colour and the Normal pass, so it outlines any scene (`--blend`), not only its demo; the demo is
the e-book's Outline scene in miniature, the simple toon look with the lines over it.
"""

from __future__ import annotations

from types import SimpleNamespace

from ...node_groups import post as specs
from ..registry import Recipe, register_recipe

STAGE = "outline"
PASSES = {"Normal": "Normal"}  # group input -> Render Layers output


def _apply(scene, objects, params):
    from ...node_groups import builder
    from .. import compositor, kit

    (group,) = builder.build_all(OUTLINE_SOBEL.groups())
    kit.require_inputs(group, ["Image", *PASSES, *OUTLINE_SOBEL.socket_values(params)])
    node = compositor.place(scene, OUTLINE_SOBEL.id, group, compositor.STAGES[STAGE], passes=PASSES)
    kit.set_inputs(node, OUTLINE_SOBEL.socket_values(params))
    mode = "over the image" if params["overlay"] else "on black"
    return f"Sobel Outline: {params['thickness']:.3g} px lines {mode}, from the colour and the Normal pass"


def _clear(scene):
    from .. import compositor

    compositor.remove(scene, OUTLINE_SOBEL.id)


def _demo(scene, params):
    from .. import kit
    from .toon import TOON_SIMPLE

    shapes, ground = kit.demo_stage(scene)
    kit.apply_recipe(TOON_SIMPLE, scene, shapes + [ground], TOON_SIMPLE.resolve())
    kit.apply_recipe(OUTLINE_SOBEL, scene, [], params)


OUTLINE_SOBEL = register_recipe(
    Recipe(
        "outline_sobel",
        "Outline (Sobel)",
        "Toon and outline shading > Outlining (Sobel filter)",
        "Normal pass and colour compared across ±Thickness pixels left/right and up/down; the summed "
        "differences stepped at their thresholds, added, saturated and lerped to the outline colour "
        "(Unity: the Outline full-screen Shader Graph)",
        ("eevee", "cycles"),
        specs=(specs.sobel_outline,),
        skip=("Image",),
        target="SCENE",
        apply=_apply,
        build_demo=_demo,
        hooks=SimpleNamespace(passes=lambda params: ["use_pass_normal"], clear=_clear),
    )
)
