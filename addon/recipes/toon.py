"""Chapter "Toon and outline shading": simple toon, toon with light colour, shadows and a ramp of bands, and the
inverted-hull outline.

Parameters come from the groups' inputs (node_groups/toon.py): names, defaults, ranges and tooltips are written
there once. Toon Ramp's bands are no input but the stops of a Color Ramp in URP Toon Bands: ``BANDS`` below, its
format, default and rules in node_groups/toon.py. What the recipes do in Blender: addon/impl/toon.py.
"""

from __future__ import annotations

from ...node_groups import toon as specs
from ..registry import Param, ParamError, Recipe, register_recipe

CHAPTER = "Toon and outline shading"
OUTLINE_MODIFIER = "URP Outline"
OUTLINE_MATERIAL = "URP Outline"


class BandsError(ParamError, ValueError):
    """A ``bands`` value that is no ramp: a ParamError (the user's argument is wrong: the CLI exits 2), and the
    ValueError ``Recipe.resolve`` raises for a bad value, so every caller refuses it before anything changes."""


def parse_bands(text) -> list[tuple[float, str]]:
    """The stops of ``bands`` text as (position, '#rrggbb'), or BandsError saying what is wrong
    (node_groups/toon.py, parse_bands: the format and its rules)."""
    try:
        return specs.parse_bands(text)
    except ValueError as exc:
        raise BandsError(str(exc)) from None


def _validate_ramp(params) -> None:
    parse_bands(params["bands"])


BANDS = Param(
    "bands",
    "Bands",
    "STRING",
    specs.DEFAULT_BANDS,
    description=f"Bands as {specs.BANDS_FORMAT}: 1 to {specs.MAX_BANDS} stops, positions increasing in 0..1, "
    "sRGB hex colours; each band's colour holds from its light level on. Shadows fall in the first band, the "
    "darkest. Written into URP Toon Bands, which every Toon Ramp material shares",
)

TOON_SIMPLE = register_recipe(
    Recipe(
        "toon_simple",
        "Simple Toon",
        f"{CHAPTER} > Simple toon shading",
        "Lambert term of the main light remapped from [-1, 1] to [1, 0] and rounded to Shades steps, "
        "times the base colour or texture (Unity: Main Light Direction, Dot Product, Remap, Round)",
        ("eevee", "cycles"),
        technique="Shader group URP Toon Simple on an Emission shader, lit by the strongest sun through drivers",
        impl="toon",
        specs=(specs.toon_simple,),
        skip=("Base Color",),
        look_textures=("emission",),  # unlit: the shade of each face for the main light as it is when baked
    )
)

TOON_RAMP = register_recipe(
    Recipe(
        "toon_ramp",
        "Toon Ramp",
        f"{CHAPTER} > Toon shading",
        "Base colour × main light colour × the band of shadow × clamp(N·L) in a stepped ramp of up to 8 "
        "colours; cast shadows fall in the first, darkest band (Unity: Main Light subgraph + Sample Gradient)",
        ("eevee", "cycles"),
        technique=("Shader group URP Toon Ramp: a constant Color Ramp read through Shader to RGB in EEVEE, "
                   "a Toon BSDF in Cycles"),
        impl="toon",
        specs=(specs.toon_ramp,),
        skip=("Base Color", "Light Color"),
        extra_params=(BANDS,),
        validate=_validate_ramp,
        look_textures=("radiance",),  # the bands and cast shadows Cycles renders, lit as when baked
    )
)

OUTLINE_HULL = register_recipe(
    Recipe(
        "outline_hull",
        "Outline (Inverted Hull)",
        f"{CHAPTER} > Simple toon shading > Outlining",
        "A shell pushed out along the vertex normals by Thickness, drawn back faces only in the outline "
        "colour (Unity: VertexOutline second material, Render Face Back); the mesh data is left untouched",
        ("eevee", "cycles"),
        technique=("Geometry-nodes modifier URP Outline: a flipped shell pushed out along "
                   "the normals, seen by camera rays only"),
        impl="toon",
        specs=(specs.outline_hull, specs.outline_surface),
    )
)
