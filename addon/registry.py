"""The one description of every recipe: the panel, Add menu, operators, CLI, gallery and tests all read it.

A leaf: this module imports nothing from the package and no ``bpy``, so the CLI can list recipes and check
arguments before Blender does any work. Recipe modules fill it when imported; whoever needs every recipe
imports ``addon.recipes``.
"""

from __future__ import annotations

import math
import os
from dataclasses import KW_ONLY, dataclass, field
from functools import cached_property
from importlib import import_module
from typing import TYPE_CHECKING, Any, Callable, Generator, Mapping

if TYPE_CHECKING:  # the types only: this module runs without Blender
    from bpy.types import Object, Scene

from ..node_groups.spec import srgb_to_linear
from . import imagecheck, paths
from .base import IMPL_PACKAGE, ParamError, RecipeError, Tools, tools_of  # noqa: F401  (the registry's names too)
from .base import LOOK_TEXTURES

# The engine names recipes, the CLI and the gallery use, and Blender's ids for them.
ENGINES = ("eevee", "cycles")  # what recipes list; Blender's ids differ between versions: compat.ENGINES


# What a recipe changes: the selected objects, or the scene (compositor, passes, view layers, probes, bakes).
TARGETS = ("OBJECTS", "SCENE")

PARAM_TYPES = ("INT", "FLOAT", "BOOL", "COLOR", "VECTOR", "ENUM", "PATH", "OBJECT", "COLLECTION", "STRING")
# Parameters that name a datablock of the file (a picker in the panel, a name on the CLI).
ID_TYPES = {"OBJECT": "objects", "COLLECTION": "collections"}

# The names ``Recipe.hook`` answers: the declaration's rule, the implementation's steps, the tools' operators.
HOOKS = ("validate", "passes", "bake", "clear", "operators", "handlers", "views", "status", "bake_states", "unseen")

Params = dict  # parameter id -> value, as ``Recipe.resolve`` returns them
# One more gallery render of a demo (a comparison): (label, engine, prepare). prepare() changes the scene and
# returns a function that puts it back.
View = tuple


@dataclass(frozen=True)
class Hooks:
    """What a recipe does in Blender: made by its implementation module (``addon/impl``), most often through
    one of the kinds in ``addon/kinds.py``. Every function gets checked parameters (``Recipe.resolve``)."""

    # Change the objects (or the scene) and return a report line; raise RecipeError before changing anything.
    apply: Callable[[Scene, list[Object], Params], str]
    # Fill an empty scene with the recipe's demo (the e-book's scene) and apply the recipe to it.
    build_demo: Callable[[Scene, Params], None]
    _: KW_ONLY
    # View-layer pass settings the recipe needs on, e.g. "use_pass_normal" (set inside the apply's transaction).
    passes: tuple[str, ...] = ()
    # Long work (simulations, probes): yields (done, total, text) steps and commits after its last one, so
    # closing it early (cancel) keeps the previous bake.
    bake: Callable[[Scene, Params], Generator[tuple[int, int, str], None, None]] | None = None
    # Remove what the recipe (and its bake) added; may return a report line.
    clear: Callable[[Scene], str | None] | None = None
    # More gallery renders of the demo.
    views: Callable[[Scene], list[View]] | None = None
    # One line the sidebar shows under Bake and Clear: what is baked (cheap: it runs on every redraw).
    status: Callable[[Scene], str] | None = None
    # What a render farm needs of the recipe's bakes: an addon/farm.py BakeState per baked thing (where it is
    # stored, whether it is missing or stale); the sidebar, scripts/bake.py and scripts/farm.py read it.
    bake_states: Callable[[Scene], list] | None = None
    # The parameters the recipe was last applied with in the scene (kept on what the apply made), or None: what the
    # Bake button and scripts/bake.py bake, so a bake is of what was applied, not of the sidebar's later edits.
    applied: Callable[[Scene], Params | None] | None = None
    # Why the result of an apply cannot be seen in the render (a decal on no visible surface, grass with every
    # blade off the mesh), or None: the CLI says it in its last line. Gets the objects and values applied.
    unseen: Callable[[Scene, list[Object], Params], str | None] | None = None
    # Parameters the demo scene sets itself (the cloud's three stages side by side): a value given for one of
    # them cannot be honoured on the demo, so the CLI refuses it there.
    demo_fixed: tuple[str, ...] = ()
    # The values the demo builds (and bakes) with, from those given (the particles demo's own count and frames
    # where they are left at their defaults): what the CLI checks a demo's bake by before building it.
    demo_values: Callable[[Params], Params] | None = None
    # What baking these values writes and takes (an addon/sim/budget.py Estimate; no bpy): the CLI refuses a bake
    # over the limit from its parameters, before anything is built or applied.
    estimate: Callable[[Params], Any] | None = None
    # A scene recipe that goes on the objects it is given (the decal: on their visible surface, facing the
    # camera); other scene recipes ignore them, so the CLI refuses --objects for them.
    uses_objects: bool = False


STRING_MAX = 1024


def _finite(number, pid):
    if not math.isfinite(number):
        raise ValueError(f"{pid} must be a finite number, not {number}")
    return number


@dataclass(frozen=True)
class Param:
    id: str
    name: str
    type: str  # one of PARAM_TYPES
    default: Any
    _: KW_ONLY
    min: float | None = None
    max: float | None = None
    description: str = ""
    subtype: str = "NONE"  # e.g. 'DISTANCE', 'FACTOR' for floats
    socket: str | None = None  # the group input this parameter sets, when it comes from one
    choices: tuple[tuple[str, str, str], ...] = ()  # ENUM: (id, label, description)
    extensions: tuple[str, ...] = ()  # PATH: accepted file endings, lower case with the dot
    # PATH: a file the recipe writes (checked for writing: its folder, permission, not a folder; paths.output_file)
    # instead of one it reads
    output: bool = False
    object_types: tuple[str, ...] = ()  # OBJECT: accepted Blender object types ('MESH', ...); empty: any
    # The settings it works with: ((param id, (value, ...)), ...). It acts only while each named parameter has one
    # of its values, and the sidebar greys it out otherwise, as Blender greys an option another one turns off.
    active_when: tuple[tuple[str, tuple], ...] = ()

    def __post_init__(self):
        if self.type not in PARAM_TYPES:
            raise TypeError(f"parameter {self.id}: type {self.type!r}; types: {', '.join(PARAM_TYPES)}")
        if self.type == "ENUM" and self.default not in [c[0] for c in self.choices]:
            raise TypeError(f"parameter {self.id}: default {self.default!r} is not one of its choices")
        if self.output and self.type != "PATH":
            raise TypeError(f"parameter {self.id}: only a PATH is an output file")

    def coerce(self, value, base_dir: str | None = None):
        """Turn ``value`` (a Python value or CLI text) into this parameter's type, or raise ValueError.

        ``base_dir`` is the folder of the open .blend file: PATH values starting with ``//`` are relative to it.
        """
        kind = self.type
        if kind == "BOOL":
            if isinstance(value, str):
                low = value.strip().lower()
                if low in {"1", "true", "yes", "on"}:
                    return True
                if low in {"0", "false", "no", "off"}:
                    return False
                raise ValueError(f"{self.id} must be true or false, not {value!r}")
            return bool(value)
        if kind == "COLOR":
            return self._color(value)
        if kind == "VECTOR":
            return self._vector(value)
        if kind == "ENUM":
            text = str(value).strip()
            for cid, label, _desc in self.choices:
                if text.lower() in (cid.lower(), label.lower()):
                    return cid
            raise ValueError(f"{self.id} must be one of {', '.join(c[0] for c in self.choices)}, not {value!r}")
        if kind in ("STRING", "OBJECT", "COLLECTION"):
            if not isinstance(value, str):
                raise ValueError(f"{self.id} must be text, not {value!r}")
            if len(value) > STRING_MAX or any(ord(ch) < 32 for ch in value):
                raise ValueError(f"{self.id} must be one line of at most {STRING_MAX} characters")
            return value.strip() if kind in ID_TYPES else value
        if kind == "PATH":
            return self._path(value, base_dir)
        try:
            number = int(value) if kind == "INT" else _finite(float(value), self.id)
            if kind == "INT" and isinstance(value, (str, float)) and float(value) != number:
                raise ValueError
        except (TypeError, ValueError, OverflowError) as exc:
            if "finite" in str(exc):
                raise
            what = "an integer" if kind == "INT" else "a number"
            raise ValueError(f"{self.id} must be {what}, not {value!r}") from None
        if (self.min is not None and number < self.min) or (self.max is not None and number > self.max):
            raise ValueError(f"{self.id} must be between {self.min} and {self.max}, not {number}")
        return number

    def _color(self, value):
        if isinstance(value, str):
            text = value.strip()
            try:
                if text.startswith("#") and len(text) == 7:
                    # Hex colours are sRGB display values, as in Blender's colour picker.
                    value = srgb_to_linear(int(text[i : i + 2], 16) / 255.0 for i in (1, 3, 5))
                else:
                    value = [float(v) for v in text.split(",")]
            except ValueError:
                raise ValueError(f"{self.id} must be R,G,B in 0..1 or #RRGGBB, not {value!r}") from None
        try:
            value = tuple(float(v) for v in value)
        except (TypeError, ValueError):
            raise ValueError(f"{self.id} must be R,G,B in 0..1 or #RRGGBB, not {value!r}") from None
        if len(value) != 3 or not all(0.0 <= v <= 1.0 for v in value):  # NaN fails the comparison too
            raise ValueError(f"{self.id} must be three values R,G,B in 0..1 or #RRGGBB")
        return value

    def _vector(self, value):
        try:
            parts = value.split(",") if isinstance(value, str) else list(value)
            vector = tuple(float(v) for v in parts)
        except (TypeError, ValueError):
            raise ValueError(f"{self.id} must be three numbers X,Y,Z, not {value!r}") from None
        if len(vector) != 3:
            raise ValueError(f"{self.id} must be three numbers X,Y,Z, not {value!r}")
        for v in vector:
            _finite(v, self.id)
            if (self.min is not None and v < self.min) or (self.max is not None and v > self.max):
                raise ValueError(f"{self.id} must be between {self.min} and {self.max} in each axis, not {v}")
        return vector

    def _path(self, value, base_dir):
        if not isinstance(value, str):
            raise ValueError(f"{self.id} must be a file path, not {value!r}")
        text = value.strip()
        if not text:
            if self.default == "":
                return ""  # an optional file left empty
            raise ValueError(f"{self.id} needs a file")
        if self.output:  # a file to write: one rule for every output (the CLI's --out and the operators too)
            return paths.output_file(text, self.id, extensions=self.extensions, base_dir=base_dir)
        if text.startswith("//"):  # Blender's relative-to-the-.blend convention
            if not base_dir:
                raise ValueError(f"{self.id} {text!r} is relative to the .blend file: save the file first")
            text = os.path.join(base_dir, text[2:])
        path = os.path.abspath(os.path.expanduser(text))
        if self.extensions and not path.lower().endswith(self.extensions):
            raise ValueError(f"{self.id} must be a {' or '.join(self.extensions)} file, not {value!r}")
        if not os.path.isfile(path):
            raise ValueError(f"{self.id}: no file at {path}")
        if not os.access(path, os.R_OK):
            raise ValueError(f"{self.id}: {path} cannot be read")
        try:
            early = imagecheck.ends_early(path)  # a PNG or JPEG cut short: Blender would load it partly filled
        except OSError as exc:
            raise ValueError(f"{self.id}: {path} cannot be read ({exc.strerror or exc})") from None
        if early:
            raise ValueError(f"{self.id}: {os.path.basename(path)}: {early} (damaged or copied in part)")
        return path

    def describe(self) -> dict:
        out = {
            "id": self.id,
            "name": self.name,
            "type": self.type.lower(),
            "default": list(self.default) if self.type in ("COLOR", "VECTOR") else self.default,
            "min": self.min,
            "max": self.max,
            "description": self.description,
        }
        if self.type == "ENUM":
            out["choices"] = [c[0] for c in self.choices]
        if self.extensions:
            out["extensions"] = list(self.extensions)
        if self.output:
            out["output"] = True
        if self.object_types:
            out["object_types"] = list(self.object_types)
        return out


def snake(name: str) -> str:
    """'Shadow Value' -> 'shadow_value': the parameter id of a group input."""
    return "_".join("".join(ch if ch.isalnum() else " " for ch in name).lower().split())


# Group input kinds that become parameters, and their parameter type. Vectors are often inputs to link
# (coordinates, normals): a recipe makes one a parameter explicitly, with param_from_socket in extra_params.
_SOCKET_PARAMS = {"FLOAT": "FLOAT", "INT": "INT", "BOOL": "BOOL", "COLOR": "COLOR", "MENU": "ENUM",
                  "STRING": "STRING", "OBJECT": "OBJECT"}


def param_from_socket(sock) -> Param:
    """A recipe parameter from a node-group input socket spec (name, default, range, subtype, tooltip)."""
    kind = {**_SOCKET_PARAMS, "VECTOR": "VECTOR"}[sock.kind]
    default = sock.default
    choices = ()
    if kind == "COLOR":
        default = tuple(float(v) for v in (default or (0.0, 0.0, 0.0))[:3])
    elif kind == "VECTOR":
        default = tuple(float(v) for v in (default or (0.0, 0.0, 0.0)))
    elif kind == "ENUM":
        choices = tuple((c, c, "") for c in sock.choices)
        default = default if default is not None else sock.choices[0]
    elif kind in ("STRING", "OBJECT"):
        default = default or ""
    elif kind == "BOOL":
        default = bool(default)
    return Param(snake(sock.name), sock.name, kind, default, min=sock.min, max=sock.max,
                 description=sock.description, subtype=sock.subtype, socket=sock.name, choices=choices)


@dataclass(frozen=True)
class Recipe:
    id: str
    title: str
    chapter: str  # the e-book chapter and section it reproduces
    description: str
    engines: tuple[str, ...]  # keys of ENGINES
    _: KW_ONLY
    # The Blender technique in one line of at most 120 characters: the README's recipe table (scripts/docs.py).
    technique: str = ""
    # The module under addon/impl doing the recipe's work in Blender (its HOOKS[id]), imported when first needed;
    # a script's own recipe (a test, a studio's one-off) may give its Hooks here instead.
    impl: str | Hooks = field(compare=False)
    # The node groups the recipe builds, as bpy-free spec factories. The inputs of the first ``param_groups``
    # are the recipe's parameters, except the kinds that are no parameter (geometry, shaders...), the inputs to
    # link (``GroupSpec.linked_inputs``: render passes, images, a compositor group's chain input) and ``skip``.
    specs: tuple[Callable, ...] = field(compare=False, default=())
    param_groups: int = 1  # how many of the first specs give parameters (a surface group and its shader: 2)
    skip: tuple[str, ...] = ()
    extra_params: tuple[Param, ...] = ()  # parameters with no group input (files, objects, bake settings)
    target: str = "OBJECTS"  # one of TARGETS
    # A rule across parameters (checked with the arguments, before Blender does anything): raise ValueError.
    validate: Callable[[Params], None] | None = field(compare=False, default=None)
    # ENUM parameters whose choices set other parameters (a preset): {enum id: {choice: {param id: value}}}.
    # ``resolve`` refuses a value given for one of them that the choice replaces (the apply puts the choice's in).
    presets: Mapping[str, Mapping[str, Mapping[str, Any]]] = field(compare=False, default_factory=dict)
    tools: str | Tools | None = field(compare=False, default=None)  # the module under addon/impl with its TOOLS
    # A material recipe whose look is the same from every view (for a fixed main light): the textures Bake Look to
    # Textures makes of its material (some of LOOK_TEXTURES; addon/looks.py, docs/export.md). Empty: none.
    look_textures: tuple[str, ...] = ()

    def __post_init__(self):
        if self.target not in TARGETS:
            raise TypeError(f"recipe {self.id}: target {self.target!r}; targets: {', '.join(TARGETS)}")
        wrong = [name for name in self.look_textures if name not in LOOK_TEXTURES]
        if len({"base_color", "emission", "radiance"} & set(self.look_textures)) > 1:
            wrong.append("emission")  # an emitted look has a black base colour: one of the three
        if wrong or (self.look_textures and self.target != "OBJECTS"):
            raise TypeError(f"recipe {self.id}: look_textures {list(self.look_textures)} must be some of "
                            f"{', '.join(LOOK_TEXTURES)}, on a recipe of target OBJECTS")
        unknown = set(self.engines) - set(ENGINES)
        if unknown:
            raise TypeError(f"recipe {self.id}: engines {sorted(unknown)}; engines: {', '.join(ENGINES)}")

    def groups(self) -> list:
        """The recipe's group specs, made once."""
        return list(self._groups)

    def groups_for(self, params: Params) -> list:
        """The group specs an apply with ``params`` uses, in ``groups()``'s order: all but those whose
        ``used_when`` the values leave out (a group of another method); the first ``param_groups`` always."""
        ids = {p.id for p in self.params}
        for spec in self._groups:
            unknown = sorted(set(spec.used_when) - ids)
            if unknown:
                raise TypeError(f"recipe {self.id}: group {spec.name} is used_when {unknown}, no parameter of it")
        return [spec for i, spec in enumerate(self._groups) if i < self.param_groups or spec.used_with(params)]

    @cached_property
    def _groups(self) -> tuple:
        return tuple(factory() for factory in self.specs)

    @cached_property
    def params(self) -> tuple[Param, ...]:
        groups = self._groups[:self.param_groups]
        missing = [name for name in self.skip if name not in [s.name for spec in groups for s in spec.inputs]]
        if missing:
            raise TypeError(f"recipe {self.id}: skip names no input of its groups: {missing}")
        inputs = [s for spec in groups for s in spec.value_inputs()]  # an input to link is never a parameter
        derived = tuple(param_from_socket(s) for s in inputs if s.kind in _SOCKET_PARAMS and s.name not in self.skip)
        out = derived + tuple(self.extra_params)
        ids = [p.id for p in out]
        if len(set(ids)) != len(ids):
            raise TypeError(f"recipe {self.id}: parameter ids repeat: {ids}")
        by_id = {p.id: p for p in out}
        for p in out:
            for other, values in p.active_when:
                choices = [c[0] for c in by_id[other].choices] if other in by_id else []
                if other == p.id or other not in by_id or not values or (
                        choices and not set(values) <= set(choices)):
                    raise TypeError(f"recipe {self.id}: parameter {p.id} is active_when {other} is one of "
                                    f"{list(values)}, which is no other parameter's values")
        return out

    @property
    def implementation(self):
        """The recipe's module under addon/impl, imported on first use (it needs bpy; the declaration does not).
        Its tools reach its functions through this, so registering them imports nothing more."""
        return import_module(f"{IMPL_PACKAGE}.{self.impl}")

    @cached_property
    def hooks(self) -> Hooks:
        """The recipe's Blender side (its implementation's ``HOOKS[id]``), imported on first use."""
        if isinstance(self.impl, Hooks):
            return self.impl
        hooks = self.implementation.HOOKS[self.id]
        if not isinstance(hooks, Hooks):
            raise TypeError(f"recipe {self.id}: addon/impl/{self.impl}.py HOOKS[{self.id!r}] is not a Hooks")
        return hooks

    @cached_property
    def _tools(self) -> Tools:
        return tools_of(self.tools)

    @property
    def operators(self) -> tuple[type, ...]:
        """The recipe's own operator classes (imports its tools module: the add-on registers them)."""
        return tuple(self._tools.operators)

    @property
    def handlers(self) -> Mapping[str, Callable]:
        return self._tools.handlers

    def hook(self, name: str):
        """The hook ``name`` (one of HOOKS), or None (an empty ``passes`` too) when the recipe has none."""
        if name not in HOOKS:
            raise KeyError(f"unknown hook {name!r}; hooks: {', '.join(HOOKS)}")
        if name == "validate":
            return self.validate
        if name in ("operators", "handlers"):
            return getattr(self._tools, name) or None
        return getattr(self.hooks, name) or None

    def param(self, pid: str) -> Param:
        for p in self.params:
            if p.id == pid:
                return p
        raise KeyError(pid)

    def resolve(self, values: dict | None = None, base_dir: str | None = None, given=None) -> dict:
        """Defaults overlaid with ``values``, each checked, then the rules across parameters: a value that a preset
        chosen would replace (``presets``), and the recipe's ``validate``. The preset's values go in when it is
        applied (its ``prepare``), so a demo showing each preset starts from the values given.

        ``given``: the parameters the caller chose itself (default: every one in ``values``, as the CLI's --set);
        one that a preset chosen would replace with another value is refused. The sidebar and the redo panel pass
        none: there the panel shows every value, and choosing a preset is choosing its values.

        Unknown names raise KeyError naming the choices; bad values ValueError naming the rule.
        """
        out = {p.id: p.default for p in self.params}
        for key, value in (values or {}).items():
            if key not in out:
                choices = ", ".join(out) or "none"
                raise KeyError(f"unknown parameter {key!r} for recipe {self.id}; choices: {choices}")
            out[key] = self.param(key).coerce(value, base_dir)
        given = set(values or {}) if given is None else set(given)
        for key, value in self.preset_sets(out).items():
            if key in given and out[key] != value:
                chooser = next(pid for pid, choices in self.presets.items() if key in choices.get(out[pid], {}))
                raise ValueError(f"{chooser} {out[chooser]} sets {key} to {_shown(value)}, so {key}="
                                 f"{_shown(out[key])} would not be used: give one of them")
        if self.validate is not None:
            self.validate(out)
        return out

    def preset_sets(self, values: Mapping) -> dict:
        """The parameters the presets chosen in ``values`` set, and their values: what applying puts in (the sidebar
        greys them)."""
        out = {}
        for pid, choices in self.presets.items():
            out.update(choices.get(values.get(pid), {}))
        return out

    def inactive(self, values: Mapping) -> set:
        """The parameters that do nothing with ``values``: one whose ``active_when`` they do not meet (the sidebar
        greys them, with those a preset chosen sets)."""
        return {p.id for p in self.params
                if any(values.get(other) not in wanted for other, wanted in p.active_when)}

    def socket_values(self, params: dict) -> dict:
        """Group input name -> value for the parameters that come from group inputs (colours get alpha 1)."""
        out = {}
        for p in self.params:
            if p.socket is not None:
                value = params[p.id]
                out[p.socket] = (*value, 1.0) if p.type == "COLOR" else value
        return out

    def describe(self) -> dict:
        return {
            "id": self.id,
            "title": self.title,
            "chapter": self.chapter,
            "description": self.description,
            "technique": self.technique,
            "engines": list(self.engines),
            "target": self.target.lower(),
            "parameters": [p.describe() for p in self.params],
        }


def _shown(value) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def ordered(low: str, high: str, *, strict: bool = False) -> Callable[[Params], None]:
    """A ``validate`` rule: parameter ``low`` must not be above ``high`` (``strict``: must be below it)."""

    def rule(params):
        a, b = params[low], params[high]
        shown = {k: f"{v:.4g}" if isinstance(v, float) else str(v) for k, v in ((low, a), (high, b))}
        if strict and a >= b:
            raise ValueError(f"{low} ({shown[low]}) must be below {high} ({shown[high]})")
        if a > b:
            raise ValueError(f"{high} ({shown[high]}) must not be below {low} ({shown[low]})")

    return rule


_RECIPES: dict[str, Recipe] = {}
# The declarations' package (addon/recipes): its ``load()`` imports them all. ``recipes()`` and ``get()`` load it
# the first time they are asked, so a module that imports one declaration (a recipe's tools) loads only that one.
DECLARATIONS = __name__.rpartition(".")[0] + ".recipes"
_LOADED: list[tuple[str, ...]] = []  # the declared recipe ids, once loaded


def register_recipe(recipe: Recipe) -> Recipe:
    """Add a recipe; a module reloaded by Blender replaces its own recipes by id."""
    _RECIPES[recipe.id] = recipe
    return recipe


def unregister_recipe(recipe_id: str) -> None:
    _RECIPES.pop(recipe_id, None)


def declare(ids: list[str]) -> None:
    """Called by the declarations' ``load()`` once every declaration is imported: their recipe ids, in order.
    They go first, in that order (whichever was imported first), the others (a script's own recipes) after them
    in the order they were registered."""
    ids = [rid for rid in dict.fromkeys(ids) if rid in _RECIPES]  # each once (a module may import another's)
    ordered = {rid: _RECIPES[rid] for rid in ids}
    ordered.update((rid, r) for rid, r in _RECIPES.items() if rid not in ordered)
    _RECIPES.clear()
    _RECIPES.update(ordered)
    _LOADED[:] = [tuple(ids)]


def loaded() -> bool:
    """Whether every declaration is loaded (``addon.load()``, or a first ``recipes()``/``get()``)."""
    return bool(_LOADED)


def declared() -> list[Recipe]:
    """The declarations' recipes (addon/recipes), loaded the first time, in their order: no script's own."""
    _load()
    return [_RECIPES[rid] for rid in _LOADED[0] if rid in _RECIPES]


def _load() -> None:
    if not _LOADED:
        import_module(DECLARATIONS).load()  # which calls declare()


def registered() -> list[Recipe]:
    """The recipes registered so far, loading no declaration."""
    return list(_RECIPES.values())


def recipes() -> list[Recipe]:
    """Every recipe: the declarations' (loaded the first time), then a script's own."""
    _load()
    return list(_RECIPES.values())


def get(recipe_id: str) -> Recipe:
    if recipe_id not in _RECIPES:
        _load()
    if recipe_id not in _RECIPES:
        raise KeyError(f"unknown recipe {recipe_id!r}; choices: {', '.join(_RECIPES) or 'none'}")
    return _RECIPES[recipe_id]
