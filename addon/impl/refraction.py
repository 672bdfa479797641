"""Refraction in Blender: a material recipe of two methods (docs/recipes.md, Refraction).

Traced: the URP Refraction group with a normal map, EEVEE's raytraced refraction on. Screen: the e-book's
screen-space technique in three parts, each the add-on's own and removed by Clear: URP Screen Space Refraction
materials write the refracted screen UV to the AOV "URP Refraction" of the main view layer; the view layer
"URP Scene Color" renders the scene without them (Unity's Opaque Texture: the materials let its camera rays
through); the compositor stage URP Refraction Scene Color samples that render at the UV.
"""

from __future__ import annotations

import functools
import math

import bmesh
import bpy
import numpy as np

from ... import compat
from ...node_groups import builder
from ...node_groups import refraction as specs
from .. import applying, compositor, kinds, ownership, shading, stage
from ..recipes.refraction import CRYSTAL, PANE, REFRACTION, SCENE_COLOR_LAYER, SPHERE, STAGE
from ..registry import Hooks, ParamError, RecipeError

NORMAL_KEY = "urp_refraction_normal"  # on the nodes feeding a material's Normal Map input
IMAGE_KEY = "urp_refraction_ripples"  # on the add-on's normal map image (Method Screen, no file given)
ROLE_KEY = "urp_layer"  # on the recipe's view layer: which it is (SCENE_COLOR_LAYER)
AOV_KEY = "urp_refraction_aov"  # on a view layer of the user's: the name of the AOV the recipe added to it
RIPPLES_SIZE = 128


# ------------------------------------------------------------------------------------------------ normal maps


def ripples(size: int = RIPPLES_SIZE, seed: int = 5) -> np.ndarray:
    """A tileable tangent-space normal map of soft ripples, (size, size, 4) in 0..1, rows along v: a height field
    of random phases whose spectrum falls off as a Gaussian of 4 periods per tile (periodic, so the tile repeats
    seamlessly), normals from its exact spectral derivatives, the steepest slope 45 degrees."""
    rng = np.random.default_rng(seed)
    f = np.fft.fftfreq(size) * size  # whole periods per tile
    fu, fv = np.meshgrid(f, f)
    noise = rng.normal(size=(size, size)) + 1j * rng.normal(size=(size, size))
    spectrum = noise * np.exp(-(np.hypot(fu, fv) / 4) ** 2)
    spectrum[0, 0] = 0.0
    du = np.real(np.fft.ifft2(spectrum * 2j * np.pi * fu))
    dv = np.real(np.fft.ifft2(spectrum * 2j * np.pi * fv))
    return shading.normal_map_pixels(du, dv)


def _ripples_image():
    """The add-on's normal map image (packed, made once per file)."""
    for image in bpy.data.images:
        if image.library is None and image.get(IMAGE_KEY) == RIPPLES_SIZE and image.packed_file is not None:
            return image
    image = shading.packed_image("URP Refraction Ripples", ripples(), colorspace="Non-Color")
    image[IMAGE_KEY] = RIPPLES_SIZE
    return image


def _normal_image(params):
    """The Normal Map parameter's image, or None when it is empty; ``shading.load_texture`` refuses, with nothing
    kept, a file Blender cannot read, an image under 2 x 2 pixels and a float image with a NaN or inf pixel."""
    if not params["normal_map"]:
        return None
    try:
        return shading.load_texture(bpy.path.abspath(params["normal_map"]), "Non-Color", "normal map")
    except ParamError as exc:
        raise ParamError(f"Normal Map: {exc}") from None


def _procedural_ripples(tree, node):
    """A tileable procedural normal map for the Normal Map input of Method Traced when no file is given."""
    coords = tree.nodes.new("ShaderNodeTexCoord")
    noise = tree.nodes.new("ShaderNodeTexNoise")
    noise.inputs["Scale"].default_value = 6.0
    bump = tree.nodes.new("ShaderNodeBump")
    to_tangent = tree.nodes.new("ShaderNodeVectorTransform")  # the world normal as a tangent-space colour
    to_tangent.vector_type, to_tangent.convert_from, to_tangent.convert_to = "NORMAL", "WORLD", "OBJECT"
    remap = tree.nodes.new("ShaderNodeVectorMath")
    remap.operation = "MULTIPLY_ADD"
    remap.inputs[1].default_value = (0.5, 0.5, 0.5)
    remap.inputs[2].default_value = (0.5, 0.5, 0.5)
    for i, n in enumerate((coords, noise, bump, to_tangent, remap)):
        n.location = (node.location.x - 1100 + 220 * i, node.location.y - 250)
        n[NORMAL_KEY] = "ripples"
    tree.links.new(coords.outputs["Object"], noise.inputs["Vector"])
    tree.links.new(noise.outputs["Fac"], bump.inputs["Height"])
    tree.links.new(bump.outputs["Normal"], to_tangent.inputs["Vector"])
    tree.links.new(to_tangent.outputs["Vector"], remap.inputs[0])
    tree.links.new(remap.outputs["Vector"], node.inputs["Normal Map"])


def _upstream(socket) -> list:
    """The nodes feeding ``socket``, however far back."""
    found, stack = [], [link.from_node for link in socket.links]
    while stack:
        node = stack.pop()
        if node not in found:
            found.append(node)
            stack.extend(link.from_node for s in node.inputs for link in s.links)
    return found


def _normal_source(tree, node, image, procedural: bool):
    """Feed the group's Normal Map input from ``image`` (an Image Texture on the UV map), else from the procedural
    ripples (``procedural``), else from nothing (flat). What fed it before goes (the material is the add-on's);
    what already feeds it as asked stays, so applying again keeps EEVEE's compiled shader."""
    socket = node.inputs["Normal Map"]
    feeding = socket.links[0].from_node if socket.is_linked else None
    if image is not None:
        if feeding is not None and feeding.bl_idname == "ShaderNodeTexImage" and feeding.image == image:
            return
    elif procedural:
        # The ripples of an earlier version carry no key: what feeds the input through a Vector Math is them.
        if feeding is not None and feeding.bl_idname == "ShaderNodeVectorMath":
            return
    elif feeding is None:
        return
    for old in _upstream(socket):
        tree.nodes.remove(old)
    if image is not None:
        texture = tree.nodes.new("ShaderNodeTexImage")
        texture.image = image
        texture.interpolation = "Linear"
        texture.label = "Normal Map"
        texture.location = (node.location.x - 340, node.location.y - 250)
        texture[NORMAL_KEY] = "image"
        tree.links.new(texture.outputs["Color"], socket)
    elif procedural:
        _procedural_ripples(tree, node)


# ------------------------------------------------------------------------------------------------ Method Traced


def _finish_traced(mat, node, params, image=None):
    _normal_source(mat.node_tree, node, image, procedural=True)
    # EEVEE traces refraction only for materials asking for it, with raytracing on in the scene.
    mat.use_raytrace_refraction = True
    mat.thickness_mode = "SPHERE"
    mat.surface_render_method = "DITHERED"


def _raytracing(scene, objects, params):
    note = "" if scene.eevee.use_raytracing else "; turned on EEVEE raytracing for the refraction"
    scene.eevee.use_raytracing = True
    return note


def _summary(params):
    return f", IOR {params['ior']:.3g}"


# ------------------------------------------------------------------------------------------------ Method Screen


def _recipe_layer(scene):
    """The recipe's Scene Color view layer, known by its marker (a user's layer of that name is never ours)."""
    return ownership.find(scene.view_layers, REFRACTION.id, **{ROLE_KEY: SCENE_COLOR_LAYER})


def _main_render_layers(tree, scene):
    """The compositor's Render Layers node of the scene's image (no recipe's helper), or None."""
    return next((n for n in tree.nodes if n.bl_idname == "CompositorNodeRLayers" and n.scene in (scene, None)
                 and compositor.HELPER_KEY not in n), None) if tree is not None else None


def _check_screen(scene, objects):
    """Every refusal of Method Screen, before any change: returns the view layer the compositor shows (the one
    that gets the AOV)."""
    compositor.check(scene)
    flat = [ob.name for ob in objects if not ob.data.uv_layers]
    if flat:
        raise RecipeError(f"Method Screen offsets by the surface's tangent space, from its UV map, and "
                          f"{', '.join(map(repr, flat))} has none: add one (UV > Unwrap), or use Method Traced")
    ours = _recipe_layer(scene)
    node = _main_render_layers(compat.compositor_tree(scene), scene)
    if node is not None:
        main = scene.view_layers.get(node.layer)
        if main is None or main == ours:
            raise RecipeError(f"The compositor's Render Layers node {node.name!r} shows no view layer of the scene's "
                              "own: pick one in it, then apply again")
    else:
        main = next((layer for layer in applying.render_layers(scene) if layer != ours), None)
        if main is None:
            raise RecipeError("The scene has no view layer to render")
    aov = main.aovs.get(specs.AOV_NAME)
    if aov is not None and aov.type != "COLOR":
        raise RecipeError(f"The view layer {main.name!r} has an AOV {specs.AOV_NAME!r} of type Value: Method Screen "
                          "writes a Color AOV of that name. Rename or remove it, then apply again")
    return main


def _screen_scene(scene, main, post) -> str:
    """The AOV on ``main``, the Scene Color view layer and the compositor stage (each made once)."""
    if main.aovs.get(specs.AOV_NAME) is None:
        aov = main.aovs.add()
        aov.name, aov.type = specs.AOV_NAME, "COLOR"
        main[AOV_KEY] = specs.AOV_NAME
    layer = _recipe_layer(scene) or scene.view_layers.new(SCENE_COLOR_LAYER)
    ownership.mark(layer, REFRACTION.id, **{ROLE_KEY: SCENE_COLOR_LAYER})
    layer[specs.SCENE_COLOR_PROPERTY] = 1.0  # read by the materials' Attribute node (type View Layer)
    applying.copy_layer_visibility(main, layer)
    layer.use = True
    layer.samples = main.samples
    had_tree = compat.compositor_tree(scene) is not None
    tree = compositor.ensure_tree(scene)
    shown = _main_render_layers(tree, scene)
    if shown is None:  # a tree of the user's that renders no view layer of the scene: the AOV's own node
        shown = tree.nodes.new("CompositorNodeRLayers")
        shown.scene, shown.location = scene, (-400, -300)
        had_tree = False
    if not had_tree:
        shown.layer = main.name
    node = compositor.place(scene, REFRACTION.id, post, compositor.STAGES[STAGE])
    behind = compositor.helper(tree, REFRACTION.id, SCENE_COLOR_LAYER, "CompositorNodeRLayers", node, 0)
    behind.scene, behind.layer = scene, layer.name
    tree.links.new(behind.outputs["Image"], node.inputs["Scene Color"])
    tree.links.new(compat.render_pass(shown, specs.AOV_NAME), node.inputs["Refraction"])
    return (f"; view layer {layer.name!r} renders the scene behind, AOV {specs.AOV_NAME!r} on {main.name!r}, "
            f"compositor stage {post.name}")


def _finish_screen(mat, node, image):
    _normal_source(mat.node_tree, node, image, procedural=False)
    mat.use_raytrace_refraction = False
    # The Scene Color layer's camera rays, and every shadow, see through it: EEVEE needs Dithered for a Transparent
    # BSDF and Transparent Shadows for the shadow maps to see through it.
    mat.surface_render_method = "DITHERED"
    mat.use_transparent_shadow = True


def _apply_screen(scene, objects, params, image, main):
    shader, post = builder.build_all(REFRACTION.groups()[1:])  # URP Screen Space Refraction, its compositor stage
    names = {s.name for s in REFRACTION.groups()[1].inputs}
    values = {k: v for k, v in REFRACTION.socket_values(params).items() if k in names}
    applying.require_inputs(shader, [*values, "Normal Map"])
    applying.require_inputs(post, ["Image", "Scene Color", "Refraction"])
    image = image if image is not None else _ripples_image()

    def make(source):
        mat, node = shading.group_material(shading.material_name(shader.name, source), shader, REFRACTION.id,
                                           {"ALL": "Shader"}, source)
        _finish_screen(mat, node, image)
        shading.set_inputs(node, values)
        return mat

    made = shading.replace_materials(objects, make)
    note = _screen_scene(scene, main, post)
    return f"{shader.name}: {len(objects)} object(s), {len(made)} material(s){_summary(params)}{note}"


def _screen_in_use(scene) -> bool:
    """Whether a material of Method Screen is on an object of the scene."""
    spec = REFRACTION.groups()[1]
    group = builder.find(spec)
    if group is None:
        return False
    for ob in scene.objects:
        for slot in ob.material_slots:
            mat = slot.material
            if mat is not None and mat.node_tree is not None and any(
                    n.bl_idname == "ShaderNodeGroup" and n.node_tree == group for n in mat.node_tree.nodes):
                return True
    return False


def _clear(scene):
    """Remove Method Screen's view layer, AOV and compositor stage (the materials stay: apply again to choose)."""
    removed = []
    if compositor.remove(scene, REFRACTION.id):
        removed.append("its compositor stage")
    layer = _recipe_layer(scene)
    if layer is not None and len(scene.view_layers) > 1:
        removed.append(f"the view layer {layer.name!r}")
        scene.view_layers.remove(layer)
    for layer in scene.view_layers:
        name = layer.get(AOV_KEY)
        if name is None:
            continue
        aov = layer.aovs.get(name)
        if aov is not None:
            layer.aovs.remove(aov)
            removed.append(f"the AOV {name!r} of {layer.name!r}")
        del layer[AOV_KEY]
    return f"Refraction: removed {', '.join(removed)}" if removed else "Refraction: nothing to clear"


def _apply(scene, objects, params):
    screen = params["method"] == "SCREEN"
    main = _check_screen(scene, objects) if screen else None  # every refusal before the image loads
    image = _normal_image(params)
    if screen:
        return _apply_screen(scene, objects, params, image, main)
    traced = kinds.material(REFRACTION, finish=functools.partial(_finish_traced, image=image),
                            configure=_raytracing, summary=_summary, build_demo=_demo)
    message = traced.apply(scene, objects, params)
    if not _screen_in_use(scene) and (_recipe_layer(scene) is not None
                                      or compositor.find(compat.compositor_tree(scene), REFRACTION.id)):
        _clear(scene)
        message += "; no material of Method Screen is left: removed its view layer, AOV and compositor stage"
    return message


# ------------------------------------------------------------------------------------------------ demo


def _stage(scene):
    """The chapter's backdrop: a striped, chequered wall behind a floor, a sun, the camera."""
    backdrop = stage.mesh_object(scene, "Backdrop", stage.plane("Backdrop", 12.0), (0, 3.0, 2.0), "Backdrop",
                                 (0.8, 0.8, 0.8))
    backdrop.rotation_euler = (math.radians(90), 0, 0)
    mat = backdrop.data.materials[0]
    checker = mat.node_tree.nodes.new("ShaderNodeTexChecker")
    checker.inputs["Scale"].default_value = 14.0
    checker.inputs["Color1"].default_value = (0.9, 0.85, 0.2, 1)
    checker.inputs["Color2"].default_value = (0.1, 0.2, 0.6, 1)
    mat.node_tree.links.new(checker.outputs["Color"], mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
    stage.mesh_object(scene, "Floor", stage.plane("Floor", 12.0), (0, 0, 0), "Floor", (0.5, 0.5, 0.5))
    # Glass converges slowly: 16 Cycles samples and the denoiser, in the 15 s gallery budget.
    stage.demo_setting(scene, sun_energy=3.0, sun_rotation=(35, 0, 20), camera_location=(0, -6.5, 1.6),
                       camera_rotation=(88, 0, 0), lens=35, world_name="URP Refraction World",
                       world_color=(0.3, 0.32, 0.36), samples=(16, 8))


def _pane(scene, params):
    """The e-book's "Using a Normal Map" picture: a single quad with a normal map in front of the wall, Method
    Screen; its UVs run along the screen's x and y, so its tangent space is the screen's."""
    h = (1.3, 0.95)
    mesh = bpy.data.meshes.new("Window Pane")
    mesh.from_pydata([(-h[0], -h[1], 0), (h[0], -h[1], 0), (h[0], h[1], 0), (-h[0], h[1], 0)], [], [(0, 1, 2, 3)])
    uvs = mesh.uv_layers.new(name="UVMap")
    for loop, uv in zip(uvs.data, ((0, 0), (1, 0), (1, 1), (0, 1))):
        loop.uv = uv
    pane = stage.mesh_object(scene, "Window Pane", mesh, (0, -1.0, 1.7), "Window Pane", (1, 1, 1))
    pane.rotation_euler = (math.radians(90), 0, 0)
    applying.apply_recipe(REFRACTION, scene, [pane], {**params, **PANE, "method": "SCREEN"})
    return pane


def _demo(scene, params):
    """Method Traced: the chapter's sphere and crystal before the wall. Method Screen: its window pane."""
    _stage(scene)
    if params["method"] == "SCREEN":
        _pane(scene, params)
        return
    sphere = stage.mesh_object(scene, "Sphere", stage.uv_sphere("Sphere"), (-1.4, 0, 1.1), "Glass", (1, 1, 1))
    bm = bmesh.new()
    bmesh.ops.create_icosphere(bm, subdivisions=1, radius=1.0)
    bmesh.ops.scale(bm, vec=(0.8, 0.8, 1.3), verts=bm.verts)
    mesh = bpy.data.meshes.new("Crystal")
    bm.to_mesh(mesh)
    bm.free()
    crystal = stage.mesh_object(scene, "Crystal", mesh, (1.4, 0, 1.3), "Crystal", (1, 1, 1))
    applying.apply_recipe(REFRACTION, scene, [sphere], {**params, **SPHERE})
    applying.apply_recipe(REFRACTION, scene, [crystal], {**params, **CRYSTAL})


def _views(scene):
    """Method Screen's window pane in the demo's place of the sphere and crystal (EEVEE, the issue's engine)."""

    def prepare():
        shown = [ob for ob in scene.objects if ob.name in ("Sphere", "Crystal") and not ob.hide_render]
        for ob in shown:
            ob.hide_render = True
        images = {image.as_pointer() for image in bpy.data.images}
        pane = _pane(scene, REFRACTION.resolve())

        def restore():
            _clear(scene)
            made = [slot.material for slot in pane.material_slots if slot.material is not None]
            made += [shading.original_material(mat) for mat in made]
            mesh = pane.data
            bpy.data.objects.remove(pane)
            bpy.data.meshes.remove(mesh)
            for mat in dict.fromkeys(m for m in made if m is not None):
                bpy.data.materials.remove(mat)
            for image in [im for im in bpy.data.images if im.as_pointer() not in images]:
                bpy.data.images.remove(image)
            for ob in shown:
                ob.hide_render = False
        return restore

    return [("window pane, screen space", "eevee", prepare)]


HOOKS = {
    REFRACTION.id: Hooks(_apply, _demo, clear=_clear, views=_views,
                         demo_fixed=("ior",)),  # the sphere's, the crystal's and the pane's own
}
