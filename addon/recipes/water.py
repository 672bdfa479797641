"""Chapter "Water": depth-faded transparent water with moving wavelets and swell.

The water object gets a geometry-nodes modifier (**URP Water Surface**: the depth along the camera's view to the
ground beneath, the moving normal-map coordinates, the swell) and a material (**URP Water**) that reads what the modifier stored. Both
move with the scene time, so the file plays and renders without the add-on; no driver is involved.
In Blender: addon/impl/water.py.
"""

from __future__ import annotations

import math

from ...node_groups import water as specs
from ..base import IMAGE_EXTENSIONS
from ..registry import Param, Recipe, register_recipe

CHAPTER = "Water"
MODIFIER = "URP Water"
IMAGE_KEY = "urp_water_normal_map"  # on the generated normal map: its recipe, so applying again reuses it
NORMAL_MAP_SIZE = 256
NORMAL_MAP_SEED = 7
GROUND_KEY = "urp_water_ground"  # on the collection of the scene's meshes the depth is measured to: the scene


def bed_height(x, y):
    """The demo's lake bed: 10 m deep in the middle, rising to shores in front, behind and at the sides,
    with two mounds."""
    depth = 9.8 * (1.0 - min(1.0, ((y - 8.0) / (32.0 if y < 8.0 else 16.0)) ** 2))
    banks = 4.0 * max(0.0, (abs(x) - 14.0) / 6.0) ** 2
    mounds = (2.2 * math.exp(-((x + 6) ** 2 + (y + 2) ** 2) / 18) + 1.4 * math.exp(-((x - 7) ** 2 + (y - 5) ** 2) / 30))
    return 1.5 - depth + min(banks, 4.0) + mounds + 0.1 * math.sin(x * 0.9) * math.cos(y * 0.7)


WATER = register_recipe(
    Recipe(
        "water",
        "Water",
        CHAPTER,
        "Shallow to deep colour and alpha by saturate(depth / Depth), the depth along the camera's view to the "
        "ground beneath; two normal maps (yours or generated) scrolling at Wave Speed and -Wave Speed / 2, faded "
        "towards the shore; swell from scrolling noise (Unity: the Water Shader Graph with DepthFade and "
        "TextureMovement)",
        ("eevee", "cycles"),
        technique=("Geometry-nodes URP Water Surface (view-ray depth to the ground, moving UVs, "
                   "swell) read by the shader group URP Water"),
        impl="water",
        specs=(specs.water_surface, specs.water),
        param_groups=2,
        skip=("Bed", "Water Depth", "Normal A", "Normal B"),
        extra_params=(
            Param("bed", "Bed", "OBJECT", "", object_types=("MESH",),
                  description="The mesh under the water the depth is measured to; empty: every other mesh of the "
                  "scene that renders (Unity: the opaque scene behind the water)"),
            Param("normal_map", "Normal Map", "PATH", "", extensions=IMAGE_EXTENSIONS,
                  description="Tangent-space normal map of the wavelets, sampled twice as it scrolls (Unity: the "
                  "Water shader's Normal texture); empty: small wavelets made by the add-on"),
        ),
        # The colour by depth and the roughness; the wavelets move and the alpha fades, so neither is baked.
        look_textures=("base_color", "roughness"),
    )
)
