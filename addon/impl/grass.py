"""The grass field in Blender: a modifier recipe instancing the add-on's blade (or the user's) over each mesh."""

from __future__ import annotations

import math

import bpy

from ... import compat
from .. import applying, kinds, ownership, shading, stage
from ..recipes.grass import (BASE_COLOR, BLADE, BLADE_FACES, BLADE_HEIGHT, BLADE_VERTS, BLADE_WIDTH, GRASS,
                             MODIFIER, TIP_COLOR)
from ..registry import ParamError


def blade_object():
    """The add-on's blade (made once per file): a mesh object outside every scene, instanced by the field."""
    ob = next((o for o in bpy.data.objects if ownership.is_ours(o, GRASS.id) and o.type == "MESH"), None)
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
    return ownership.mark(bpy.data.objects.new(BLADE, mesh), GRASS.id)


def _blade_material():
    mat = ownership.mark(compat.new_material(BLADE), GRASS.id)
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


def texture_image(params):
    """The Texture parameter's image, or None when it is empty; ``shading.load_texture`` refuses, with nothing
    kept, a file Blender cannot read, an image under 2 x 2 pixels and a float image with a NaN or inf pixel."""
    path = params["texture"]
    if not path:
        return None
    try:
        return shading.load_texture(path, what="blade texture")
    except ParamError as exc:
        raise ParamError(f"Texture: {exc}") from None


def _texture_material(image):
    """The add-on's blade material showing ``image`` (made once per image): an Image Texture by the blade's active
    UV map into the Principled BSDF's Base Color, clamped at the edges (Extend), so the tip's row never blends
    with the base's."""
    for mat in bpy.data.materials:
        if ownership.is_ours(mat, GRASS.id) and mat.node_tree is not None and any(
                node.bl_idname == "ShaderNodeTexImage" and node.image == image for node in mat.node_tree.nodes):
            return mat
    mat = ownership.mark(compat.new_material(f"{BLADE} {image.name}"), GRASS.id)
    tree = mat.node_tree
    bsdf = tree.nodes["Principled BSDF"]
    bsdf.inputs["Roughness"].default_value = 0.6
    texture = tree.nodes.new("ShaderNodeTexImage")  # no Vector link: the active (render) UV map
    texture.image = image
    texture.extension = "EXTEND"
    texture.location = (-500, 300)
    tree.links.new(texture.outputs["Color"], bsdf.inputs["Base Color"])
    mat.diffuse_color = (*TIP_COLOR, 1.0)
    return mat


def _camera(scene, params):
    return bpy.data.objects[params["camera"]] if params["camera"] else scene.camera


def _check(scene, objects, params):
    if params["cull_outside_camera"] and _camera(scene, params) is None:
        raise ParamError("Cull Outside Camera needs a camera: set Camera or give the scene one")
    mask = params["density_mask"]
    if mask:
        missing = [ob.name for ob in objects
                   if mask not in ob.vertex_groups and mask not in ob.data.attributes]
        if missing:
            raise ParamError(f"Density Mask: {', '.join(missing)} has no vertex group or attribute {mask!r}")
    texture_image(params)  # last: the image it loads is used (a refusal removes what it loaded)


def _inputs(scene, ob, params):
    blade = bpy.data.objects[params["blade"]] if params["blade"] else blade_object()
    image = shading.load_image(params["texture"]) if params["texture"] else None  # the one _check loaded
    material = _texture_material(image) if image is not None else None
    return {"Blade": blade, "Camera": _camera(scene, params), "Set Material": material is not None,
            "Material": material}


def _summary(params):
    return f", {params['density'] ** 2:,} cells over {params['field_size']:.3g} m"


def _culling(scene, objects, params):
    return f", culled to {_camera(scene, params).name}" if params["cull_outside_camera"] else ""


def _grid(name, size, cuts, height):
    """A square ground of ``cuts`` x ``cuts`` quads with gentle hills, and a "Grass" vertex group that leaves a
    path bare (the density mask)."""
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
    mesh, weights = _grid("Field", 40.0, 64, 0.6)
    ground = stage.mesh_object(scene, "Field", mesh, (0, 0, 0), "Soil", (0.18, 0.12, 0.07))
    group = ground.vertex_groups.new(name="Grass")
    for index, weight in enumerate(weights):
        group.add([index], weight, "REPLACE")
    stage.demo_setting(scene, sun_energy=4.0, sun_angle=3.0, sun_rotation=(50, 0, 35),
                       camera_location=(0.0, -19.0, 1.8), camera_rotation=(84, 0, 0), lens=32,
                       world_name="URP Grass Sky", world_color=(0.45, 0.6, 0.85), samples=(16, 8))
    values = {**params, "density_mask": params["density_mask"] or "Grass", "cull_outside_camera": True}
    applying.apply_recipe(GRASS, scene, [ground], values)


def _unseen(scene, objects, params):
    """Why no blade shows: every ray missed the mesh (the field lies off it) or all were culled, or None."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    names = {ob.name for ob in objects}
    for inst in depsgraph.object_instances:
        if inst.is_instance and inst.parent is not None and inst.parent.original.name in names:
            return None
    culled = " or outside the camera's view (Cull Outside Camera)" if params["cull_outside_camera"] else ""
    return (f"no grass blade lands on {', '.join(sorted(names))}: every blade of the {params['field_size']:.3g} m "
            f"field is off the mesh{culled}")


HOOKS = {
    GRASS.id: kinds.modifier(GRASS, MODIFIER, check=_check, inputs=_inputs, configure=_culling, summary=_summary,
                             build_demo=_demo, unseen=_unseen,
                             demo_fixed=("cull_outside_camera",)),  # the demo culls to its camera
}
