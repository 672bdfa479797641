"""The raymarched cloud in Blender: a volume material recipe, and the engines' march settings."""

from __future__ import annotations

import math

from .. import applying, kinds, stage
from ...node_groups import cloud as specs
from ..recipes.cloud import CLOUD


def _volume_material(mat, node, params):
    """Route the group into the Material Outputs' Volume inputs: the cube's surface is left empty (see-through)."""
    tree = mat.node_tree
    for out in [n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial"]:
        for link in list(out.inputs["Surface"].links):
            tree.links.remove(link)
        if not out.inputs["Volume"].is_linked:
            tree.links.new(node.outputs["Volume"], out.inputs["Volume"])


def _march(scene, objects, params):
    for ob in objects:
        # Cycles (biased ray marching) steps 0.1 × the domain's mean size × the material's step rate.
        size = sum(ob.dimensions) / 3 or 1.0
        for slot in ob.material_slots:
            slot.material.cycles.volume_step_rate = params["step_size"] / (0.1 * size)
    scene.cycles.volume_biased = True  # ray marching at Step Size, as the chapter (and 10x faster here)
    eevee = scene.eevee
    eevee.volumetric_samples = params["steps"]  # Unity: numSteps
    eevee.use_volumetric_shadows = True  # the light loop: without it EEVEE lights every sample fully
    eevee.volumetric_shadow_samples = params["light_steps"]  # Unity: numLightSteps
    return (f"; EEVEE volumes: {params['steps']} steps, volume shadows with {params['light_steps']} steps; "
            f"Cycles volumes: biased, step {params['step_size']:.3g}")


def _demo(scene, params):
    """The chapter's progression side by side: the sphere (v1), the 3D texture (v2) and the lit cloud (v3),
    each in a unit cube under a low sun from the right."""
    cubes = [stage.mesh_object(scene, f"Cloud {n}", stage.box(f"Cloud {n}", (1.0, 1.0, 1.0)),
                               (1.25 * (n - 2), 0, 0), f"Cloud domain {n}", (1, 1, 1))
             for n in (1, 2, 3)]
    # A sun of 4π: full sunlight scatters to Color (URP Cloud's stage 3); a dim sky, as the sample's scene.
    stage.demo_setting(scene, sun_energy=4 * math.pi, sun_rotation=(60, 0, 90), camera_location=(0, -3.3, 0),
                       camera_rotation=(90, 0, 0), lens=30, world_name="URP Cloud Sky", world_color=(0.1, 0.2, 0.4),
                       samples=(8, 16), view_transform="Standard")
    scene.eevee.volumetric_tile_size = "4"
    for n, cube in zip((1, 2, 3), cubes):
        applying.apply_recipe(CLOUD, scene, [cube], {**params, "stage": n})


HOOKS = {
    CLOUD.id: kinds.material(CLOUD, outputs={"ALL": "Volume"}, finish=_volume_material, configure=_march,
                             summary=lambda p: f", stage {p['stage']} ({specs.STAGES[p['stage']]})",
                             build_demo=_demo, demo_fixed=("stage",)),  # the demo shows the three side by side
}
