"""Everything that differs between the Blender versions we support: 4.5 LTS, 5.2 LTS and 5.3 (5.0 and 5.1 work
through the same checks but are untested).

Recipes, specs and the builder ask this module; nothing else compares version numbers. Each difference says where
it was found: checked with the bpy wheels of each version on these machines (``bpy==4.5.17``, ``5.2.4``,
``5.3.1``), with the release note or source file it comes from where there is one. The README's "Blender
versions" section lists the same differences, one line each.

Most checks test for the feature, not the version number, so a release in between takes the right branch.
"""

from __future__ import annotations

import bpy

VERSION = tuple(bpy.app.version)

# --------------------------------------------------------------------------------------------------- engines

# 4.5 names EEVEE "BLENDER_EEVEE_NEXT" (EEVEE Next, 4.2-4.5); 5.0 renamed it back to "BLENDER_EEVEE"
# (Blender 5.0 Python API notes, developer.blender.org/docs/release_notes/5.0/python_api/; checked on both).
_ENGINE_IDS = {item.identifier for item in bpy.types.RenderSettings.bl_rna.properties["engine"].enum_items}
EEVEE = "BLENDER_EEVEE_NEXT" if "BLENDER_EEVEE_NEXT" in _ENGINE_IDS else "BLENDER_EEVEE"
ENGINES = {"eevee": EEVEE, "cycles": "CYCLES"}


# --------------------------------------------------------------------------------------------- shader trees

# 4.5: materials.new / worlds.new / lights have node_tree None until use_nodes = True. 5.0 creates the tree at
# once and deprecates material/world ``use_nodes`` (the 5.0 Python API notes above; checked on 4.5.17 and 5.3.1).
_NEEDS_USE_NODES = VERSION < (5, 0, 0)


def node_tree(id_data):
    """The shader node tree of a material, world or light, created on versions that make it on request."""
    if id_data.node_tree is None and _NEEDS_USE_NODES:
        id_data.use_nodes = True
    return id_data.node_tree


def new_material(name: str):
    """A material with its node tree (Principled BSDF into Material Output) on every version."""
    mat = bpy.data.materials.new(name)
    node_tree(mat)
    return mat


def new_world(name: str):
    """A world with its node tree (Background into World Output) on every version."""
    world = bpy.data.worlds.new(name)
    node_tree(world)
    return world


# ----------------------------------------------------------------------------------------------- compositor

# 4.5: the compositor is the scene's embedded tree, ``scene.node_tree`` after ``scene.use_nodes = True``, and its
# output is a Composite node. 5.0 removed ``scene.node_tree`` and made the compositor a node group datablock on
# ``scene.compositing_node_group``, whose output is the Group Output (the 5.0 Python API notes).
# 5.3 made the compositor a stack of effects (``scene.compositor_effects``, each with a node group, enabled for
# render and preview) and deprecated ``compositing_node_group`` ("expected to be removed in Blender 6.0"), which
# now reads and sets the group of the active effect. We use the active effect, as that property did.
COMPOSITOR_IS_GROUP = "compositing_node_group" in bpy.types.Scene.bl_rna.properties
COMPOSITOR_EFFECTS = "compositor_effects" in bpy.types.Scene.bl_rna.properties


def compositor_tree(scene):
    """The scene's compositor tree, or None when the scene composites nothing."""
    if COMPOSITOR_EFFECTS:
        effect = scene.compositor_effects.active
        return effect.node_group if effect is not None else None
    if COMPOSITOR_IS_GROUP:
        return scene.compositing_node_group
    return scene.node_tree if scene.use_nodes else None


def new_compositor_tree(scene, name: str):
    """A new, empty compositor tree in use by ``scene`` (on 4.5: the scene's own tree, emptied)."""
    if COMPOSITOR_IS_GROUP:
        tree = bpy.data.node_groups.new(name, "CompositorNodeTree")
        set_compositor_tree(scene, tree)
        return tree
    scene.use_nodes = True
    tree = scene.node_tree
    tree.nodes.clear()
    return tree


def set_compositor_tree(scene, tree) -> None:
    """Use ``tree`` as the scene's compositor, or none (``tree`` None). On 4.5 a scene has one tree of its own:
    only None (compositing off) or that tree can be set."""
    if COMPOSITOR_EFFECTS:
        effects = scene.compositor_effects
        if effects.active is None:
            if tree is None:
                return
            effects.active = effects.new(tree.name)
        effects.active.node_group = tree
    elif COMPOSITOR_IS_GROUP:
        scene.compositing_node_group = tree
    elif tree is None:
        scene.use_nodes = False
    elif tree != scene.node_tree:
        raise ValueError("Blender 4.5 composites only through the scene's own tree (scene.node_tree)")
    else:
        scene.use_nodes = True


def compositor_output(tree):
    """The node the composited image goes to (made when missing): the Group Output on 5.x, Composite on 4.5."""
    if COMPOSITOR_IS_GROUP:
        outputs = [n for n in tree.nodes if n.bl_idname == "NodeGroupOutput"]
        out = next((n for n in outputs if n.is_active_output), outputs[0] if outputs else None)
        if out is None:
            out = tree.nodes.new("NodeGroupOutput")
            out.location = (600, 0)
        if not any(it.item_type == "SOCKET" and it.in_out == "OUTPUT" for it in tree.interface.items_tree):
            tree.interface.new_socket("Image", in_out="OUTPUT", socket_type="NodeSocketColor")
        return out
    out = next((n for n in tree.nodes if n.bl_idname == "CompositorNodeComposite"), None)
    if out is None:
        out = tree.nodes.new("CompositorNodeComposite")
        out.location = (600, 0)
    return out


# --------------------------------------------------------------------------------- node settings and sockets

# Settings that were node properties before 5.0 and are input sockets (menus) since: (node, socket) ->
# (property, socket value -> property value). 5.0 turned many compositor node options into inputs (the 5.0
# Python API change log lists the removed properties); these four checked on 4.5.17.
_MOVED_TO_SOCKETS = {
    ("CompositorNodeMapUV", "Interpolation"): ("filter_type", {"Nearest": "NEAREST", "Bilinear": "LINEAR",
                                                               "Bicubic": "CUBIC", "Anisotropic": "ANISOTROPIC"}),
    ("CompositorNodeScale", "Type"): ("space", {"Relative": "RELATIVE", "Absolute": "ABSOLUTE",
                                                "Scene Size": "SCENE_SIZE", "Render Size": "RENDER_SIZE"}),
    ("CompositorNodeSetAlpha", "Type"): ("mode", {"Apply Mask": "APPLY", "Replace Alpha": "REPLACE_ALPHA"}),
    ("CompositorNodeBlur", "Type"): ("filter_type", {"Flat": "FLAT", "Tent": "TENT", "Quadratic": "QUAD",
                                                     "Cubic": "CUBIC", "Gaussian": "GAUSS",
                                                     "Fast Gaussian": "FAST_GAUSS", "Catmull-Rom": "CATROM",
                                                     "Mitchell": "MITCH"}),
}
# 4.5's Map UV clamps nothing and extends at the edges: its Extension X/Y sockets (5.0) have no 4.5 setting.
_NEW_IN_5 = {("CompositorNodeMapUV", "Extension X"): "Extend", ("CompositorNodeMapUV", "Extension Y"): "Extend"}


def moved_setting(node, key: str, value):
    """For a setting a spec gives by its 5.x input socket ``key``: the (property, value) that holds it on this
    version, None when the socket exists here, or ``()`` when this version has no such setting and behaves as
    ``value`` anyway (the spec's value is the old behaviour). Raises KeyError when nothing matches."""
    if any(s.name == key for s in node.inputs):
        return None
    moved = _MOVED_TO_SOCKETS.get((node.bl_idname, key))
    if moved is not None:
        prop, values = moved
        return prop, values[value]
    if _NEW_IN_5.get((node.bl_idname, key)) == value:
        return ()
    raise KeyError(key)


# Colour spaces by role: 5.x lists the role ``scene_linear`` in Convert Colorspace's menu, 4.5 only the spaces'
# own names (its config's scene_linear role is "Linear Rec.709"). Never index these menus by position: 5.3
# added entries (ARRI, ADX).
_ENUM_ALIASES = {"scene_linear": ("Linear Rec.709", "Linear")}


def enum_value(struct, prop: str, value: str) -> str:
    """``value`` for the enum property ``prop``, or this version's name for it."""
    items = {item.identifier for item in struct.bl_rna.properties[prop].enum_items}
    if not items or value in items:  # dynamic enums list no items in bl_rna: try the value as given
        return value
    return next((alias for alias in _ENUM_ALIASES.get(value, ()) if alias in items), value)


def _map_uv_bilinear() -> bool:
    # 4.5's Map UV filters Nearest or Anisotropic (EWA, from the UV's derivatives) only; 5.0 added Bilinear and
    # Bicubic to its Interpolation menu. Checked on 4.5.17: filter_type items ('NEAREST', 'ANISOTROPIC').
    prop = bpy.types.CompositorNodeMapUV.bl_rna.properties.get("filter_type")
    return prop is None or "LINEAR" in {item.identifier for item in prop.enum_items}


# Capabilities some supported versions lack: a spec Node ``requires`` one and names what to build ``otherwise``.
FEATURES = {"map_uv_bilinear": _map_uv_bilinear}
_FEATURE_CACHE: dict[str, bool] = {}


def supports(feature: str) -> bool:
    if feature not in FEATURES:
        raise KeyError(f"unknown feature {feature!r}; features: {', '.join(FEATURES)}")
    if feature not in _FEATURE_CACHE:
        _FEATURE_CACHE[feature] = FEATURES[feature]()
    return _FEATURE_CACHE[feature]


def socket_available(socket) -> bool:
    """Whether a node socket exists for the node's current settings (its data type, operation...)."""
    return not getattr(socket, "is_unavailable", False) and socket.enabled


# Render Layers outputs: 5.0 spelled the passes out ("Diffuse Direct"); 4.5 has the short names ("DiffDir").
_PASS_NAMES_4 = {"Diffuse Direct": "DiffDir", "Diffuse Indirect": "DiffInd", "Diffuse Color": "DiffCol",
                 "Glossy Direct": "GlossDir", "Glossy Indirect": "GlossInd", "Glossy Color": "GlossCol",
                 "Transmission Direct": "TransDir", "Transmission Indirect": "TransInd",
                 "Transmission Color": "TransCol", "Ambient Occlusion": "AO", "Emission": "Emit",
                 "Environment": "Env", "Shadow Catcher": "Shadow Catcher", "Volume Direct": "VolumeDir",
                 "Volume Indirect": "VolumeInd"}


def pass_name(name: str) -> str:
    """The 5.x name of a pass given by any version's name (4.5's EXR layers and outputs say "DiffDir")."""
    return next((new for new, old in _PASS_NAMES_4.items() if old == name and new != name), name)


def render_pass(layers_node, name: str):
    """The Render Layers node's output for the pass ``name`` (as 5.x names it)."""
    outputs = layers_node.outputs
    if name in outputs:
        return outputs[name]
    return outputs[_PASS_NAMES_4.get(name, name)]


# Output file formats: 5.0 added ``media_type`` (IMAGE, MULTI_LAYER_IMAGE, VIDEO), which must be set before the
# format it offers; 4.5 has file_format alone (OPEN_EXR_MULTILAYER is a format there).
_HAS_MEDIA_TYPE = "media_type" in bpy.types.ImageFormatSettings.bl_rna.properties


def set_file_format(settings, file_format: str) -> None:
    """``settings.file_format = file_format`` on every version (OPEN_EXR_MULTILAYER: the multilayer EXR)."""
    if _HAS_MEDIA_TYPE:
        settings.media_type = {"OPEN_EXR_MULTILAYER": "MULTI_LAYER_IMAGE", "FFMPEG": "VIDEO"}.get(file_format,
                                                                                               "IMAGE")
    settings.file_format = file_format


# The compositor's Alpha Over node: its image inputs are "Image" (background) and "Image_001" (foreground) on 4.5,
# "Background" and "Foreground" from 5.0 (the 5.0 compositor's node changes, release notes 5.0 > Compositor;
# checked on 4.5.17 and 5.3.1). EEVEE honours a view layer's excluded collections for light probe volumes: a
# volume excluded there lends none of its baked light to that layer's render (checked on 4.5.17, 5.2.4 and 5.3.1:
# the layer's render equals, pixel for pixel, the render with that volume Disabled in Renders).


def alpha_over_inputs(node) -> tuple:
    """(background, foreground) image inputs of a compositor Alpha Over node, on every version."""
    names = {s.identifier: s for s in node.inputs}
    if "Background" in names:
        return names["Background"], names["Foreground"]
    return names["Image"], names["Image_001"]


# EEVEE's ambient-occlusion distance (the AO pass and horizon scan): a scene setting in 4.5
# (``scene.eevee.gtao_distance``), a view-layer setting from 5.0 (``view_layer.eevee.ambient_occlusion_distance``).
_AO_DISTANCE_PER_LAYER = "ambient_occlusion_distance" in bpy.types.ViewLayerEEVEE.bl_rna.properties


def set_eevee_ao_distance(scene, layers, distance: float) -> None:
    """EEVEE's AO distance for ``layers`` of ``scene`` (on 4.5: for the whole scene)."""
    if _AO_DISTANCE_PER_LAYER:
        for layer in layers:
            layer.eevee.ambient_occlusion_distance = distance
    else:
        scene.eevee.gtao_distance = distance


# ------------------------------------------------------------------------------------------ group interface

# 5.3: setting an interface socket's subtype replaces its idname (NodeSocketVector -> NodeSocketVectorDirection)
# and the Python object made before no longer compares equal to the item in items_tree. Compare items by
# pointer, and match by name and base type (socket_type), never by bl_socket_idname.


def same_item(a, b) -> bool:
    return a.as_pointer() == b.as_pointer()


# --------------------------------------------------------------------------------- geometry-nodes modifiers

# 5.2 moved a geometry-nodes modifier's input values out of the modifier's ID properties into
# ``modifier.properties.inputs.<identifier>`` (``.value``, ``.type`` VALUE/ATTRIBUTE, ``.attribute_name``);
# ``modifier[key] = value`` raises "id properties not supported for this type", and modifiers take no other ID
# properties either. 4.5-5.1: ``modifier[identifier]``, ``modifier[identifier + "_use_attribute"]``.
MODIFIER_INPUTS_ARE_PROPERTIES = \
    "properties" in bpy.types.NodesModifier.bl_rna.properties


def modifier_input(mod, identifier: str):
    if MODIFIER_INPUTS_ARE_PROPERTIES:
        return getattr(mod.properties.inputs, identifier).value
    return mod[identifier]


def set_modifier_input(mod, identifier: str, value) -> None:
    if MODIFIER_INPUTS_ARE_PROPERTIES:
        item = getattr(mod.properties.inputs, identifier)
        current = item.value
        if isinstance(current, bool) or isinstance(current, int) and not isinstance(value, bool):
            value = type(current)(value)
        item.value = value
        return
    try:
        mod[identifier] = value
    except TypeError:  # a bool read back from a file as an int
        mod[identifier] = type(mod[identifier])(value)


def modifier_inputs(mod) -> dict:
    """The modifier's input values by socket identifier, to set on another modifier of the same group:
    {identifier: (value, attribute name or None when the input takes its value)}."""
    group = mod.node_group
    if group is None:
        return {}
    ids = [it.identifier for it in group.interface.items_tree
           if it.item_type == "SOCKET" and it.in_out == "INPUT" and it.socket_type != "NodeSocketGeometry"]
    values = {}
    for identifier in ids:
        try:
            if MODIFIER_INPUTS_ARE_PROPERTIES:
                item = getattr(mod.properties.inputs, identifier)
                attribute = item.attribute_name if getattr(item, "type", "VALUE") == "ATTRIBUTE" else None
            else:
                attribute = mod[identifier + "_attribute_name"] if mod.get(identifier + "_use_attribute") else None
            values[identifier] = (modifier_input(mod, identifier), attribute)
        except (KeyError, AttributeError):
            pass
    return values


def copy_modifier_inputs(source_values: dict, mod) -> None:
    """Set what ``modifier_inputs`` read on ``mod`` (inputs it lacks are skipped)."""
    for identifier, (value, attribute) in source_values.items():
        try:
            set_modifier_input(mod, identifier, value)
            if attribute is None:
                continue
            if MODIFIER_INPUTS_ARE_PROPERTIES:
                item = getattr(mod.properties.inputs, identifier)
                item.type, item.attribute_name = "ATTRIBUTE", attribute
            else:
                mod[identifier + "_use_attribute"], mod[identifier + "_attribute_name"] = True, attribute
        except (KeyError, AttributeError, TypeError):
            pass


# ------------------------------------------------------------------------------------------------- bakes

# A Bake node's item is keyed in its bake files by the item's identifier, which is its socket identifier
# without "Item_": 5.x numbers a Bake node's first item 0, 4.5 numbers items rebuilt after clear() from 1
# (``Item_1``). Always take the key from the socket.


def bake_item_key(bake_node, index: int = 0) -> str:
    socket = [s for s in bake_node.inputs if s.identifier.startswith("Item_")][index]
    return socket.identifier[len("Item_"):]


# What a Bake node's frame file (meta/FFFFF_00000.json) says of a point-cloud item, as each version writes it
# (read off bakes made by ``object.geometry_node_bake_single`` on 4.5.17, 5.2.4 and 5.3.1; all format version 3):
# 4.5 names the item with "name", 5.2 with "value_name", 5.3 adds ``"type": 0`` to the point cloud. Blender's
# manual says the bake format is no interchange format, so tests/test_compute.py compares what
# addon/sim/bakefile.py writes with a bake Blender made itself, on every version.
BAKE_FORMAT_VERSION = 3
BAKE_ITEM_NAME_KEY = "name" if VERSION < (5, 2, 0) else "value_name"
BAKE_POINTCLOUD_EXTRA = {"type": 0} if VERSION >= (5, 3, 0) else {}


def bake_layout(bake_node) -> dict:
    """What addon/sim/bakefile.py needs to write frames this Blender's Bake node reads (JSON-able: the
    simulation process gets it with its job)."""
    return {"version": BAKE_FORMAT_VERSION, "item": bake_item_key(bake_node), "name_key": BAKE_ITEM_NAME_KEY,
            "pointcloud": dict(BAKE_POINTCLOUD_EXTRA)}


# --------------------------------------------------------------------------------------------- asset libraries

# 5.2 made "Pack" (link, and pack the linked data into the file) the import method of a new asset library, and a
# library's menu offers Link, Append and Pack: setting "Append (Reuse Data)", 4.5's default and still listed in
# bl_rna, raises TypeError there (checked on 5.2.4 and 5.3.1). A linked or packed group belongs to its library
# (ownership.is_ours), so the node group library asks for an append: the reusing one where it is offered.
# Otherwise the same on all three: ``asset_libraries.new(name=, directory=)`` and an entry's ``path`` (5.2 adds
# ``enabled``, 5.3 ``extension_id``), ``asset_mark()``, ``asset_data`` (catalog_id, description, tags), and
# ``ID.asset_generate_preview()``, which renders nothing in background mode (the preview stays None), so the
# library draws its own previews (addon/assets.py).


def set_append_import(library) -> str:
    """Make assets dropped in from ``library`` appended, local copies; returns the method set."""
    for method in ("APPEND_REUSE", "APPEND"):
        try:
            library.import_method = method
            return method
        except TypeError:
            continue
    return library.import_method


# ------------------------------------------------------------------------------------------------ library data

# The same on 4.5, 5.2 and 5.3 (checked with the wheels above), and the reason for ``addon/editable.py``: Blender's
# Python changes linked data without complaint (a node added to a linked material's tree, a linked world's
# settings, ``Mesh.materials.append`` on a linked mesh) and saves none of it; only a few properties refuse
# (``MaterialSlot.material`` of a linked mesh is read-only). ``ID.override_hierarchy_create`` makes system
# overrides of the objects and collections and leaves meshes, materials and node groups linked, also with
# ``do_fully_editable``. Saved and opened again, an editable override keeps the modifiers added to it and the
# materials set in its slots (an object's, and an overridden mesh's), but loses a material slot appended to an
# overridden mesh (the mesh then reads past its slots); a world's ``light_settings.distance`` is no overridable
# setting (``is_property_readonly`` says so, and the old value comes back); unlinking an object from an
# overridden collection raises "Collection ... is overridden"; an overridden material's node tree reads as
# read-only (``is_property_readonly``), though ``nodes.new`` still adds to it. A system override's settings change
# from Python too, where Blender's interface shows them read-only until the override is made editable.
#
# 5.3: a datablock linked by ``bpy.data.libraries.load(link=True)`` counts as indirectly linked
# (``is_library_indirect``) until a local datablock uses it, and ``ID.override_create`` returns None for it
# (Blender's RNA ``override_create`` makes none of an ID that is not directly linked); 5.2 and 4.5 count it as
# directly linked at once. A script (tests/test_tree_guard.py) gives it a user first on every version.


# ------------------------------------------------------------------------------------------------ baking

# Cycles' bake into an image texture (``bpy.ops.object.bake`` with ``use_clear``) clears the image to alpha 1 on 4.5
# and to alpha 0 on 5.2 and 5.3 (seen with the wheels above), so on 4.5 the texels the bake reached cannot be told
# from the cleared ones. addon/looks.py fills its images with alpha 0 itself and bakes without clearing, the same
# on all three; the texels of the bake's margin at an island's edge come premultiplied by their alpha on each.


# An evaluated mesh's UV maps: on 4.5 (bpy 4.5.17) a geometry-nodes mesh also lists, as its active UV map, the
# anonymous attribute of a node's UV field (the Mesh Grid node's UV Map, named ".a_<hash>") beside the UV map a
# Store Named Attribute node keeps; 5.2 and 5.3 list only the named one. The hidden names start with "." as every
# internal attribute's does (seen on the wheels above with the URP Perlin Terrain group).
def named_uv_map(mesh) -> str | None:
    """The name of ``mesh``'s active UV map if it has a name of its own, else of its first such map, else None."""
    names = [uv.name for uv in mesh.uv_layers if not uv.name.startswith(".")]
    active = mesh.uv_layers.active
    if active is not None and active.name in names:
        return active.name
    return names[0] if names else None


# ------------------------------------------------------------------------------------------ colour management

# View transforms that map scene-linear highlights above 1 into the display range, by their names in Blender's
# OpenColorIO config (datafiles/colormanagement/config.ocio of each wheel): AgX and Filmic on 4.5, 5.2 and 5.3
# (AgX since 4.0, release notes 4.0 > Color Management), Khronos PBR Neutral on all three (since 4.2), ACES 1.3
# and ACES 2.0 on 5.2 and 5.3 only (added in 5.0, release notes 5.0 > Color Management; not in 4.5's config). The
# LUT recipe's HDR grading mode keeps the scene's view transform where it is one of these and gives the scene
# HDR_VIEW_TRANSFORM (on every version) otherwise; a name a version lacks is never the scene's.
HIGHLIGHT_VIEW_TRANSFORMS = ("AgX", "Filmic", "ACES 1.3", "ACES 2.0", "Khronos PBR Neutral")
HDR_VIEW_TRANSFORM = "AgX"
# ACEScc as a colour space of Blender's config: "ACEScc" (and "ACEScct") on 5.2 and 5.3 (added in 5.0 with the ACES
# views), none on 4.5, whose config has ACEScg (AP1 linear) only. The LUT recipe's HDR mode encodes ACEScc in nodes
# on every version (node_groups/lut.py, from ACEScg); tests/test_lut_hdr.py checks it against this colour space
# through OpenColorIO where the config has it.
ACESCC_COLOR_SPACE = "ACEScc" if VERSION >= (5, 0, 0) else None


# ------------------------------------------------------------------------------------------ light passes

# EEVEE (4.5 EEVEE Next, 5.2, 5.3) renders no light-group passes: with view_layer.lightgroups, world.lightgroup and
# object.lightgroup set, Cycles writes Combined_<group> and EEVEE writes none (checked by rendering a box on a
# floor on 4.5.17, 5.2.4 and 5.3.1). EEVEE has no Diffuse or Glossy Indirect pass either: its Diffuse Light and
# Specular Light passes (use_pass_diffuse_direct, use_pass_glossy_direct) hold direct and indirect light together,
# where Cycles' Direct and Indirect passes add up to the same light, and Cycles counts the background's light as
# direct (the Blender manual, Render > Layers > Passes; checked on the same versions: open floor 0.84 in EEVEE's
# Diffuse Light, 0.79 + 0.04 in Cycles' Diffuse Direct + Indirect). The SSAO recipe therefore splits
# ambient from the lights' light the same way in both engines (node_groups/ssao.py, docs/recipes.md).
EEVEE_LIGHT_GROUPS = False
EEVEE_INDIRECT_PASSES = False


def world_uses_nodes(world) -> bool:
    """Whether the world renders from its node tree: on 4.5 only with use_nodes on; from 5.0 always (use_nodes is
    deprecated there; the 5.0 Python API notes above)."""
    return world.node_tree is not None and (not _NEEDS_USE_NODES or world.use_nodes)


# Cycles filters its Normal pass over the pixel (the render's pixel filter): a pixel on a crease holds a normal
# between the floor's and the wall's; EEVEE's Normal pass keeps one surface's normal per pixel (checked on 5.3.1:
# floor pixels next to a box, normal z down to 0.56 in Cycles at 16 samples, 1.0 in EEVEE). EEVEE's Depth
# pass is the pixel centre's at one render sample and a jittered sample's with more (floor depth off by 0.03-0.06 m
# at 6 m with 2-16 samples, 0.0001 with 1; Cycles' is the centre's at any count; checked on 5.3.1). EEVEE's
# Position pass is the same jittered sample's (0.03 m off at 16 samples); with the render's pixel filter size
# (render.filter_size, Film > Filter Size) at 0 or 0.01 px EEVEE's Depth pass is the centre's at 16 samples too
# (0.0001 m; checked on 5.3.1), but that is the image's own pixel filter (its anti-aliasing): the recipe leaves
# it alone. The SSAO group makes the Normal pass's normal unit length and
# guides its High blur by one surface's normal per pixel (node_groups/ssao.py GUIDE_UNIT_LENGTH), which reads
# both engines' passes alike; docs/performance.md, "SSAO in both engines", has the figures.
CYCLES_FILTERS_NORMAL_PASS = True
EEVEE_DEPTH_PASS_JITTERED = True
# EEVEE's AO pass (Method Engine's occlusion: horizon scan over the AO distance, set to Radius) occludes a contact
# crease about as Cycles' AO rays do from 5.0 and about half as much on 4.5 (tests/test_ssao_engines.py, EEVEE 8
# samples, Radius 0.13, the crease's darkening perspective / orthographic: 0.149 / 0.155 on 5.2.4, 0.151 / 0.157 on
# 5.3.1, 0.069 / 0.061 on 4.5.17; Cycles 0.137 / 0.132 on all three). The engine's own algorithm: the recipe takes
# the pass as it comes (docs/recipes.md, ssao).
EEVEE_AO_PASS_CREASE_LIKE_CYCLES = VERSION >= (5, 0, 0)
