"""The add-on's names taken by the user first: for every recipe in the registry, a file in which the user already
has a thing of every name the add-on gives what it makes keeps each of those things as it was through Apply and
Clear, and the recipe uses none of them.

The names come from the add-on itself. Each recipe is applied once to the plain scene below, and everything new
after it is collected: the new datablocks of every ``bpy.data`` collection (with their types), the scene's new
view layers and compositor effects, the compositor tree's new nodes (names, labels) and the new modifiers. The
union over all recipes is what the user holds in each test: unmarked look-alikes of the same kinds (a geometry
nodes group where ours is one, a light-probe object where ours is one), each with a custom property of the
user's own; a look-alike modifier of every name on the object the recipe goes on and on the look-alike objects;
a look-alike view layer of every name, in use; and a collection named like the scene's own collection, which is
no datablock (a collection found by that name is the user's: a stencil lens's home was, once). The add-on finds
what it made by its markers (``addon/ownership.py``), never by name, so its apply makes its things beside the
user's (Blender numbers the new names), uses none of them, finds its own again when applied a second time, and
its Clear removes only its own.

Each recipe is applied twice, then cleared where it has a Clear, in two rounds: with no compositor of the user's
(the add-on makes its tree beside the user's unassigned trees of the same name, which hold the look-alike nodes),
and with the user's own compositor tree holding the look-alike nodes in a chain to its output (the add-on's chain
goes in front of the output and comes out again on Clear). What is compared: every look-alike datablock's full
fingerprint (tests/fingerprint.py: its settings, node trees, modifiers, custom properties, users), each view
layer's settings (the passes the recipe declares aside: it turns them on by design), the user's compositor nodes
and links, the target's look-alike modifiers and the compositor effects. After each Apply, nothing the recipe
made or set may point at a look-alike. No rendering: a pure data test. A new recipe, or a new name, is swept with
no edit here; ``pytest -s`` prints what was tried.
"""

from __future__ import annotations

import time
from importlib import import_module

import bpy
import pytest

import fingerprint
import helpers
import hostile_cases as H
from conftest import RECIPE_IDS, source_package

GROUND_KEY = import_module(f"{source_package().__name__}.addon.recipes.water").GROUND_KEY

compat = helpers.compat

USER_KEY, USER_VALUE = "user_note", "the user's own"  # on every look-alike: a custom property of the user's
# bpy.data collections not swept: the UI's (Blender changes them on its own), the libraries (nothing made there),
# and 5.x's all_ids (every ID again).
UNSWEPT = {"screens", "window_managers", "workspaces", "libraries", "all_ids"}
# The data collection of each object type a look-alike object is made with (None: an empty).
OBJECT_DATA = {"MESH": "meshes", "CURVE": "curves", "FONT": "curves", "SURFACE": "curves", "LIGHT": "lights",
               "CAMERA": "cameras", "LIGHT_PROBE": "lightprobes", "POINTCLOUD": "pointclouds", "VOLUME": "volumes",
               "CURVES": "hair_curves", "EMPTY": None}
OUTPUTS = ("NodeGroupOutput", "CompositorNodeComposite")  # a compositor tree's output: every tree has its own
USER_TREE = "My Compositing"  # the user's compositor tree in the second round
ROUNDS = ("no compositor of the user's", "the user's compositor")
TALLY: dict = {}  # recipe id -> (names the recipe gives, look-alikes tried, seconds)
SUMMARY: list = []  # what the names fixture found, in a line


def _data_collections() -> list[str]:
    return [p.identifier for p in bpy.data.bl_rna.properties
            if p.type == "COLLECTION" and p.identifier not in UNSWEPT]


def _effects(scene):
    return scene.compositor_effects if compat.COMPOSITOR_EFFECTS else ()


# ------------------------------------------------------------------------------------------------ the scene


def _plain_scene():
    """An empty file with the scene the recipes apply to (hostile_cases.SCENE, as tests/test_hostile.py builds it),
    each mesh with a material (a decal receiver). Returns (scene, Ball)."""
    scene, ball = helpers.hostile_scene(H.COLLECTION, materials=True)
    assert {o.name: o.type for o in bpy.data.objects} == H.SCENE
    return scene, ball


# ------------------------------------------------------------------------------------------------ the names


class Names:
    """What the add-on names, from applying recipes to the plain scene (first seen wins for a name's kind)."""

    def __init__(self):
        self.ids: dict = {}  # (bpy.data collection, name) -> kind (object type, tree type, light type...)
        self.layers: set = set()  # view layer names
        self.nodes: dict = {}  # compositor node name -> (bl_idname, label, node_tree name, image name, layer)
        self.modifiers: dict = {}  # (owner: "" for an object that was there, else the new object's name, name)
        #                            -> (type, node group name)
        self.effects: set = set()  # 5.3's compositor effects
        self.trees: set = set()  # compositor trees the add-on made (datablocks on 5.x)
        self.values: dict = {}  # recipe id -> the values it applies with
        self.own: dict = {}  # recipe id -> how many names it gives

    def summary(self) -> str:
        kinds: dict = {}
        for attr, _name in self.ids:
            kinds[attr] = kinds.get(attr, 0) + 1
        return (", ".join(f"{n} {attr}" for attr, n in sorted(kinds.items())) + f"; {len(self.layers)} view layers, "
                f"{len(self.nodes)} compositor nodes, {len(self.modifiers)} modifiers, {len(self.effects)} effects")


def _kind(attr, block) -> str:
    if attr == "objects":
        return block.type
    if attr == "node_groups":
        return block.bl_idname
    if attr in ("lights", "lightprobes", "textures"):
        return block.type
    if attr == "curves":
        return "FONT" if isinstance(block, bpy.types.TextCurve) else (
            "SURFACE" if isinstance(block, bpy.types.SurfaceCurve) else "CURVE")
    return ""


def _state(scene) -> dict:
    tree = compat.compositor_tree(scene)
    return {
        "ids": {attr: {b.as_pointer() for b in getattr(bpy.data, attr)} for attr in _data_collections()},
        "layers": {layer.as_pointer() for layer in scene.view_layers},
        "nodes": {n.as_pointer() for n in tree.nodes} if tree is not None else set(),
        "modifiers": {(ob.as_pointer(), m.name) for ob in bpy.data.objects for m in ob.modifiers},
        "effects": {e.name for e in _effects(scene)},
    }


def _collect(names: Names, before: dict, scene) -> int:
    """Add what is new since ``before`` to ``names``; returns how many names that was."""
    found = 0
    for attr in _data_collections():
        for block in getattr(bpy.data, attr):
            if block.as_pointer() not in before["ids"][attr]:
                names.ids.setdefault((attr, block.name), _kind(attr, block))
                found += 1
    for layer in scene.view_layers:
        if layer.as_pointer() not in before["layers"]:
            names.layers.add(layer.name)
            found += 1
    tree = compat.compositor_tree(scene)
    if tree is not None:
        if not tree.is_embedded_data and tree.as_pointer() not in before["ids"]["node_groups"]:
            names.trees.add(tree.name)
        for node in tree.nodes:
            if node.as_pointer() not in before["nodes"]:
                group, image = getattr(node, "node_tree", None), getattr(node, "image", None)
                names.nodes.setdefault(node.name, (node.bl_idname, node.label, group.name if group else "",
                                                   image.name if image else "", getattr(node, "layer", "")))
                found += 1
    for ob in bpy.data.objects:
        for mod in ob.modifiers:
            if (ob.as_pointer(), mod.name) not in before["modifiers"]:
                owner = "" if ob.as_pointer() in before["ids"]["objects"] else ob.name
                group = getattr(mod, "node_group", None)
                names.modifiers.setdefault((owner, mod.name), (mod.type, group.name if group else ""))
                found += 1
    for effect in _effects(scene):
        if effect.name not in before["effects"]:
            names.effects.add(effect.name)
            found += 1
    return found


@pytest.fixture(scope="module")
def names(urp, registry, applying):
    """Every name the recipes give, each recipe applied once to the plain scene: with its defaults, or where those
    do not apply (a lens to pick), with the hostile tests' base values (the scene's objects and collection)."""
    found = Names()
    # The scene's own collection is no datablock: a collection looked up by its name ("Scene Collection", a stencil
    # lens's home) is one of the user's, so the user has one.
    found.ids["collections", bpy.context.scene.collection.name] = ""
    for rid in RECIPE_IDS:
        recipe = registry.get(rid)
        errors = []
        for values in ({}, H.base_values(recipe)):
            scene, ball = _plain_scene()
            before = _state(scene)
            try:
                applying.apply_recipe(recipe, scene, [ball], recipe.resolve(values))
            except registry.RecipeError as exc:
                errors.append(str(exc))
                continue
            found.values[rid] = values
            found.own[rid] = _collect(found, before, scene)
            break
        else:
            pytest.fail(f"{rid} applies to the plain scene with neither its defaults nor the base values: {errors}")
    bpy.ops.wm.read_homefile(use_empty=True)
    SUMMARY[:] = [found.summary()]
    return found


# ------------------------------------------------------------------------------------------------ look-alikes


def _furnish(group):
    """A user's node group: a frame, a reroute, and an input passed through to its output (Geometry for geometry
    nodes, so a modifier running it keeps the mesh; Image otherwise, so a compositor node of it can be chained)."""
    frame = group.nodes.new("NodeFrame")
    frame.label = USER_VALUE
    group.nodes.new("NodeReroute").location = (0, -200)
    socket = "NodeSocketGeometry" if group.bl_idname == "GeometryNodeTree" else "NodeSocketColor"
    name = "Geometry" if group.bl_idname == "GeometryNodeTree" else "Image"
    group.interface.new_socket(name, in_out="INPUT", socket_type=socket)
    group.interface.new_socket(name, in_out="OUTPUT", socket_type=socket)
    if group.bl_idname == "GeometryNodeTree":
        group.is_modifier = True
    start, end = group.nodes.new("NodeGroupInput"), group.nodes.new("NodeGroupOutput")
    end.location = (400, 0)
    group.links.new(start.outputs[0], end.inputs[0])


def _new_block(attr, name, kind):
    data = getattr(bpy.data, attr)
    if attr == "materials":
        block = compat.new_material(name)
    elif attr == "worlds":
        block = compat.new_world(name)
    elif attr == "images":
        block = data.new(name, 4, 4)
    elif attr == "meshes":
        block = data.new(name)
        block.from_pydata([(0, 0, 0), (0.5, 0, 0), (0, 0.5, 0)], [], [(0, 1, 2)])
    elif attr == "node_groups":
        block = data.new(name, kind)
        _furnish(block)
    elif kind:
        block = data.new(name, kind)
    else:
        block = data.new(name)
        if attr == "collections":  # in the scene, as the user's collections are
            bpy.context.scene.collection.children.link(block)
    assert block.name == name, f"a user's {attr} {name!r} came out as {block.name!r}"
    block[USER_KEY] = USER_VALUE
    return block


class LookAlikes:
    """The user's things named like the add-on's, in the open file."""

    def __init__(self, scene, target, names: Names, own_tree: bool):
        self.scene, self.target = scene, target
        self.tree, self.nodes = None, 0  # the user's compositor tree (own_tree), how many look-alike nodes
        self.blocks: dict = {}  # (bpy.data collection, name) -> pointer
        self.layers = sorted(names.layers)
        self.modifiers = sorted({name for _owner, name in names.modifiers})  # on the target
        for (attr, name), kind in sorted(names.ids.items()):
            if attr != "objects":
                self._add(attr, name, _new_block(attr, name, kind))
        for i, ((attr, name), kind) in enumerate(sorted(k for k in names.ids.items() if k[0][0] == "objects")):
            self._object(name, kind, i)
        for layer in self.layers:
            made = scene.view_layers.new(layer)
            assert made.name == layer
            made.use, made.samples = True, 3
            made[USER_KEY] = USER_VALUE
        for name in self.modifiers:
            self._modifier(target, name, names)
        for (owner, name), _kind in names.modifiers.items():
            if owner and bpy.data.objects.get(owner) is not None:
                self._modifier(bpy.data.objects[owner], name, names)
        for tree_name in names.trees:  # the user's unassigned trees named like the add-on's compositor tree
            tree = bpy.data.node_groups.get(tree_name)
            if tree is not None and tree.bl_idname == "CompositorNodeTree":
                self._compositor_nodes(tree, names)
        if own_tree:
            self.tree = compat.new_compositor_tree(scene, USER_TREE)
            self._compositor_nodes(self.tree, names)
            for effect, name in zip(_effects(scene), sorted(names.effects)):
                effect.name = name
        scene.frame_set(scene.frame_current)  # evaluated, as the apply will (bounds, modifiers' results)

    def _add(self, attr, name, block):
        self.blocks[attr, name] = block.as_pointer()

    def _object(self, name, kind, i):
        attr = OBJECT_DATA.get(kind, "")
        if attr == "":
            pytest.fail(f"no way to make a user's object of type {kind} ({name!r}): add it to OBJECT_DATA")
        data = None
        if attr is not None:  # the user's datablock of the object's name where there is one, else a new one
            data = getattr(bpy.data, attr).get(name) if (attr, name) in self.blocks else None
            if data is None:
                data_kind = {"lights": "POINT", "lightprobes": "VOLUME", "curves": kind}.get(attr, "")
                data = _new_block(attr, name, data_kind)
                self._add(attr, name, data)
        ob = bpy.data.objects.new(name, data)
        assert ob.name == name
        ob[USER_KEY] = USER_VALUE
        # In a block behind the ball, out of every decal's box: in the scene, where the add-on looks for its own.
        ob.location = (-10 + 2 * (i % 11), 8 + 2 * (i // 11), 0)
        self.scene.collection.objects.link(ob)
        self._add("objects", name, ob)

    def _modifier(self, ob, name, names):
        """A user's geometry-nodes modifier ``name`` on ``ob``, running the user's group named like the group the
        add-on's modifier of that name runs (a pass-through), or a group of the user's own."""
        group_name = next((g for (_o, n), (_t, g) in names.modifiers.items() if n == name and g), "")
        group = bpy.data.node_groups.get(group_name)
        if group is None or group.get(USER_KEY) != USER_VALUE or group.bl_idname != "GeometryNodeTree":
            group = bpy.data.node_groups.get("My Pass-Through") or _new_block("node_groups", "My Pass-Through",
                                                                                "GeometryNodeTree")
        mod = ob.modifiers.new(name, "NODES")
        assert mod.name == name
        mod.node_group = group

    def _compositor_nodes(self, tree, names):
        """Render Layers into the output through nodes named and labelled like the add-on's compositor nodes, each
        showing the user's things of the names the add-on's show."""
        layers = next((n for n in tree.nodes if n.bl_idname == "CompositorNodeRLayers"), None)
        if layers is None:
            layers = tree.nodes.new("CompositorNodeRLayers")
            layers.scene = self.scene
        out = compat.compositor_output(tree)
        chain = []
        for name, (idname, label, group, image, layer) in sorted(names.nodes.items()):
            if idname in OUTPUTS or name in tree.nodes:
                continue
            node = tree.nodes.new(idname)
            node.name, node.label = name, label
            node[USER_KEY] = USER_VALUE
            self.nodes += 1
            node.location = (-600 + 40 * len(chain), -300 - 80 * len(tree.nodes))
            if group and bpy.data.node_groups.get(group) is not None and group not in names.trees:
                node.node_tree = bpy.data.node_groups[group]
            if image and bpy.data.images.get(image) is not None:
                node.image = bpy.data.images[image]
            if layer and idname == "CompositorNodeRLayers" and layer in self.scene.view_layers:
                node.scene, node.layer = self.scene, layer
            if idname == "CompositorNodeGroup" and node.node_tree is not None and node.inputs and node.outputs:
                chain.append(node)
        previous = layers.outputs["Image"]
        for node in chain:
            tree.links.new(previous, node.inputs[0])
            previous = node.outputs[0]
        tree.links.new(previous, out.inputs[0])

    def count(self) -> int:
        """How many of the user's things are named like the add-on's (datablocks, view layers, modifiers on the
        target and on look-alike objects, compositor nodes, effects)."""
        on_objects = sum(len(ob.modifiers) for ob in bpy.data.objects if ob.get(USER_KEY) == USER_VALUE)
        return (len(self.blocks) + len(self.layers) + len(self.modifiers) + on_objects + self.nodes
                + len(_effects(self.scene)))

    def pointers(self) -> set:
        return set(self.blocks.values())


# ------------------------------------------------------------------------------------------------ fingerprints


def _plain(value) -> str:
    """A value as text to compare: a datablock by its name, an array as a tuple."""
    if isinstance(value, bpy.types.ID):
        return repr(value.name)
    return repr(value if isinstance(value, str) else fingerprint._plain(value))


def _custom(struct) -> dict:
    """The struct's custom properties (not the storage of registered ones), as text."""
    try:
        return {key: _plain(struct[key]) for key in struct.keys() if key not in struct.bl_rna.properties}
    except TypeError:  # a struct without ID properties (5.2+: modifiers)
        return {}


def _settings(struct, skip=()) -> dict:
    """The plain settings of an RNA struct (numbers, flags, enums, text), pointers to datablocks by name."""
    out = {}
    for prop in struct.bl_rna.properties:
        ident = prop.identifier
        if ident in skip or ident in fingerprint.SKIP:
            continue
        if prop.type in ("BOOLEAN", "INT", "FLOAT", "STRING", "ENUM"):
            out[ident] = _plain(getattr(struct, ident))
        elif prop.type == "POINTER":
            value = getattr(struct, ident)
            if value is None or isinstance(value, bpy.types.ID):
                out[ident] = _plain(value) if value is not None else "None"
    return out


def _layer_collections(layer, users: set) -> dict:
    out, stack = {}, [(layer.layer_collection, "")]
    while stack:
        lc, path = stack.pop()
        for child in lc.children:
            if child.collection.as_pointer() in users:  # collections the add-on made come and go
                where = f"{path}/{child.name}"
                out[where] = (child.exclude, child.holdout, child.indirect_only, child.hide_viewport)
                stack.append((child, where))
    return out


def _view_layers(scene, passes, users: set) -> dict:
    """Each view layer's settings, custom properties and collection flags, but the passes the recipe turns on by
    design (``passes``, its Hooks' passes) and the add-on's collections' flags."""
    return {layer.name: (_settings(layer, skip=passes), _custom(layer), _layer_collections(layer, users))
            for layer in scene.view_layers}


def _nodes(tree) -> dict:
    out = {}
    for node in tree.nodes:
        inputs = {s.identifier: _plain(s.default_value) for s in node.inputs if hasattr(s, "default_value")}
        skip = ("select", "dimensions", "is_active_output", "show_preview")
        if node.bl_idname in ("CompositorNodeImage", "CompositorNodeCryptomatteV2") and node.image is None:
            skip += ("layer", "view")  # an image's layers and views: none to read without an image
        out[node.name] = (_settings(node, skip=skip), _custom(node), inputs)
    return out


def _links(tree) -> list:
    return sorted((lk.from_node.name, lk.from_socket.identifier, lk.to_node.name, lk.to_socket.identifier,
                   lk.is_muted) for lk in tree.links)


def _modifiers(ob, names) -> dict:
    """The object's modifiers of these names: their settings and inputs, and their place among them."""
    out = {}
    for index, mod in enumerate(m for m in ob.modifiers if m.name in names):
        inputs = compat.modifier_inputs(mod) if mod.type == "NODES" else {}
        out[mod.name] = (index, _settings(mod, skip=("is_active", "show_expanded")), _custom(mod),
                         {k: _plain(v) for k, v in inputs.items()})
    return out


class Print:
    """What the user's things are now: the look-alike datablocks' full fingerprints (tests/fingerprint.py), the
    view layers, the user's compositor tree (nodes, links), the target's look-alike modifiers, the effects."""

    def __init__(self, look: LookAlikes, passes, users: set):
        scene = look.scene
        prefixes = tuple(f"{attr}[{name!r}]" for attr, name in look.blocks)
        # A Render Layers node's outputs are the view layer's passes, which the recipe turns on by design.
        passes_out = tuple(f"node_groups[{tree.name!r}].nodes[{node.name!r}].outputs"
                           for attr, name in look.blocks if attr == "node_groups"
                           for tree in [bpy.data.node_groups.get(name)] if tree is not None
                           for node in tree.nodes if node.bl_idname == "CompositorNodeRLayers")
        # The water's ground (addon/impl/water.py: every other mesh that renders, gathered into a collection linked to
        # no scene) holds the user's meshes by design, whatever their names: counted out of their users here.
        held = [(coll, ob) for coll in bpy.data.collections if coll.get(GROUND_KEY) is not None for ob in coll.objects]
        for coll, ob in held:
            coll.objects.unlink(ob)
        try:
            taken = fingerprint.take()
        finally:
            for coll, ob in held:
                coll.objects.link(ob)
        self.blocks = fingerprint.Fingerprint()  # the look-alikes' part of it, with the names of its values
        self.blocks.update((k, v) for k, v in taken.items()
                           if any(k == p or k.startswith((p + ".", p + "[")) for p in prefixes)
                           and not k.startswith(passes_out))
        self.blocks.fields = taken.fields
        self.names = {}  # (bpy.data collection, name) -> the pointer of the datablock of that name now, or None
        for attr, name in look.blocks:
            block = getattr(bpy.data, attr).get(name)
            self.names[attr, name] = block.as_pointer() if block is not None else None
        self.layers = _view_layers(scene, passes, users)
        tree = look.tree
        self.nodes = _nodes(tree) if tree is not None else {}
        self.links = _links(tree) if tree is not None else []
        self.modifiers = _modifiers(look.target, look.modifiers)
        self.effects = {e.name: _settings(e) for e in _effects(scene)}


def _flat(value, path: str, out: dict) -> dict:
    """Nested dicts and tuples as {path: value}, so a difference names the one setting that differs."""
    if isinstance(value, dict):
        for key, item in value.items():
            _flat(item, f"{path}.{key}", out)
    elif isinstance(value, tuple) and any(isinstance(item, dict) for item in value):
        for index, item in enumerate(value):
            _flat(item, f"{path}[{index}]", out)
    else:
        out[path] = value
    return out


def _diff(a: dict, b: dict, what: str, limit=12) -> list[str]:
    """What differs between ``a`` and ``b`` ({thing's name: its settings}), a line each."""
    lines = []
    for key in sorted(set(a) | set(b), key=str):
        if key not in a or key not in b:
            lines.append(f"{what} {key!r} " + ("is gone" if key in a else "is new"))
        elif a[key] != b[key]:
            old, new = _flat(a[key], "", {}), _flat(b[key], "", {})
            lines += [f"{what} {key!r}{path}: {old.get(path, '<absent>')} -> {new.get(path, '<absent>')}"
                      for path in sorted(set(old) | set(new)) if old.get(path) != new.get(path)]
    return lines[:limit] + ([f"... and {len(lines) - limit} more"] if len(lines) > limit else [])


def _changes(before: Print, after: Print, applied: bool) -> list[str]:
    """What changed of the user's things. ``applied``: compared right after an Apply, when the add-on's chain runs
    through the user's compositor (links) and its view layers add selection states to the objects."""
    lines = []
    moved = [f"{attr} {name!r} " + ("is gone (deleted or renamed)" if after.names[attr, name] is None else
                                    "is another datablock now (the user's was replaced)")
             for (attr, name), pointer in before.names.items() if after.names[attr, name] != pointer]
    lines += moved
    blocks = after.blocks
    if applied:  # an object's selection in a view layer the add-on added
        blocks = fingerprint.Fingerprint()
        blocks.update((k, v) for k, v in after.blocks.items() if k in before.blocks or ".select[" not in k)
        blocks.fields = after.blocks.fields
    lines += fingerprint.diff(before.blocks, blocks, limit=12).splitlines()
    lines += _diff(before.layers, {k: v for k, v in after.layers.items() if k in before.layers}, "view layer")
    nodes = after.nodes if not applied else {k: v for k, v in after.nodes.items() if k in before.nodes}
    lines += _diff(before.nodes, nodes, "the user's compositor node")
    if not applied:
        lines += _diff(dict.fromkeys(before.links, "linked"), dict.fromkeys(after.links, "linked"),
                       "the user's compositor link")
    lines += _diff(before.modifiers, after.modifiers, "the target's modifier")
    lines += _diff(before.effects, {k: v for k, v in after.effects.items() if k in before.effects},
                   "compositor effect")
    return lines


# ------------------------------------------------------------------------------------------------ references


def _tree_references(tree, nodes=None):
    for node in tree.nodes:
        if nodes is not None and node.as_pointer() in nodes:
            continue
        for attr in ("node_tree", "image", "object"):
            value = getattr(node, attr, None)
            if isinstance(value, bpy.types.ID):
                yield f"its node {node.name!r}.{attr}", value


def _object_references(ob, old_modifiers=()):
    """What ``ob`` points at (its modifiers but those named in ``old_modifiers``: the user's own)."""
    if ob.data is not None:
        yield "its data", ob.data
    for i, slot in enumerate(ob.material_slots):
        if slot.material is not None:
            yield f"its material slot {i}", slot.material
    for mod in [m for m in ob.modifiers if m.name not in old_modifiers]:
        group = getattr(mod, "node_group", None)
        if group is not None:
            yield f"its modifier {mod.name!r}", group
            for identifier, (value, _attribute) in compat.modifier_inputs(mod).items():
                if isinstance(value, bpy.types.ID):
                    yield f"its modifier {mod.name!r} input {identifier}", value


def _references(block):
    """(where, datablock) for each datablock ``block`` points at (its data, materials, modifiers' groups and
    inputs, its node tree's groups, images and objects)."""
    if isinstance(block, bpy.types.Object):
        yield from _object_references(block)
    tree = block if isinstance(block, bpy.types.NodeTree) else getattr(block, "node_tree", None)
    if isinstance(tree, bpy.types.NodeTree):
        yield from _tree_references(tree)
    if isinstance(block, bpy.types.Mesh):
        for i, mat in enumerate(block.materials):
            if mat is not None:
                yield f"its material {i}", mat


def _uses_of(lookalikes: set, before: dict, scene, target) -> list[str]:
    """What the recipe made (or set on the target, the scene) that points at one of the user's look-alikes."""
    found = []

    def check(what, refs):
        for where, value in refs:
            if value.as_pointer() in lookalikes:
                found.append(f"{what}: {where} is the user's {type(value).__name__} {value.name!r}")

    for attr in _data_collections():
        for block in getattr(bpy.data, attr):
            if block.as_pointer() not in before["ids"][attr]:
                check(f"the new {attr} {block.name!r}", _references(block))
    old = {name for pointer, name in before["modifiers"] if pointer == target.as_pointer()}
    check(f"the target {target.name!r}", _object_references(target, old))
    tree = compat.compositor_tree(scene)
    if tree is not None:
        check("the scene", [("its compositor tree", tree)] if not tree.is_embedded_data else [])
        check("the compositor", _tree_references(tree, nodes=before["nodes"]))  # its new nodes
    for layer in scene.view_layers:
        if layer.as_pointer() not in before["layers"] and layer.material_override is not None:
            check(f"the new view layer {layer.name!r}", [("its material override", layer.material_override)])
    check("the scene", [(k, v) for k, v in (("its world", scene.world), ("its camera", scene.camera)) if v])
    return found


# ------------------------------------------------------------------------------------------------ the test


@pytest.fixture(scope="module", autouse=True)
def _table():
    yield
    if TALLY:
        lines = ["", f"names the recipes give: {SUMMARY[0]}" if SUMMARY else ""]
        lines += [f"{'marker sweep':<20}{'own names':>10}{'look-alikes':>13}{'seconds':>9}"]
        lines += [f"{rid:<20}{own:>10}{tried:>13}{seconds:>9.2f}" for rid, (own, tried, seconds) in TALLY.items()]
        print("\n".join(lines))


@pytest.mark.parametrize("recipe_id", RECIPE_IDS)
def test_applying_and_clearing_keeps_every_same_named_thing_of_the_users(urp, registry, applying, names,
                                                                        recipe_id):
    recipe = registry.get(recipe_id)
    clear = recipe.hook("clear")
    passes = set(recipe.hooks.passes)
    start, tried, problems = time.perf_counter(), 0, []
    for own_tree in (False, True):
        scene, target = _plain_scene()
        look = LookAlikes(scene, target, names, own_tree)
        tried = max(tried, look.count())
        users = {c.as_pointer() for c in bpy.data.collections}
        before = Print(look, passes, users)
        state = _state(scene)
        round_name = ROUNDS[own_tree]
        # Applying again finds what the first apply made (by its markers) among the user's things of its names.
        for step in ("Apply", "Apply again"):
            applying.apply_recipe(recipe, scene, [target], recipe.resolve(names.values[recipe_id]))
            problems += [f"{round_name}, after {step}: {line}"
                         for line in _changes(before, Print(look, passes, users), applied=True)]
            problems += [f"{round_name}, after {step}: {line}"
                         for line in _uses_of(look.pointers(), state, scene, target)]
        if clear is not None:
            assert bpy.ops.urp.clear(recipe=recipe_id) == {"FINISHED"}
            problems += [f"{round_name}, after Clear: {line}"
                         for line in _changes(before, Print(look, passes, users), applied=False)]
    bpy.ops.wm.read_homefile(use_empty=True)
    TALLY[recipe_id] = (names.own[recipe_id], tried, time.perf_counter() - start)
    assert not problems, f"{recipe_id} changed or used the user's things of its names:\n" + "\n".join(problems)
