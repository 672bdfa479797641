"""Materials and drivers: URP materials made from node groups, the main light bound by drivers, images."""

from __future__ import annotations

import math
import os
import tempfile

import bpy
import numpy as np

from .. import compat
from ..node_groups import builder
from . import applying, editable, imagecheck, ownership
from .registry import ParamError, RecipeError

GROUP_NODE = "URP"  # the group node of a URP material

# A white diffuse surface facing a sun of strength S reflects S / pi (both engines): the "light colour".
INV_PI = 1.0 / math.pi
# Group inputs that bind_main_light drives, when a group has them.
LIGHT_INPUTS = ("Light Direction", "Light Color")


def main_light(scene):
    """The sun with the greatest strength that renders (Unity: the directional light of greatest intensity)."""
    suns = applying.rendered([ob for ob in scene.objects if ob.type == "LIGHT" and ob.data.type == "SUN"], scene)
    if not suns:
        return None
    return max(suns, key=lambda ob: (ob.data.energy, ob.name))


def require_main_light(scene):
    sun = main_light(scene)
    if sun is None:
        raise RecipeError("The scene has no Sun light to shade with: add one (Add > Light > Sun)")
    return sun


def driver(tree, path: str, index: int, expression: str, variables: list[tuple]):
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


def socket_path(node, name: str) -> str:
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
            driver(tree, socket_path(node, direction), axis, expr, quat)
    if color:
        for channel in range(3):
            variables = [("c", "SINGLE_PROP", sun.data, f"color[{channel}]"), ("e", "SINGLE_PROP", sun.data, "energy")]
            driver(tree, socket_path(node, color), channel, f"c*e*{INV_PI:.9f}", variables)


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




def find_material(recipe_id: str, source=None, **extra):
    """The URP material made for ``recipe_id`` from ``source``, recognised by its markers, not its name."""
    return ownership.find(bpy.data.materials, recipe_id, **{ownership.SOURCE_KEY: source}, **extra)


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
    ownership.mark(mat, recipe_id)
    mat.cycles.emission_sampling = "NONE"  # the emission is a look, not a lamp: keep it out of light sampling
    if source is not None:
        mat[ownership.SOURCE_KEY] = source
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
    mod = find_group_modifier(ob, group)
    if mod is None:
        mod = ob.modifiers.new(name, "NODES")
        mod.node_group = group
    ids = builder.socket_identifiers(group)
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
    while material is not None and material.get(ownership.RECIPE_KEY) and material.name not in seen:
        seen.add(material.name)
        material = material.get(ownership.SOURCE_KEY)
    return material


def replace_materials(objects, make):
    """Give every material slot of ``objects`` the URP material ``make(original)`` returns (cached per original).

    Objects without slots get one. The original materials stay in the file (and are remembered on the new
    ones), so applying another recipe later starts again from them: a linked original is only read. A slot
    Blender would not keep the change of is refused (``editable.require_slots``) before any slot changes.
    """
    editable.require_slots(objects)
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
    """An image file as a datablock, or ParamError naming the file. Blender "loads" any file and fails only
    when the pixels are read: a file it cannot decode comes back 0 x 0, and is removed again here."""
    name = os.path.basename(path)
    try:
        early = imagecheck.ends_early(path)
    except OSError as exc:
        raise ParamError(f"{name}: cannot read it ({exc.strerror or exc})") from None
    if early:
        raise ParamError(f"{name}: {early} (damaged or copied in part): use a whole copy")
    known = {im.as_pointer() for im in bpy.data.images}
    try:
        image = bpy.data.images.load(path, check_existing=check_existing)
    except RuntimeError as exc:
        raise ParamError(f"{name}: Blender cannot read it ({exc})") from None
    if tuple(image.size) == (0, 0):
        if image.as_pointer() not in known:
            bpy.data.images.remove(image)
        raise ParamError(f"{name}: not an image Blender can read (damaged, or not the format its name says)")
    if colorspace:
        image.colorspace_settings.name = colorspace
    return image


def normal_map_pixels(du, dv):
    """A tangent-space normal map's pixels, (H, W, 4) in 0..1, from a height field's slopes ``du``, ``dv`` (H x W,
    rows along v), scaled so the steepest slope is 1 (45 degrees): the add-on's generated normal maps."""
    scale = 1.0 / np.hypot(du, dv).max()
    n = np.stack([-du * scale, -dv * scale, np.ones_like(du)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    rgba = np.ones((*du.shape, 4), dtype=np.float32)
    rgba[..., :3] = n * 0.5 + 0.5
    return rgba


TEXTURE_MIN_SIZE = 2  # pixels each way


def load_texture(path: str, colorspace: str | None = None, what: str = "texture"):
    """``load_image`` for an image a material samples as a texture: refused (ParamError naming the file, the image
    removed again when this made it) where it is under TEXTURE_MIN_SIZE pixels either way (a 1 x N image is a
    strip, no texture) or a float image holds a pixel that is not a finite number (8-bit images cannot)."""
    known = {im.as_pointer() for im in bpy.data.images}
    image = load_image(path, colorspace)
    name = os.path.basename(path)
    problem = None
    width, height = image.size
    if min(width, height) < TEXTURE_MIN_SIZE:
        problem = f"{width} x {height} pixels: a {what} needs at least {TEXTURE_MIN_SIZE} x {TEXTURE_MIN_SIZE}"
    elif image.is_float:
        pixels = np.empty(width * height * image.channels, dtype=np.float32)
        image.pixels.foreach_get(pixels)
        bad = np.flatnonzero(~np.isfinite(pixels.reshape(-1, image.channels)).all(axis=1))
        if len(bad):
            problem = (f"{len(bad):,} pixel(s) hold a value that is not a finite number (NaN or inf), the first at "
                       f"({bad[0] % width}, {bad[0] // width}) from the bottom left: no {what} can show them")
    if problem is not None:
        if image.as_pointer() not in known:
            bpy.data.images.remove(image)
        raise ParamError(f"{name}: {problem}")
    return image


def packed_image(name: str, rgba, colorspace: str = "sRGB", file_format: str = "PNG"):
    """A new image datablock holding ``rgba`` (H x W x 4, rows bottom first, as Blender stores them), packed
    into the file, so it renders elsewhere without any file next to it. EXR keeps float32 exactly."""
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
        problem = imagecheck.whole(path, (width, height))  # Blender's writer does not report a full disk
        if problem:
            bpy.data.images.remove(image)
            raise RecipeError(f"{name}: the image to pack into the file could not be written in {folder}: "
                              f"{problem}")
        image.source = "FILE"
        image.pack()
    finally:
        if os.path.exists(path):
            os.remove(path)
        os.rmdir(folder)
    image.filepath_raw = "//" + os.path.basename(path)  # where "Unpack" would write it
    return image


