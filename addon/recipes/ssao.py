"""Chapter "Ambient occlusion": URP's Screen Space Ambient Occlusion renderer feature.

Each engine computes its own ambient occlusion pass (EEVEE: horizon scan; Cycles: AO rays) over Radius; the
compositor group applies it as URP does in its lit pass, with Intensity, Falloff Distance, Direct Lighting
Strength, a depth-guided blur and optional half resolution (addon/impl/ssao.py).
"""

from __future__ import annotations

from ...node_groups import post as specs
from ..registry import Param, Recipe, register_recipe

CHAPTER = "Ambient occlusion"
STAGE = "ambient_occlusion"
QUALITY = (("LOW", "Low", ""), ("MEDIUM", "Medium", ""), ("HIGH", "High", ""))
# URP's sample counts per quality; EEVEE's horizon scan takes them as steps (Cycles uses the render samples).
SAMPLES = {"LOW": 4, "MEDIUM": 8, "HIGH": 12}
# URP's blur qualities (Kawase, Gaussian, bilateral) as the radius of one depth-guided blur.
BLUR = {"LOW": 1, "MEDIUM": 2, "HIGH": 4}
PASSES = ("use_pass_ambient_occlusion", "use_pass_z", "use_pass_normal", "use_pass_diffuse_direct",
          "use_pass_diffuse_color", "use_pass_glossy_direct", "use_pass_glossy_color", "use_pass_emit")


SSAO = register_recipe(
    Recipe(
        "ssao",
        "Ambient Occlusion",
        f"{CHAPTER} > SSAO properties",
        "The engine's AO pass over Radius, scaled by Intensity, faded out towards Falloff Distance, blurred "
        "with depth and normals as the guide, darkening indirect light fully and direct light by Direct "
        "Lighting Strength (Unity: Screen Space Ambient Occlusion renderer feature)",
        ("eevee", "cycles"),
        impl="ssao",
        specs=(specs.ambient_occlusion,),
        skip=("Image", "Blur Size"),
        extra_params=(
            Param("radius", "Radius", "FLOAT", 0.13, min=0.001, max=100.0, subtype="DISTANCE",
                  description="Distance within which surfaces occlude each other (Unity: Radius); the AO "
                  "distance of EEVEE's view layer and Cycles' world"),
            Param("samples", "Samples", "ENUM", "LOW", choices=QUALITY,
                  description="Unity: Samples (4, 8, 12); EEVEE horizon-scan steps. Cycles traces one AO ray "
                  "per render sample"),
            Param("blur_quality", "Blur Quality", "ENUM", "HIGH", choices=QUALITY,
                  description="Radius of the depth-guided blur: 1, 2 or 4 pixels (Unity: Blur Quality)"),
        ),
        target="SCENE",
    )
)
