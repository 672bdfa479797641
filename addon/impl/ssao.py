"""Ambient occlusion in Blender: the engines' AO pass over Radius, applied by a compositor stage as URP does."""

from __future__ import annotations

from ... import compat
from ...node_groups import post as specs
from .. import applying, kinds, stage
from ..recipes.ssao import BLUR, PASSES, SAMPLES, SSAO, STAGE


def _engines(scene, node, params):
    node.inputs["Blur Size"].default_value = BLUR[params["blur_quality"]]
    # The engines' AO over Radius: Cycles reads it from the world, EEVEE from the view layer.
    note = ""
    if scene.world is None:
        scene.world = compat.new_world("World")
        scene.world.color = (0.0, 0.0, 0.0)
        note = "; added a black world (Cycles keeps its AO distance there)"
    scene.world.light_settings.distance = params["radius"]
    compat.set_eevee_ao_distance(scene, applying.render_layers(scene), params["radius"])
    scene.eevee.fast_gi_step_count = SAMPLES[params["samples"]]
    return note


def _summary(params):
    return (f": intensity {params['intensity']:.3g}, radius {params['radius']:.3g} m, "
            f"falloff {params['falloff_distance']:.4g} m")


def _demo(scene, params):
    """Steps and blocks under a sun and a bright sky: the creases the chapter's figure shows."""
    shapes, ground = stage.demo_stage(scene)
    for ob in shapes:
        ob.location.x *= 1.1
    for i in range(4):  # a flight of steps behind the shapes
        stage.mesh_object(scene, f"Step {i + 1}", stage.box(f"Step {i + 1}", (6.0, 0.7, 0.35 * (i + 1))),
                          (0.0, 2.0 + 0.7 * i, 0.175 * (i + 1)), "Stone", (0.75, 0.72, 0.68))
    scene.world.node_tree.nodes["Background"].inputs["Strength"].default_value = 1.0
    # The sky lights the scene here (AO is about ambient light), unlike the toon stage it borrows.
    path = next(n for n in scene.world.node_tree.nodes if n.bl_idname == "ShaderNodeLightPath")
    scene.world.node_tree.nodes.remove(path)
    scene.world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.35, 0.4, 0.5, 1.0)
    scene.view_settings.view_transform = "AgX"
    scene.eevee.taa_render_samples = 12  # eight passes to write: keeps the gallery render under 15 s here
    applying.apply_recipe(SSAO, scene, [], params)


HOOKS = {
    SSAO.id: kinds.compositor_stage(SSAO, STAGE, passes=specs.AO_PASSES, view_passes=PASSES,
                                    needs=("Blur Size",), finish=_engines, summary=_summary, build_demo=_demo),
}
