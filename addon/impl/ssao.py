"""Ambient occlusion in Blender: URP's SSAO computed by a compositor stage from the depth and normal passes and
the camera (or, with Method Engine, the engines' AO pass over Radius), applied as URP does."""

from __future__ import annotations

import dataclasses

import bpy
import numpy as np

from ... import compat
from ...node_groups import ssao as specs
from .. import applying, compositor, editable, kinds, shading, stage
from ..registry import RecipeError
from ..recipes.ssao import BLUR, BLUR_SIZE, PASSES, SAMPLES, SSAO, STAGE

BLUE_NOISE_NAME = "URP Blue Noise"
BLUE_NOISE_KEY = "urp_blue_noise"  # on the image: the texel count it was made with


def blue_noise(size: int = specs.BLUE_NOISE_SIZE, sigma: float = 1.5, seed: int = 7) -> np.ndarray:
    """A tileable blue-noise rank texture (size x size, values (rank + ½) / size² in 0..1) by void and cluster
    (Ulichney 1993): every texel's "energy" is a Gaussian of its distance to the set texels, wrapped around the
    tile; the initial pattern's tightest cluster moves to its largest void until it settles, then texels are
    ranked by removing tightest clusters (lower ranks) and filling largest voids (higher ranks)."""
    n = size * size
    d = np.minimum(np.arange(size), size - np.arange(size)).astype(np.float64)
    kernel = np.exp(-(d[:, None] ** 2 + d[None, :] ** 2) / (2 * sigma * sigma))
    spectrum = np.fft.rfft2(kernel)

    def energy(bits):
        return np.fft.irfft2(np.fft.rfft2(bits) * spectrum, s=bits.shape)

    def shifted(i):
        return np.roll(np.roll(kernel, i // size, 0), i % size, 1).ravel()

    rng = np.random.default_rng(seed)
    bits = np.zeros(n, bool)
    bits[rng.choice(n, n // 10, replace=False)] = True
    field = energy(bits.reshape(size, size).astype(np.float64)).ravel()
    for _ in range(4 * n):  # settle: the tightest cluster to the largest void
        cluster = int(np.argmax(np.where(bits, field, -np.inf)))
        bits[cluster] = False
        field -= shifted(cluster)
        void = int(np.argmin(np.where(bits, np.inf, field)))
        if void == cluster:
            bits[cluster] = True
            field += shifted(cluster)
            break
        bits[void] = True
        field += shifted(void)
    rank = np.zeros(n, np.int64)
    start = int(bits.sum())
    ones, ones_field = bits.copy(), field.copy()
    for r in range(start - 1, -1, -1):  # the initial texels, tightest cluster first, take the low ranks
        cluster = int(np.argmax(np.where(ones, ones_field, -np.inf)))
        ones[cluster] = False
        ones_field -= shifted(cluster)
        rank[cluster] = r
    for r in range(start, n):  # the rest, largest void first
        void = int(np.argmin(np.where(bits, np.inf, field)))
        bits[void] = True
        field += shifted(void)
        rank[void] = r
    return ((rank + 0.5) / n).reshape(size, size)


def blue_noise_image():
    """The file's blue-noise texture (made and packed once)."""
    for image in bpy.data.images:
        if image.get(BLUE_NOISE_KEY) == specs.BLUE_NOISE_SIZE and image.library is None:
            return image
    values = blue_noise().astype(np.float32)
    rgba = np.ones((*values.shape, 4), np.float32)
    rgba[..., :3] = values[..., None]
    image = shading.packed_image(BLUE_NOISE_NAME, rgba, colorspace="Non-Color")
    image[BLUE_NOISE_KEY] = specs.BLUE_NOISE_SIZE
    return image


def _images(params):
    return {"Blue Noise Texture": blue_noise_image()} if params["method"] == "BLUE_NOISE" else {}


# Group input -> the scene's camera property that drives it (one driver per value: the file renders the same
# without the add-on, and follows a changed or animated camera, or another scene camera).
_CAMERA_DRIVERS = {
    "Focal Length": "camera.data.lens",
    "Sensor Width": "camera.data.sensor_width",
    "Sensor Height": "camera.data.sensor_height",
    "Sensor Fit": "camera.data.sensor_fit",
    "Orthographic Scale": "camera.data.ortho_scale",
    "Shift X": "camera.data.shift_x",
    "Shift Y": "camera.data.shift_y",
}
_ORTHO = bpy.types.Camera.bl_rna.properties["type"].enum_items["ORTHO"].value


# The first variable of each driver ours (a second one's name starts so too): how Clear tells them from the user's.
DRIVER_VARIABLE = "urp_camera"


def _drive(tree, node, name, index, scene, path, expression="", more=()):
    """A driver on the node's input ``name`` (component ``index``) reading the scene at ``path`` as DRIVER_VARIABLE,
    and at each of ``more``'s (suffix, path) as DRIVER_VARIABLE + suffix, combined by ``expression``."""
    fcurve = tree.driver_add(shading.socket_path(node, name), index) if index is not None else \
        tree.driver_add(shading.socket_path(node, name))
    drv = fcurve.driver
    drv.type = "SCRIPTED" if expression else "AVERAGE"
    drv.expression = expression or DRIVER_VARIABLE
    while drv.variables:
        drv.variables.remove(drv.variables[0])
    for suffix, source in (("", path), *more):
        var = drv.variables.new()
        var.name = DRIVER_VARIABLE + suffix
        var.type = "SINGLE_PROP"
        var.targets[0].id_type = "SCENE"
        var.targets[0].id = scene
        var.targets[0].data_path = source


def _camera(tree, node, scene):
    """The group's camera inputs: set now from the scene's camera, and driven by it from then on."""
    cam = scene.camera
    values = {"Orthographic": cam.data.type == "ORTHO", "Focal Length": cam.data.lens,
              "Sensor Width": cam.data.sensor_width, "Sensor Height": cam.data.sensor_height,
              "Sensor Fit": ("AUTO", "HORIZONTAL", "VERTICAL").index(cam.data.sensor_fit),
              "Orthographic Scale": cam.data.ortho_scale, "Shift X": cam.data.shift_x, "Shift Y": cam.data.shift_y}
    matrix = cam.matrix_world
    for axis, name in enumerate(("Camera X Axis", "Camera Y Axis", "Camera Z Axis")):
        values[name] = tuple(matrix[row][axis] for row in range(3))
    shading.set_inputs(node, values)
    for name, path in _CAMERA_DRIVERS.items():
        _drive(tree, node, name, None, scene, path)
    _drive(tree, node, "Orthographic", None, scene, "camera.data.type", f"{DRIVER_VARIABLE} == {_ORTHO}")
    for axis, name in enumerate(("Camera X Axis", "Camera Y Axis", "Camera Z Axis")):
        for row in range(3):
            _drive(tree, node, name, row, scene, f"camera.matrix_world[{axis}][{row}]")


def _check(scene, params):
    if params["method"] == "ENGINE":
        # Cycles reads the AO distance from the world: no override keeps it (it is no overridable setting).
        editable.require(scene.world, "The world", "the AO distance (Radius) set on it", override_keeps=False,
                         fix="Make it local (or give the scene a world of its own)")
        return
    if scene.camera is None:
        raise RecipeError("URP's SSAO reconstructs positions through the scene's camera, and the scene has none: "
                          "add one, or use Method Engine")
    if scene.camera.type != "CAMERA" or scene.camera.data.type == "PANO":
        raise RecipeError(f"URP's SSAO needs a perspective or orthographic camera; {scene.camera.name} is "
                          f"{'panoramic' if scene.camera.type == 'CAMERA' else 'not a camera'}: use Method Engine")


def _finish(scene, node, params):
    urp = params["method"] != "ENGINE"
    shading.set_inputs(node, {"Blur Quality": BLUR[params["blur_quality"]], "Blur Size": BLUR_SIZE,
                              "Samples": SAMPLES[params["samples"]],
                              "Blue Noise": params["method"] == "BLUE_NOISE", "Use Engine Occlusion": not urp,
                              "Ambient": ambient(scene), "After Opaque": params["after_opaque"]})
    _link_indirect(scene, node)
    tree = node.id_data
    if tree.animation_data:  # this node's drivers from an earlier apply
        for fc in [fc for fc in tree.animation_data.drivers if fc.data_path.startswith(f'nodes["{node.name}"]')]:
            tree.animation_data.drivers.remove(fc)
    _drive_ambient(tree, node, scene)
    if urp:
        _camera(tree, node, scene)
        if params["source"] == "DEPTH":  # the normals come from the depth pass: the Normal pass is not read
            for link in list(node.inputs["Normal"].links):
                tree.links.remove(link)
        return ""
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


def _link_indirect(scene, node):
    """Cycles' Diffuse and Glossy Indirect passes into the group. The Render Layers node lists an output only once
    an engine that renders it has been the scene's (EEVEE renders neither: compat.EEVEE_INDIRECT_PASSES), so the
    engine is Cycles for the moment of linking; in EEVEE the link is unavailable and the input reads 0."""
    tree = node.id_data
    layers = compositor.render_layers(tree, scene)
    engine = scene.render.engine
    try:
        if any(_output(layers, name) is None for name in specs.INDIRECT_PASSES.values()):
            try:
                scene.render.engine = compat.ENGINES["cycles"]
            except TypeError:  # Cycles turned off in the Preferences: no Cycles passes to link
                return
        for group_input, name in specs.INDIRECT_PASSES.items():
            out = _output(layers, name)
            if out is not None:
                tree.links.new(out, node.inputs[group_input])
    finally:
        if scene.render.engine != engine:
            scene.render.engine = engine


def _output(layers, name):
    try:
        return compat.render_pass(layers, name)
    except KeyError:
        return None


def _background(scene):
    """The world's Background node whose Color and Strength give its light (unlinked, into the active output), or
    None (no world, no nodes, or a texture or other nodes make the light)."""
    world = scene.world
    tree = world.node_tree if world is not None and compat.world_uses_nodes(world) else None
    out = next((n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputWorld" and n.is_active_output), None) \
        if tree is not None else None
    links = out.inputs["Surface"].links if out is not None else ()
    node = links[0].from_node if links else None
    if node is not None and node.bl_idname == "ShaderNodeBackground" and not node.inputs["Color"].is_linked \
            and not node.inputs["Strength"].is_linked:
        return node
    return None


def ambient(scene) -> tuple:
    """The world's light on an open surface, URP's ambient of a uniform sky: the Background colour × Strength of
    the world's output, or the world's viewport colour where a texture or other nodes make it; black without a
    world. Set at the apply, then driven by the world (``_drive_ambient``)."""
    if scene.world is None:
        return (0.0, 0.0, 0.0, 1.0)
    node = _background(scene)
    if node is not None:
        strength = node.inputs["Strength"].default_value
        return (*(c * strength for c in node.inputs["Color"].default_value[:3]), 1.0)
    return (*scene.world.color[:3], 1.0)


def _drive_ambient(tree, node, scene):
    """The group's Ambient follows the world's Background colour × Strength (or its viewport colour) through the
    scene's world, so a changed sky needs no new apply; simple expressions, which need no Python to run."""
    if scene.world is None:
        return
    background = _background(scene)
    for row in range(3):
        if background is None:
            _drive(tree, node, "Ambient", row, scene, f"world.color[{row}]")
            continue
        base = f'world.node_tree.nodes["{bpy.utils.escape_identifier(background.name)}"].inputs'
        _drive(tree, node, "Ambient", row, scene, f"{base}[0].default_value[{row}]",
               f"{DRIVER_VARIABLE} * {DRIVER_VARIABLE}_strength", more=(("_strength", f"{base}[1].default_value"),))


def _clear(scene):
    """Drivers of ours left on the compositor tree by a node Clear took out (on a missing node, driven by our
    variable alone): a user's driver, broken or not, stays."""
    tree = compat.compositor_tree(scene)
    if tree is None or tree.animation_data is None or editable.problem(tree, override_keeps=False) is not None:
        return
    for fc in list(tree.animation_data.drivers):
        name = fc.data_path.partition('nodes["')[2].partition('"]')[0]
        names = [v.name for v in fc.driver.variables]
        ours = (names and names[0] == DRIVER_VARIABLE and all(n.startswith(DRIVER_VARIABLE) for n in names)) or \
            _earlier(fc.driver)
        if name and name not in tree.nodes and ours:
            tree.animation_data.drivers.remove(fc)


def _earlier(driver) -> bool:
    """A driver an earlier version made: one variable "v" reading the scene's camera."""
    if [v.name for v in driver.variables] != ["v"]:
        return False
    target = driver.variables[0].targets[0]
    return target.id_type == "SCENE" and target.data_path.startswith("camera.")


def _summary(params):
    method = {"INTERLEAVED_GRADIENT": "URP's SSAO, interleaved gradient", "BLUE_NOISE": "URP's SSAO, blue noise",
              "ENGINE": "the engine's AO pass"}[params["method"]]
    return (f": {method}, intensity {params['intensity']:.3g}, radius {params['radius']:.3g} m, "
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


def _variant(params):
    """The group the apply places: only the chosen samples, method, resolution, blur and normals (the Normal pass,
    or with Source Depth those rebuilt from depth at Normal Quality) (``specs.variant``; the
    general group in the Add menu evaluates every one of them, the compositor computing every linked node)."""
    return specs.variant(SAMPLES[params["samples"]], params["method"], params["downsample"],
                         params["blur_quality"], source=params["source"], normal_quality=params["normal_quality"],
                         after_opaque=params["after_opaque"])


_STAGE = kinds.compositor_stage(SSAO, STAGE, passes=specs.AO_PASSES, view_passes=PASSES, images=_images,
                                needs=("Blur Quality", "Blur Size", "Samples", "Blue Noise", "Use Engine Occlusion",
                                       "Ambient", "After Opaque", *specs.CAMERA_INPUTS),
                                finish=_finish, summary=_summary, clear=_clear, build_demo=_demo, group=_variant)


def _apply(scene, objects, params):
    _check(scene, params)  # before anything changes
    return _STAGE.apply(scene, objects, params)


HOOKS = {SSAO.id: dataclasses.replace(_STAGE, apply=_apply)}
