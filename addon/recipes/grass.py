"""Chapter "Instancing": the grass field, one jittered blade per cell, as geometry-node instances.

Unity's lesson is that 62,500 GameObjects are slow and one instanced draw is fast. Blender's counterpart of
RenderMeshPrimitives is a geometry-nodes instancer: the blade mesh exists once and every blade is an instance
of it, kept as an instance all the way to the render (scripts/bench.py's ``grass`` group measures the three
ways side by side). The wind bends each blade as the e-book's Grass Wave subgraph does, the vertex offset lerped
by V, through the instance's own transform (node_groups/grass.py), so the blades stay instances. Texture is the
e-book's MainTexture: the blade's colour, sampled by its UV. What the recipe does in Blender:
addon/impl/grass.py.
"""

from __future__ import annotations

from ...node_groups import grass as specs
from ..registry import Param, Recipe, register_recipe
from ..base import IMAGE_EXTENSIONS

CHAPTER = "Instancing"
MODIFIER = "URP Grass"
BLADE = "URP Grass Blade"
# The blade: two triangles, 6 cm wide and 45 cm tall, V = 0 at the base and 1 at the tip.
BLADE_WIDTH, BLADE_HEIGHT = 0.06, 0.45
BLADE_VERTS = ((-0.5, 0.0), (0.5, 0.0), (0.25, 0.55), (0.0, 1.0))  # (x / width, z / height)
BLADE_FACES = ((0, 1, 2), (0, 2, 3))
BASE_COLOR, TIP_COLOR = (0.03, 0.16, 0.02), (0.32, 0.55, 0.08)

GRASS = register_recipe(
    Recipe(
        "grass_instancing",
        "Grass Instancing",
        f"{CHAPTER} > RenderMeshPrimitives",
        "One jittered blade per cell of a Density x Density grid over Field Size, cast onto the mesh and "
        "instanced (never realised), bending in a noise wind that moves each vertex by its height (V): tips the "
        "most, bases not at all; an optional texture colours the blades by their UV (Unity: the grass field drawn "
        "with RenderMeshPrimitives, the Grass Wave subgraph and MainTexture)",
        ("eevee", "cycles"),
        technique=("Geometry-nodes modifier URP Grass: jittered blade instances on any mesh, "
                   "a density mask, camera culling, bending wind"),
        impl="grass",
        specs=(specs.grass_field,),
        skip=("Blade", "Camera", "Set Material"),
        extra_params=(
            Param("blade", "Blade", "OBJECT", "", object_types=("MESH",),
                  description="The blade mesh to instance (Unity: the grass prefab); empty: the add-on's "
                  "two-triangle blade"),
            Param("camera", "Camera", "OBJECT", "", object_types=("CAMERA",),
                  description="The camera Cull Outside Camera uses; empty: the scene camera"),
            Param("texture", "Texture", "PATH", "", extensions=IMAGE_EXTENSIONS,
                  description="Colour image of the blade, sampled by its UV: U across, V from the base (0) to "
                  "the tip (1), at least 2 x 2 pixels, in place of the blade's own materials (Unity: "
                  "MainTexture); empty: the blade's own (the add-on's blade: green from base to tip)"),
        ),
    )
)
