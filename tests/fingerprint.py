"""A fingerprint of the open file's datablocks, to prove that a refused input changed nothing.

``take()`` returns a flat dict, ``"objects['Ball'].modifiers['X'].show_viewport" -> repr(value)``: every
``bpy.data`` collection's names and count, and for every datablock a content signature read generically through
RNA (its settings, the datablocks it points to by name, its custom properties, and the nested structs that
hold what the add-on changes: node trees with their nodes, sockets and links, node-group interfaces,
modifiers with their inputs, material slots, the scene's render, engine and colour settings, view layers with
their passes and AOVs, the compositor, the sidebar settings ``scene.urp``) and, for geometry, counts and a
position sum. ``diff(a, b)`` names what differs. Values are compared as their reprs, so a NaN equals itself.

Generic on purpose: a new recipe that changes a setting the add-on never touched before is still seen, with
no edit here. Left out, each for a reason: the UI datablocks (screens, workspaces, the window manager: the add-on
never writes them, and Blender changes them on its own), per-session values (``session_uid``, runtime tags,
``is_dirty``), and the tool settings (editing tools, not scene data).
"""

from __future__ import annotations

import ast
import operator

import bpy

# bpy.data collections compared by name and count only.
UI_COLLECTIONS = {"screens", "workspaces", "window_managers"}
UI_TYPES = (bpy.types.Screen, bpy.types.WorkSpace, bpy.types.WindowManager)
# Properties that change without the file's data changing (per session, per redraw, on loading: a layer
# collection's is_visible), or that are tools, not data.
SKIP = {"rna_type", "bl_rna", "session_uid", "tag", "is_runtime_data", "is_evaluated", "original", "is_dirty",
        "tool_settings", "preview", "depsgraph", "bl_description", "bl_icon", "statistics", "is_editmode",
        "users_collection", "users_scene", "id_data", "is_visible"}
# Geometry (meshes' elements and attribute values, read as counts and a position sum by _geometry) and
# Blender's built-in keying sets.
SKIP_COLLECTIONS = {"vertices", "edges", "loops", "polygons", "loop_triangles", "loop_triangle_polygons",
                    "vertex_normals", "polygon_normals", "corner_normals", "data", "keying_sets_all"}
# Collections longer than this are geometry (vertices, points, pixels): their length and, for meshes, a
# position sum stand for them.
LONG = 64
DEPTH = 4  # nested structs followed below a datablock (scene.render.image_settings.view_settings...)

class _Type:
    """What is read of one RNA type: its plain properties in one C call (operator.attrgetter), then its pointers
    and collections."""

    def __init__(self, rna):
        self.plain, self.arrays, self.pointers, self.collections = [], [], [], []
        for prop in rna.properties:
            ident = prop.identifier
            if ident in SKIP or getattr(prop, "is_deprecated", False):  # 5.x: read through the new one
                continue
            if prop.type in ("BOOLEAN", "INT", "FLOAT", "STRING", "ENUM"):
                if getattr(prop, "is_array", False) or (prop.type == "ENUM" and prop.is_enum_flag):
                    self.arrays.append(len(self.plain))
                self.plain.append(ident)
            elif prop.type == "POINTER":
                self.pointers.append(ident)
            elif prop.type == "COLLECTION" and ident not in SKIP_COLLECTIONS:
                self.collections.append(ident)
        self.get = operator.attrgetter(*self.plain) if len(self.plain) > 1 else None

    def values(self, struct) -> list:
        if self.get is not None:
            try:
                values = list(self.get(struct))
            except (AttributeError, RuntimeError, TypeError, ValueError):
                self.get = None  # one of them cannot be read on some structs of this type: read one by one
        if self.get is None:
            values = [_read(struct, ident) for ident in self.plain]
        for i in self.arrays:
            values[i] = _plain(values[i])
        return values


_TYPES: dict = {}  # RNA type identifier -> _Type
_UNREADABLE = "<unreadable>"


def _read(struct, ident):
    try:
        return getattr(struct, ident)
    except (AttributeError, RuntimeError, TypeError, ValueError):
        return _UNREADABLE


def _plain(value):
    """An array (bpy_prop_array, Vector, Matrix, an enum flag's set) as nested tuples."""
    if isinstance(value, (set, frozenset)):
        return tuple(sorted(value))
    try:
        items = tuple(value)
    except TypeError:
        return value
    if items and hasattr(items[0], "__len__") and not isinstance(items[0], str):
        return tuple(_plain(v) for v in items)
    return items


def _value(value):
    if hasattr(value, "to_list"):
        value = value.to_list()
    elif hasattr(value, "to_dict"):
        value = value.to_dict()
    else:
        value = _plain(value)
    return repr(value)


def _id_name(ob) -> str:
    if ob is None:
        return "None"
    lib = ob.library.filepath if getattr(ob, "library", None) is not None else ""
    return repr((ob.name, lib)) if lib else repr(ob.name)


def _custom(struct, path, out):
    """Custom properties (the add-on's markers), not the storage of registered ones (read through RNA, and
    created on first read, so they would differ between two reads)."""
    try:
        keys = struct.keys()
    except (TypeError, AttributeError):
        return
    if not keys:
        return
    registered = struct.bl_rna.properties
    for key in keys:
        if key not in registered:
            out[f"{path}[{key!r}]"] = _value(struct[key])


def _struct(struct, path, out, depth, seen):
    if struct is None:
        out[path] = "None"
        return
    pointer = struct.as_pointer()
    if pointer in seen:  # a struct reached twice (parents, back references): once is enough
        out[path] = "<seen>"
        return
    seen.add(pointer)
    _custom(struct, path, out)
    rna = struct.bl_rna
    kind = _TYPES.get(rna.identifier)
    if kind is None:
        kind = _TYPES[rna.identifier] = _Type(rna)
    values = kind.values(struct)
    out[path] = repr(values)
    out.fields[path] = kind.plain
    for ident in kind.pointers:
        value = _read(struct, ident)
        where = f"{path}.{ident}"
        if value is None or value is _UNREADABLE:
            out[where] = repr(value)
        elif isinstance(value, bpy.types.ID) and not value.is_embedded_data:
            out[where] = _id_name(value)
        elif depth > 0:
            _struct(value, where, out, depth - 1, seen)
    for ident in kind.collections:
        value = _read(struct, ident)
        where = f"{path}.{ident}"
        try:
            count = len(value)
        except TypeError:
            continue
        out[f"{where}.len"] = repr(count)
        if count > LONG or depth <= 0:
            continue
        for index, item in enumerate(value):
            if isinstance(item, bpy.types.ID):
                out[f"{where}[{index}]"] = _id_name(item)
            elif hasattr(item, "bl_rna"):
                name = getattr(item, "name", None)
                if isinstance(name, str) and name.startswith("."):
                    continue  # Blender's internal attributes (.select_vert...), changed by reading them
                label = repr(name) if isinstance(name, str) and name else str(index)
                _struct(item, f"{where}[{label}]", out, depth - 1, seen)
            else:
                out[f"{where}[{index}]"] = _value(item)


class Fingerprint(dict):
    """path -> repr; ``fields[path]`` names the values of a struct's entry (for ``diff``)."""

    def __init__(self):
        super().__init__()
        self.fields = {}


def _geometry(block, path, out):
    """Counts and a position sum for geometry (its long collections are not walked)."""
    if isinstance(block, bpy.types.Mesh):
        co = [0.0] * (3 * len(block.vertices))
        block.vertices.foreach_get("co", co)
        out[f"{path}.geometry"] = repr((len(block.vertices), len(block.edges), len(block.polygons),
                                        round(sum(co), 6),
                                        sorted((a.name, a.domain, a.data_type) for a in block.attributes)))
    elif isinstance(block, bpy.types.Image):
        out[f"{path}.geometry"] = repr((tuple(block.size), block.source, block.packed_file is not None))


def take() -> Fingerprint:
    """The fingerprint of bpy.data now (see the module's docstring)."""
    out = Fingerprint()
    seen: set = set()
    for prop in bpy.data.bl_rna.properties:
        if prop.type != "COLLECTION" or prop.identifier in SKIP or prop.identifier == "all_ids":  # 5.x: every ID again
            continue
        collection = getattr(bpy.data, prop.identifier)
        names = sorted(_id_name(block) for block in collection)
        out[f"{prop.identifier}.names"] = repr(names)
        if prop.identifier in UI_COLLECTIONS:
            continue
        for block in collection:
            if isinstance(block, UI_TYPES):
                continue
            path = f"{prop.identifier}[{_id_name(block)}]"
            _struct(block, path, out, DEPTH, seen)
            _geometry(block, path, out)
            if isinstance(block, bpy.types.Object):
                for layer in (vl for scene in bpy.data.scenes for vl in scene.view_layers):
                    if block.name in layer.objects:
                        out[f"{path}.select[{layer.name!r}]"] = repr(block.select_get(view_layer=layer))
    return out


def diff(before: dict, after: dict, limit: int = 8) -> str:
    """What changed between two fingerprints, a line each (at most ``limit``), or '' when nothing did."""
    lines = []
    for key in sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k)):
        a, b = before.get(key, "<absent>"), after.get(key, "<absent>")
        names = getattr(after, "fields", {}).get(key) or getattr(before, "fields", {}).get(key)
        if names and a != "<absent>" and b != "<absent>":
            old, new = _split(a), _split(b)
            if old is not None and new is not None and len(old) == len(new) == len(names):
                lines += [f"{key}.{n}: {x} -> {y}" for n, x, y in zip(names, old, new) if x != y]
                continue
        lines.append(f"{key}: {a} -> {b}")
    if len(lines) > limit:
        lines = lines[:limit] + [f"... and {len(lines) - limit} more"]
    return "\n".join(lines)


def _split(text):
    """The items of a list's repr, each as its repr again (NaN and inf survive as names), or None."""
    try:
        tree = ast.parse(text, mode="eval").body
    except SyntaxError:
        return None
    if not isinstance(tree, ast.List):
        return None
    return [ast.get_source_segment(text, item) for item in tree.elts]
