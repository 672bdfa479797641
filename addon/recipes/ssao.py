"""Chapter "Ambient occlusion": URP's Screen Space Ambient Occlusion renderer feature.

Each engine computes its own ambient occlusion pass (EEVEE: horizon scan; Cycles: AO rays) over Radius; the
compositor group applies it as URP does in its lit pass, with Intensity, Falloff Distance, Direct Lighting
Strength, a depth-guided blur and optional half resolution.
"""

from __future__ import annotations

from types import SimpleNamespace

from ...node_groups import post as specs
from ..registry import Param, Recipe, register_recipe

CHAPTER = "Ambient occlusion"
STAGE = "ambient_occlusion"
QUALITY = (("LOW", "Low", ""), ("MEDIUM", "Medium", ""), ("HIGH", "High", ""))
# URP's sample counts per quality; EEVEE's horizon scan takes them as steps (Cycles uses the render samples).
SAMPLES = {"LOW": 4, "MEDIUM": 8, "HIGH": 12}
# URP's blur qualities (Kawase, Gaussian, bilateral) as the radius of one depth-guided blur.
BLUR = {"LOW": 1, "MEDIUM": 2, "HIGH": 4}
PASSES = ["use_pass_ambient_occlusion", "use_pass_z", "use_pass_normal", "use_pass_diffuse_direct",
          "use_pass_diffuse_color", "use_pass_glossy_direct", "use_pass_glossy_color", "use_pass_emit"]


def _apply(scene, objects, params):
    import bpy
    from ... import compat

    from ...node_groups import builder
    from .. import compositor, kit

    (group,) = builder.build_all(SSAO.groups())
    kit.require_inputs(group, ["Image", "Blur Size", *specs.AO_PASSES, *SSAO.socket_values(params)])
    node = compositor.place(scene, SSAO.id, group, compositor.STAGES[STAGE], passes=specs.AO_PASSES)
    kit.set_inputs(node, SSAO.socket_values(params))
    node.inputs["Blur Size"].default_value = BLUR[params["blur_quality"]]
    # The engines' AO over Radius: Cycles reads it from the world, EEVEE from the view layer.
    note = ""
    if scene.world is None:
        scene.world = compat.new_world("World")
        scene.world.color = (0.0, 0.0, 0.0)
        note = "; added a black world (Cycles keeps its AO distance there)"
    scene.world.light_settings.distance = params["radius"]
    compat.set_eevee_ao_distance(scene, kit.render_layers(scene), params["radius"])
    scene.eevee.fast_gi_step_count = SAMPLES[params["samples"]]
    return (f"Ambient Occlusion: intensity {params['intensity']:.3g}, radius {params['radius']:.3g} m, "
            f"falloff {params['falloff_distance']:.4g} m{note}")


def _clear(scene):
    from .. import compositor

    compositor.remove(scene, SSAO.id)


def _demo(scene, params):
    """Steps and blocks under a sun and a bright sky: the creases the chapter's figure shows."""
    from .. import kit

    shapes, ground = kit.demo_stage(scene)
    for ob in shapes:
        ob.location.x *= 1.1
    for i in range(4):  # a flight of steps behind the shapes
        kit._mesh_object(scene, f"Step {i + 1}", kit._box(f"Step {i + 1}", (6.0, 0.7, 0.35 * (i + 1))),
                         (0.0, 2.0 + 0.7 * i, 0.175 * (i + 1)), "Stone", (0.75, 0.72, 0.68))
    scene.world.node_tree.nodes["Background"].inputs["Strength"].default_value = 1.0
    # The sky lights the scene here (AO is about ambient light), unlike the toon stage it borrows.
    path = next(n for n in scene.world.node_tree.nodes if n.bl_idname == "ShaderNodeLightPath")
    scene.world.node_tree.nodes.remove(path)
    scene.world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.35, 0.4, 0.5, 1.0)
    scene.view_settings.view_transform = "AgX"
    scene.eevee.taa_render_samples = 12  # eight passes to write: keeps the gallery render under 15 s here
    kit.apply_recipe(SSAO, scene, [], params)


SSAO = register_recipe(
    Recipe(
        "ssao",
        "Ambient Occlusion",
        f"{CHAPTER} > SSAO properties",
        "The engine's AO pass over Radius, scaled by Intensity, faded out towards Falloff Distance, blurred "
        "with depth and normals as the guide, darkening indirect light fully and direct light by Direct "
        "Lighting Strength (Unity: Screen Space Ambient Occlusion renderer feature)",
        ("eevee", "cycles"),
        specs=(specs.ambient_occlusion,),
        skip=("Image", "Blur Size"),
        extra_params=(
            Param("radius", "Radius", "FLOAT", 0.13, min=0.001, max=100.0, subtype="DISTANCE",
                  description="Distance within which surfaces occlude each other (Unity: Radius); the AO "
                  "distance of EEVEE's view layer and Cycles' world"),
            Param("samples", "Samples", "ENUM", "LOW", choices=QUALITY,
                  description="Unity: Samples (4, 8, 12); EEVEE horizon-scan steps. Cycles traces one AO ray "
                  "per render sample"),
            Param("blur_quality", "Blur Quality", "ENUM", "HIGH", choices=QUALITY,
                  description="Radius of the depth-guided blur: 1, 2 or 4 pixels (Unity: Blur Quality)"),
        ),
        target="SCENE",
        apply=_apply,
        build_demo=_demo,
        hooks=SimpleNamespace(passes=lambda params: PASSES, clear=_clear),
    )
)
