"""Refraction in Blender: a material recipe with a procedural normal map; EEVEE's raytraced refraction on."""

from __future__ import annotations

import math

import bmesh
import bpy

from .. import applying, kinds, stage
from ..recipes.refraction import CRYSTAL, REFRACTION, SPHERE


def _ripples(tree, node):
    """A tileable procedural normal map for the Normal Map input (the add-on ships no image)."""
    coords = tree.nodes.new("ShaderNodeTexCoord")
    noise = tree.nodes.new("ShaderNodeTexNoise")
    noise.inputs["Scale"].default_value = 6.0
    bump = tree.nodes.new("ShaderNodeBump")
    to_tangent = tree.nodes.new("ShaderNodeVectorTransform")  # the world normal as a tangent-space colour
    to_tangent.vector_type, to_tangent.convert_from, to_tangent.convert_to = "NORMAL", "WORLD", "OBJECT"
    remap = tree.nodes.new("ShaderNodeVectorMath")
    remap.operation = "MULTIPLY_ADD"
    remap.inputs[1].default_value = (0.5, 0.5, 0.5)
    remap.inputs[2].default_value = (0.5, 0.5, 0.5)
    for i, n in enumerate((coords, noise, bump, to_tangent, remap)):
        n.location = (node.location.x - 1100 + 220 * i, node.location.y - 250)
    tree.links.new(coords.outputs["Object"], noise.inputs["Vector"])
    tree.links.new(noise.outputs["Fac"], bump.inputs["Height"])
    tree.links.new(bump.outputs["Normal"], to_tangent.inputs["Vector"])
    tree.links.new(to_tangent.outputs["Vector"], remap.inputs[0])
    tree.links.new(remap.outputs["Vector"], node.inputs["Normal Map"])


def _finish(mat, node, params):
    if not node.inputs["Normal Map"].is_linked:
        _ripples(mat.node_tree, node)
    # EEVEE traces refraction only for materials asking for it, with raytracing on in the scene.
    mat.use_raytrace_refraction = True
    mat.thickness_mode = "SPHERE"
    mat.surface_render_method = "DITHERED"


def _raytracing(scene, objects, params):
    note = "" if scene.eevee.use_raytracing else "; turned on EEVEE raytracing for the refraction"
    scene.eevee.use_raytracing = True
    return note


def _demo(scene, params):
    """The chapter's scene: a sphere and a crystal in front of a striped, chequered backdrop."""
    backdrop = stage.mesh_object(scene, "Backdrop", stage.plane("Backdrop", 12.0), (0, 3.0, 2.0), "Backdrop",
                                 (0.8, 0.8, 0.8))
    backdrop.rotation_euler = (math.radians(90), 0, 0)
    mat = backdrop.data.materials[0]
    checker = mat.node_tree.nodes.new("ShaderNodeTexChecker")
    checker.inputs["Scale"].default_value = 14.0
    checker.inputs["Color1"].default_value = (0.9, 0.85, 0.2, 1)
    checker.inputs["Color2"].default_value = (0.1, 0.2, 0.6, 1)
    mat.node_tree.links.new(checker.outputs["Color"], mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
    stage.mesh_object(scene, "Floor", stage.plane("Floor", 12.0), (0, 0, 0), "Floor", (0.5, 0.5, 0.5))
    sphere = stage.mesh_object(scene, "Sphere", stage.uv_sphere("Sphere"), (-1.4, 0, 1.1), "Glass", (1, 1, 1))
    bm = bmesh.new()
    bmesh.ops.create_icosphere(bm, subdivisions=1, radius=1.0)
    bmesh.ops.scale(bm, vec=(0.8, 0.8, 1.3), verts=bm.verts)
    mesh = bpy.data.meshes.new("Crystal")
    bm.to_mesh(mesh)
    bm.free()
    crystal = stage.mesh_object(scene, "Crystal", mesh, (1.4, 0, 1.3), "Crystal", (1, 1, 1))
    # Glass converges slowly: 16 Cycles samples and the denoiser, in the 15 s gallery budget.
    stage.demo_setting(scene, sun_energy=3.0, sun_rotation=(35, 0, 20), camera_location=(0, -6.5, 1.6),
                       camera_rotation=(88, 0, 0), lens=35, world_name="URP Refraction World",
                       world_color=(0.3, 0.32, 0.36), samples=(16, 8))
    applying.apply_recipe(REFRACTION, scene, [sphere], {**params, **SPHERE})
    applying.apply_recipe(REFRACTION, scene, [crystal], {**params, **CRYSTAL})


HOOKS = {
    REFRACTION.id: kinds.material(REFRACTION, finish=_finish, configure=_raytracing,
                                  summary=lambda p: f", IOR {p['ior']:.3g}", build_demo=_demo,
                                  demo_fixed=("ior",)),  # the sphere's and the crystal's own (SPHERE, CRYSTAL)
}
