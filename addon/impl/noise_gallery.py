"""The noise gallery in Blender: an emission material per noise kind (its group of the dimensions chosen), and
four labelled tiles."""

from __future__ import annotations

import bpy

from ... import compat
from ...node_groups import builder
from ...node_groups import noise as specs
from .. import applying, ownership, shading, stage
from ..recipes.noise_gallery import DEMO_OCTAVES, KIND_KEY, NOISE
from ..registry import Hooks


def _material(group, kind, source):
    """A material showing the noise as emission (its value, unlit), one per kind and original material."""
    found = shading.find_material(NOISE.id, source, **{KIND_KEY: kind})
    if found is not None:
        return found
    mat = compat.new_material(f"URP {specs.KINDS[kind][0]} Noise" + (f" ({source.name})" if source else ""))
    ownership.mark(mat, NOISE.id, **{KIND_KEY: kind})
    if source is not None:
        mat[ownership.SOURCE_KEY] = source
    tree = mat.node_tree
    tree.nodes.clear()
    coords = tree.nodes.new("ShaderNodeTexCoord")
    node = tree.nodes.new("ShaderNodeGroup")
    node.name = shading.GROUP_NODE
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
    kind = params["noise"]
    used = NOISE.groups_for(params)  # the groups of this kind and these dimensions (and the first's)
    groups = {s.name: g for s, g in zip(used, builder.build_all(used))}
    spec = specs.KINDS[kind][1][params["dimensions"]]()
    group = groups[spec.name]
    values = NOISE.socket_values(params)
    values["Octaves"] = min(values["Octaves"], int(spec.input("Octaves").max))
    applying.require_inputs(group, list(values))

    def make(source):
        mat = _material(group, kind, source)
        node = mat.node_tree.nodes[shading.GROUP_NODE]
        node.node_tree = group  # the material of this kind made before may show the other dimensions' group
        shading.set_inputs(node, values)
        return mat

    made = shading.replace_materials(objects, make)
    return f"URP {specs.KINDS[kind][0]} Noise: {len(objects)} object(s), {len(made)} material(s)"


# The demo tiles' values from their 1st to their 99th percentile (Cycles, 640 x 360, the demo's octaves): each
# tile's material stretches them to 0..1 for the picture, as Shader Graph's previews fill their swatch, and the
# scene shows them as they are (view transform Raw: a value of 0.5 is a display value of 0.5, not sRGB's 0.74).
DEMO_RANGE = {"GRADIENT": (0.25, 0.77), "SIMPLEX": (0.08, 0.94), "VORONOI": (0.085, 0.51), "FBM": (0.35, 0.66)}


def _stretch(mat, kind):
    """Map the noise's value from DEMO_RANGE[kind] to 0..1 between the group and the emission (the demo only)."""
    tree = mat.node_tree
    node = tree.nodes[shading.GROUP_NODE]
    emit = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeEmission")
    remap = tree.nodes.new("ShaderNodeMapRange")
    remap.label = "Display: the tile's 1st..99th percentile to 0..1"
    remap.location = (node.location.x + 120, node.location.y - 220)
    remap.inputs["From Min"].default_value, remap.inputs["From Max"].default_value = DEMO_RANGE[kind]
    tree.links.new(node.outputs["Value"], remap.inputs["Value"])
    tree.links.new(remap.outputs["Result"], emit.inputs["Color"])


def _demo(scene, params):
    """Four tiles side by side, left to right Gradient, Simplex, Voronoi and fBm, each labelled, each stretched
    over the display's 0..1."""
    label_mat = compat.new_material("URP Label")
    label_mat.node_tree.nodes.clear()
    emit = label_mat.node_tree.nodes.new("ShaderNodeEmission")
    label_mat.node_tree.links.new(emit.outputs[0],
                                  label_mat.node_tree.nodes.new("ShaderNodeOutputMaterial").inputs["Surface"])
    for i, kind in enumerate(specs.KINDS):
        x = (i - 1.5) * 2.3
        tile = stage.mesh_object(scene, f"{specs.KINDS[kind][0]} Tile", stage.plane(f"Tile {kind}", 2.0),
                                 (x, 0, 0), f"Tile {kind}", (0.5, 0.5, 0.5))
        applying.apply_recipe(NOISE, scene, [tile], {**params, "noise": kind, "octaves": DEMO_OCTAVES[kind]})
        _stretch(tile.active_material, kind)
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
    scene.render.resolution_x, scene.render.resolution_y = stage.DEMO_RESOLUTION
    scene.cycles.samples = 8
    scene.eevee.taa_render_samples = 8
    scene.view_settings.view_transform = "Raw"


HOOKS = {NOISE.id: Hooks(_apply, _demo, demo_fixed=("noise", "octaves"))}  # the demo shows every kind
