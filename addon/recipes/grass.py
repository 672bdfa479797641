"""Chapter "Instancing": the grass field, one jittered blade per cell, as geometry-node instances.

Unity's lesson is that 62,500 GameObjects are slow and one instanced draw is fast. Blender's counterpart of
RenderMeshPrimitives is a geometry-nodes instancer: the blade mesh exists once and every blade is an instance
of it, kept as an instance all the way to the render (scripts/bench.py's ``grass`` group measures the three
ways side by side). What the recipe does in Blender: addon/impl/grass.py.
"""

from __future__ import annotations

from ...node_groups import grass as specs
from ..registry import Param, Recipe, register_recipe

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
        "instanced (never realised), leaning in a noise wind that moves tips and not bases (Unity: the grass "
        "field drawn with RenderMeshPrimitives and the Grass Wave subgraph)",
        ("eevee", "cycles"),
        technique=("Geometry-nodes modifier URP Grass: jittered blade instances on any mesh, "
                   "a density mask, camera culling, wind"),
        impl="grass",
        specs=(specs.grass_field,),
        skip=("Blade", "Camera"),
        extra_params=(
            Param("blade", "Blade", "OBJECT", "", object_types=("MESH",),
                  description="The blade mesh to instance (Unity: the grass prefab); empty: the add-on's "
                  "two-triangle blade"),
            Param("camera", "Camera", "OBJECT", "", object_types=("CAMERA",),
                  description="The camera Cull Outside Camera uses; empty: the scene camera"),
        ),
    )
)
