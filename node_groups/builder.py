"""Turn declarative node-group specs into Blender node groups.

A spec lists interface sockets, nodes (with settings, input defaults and a frame) and links addressed by
socket name. ``build()`` is idempotent: it reuses the group of the same name, leaves it alone when its stored
``urp_version`` is current and rebuilds it in place (same datablock, so materials and modifiers keep using
it, and values set on group nodes survive) when the version is older.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import bpy

VERSION_KEY = "urp_version"
SPEC_KEY = "urp_spec"

# Grid used by the automatic layout. Heights are estimates: node.dimensions is 0 until a node editor draws.
COLUMN_WIDTH = 240.0
ROW_GAP = 30.0
FRAME_GAP = 80.0
NODE_WIDTH = 180.0


@dataclass
class Socket:
    """One interface socket. ``kind`` is the short socket type: FLOAT, INT, BOOL, VECTOR, COLOR, SHADER..."""

    name: str
    kind: str
    default: Any = None
    min: float | None = None
    max: float | None = None
    subtype: str = "NONE"
    description: str = ""
    hide_value: bool = False


SOCKET_TYPES = {
    "FLOAT": "NodeSocketFloat",
    "INT": "NodeSocketInt",
    "BOOL": "NodeSocketBool",
    "VECTOR": "NodeSocketVector",
    "COLOR": "NodeSocketColor",
    "SHADER": "NodeSocketShader",
    "GEOMETRY": "NodeSocketGeometry",
    "MATERIAL": "NodeSocketMaterial",
    "OBJECT": "NodeSocketObject",
}


@dataclass
class Node:
    """One node: ``type`` is the bl_idname, ``props`` node attributes, ``inputs`` socket defaults by name."""

    type: str
    label: str = ""
    frame: str = ""
    props: dict = field(default_factory=dict)
    inputs: dict = field(default_factory=dict)
    hide_unused: bool = False


@dataclass
class GroupSpec:
    name: str
    tree_type: str  # 'ShaderNodeTree', 'GeometryNodeTree' or 'CompositorNodeTree'
    version: int
    description: str = ""
    inputs: list[Socket] = field(default_factory=list)
    outputs: list[Socket] = field(default_factory=list)
    nodes: dict[str, Node] = field(default_factory=dict)
    # (from, to): "node_key:Socket" where node_key "in"/"out" are the group's own input/output nodes.
    links: list[tuple[str, str]] = field(default_factory=list)
    frames: dict[str, str] = field(default_factory=dict)  # frame key -> label, in reading order
    modifier: bool = False  # geometry groups: offer the group in the modifier list


class SpecError(ValueError):
    pass


def find_socket(sockets, ref: str):
    """Find a socket by identifier, then by name; ``Name#2`` picks the second socket of that name."""
    name, _, nth = ref.partition("#")
    for s in sockets:
        if s.identifier == ref:
            return s
    matches = [s for s in sockets if s.name == name]
    index = int(nth) - 1 if nth else 0
    if index < len(matches):
        return matches[index]
    raise SpecError(f"no socket {ref!r}; choices: {', '.join(sorted({s.name for s in sockets}))}")


def _interface_items(group, in_out):
    return [it for it in group.interface.items_tree if it.item_type == "SOCKET" and it.in_out == in_out]


def _sync_interface(group, spec: GroupSpec):
    """Make the interface match the spec, keeping matching sockets so group-node values survive a rebuild."""
    wanted = [("INPUT", s) for s in spec.inputs] + [("OUTPUT", s) for s in spec.outputs]
    keep = []
    for in_out, s in wanted:
        stype = SOCKET_TYPES[s.kind]
        item = next(
            (
                it
                for it in _interface_items(group, in_out)
                if it.name == s.name and it.socket_type == stype and it not in keep
            ),
            None,
        )
        if item is None:
            item = group.interface.new_socket(s.name, in_out=in_out, socket_type=stype)
        keep.append(item)
        item.description = s.description
        if s.subtype != "NONE":
            item.subtype = s.subtype  # a subtype the socket type lacks is a spec error: let it raise
        if s.default is not None and hasattr(item, "default_value"):
            item.default_value = s.default
        if s.min is not None and hasattr(item, "min_value"):
            item.min_value = s.min
        if s.max is not None and hasattr(item, "max_value"):
            item.max_value = s.max
        if hasattr(item, "hide_value"):
            item.hide_value = s.hide_value
    for it in list(group.interface.items_tree):
        if it not in keep:
            group.interface.remove(it)
    # Outputs first, then inputs, each in spec order (Blender's own convention for group interfaces).
    order = [it for (io, _), it in zip(wanted, keep) if io == "OUTPUT"] + [
        it for (io, _), it in zip(wanted, keep) if io == "INPUT"
    ]
    for position, it in enumerate(order):
        group.interface.move(it, position)


def _depths(spec: GroupSpec) -> dict[str, int]:
    """Column of each node: the longest chain of links leading to it (group input is column 0)."""
    preds: dict[str, set[str]] = {key: set() for key in spec.nodes}
    preds["out"] = set()
    for src, dst in spec.links:
        preds.setdefault(dst.split(":")[0], set()).add(src.split(":")[0])
    depth: dict[str, int] = {"in": 0}

    def visit(key, stack=()):
        if key in depth:
            return depth[key]
        if key in stack:
            raise SpecError(f"{spec.name}: link cycle through {key!r}")
        depth[key] = 1 + max((visit(p, stack + (key,)) for p in preds.get(key, ())), default=0)
        return depth[key]

    for key in list(spec.nodes) + ["out"]:
        visit(key)
    return depth


def estimated_height(node) -> float:
    """A generous height for a node as Blender draws it, from its visible sockets and buttons."""
    visible = [s for s in list(node.inputs) + list(node.outputs) if s.enabled and not s.hide]
    extra = 120.0 if node.bl_idname in {"ShaderNodeValToRGB", "CompositorNodeValToRGB"} else 0.0
    props = 30.0 * sum(1 for p in node.bl_rna.properties if p.identifier in {"operation", "data_type", "blend_type"})
    return 40.0 + 22.0 * len(visible) + props + extra


def _layout(group, spec: GroupSpec, made: dict):
    """Place nodes in columns by link depth; each frame takes its own horizontal band, so nothing overlaps."""
    depth = _depths(spec)
    bands = list(spec.frames) + [""]
    y_top = 0.0
    max_col = max(depth.values())
    depth["out"] = max_col
    for band in bands:
        keys = [k for k, n in spec.nodes.items() if n.frame == band]
        if band == "":
            keys = ["in"] + keys + ["out"]
        if not keys:
            continue
        col_y: dict[int, float] = {}
        lowest = y_top
        for key in keys:
            node = made[key]
            col = depth[key]
            y = col_y.get(col, y_top)
            node.location = (col * COLUMN_WIDTH, y)
            node.width = NODE_WIDTH if key not in ("in", "out") else 160.0
            col_y[col] = y - estimated_height(node) - ROW_GAP
            lowest = min(lowest, col_y[col])
        y_top = lowest - FRAME_GAP


def build(spec: GroupSpec, force: bool = False):
    """Return the node group for ``spec``, creating it or rebuilding it in place when it is outdated."""
    group = bpy.data.node_groups.get(spec.name)
    if group is not None and group.bl_idname != spec.tree_type:
        raise SpecError(
            f"A node group named {spec.name!r} exists but is a {group.bl_idname}; rename it to let URP build its own"
        )
    if group is not None and not force:
        stored = group.get(VERSION_KEY, 0)
        if stored >= spec.version:
            return group  # current, or made by a newer add-on: never downgrade
    if group is None:
        group = bpy.data.node_groups.new(spec.name, spec.tree_type)
    _fill(group, spec)
    group[VERSION_KEY] = spec.version
    return group


def _fill(group, spec: GroupSpec):
    group.description = spec.description
    if spec.tree_type == "GeometryNodeTree":
        group.is_modifier = spec.modifier
    # Drivers on internal nodes point at nodes about to be removed.
    if group.animation_data:
        for fc in list(group.animation_data.drivers):
            group.animation_data.drivers.remove(fc)
    group.nodes.clear()
    _sync_interface(group, spec)

    made = {}
    frames = {}
    for key, label in spec.frames.items():
        fr = group.nodes.new("NodeFrame")
        fr.name = f"Frame {key}"
        fr.label = label
        fr.label_size = 20
        frames[key] = fr
    made["in"] = group.nodes.new("NodeGroupInput")
    made["out"] = group.nodes.new("NodeGroupOutput")
    for key, nspec in spec.nodes.items():
        try:
            node = group.nodes.new(nspec.type)
        except RuntimeError as exc:
            raise SpecError(f"{spec.name}: node {key!r}: {exc}") from exc
        node.name = key
        if nspec.label:
            node.label = nspec.label
        for attr, value in nspec.props.items():
            setattr(node, attr, value)
        for ref, value in nspec.inputs.items():
            find_socket(node.inputs, ref).default_value = value
        made[key] = node
    for src, dst in spec.links:
        skey, _, sref = src.partition(":")
        dkey, _, dref = dst.partition(":")
        if skey not in made or dkey not in made:
            raise SpecError(f"{spec.name}: link {src} -> {dst} names an unknown node")
        group.links.new(find_socket(made[skey].outputs, sref), find_socket(made[dkey].inputs, dref))
    _layout(group, spec, made)
    for key, nspec in spec.nodes.items():
        if nspec.hide_unused:
            for s in list(made[key].inputs) + list(made[key].outputs):
                if not s.is_linked:
                    s.hide = True
        if nspec.frame:
            made[key].parent = frames[nspec.frame]


def build_all(specs):
    return [build(s) for s in specs]
