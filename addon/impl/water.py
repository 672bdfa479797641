"""Water in Blender: the surface modifier (depth, moving coordinates, swell) and the material reading it."""

from __future__ import annotations

import bmesh
import bpy
import numpy as np

from ...node_groups import builder
from ...node_groups import water as specs
from .. import applying, ownership, shading, stage
from ..recipes.water import GROUND_KEY, IMAGE_KEY, MODIFIER, NORMAL_MAP_SEED, NORMAL_MAP_SIZE, WATER, bed_height
from ..registry import Hooks, ParamError

NORMAL_KEY = "urp_water_normal"  # on the two Image Texture nodes of the normal map: "A" or "B"


def normal_map(size: int = NORMAL_MAP_SIZE, seed: int = NORMAL_MAP_SEED):
    """A tileable tangent-space normal map of small wavelets, (size, size, 4) in 0..1: a sum of sine waves
    whose wave vectors are whole numbers of periods across the tile (so it repeats seamlessly), amplitudes
    falling as 1/|k|^1.5, normals from the exact derivatives, steepest slope 1 (45 degrees)."""
    rng = np.random.default_rng(seed)
    k = rng.integers(-9, 10, size=(40, 2))
    k = k[np.abs(k).sum(axis=1) > 1][:24].astype(np.float64)
    amp = 1.0 / np.linalg.norm(k, axis=1) ** 1.5
    phase = rng.uniform(0, 2 * np.pi, len(k))
    t = np.arange(size) / size
    u, v = np.meshgrid(t, t)  # rows along v
    theta = 2 * np.pi * (u[..., None] * k[:, 0] + v[..., None] * k[:, 1]) + phase
    slope = np.cos(theta) * amp * 2 * np.pi
    du, dv = (slope * k[:, 0]).sum(-1), (slope * k[:, 1]).sum(-1)
    return shading.normal_map_pixels(du, dv)


def _normal_image(params):
    """The normal map the water samples: the file in ``normal_map`` (checked: a texture of at least 2 x 2 finite
    pixels), or the add-on's wavelets (packed, made once)."""
    if params["normal_map"]:
        return shading.load_texture(bpy.path.abspath(params["normal_map"]), "Non-Color", "normal map")
    for im in bpy.data.images:
        if im.library is None and im.get(IMAGE_KEY) == WATER.id and im.packed_file is not None:
            return im
    image = shading.packed_image("URP Water Normal", normal_map(), colorspace="Non-Color")
    image[IMAGE_KEY] = WATER.id
    return image


def _inputs(group, values):
    names = builder.socket_identifiers(group)
    return {k: v for k, v in values.items() if k in names}


def _wire(tree, node, image):
    """Attribute nodes for what the surface stored, the normal map sampled at its two moving coordinates."""
    def attribute(name, attr, y):
        n = tree.nodes.new("ShaderNodeAttribute")
        n.attribute_type, n.attribute_name, n.label = "GEOMETRY", attr, name
        n.location = (node.location.x - 600, node.location.y + y)
        return n

    depth = attribute("Water depth", specs.DEPTH_ATTRIBUTE, -280)
    tree.links.new(depth.outputs["Fac"], node.inputs["Water Depth"])
    for i, (socket, attr) in enumerate((("Normal A", specs.UV_A_ATTRIBUTE), ("Normal B", specs.UV_B_ATTRIBUTE))):
        coords = attribute(f"{socket} coordinates", attr, -420 - 200 * i)
        tex = tree.nodes.new("ShaderNodeTexImage")
        tex[NORMAL_KEY] = socket[-1]
        tex.image, tex.extension, tex.interpolation = image, "REPEAT", "Linear"
        tex.label = f"Normal map ({socket[-1]})"
        tex.location = (node.location.x - 330, coords.location.y)
        tree.links.new(coords.outputs["Vector"], tex.inputs["Vector"])
        tree.links.new(tex.outputs["Color"], node.inputs[socket])


def _set_normal_images(tree, image) -> None:
    """The normal map in the water material's two Image Texture nodes (those ``_wire`` made)."""
    for node in tree.nodes:
        if node.bl_idname == "ShaderNodeTexImage" and node.get(NORMAL_KEY) in ("A", "B"):
            node.image = image


def _check(scene, objects, params):
    """The water meshes and the bed (None: the ground is the scene's other meshes), or ParamError."""
    bed = bpy.data.objects[params["bed"]] if params["bed"] else None
    # The bed among the selection (or among all meshes, the CLI's default) is the bed, not water.
    meshes = [ob for ob in applying.require_meshes(objects) if ob != bed]
    if not meshes:  # what was given is at fault (exit 2 on the CLI), not the file
        raise ParamError(f"Bed: {bed.name!r} is the mesh the water would go on: pick the mesh under the water as the "
                         "bed, and select the water mesh")
    return meshes, bed


def _ground(scene, waters):
    """The collection the depth is measured to when no Bed is picked: every mesh that renders in ``scene`` but a
    water's (``waters``, and any other object running the water's surface group), refreshed at each apply. It is
    linked to no scene (its objects render where they are); the modifier's Ground input keeps it in the file."""
    surface = WATER.groups()[0]
    water_pointers = {ob.as_pointer() for ob in waters}
    shown = applying.rendered_collections(scene)

    def is_water(ob):
        return ob.as_pointer() in water_pointers or any(
            m.type == "NODES" and m.node_group is not None and builder.is_ours(m.node_group, surface)
            for m in ob.modifiers)

    ground = [ob for ob in scene.objects
              if ob.type == "MESH" and applying.renders(ob, scene, shown) and not is_water(ob)]
    coll = ownership.find(bpy.data.collections, WATER.id, **{GROUND_KEY: scene.name})
    if coll is None:
        coll = ownership.mark(bpy.data.collections.new(f"URP Water Ground ({scene.name})"), WATER.id,
                              **{GROUND_KEY: scene.name})
    for ob in list(coll.objects):
        if ob not in ground:
            coll.objects.unlink(ob)
    for ob in ground:
        if ob.name not in coll.objects:
            coll.objects.link(ob)
    return coll


def _apply(scene, objects, params):
    meshes, bed = _check(scene, objects, params)
    surface, shader = builder.build_all(WATER.groups())
    values = WATER.socket_values(params)
    surface_values, shading_values = _inputs(surface, values), _inputs(shader, values)
    applying.require_inputs(surface, [*surface_values, "Bed", "Ground"])
    applying.require_inputs(shader, [*shading_values, "Water Depth", "Normal A", "Normal B"])
    image = _normal_image(params)

    def make(source):
        name = shading.material_name("URP Water", source)
        mat, node = shading.group_material(name, shader, WATER.id, {"ALL": "BSDF"}, source)
        if not node.inputs["Water Depth"].is_linked:
            _wire(mat.node_tree, node, image)
        _set_normal_images(mat.node_tree, image)
        shading.set_inputs(node, shading_values)
        mat.surface_render_method = "BLENDED"  # Unity's Transparent surface: one alpha-blended layer, no noise
        return mat

    made = shading.replace_materials(meshes, make)
    ground = _ground(scene, meshes) if bed is None else None
    for ob in meshes:
        shading.group_modifier(ob, surface, MODIFIER, {**surface_values, "Bed": bed, "Ground": ground})
        # The water lets the sun through to the bed in both engines (EEVEE's stochastic transparent shadows
        # would double its render time).
        ob.visible_shadow = False
    over = repr(bed.name) if bed is not None else f"{len(ground.objects)} other mesh(es) of the scene"
    along = "straight down" if params["vertical_depth"] else "along the camera's view"
    return (f"URP Water on {len(meshes)} object(s) over {over}, {len(made)} material(s): depth "
            f"{params['depth']:.3g} m {along}, swell {params['displacement']:.3g} m")


def _bed_mesh(size, n):
    half = size / 2
    grid = [(-half + size * i / n, -half + size * j / n) for j in range(n + 1) for i in range(n + 1)]
    faces = [(j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1, (j + 1) * (n + 1) + i)
             for j in range(n) for i in range(n)]
    mesh = bpy.data.meshes.new("Lake Bed")
    mesh.from_pydata([(x, y, bed_height(x, y)) for x, y in grid], [], faces)
    return mesh


def water_plane(name, size, cuts):
    """A flat size x size grid of (cuts + 1)² vertices at z = 0: dense enough for the swell."""
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=cuts, y_segments=cuts, size=size / 2)
    mesh = bpy.data.meshes.new(name)
    bm.to_mesh(mesh)
    bm.free()
    return mesh


def _demo(scene, params):
    """The chapter's Water scene: a dense water plane over a lake bed that rises to a shore, seen low from the
    shore: pale shallow water in front, deep blue beyond, wavelets catching a low sun ahead."""
    bed = stage.mesh_object(scene, "Lake Bed", _bed_mesh(52.0, 80), (0, 0, 0), "Sand", (0.45, 0.34, 0.2))
    water = stage.mesh_object(scene, "Water", water_plane("Water", 40.0, 160), (0, 0, 0), "Water Original",
                             (0.2, 0.4, 0.6))
    # The sun low ahead (20 degrees up, beyond the lake) glints on the wavelets towards the camera; seen from
    # 36 m up at 22 degrees, the 0.8 m wavelets averaged out into a haze.
    stage.demo_setting(scene, sun_energy=2.2, sun_rotation=(-72, 0, 8), camera_location=(0, -30.0, 7.5),
                       camera_rotation=(75, 0, 0), lens=30, world_name="URP Water Sky",
                       world_color=(0.3, 0.45, 0.7), sun_angle=1.0, samples=(16, 8), view_transform="Standard")
    applying.apply_recipe(WATER, scene, [water], {**params, "bed": bed.name})


HOOKS = {WATER.id: Hooks(_apply, _demo, demo_fixed=("bed",))}  # the demo's own lake bed
