"""Bake Look to Textures (addon/looks.py, docs/export.md): every recipe whose look bakes (``look_textures``, from
the registry) comes out of Blender's own glTF exporter and importer looking as it did baked (the same light and
camera, Cycles at 64 x 64: mean difference on the object at most 2/255), the baked copy shows the look, the
user's material and the URP one are untouched, Clear puts the URP material back, and bad input is refused in one
line with nothing changed."""

from __future__ import annotations

import importlib
import math
import os
import re

import addon_utils
import bpy
import numpy as np
import pytest

import fingerprint
import helpers
from conftest import source_package

_LOOKS = [r for r in importlib.import_module(f"{source_package().__name__}.addon.registry").recipes()
          if r.look_textures]
# The material recipes (a URP material on the user's mesh); the terrain, whose modifier makes the mesh and its
# UV map (GroupSpec.makes_geometry), has a test of its own.
BAKED = [r.id for r in _LOOKS if not r.groups()[0].makes_geometry()]
SIZE = 256  # the textures' size in these tests: the look at 64 x 64 pixels needs no more


@pytest.fixture(scope="module")
def looks(urp):
    return importlib.import_module(urp.__name__ + ".addon.looks")


@pytest.fixture(scope="module")
def gltf():
    """Blender's bundled glTF add-on, enabled for this file's tests (a core add-on in each supported version)."""
    was = addon_utils.check("io_scene_gltf2")[1]
    addon_utils.enable("io_scene_gltf2", default_set=False)
    yield
    if not was:
        addon_utils.disable("io_scene_gltf2", default_set=False)


def _stage(scene):
    """A sun from the upper left, a dim grey world, an orthographic camera on -Y: the same in both files."""
    helpers.black_world(scene)
    scene.world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.3
    helpers.sun(scene, (math.radians(40), 0, math.radians(30)), strength=3.0)
    helpers.ortho_camera(scene, (0, -10, 0), (math.radians(90), 0, 0), 2.4)
    helpers.setup(scene, 64, 64)
    scene.cycles.seed = 0


def _ball(scene, recipe_id, registry, applying, uvs=True):
    """A UV sphere with a material of the user's, the recipe applied to it (the water over a bed)."""
    ob = helpers.mesh_object(scene, "Ball", "sphere", color=(0.8, 0.3, 0.2))
    if not uvs:
        ob.data.uv_layers.remove(ob.data.uv_layers[0])
    values = {}
    if recipe_id == "water":
        bed = helpers.mesh_object(scene, "Bed", "plane", location=(0, 0, -3), size=20)
        bed.hide_render = True  # only the depth is measured to it
        bed.select_set(False)
        values = {"bed": bed.name, "displacement": 0.0, "vertical_depth": True}  # the camera looks level
    recipe = registry.get(recipe_id)
    applying.apply_recipe(recipe, scene, [ob], recipe.resolve(values))
    return ob


def _display(pixels):
    """Linear render pixels as 0..255 display values (the Standard view's sRGB curve)."""
    rgb = np.clip(pixels[..., :3], 0.0, 1.0)
    return 255 * np.where(rgb <= 0.0031308, rgb * 12.92, 1.055 * rgb ** (1 / 2.4) - 0.055)


def _difference(a, b) -> float:
    on = (a[..., 3] > 0.99) & (b[..., 3] > 0.99)  # the object's pixels in both (the film is transparent)
    assert on.sum() > 1000
    return float(np.abs(_display(a) - _display(b))[on].mean())


def _materials(names):
    """The fingerprint's lines of the materials ``names``: their settings, nodes and links."""
    found = fingerprint.take()
    return {k: v for k, v in found.items() if any(k.startswith(f"materials[{n!r}]") for n in names)}


@pytest.mark.parametrize("recipe_id", BAKED)
def test_a_baked_look_survives_gltf_and_shows_the_look(recipe_id, fresh, registry, applying, looks, gltf, tmp_path):
    scene = fresh
    _stage(scene)
    ob = _ball(scene, recipe_id, registry, applying)
    urp = ob.active_material
    source = urp["urp_source"]
    look = helpers.render(scene, "cycles", samples=8, name=f"look_{recipe_id}")
    kept = _materials([urp.name, source.name])  # after a render: the main light's drivers evaluated
    blend = tmp_path / "scene.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    ob = bpy.data.objects["Ball"]
    bpy.context.view_layer.objects.active = ob
    ob.select_set(True)
    assert bpy.ops.urp.bake_look(size=SIZE) == {"FINISHED"}
    copy = ob.active_material
    urp = bpy.data.materials[urp.name]
    assert copy is not urp and copy["urp_source"] == urp and copy["urp_baked"] == SIZE
    assert _materials([urp.name, source.name]) == kept  # the URP material and the user's, untouched
    kinds = {n.bl_idname for n in copy.node_tree.nodes}
    assert kinds <= {"ShaderNodeBsdfPrincipled", "ShaderNodeOutputMaterial", "ShaderNodeTexImage", "ShaderNodeUVMap"}
    images = [n.image for n in copy.node_tree.nodes if n.bl_idname == "ShaderNodeTexImage"]
    assert images and all(tuple(im.size) == (SIZE, SIZE) and im.packed_file is None for im in images)
    for image in images:  # //textures/<object>_<material>_<texture>.png
        texture = next(t for t in registry.get(recipe_id).look_textures if image.name.endswith(t))
        assert image.filepath == f"//textures/{bpy.path.clean_name(f'Ball_{urp.name}_{texture}')}.png"
        assert os.path.isfile(bpy.path.abspath(image.filepath))
    baked = helpers.render(scene, "cycles", samples=8, name=f"baked_{recipe_id}")
    glb = tmp_path / "ball.glb"
    bpy.ops.object.select_all(action="DESELECT")
    ob.select_set(True)
    bpy.ops.export_scene.gltf(filepath=str(glb), export_format="GLB", use_selection=True, export_apply=True)
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    _stage(scene)
    bpy.ops.import_scene.gltf(filepath=str(glb))
    (imported,) = [o for o in scene.objects if o.type == "MESH"]
    assert any(n.bl_idname == "ShaderNodeTexImage" for n in imported.active_material.node_tree.nodes)
    again = helpers.render(scene, "cycles", samples=8, name=f"gltf_{recipe_id}")
    round_trip = _difference(baked, again)
    # The look itself, as a texture of SIZE² seen at 64 x 64; where it lets the film through (the water's alpha,
    # which is not baked), only the round trip is compared.
    shown = _difference(baked, look) if (look[..., 3] > 0.99).sum() > 1000 else None
    print(f"{recipe_id}: glTF round trip {round_trip:.2g}/255, look vs baked",
          "(not compared)" if shown is None else f"{shown:.2f}/255")
    assert round_trip <= 2.0
    assert shown is None or shown <= 4.0


def _terrain(scene, registry, applying):
    """A 2 m Perlin terrain, seen from above, on a mesh of the user's with a material of theirs: grass to snow
    by the stored height (an Attribute node and a Color Ramp, which no exporter carries)."""
    helpers.black_world(scene)
    scene.world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.3
    helpers.sun(scene, (math.radians(30), 0, math.radians(30)), strength=3.0)
    helpers.ortho_camera(scene, (0, 0, 10), (0, 0, 0), 2.2)
    helpers.setup(scene, 64, 64)
    scene.cycles.seed = 0
    mat = helpers.compat.new_material("Hills")
    tree = mat.node_tree
    attr, ramp = tree.nodes.new("ShaderNodeAttribute"), tree.nodes.new("ShaderNodeValToRGB")
    attr.attribute_name = "height"
    ramp.color_ramp.elements[0].color = (0.05, 0.3, 0.05, 1.0)
    ramp.color_ramp.elements[1].color = (0.9, 0.9, 0.95, 1.0)
    tree.links.new(attr.outputs["Fac"], ramp.inputs["Fac"])
    tree.links.new(ramp.outputs["Color"], tree.nodes["Principled BSDF"].inputs["Base Color"])
    tree.nodes["Principled BSDF"].inputs["Roughness"].default_value = 0.7
    mesh = bpy.data.meshes.new("Hills")
    mesh.materials.append(mat)
    ob = bpy.data.objects.new("Hills", mesh)
    scene.collection.objects.link(ob)
    recipe = registry.get("terrain_heightmap")
    applying.apply_recipe(recipe, scene, [ob], recipe.resolve({"size": 2.0, "resolution": 48, "depth": 0.4,
                                                                  "scale": 3.0}))
    return ob, mat


def test_a_terrain_bakes_on_the_uv_map_its_modifier_makes_and_survives_gltf(fresh, registry, applying, looks, gltf,
                                                                           tmp_path):
    """The terrain's own mesh is empty (its modifier makes the grid): the look is baked on the grid's UV map, the
    copy goes where the mesh takes its material (the modifier's Material input) and the slot, and the glTF of
    the evaluated terrain looks as it did; Clear puts the user's material back in both."""
    ob, mat = _terrain(fresh, registry, applying)
    look = helpers.render(fresh, "cycles", samples=8, name="look_terrain")
    # The user's material, its nodes and links (not its line of settings: its users, now the copy's slot, differ).
    mine = lambda: {k: v for k, v in _materials([mat.name]).items() if k != f"materials[{mat.name!r}]"}  # noqa: E731
    kept = mine()
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "terrain.blend"))
    ob, mat = bpy.data.objects["Hills"], bpy.data.materials["Hills"]
    message = looks.bake_look(bpy.context.scene, [ob], SIZE)
    assert "unwrapped" not in message and not ob.data.uv_layers  # the modifier's UV map, the mesh untouched
    copy = ob.active_material
    mod = ob.modifiers[0]
    identifier = next(it.identifier for it in mod.node_group.interface.items_tree if it.name == "Material")
    assert copy["urp_source"] == mat and helpers.compat.modifier_input(mod, identifier) == copy
    assert len(kept) > 10 and mine() == kept
    (image,) = [n.image for n in copy.node_tree.nodes if n.bl_idname == "ShaderNodeTexImage"]  # roughness: a value
    assert image.filepath == f"//textures/Hills_Hills_base_color.png" and os.path.isfile(bpy.path.abspath(image.filepath))
    assert not [o for o in bpy.data.objects if o.name.startswith("urp_bake")]  # the bake's copy of the mesh
    baked = helpers.render(bpy.context.scene, "cycles", samples=8, name="baked_terrain")
    glb = tmp_path / "terrain.glb"
    bpy.ops.object.select_all(action="DESELECT")
    ob.select_set(True)
    bpy.ops.export_scene.gltf(filepath=str(glb), export_format="GLB", use_selection=True, export_apply=True)
    assert "Cleared the baked look of 1 material slot(s) and 1 modifier Material input(s)" in looks.clear_look([ob])
    assert ob.active_material == mat and helpers.compat.modifier_input(mod, identifier) == mat
    assert not [m for m in bpy.data.materials if m.get("urp_baked")]
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    _terrain(scene, registry, applying)  # the same light and camera
    for other in [o for o in scene.objects if o.type == "MESH"]:
        bpy.data.objects.remove(other)
    bpy.ops.import_scene.gltf(filepath=str(glb))
    (imported,) = [o for o in scene.objects if o.type == "MESH"]
    assert any(n.bl_idname == "ShaderNodeTexImage" for n in imported.active_material.node_tree.nodes)
    again = helpers.render(scene, "cycles", samples=8, name="gltf_terrain")
    round_trip, shown = _difference(baked, again), _difference(baked, look)
    print(f"terrain_heightmap: glTF round trip {round_trip:.2g}/255, look vs baked {shown:.2f}/255")
    assert round_trip <= 2.0 and shown <= 4.0


def test_an_unsaved_file_packs_them_after_an_unwrap_and_clear_puts_the_look_back(fresh, registry, applying, looks):
    scene = fresh
    _stage(scene)
    ob = _ball(scene, "wood_stylised", registry, applying, uvs=False)
    urp = ob.active_material
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob
    message = looks.bake_look(scene, [ob], 64)
    assert "had no UV map: unwrapped with Smart UV Project" in message and "packed" in message
    assert len(ob.data.uv_layers) == 1
    copy = ob.active_material
    (image,) = [n.image for n in copy.node_tree.nodes if n.bl_idname == "ShaderNodeTexImage"]
    assert image.packed_file is not None and tuple(image.size) == (64, 64)
    # Baking again replaces the copy (the old one and its image are gone), and the UVs are kept.
    assert "unwrapped" not in looks.bake_look(scene, [ob], 128)
    assert [m["urp_baked"] for m in bpy.data.materials if m.get("urp_baked")] == [128]
    assert [tuple(im.size) for im in bpy.data.images] == [(128, 128)] and len(ob.data.uv_layers) == 1
    assert bpy.ops.urp.clear_look() == {"FINISHED"}
    assert ob.active_material == urp
    assert not [m for m in bpy.data.materials if m.get("urp_baked")] and not bpy.data.images
    assert "UNDO" in bpy.ops.urp.bake_look.bl_options and "UNDO" in bpy.ops.urp.clear_look.bl_options
    # Applying the recipe again starts from the user's material, also over a baked copy.
    looks.bake_look(scene, [ob], 64)
    assert bpy.ops.urp.apply_wood_stylised() == {"FINISHED"} and ob.active_material == urp


def _library(path, registry, applying):
    """library.blend: Plank, a plane with the stylised wood applied (its URP material and the user's Paint)."""
    scene = bpy.context.scene
    mesh = bpy.data.meshes.new("Plank")
    mesh.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
    mesh.materials.append(helpers.compat.new_material("Paint"))
    ob = bpy.data.objects.new("Plank", mesh)
    scene.collection.objects.link(ob)
    recipe = registry.get("wood_stylised")
    applying.apply_recipe(recipe, scene, [ob], recipe.resolve())
    bpy.data.libraries.write(str(path), {ob, ob.active_material}, fake_user=True)
    bpy.ops.wm.read_homefile(use_empty=True)


def _link(path, kind, name):
    with bpy.data.libraries.load(str(path), link=True) as (_source, target):
        setattr(target, kind, [name])
    return getattr(target, kind)[0]


def _case(case, scene, registry, applying, tmp_path, monkeypatch):
    """The objects of a refused case, and the size asked for."""
    if case in ("linked object", "linked material"):
        _library(tmp_path / "library.blend", registry, applying)
        scene = bpy.context.scene
        if case == "linked object":
            ob = _link(tmp_path / "library.blend", "objects", "Plank")
            scene.collection.objects.link(ob)
            return [ob], 1024
        mesh = bpy.data.meshes.new("Mine")
        mesh.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0)], [], [(0, 1, 2)])
        mesh.materials.append(_link(tmp_path / "library.blend", "materials", "Paint (URP Wood Stylised)"))
        ob = bpy.data.objects.new("Mine", mesh)
        scene.collection.objects.link(ob)
        return [ob], 1024
    if case == "no mesh":
        return [helpers.sun(scene, (0, 0, 0))], 1024
    if case in ("hidden", "not rendered"):
        ob = _ball(scene, "noise_gallery", registry, applying)
        if case == "hidden":
            ob.hide_set(True)
        else:
            ob.hide_render = True
        return [ob], 1024
    if case == "no faces":
        ob = bpy.data.objects.new("Edges", bpy.data.meshes.new("Edges"))
        ob.data.from_pydata([(0, 0, 0), (1, 0, 0)], [(0, 1)], [])
        scene.collection.objects.link(ob)
        return [ob], 1024
    ob = helpers.mesh_object(scene, "Ball", "sphere", color=(0.8, 0.3, 0.2))
    if case == "not ours":
        return [ob], 1024
    recipe = registry.get("wood_stylised")
    applying.apply_recipe(recipe, scene, [ob], recipe.resolve())
    if case == "unwritable folder":
        folder = tmp_path / "read-only"
        folder.mkdir()
        bpy.ops.wm.save_as_mainfile(filepath=str(folder / "scene.blend"))
        real = os.access  # root writes whatever a folder's mode: the system's answer, as a read-only mount gives it
        monkeypatch.setattr(os, "access", lambda p, mode, **kw: False if str(p).startswith(str(folder)) and
                            mode & os.W_OK else real(p, mode, **kw))
        return [bpy.data.objects["Ball"]], 1024
    return [ob], {"size too small": 63, "size too large": 8193, "size not whole": 512.5}[case]


CASES = {
    "no mesh": "Select a mesh object with a URP material",
    "no faces": "'Edges' has no faces to bake",
    "hidden": "'Ball' is hidden: show it",
    "not rendered": "'Ball' does not render",
    "not ours": "'Ball' has no URP material whose look bakes to textures: apply one of Simple Toon, ",
    "size too small": "size must be a whole number of pixels between 64 and 8192, not 63",
    "size too large": "between 64 and 8192, not 8193",
    "size not whole": "not 512.5",
    "unwritable folder": "cannot write .*textures: no permission to write in .*read-only",
    "linked object": "The object 'Plank' comes from the library .*library.blend",
    "linked material": r"The material 'Paint \(URP Wood Stylised\)' of 'Mine' comes from the library .*: make it "
                       "local",
}


@pytest.mark.parametrize("case", CASES)
def test_bad_input_is_refused_in_one_line_and_changes_nothing(case, fresh, registry, applying, looks, tmp_path,
                                                              monkeypatch):
    objects, size = _case(case, fresh, registry, applying, tmp_path, monkeypatch)
    before = fingerprint.take()
    listing = sorted(os.listdir(tmp_path))
    with pytest.raises(registry.RecipeError, match=CASES[case]) as refused:
        looks.bake_look(bpy.context.scene, objects, size)
    assert "\n" not in str(refused.value)
    assert not fingerprint.diff(before, fingerprint.take()), fingerprint.diff(before, fingerprint.take())
    assert sorted(os.listdir(tmp_path)) == listing  # no textures folder left behind
    if case == "size too small":  # the operator says the same, in one line
        bpy.context.view_layer.objects.active = objects[0]
        objects[0].select_set(True)
        with pytest.raises(RuntimeError, match=re.escape("between 64 and 8192, not 63")):
            bpy.ops.urp.bake_look(size=63)
    if case == "no mesh":
        assert not bpy.ops.urp.bake_look.poll()


def test_baking_again_rewrites_its_own_files_and_never_a_file_the_blend_reads(fresh, registry, applying, looks,
                                                                             tmp_path):
    scene = fresh
    _stage(scene)
    ob = _ball(scene, "wood_stylised", registry, applying)
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "scene.blend"))
    scene, ob = bpy.context.scene, bpy.data.objects["Ball"]
    looks.bake_look(scene, [ob], 64)
    png = tmp_path / "textures" / "Ball_Ball__URP_Wood_Stylised__base_color.png"
    assert png.is_file() and sorted(os.listdir(tmp_path / "textures")) == [png.name]  # roughness: one value
    looks.bake_look(scene, [ob], 128)  # the earlier bake's file is written again, its image reloaded
    (image,) = bpy.data.images
    assert tuple(image.size) == (128, 128) and bpy.path.abspath(image.filepath) == str(png)
    assert helpers.read(png).shape[:2] == (128, 128)
    # A file the .blend reads that is no earlier bake's (the user's own image there) is refused.
    looks.clear_look([ob])
    mine = bpy.data.images.load(str(png))
    before = fingerprint.take()
    with pytest.raises(registry.ParamError, match="is also the image 'Ball_Ball__URP_Wood_Stylised__base_color.png'"):
        looks.bake_look(scene, [ob], 64)
    assert not fingerprint.diff(before, fingerprint.take()) and mine.name in bpy.data.images
