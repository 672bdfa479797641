"""Declarative node-group specs: plain data, no ``bpy``, so the CLI, tests and tools read them cheaply.

``builder.build(spec)`` turns a spec into a Blender node group. Options are keyword-only, so a spec reads at a
glance: ``Socket("Shades", "INT", default=3, min=1, max=32)``, ``Node("ShaderNodeMath", label="Round",
props={"operation": "ROUND"})``.
"""

from __future__ import annotations

from dataclasses import KW_ONLY, dataclass, field
from typing import Any, Callable, Mapping

# Short socket kinds -> Blender interface socket types. Which tree types accept which kind is checked against
# Blender when a group is built (a compositor has no GEOMETRY, a shader tree no ROTATION, and so on).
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
    "COLLECTION": "NodeSocketCollection",
    "IMAGE": "NodeSocketImage",
    "TEXTURE": "NodeSocketTexture",
    "STRING": "NodeSocketString",
    "MENU": "NodeSocketMenu",
    "ROTATION": "NodeSocketRotation",
    "MATRIX": "NodeSocketMatrix",
    "BUNDLE": "NodeSocketBundle",
    "CLOSURE": "NodeSocketClosure",
}

TREE_TYPES = ("ShaderNodeTree", "GeometryNodeTree", "CompositorNodeTree")

# Zone kinds -> (input node, output node, name of the output node's item collection).
ZONE_TYPES = {
    "SIMULATION": ("GeometryNodeSimulationInput", "GeometryNodeSimulationOutput", "state_items"),
    "REPEAT": ("GeometryNodeRepeatInput", "GeometryNodeRepeatOutput", "repeat_items"),
    "FOREACH": ("GeometryNodeForeachGeometryElementInput", "GeometryNodeForeachGeometryElementOutput",
                "main_items"),
}


class SpecError(ValueError):
    """A spec that cannot be built as written (unknown node, socket kind, socket name, zone...)."""


@dataclass
class Socket:
    """One interface socket. ``kind`` is a key of SOCKET_TYPES."""

    name: str
    kind: str
    _: KW_ONLY
    default: Any = None
    min: float | None = None
    max: float | None = None
    subtype: str = "NONE"
    description: str = ""
    # Blender's Hide Value: an input to link (a render pass, an image, coordinates), with no value to set. Such
    # an input is never a recipe parameter (``GroupSpec.value_inputs``).
    hide_value: bool = False
    # MENU sockets: the choices, in order (the first is the default unless ``default`` names another).
    choices: tuple[str, ...] = ()

    def __post_init__(self):
        if self.kind not in SOCKET_TYPES:
            raise SpecError(f"socket {self.name!r}: unknown kind {self.kind!r}; kinds: {', '.join(SOCKET_TYPES)}")


@dataclass
class Node:
    """One node: ``type`` is the bl_idname.

    ``props`` are node settings and ``inputs`` socket defaults (by name, ``Name#2`` for the second of a name).
    Blender 5.0 turned many settings into input sockets: a key in either is looked up as a node attribute
    first and as an input socket second, so a spec works on both sides of that change.
    ``items`` are the dynamic sockets of nodes that have them, as (socket kind, name): Capture Attribute, Bake,
    Menu Switch (names only: the kind is ignored), Index Switch (one item per entry).
    ``ramp`` sets a colour ramp: [(position, (r, g, b, a)), ...]; ``ramp_interpolation`` its interpolation.
    ``curves`` sets a curve mapping: one list of (x, y) points per curve.
    ``group`` is the spec (or a function returning it) of a nested group, built first, once.
    ``requires`` names a capability some supported Blender versions lack (a key of ``compat.FEATURES``); where
    the running Blender lacks it, ``otherwise`` (another Node, with the same sockets as far as links go) is built
    instead. The spec says what it needs; compat says which version has it.
    """

    type: str
    _: KW_ONLY
    label: str = ""
    frame: str = ""
    props: dict = field(default_factory=dict)
    inputs: dict = field(default_factory=dict)
    hide_unused: bool = False
    items: list[tuple[str, str]] = field(default_factory=list)
    ramp: list[tuple[float, tuple]] = field(default_factory=list)
    ramp_interpolation: str = ""
    curves: list[list[tuple[float, float]]] = field(default_factory=list)
    group: Any = None
    requires: str = ""
    otherwise: "Node | None" = None


@dataclass
class Zone:
    """A paired zone: ``input`` and ``output`` are node keys; ``items`` the state as (socket kind, name).

    The builder creates both nodes, pairs them and creates the items before any link is made, so links can
    name the item sockets.
    """

    kind: str  # a key of ZONE_TYPES
    input: str
    output: str
    _: KW_ONLY
    items: list[tuple[str, str]] = field(default_factory=list)
    frame: str = ""
    iterations: int | None = None  # repeat zones: the default iteration count

    def __post_init__(self):
        if self.kind not in ZONE_TYPES:
            raise SpecError(f"zone {self.input!r}: unknown kind {self.kind!r}; kinds: {', '.join(ZONE_TYPES)}")


@dataclass
class GroupSpec:
    name: str
    tree_type: str  # one of TREE_TYPES
    version: int
    _: KW_ONLY
    description: str = ""
    inputs: list[Socket] = field(default_factory=list)
    outputs: list[Socket] = field(default_factory=list)
    nodes: dict[str, Node] = field(default_factory=dict)
    zones: list[Zone] = field(default_factory=list)
    # (from, to): "node_key:Socket" where node_key "in"/"out" are the group's own input/output nodes.
    links: list[tuple[str, str]] = field(default_factory=list)
    frames: dict[str, str] = field(default_factory=dict)  # frame key -> label, in reading order
    modifier: bool = False  # geometry groups: offer the group in the modifier list
    # The recipe parameter values the group serves, {parameter id: values}: a recipe's apply builds it only when
    # each named parameter has one of its values (``Recipe.groups_for``); empty, always. The add-on's other
    # builders (Update Node Groups, the asset library) build every group.
    used_when: dict[str, tuple] = field(default_factory=dict)

    def __post_init__(self):
        if self.tree_type not in TREE_TYPES:
            raise SpecError(f"{self.name}: unknown tree type {self.tree_type!r}; types: {', '.join(TREE_TYPES)}")

    def used_with(self, params: Mapping[str, Any]) -> bool:
        """Whether an apply with ``params`` (a recipe's checked parameters) uses this group (``used_when``)."""
        return all(params[key] in values for key, values in self.used_when.items())

    def linked_inputs(self) -> list[Socket]:
        """The inputs fed by links, never set to a value: those with ``hide_value`` (render passes, images,
        coordinates), and a compositor group's first input, which the compositor chain feeds (the image of the
        stage before)."""
        chain = self.inputs[:1] if self.tree_type == "CompositorNodeTree" else []
        return [s for s in self.inputs if s.hide_value or any(s is c for c in chain)]

    def makes_geometry(self) -> bool:
        """A modifier group that makes its geometry rather than changing the object's (the terrain's grid): its
        Geometry input feeds nothing."""
        return self.modifier and not any(src.split(":", 1)[0] == "in" and src.split(":", 1)[1] == "Geometry"
                                         for src, _dst in self.links)

    def value_inputs(self) -> list[Socket]:
        """The inputs a value is set on: where a recipe's parameters come from (``linked_inputs`` never)."""
        linked = self.linked_inputs()
        return [s for s in self.inputs if not any(s is x for x in linked)]

    def input(self, name: str) -> Socket:
        for s in self.inputs:
            if s.name == name:
                return s
        raise SpecError(f"{self.name} has no input {name!r}; inputs: {', '.join(s.name for s in self.inputs)}")

    def nested(self, choose: Callable[["Node"], "Node"] | None = None,
               memo: dict | None = None) -> list["GroupSpec"]:
        """Specs of the groups this one uses, depth first, each once (the order to build them in). ``choose``
        picks the node actually built where a node has an ``otherwise`` (the builder passes the running
        Blender's choice); without it, the groups of every alternative are listed. ``memo`` (a dict the caller
        keeps) makes each factory run once and each group's list be found once, however often groups nest."""
        if memo is not None:
            key = ("nested", id(self), choose)
            if key not in memo:
                memo[key] = (self, self._nested(choose, memo))  # the spec kept: its id stays its own
            return list(memo[key][1])
        return self._nested(choose, None)

    def _nested(self, choose, memo) -> list["GroupSpec"]:
        out: list[GroupSpec] = []
        nodes = []
        for node in self.nodes.values():
            if choose is not None:
                nodes.append(choose(node))
                continue
            while node is not None:
                nodes.append(node)
                node = node.otherwise
        for node in nodes:
            if node.group is not None:
                child = resolve(node.group, memo)
                for spec in child.nested(choose, memo) + [child]:
                    if all(spec.name != s.name for s in out):
                        out.append(spec)
        return out


def resolve(spec_or_factory: GroupSpec | Callable[[], GroupSpec], memo: dict | None = None) -> GroupSpec:
    """The spec, or what its factory makes; with ``memo`` (a dict the caller keeps) each factory runs once."""
    if not callable(spec_or_factory):
        return spec_or_factory
    if memo is None:
        return spec_or_factory()
    key = ("spec", spec_or_factory)
    if key not in memo:
        memo[key] = spec_or_factory()
    return memo[key]


def srgb_to_linear(rgb) -> tuple:
    """sRGB display values (a colour picker's, Unity's material colours) -> the linear values sockets hold."""
    return tuple(c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in rgb)


def math_node(op: str, label: str = "", frame: str = "", clamp: bool = False, **inputs) -> Node:
    """A Math node (ShaderNodeMath serves every tree kind); ``inputs`` by socket identifier (``Value_001=0.5``)."""
    return Node("ShaderNodeMath", label=label, frame=frame, props={"operation": op, "use_clamp": clamp},
                inputs=inputs)
