"""Blender helpers shared by recipes: input checks, the main light, materials from node groups, demo stages."""

from __future__ import annotations

import math
from contextlib import contextmanager

import bpy

from .. import compat
from .registry import RecipeError

RECIPE_KEY = "urp_recipe"
SOURCE_KEY = "urp_source"
GROUP_NODE = "URP"

# A white diffuse surface facing a sun of strength S reflects S / pi (both engines): the "light colour".
INV_PI = 1.0 / math.pi
# Group inputs that bind_main_light drives, when a group has them.
LIGHT_INPUTS = ("Light Direction", "Light Color")


def require_meshes(objects) -> list:
    meshes = [ob for ob in objects if ob is not None and ob.type == "MESH"]
    if not meshes:
        raise RecipeError("Select at least one mesh object")
    linked = [ob.name for ob in meshes if ob.library is not None or ob.data.library is not None]
    if linked:
        raise RecipeError(f"Linked objects can't be changed: {', '.join(linked)} (make them local first)")
    return meshes


def main_light(scene):
    """The sun with the greatest strength that renders (Unity: the directional light of greatest intensity)."""
    suns = [
        ob
        for ob in scene.objects
        if ob.type == "LIGHT" and ob.data.type == "SUN" and not ob.hide_render
    ]
    if not suns:
        return None
    return max(suns, key=lambda ob: (ob.data.energy, ob.name))


def require_main_light(scene):
    sun = main_light(scene)
    if sun is None:
        raise RecipeError("The scene has no Sun light to shade with: add one (Add > Light > Sun)")
    return sun


def _driver(tree, path: str, index: int, expression: str, variables: list[tuple]):
    fcurve = tree.driver_add(path, index)
    drv = fcurve.driver
    drv.type = "SCRIPTED"
    drv.expression = expression
    while drv.variables:
        drv.variables.remove(drv.variables[0])
    for name, kind, target_id, setting in variables:
        var = drv.variables.new()
        var.name = name
        var.type = kind
        tgt = var.targets[0]
        if kind == "TRANSFORMS":
            tgt.id = target_id
            tgt.transform_type = setting
            tgt.rotation_mode = "QUATERNION"
            tgt.transform_space = "WORLD_SPACE"
        else:
            tgt.id_type = "LIGHT"
            tgt.id = target_id
            tgt.data_path = setting
    return drv


def _socket_path(node, name: str) -> str:
    """Driver path of a group node input by its identifier, so a socket inserted before it later (a newer
    spec) does not move the driver to another input, as an index would."""
    return f'nodes["{node.name}"].inputs["{node.inputs[name].identifier}"].default_value'


def bind_main_light(tree, node, sun, direction: str | None = "Light Direction", color: str | None = "Light Color"):
    """Drive a group node's light inputs from ``sun`` with simple expressions.

    Simple-expression drivers are evaluated without Python, so the file renders the same with the add-on
    absent and with auto-run scripts off. The direction is the sun's world -Z axis from its world rotation
    quaternion, so parenting and any rotation mode work.
    """
    if direction:
        quat = [(c, "TRANSFORMS", sun, "ROT_" + c.upper()) for c in "wxyz"]
        for axis, expr in enumerate(("-2*(x*z+w*y)", "-2*(y*z-w*x)", "2*(x*x+y*y)-1")):
            _driver(tree, _socket_path(node, direction), axis, expr, quat)
    if color:
        for channel in range(3):
            variables = [("c", "SINGLE_PROP", sun.data, f"color[{channel}]"), ("e", "SINGLE_PROP", sun.data, "energy")]
            _driver(tree, _socket_path(node, color), channel, f"c*e*{INV_PI:.9f}", variables)


def _principled(material):
    if material is None or material.node_tree is None:
        return None
    for node in material.node_tree.nodes:
        if node.bl_idname == "ShaderNodeBsdfPrincipled":
            return node
    return None


def copy_base_color(source, tree, target_socket):
    """Carry the source material's base colour, or the image texture feeding it, into a URP material."""
    if source is None:
        return
    principled = _principled(source)
    if principled is None:
        target_socket.default_value = tuple(source.diffuse_color)
        return
    base = principled.inputs["Base Color"]
    if base.is_linked and base.links[0].from_node.bl_idname == "ShaderNodeTexImage":
        src_tex = base.links[0].from_node
        tex = tree.nodes.new("ShaderNodeTexImage")
        tex.name = "Base Texture"
        for attr in ("image", "interpolation", "projection", "extension"):
            setattr(tex, attr, getattr(src_tex, attr))
        tex.location = (target_socket.node.location.x - 320, target_socket.node.location.y)
        tree.links.new(tex.outputs["Color"], target_socket)
    else:
        target_socket.default_value = tuple(base.default_value)


def require_inputs(group, names) -> None:
    """Refuse, before any change, a group that lacks an input the recipe sets (made by a newer add-on)."""
    from ..node_groups.builder import interface_sockets

    have = {it.name for it in interface_sockets(group, "INPUT")}
    missing = [n for n in names if n not in have]
    if missing:
        raise RecipeError(f"The node group {group.name!r} has no input {', '.join(map(repr, missing))}: it was made "
                          "by another version of the add-on. Update the add-on, or delete the group to rebuild it")


def find_material(recipe_id: str, source=None):
    """The URP material made for ``recipe_id`` from ``source``, recognised by its markers, not its name."""
    for mat in bpy.data.materials:
        if mat.library is None and mat.get(RECIPE_KEY) == recipe_id and mat.get(SOURCE_KEY) == source:
            return mat
    return None


def material_name(title: str, source) -> str:
    """The name of a URP material made from ``source``: "<source> (<title>)", or the title alone."""
    return f"{source.name} ({title})" if source is not None else title


def group_material(name: str, group, recipe_id: str, outputs: dict[str, str], source=None):
    """Make (or reuse) a material whose tree is one group node feeding a Material Output per engine target.

    ``outputs`` maps a Material Output target ('ALL', 'EEVEE', 'CYCLES') to the group output socket name.
    Our materials are found by their markers; a user's material of the same name is never touched.
    """
    mat = find_material(recipe_id, source)
    if mat is None:
        mat = compat.new_material(name)
    tree = mat.node_tree
    node = tree.nodes.get(GROUP_NODE)
    if node is not None and node.bl_idname == "ShaderNodeGroup" and node.node_tree == group:
        # Applying again only changes input values: EEVEE keeps its compiled shader (a rebuilt tree would
        # recompile, and a render started meanwhile can still show the old one).
        return mat, node
    if tree.animation_data:
        for fc in list(tree.animation_data.drivers):
            tree.animation_data.drivers.remove(fc)
    tree.nodes.clear()
    node = tree.nodes.new("ShaderNodeGroup")
    node.name = GROUP_NODE
    node.node_tree = group
    node.width = 240
    for i, (target, socket) in enumerate(outputs.items()):
        out = tree.nodes.new("ShaderNodeOutputMaterial")
        out.name = f"Material Output {target}"
        out.target = target
        out.location = (340, -160 * i)
        out.is_active_output = i == 0
        tree.links.new(node.outputs[socket], out.inputs["Surface"])
    mat[RECIPE_KEY] = recipe_id
    mat.cycles.emission_sampling = "NONE"  # the emission is a look, not a lamp: keep it out of light sampling
    if source is not None:
        mat[SOURCE_KEY] = source
        if "Base Color" in node.inputs:  # groups that make their own colour (wood) take none
            copy_base_color(source, tree, node.inputs["Base Color"])
        mat.diffuse_color = source.diffuse_color  # viewport solid colour stays recognisable
    return mat, node


def find_group_modifier(ob, group):
    """The object's geometry-nodes modifier running ``group`` (whatever the user renamed it to), or None."""
    return next((m for m in ob.modifiers if m.type == "NODES" and m.node_group == group), None)


def group_modifier(ob, group, name: str, values: dict):
    """The object's geometry-nodes modifier running ``group`` (added as ``name`` when there is none), its inputs
    set from ``values`` (input name -> value)."""
    from ..node_groups.builder import socket_identifiers

    mod = find_group_modifier(ob, group)
    if mod is None:
        mod = ob.modifiers.new(name, "NODES")
        mod.node_group = group
    ids = socket_identifiers(group)
    for key, value in values.items():
        compat.set_modifier_input(mod, ids[key], value)
    ob.update_tag()
    return mod


def set_inputs(node, values: dict) -> None:
    for name, value in values.items():
        node.inputs[name].default_value = value


def original_material(material):
    """Walk back from a URP material to the material it was made from."""
    seen = set()
    while material is not None and material.get(RECIPE_KEY) and material.name not in seen:
        seen.add(material.name)
        material = material.get(SOURCE_KEY)
    return material


def replace_materials(objects, make):
    """Give every material slot of ``objects`` the URP material ``make(original)`` returns (cached per original).

    Objects without slots get one. The original materials stay in the file (and are remembered on the new
    ones), so applying another recipe later starts again from them.
    """
    made = {}
    for ob in objects:
        if not ob.material_slots:
            ob.data.materials.append(None)
        for slot in ob.material_slots:
            src = original_material(slot.material)
            key = src.name if src is not None else None
            if key not in made:
                made[key] = make(src)
            slot.material = made[key]
    return list(made.values())


def load_image(path: str, colorspace: str | None = None, check_existing: bool = True):
    """An image file as a datablock, or RecipeError naming the file. Blender "loads" any file and fails only
    when the pixels are read: a file it cannot decode comes back 0 x 0, and is removed again here."""
    import os

    name = os.path.basename(path)
    known = {im.as_pointer() for im in bpy.data.images}
    try:
        image = bpy.data.images.load(path, check_existing=check_existing)
    except RuntimeError as exc:
        raise RecipeError(f"{name}: Blender cannot read it ({exc})") from None
    if tuple(image.size) == (0, 0):
        if image.as_pointer() not in known:
            bpy.data.images.remove(image)
        raise RecipeError(f"{name}: not an image Blender can read (damaged, or not the format its name says)")
    if colorspace:
        image.colorspace_settings.name = colorspace
    return image


def packed_image(name: str, rgba, colorspace: str = "sRGB", file_format: str = "PNG"):
    """A new image datablock holding ``rgba`` (H x W x 4, rows bottom first, as Blender stores them), packed
    into the file, so it renders elsewhere without any file next to it. EXR keeps float32 exactly."""
    import os
    import tempfile

    height, width = rgba.shape[:2]
    is_float = file_format == "OPEN_EXR"
    image = bpy.data.images.new(name, width, height, alpha=True, float_buffer=is_float)
    image.colorspace_settings.name = colorspace  # before the pixels: saving would convert them otherwise
    image.pixels.foreach_set(rgba.astype("float32").ravel())
    folder = tempfile.mkdtemp(prefix="urp_image_")
    path = os.path.join(folder, bpy.path.clean_name(name) + (".exr" if is_float else ".png"))
    try:
        image.filepath_raw = path
        image.file_format = file_format
        image.save()
        image.source = "FILE"
        image.pack()
    finally:
        if os.path.exists(path):
            os.remove(path)
        os.rmdir(folder)
    image.filepath_raw = "//" + os.path.basename(path)  # where "Unpack" would write it
    return image


# ---------------------------------------------------------------------------------------- applying a recipe

# Datablock collections a recipe may add to; objects first, so data they use is free when it is removed.
_ID_COLLECTIONS = ("objects", "scenes", "meshes", "materials", "node_groups", "lights", "cameras", "worlds",
                   "images", "collections", "textures", "curves", "pointclouds", "volumes", "lightprobes", "actions")


@contextmanager
def transaction(objects=(), view_layers=()):
    """All or nothing: if the body raises, the datablocks it made are removed, and the given objects' material
    slots and modifiers and the view layers' pass settings are put back, so a failed apply leaves the file as
    it was. Checks still come first: this is the safety net under them."""
    before = {name: {i.as_pointer() for i in getattr(bpy.data, name)} for name in _ID_COLLECTIONS}
    slots = [(ob, len(ob.data.materials), [s.material for s in ob.material_slots], [m.name for m in ob.modifiers])
             for ob in objects]
    passes = [(layer, {p.identifier: getattr(layer, p.identifier) for p in layer.bl_rna.properties
                       if p.identifier.startswith("use_pass_")}) for layer in view_layers]
    try:
        yield
    except BaseException:
        for ob, count, materials, modifiers in slots:
            for mod in [m for m in ob.modifiers if m.name not in modifiers]:
                ob.modifiers.remove(mod)
            while len(ob.data.materials) > count:
                ob.data.materials.pop()
            for slot, mat in zip(ob.material_slots, materials):
                slot.material = mat
        for layer, values in passes:
            for key, value in values.items():
                setattr(layer, key, value)
        for name in _ID_COLLECTIONS:
            coll = getattr(bpy.data, name)
            for made in [i for i in coll if i.as_pointer() not in before[name]]:
                coll.remove(made)
        raise


def require_objects(recipe, params) -> None:
    """OBJECT and COLLECTION parameters name datablocks that exist, objects of an accepted type (checked before
    any change)."""
    for p in recipe.params:
        if p.type == "COLLECTION" and params.get(p.id) and bpy.data.collections.get(params[p.id]) is None:
            raise RecipeError(f"{p.name}: no collection named {params[p.id]!r}")
        if p.type != "OBJECT" or not params.get(p.id):
            continue
        ob = bpy.data.objects.get(params[p.id])
        if ob is None:
            raise RecipeError(f"{p.name}: no object named {params[p.id]!r}")
        if p.object_types and ob.type not in p.object_types:
            raise RecipeError(f"{p.name}: {ob.name!r} is a {ob.type.lower()}, not a "
                              f"{' or '.join(t.lower() for t in p.object_types)}")


def render_layers(scene) -> list:
    return [layer for layer in scene.view_layers if layer.use]


def apply_recipe(recipe, scene, objects, params) -> str:
    """Apply ``recipe`` with checked ``params`` (from ``recipe.resolve``): every check, then the change, all or
    nothing. Object recipes take the meshes among ``objects``; scene recipes ignore them."""
    from ..node_groups import builder

    require_objects(recipe, params)
    targets = require_meshes(objects) if recipe.target == "OBJECTS" else []
    passes = recipe.hook("passes")
    layers = render_layers(scene) if passes else []
    # Our groups edited by hand are rebuilt by the apply: say so, since the edit is gone.
    edited = [spec.name for spec in recipe.groups()
              if (group := builder.find(spec)) is not None and builder.status(group, spec) == "modified"]
    with transaction(targets, layers):
        for layer in layers:
            for name in passes(params):
                setattr(layer, name, True)
        message = recipe.apply(scene, targets, params)
    if edited:
        message += f"; rebuilt the edited node group(s) {', '.join(edited)} from the add-on's spec"
    return message


def build_demo(recipe, scene, params) -> None:
    """Fill ``scene`` with the recipe's demo; on failure nothing it made is left behind."""
    with transaction():
        recipe.build_demo(scene, params)


def create_demo_scene(recipe, params, name: str):
    """A new scene holding the recipe's demo; on failure the scene and all it made are removed."""
    with transaction():
        scene = bpy.data.scenes.new(name)
        recipe.build_demo(scene, params)
    return scene


def run_bake(recipe, scene, params, report=print) -> None:
    """Run a recipe's bake to the end outside the UI, one progress line per step (background mode, CLI)."""
    steps = recipe.hook("bake")(scene, params)
    try:
        for done, total, text in steps:
            report(f"[{done}/{total}] {text}")
    finally:
        steps.close()


# ---------------------------------------------------------------------------------------------- demo stages


def _principled_material(name, color):
    mat = compat.new_material(name)
    bsdf = mat.node_tree.nodes.get("Principled BSDF")
    bsdf.inputs["Base Color"].default_value = (*color, 1.0)
    mat.diffuse_color = (*color, 1.0)
    return mat


def _mesh_object(scene, name, mesh, location, material_name, color, collection=None):
    ob = bpy.data.objects.new(name, mesh)
    ob.location = location
    mesh.materials.append(_principled_material(material_name, color))
    (collection or scene.collection).objects.link(ob)
    return ob


def _box(name, size, uvs=False):
    """A box mesh of ``size`` (x, y, z) centred on its origin; ``uvs``: each face's UVs 0..1."""
    import bmesh

    bm = bmesh.new()
    if uvs:
        bm.loops.layers.uv.new("UVMap")  # calc_uvs fills an existing UV layer
    bmesh.ops.create_cube(bm, size=1.0, calc_uvs=uvs)
    bmesh.ops.scale(bm, vec=size, verts=bm.verts)
    mesh = bpy.data.meshes.new(name)
    bm.to_mesh(mesh)
    bm.free()
    return mesh


def _uv_sphere(name, radius=1.0, segments=64, rings=32):
    import bmesh

    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=segments, v_segments=rings, radius=radius, calc_uvs=True)
    mesh = bpy.data.meshes.new(name)
    bm.to_mesh(mesh)
    bm.free()
    mesh.shade_smooth()
    return mesh


def _torus(name, major=0.8, minor=0.3, major_segments=64, minor_segments=24):
    verts, faces = [], []
    for i in range(major_segments):
        a = 2 * math.pi * i / major_segments
        for j in range(minor_segments):
            b = 2 * math.pi * j / minor_segments
            r = major + minor * math.cos(b)
            verts.append((r * math.cos(a), r * math.sin(a), minor * math.sin(b)))
    for i in range(major_segments):
        for j in range(minor_segments):
            i2, j2 = (i + 1) % major_segments, (j + 1) % minor_segments
            faces.append((i * minor_segments + j, i2 * minor_segments + j, i2 * minor_segments + j2,
                          i * minor_segments + j2))
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.shade_smooth()
    return mesh


def _monkey(name):
    import bmesh

    bm = bmesh.new()
    bmesh.ops.create_monkey(bm)
    bmesh.ops.subdivide_edges(bm, edges=bm.edges[:], cuts=1, use_smooth_even=True, smooth=1.0)
    mesh = bpy.data.meshes.new(name)
    bm.to_mesh(mesh)
    bm.free()
    mesh.shade_smooth()
    return mesh


def _plane(name, size):
    h = size / 2
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([(-h, -h, 0), (h, -h, 0), (h, h, 0), (-h, h, 0)], [], [(0, 1, 2, 3)])
    return mesh


DEMO_RESOLUTION = (640, 360)  # the gallery's size


def demo_setting(scene, *, sun_energy, sun_rotation, camera_location, camera_rotation, world_name, world_color,
                 lens=None, clip_end=None, sun_angle=None, samples=None, view_transform="AgX"):
    """A demo's sun, camera, world and gallery render settings. Rotations in degrees; ``samples`` (Cycles,
    EEVEE) or None to keep the scene's. Returns the camera."""
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
    sun.data.energy = sun_energy
    if sun_angle is not None:
        sun.data.angle = math.radians(sun_angle)
    sun.rotation_euler = tuple(math.radians(a) for a in sun_rotation)
    scene.collection.objects.link(sun)
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location = camera_location
    cam.rotation_euler = tuple(math.radians(a) for a in camera_rotation)
    if lens is not None:
        cam.data.lens = lens
    if clip_end is not None:
        cam.data.clip_end = clip_end
    scene.collection.objects.link(cam)
    scene.camera = cam
    world = compat.new_world(world_name)
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (*world_color, 1.0)
    scene.world = world
    scene.render.resolution_x, scene.render.resolution_y = DEMO_RESOLUTION
    if samples is not None:
        scene.cycles.samples, scene.eevee.taa_render_samples = samples
    scene.view_settings.view_transform = view_transform
    return cam


def demo_stage(scene):
    """The e-book's toon scene in miniature: sphere, torus and a monkey on a ground plane, one sun, a camera.

    Returns (objects, ground): the three shapes and the ground plane.
    """
    sphere = _mesh_object(scene, "Sphere", _uv_sphere("Sphere"), (-2.4, 0, 1), "Coral", (0.9, 0.3, 0.2))
    torus = _mesh_object(scene, "Torus", _torus("Torus"), (0, 0, 0.9), "Teal", (0.1, 0.6, 0.55))
    torus.rotation_euler = (math.radians(70), 0, math.radians(15))
    monkey = _mesh_object(scene, "Suzanne", _monkey("Suzanne"), (2.4, 0, 1), "Gold", (0.95, 0.7, 0.15))
    monkey.rotation_euler = (0, 0, math.radians(-20))
    ground = _mesh_object(scene, "Ground", _plane("Ground", 14), (0, 0, 0), "Ground", (0.7, 0.7, 0.72))

    sun_data = bpy.data.lights.new("Sun", "SUN")
    sun_data.energy = 3.0
    sun_data.angle = math.radians(2.0)
    sun = bpy.data.objects.new("Sun", sun_data)
    sun.rotation_euler = (math.radians(40), 0, math.radians(-55))
    scene.collection.objects.link(sun)

    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location = (0, -9.0, 3.2)
    cam.rotation_euler = (math.radians(76), 0, 0)
    cam.data.lens = 40
    scene.collection.objects.link(cam)
    scene.camera = cam

    world = compat.new_world("URP Demo World")
    world.color = (0.05, 0.05, 0.06)
    bg = world.node_tree.nodes.get("Background")
    bg.inputs["Color"].default_value = (0.05, 0.05, 0.06, 1.0)
    # The background is seen but lights nothing, as Unity's toon recipes take only the main light.
    path = world.node_tree.nodes.new("ShaderNodeLightPath")
    path.location = (bg.location.x - 220, bg.location.y)
    world.node_tree.links.new(path.outputs["Is Camera Ray"], bg.inputs["Strength"])
    scene.world = world

    scene.render.resolution_x, scene.render.resolution_y = 640, 360
    scene.render.resolution_percentage = 100
    # Toon bands are display values: keep them as they are instead of tone mapping them.
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.cycles.samples = 32
    scene.eevee.taa_render_samples = 16
    return [sphere, torus, monkey], ground
