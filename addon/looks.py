"""Bake Look to Textures: a URP material's look baked into image textures, for glTF, FBX and game engines.

A URP material's look is a node group, and no exporter carries a group node: exported, the material comes out
untextured grey. ``bake_look`` bakes what a recipe declares of its look (``Recipe.look_textures``) with Cycles on
the CPU into the object's UVs (Smart UV Project first, where the mesh has none), and gives the object a copy of
each URP material made of a Principled BSDF and Image Texture nodes, which the exporters carry:

- ``base_color``, ``roughness``: the Principled BSDF's input inside the look's group, wired to an Emission
  shader in a temporary copy of the group and baked as emitted light (Cycles' EMIT bake), so what is baked is the
  input's value itself, whatever the surface's alpha or metallic does to its diffuse colour;
- ``emission``: an unlit look (the noise, the simple toon's shades), the light it emits (an EMIT bake);
- ``radiance``: a lit look that is the same from every view (the toon ramp's bands and cast shadows), all the
  light Cycles renders leaving it (a COMBINED bake), for the lights as they are when baked.

The last two become the copy's Emission Color over a black base colour, with an Emission Strength above 1 where
the look is brighter than white.

A texture that bakes to one value everywhere becomes that value on the Principled BSDF instead of an image. The
images are PNG files in ``textures/`` next to the saved .blend, ``<object>_<material>_<texture>.png``, each
written through ``paths.write``, or packed into the file when it is unsaved. Nothing of the user's is replaced:
the URP material stays in the file, recorded on its copy (``ownership.SOURCE_KEY``, as on every URP material
made from another), so ``clear_look`` puts it back and applying a recipe again starts from the original material.
docs/export.md says what each recipe's look becomes.
"""

from __future__ import annotations

import os
from contextlib import contextmanager

import bpy
import numpy as np

from .. import compat
from ..node_groups import builder
from . import applying, editable, outputs, ownership, paths, registry, shading
from .base import LOOK_SIZES
from .registry import ParamError, RecipeError

WHAT = "Bake Look to Textures"
BAKED_KEY = "urp_baked"  # on a baked copy and its images: the size the textures were baked at
FOLDER = "textures"  # next to the saved .blend
SIZE_MIN, SIZE_DEFAULT, SIZE_MAX = LOOK_SIZES
# Each texture: the Cycles bake that makes it, the Principled BSDF input of the look it is read from (None: the
# whole look as light), the colour space of its image.
TEXTURES = {"base_color": ("EMIT", "Base Color", "sRGB"), "roughness": ("EMIT", "Roughness", "Non-Color"),
            "emission": ("EMIT", None, "sRGB"), "radiance": ("COMBINED", None, "sRGB")}
LIGHT = ("emission", "radiance")  # the textures of a look that is light: the copy's Emission Color
# Samples per texel: an EMIT bake reads a value, one sample is exact; a COMBINED bake traces the light (its noise
# at 4: docs/performance.md, "Bake Look to Textures").
SAMPLES = {"EMIT": 1, "COMBINED": 4}
UNIFORM = 0.5 / 255  # a texture whose stored values span less than this is one value


def _source(material):
    """The URP material a slot's material stands for: itself, or the one a baked copy was made from."""
    if material is not None and material.get(BAKED_KEY) is not None and ownership.is_ours(material):
        return material.get(ownership.SOURCE_KEY)
    return material


def look_recipe(material):
    """The recipe of a URP material (or of the URP material a baked copy was made from) whose look bakes to
    textures, else None."""
    material = _source(material)
    if not ownership.is_ours(material) or material.get(BAKED_KEY) is not None:
        return None
    try:
        recipe = registry.get(material[ownership.RECIPE_KEY])
    except KeyError:  # a recipe of another version of the add-on, or a script's own now gone
        return None
    return recipe if recipe.look_textures else None


def baked_recipes() -> list:
    """Every recipe whose look bakes to textures, in registry order."""
    return [r for r in registry.recipes() if r.look_textures]


def _clean(name: str) -> str:
    return bpy.path.clean_name(name)


def _modifier_look(ob):
    """The recipe whose look bakes that one of ``ob``'s geometry-nodes modifiers runs, the modifier making the mesh
    (the terrain's grid, UV map included: ``GroupSpec.makes_geometry``), else None."""
    for mod in ob.modifiers:
        if mod.type != "NODES" or mod.node_group is None:
            continue
        for recipe in baked_recipes():
            spec = recipe.groups()[0] if recipe.specs else None
            if spec is not None and spec.makes_geometry() and builder.is_ours(mod.node_group, spec):
                return recipe
    return None


def _holders(ob):
    """Where ``ob`` holds a material: ("slot", index) for its material slots, ("input", modifier, identifier)
    for the Material inputs of its geometry-nodes modifiers (a Set Material node's: what the mesh they make
    renders with)."""
    holders = [("slot", i) for i in range(len(ob.material_slots))]
    for mod in ob.modifiers:
        if mod.type == "NODES" and mod.node_group is not None:
            holders += [("input", mod.name, it.identifier) for it in mod.node_group.interface.items_tree
                        if it.item_type == "SOCKET" and it.in_out == "INPUT" and it.socket_type == "NodeSocketMaterial"]
    return holders


def _held(ob, holder):
    if holder[0] == "slot":
        return ob.material_slots[holder[1]].material
    return compat.modifier_input(ob.modifiers[holder[1]], holder[2])


def _hold(ob, holder, material) -> None:
    if holder[0] == "slot":
        ob.material_slots[holder[1]].material = material
    else:
        compat.set_modifier_input(ob.modifiers[holder[1]], holder[2], material)
        ob.update_tag()


class _Job:
    """One object's bake: its URP materials (each with the holders that hold it: ``_holders``) and where their
    textures go. An object whose mesh a URP modifier makes (``modifier``: the terrain) is baked as a temporary copy
    of its evaluated mesh, on the UV map the modifier makes: Cycles bakes only an object whose own mesh has faces."""

    def __init__(self, ob, modifier=None):
        self.ob = ob
        self.modifier = modifier
        self.unwrap = modifier is None and not ob.data.uv_layers
        self.uv_map = None  # the evaluated mesh's UV map, for a modifier's mesh
        self.materials: dict = {}  # URP material -> (recipe, [holders])
        self.old: set = set()  # the baked copies it holds now, replaced by the new ones

    def textures(self):
        """(URP material, recipe, texture name, image name) for each texture to bake."""
        for mat, (recipe, _slots) in self.materials.items():
            for texture in recipe.look_textures:
                yield mat, recipe, texture, _clean(f"{self.ob.name}_{mat.name}_{texture}")


def _check_size(size) -> int:
    if isinstance(size, bool) or not isinstance(size, int) or not SIZE_MIN <= size <= SIZE_MAX:
        raise ParamError(f"size must be a whole number of pixels between {SIZE_MIN} and {SIZE_MAX}, not {size!r}")
    return size


def _jobs(scene, layer, objects) -> list[_Job]:
    """Every check on the objects, before anything changes: a _Job each, or RecipeError / ParamError."""
    meshes = [ob for ob in objects if ob is not None and ob.type == "MESH"]
    if not meshes:
        raise RecipeError("Select a mesh object with a URP material to bake its look")
    editable.require_objects(meshes)  # its slots, its mesh (the UV map an unwrap adds)
    editable.require_slots(meshes)
    seen = {}
    for ob in meshes:
        other = seen.setdefault(ob.data.as_pointer(), ob)
        if other is not ob:
            raise RecipeError(f"{other.name!r} and {ob.name!r} share the mesh {ob.data.name!r}, and so its UVs "
                              "and materials: bake one of them")
    jobs = []
    depsgraph = bpy.context.evaluated_depsgraph_get()
    for ob in meshes:
        modifier = _modifier_look(ob)
        evaluated = ob.evaluated_get(depsgraph).data if modifier is not None else ob.data
        if not evaluated.polygons:
            raise RecipeError(f"{ob.name!r} has no faces to bake a texture onto")
        if not ob.visible_get(view_layer=layer):
            raise RecipeError(f"{ob.name!r} is hidden: show it to bake its look (the unwrap and the bake need it)")
        if not applying.renders(ob, scene):
            raise RecipeError(f"{ob.name!r} does not render (Disable in Renders, or its collection): Cycles bakes "
                              "only what renders")
        job = _Job(ob, modifier)
        if modifier is not None:
            job.uv_map = compat.named_uv_map(evaluated)
            if job.uv_map is None:
                raise RecipeError(f"The {modifier.title} modifier of {ob.name!r} makes no UV map: apply the recipe "
                                  "again")
            rendered = {m.original for m in evaluated.materials if m is not None}
        for holder in _holders(ob):
            held = _held(ob, holder)
            mat = _source(held)
            if mat is not None and ownership.RECIPE_KEY in mat:
                where = editable.problem(mat)
                if where is not None:
                    raise ParamError(f"The material {mat.name!r} of {ob.name!r} comes from {where}: make it local "
                                     "first")
            recipe = look_recipe(mat)
            if recipe is None and modifier is not None and held in rendered:
                recipe = modifier  # the modifier's mesh renders the material: the recipe's look is it
            if recipe is None:
                continue
            job.materials.setdefault(mat, (recipe, []))[1].append(holder)
            if held is not mat:
                job.old.add(held)
        if not job.materials:
            titles = ", ".join(r.title for r in baked_recipes())
            raise RecipeError(f"{ob.name!r} has no URP material whose look bakes to textures: apply one of {titles} "
                              "to it first, or leave it out of the selection")
        jobs.append(job)
    return jobs


def _ours(image) -> bool:
    return ownership.is_ours(image) and image.get(BAKED_KEY) is not None


def _targets(jobs) -> tuple[str | None, dict, bool]:
    """The textures' folder (None: packed into the unsaved file), image name -> its file, each checked for writing
    (``paths.output_file``, ``outputs.require``) before anything changes, and whether the folder was made now (it
    must exist for the checks: removed again on a refusal). A file an earlier bake wrote (an image of ours) may be
    written again; every other file the open .blend reads may not."""
    if not bpy.data.filepath:
        return None, {}, False
    folder = os.path.join(os.path.dirname(bpy.path.abspath(bpy.data.filepath)), FOLDER)
    files = {name: os.path.join(folder, name + ".png") for job in jobs for *_rest, name in job.textures()}
    made = not os.path.lexists(folder)
    if made:
        if not os.access(os.path.dirname(folder), os.W_OK | os.X_OK):
            raise ParamError(f"{WHAT}: cannot write {folder}: no permission to write in {os.path.dirname(folder)}")
        try:
            os.mkdir(folder)
        except OSError as exc:
            raise ParamError(f"{WHAT}: {paths.os_error(exc, folder)}") from None
    try:
        for path in files.values():
            paths.output_file(path, WHAT, extensions=(".png",), protect=[(bpy.data.filepath, paths.OPEN_BLEND)])
        ours = [bpy.path.abspath(im.filepath) for im in bpy.data.images if _ours(im) and im.filepath]
        inputs = [(p, label) for p, label in outputs.file_inputs() if not any(paths.same_file(p, o) for o in ours)]
        problem = outputs.clash([(p, WHAT) for p in files.values()], inputs)
        if problem:
            raise ParamError(problem)
    except (paths.PathError, ParamError) as exc:
        if made:
            os.rmdir(folder)
        raise ParamError(str(exc)) from None
    return folder, files, made


# ------------------------------------------------------------------------------------------------ the bake


def _output(tree):
    """The Material Output node Cycles renders."""
    return tree.get_output_node("CYCLES")


def _principled_input(tree, name: str):
    """The Principled BSDF input ``name`` that a URP material's look group feeds its surface from: (the group
    node, the group's output socket identifier, the Principled BSDF inside the group), or (None, None, the
    Principled BSDF) for a material whose surface is a Principled BSDF itself (the terrain's); RecipeError else."""
    out = _output(tree)
    surface = out.inputs["Surface"] if out is not None else None
    if surface is not None and surface.is_linked and surface.links[0].from_node.bl_idname == "ShaderNodeBsdfPrincipled":
        return None, None, surface.links[0].from_node
    if surface is None or not surface.is_linked or surface.links[0].from_node.bl_idname != "ShaderNodeGroup":
        raise RecipeError(f"{tree.id_data.name!r}: its surface is no URP look group nor a Principled BSDF, so it "
                          f"has no {name} to bake")
    link = surface.links[0]
    group = link.from_node.node_tree
    group_out = next((n for n in group.nodes if n.bl_idname == "NodeGroupOutput" and n.is_active_output), None)
    inner = group_out.inputs[link.from_socket.identifier] if group_out is not None else None
    bsdf = inner.links[0].from_node if inner is not None and inner.is_linked else None
    if bsdf is None or bsdf.bl_idname != "ShaderNodeBsdfPrincipled":
        raise RecipeError(f"{group.name!r}: no Principled BSDF makes its surface, so it has no {name} to bake")
    return link.from_node, link.from_socket.identifier, bsdf


def _emit(mat, name: str):
    """Wire the look's Principled BSDF input ``name`` to an Emission shader as the surface, in a copy of the look's
    group on the temporary material ``mat`` (or in ``mat`` itself, whose surface is a Principled BSDF); returns the
    group copy (removed after the bake), or None."""
    node, identifier, bsdf = _principled_input(mat.node_tree, name)
    if node is None:
        _wire_emission(mat.node_tree, bsdf.inputs[name], _output(mat.node_tree).inputs["Surface"])
        return None
    group = node.node_tree.copy()
    for key in [k for k in group.keys() if k.startswith("urp_")]:  # no copy is ever taken for the add-on's group
        del group[key]
    node.node_tree = group
    group_out = next(n for n in group.nodes if n.bl_idname == "NodeGroupOutput" and n.is_active_output)
    bsdf = group_out.inputs[identifier].links[0].from_node
    _wire_emission(group, bsdf.inputs[name], group_out.inputs[identifier])
    return group


def _wire_emission(tree, socket, surface) -> None:
    """An Emission shader of strength 1 showing ``socket``'s value (what feeds it, or its own value) into
    ``surface``, in ``tree``."""
    emit = tree.nodes.new("ShaderNodeEmission")
    if socket.is_linked:
        tree.links.new(socket.links[0].from_socket, emit.inputs["Color"])
    else:
        value = socket.default_value
        emit.inputs["Color"].default_value = (*value[:3], 1.0) if hasattr(value, "__len__") else (value,) * 3 + (1.0,)
    emit.inputs["Strength"].default_value = 1.0
    tree.links.new(emit.outputs["Emission"], surface)


@contextmanager
def _cycles(scene, samples: int):
    """The scene set to bake with Cycles on the CPU at ``samples`` each texel, put back afterwards. Denoising off:
    with it on, a bake takes about six times as long (docs/performance.md, "Bake Look to Textures")."""
    cycles = scene.cycles
    settings = {"device": "CPU", "samples": samples, "time_limit": 0.0, "use_adaptive_sampling": False,
                "use_denoising": False}
    saved = scene.render.engine, {key: getattr(cycles, key) for key in settings}
    scene.render.engine = "CYCLES"
    for key, value in settings.items():
        setattr(cycles, key, value)
    try:
        yield
    finally:
        scene.render.engine = saved[0]
        for key, value in saved[1].items():
            setattr(cycles, key, value)


@contextmanager
def _bake_object(scene, job: _Job):
    """The object Cycles bakes for ``job``: its own, or for a modifier's mesh a temporary object of its evaluated
    mesh in its place, its UV map active (the object itself hidden from renders meanwhile)."""
    if job.modifier is None:
        yield job.ob
        return
    ob = job.ob
    depsgraph = bpy.context.evaluated_depsgraph_get()
    mesh = bpy.data.meshes.new_from_object(ob.evaluated_get(depsgraph), preserve_all_data_layers=True,
                                           depsgraph=depsgraph)
    mesh.uv_layers.active = mesh.uv_layers[job.uv_map]
    copy = bpy.data.objects.new(f"urp_bake_{ob.name}", mesh)
    copy.matrix_world = ob.matrix_world
    scene.collection.objects.link(copy)
    hidden = ob.hide_render
    ob.hide_render = True
    try:
        yield copy
    finally:
        ob.hide_render = hidden
        bpy.data.objects.remove(copy)
        bpy.data.meshes.remove(mesh)


def _bake_pass(scene, layer, job: _Job, kind: str, wanted: dict, size: int) -> dict:
    """One Cycles bake of ``job``'s object: ``wanted`` maps its URP materials to the Principled BSDF input to read
    (None: the whole look as light); returns each one's (size, size, 4) linear pixels, rows bottom first."""
    with _bake_object(scene, job) as ob:
        return _bake_slots(scene, layer, ob, kind, wanted, size)


def _bake_slots(scene, layer, ob, kind: str, wanted: dict, size: int) -> dict:
    """``_bake_pass`` on the object ``ob``. Every slot holds a temporary copy of its material for the bake, with
    an Image Texture node to bake into (a pixel's image for a slot of no texture): the user's materials, ours and
    the slots are as they were after."""
    made_images, made_materials, made_groups, targets = [], [], [], {}
    saved = [slot.material for slot in ob.material_slots]
    try:
        for index, slot in enumerate(ob.material_slots):
            mat = _source(slot.material)
            if mat is not None and mat in wanted:
                temp = mat.copy()
                if wanted[mat] is not None:
                    group = _emit(temp, wanted[mat])
                    if group is not None:
                        made_groups.append(group)
                image = targets.get(mat)
                if image is None:
                    image = targets[mat] = bpy.data.images.new(f"urp_bake_{index}", size, size, alpha=True,
                                                               float_buffer=True)
                    image.generated_color = (0.0, 0.0, 0.0, 0.0)  # unreached: alpha 0 (compat.py, "baking")
                    made_images.append(image)
            else:
                temp = slot.material.copy() if slot.material is not None else compat.new_material("urp_bake_slot")
                compat.node_tree(temp)  # 4.5: a material of no nodes gets them (on the copy only)
                image = bpy.data.images.new(f"urp_bake_{index}", 1, 1, alpha=True, float_buffer=True)
                made_images.append(image)
            made_materials.append(temp)
            node = temp.node_tree.nodes.new("ShaderNodeTexImage")
            node.image = image
            temp.node_tree.nodes.active = node
            slot.material = temp
        margin = max(2, size // 64)
        filters = {"EMIT", "DIRECT", "INDIRECT", "COLOR", "DIFFUSE", "GLOSSY", "TRANSMISSION"}
        with _cycles(scene, SAMPLES[kind]), bpy.context.temp_override(
                scene=scene, view_layer=layer, active_object=ob, object=ob, selected_objects=[ob],
                selected_editable_objects=[ob]):
            try:
                bpy.ops.object.bake(type=kind, pass_filter=filters, margin=margin, use_clear=False,
                                    use_selected_to_active=False, target="IMAGE_TEXTURES", save_mode="INTERNAL")
            except RuntimeError as exc:
                said = " ".join(str(exc).replace("Error:", "").split())
                raise RecipeError(f"{WHAT}: Cycles could not bake {ob.name!r}: {said}") from None
        out = {}
        for mat, image in targets.items():
            pixels = np.empty(size * size * 4, dtype=np.float32)
            image.pixels.foreach_get(pixels)
            out[mat] = pixels.reshape(size, size, 4)
        return out
    finally:
        for slot, mat in zip(ob.material_slots, saved):
            slot.material = mat
        for temp in made_materials:
            bpy.data.materials.remove(temp)
        for group in made_groups:
            bpy.data.node_groups.remove(group)
        for image in made_images:
            bpy.data.images.remove(image)


def _bake_job(scene, layer, job: _Job, size: int) -> dict:
    """Every texture of ``job``: (URP material, texture name) -> linear pixels."""
    out = {}
    for texture in dict.fromkeys(t for _m, _r, t, _n in job.textures()):
        kind, socket, _space = TEXTURES[texture]
        wanted = {mat: socket for mat, (recipe, _slots) in job.materials.items() if texture in recipe.look_textures}
        for mat, pixels in _bake_pass(scene, layer, job, kind, wanted, size).items():
            out[mat, texture] = pixels
    return out


def _view_layer(scene):
    """The view layer the bake and the unwrap work in: the window's, or the scene's first for another scene."""
    return bpy.context.view_layer if scene == bpy.context.scene else scene.view_layers[0]


@contextmanager
def _selected(scene, layer, ob):
    """``ob`` alone selected and active in the view layer (an edit-mode operator acts on those), put back after."""
    active, selected = layer.objects.active, [o for o in layer.objects if o.select_get(view_layer=layer)]
    for other in selected:
        other.select_set(False, view_layer=layer)
    ob.select_set(True, view_layer=layer)
    layer.objects.active = ob
    try:
        with bpy.context.temp_override(scene=scene, view_layer=layer, active_object=ob, object=ob,
                                       selected_objects=[ob], selected_editable_objects=[ob]):
            yield
    finally:
        ob.select_set(False, view_layer=layer)
        for other in selected:
            other.select_set(True, view_layer=layer)
        layer.objects.active = active


def _unwrap(scene, layer, ob) -> None:
    """Smart UV Project on every face of ``ob``'s mesh, those hidden in Edit Mode too (what is selected and
    hidden there is kept)."""
    mesh = ob.data
    flags = {}
    for name in ("vertices", "edges", "polygons"):
        items = getattr(mesh, name)
        for flag in ("select", "hide"):
            flags[name, flag] = np.empty(len(items), dtype=bool)
            items.foreach_get(flag, flags[name, flag])
    with _selected(scene, layer, ob):
        bpy.ops.object.mode_set(mode="EDIT")
        try:
            bpy.ops.mesh.reveal(select=True)
            bpy.ops.mesh.select_all(action="SELECT")
            bpy.ops.uv.smart_project(island_margin=0.02)
        finally:
            bpy.ops.object.mode_set(mode="OBJECT")
    for (name, flag), values in flags.items():
        getattr(mesh, name).foreach_set(flag, values)
    mesh.update()
    if not mesh.uv_layers:
        raise RecipeError(f"{WHAT}: Smart UV Project made no UV map for {ob.name!r}")


# ------------------------------------------------------------------------------------------------ the copies


def _encode(rgb, space: str):
    """Linear values -> the values an 8-bit image of colour space ``space`` stores, 0..1 (sRGB: its curve)."""
    rgb = np.clip(rgb, 0.0, 1.0)
    if space != "sRGB":
        return rgb
    return np.where(rgb <= 0.0031308, rgb * 12.92, 1.055 * np.power(rgb, 1 / 2.4) - 0.055)


def _texture(pixels, texture: str):
    """A baked texture as (stored values (H, W, 4) or None where it is one value, its value (linear), strength)."""
    _kind, _socket, space = TEXTURES[texture]
    rgb = pixels[..., :3].astype(np.float64)
    alpha = pixels[..., 3]
    baked = alpha > 0  # the texels the bake reached, its margin too
    rgb[baked] /= alpha[baked, None]  # the margin's texels at an island's edge come premultiplied by their alpha
    strength = 1.0
    if texture in LIGHT:
        peak = float(rgb[baked].max()) if baked.any() else 0.0
        if peak > 1.0:  # brighter than white: the texture holds colour / peak, the strength the peak
            strength, rgb = peak, rgb / peak
    stored = _encode(rgb, space)
    values = stored[baked] if baked.any() else stored.reshape(-1, 3)
    mean = rgb[baked].mean(axis=0) if baked.any() else np.zeros(3)
    if float(np.ptp(values, axis=0).max()) < UNIFORM:
        return None, tuple(float(v) for v in mean), strength
    rgba = np.ones(pixels.shape, dtype=np.float32)
    rgba[..., :3] = stored
    return rgba, tuple(float(v) for v in mean), strength


def _png(name: str, rgba, space: str):
    """A ``paths.write`` producer: ``rgba`` (the values to store, rows bottom first) as an 8-bit PNG."""
    def produce(temp):
        image = bpy.data.images.new(name, rgba.shape[1], rgba.shape[0], alpha=True)
        try:
            image.colorspace_settings.name = space  # before the pixels: a byte image stores them as given
            image.pixels.foreach_set(rgba.ravel())
            image.filepath_raw = temp
            image.file_format = "PNG"
            image.save()
        finally:
            bpy.data.images.remove(image)
    return produce


def _image(name: str, rgba, space: str, path: str | None, recipe, size: int):
    """The texture as an image datablock: the PNG file at ``path`` (written already), or packed."""
    if path is None:
        image = shading.packed_image(name, rgba, colorspace=space)
    else:
        image = shading.load_image(path, space, check_existing=False)
        image.name = name
        image.filepath = bpy.path.relpath(path)
    ownership.mark(image, recipe.id, **{BAKED_KEY: size})
    return image


def _baked_material(urp, recipe, uv_map: str, channels: dict, size: int):
    """A copy of the URP material ``urp``: a Principled BSDF fed by ``channels`` (texture name -> (image or
    None, value, strength)), its images on the UV map the bake used; recorded as made from ``urp``."""
    mat = urp.copy()
    mat.name = f"{urp.name} (Baked)"
    tree = mat.node_tree
    tree.animation_data_clear()  # the look's drivers (the main light) went into the bake
    tree.nodes.clear()
    bsdf = tree.nodes.new("ShaderNodeBsdfPrincipled")
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    out.location = (300, 0)
    tree.links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    uv = tree.nodes.new("ShaderNodeUVMap")
    uv.uv_map = uv_map
    uv.location = (-700, 0)
    sockets = {"base_color": "Base Color", "roughness": "Roughness", "emission": "Emission Color",
               "radiance": "Emission Color"}
    for i, (texture, (image, value, strength)) in enumerate(channels.items()):
        socket = bsdf.inputs[sockets[texture]]
        if image is None:
            socket.default_value = (*value, 1.0) if socket.type == "RGBA" else value[0]
        else:
            node = tree.nodes.new("ShaderNodeTexImage")
            node.image, node.label = image, texture.replace("_", " ").title()
            node.location = (-400, 300 - 300 * i)
            tree.links.new(uv.outputs["UV"], node.inputs["Vector"])
            tree.links.new(node.outputs["Color"], socket)
        if texture in LIGHT:  # unlit: the light is all emitted, nothing reflected
            bsdf.inputs["Emission Strength"].default_value = strength
            bsdf.inputs["Base Color"].default_value = (0.0, 0.0, 0.0, 1.0)
            bsdf.inputs["Specular IOR Level"].default_value = 0.0
            bsdf.inputs["Roughness"].default_value = 1.0
    for key in [k for k in mat.keys() if k.startswith("urp_")]:
        del mat[key]
    ownership.mark(mat, recipe.id, **{ownership.SOURCE_KEY: urp, BAKED_KEY: size})
    return mat


def _forget(materials) -> None:
    """Remove the baked copies among ``materials`` that nothing uses any more, and then their images likewise."""
    images = set()
    for mat in materials:
        if mat is None or mat.users or not ownership.is_ours(mat) or mat.get(BAKED_KEY) is None:
            continue
        images |= {n.image for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeTexImage" and n.image}
        bpy.data.materials.remove(mat)
    for image in images:
        if not image.users and _ours(image):
            bpy.data.images.remove(image)


@contextmanager
def _put_back_on_failure(held):
    """``held``: (object, holder, material) each; if the body raises, each holder holds its material again (the
    transaction puts back slots, not a modifier's Material input)."""
    try:
        yield
    except BaseException:
        for ob, holder, material in held:
            _hold(ob, holder, material)
        raise


def bake_look(scene, objects, size: int = SIZE_DEFAULT) -> str:
    """Bake the look of the URP materials on ``objects`` (those of recipes with ``look_textures``) into textures
    ``size`` pixels square on each mesh's UVs, and give each object a copy of those materials made of a
    Principled BSDF and Image Texture nodes. Every check comes first (RecipeError or ParamError, nothing
    changed); a failure later leaves the file as it was (files written stay). Returns the report line."""
    size = _check_size(size)
    layer = _view_layer(scene)
    jobs = _jobs(scene, layer, objects)
    folder, files, made_folder = _targets(jobs)
    unwrapped = []
    try:
        baked = {}
        for job in jobs:
            if job.unwrap:
                unwrapped.append(job.ob)
                _unwrap(scene, layer, job.ob)
            baked[job] = _bake_job(scene, layer, job, size)
        images = {}  # image name -> (rgba, space)
        channels = {}  # (job, URP material) -> {texture: (rgba or None, value, strength)}
        for job in jobs:
            for mat, recipe, texture, name in job.textures():
                rgba, value, strength = _texture(baked[job][mat, texture], texture)
                channels.setdefault((job, mat), {})[texture] = (name if rgba is not None else None, value, strength)
                if rgba is not None:
                    images[name] = (rgba, TEXTURES[texture][2])
        written = list(images) if folder is not None else []
        if written:
            paths.write_all([(files[name], _png(name, *images[name]), None) for name in written])
        held = [(job.ob, holder, _held(job.ob, holder)) for job in jobs for holder in _holders(job.ob)]
        with applying.transaction([job.ob for job in jobs]), _put_back_on_failure(held):
            made = []
            for job in jobs:
                uv_map = job.uv_map or job.ob.data.uv_layers.active.name
                for mat, (recipe, holders) in job.materials.items():
                    textures = {}
                    for texture, (name, value, strength) in channels[job, mat].items():
                        image = None
                        if name is not None:
                            image = _image(name, *images[name], files.get(name), recipe, size)
                            made.append(image)
                        textures[texture] = (image, value, strength)
                    copy = _baked_material(mat, recipe, uv_map, textures, size)
                    for holder in holders:
                        _hold(job.ob, holder, copy)
            targets = [files[name] for name in written]
            for image in bpy.data.images:  # a file an earlier bake wrote, still shown elsewhere: its new pixels
                if _ours(image) and image not in made and image.filepath and image.packed_file is None and any(
                        paths.same_file(bpy.path.abspath(image.filepath), target) for target in targets):
                    image.reload()
            _forget({old for job in jobs for old in job.old})
    except BaseException:
        for ob in unwrapped:  # the UV map the unwrap added
            for uv_map in list(ob.data.uv_layers):
                ob.data.uv_layers.remove(uv_map)
        if made_folder and not os.listdir(folder):
            os.rmdir(folder)
        raise
    if made_folder and not os.listdir(folder):  # every texture was one value: no file
        os.rmdir(folder)
    count = sum(len(job.materials) for job in jobs)
    where = f"{len(written)} PNG file(s) in {folder}" if folder is not None else "packed into the unsaved file"
    note = ""
    if unwrapped:
        note = (f"; {', '.join(repr(ob.name) for ob in unwrapped)} had no UV map: unwrapped with Smart UV "
                "Project")
    return f"{WHAT}: {count} material(s) of {len(jobs)} object(s) at {size} x {size}, {where}{note}"


def clear_look(objects) -> str:
    """Put the URP material back in every slot of ``objects`` holding a baked copy of it; the copies and their
    images are removed once nothing uses them (their files stay). RecipeError when none holds one."""
    meshes = [ob for ob in objects if ob is not None and ob.type == "MESH"]
    editable.require_objects(meshes)
    editable.require_slots(meshes)
    slots = [(ob, holder, _held(ob, holder)) for ob in meshes for holder in _holders(ob)]
    slots = [(ob, holder, copy) for ob, holder, copy in slots
             if copy is not None and copy.get(BAKED_KEY) is not None and ownership.is_ours(copy)]
    if not slots:
        raise RecipeError("No selected mesh holds a baked look (Bake Look to Textures) to clear")
    lost = sorted({copy.name for _ob, _holder, copy in slots if copy.get(ownership.SOURCE_KEY) is None})
    if lost:
        raise RecipeError(f"The URP material that {', '.join(map(repr, lost))} was baked from is gone: nothing to put "
                          "back")
    for ob, holder, copy in slots:
        _hold(ob, holder, copy[ownership.SOURCE_KEY])
    _forget({copy for _ob, _holder, copy in slots})
    count = sum(holder[0] == "slot" for _ob, holder, _copy in slots)
    inputs = f" and {len(slots) - count} modifier Material input(s)" if len(slots) > count else ""
    return f"Cleared the baked look of {count} material slot(s){inputs}; the texture files stay"
