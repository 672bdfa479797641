"""Chapter "Procedural noise" > Procedural heightmap example: the Perlin terrain, live, and its heightmap export.

The terrain is a geometry-nodes modifier (**URP Perlin Terrain**) that makes the Resolution x Resolution grid
and raises it by Perlin noise x Depth; changing a parameter re-evaluates it at once (the script's Update()).
Export Heightmap writes what the terrain holds as a 16-bit PNG (Resolution x Resolution, top row = +Y) or as
the 16-bit little-endian RAW Unity's Terrain imports, resampled to Resolution + 1 (2^n + 1: 257 for 256).
What the recipe does in Blender: addon/impl/terrain.py; the Export Heightmap operator: addon/impl/terrain_tools.py.
"""

from __future__ import annotations

from ...node_groups import terrain as specs
from ..registry import Param, Recipe, register_recipe

CHAPTER = "Procedural noise"
MODIFIER = "URP Terrain"
EXPORT_EXTENSIONS = (".png", ".raw", ".exr")

TERRAIN = register_recipe(
    Recipe(
        "terrain_heightmap",
        "Perlin Terrain",
        f"{CHAPTER} > Procedural heightmap example",
        "A Resolution² grid raised by Perlin noise (x / width x Scale + offset) x Depth, offsets from Seed, "
        "optional fBm octaves, live on every change, in sections that tile (Offset X, Y); heightmaps export as "
        "16-bit PNG, Unity RAW or 32-bit float EXR (Unity: the ProceduralHeight script on a Terrain)",
        ("eevee", "cycles"),
        technique=("Geometry-nodes modifier URP Terrain: a grid raised by Blender's Perlin "
                   "noise at the script's coordinates"),
        impl="terrain",
        tools="terrain_tools",
        specs=(specs.perlin_terrain,),
        look_textures=("base_color", "roughness"),  # its material's, on the UV map the group makes
        extra_params=(
            Param("export", "Export", "PATH", "", output=True, extensions=EXPORT_EXTENSIONS,
                  description="Also write the heightmap here after applying: a .png (16-bit), .raw (Unity) or .exr "
                  "(32-bit float metres); // is the .blend file's folder"),
        ),
    )
)
