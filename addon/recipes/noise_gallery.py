"""Chapter "Procedural noise" > Types of procedural noise: Gradient, Simple (value) and Voronoi noise and fBm,
each a reusable shader group, shown side by side on labelled tiles."""

from __future__ import annotations

from types import SimpleNamespace

from ...node_groups import noise as specs
from ..registry import Param, Recipe, register_recipe

CHAPTER = "Procedural noise"
KEY, SOURCE_KEY, KIND_KEY = "urp_recipe", "urp_source", "urp_noise"
KIND_CHOICES = tuple((k, label, f"{label} noise") for k, (label, _f) in specs.KINDS.items())
# Octaves of each demo tile: the Shader Graph nodes' own (Simple Noise sums 3) and a six-octave fBm.
DEMO_OCTAVES = {"GRADIENT": 1, "SIMPLE": 3, "VORONOI": 1, "FBM": 6}


def _material(group, kind, source):
    """A material showing the noise as emission (its value, unlit), one per kind and original material."""
    import bpy
    from ... import compat

    name = f"URP {specs.KINDS[kind][0]} Noise" + (f" ({source.name})" if source is not None else "")
    for mat in bpy.data.materials:
        if (mat.library is None and mat.get(KEY) == NOISE.id and mat.get(KIND_KEY) == kind
                and mat.get(SOURCE_KEY) == source):
            return mat
    mat = compat.new_material(name)
    mat[KEY], mat[KIND_KEY] = NOISE.id, kind
    if source is not None:
        mat[SOURCE_KEY] = source
    tree = mat.node_tree
    tree.nodes.clear()
    coords = tree.nodes.new("ShaderNodeTexCoord")
    node = tree.nodes.new("ShaderNodeGroup")
    node.name = "URP"
    node.node_tree = group
    emit = tree.nodes.new("ShaderNodeEmission")
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    for i, n in enumerate((coords, node, emit, out)):
        n.location = (-600 + 250 * i, 0)
    tree.links.new(coords.outputs["Object"], node.inputs["Vector"])
    tree.links.new(node.outputs["Value"], emit.inputs["Color"])
    tree.links.new(emit.outputs[0], out.inputs["Surface"])
    mat.cycles.emission_sampling = "NONE"
    return mat


def _apply(scene, objects, params):
    from ...node_groups import builder
    from .. import kit

    kind = params["noise"]
    groups = {s.name: g for s, g in zip(NOISE.groups(), builder.build_all(NOISE.groups()))}
    group = groups[specs.KINDS[kind][1]().name]
    values = NOISE.socket_values(params)
    octaves_max = next(s.max for s in specs.KINDS[kind][1]().inputs if s.name == "Octaves")
    values["Octaves"] = min(values["Octaves"], int(octaves_max))
    kit.require_inputs(group, list(values))

    def make(source):
        mat = _material(group, kind, source)
        kit.set_inputs(mat.node_tree.nodes["URP"], values)
        return mat

    made = kit.replace_materials(objects, make)
    return f"URP {specs.KINDS[kind][0]} Noise: {len(objects)} object(s), {len(made)} material(s)"


def _demo(scene, params):
    """Four tiles side by side, left to right Gradient, Simple, Voronoi and fBm, each labelled."""
    import bpy
    from ... import compat

    from .. import kit

    label_mat = compat.new_material("URP Label")
    label_mat.node_tree.nodes.clear()
    emit = label_mat.node_tree.nodes.new("ShaderNodeEmission")
    label_mat.node_tree.links.new(emit.outputs[0],
                                  label_mat.node_tree.nodes.new("ShaderNodeOutputMaterial").inputs["Surface"])
    for i, kind in enumerate(specs.KINDS):
        x = (i - 1.5) * 2.3
        tile = kit._mesh_object(scene, f"{specs.KINDS[kind][0]} Tile", kit._plane(f"Tile {kind}", 2.0),
                                (x, 0, 0), f"Tile {kind}", (0.5, 0.5, 0.5))
        kit.apply_recipe(NOISE, scene, [tile], {**params, "noise": kind, "octaves": DEMO_OCTAVES[kind]})
        text = bpy.data.curves.new(f"Label {kind}", "FONT")
        text.body = specs.KINDS[kind][0]
        text.align_x = "CENTER"
        text.size = 0.32
        label = bpy.data.objects.new(f"{specs.KINDS[kind][0]} Label", text)
        label.location = (x, -1.45, 0)
        label.data.materials.append(label_mat)
        scene.collection.objects.link(label)
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.data.type = "ORTHO"
    cam.data.ortho_scale = 9.6
    cam.location = (0, -0.3, 10)
    scene.collection.objects.link(cam)
    scene.camera = cam
    world = compat.new_world("URP Noise World")
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.02, 0.02, 0.025, 1.0)
    scene.world = world
    scene.render.resolution_x, scene.render.resolution_y = 640, 360
    scene.cycles.samples = 8
    scene.eevee.taa_render_samples = 8
    scene.view_settings.view_transform = "Standard"


NOISE = register_recipe(
    Recipe(
        "noise_gallery",
        "Noise Gallery",
        f"{CHAPTER} > Types of procedural noise",
        "Gradient (Perlin), Simple (value) and Voronoi (Worley) noise and fBm as shader groups with frequency, "
        "amplitude, octaves and lacunarity, shown as emission (Unity: Gradient Noise, Simple Noise, Voronoi)",
        ("eevee", "cycles"),
        specs=(specs.gradient_noise, specs.simple_noise, specs.voronoi_noise, specs.fbm_noise),
        skip=("Vector",),
        extra_params=(Param("noise", "Noise", "ENUM", "GRADIENT", choices=KIND_CHOICES,
                            description="Which noise the material shows"),),
        apply=_apply,
        build_demo=_demo,
        hooks=SimpleNamespace(),
    )
)
