"""Chapter "Screen space refraction": a refractive, tinted material with a normal map."""

from __future__ import annotations

import math
from types import SimpleNamespace

from ...node_groups import refraction as specs
from ..registry import Recipe, register_recipe

CHAPTER = "Screen space refraction"
# The sample's two objects (REFERENCE.md).
SPHERE = {"ior": 1.36, "normal_strength": 0.073}
CRYSTAL = {"ior": 3.46, "opacity": 0.103, "smoothness": 0.646}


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


def _apply(scene, objects, params):
    from ...node_groups import builder
    from .. import kit

    (group,) = builder.build_all(REFRACTION.groups())
    values = REFRACTION.socket_values(params)
    kit.require_inputs(group, list(values))

    def make(source):
        name = kit.material_name("URP Refraction", source)
        mat, node = kit.group_material(name, group, REFRACTION.id, {"ALL": "Shader"}, source)
        if not node.inputs["Normal Map"].is_linked:
            _ripples(mat.node_tree, node)
        kit.set_inputs(node, values)
        # EEVEE traces refraction only for materials asking for it, with raytracing on in the scene.
        mat.use_raytrace_refraction = True
        mat.thickness_mode = "SPHERE"
        mat.surface_render_method = "DITHERED"
        return mat

    made = kit.replace_materials(objects, make)
    note = "" if scene.eevee.use_raytracing else "; turned on EEVEE raytracing for the refraction"
    scene.eevee.use_raytracing = True
    return f"URP Refraction: {len(objects)} object(s), {len(made)} material(s), IOR {params['ior']:.3g}{note}"


def _demo(scene, params):
    """The chapter's scene: a sphere and a crystal in front of a striped, chequered backdrop."""
    import bmesh
    import bpy

    from .. import kit

    backdrop = kit._mesh_object(scene, "Backdrop", kit._plane("Backdrop", 12.0), (0, 3.0, 2.0), "Backdrop",
                                (0.8, 0.8, 0.8))
    backdrop.rotation_euler = (math.radians(90), 0, 0)
    mat = backdrop.data.materials[0]
    checker = mat.node_tree.nodes.new("ShaderNodeTexChecker")
    checker.inputs["Scale"].default_value = 14.0
    checker.inputs["Color1"].default_value = (0.9, 0.85, 0.2, 1)
    checker.inputs["Color2"].default_value = (0.1, 0.2, 0.6, 1)
    mat.node_tree.links.new(checker.outputs["Color"], mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
    kit._mesh_object(scene, "Floor", kit._plane("Floor", 12.0), (0, 0, 0), "Floor", (0.5, 0.5, 0.5))
    sphere = kit._mesh_object(scene, "Sphere", kit._uv_sphere("Sphere"), (-1.4, 0, 1.1), "Glass", (1, 1, 1))
    bm = bmesh.new()
    bmesh.ops.create_icosphere(bm, subdivisions=1, radius=1.0)
    bmesh.ops.scale(bm, vec=(0.8, 0.8, 1.3), verts=bm.verts)
    mesh = bpy.data.meshes.new("Crystal")
    bm.to_mesh(mesh)
    bm.free()
    crystal = kit._mesh_object(scene, "Crystal", mesh, (1.4, 0, 1.3), "Crystal", (1, 1, 1))
    # Glass converges slowly: 16 Cycles samples and the denoiser, in the 15 s gallery budget.
    kit.demo_setting(scene, sun_energy=3.0, sun_rotation=(35, 0, 20), camera_location=(0, -6.5, 1.6),
                     camera_rotation=(88, 0, 0), lens=35, world_name="URP Refraction World",
                     world_color=(0.3, 0.32, 0.36), samples=(16, 8))
    kit.apply_recipe(REFRACTION, scene, [sphere], {**params, **SPHERE})
    kit.apply_recipe(REFRACTION, scene, [crystal], {**params, **CRYSTAL})


REFRACTION = register_recipe(
    Recipe(
        "refraction",
        "Refraction",
        f"{CHAPTER}",
        "What lies behind, bent by IOR and a normal map at Normal Strength, lerped to a tint by Opacity "
        "(Unity: Scene Color at a Refract-offset screen UV, lerp to Color); EEVEE raytraced, Cycles traced",
        ("eevee", "cycles"),
        specs=(specs.refraction,),
        skip=("Normal Map",),
        apply=_apply,
        build_demo=_demo,
        hooks=SimpleNamespace(),
    )
)
