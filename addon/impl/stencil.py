"""The stencil lens in Blender: its own collection and view layers, a Cryptomatte mask, and the compositor stage
that mixes them (a scene recipe: the checks need the scene before the group node is placed). Mode Silhouette: two
view layers of its own (the chosen objects alone, and everything) with Cryptomatte coverage of those objects, and
the silhouette group painting where the first covers and the second does not."""

from __future__ import annotations

import math

import bpy

from ... import compat
from ...node_groups import builder
from .. import applying, compositor, editable, kinds, ownership, stage
from ..recipes.stencil import (FULL_LAYER, HIDDEN_LAYER, HOME_KEY, INPUTS, MASK_COLLECTION, MASK_LAYER,
                               MASK_MATERIAL, MASK_SAMPLES, SEEN_LAYER, SILHOUETTE_INPUTS, STAGE, STENCIL_XRAY)
from ..registry import ParamError, RecipeError

LENS_MATTE = "Lens Matte"  # the Cryptomatte helper node's key
CRYPTO_SUFFIX = ".CryptoObject"  # a view layer's Cryptomatte object layer is named <view layer><suffix>
FULL_MATTE, SEEN_MATTE = "Full Matte", "Seen Matte"  # the silhouette's Cryptomatte helper nodes' keys
LENS_HELPERS, SILHOUETTE_HELPERS = (HIDDEN_LAYER, LENS_MATTE), (FULL_MATTE, SEEN_MATTE)
# What the silhouette's view layers draw: objects with a surface (an empty instancing a collection too).
SURFACE_TYPES = ("MESH", "CURVE", "SURFACE", "META", "FONT", "CURVES", "POINTCLOUD", "VOLUME", "GREASEPENCIL")
# Levels of the silhouette's Cryptomatte: an edge pixel holds the object, what hides it and what is behind.
SILHOUETTE_DEPTH = 4


ROLE_KEY = "urp_layer"  # on the recipe's view layers: which of them it is (HIDDEN_LAYER or MASK_LAYER)


def _recipe_layers(scene) -> dict:
    """The view layers the recipe added, by role (HIDDEN_LAYER, MASK_LAYER), known by their marker: a user's layer
    of the same name is never ours. A file from a version that marked none has them named in our marked compositor
    nodes (the Render Layers node of the layer without the see-through, the Cryptomatte node of the mask's)."""
    layers = {layer[ROLE_KEY]: layer for layer in ownership.find_all(scene.view_layers, STENCIL_XRAY.id)
              if layer.get(ROLE_KEY) in (HIDDEN_LAYER, MASK_LAYER, FULL_LAYER, SEEN_LAYER)}
    tree = compat.compositor_tree(scene)
    for node in (tree.nodes if tree is not None and tree.library is None else ()):
        tag = node.get(compositor.HELPER_KEY)
        if tag == f"{STENCIL_XRAY.id}:{HIDDEN_LAYER}" and node.bl_idname == "CompositorNodeRLayers":
            layers.setdefault(HIDDEN_LAYER, scene.view_layers.get(node.layer))
        elif tag == f"{STENCIL_XRAY.id}:{LENS_MATTE}" and node.bl_idname == "CompositorNodeCryptomatteV2":
            layers.setdefault(MASK_LAYER, scene.view_layers.get(node.layer_name.removesuffix(CRYPTO_SUFFIX)))
    return {role: layer for role, layer in layers.items() if layer is not None}


def _main_layers(scene):
    ours = {layer.as_pointer() for layer in _recipe_layers(scene).values()}
    return [layer for layer in scene.view_layers if layer.use and layer.as_pointer() not in ours]


def _layer_collection(layer, collection):
    stack = [layer.layer_collection]
    while stack:
        lc = stack.pop()
        if lc.collection == collection:
            return lc
        stack.extend(lc.children)
    return None


def _view_layer(scene, role, like):
    """The recipe's view layer ``role`` (made when missing, named for it: Blender numbers the name where a layer of
    the user's has it), marked, its visibility copied from ``like``."""
    layer = _recipe_layers(scene).get(role) or scene.view_layers.new(role)
    ownership.mark(layer, STENCIL_XRAY.id, **{ROLE_KEY: role})
    applying.copy_layer_visibility(like, layer)
    layer.use = True
    return layer


def _mask_material():
    mat = ownership.find(bpy.data.materials, STENCIL_XRAY.id)
    if mat is None:
        # Black emission: the cheapest shading that still writes Cryptomatte (a Holdout does not).
        mat = ownership.mark(compat.new_material(MASK_MATERIAL), STENCIL_XRAY.id)
        mat.cycles.emission_sampling = "NONE"
        tree = mat.node_tree
        tree.nodes.clear()
        black = tree.nodes.new("ShaderNodeEmission")
        black.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
        tree.links.new(black.outputs[0], tree.nodes.new("ShaderNodeOutputMaterial").inputs["Surface"])
    return mat


def _check(scene, params):
    compositor.check(scene)
    lens_name, see_name = params["lens"], params["see_through"]
    if not lens_name:
        raise ParamError("Lens: pick the object that reveals (Unity: the lens in the Mask layer)")
    if not see_name:
        raise ParamError("See-Through: pick the collection the lens sees through (Unity: the SeeThrough layer)")
    lens, see = bpy.data.objects[lens_name], bpy.data.collections[see_name]
    # The lens moves out of its collections into the recipe's: Blender unlinks no object from an overridden
    # collection ("Collection ... is overridden"), and saves no change to a linked one.
    editable.require(lens, "Lens: the object", "it moved into the mask collection", override_keeps=False)
    for home in lens.users_collection:
        editable.require(home, f"Lens: the collection holding {lens.name!r},", "the lens moved out of it",
                         override_keeps=False)
    if lens.name not in scene.objects:
        raise ParamError(f"Lens: {lens.name!r} is not in the scene {scene.name!r}")
    if ownership.is_ours(see, STENCIL_XRAY.id):
        raise ParamError(f"See-Through: {see.name!r} is the recipe's own mask collection")
    if lens.name in see.all_objects:
        raise ParamError(f"Lens: {lens.name!r} is in the see-through collection {see.name!r}: the lens must be "
                         "outside what it sees through")
    if not _main_layers(scene):
        raise RecipeError("The scene has no view layer to render")
    main = _main_layers(scene)[0]
    if _layer_collection(main, see) is None:
        raise ParamError(f"See-Through: the collection {see.name!r} is not in the scene {scene.name!r}")
    if lens.hide_render:
        raise ParamError(f"Lens: {lens.name!r} is Disabled in Renders: the mask needs it in the render (turn it on)")
    if see.as_pointer() not in applying.rendered_collections(scene):
        raise ParamError(f"See-Through: the collection {see.name!r} does not render (it, or a collection above it, "
                         "is Disabled in Renders or Excluded from the view layer)")
    return lens, see, main


def _mask_collection(scene):
    coll = ownership.find(bpy.data.collections, STENCIL_XRAY.id)
    if coll is None:
        coll = ownership.mark(bpy.data.collections.new(MASK_COLLECTION), STENCIL_XRAY.id)
    if coll.name not in scene.collection.children:
        scene.collection.children.link(coll)
    return coll


def _home_ids(lens, coll) -> list:
    """The collections ``lens`` is in (but ``coll``) as datablocks to keep on it: a scene's own collection is no
    datablock, so its scene stands for it. Kept by reference, they are found again whatever they are called then,
    and a user's collection named like one of them (a "Scene Collection" of the user's) is never taken for it."""
    scenes = {s.collection.as_pointer(): s for s in bpy.data.scenes}
    return [scenes.get(c.as_pointer(), c) for c in lens.users_collection if c != coll]


def _homes(ob, scene) -> list:
    """The collections ``ob`` goes back to (HOME_KEY): collections, and scenes for their own collection. A file
    from a version that kept their names has names: the scene's own collection's first, as that is no datablock.
    Those since removed are skipped; with none left, the scene's own collection."""
    homes = []
    for home in ob.get(HOME_KEY, []):
        if isinstance(home, bpy.types.Scene):
            homes.append(home.collection)
        elif isinstance(home, bpy.types.Collection):
            homes.append(home)
        elif isinstance(home, str):
            homes.append(scene.collection if home == scene.collection.name else bpy.data.collections.get(home))
    return [c for c in homes if c is not None] or [scene.collection]


def _move_lens(lens, coll, scene):
    if HOME_KEY not in lens:
        lens[HOME_KEY] = _home_ids(lens, coll)
    if lens.name not in coll.objects:
        coll.objects.link(lens)
    for c in list(lens.users_collection):
        if c != coll:
            c.objects.unlink(lens)


def _apply(scene, objects, params):
    if params["mode"] == "SILHOUETTE":
        return _apply_silhouette(scene, params)
    lens, see, main = _check(scene, params)  # every check before the first change
    group = builder.build(STENCIL_XRAY.groups()[0])
    applying.require_inputs(group, INPUTS)
    _clear_silhouette(scene)  # a silhouette applied before: the lens takes the recipe's node
    coll = _mask_collection(scene)
    _move_lens(lens, coll, scene)
    for layer in _main_layers(scene):
        _layer_collection(layer, coll).exclude = True  # the lens never shows: ColorMask 0
    hidden = _view_layer(scene, HIDDEN_LAYER, main)
    _layer_collection(hidden, see).exclude = True
    _layer_collection(hidden, coll).exclude = True
    mask = _view_layer(scene, MASK_LAYER, main)
    _layer_collection(mask, coll).exclude = False
    mask.material_override = _mask_material()  # only coverage counts here: cheap to shade
    mask.use_pass_cryptomatte_object = True
    mask.samples = MASK_SAMPLES
    mask.pass_cryptomatte_depth = 2

    node = compositor.place(scene, STENCIL_XRAY.id, group, compositor.STAGES[STAGE])
    tree = compat.compositor_tree(scene)
    without = compositor.helper(tree, STENCIL_XRAY.id, HIDDEN_LAYER, "CompositorNodeRLayers", node, 0)
    without.scene, without.layer = scene, hidden.name
    matte = compositor.helper(tree, STENCIL_XRAY.id, LENS_MATTE, "CompositorNodeCryptomatteV2", node, 1)
    matte.source, matte.scene = "RENDER", scene
    matte.layer_name = f"{mask.name}{CRYPTO_SUFFIX}"
    matte.matte_id = lens.name
    tree.links.new(without.outputs["Image"], node.inputs["Without See-Through"])
    tree.links.new(matte.outputs["Matte"], node.inputs["Mask"])
    node.inputs["Equal"].default_value = params["compare"] == "EQUAL"
    return (f"Stencil: {lens.name!r} sees through {see.name!r} (Compare {params['compare'].replace('_', ' ').title()});"
            f" view layers {hidden.name!r} and {mask.name!r}")


def _path(layer, collection) -> list:
    """The layer collections from ``layer``'s root down to the one of ``collection`` (empty when it is not there)."""
    stack = [[layer.layer_collection]]
    while stack:
        path = stack.pop()
        if path[-1].collection == collection:
            return path
        stack.extend(path + [child] for child in path[-1].children)
    return []


def _draws(ob) -> bool:
    return ob.type in SURFACE_TYPES or (ob.type == "EMPTY" and ob.instance_type == "COLLECTION")


def _check_silhouette(scene, params):
    """Every check of mode Silhouette, before any change: (the collection, its objects that render, the main view
    layer, the objects that render in the collections above it, which its own layer cannot leave out)."""
    compositor.check(scene)
    if not params["silhouette"]:
        raise ParamError("Silhouette: pick the collection drawn as a silhouette where other geometry hides it "
                         "(the character)")
    coll = bpy.data.collections[params["silhouette"]]
    if ownership.is_ours(coll, STENCIL_XRAY.id):
        raise ParamError(f"Silhouette: {coll.name!r} is the recipe's own mask collection")
    if scene.camera is None:
        raise RecipeError(f"The scene {scene.name!r} has no camera: the silhouette is what the camera cannot see")
    if not _main_layers(scene):
        raise RecipeError("The scene has no view layer to render")
    main = _main_layers(scene)[0]
    path = _path(main, coll)
    if not path:
        raise ParamError(f"Silhouette: the collection {coll.name!r} is not in the scene {scene.name!r}")
    shown = applying.rendered_collections(scene)
    if coll.as_pointer() not in shown:
        raise ParamError(f"Silhouette: the collection {coll.name!r} does not render (it, or a collection above it, "
                         "is Disabled in Renders or Excluded from the view layer)")
    chosen = [ob for ob in coll.all_objects if _draws(ob) and applying.renders(ob, scene, shown)]
    if not chosen:
        raise ParamError(f"Silhouette: the collection {coll.name!r} holds no object that renders (a mesh, a curve, "
                         "a text...)")
    commas = [ob.name for ob in chosen if "," in ob.name]
    if commas:
        raise ParamError(f"Silhouette: Cryptomatte cannot pick an object whose name holds a comma: rename "
                         f"{', '.join(map(repr, commas))}")
    picked = {ob.as_pointer() for ob in chosen}
    above = [ob for lc in path[:-1] for ob in lc.collection.objects
             if ob.as_pointer() not in picked and _draws(ob) and applying.renders(ob, scene, shown)]
    return coll, chosen, main, path, above


def _apply_silhouette(scene, params):
    coll, chosen, main, path, above = _check_silhouette(scene, params)  # every check before the first change
    group = builder.build(STENCIL_XRAY.groups()[1])
    applying.require_inputs(group, SILHOUETTE_INPUTS)
    _clear_lens(scene)  # a lens applied before: the silhouette takes the recipe's node
    full = _view_layer(scene, FULL_LAYER, main)
    # The chosen objects alone: every collection off the way down to theirs is left out.
    ways = {lc.collection.as_pointer() for lc in path}
    stack = [full.layer_collection]
    while stack:
        for child in stack.pop().children:
            if child.collection == coll:
                continue
            if child.collection.as_pointer() in ways:
                stack.append(child)
            else:
                child.exclude = True
    seen = _view_layer(scene, SEEN_LAYER, main)
    for layer in (full, seen):
        layer.material_override = _mask_material()  # only coverage counts here: cheap to shade
        layer.use_pass_cryptomatte_object = True
        layer.samples = MASK_SAMPLES
        layer.pass_cryptomatte_depth = SILHOUETTE_DEPTH

    node = compositor.place(scene, STENCIL_XRAY.id, group, compositor.STAGES[STAGE])
    tree = compat.compositor_tree(scene)
    names = ", ".join(ob.name for ob in chosen)
    for row, (key, layer) in enumerate(((FULL_MATTE, full), (SEEN_MATTE, seen))):
        matte = compositor.helper(tree, STENCIL_XRAY.id, key, "CompositorNodeCryptomatteV2", node, row)
        matte.source, matte.scene = "RENDER", scene
        matte.layer_name = f"{layer.name}{CRYPTO_SUFFIX}"
        matte.matte_id = names
        tree.links.new(matte.outputs["Matte"], node.inputs["Full" if key == FULL_MATTE else "Seen"])
    node.inputs["Color"].default_value = (*params["color"], 1.0)
    node.inputs["Outline"].default_value = params["outline"]
    node.inputs["Outline Color"].default_value = (*params["outline_color"], 1.0)
    message = (f"Silhouette: {len(chosen)} object(s) of {coll.name!r} drawn in a flat colour where hidden; view "
               f"layers {full.name!r} and {seen.name!r}")
    if above:
        message += (f"; {', '.join(repr(ob.name) for ob in above[:3])} lie(s) in a collection above {coll.name!r} and "
                    "so hide(s) it in its own layer too: no silhouette shows behind them (move them into a "
                    "collection of their own)")
    return message


def _remove_layers(scene, layers):
    for layer in layers:
        if len(scene.view_layers) > 1:
            layer.material_override = None  # a removed view layer keeps its user of the material otherwise
            scene.view_layers.remove(layer)


def _remove_helpers(scene, keys):
    tree = compat.compositor_tree(scene)
    if tree is None or compositor.find(tree, STENCIL_XRAY.id) is None:  # none, or the library's
        return
    tags = {f"{STENCIL_XRAY.id}:{key}" for key in keys}
    for node in [n for n in tree.nodes if n.get(compositor.HELPER_KEY) in tags]:
        if node.bl_idname == "CompositorNodeCryptomatteV2":
            node.scene = None  # a removed Cryptomatte node keeps its user of the scene otherwise
        tree.nodes.remove(node)


def _clear_lens(scene):
    """What mode Lens made, but the recipe's compositor node: its view layers and helper nodes, and the lens home."""
    layers = _recipe_layers(scene)  # before the compositor nodes that name an older file's go
    _remove_helpers(scene, LENS_HELPERS)
    _remove_layers(scene, [layers[role] for role in (HIDDEN_LAYER, MASK_LAYER) if role in layers])
    _send_lenses_home(scene)


def _clear_silhouette(scene):
    """What mode Silhouette made, but the recipe's compositor node: its view layers and helper nodes."""
    layers = _recipe_layers(scene)
    _remove_helpers(scene, SILHOUETTE_HELPERS)
    _remove_layers(scene, [layers[role] for role in (FULL_LAYER, SEEN_LAYER) if role in layers])


def _clear(scene):
    layers = list(_recipe_layers(scene).values())  # before the compositor nodes that name an older file's go
    _remove_helpers(scene, SILHOUETTE_HELPERS)
    compositor.remove(scene, STENCIL_XRAY.id)
    _remove_layers(scene, layers)
    _send_lenses_home(scene)


def _send_lenses_home(scene):
    coll = ownership.find(bpy.data.collections, STENCIL_XRAY.id)
    if coll is None:
        return
    for ob in list(coll.objects):
        for home in _homes(ob, scene):
            if ob.name not in home.objects:
                home.objects.link(ob)
        coll.objects.unlink(ob)
        if HOME_KEY in ob:
            del ob[HOME_KEY]
    bpy.data.collections.remove(coll)


# ------------------------------------------------------------------------------------------------------ demo


def _demo(scene, params):
    """The SmallRoom desk in miniature: a desk with things in its drawers, a magnifying glass sweeping over it."""

    def box(name, size, location, color, collection):
        return stage.mesh_object(scene, name, stage.box(name, size), location, name, color, collection)

    room = bpy.data.collections.new("Room")
    desk = bpy.data.collections.new("See Through")
    glass = bpy.data.collections.new("Magnifying Glass")
    for coll in (room, desk, glass):
        scene.collection.children.link(coll)
    box("Floor", (8, 8, 0.1), (0, 0, -0.05), (0.12, 0.14, 0.18), room)
    box("Desk Top", (3.0, 1.6, 0.08), (0, 0, 1.0), (0.55, 0.33, 0.16), desk)
    box("Desk Front", (3.0, 0.06, 0.9), (0, -0.8, 0.52), (0.5, 0.3, 0.15), desk)
    box("Desk Back", (3.0, 0.06, 0.9), (0, 0.8, 0.52), (0.5, 0.3, 0.15), desk)
    for x in (-1.5, 0.0, 1.5):
        box(f"Desk Side {x:+.0f}", (0.06, 1.6, 0.9), (x, 0, 0.52), (0.5, 0.3, 0.15), desk)
    # What is in the drawers: only the lens shows them.
    contents = bpy.data.collections.new("Drawer Contents")
    scene.collection.children.link(contents)
    box("Book", (0.7, 0.9, 0.15), (-0.75, 0.0, 0.3), (0.85, 0.08, 0.06), contents)
    box("Box", (0.4, 0.4, 0.4), (-0.1, -0.15, 0.4), (0.1, 0.45, 0.95), contents)
    box("Case", (0.8, 0.6, 0.25), (0.75, 0.1, 0.35), (0.95, 0.8, 0.1), contents)

    ring = stage.mesh_object(scene, "Glass Ring", stage.torus("Glass Ring", major=0.55, minor=0.04), (0, 0, 0),
                             "Brass", (0.8, 0.6, 0.2), glass)
    handle = box("Glass Handle", (0.08, 0.7, 0.08), (0, -0.9, 0), (0.1, 0.08, 0.06), glass)
    lens_mesh = bpy.data.meshes.new("Lens")
    verts = [(0.55 * math.cos(a), 0.55 * math.sin(a), 0.0) for a in (2 * math.pi * i / 48 for i in range(48))]
    lens_mesh.from_pydata(verts, [], [tuple(range(48))])
    lens = bpy.data.objects.new("Lens", lens_mesh)
    glass.objects.link(lens)
    holder = bpy.data.objects.new("Magnifying Glass", None)
    glass.objects.link(holder)
    for ob in (ring, handle, lens):
        ob.parent = holder
    # The glass sweeps over the desk (Unity: dragged with the mouse): frames 1 to 48.
    holder.location = (-1.0, -0.1, 1.4)
    holder.keyframe_insert("location", frame=1)
    holder.location = (1.0, -0.1, 1.4)
    holder.keyframe_insert("location", frame=48)
    scene.frame_start, scene.frame_end, scene.frame_current = 1, 48, 12

    stage.demo_setting(scene, sun_energy=3.0, sun_rotation=(35, 0, -30), camera_location=(0, -3.4, 5.6),
                       camera_rotation=(30, 0, 0), lens=40, world_name="URP Stencil Room",
                       world_color=(0.2, 0.22, 0.25))
    scene.eevee.taa_render_samples = 6  # three view layers per frame
    scene.cycles.samples = 16
    scene.cycles.use_denoising = False  # flat lighting needs none, and it would run once per view layer
    applying.apply_recipe(STENCIL_XRAY, scene, [], {**params, "lens": lens.name, "see_through": desk.name})


def _capsule(name, radius, height):
    """A capsule standing on its base: a UV sphere's halves moved apart to ``height`` overall."""
    mesh = stage.uv_sphere(name, radius, segments=32, rings=16)
    for v in mesh.vertices:
        v.co.z += (height - 2 * radius) / 2 * (1 if v.co.z > 1e-6 else -1 if v.co.z < -1e-6 else 0) + height / 2
    return mesh


def _views(scene):
    """Mode Silhouette in the demo's room: the desk and the glass put away, a character of our own half behind a
    wall, drawn flat where the wall hides him (the e-book's TUNIC motivation), seen from eye height."""

    def prepare():
        tree = compat.compositor_tree(scene)
        node = compositor.find(tree, STENCIL_XRAY.id)
        lens_params = {"lens": "Lens", "see_through": "See Through",
                       "compare": "EQUAL" if node is not None and node.inputs["Equal"].default_value else "NOT_EQUAL"}
        shown = [ob for ob in scene.objects if ob.type == "MESH" and ob.name != "Floor" and not ob.hide_render]
        for ob in shown:
            ob.hide_render = True
        camera = scene.camera
        placed = (tuple(camera.location), tuple(camera.rotation_euler))
        camera.location, camera.rotation_euler = (0.2, -3.8, 1.6), (math.radians(81), 0.0, 0.0)
        hero = bpy.data.collections.new("Character")
        walls = bpy.data.collections.new("Wall")
        for coll in (hero, walls):
            scene.collection.children.link(coll)
        made = [stage.mesh_object(scene, "Character Body", _capsule("Character Body", 0.3, 1.15), (0.5, 0.6, 0.0),
                                  "Character", (0.9, 0.45, 0.15), hero),
                stage.mesh_object(scene, "Character Head", stage.uv_sphere("Character Head", 0.22, 32, 16),
                                  (0.5, 0.6, 1.4), "Character", (0.9, 0.45, 0.15), hero),
                stage.mesh_object(scene, "Wall", stage.box("Wall", (2.0, 0.2, 1.1)), (-0.4, -0.2, 0.55), "Wall",
                                  (0.55, 0.5, 0.45), walls)]
        applying.apply_recipe(STENCIL_XRAY, scene, [], STENCIL_XRAY.resolve({"mode": "SILHOUETTE",
                                                                             "silhouette": hero.name}))

        def restore():
            _clear(scene)
            materials = {slot.material for ob in made for slot in ob.material_slots if slot.material is not None}
            for ob in made:
                mesh = ob.data
                bpy.data.objects.remove(ob)
                bpy.data.meshes.remove(mesh)
            for mat in materials:
                bpy.data.materials.remove(mat)
            for coll in (hero, walls):
                bpy.data.collections.remove(coll)
            for ob in shown:
                ob.hide_render = False
            camera.location, camera.rotation_euler = placed
            applying.apply_recipe(STENCIL_XRAY, scene, [], STENCIL_XRAY.resolve(lens_params))
        return restore

    return [("silhouette behind a wall", "cycles", prepare)]


HOOKS = {
    STENCIL_XRAY.id: kinds.scene(STENCIL_XRAY, apply=_apply, clear=_clear, build_demo=_demo, views=_views,
                                 # the demo's magnifying glass and desk; its silhouette is a view of its own
                                 demo_fixed=("mode", "lens", "see_through", "silhouette", "color", "outline",
                                             "outline_color")),
}
