"""Chapter "Decals": URP's Decal Projector, and the e-book's AddDecal as a click-to-place tool.

A projector is a wire box object (it never renders) whose box is Width x Height x Projection Depth around its
pivot, projecting along its local -Z. Every mesh whose bounds meet the box receives it: each of the receiver's
materials gets a few nodes, tagged with the projector's id, that read the shaded point in the projector's space
(Texture Coordinate > Object), run the **URP Decal Projection** group and mix the decal image into the Principled
BSDF's Base Color. The projector's backward axis comes from simple-expression drivers on its rotation, so moving,
rotating or scaling it moves the decal, with or without the add-on. Removing a decal removes exactly those nodes.
What it does in Blender: addon/impl/decal.py; the click tool and the handler pruning orphaned decals:
addon/impl/decal_tools.py.
"""

from __future__ import annotations

from ...node_groups import decal as specs
from ..registry import Param, Recipe, ordered, register_recipe

CHAPTER = "Decals"
ID_KEY = "urp_decal"  # on projectors: their id; on the nodes they added to receivers: the same id
RECEIVERS_KEY = "urp_receivers"  # on projectors: the names of the materials they changed
IMAGE_EXTENSIONS = (".png", ".exr", ".tif", ".tiff", ".tga", ".jpg", ".jpeg", ".webp")
SURFACE_OFFSET = 0.5  # the e-book's AddDecal: the hit point moved this far along the normal
DEFAULT_IMAGE = "URP Decal Splat"
PIVOT = specs.decal_projection().input("Pivot").default  # written once, in the group's spec
# The group inputs the recipe links itself (no parameters).
LINKED_INPUTS = ("Coordinates", "Projector Axis")

DECAL = register_recipe(
    Recipe(
        "decal",
        "Decal Projector",
        f"{CHAPTER} > URP Decal Projection properties",
        "A box projector (local -Z) mixing an image into the Base Color of every material its box reaches, with "
        "opacity, draw distance and angle fades; click surfaces to add more (Unity: URP Decal Projector, AddDecal)",
        ("eevee", "cycles"),
        technique=("A projector box; its receivers' Principled materials mix group URP Decal "
                   "Projection into Base Color and Normal"),
        impl="decal",
        tools="decal_tools",
        specs=(specs.decal_projection,),
        skip=LINKED_INPUTS,
        extra_params=(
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
