"""Chapter "Screen space refraction": a refractive, tinted material with a normal map, traced by the engines or
computed as the e-book does in screen space (Method Screen: an AOV, a view layer and a compositor stage; what it
does in Blender: addon/impl/refraction.py, docs/recipes.md)."""

from __future__ import annotations

from ...node_groups import refraction as specs
from ..base import IMAGE_EXTENSIONS
from ..registry import Param, Recipe, register_recipe

CHAPTER = "Screen space refraction"
STAGE = "refraction"  # its place in the compositor's chain (addon/compositor.py STAGES)
SCENE_COLOR_LAYER = "URP Scene Color"  # the view layer Method Screen adds: the scene without the refractive objects
METHODS = (
    ("TRACED", "Traced", "A Refraction BSDF bent by the normal map, traced by both engines (EEVEE: raytraced "
     "refraction): the scene really behind the surface"),
    ("SCREEN", "Screen", "The e-book's screen-space technique: the render without the refractive objects (a view "
     "layer) sampled in the compositor at the screen UV offset by Refract(view, normal, 1/IOR) in tangent space and "
     "the normal map, which the material writes to an AOV"),
)
# The window pane of the e-book's "Using a Normal Map" picture (Method Screen's demo, e-book l. 1827-1831): a single
# quad, at the IOR of its "Basic Screen Space Refraction" picture (l. 1795).
PANE = {"ior": 5.44}
# The sample's two objects (docs/reference-values.md, Constants: refraction.*).
SPHERE = {"ior": 1.36, "normal_strength": 0.073}
CRYSTAL = {"ior": 3.46, "opacity": 0.103, "smoothness": 0.646}

REFRACTION = register_recipe(
    Recipe(
        "refraction",
        "Refraction",
        f"{CHAPTER}",
        "What lies behind, bent by IOR and a normal map at Normal Strength, lerped to a tint by Opacity "
        "(Unity: Scene Color at a Refract-offset screen UV, lerp to Color): traced in both engines, or as the "
        "e-book computes it in screen space (Method Screen)",
        ("eevee", "cycles"),
        technique="URP Refraction: a Refraction BSDF traced in both engines; or the e-book's screen-space UV offset, "
        "composited",
        impl="refraction",
        specs=(specs.refraction, specs.screen_refraction, specs.scene_color_refraction),
        skip=("Normal Map",),
        extra_params=(
            Param("method", "Method", "ENUM", "TRACED", choices=METHODS,
                  description="Traced: both engines trace the refraction. Screen: the e-book's screen-space "
                  "refraction (Scene Color at a Refract-offset screen UV), through an AOV, a view layer and the "
                  "compositor"),
            Param("normal_map", "Normal Map", "PATH", "", extensions=IMAGE_EXTENSIONS,
                  description="Tangent-space normal map on the surface's UV map, at Normal Strength (Unity: Normal "
                  "Map). Empty: small ripples the add-on makes (Traced: procedural; Screen: a packed image)"),
        ),
    )
)
