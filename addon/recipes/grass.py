"""Chapter "Instancing": the grass field, one jittered blade per cell, as geometry-node instances.

Unity's lesson is that 62,500 GameObjects are slow and one instanced draw is fast. Blender's counterpart of
RenderMeshPrimitives is a geometry-nodes instancer: the blade mesh exists once and every blade is an instance
of it, kept as an instance all the way to the render (scripts/bench.py's ``grass`` group measures the three
ways side by side).
"""

from __future__ import annotations

import math

from ...node_groups import grass as specs
from ..registry import Param, Recipe, RecipeError, register_recipe

CHAPTER = "Instancing"
MODIFIER = "URP Grass"
KEY = "urp_recipe"
BLADE = "URP Grass Blade"
# The blade: two triangles, 6 cm wide and 45 cm tall, V = 0 at the base and 1 at the tip.
BLADE_WIDTH, BLADE_HEIGHT = 0.06, 0.45
BLADE_VERTS = ((-0.5, 0.0), (0.5, 0.0), (0.25, 0.55), (0.0, 1.0))  # (x / width, z / height)
BLADE_FACES = ((0, 1, 2), (0, 2, 3))
BASE_COLOR, TIP_COLOR = (0.03, 0.16, 0.02), (0.32, 0.55, 0.08)


def _ours(datablock) -> bool:
    return datablock.library is None and datablock.get(KEY) == GRASS.id


def blade_object():
    """The add-on's blade (made once per file): a mesh object outside every scene, instanced by the field."""
    import bpy

    ob = next((o for o in bpy.data.objects if _ours(o) and o.type == "MESH"), None)
    if ob is not None:
        return ob
    mesh = bpy.data.meshes.new(BLADE)
    verts = [(x * BLADE_WIDTH, 0.0, z * BLADE_HEIGHT) for x, z in BLADE_VERTS]
    mesh.from_pydata(verts, [], BLADE_FACES)
    uv = mesh.uv_layers.new(name="UVMap")
    for loop in mesh.loops:
        x, z = BLADE_VERTS[loop.vertex_index]
        uv.data[loop.index].uv = (x + 0.5, z)
    mesh.materials.append(_blade_material())
    ob = bpy.data.objects.new(BLADE, mesh)
    ob[KEY] = GRASS.id
    return ob


def _blade_material():
    import bpy
    from ... import compat

    mat = compat.new_material(BLADE)
    mat[KEY] = GRASS.id
    tree = mat.node_tree
    bsdf = tree.nodes["Principled BSDF"]
    bsdf.inputs["Roughness"].default_value = 0.6
    coords = tree.nodes.new("ShaderNodeUVMap")
    coords.uv_map = "UVMap"
    split = tree.nodes.new("ShaderNodeSeparateXYZ")
    ramp = tree.nodes.new("ShaderNodeValToRGB")  # the colour gradient along V
    ramp.color_ramp.elements[0].color = (*BASE_COLOR, 1.0)
    ramp.color_ramp.elements[1].color = (*TIP_COLOR, 1.0)
    for i, node in enumerate((coords, split, ramp)):
        node.location = (-900 + 250 * i, 300)
    tree.links.new(coords.outputs["UV"], split.inputs["Vector"])
    tree.links.new(split.outputs["Y"], ramp.inputs["Fac"])
    tree.links.new(ramp.outputs["Color"], bsdf.inputs["Base Color"])
    mat.diffuse_color = (*TIP_COLOR, 1.0)
    return mat


def _apply(scene, objects, params):
    import bpy

    from ...node_groups import builder
    from .. import kit

    # Every check before the first change.
    camera = bpy.data.objects[params["camera"]] if params["camera"] else scene.camera
    if params["cull_outside_camera"] and camera is None:
        raise RecipeError("Cull Outside Camera needs a camera: set Camera or give the scene one")
    mask = params["density_mask"]
    if mask:
        missing = [ob.name for ob in objects
                   if mask not in ob.vertex_groups and mask not in ob.data.attributes]
        if missing:
            raise RecipeError(f"Density Mask: {', '.join(missing)} has no vertex group or attribute {mask!r}")
    (group,) = builder.build_all(GRASS.groups())
    kit.require_inputs(group, ["Blade", "Camera", *GRASS.socket_values(params)])
    blade = bpy.data.objects[params["blade"]] if params["blade"] else blade_object()
    for ob in objects:
        kit.group_modifier(ob, group, MODIFIER, {**GRASS.socket_values(params), "Blade": blade, "Camera": camera})
    culling = f", culled to {camera.name}" if params["cull_outside_camera"] else ""
    return (f"URP Grass: {params['density'] ** 2:,} cells over {params['field_size']:.3g} m on "
            f"{len(objects)} object(s){culling}")


def _grid(name, size, cuts, height):
    """A square ground of ``cuts`` x ``cuts`` quads with gentle hills, and a "Grass" vertex group that leaves a
    path bare (the density mask)."""
    import bpy

    n = cuts + 1
    verts, faces, weights = [], [], []
    for j in range(n):
        for i in range(n):
            x, y = (i / cuts - 0.5) * size, (j / cuts - 0.5) * size
            z = height * (math.sin(x * 0.35) * math.cos(y * 0.27) + 0.5 * math.sin(0.6 * x + 0.4 * y))
            verts.append((x, y, z))
            path = abs(x - 3.0 * math.sin(y * 0.15)) / 1.2  # a winding path across the field
            weights.append(min(1.0, max(0.0, path - 0.5)))
    for j in range(cuts):
        for i in range(cuts):
            a = j * n + i
            faces.append((a, a + 1, a + n + 1, a + n))
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.shade_smooth()
    return mesh, weights


def _demo(scene, params):
    """The chapter's field: 40 x 40 m of grass on gentle hills with a bare path, a camera looking across."""
    from .. import kit

    mesh, weights = _grid("Field", 40.0, 64, 0.6)
    ground = kit._mesh_object(scene, "Field", mesh, (0, 0, 0), "Soil", (0.18, 0.12, 0.07))
    group = ground.vertex_groups.new(name="Grass")
    for index, weight in enumerate(weights):
        group.add([index], weight, "REPLACE")
    kit.demo_setting(scene, sun_energy=4.0, sun_angle=3.0, sun_rotation=(50, 0, 35), camera_location=(0.0, -19.0, 1.8),
                     camera_rotation=(84, 0, 0), lens=32, world_name="URP Grass Sky", world_color=(0.45, 0.6, 0.85),
                     samples=(16, 8))
    values = {**params, "density_mask": params["density_mask"] or "Grass",
              "cull_outside_camera": True}
    kit.apply_recipe(GRASS, scene, [ground], values)


GRASS = register_recipe(
    Recipe(
        "grass_instancing",
        "Grass Instancing",
        f"{CHAPTER} > RenderMeshPrimitives",
        "One jittered blade per cell of a Density x Density grid over Field Size, cast onto the mesh and "
        "instanced (never realised), leaning in a noise wind that moves tips and not bases (Unity: the grass "
        "field drawn with RenderMeshPrimitives and the Grass Wave subgraph)",
        ("eevee", "cycles"),
        specs=(specs.grass_field,),
        skip=("Blade", "Camera"),
        extra_params=(
            Param("blade", "Blade", "OBJECT", "", object_types=("MESH",),
                  description="The blade mesh to instance (Unity: the grass prefab); empty: the add-on's "
                  "two-triangle blade"),
            Param("camera", "Camera", "OBJECT", "", object_types=("CAMERA",),
                  description="The camera Cull Outside Camera uses; empty: the scene camera"),
        ),
        apply=_apply,
        build_demo=_demo,
    )
)
