"""Chapter "Volumetrics": the raymarched cloud in a cube, its three stages, on Blender's volume rendering.

The cube gets a volume material (group **URP Cloud**) and no surface. The chapter's march settings become the
engines' own: EEVEE samples the view ray in Steps slices of its froxel grid and marches Light Steps towards the
sun (Volume Shadows, turned on); Cycles ray-marches (Biased, turned on) at Step Size through the domain.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

from ...node_groups import cloud as specs
from ..registry import Param, Recipe, param_from_socket, register_recipe

CHAPTER = "Volumetrics"


def _volume_material(mat, node):
    """Route the group into the Material Outputs' Volume inputs: the cube's surface is left empty (see-through)."""
    tree = mat.node_tree
    for out in [n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial"]:
        for link in list(out.inputs["Surface"].links):
            tree.links.remove(link)
        if not out.inputs["Volume"].is_linked:
            tree.links.new(node.outputs["Volume"], out.inputs["Volume"])


def _apply(scene, objects, params):
    from ...node_groups import builder
    from .. import kit

    meshes = kit.require_meshes(objects)
    (group,) = builder.build_all(CLOUD.groups())
    values = CLOUD.socket_values(params)
    kit.require_inputs(group, list(values))

    def make(source):
        name = kit.material_name("URP Cloud", source)
        mat, node = kit.group_material(name, group, CLOUD.id, {"ALL": "Volume"}, source)
        _volume_material(mat, node)
        kit.set_inputs(node, values)
        return mat

    made = kit.replace_materials(meshes, make)
    for ob in meshes:
        # Cycles (biased ray marching) steps 0.1 × the domain's mean size × the material's step rate.
        size = sum(ob.dimensions) / 3 or 1.0
        for slot in ob.material_slots:
            slot.material.cycles.volume_step_rate = params["step_size"] / (0.1 * size)
    scene.cycles.volume_biased = True  # ray marching at Step Size, as the chapter (and 10x faster here)
    eevee = scene.eevee
    eevee.volumetric_samples = params["steps"]  # Unity: numSteps
    eevee.use_volumetric_shadows = True  # the light loop: without it EEVEE lights every sample fully
    eevee.volumetric_shadow_samples = params["light_steps"]  # Unity: numLightSteps
    return (f"URP Cloud, stage {params['stage']} ({specs.STAGES[params['stage']]}), on {len(meshes)} object(s), "
            f"{len(made)} material(s); EEVEE volumes: {params['steps']} steps, volume shadows with "
            f"{params['light_steps']} steps; Cycles volumes: biased, step {params['step_size']:.3g}")


def _demo(scene, params):
    """The chapter's progression side by side: the sphere (v1), the 3D texture (v2) and the lit cloud (v3),
    each in a unit cube under a low sun from the right."""
    from .. import kit

    cubes = [kit._mesh_object(scene, f"Cloud {stage}", kit._box(f"Cloud {stage}", (1.0, 1.0, 1.0)),
                              (1.25 * (stage - 2), 0, 0), f"Cloud domain {stage}", (1, 1, 1))
             for stage in (1, 2, 3)]
    # A sun of 4π: full sunlight scatters to Color (URP Cloud's stage 3); a dim sky, as the sample's scene.
    kit.demo_setting(scene, sun_energy=4 * math.pi, sun_rotation=(60, 0, 90), camera_location=(0, -3.3, 0),
                     camera_rotation=(90, 0, 0), lens=30, world_name="URP Cloud Sky", world_color=(0.1, 0.2, 0.4),
                     samples=(8, 16), view_transform="Standard")
    scene.eevee.volumetric_tile_size = "4"
    for stage, cube in zip((1, 2, 3), cubes):
        kit.apply_recipe(CLOUD, scene, [cube], {**params, "stage": stage})


CLOUD = register_recipe(
    Recipe(
        "cloud",
        "Raymarched Cloud",
        f"{CHAPTER} > Volumetric cloud",
        "Density in a unit cube from a sphere (stage 1) or a 3D texture moved by Offset (2), per unit length "
        "sample × Density Scale / Step Size; stage 3 lit by the sun with Light Absorb, a Darkness Threshold in "
        "Shadow Color and Transmittance (Unity: the Raymarchv1/v2/v3 Shader Graphs)",
        ("eevee", "cycles"),
        specs=(specs.cloud,),
        extra_params=(
            param_from_socket(next(s for s in specs.cloud().inputs if s.name == "Offset")),
            Param("steps", "Steps", "INT", 64, min=1, max=1024,
                  description="Samples along each view ray: EEVEE's volume steps (Unity: numSteps)"),
            Param("light_steps", "Light Steps", "INT", 16, min=1, max=128,
                  description="Samples towards the sun from each one: EEVEE's volume shadow steps "
                  "(Unity: numLightSteps)"),
        ),
        apply=_apply,
        build_demo=_demo,
        hooks=SimpleNamespace(),
    )
)
