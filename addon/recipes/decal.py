"""Chapter "Decals": URP's Decal Projector, and the e-book's AddDecal as a click-to-place tool.

A projector is a wire box object (it never renders) whose box is Width x Height x Projection Depth around its
Pivot, projecting along its local -Z. Every mesh whose bounds meet the box receives it: each of the receiver's
materials gets a few nodes, tagged with the projector's id, that read the shaded point in the projector's space
(Texture Coordinate > Object), run the **URP Decal Projection** group and mix the decal image, repeated by Tiling
and moved by Offset, into the Principled BSDF's Base Color. The projector's backward axis comes from
simple-expression drivers on its rotation, so moving or rotating it moves the decal, with or without the add-on.
Scale Mode is URP's (the e-book's "URP Decal Projection properties"): under Scale Invariant, its default, more
drivers give the group the projector's world scale, which cancels the transform's scale, and the box's geometry
nodes modifier (**URP Decal Box**) divides the wire box by it, so scaling the projector changes neither; under
Inherit from Hierarchy the transform's scale (a parent's too) multiplies the box and the decal. Removing a decal
removes exactly those nodes.
What it does in Blender: addon/impl/decal.py; the click tool and the handler pruning orphaned decals:
addon/impl/decal_tools.py.
"""

from __future__ import annotations

from ...node_groups import decal as specs
from ..base import IMAGE_EXTENSIONS
from ..registry import Param, Recipe, ordered, param_from_socket, register_recipe

CHAPTER = "Decals"
ID_KEY = "urp_decal"  # on projectors: their id; on the nodes they added to receivers: the same id
RECEIVERS_KEY = "urp_receivers"  # on projectors: the names of the materials they changed
SURFACE_OFFSET = 0.5  # the e-book's AddDecal: the hit point moved this far along the normal
DEFAULT_IMAGE = "URP Decal Splat"
_PROJECTION = specs.decal_projection()
PIVOT = _PROJECTION.input("Pivot").default  # written once, in the group's spec
# The group inputs the recipe links or drives itself (no parameters).
LINKED_INPUTS = ("Coordinates", "Projector Axis", "Projector Scale")
# URP's Scale Mode (the e-book's "URP Decal Projection properties"): Scale Invariant is its default.
SCALE_INVARIANT, INHERIT = "SCALE_INVARIANT", "INHERIT"
SCALE_MODES = (
    (SCALE_INVARIANT, "Scale Invariant", "The projector's scale does not size the decal: only Width, Height and "
     "Projection Depth do (Unity's default)"),
    (INHERIT, "Inherit from Hierarchy", "The projector's transform scale, its parents' included, multiplies Width, "
     "Height, Projection Depth and Pivot"),
)

DECAL = register_recipe(
    Recipe(
        "decal",
        "Decal Projector",
        f"{CHAPTER} > URP Decal Projection properties",
        "A box projector (local -Z) mixing an image, tiled and offset, into the Base Color of every material its box "
        "reaches, with opacity, draw distance and angle fades, a pivot and URP's scale modes; click surfaces to add "
        "more (Unity: URP Decal Projector, AddDecal)",
        ("eevee", "cycles"),
        technique=("A projector box (Scale Invariant or Inherit); group URP Decal Projection mixes the image into "
                   "Base Color, Normal"),
        impl="decal",
        tools="decal_tools",
        specs=(specs.decal_projection, specs.decal_box),
        skip=LINKED_INPUTS,
        extra_params=(
            Param("scale_mode", "Scale Mode", "ENUM", SCALE_INVARIANT, choices=SCALE_MODES,
                  description="Whether the projector's scale sizes the decal: Scale Invariant (Unity's default), "
                  "only Width, Height and Projection Depth do; Inherit from Hierarchy, the transform's scale "
                  "multiplies them (Unity: Scale Mode)"),
            param_from_socket(_PROJECTION.input("Pivot")),
            param_from_socket(_PROJECTION.input("Tiling")),
            param_from_socket(_PROJECTION.input("Offset")),
            Param("image", "Image", "PATH", "", extensions=IMAGE_EXTENSIONS,
                  description="Base colour image with alpha (Unity: the decal material's Base Map); empty: a "
                  "paint splat made by the add-on"),
            Param("normal_map", "Normal Map", "PATH", "", extensions=IMAGE_EXTENSIONS,
                  description="Optional tangent-space normal map of the decal (Unity: the decal material's "
                  "Normal Map), mixed over the surface's normal by the decal's coverage"),
        ),
        target="SCENE",
        validate=ordered("angle_fade_start", "angle_fade_end"),
    )
)
