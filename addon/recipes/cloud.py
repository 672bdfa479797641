"""Chapter "Volumetrics": the raymarched cloud in a cube, its three stages, on Blender's volume rendering.

The cube gets a volume material (group **URP Cloud**) and no surface. The chapter's march settings become the
engines' own: EEVEE samples the view ray in Steps slices of its froxel grid and marches Light Steps towards the
sun (Volume Shadows, turned on); Cycles ray-marches (Biased, turned on) at Step Size through the domain
(addon/impl/cloud.py).
"""

from __future__ import annotations

from ...node_groups import cloud as specs
from ..registry import Param, Recipe, param_from_socket, register_recipe

CHAPTER = "Volumetrics"

CLOUD = register_recipe(
    Recipe(
        "cloud",
        "Raymarched Cloud",
        f"{CHAPTER} > Volumetric cloud",
        "Density in a unit cube from a sphere (stage 1) or a 3D texture moved by Offset (2), per unit length "
        "sample × Density Scale / Step Size; stage 3 lit by the sun with Light Absorb, a Darkness Threshold in "
        "Shadow Color and Transmittance (Unity: the Raymarchv1/v2/v3 Shader Graphs)",
        ("eevee", "cycles"),
        technique=("Volume group URP Cloud: the chapter's density per unit of length, "
                   "marched by the engine at Step Size"),
        impl="cloud",
        specs=(specs.cloud,),
        extra_params=(
            param_from_socket(specs.cloud().input("Offset")),
            Param("steps", "Steps", "INT", 64, min=1, max=1024,
                  description="Samples along each view ray: EEVEE's volume steps (Unity: numSteps)"),
            Param("light_steps", "Light Steps", "INT", 16, min=1, max=128,
                  description="Samples towards the sun from each one: EEVEE's volume shadow steps "
                  "(Unity: numLightSteps)"),
        ),
    )
)
