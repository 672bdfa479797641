"""Chapter "Screen space refraction": a refractive, tinted material with a normal map (addon/impl/refraction.py)."""

from __future__ import annotations

from ...node_groups import refraction as specs
from ..registry import Recipe, register_recipe

CHAPTER = "Screen space refraction"
# The sample's two objects (docs/reference-values.md, Constants: refraction.*).
SPHERE = {"ior": 1.36, "normal_strength": 0.073}
CRYSTAL = {"ior": 3.46, "opacity": 0.103, "smoothness": 0.646}

REFRACTION = register_recipe(
    Recipe(
        "refraction",
        "Refraction",
        f"{CHAPTER}",
        "What lies behind, bent by IOR and a normal map at Normal Strength, lerped to a tint by Opacity "
        "(Unity: Scene Color at a Refract-offset screen UV, lerp to Color); EEVEE raytraced, Cycles traced",
        ("eevee", "cycles"),
        technique="Shader group URP Refraction: a Refraction BSDF bent by a normal map, traced in both engines",
        impl="refraction",
        specs=(specs.refraction,),
        skip=("Normal Map",),
    )
)
