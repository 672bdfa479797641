"""Turn declarative specs (node_groups/spec.py) into Blender node groups, of every tree kind.

``build()`` is idempotent and owns only what it made: a group is ours when it carries the ``urp_spec`` marker
(or, for files from 0.1, our version key under the spec's own name), never because of its name alone, so a
user's tree called "URP Toon Simple" is left alone and ours is built beside it. Our group is rebuilt in place
(same datablock, so materials and modifiers keep using it and values on group nodes survive) when its stored
version is older than the spec's, or when its fingerprint shows it was edited; a group from a newer add-on is
never downgraded.
"""

from __future__ import annotations

import hashlib

import bpy

from .. import compat
from .spec import SOCKET_TYPES, ZONE_TYPES, GroupSpec, Node, Socket, SpecError, Zone, resolve  # noqa: F401

VERSION_KEY = "urp_version"
SPEC_KEY = "urp_spec"
FINGERPRINT_KEY = "urp_fingerprint"

# Grid used by the automatic layout. Heights are estimates: node.dimensions is 0 until a node editor draws.
COLUMN_WIDTH = 240.0
ROW_GAP = 30.0
FRAME_GAP = 80.0
NODE_WIDTH = 180.0

# Zone and node item kinds use Blender's item socket type names.
_ITEM_TYPES = {"BOOL": "BOOLEAN", "COLOR": "RGBA"}


def find_socket(sockets, ref: str, available: bool = True):
    """Find a socket by identifier, then by name; ``Name#2`` picks the second socket of that name.

    Only sockets that exist for the node's current settings count (a Mix node set to Float has no usable colour
    ``A``; a Random Value set to Float one ``Max``): a reference to an unavailable socket raises SpecError, so a
    version whose sockets differ can never build a silently wrong group. ``available=False`` looks at every
    socket (for values that do no harm on a hidden socket)."""
    name, _, nth = ref.partition("#")
    # One pass reading each socket's identifier and name; availability only of those that match.
    named = [(s, identifier) for s in sockets if (identifier := s.identifier) == ref or s.name == name]
    if available:
        named = [(s, identifier) for s, identifier in named if compat.socket_available(s)]
    for s, identifier in named:
        if identifier == ref:
            return s
    matches = [s for s, identifier in named if s.name == name]
    index = int(nth) - 1 if nth else 0
    if index < len(matches):
        return matches[index]
    pool = [s for s in sockets if compat.socket_available(s)] if available else list(sockets)
    hidden = [s for s in sockets if (s.identifier == ref or s.name == name) and s not in pool]
    if hidden:
        raise SpecError(f"socket {ref!r} is unavailable for the node's settings; available: "
                        f"{', '.join(s.name for s in pool)}")
    raise SpecError(f"no socket {ref!r}; choices: {', '.join(sorted({s.name for s in pool}))}")


def interface_sockets(group, in_out: str) -> list:
    return [it for it in group.interface.items_tree if it.item_type == "SOCKET" and it.in_out == in_out]


def socket_identifiers(group, in_out: str = "INPUT") -> dict:
    """Interface socket name -> identifier: modifier inputs are keyed by identifier (``mod["Socket_2"]``)."""
    return {it.name: it.identifier for it in interface_sockets(group, in_out)}


# ------------------------------------------------------------------------------------------------ ownership


def is_ours(group, spec: GroupSpec) -> bool:
    # Linked, or a library override (which keeps no edits to its nodes): the library's, never rebuilt here.
    if group.library is not None or group.override_library is not None or group.bl_idname != spec.tree_type:
        return False
    if group.get(SPEC_KEY) == spec.name:
        return True
    # Add-on 0.1 stored only the version: its groups carry the spec's name exactly.
    return SPEC_KEY not in group and VERSION_KEY in group and group.name == spec.name


def find(spec: GroupSpec):
    """Our group for ``spec`` in the open file, or None. The one under the spec's own name wins."""
    found = [g for g in bpy.data.node_groups if is_ours(g, spec)]
    found.sort(key=lambda g: (g.name != spec.name, g.name))
    return found[0] if found else None


def fingerprint(group) -> str:
    """A hash of what a group is made of: its interface, its nodes and their links (not their positions)."""
    parts = [(it.in_out, it.name, it.socket_type) for it in group.interface.items_tree if it.item_type == "SOCKET"]
    parts += sorted((n.name, n.bl_idname, getattr(getattr(n, "node_tree", None), "name", "")) for n in group.nodes
                    if n.bl_idname != "NodeFrame")
    parts += sorted((lk.from_node.name, lk.from_socket.identifier, lk.to_node.name, lk.to_socket.identifier)
                    for lk in group.links)
    return hashlib.sha1(repr(parts).encode()).hexdigest()[:16]


def status(group, spec: GroupSpec) -> str:
    """'current', 'outdated' (an older add-on made it), 'modified' (edited since it was built) or 'newer'."""
    stored = group.get(VERSION_KEY, 0)
    if stored > spec.version:
        return "newer"
    if stored < spec.version:
        return "outdated"
    if group.get(FINGERPRINT_KEY) != fingerprint(group):
        return "modified"
    return "current"


# ------------------------------------------------------------------------------------------------ interface


def _put(item, attr: str, value):
    """``item.attr = value`` unless it already is (each assignment updates the tree and its users)."""
    current = getattr(item, attr)
    if isinstance(value, (str, int, float)) and isinstance(current, (str, int, float)) and current == value:
        return
    if isinstance(value, (tuple, list)) and hasattr(current, "__len__") and tuple(current) == tuple(value):
        return
    setattr(item, attr, value)


def _sync_interface(group, spec: GroupSpec):
    """Make the interface match the spec, keeping matching sockets so group-node values survive a rebuild."""
    wanted = [("INPUT", s) for s in spec.inputs] + [("OUTPUT", s) for s in spec.outputs]
    keep = []
    for in_out, s in wanted:
        stype = SOCKET_TYPES[s.kind]
        item = next((it for it in interface_sockets(group, in_out)
                     if it.name == s.name and it.socket_type == stype
                     and not any(compat.same_item(it, k) for k in keep)), None)
        if item is None:
            try:
                item = group.interface.new_socket(s.name, in_out=in_out, socket_type=stype)
            except (TypeError, RuntimeError) as exc:
                raise SpecError(f"{spec.name}: socket {s.name!r} of kind {s.kind} is not allowed in a "
                                f"{spec.tree_type}: {exc}") from exc
        keep.append(item)
        _put(item, "description", s.description)
        if s.subtype != "NONE" and getattr(item, "subtype", s.subtype) != s.subtype:
            identifier = item.identifier
            try:
                item.subtype = s.subtype
            except TypeError as exc:
                raise SpecError(f"{spec.name}: socket {s.name!r}: {exc}") from exc
            # 5.3 gives the item a new idname here, and the old Python object goes stale: look it up again.
            item = next(it for it in interface_sockets(group, in_out) if it.identifier == identifier)
            keep[-1] = item
        if s.default is not None and hasattr(item, "default_value") and s.kind != "MENU":
            _put(item, "default_value", s.default)
        if s.min is not None and hasattr(item, "min_value"):
            _put(item, "min_value", s.min)
        if s.max is not None and hasattr(item, "max_value"):
            _put(item, "max_value", s.max)
        if hasattr(item, "hide_value"):
            _put(item, "hide_value", s.hide_value)
    kept = {k.as_pointer() for k in keep}
    for it in list(group.interface.items_tree):
        if it.as_pointer() not in kept:
            group.interface.remove(it)
    # Outputs first, then inputs, each in spec order (Blender's own convention for group interfaces).
    order = [it for (io, _), it in zip(wanted, keep) if io == "OUTPUT"] + [
        it for (io, _), it in zip(wanted, keep) if io == "INPUT"
    ]
    for position, it in enumerate(order):
        group.interface.move(it, position)


# ------------------------------------------------------------------------------------------------ layout


def _depths(spec: GroupSpec) -> dict[str, int]:
    """Column of each node: the longest chain of links leading to it (group input is column 0)."""
    preds: dict[str, set[str]] = {key: set() for key in spec.nodes}
    preds["out"] = set()
    for src, dst in spec.links:
        preds.setdefault(dst.split(":")[0], set()).add(src.split(":")[0])
    for zone in spec.zones:  # the output of a zone sits right of its input even when nothing links them
        preds.setdefault(zone.output, set()).add(zone.input)
    depth: dict[str, int] = {"in": 0}
    visiting: set[str] = set()  # the keys on the current path

    def visit(key):
        if key in depth:
            return depth[key]
        if key in visiting:
            raise SpecError(f"{spec.name}: link cycle through {key!r}")
        visiting.add(key)
        depth[key] = 1 + max((visit(p) for p in preds.get(key, ())), default=0)
        visiting.discard(key)
        return depth[key]

    for key in list(spec.nodes) + ["out"]:
        visit(key)
    return depth


_BUTTONS: dict[str, float] = {}  # node type -> the height of its buttons (ramp, curves, menus)


def estimated_height(node) -> float:
    """A generous height for a node as Blender draws it, from its visible sockets and buttons."""
    buttons = _BUTTONS.get(node.bl_idname)
    if buttons is None:  # the same for every node of a type
        properties = node.bl_rna.properties
        buttons = 120.0 if hasattr(node, "color_ramp") else 0.0
        buttons += 200.0 if hasattr(node, "mapping") else 0.0
        buttons += 30.0 * sum(1 for p in ("operation", "data_type", "blend_type") if p in properties)
        _BUTTONS[node.bl_idname] = buttons
    visible = 0
    for sockets in (node.inputs, node.outputs):  # two reads a side rather than two a socket
        enabled, hidden = [False] * len(sockets), [False] * len(sockets)
        sockets.foreach_get("enabled", enabled)
        sockets.foreach_get("hide", hidden)
        visible += sum(1 for on, hide in zip(enabled, hidden) if on and not hide)
    return 40.0 + 22.0 * visible + buttons


def _layout(group, spec: GroupSpec, made: dict):
    """Place nodes in columns by link depth; each frame takes its own horizontal band, so nothing overlaps."""
    depth = _depths(spec)
    places: dict[int, tuple[float, float]] = {}  # node pointer -> location
    bands = list(spec.frames) + [""]
    y_top = 0.0
    depth["out"] = max(depth.values())
    for band in bands:
        keys = [k for k, n in spec.nodes.items() if n.frame == band]
        if band == "":
            keys = ["in"] + keys + ["out"]
        col_y: dict[int, float] = {}
        lowest = y_top
        for key in keys:
            node = made[key]
            col = depth[key]
            y = col_y.get(col, y_top)
            places[node.as_pointer()] = (col * COLUMN_WIDTH, y)
            node.width = NODE_WIDTH if key not in ("in", "out") else 160.0
            col_y[col] = y - estimated_height(node) - ROW_GAP
            lowest = min(lowest, col_y[col])
        y_top = lowest - FRAME_GAP
    # One write for every location: each node.location = ... runs a whole-tree update, so setting them one by one
    # costs time in proportion to the nodes squared (docs/performance.md).
    nodes = group.nodes
    flat = [0.0] * (2 * len(nodes))
    nodes.foreach_get("location", flat)
    for i, node in enumerate(nodes):
        place = places.get(node.as_pointer())
        if place is not None:
            flat[2 * i], flat[2 * i + 1] = place
    nodes.foreach_set("location", flat)


# ------------------------------------------------------------------------------------------------ building


def variant(nspec: Node) -> Node:
    """The node to build for ``nspec`` in the running Blender: its ``otherwise`` where it requires what this
    version lacks."""
    while nspec.requires and not compat.supports(nspec.requires):
        if nspec.otherwise is None:
            raise SpecError(f"node {nspec.type} needs {nspec.requires!r}, which this Blender lacks")
        nspec = nspec.otherwise
    return nspec


def nested(spec: GroupSpec, memo: dict | None = None) -> list[GroupSpec]:
    """The groups ``spec`` uses in the running Blender, in build order (``memo``: see ``GroupSpec.nested``)."""
    return spec.nested(variant, memo)


def build(spec: GroupSpec, force: bool = False, _built: dict | None = None, _memo: dict | None = None):
    """Return our node group for ``spec``, creating it, or rebuilding it in place when outdated or edited.

    Groups the spec uses as nodes are built first, once per call.
    """
    built = {} if _built is None else _built
    if spec.name in built:
        return built[spec.name]
    memo = {} if _memo is None else _memo  # the nested groups' specs, each made once in this call
    for child in nested(spec, memo):
        build(child, force, built, memo)
    group = find(spec)
    if group is not None and not force and status(group, spec) in ("current", "newer"):
        built[spec.name] = group
        return group
    if group is None:
        group = bpy.data.node_groups.new(spec.name, spec.tree_type)  # Blender appends .001 beside a user's own
    try:
        _fill(group, spec, built, memo)
    except Exception:
        if SPEC_KEY not in group:  # a group that never built: do not leave it in the file
            bpy.data.node_groups.remove(group)
        raise
    group[SPEC_KEY] = spec.name
    group[VERSION_KEY] = spec.version
    group[FINGERPRINT_KEY] = fingerprint(group)
    built[spec.name] = group
    return group


# (node type, setting) -> None when the setting is no writable attribute, else the identifiers of its enum items
# (empty for other kinds, and for a dynamic enum, whose bl_rna lists none): the same for every node of a type.
_SETTINGS: dict[tuple[str, str], frozenset | None] = {}


def _setting(node, key: str) -> frozenset | None:
    cache_key = (node.bl_idname, key)
    if cache_key not in _SETTINGS:
        prop = node.bl_rna.properties.get(key) if "#" not in key else None
        if prop is None or prop.is_readonly:
            _SETTINGS[cache_key] = None
        else:
            _SETTINGS[cache_key] = frozenset(i.identifier for i in prop.enum_items) if prop.type == "ENUM" else \
                frozenset()
    return _SETTINGS[cache_key]


def _set(node, key: str, value, spec_name: str):
    """A setting by attribute, else the input socket of that name (Blender 5.0 moved many settings there; on
    older versions compat names the property that holds a moved one)."""
    items = _setting(node, key)
    if items is not None:
        if items and isinstance(value, str) and value not in items:
            value = compat.enum_value(node, key, value)
        if isinstance(value, (str, int, float)) and getattr(node, key) == value:
            return  # already so (a new node's default): each assignment updates the whole tree
        try:
            setattr(node, key, value)
        except TypeError as exc:
            raise SpecError(f"{spec_name}: node {node.name!r} ({node.bl_idname}): {key}: {exc}") from None
        return
    try:
        moved = compat.moved_setting(node, key.partition("#")[0], value)
    except KeyError:
        moved = None
    if moved == ():
        return
    if moved is not None:
        setattr(node, *moved)
        return
    try:
        try:
            socket = find_socket(node.inputs, key)
        except SpecError:
            socket = find_socket(node.inputs, key, available=False)
        _assign(node, socket, value)
    except SpecError:
        raise SpecError(f"{spec_name}: node {node.name!r} ({node.bl_idname}) has no setting or input {key!r}; "
                        f"inputs: {', '.join(s.name for s in node.inputs)}") from None


# Math and Vector Math inputs, whose declarations hold them to -10000..10000: a value inside that range is stored
# as given, by an assignment or in place.
_IN_PLACE = ("ShaderNodeMath", "ShaderNodeVectorMath")
_IN_PLACE_RANGE = 10000.0


def _assign(node, socket, value):
    """``socket.default_value = value``; on a Math or Vector Math node written in place, without the whole-tree
    update each assignment runs (the links made after it run one), so a group's values cost time in proportion
    to its nodes rather than to their square."""
    current = getattr(socket, "default_value", None)
    if isinstance(value, (int, float)) and isinstance(current, (int, float)) and current == value:
        return  # already so
    if isinstance(value, (tuple, list)) and hasattr(current, "__len__") and len(current) == len(value) and all(
            a == b for a, b in zip(current, value)):
        return
    if node.bl_idname in _IN_PLACE:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if abs(value) <= _IN_PLACE_RANGE and node.bl_idname == "ShaderNodeMath":  # its inputs are all floats
                inputs = node.inputs
                values = [0.0] * len(inputs)
                inputs.foreach_get("default_value", values)
                values[next(i for i, s in enumerate(inputs) if s == socket)] = float(value)
                inputs.foreach_set("default_value", values)
                return
        elif (isinstance(value, (tuple, list)) and socket.type == "VECTOR" and len(value) == 3
              and all(abs(v) <= _IN_PLACE_RANGE for v in value)):
            socket.default_value.foreach_set([float(v) for v in value])
            return
    socket.default_value = value


def _items(node, nspec: Node, spec_name: str):
    typed = next((c for c in ("capture_items", "bake_items") if hasattr(node, c)), None)
    if typed is not None:  # items with a socket type and a name
        items = getattr(node, typed)
        items.clear()
        for kind, name in nspec.items:
            items.new(_ITEM_TYPES.get(kind, kind), name)
    elif hasattr(node, "enum_items"):  # names only
        node.enum_items.clear()
        for _kind, name in nspec.items:
            node.enum_items.new(name)
    elif hasattr(node, "index_switch_items"):  # one unnamed entry each
        node.index_switch_items.clear()
        for _ in nspec.items:
            node.index_switch_items.new()
    else:
        raise SpecError(f"{spec_name}: node {node.name!r} ({node.bl_idname}) takes no items")


def _ramp(node, nspec: Node, spec_name: str):
    ramp = getattr(node, "color_ramp", None)
    if ramp is None:
        raise SpecError(f"{spec_name}: node {node.name!r} has no colour ramp")
    if nspec.ramp_interpolation:
        ramp.interpolation = nspec.ramp_interpolation
    if not nspec.ramp:
        return
    elements = ramp.elements
    while len(elements) > len(nspec.ramp):
        elements.remove(elements[-1])
    while len(elements) < len(nspec.ramp):
        elements.new(1.0)
    # Positions are set from the right so elements never swap order while they move.
    for element, (position, color) in sorted(zip(elements, nspec.ramp), key=lambda t: -t[1][0]):
        element.position = position
    for element, (position, color) in zip(sorted(elements, key=lambda e: e.position), sorted(nspec.ramp)):
        element.color = color if len(color) == 4 else (*color, 1.0)


def _curves(node, nspec: Node, spec_name: str):
    mapping = getattr(node, "mapping", None)
    if mapping is None or len(mapping.curves) < len(nspec.curves):
        raise SpecError(f"{spec_name}: node {node.name!r} has no curve mapping for {len(nspec.curves)} curve(s)")
    for curve, points in zip(mapping.curves, nspec.curves):
        if len(points) < 2:
            raise SpecError(f"{spec_name}: node {node.name!r}: a curve needs at least two points")
        while len(curve.points) > 2:
            curve.points.remove(curve.points[-1])
        while len(curve.points) < len(points):
            curve.points.new(0.5, 0.5)
        for point, (x, y) in zip(curve.points, sorted(points)):
            point.location = (x, y)
    mapping.update()


def _zone(group, zone: Zone, made: dict, spec: GroupSpec):
    in_type, out_type, collection = ZONE_TYPES[zone.kind]
    zin, zout = made.get(zone.input), made.get(zone.output)
    if zin is None or zout is None or (zin.bl_idname, zout.bl_idname) != (in_type, out_type):
        raise SpecError(f"{spec.name}: a {zone.kind} zone needs nodes {zone.input!r} ({in_type}) and "
                        f"{zone.output!r} ({out_type})")
    zin.pair_with_output(zout)
    items = getattr(zout, collection)
    for kind, name in zone.items:
        try:
            items.new(_ITEM_TYPES.get(kind, kind), name)
        except (TypeError, RuntimeError) as exc:
            raise SpecError(f"{spec.name}: zone item {name!r} of kind {kind}: {exc}") from exc
    if zone.iterations is not None:
        zin.inputs["Iterations"].default_value = zone.iterations


def _fill(group, spec: GroupSpec, built: dict, memo: dict | None = None):
    group.description = spec.description
    if spec.tree_type == "GeometryNodeTree":
        group.is_modifier = spec.modifier
    # Drivers on internal nodes point at nodes about to be removed.
    if group.animation_data:
        for fc in list(group.animation_data.drivers):
            group.animation_data.drivers.remove(fc)
    group.nodes.clear()
    _sync_interface(group, spec)

    # Order: frames, nodes with their settings and items, zones and their items, then links, layout, parents.
    frames = {}
    for key, label in spec.frames.items():
        fr = group.nodes.new("NodeFrame")
        fr.name = f"Frame {key}"
        fr.label = label
        fr.label_size = 20
        frames[key] = fr
    made = {"in": group.nodes.new("NodeGroupInput"), "out": group.nodes.new("NodeGroupOutput")}
    chosen = {key: variant(nspec) for key, nspec in spec.nodes.items()}
    zoned = [key for key in chosen if any(key in (z.input, z.output) for z in spec.zones)]
    for key, nspec in chosen.items():
        try:
            node = group.nodes.new(nspec.type)
        except RuntimeError as exc:
            raise SpecError(f"{spec.name}: node {key!r}: {exc}") from exc
        node.name = key
        if nspec.label:
            node.label = nspec.label
        if nspec.group is not None:
            child = built[resolve(nspec.group, memo).name]
            node.node_tree = child
            if node.node_tree != child:  # Blender ignores a wrong tree type or a cycle without an error
                raise SpecError(f"{spec.name}: node {key!r} ({nspec.type}) cannot hold the group {child.name!r}")
        if nspec.items:
            _items(node, nspec, spec.name)
        if nspec.ramp or nspec.ramp_interpolation:
            _ramp(node, nspec, spec.name)
        if nspec.curves:
            _curves(node, nspec, spec.name)
        for attr, value in nspec.props.items():
            _set(node, attr, value, spec.name)
        if key not in zoned:  # while the tree is small: each value set updates the whole tree
            for ref, value in nspec.inputs.items():
                _set(node, ref, value, spec.name)
        made[key] = node
    for zone in spec.zones:
        _zone(group, zone, made, spec)
    for key in zoned:  # a zone's input defaults after its items, which make their sockets
        for ref, value in chosen[key].inputs.items():
            _set(made[key], ref, value, spec.name)
    for src, dst in spec.links:
        skey, _, sref = src.partition(":")
        dkey, _, dref = dst.partition(":")
        if skey not in made or dkey not in made:
            raise SpecError(f"{spec.name}: link {src} -> {dst} names an unknown node")
        try:
            group.links.new(find_socket(made[skey].outputs, sref), find_socket(made[dkey].inputs, dref))
        except SpecError as exc:
            raise SpecError(f"{spec.name}: link {src} -> {dst}: {exc}") from None
    _layout(group, spec, made)
    for key, nspec in chosen.items():
        if nspec.hide_unused:
            for s in list(made[key].inputs) + list(made[key].outputs):
                if not s.is_linked:
                    s.hide = True
        if nspec.frame:
            if nspec.frame not in frames:
                raise SpecError(f"{spec.name}: node {key!r} names an unknown frame {nspec.frame!r}")
            made[key].parent = frames[nspec.frame]


def build_all(specs):
    built: dict = {}
    memo: dict = {}
    return [build(s, _built=built, _memo=memo) for s in specs]
