"""Chapter "Toon and outline shading" > Outlining: the Sobel-style full-screen outline as a compositor group.

It reads the colour and the Normal pass, so it outlines any scene (`--blend`), not only its demo; the demo is
the e-book's Outline scene in miniature, the simple toon look with the lines over it (addon/impl/sobel.py).
"""

from __future__ import annotations

from ...node_groups import sobel as specs
from ..registry import Recipe, register_recipe

STAGE = "outline"
PASSES = {"Normal": "Normal"}  # group input -> Render Layers output
VIEW_PASSES = ("use_pass_normal",)

OUTLINE_SOBEL = register_recipe(
    Recipe(
        "outline_sobel",
        "Outline (Sobel)",
        "Toon and outline shading > Outlining (Sobel filter)",
        "Normal pass and colour compared across ±Thickness pixels left/right and up/down; the summed "
        "differences stepped at their thresholds, added, saturated and lerped to the outline colour "
        "(Unity: the Outline full-screen Shader Graph)",
        ("eevee", "cycles"),
        technique=("Compositor group URP Sobel Outline on the Normal pass and the image, "
                   "sampled ± Thickness pixels with Map UV"),
        impl="sobel",
        specs=(specs.sobel_outline,),
        skip=("Image",),
        target="SCENE",
    )
)
