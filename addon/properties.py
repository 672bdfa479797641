"""Scene.urp: one settings group per recipe, generated from the registry, used by the panel and operators.

``Scene.urp`` (``URPSceneSettings``) is registered with the add-on; a recipe's own group (``Scene.urp.<recipe
id>``) is registered when it is first used (``add``): when its sidebar section first opens, when its Apply
operator is registered, or when something reads ``scene.urp.<recipe id>`` (a script, the farm, a handler). The
values a saved file holds are Blender's ID properties of the scene, kept whether the group is registered or not,
so a file saved with a recipe's settings shows them again once that recipe is registered.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import bpy

from . import catalogue

if TYPE_CHECKING:
    from . import registry


def _class_name(recipe_id: str, suffix: str) -> str:
    return "URP" + "".join(part.title() for part in recipe_id.split("_")) + suffix


def _object_poll(param):
    def poll(self, ob):
        return not param.object_types or ob.type in param.object_types

    return poll


def _object_search(param):
    def search(self, context, edit_text):
        return [ob.name for ob in bpy.data.objects
                if (not param.object_types or ob.type in param.object_types) and edit_text.lower() in ob.name.lower()]

    return search


def _collection_search(self, context, edit_text):
    return [c.name for c in bpy.data.collections if edit_text.lower() in c.name.lower()]


def _soft(param, cast=float) -> dict:
    """The parameter's range as a soft range (sliders and dragging stay in it): the property has no hard range,
    so Blender never clamps a value silently, and ``Param.coerce`` refuses one outside the range with its
    message (the CLI's), in the operators and wherever the sidebar's values are read (``scene_params``)."""
    return {k: cast(v) for k, v in (("soft_min", param.min), ("soft_max", param.max)) if v is not None}


def bpy_property(param: registry.Param, operator: bool = False):
    """The bpy property for a registry parameter (or a catalogue entry's, ``addon/catalogue.py``: the same
    fields), for a settings group or (``operator``) a redo panel.

    Operators cannot hold ID pointers, so an OBJECT parameter is an object picker in the panel and a searchable
    name in the redo panel. Ranges are soft ranges (``_soft``): values are checked, not clamped.
    """
    common = dict(name=param.name, description=param.description)
    kind = param.type
    if kind == "INT":
        return bpy.props.IntProperty(default=param.default, **_soft(param, int), **common)
    if kind == "FLOAT":
        return bpy.props.FloatProperty(default=param.default, subtype=param.subtype, precision=3, step=1,
                                       **_soft(param), **common)
    if kind == "BOOL":
        return bpy.props.BoolProperty(default=param.default, **common)
    if kind == "COLOR":
        return bpy.props.FloatVectorProperty(default=param.default, subtype="COLOR", size=3, soft_min=0.0,
                                             soft_max=1.0, **common)
    if kind == "VECTOR":
        return bpy.props.FloatVectorProperty(default=param.default, subtype=param.subtype, size=3, precision=3,
                                             step=1, **_soft(param), **common)
    if kind == "ENUM":
        return bpy.props.EnumProperty(items=[tuple(c) for c in param.choices], default=param.default, **common)
    if kind == "PATH":
        return bpy.props.StringProperty(default=param.default, subtype="FILE_PATH", **common)
    if kind == "STRING":
        return bpy.props.StringProperty(default=param.default, **common)
    if kind == "OBJECT":
        if operator:
            return bpy.props.StringProperty(default=param.default, search=_object_search(param), **common)
        return bpy.props.PointerProperty(type=bpy.types.Object, poll=_object_poll(param), **common)
    if kind == "COLLECTION":
        if operator:
            return bpy.props.StringProperty(default=param.default, search=_collection_search, **common)
        return bpy.props.PointerProperty(type=bpy.types.Collection, **common)
    raise TypeError(f"parameter type {kind!r}")


def settings_class(recipe: registry.Recipe):
    """The settings group of a recipe (or of its catalogue entry: only its id, title and params are read)."""
    annotations = {p.id: bpy_property(p) for p in recipe.params}
    return type(
        _class_name(recipe.id, "Settings"),
        (bpy.types.PropertyGroup,),
        {"__annotations__": annotations, "__doc__": f"Settings of the {recipe.title} recipe"},
    )


# Blender's float properties hold 32-bit floats and clamp what they are given to this: an infinity typed into a
# field, or passed to an operator, arrives as it.
FLOAT_MAX = 3.4028234663852886e38


def _unclamped(value: float) -> float:
    """The value the user gave: ±inf for the ±FLOAT_MAX Blender stored it as, so it is refused as not finite."""
    return math.copysign(math.inf, value) if abs(value) >= FLOAT_MAX else value


def values_of(settings, recipe: registry.Recipe) -> dict:
    """Parameter values held by a settings group or an operator, as ``recipe.resolve`` takes them."""
    from .registry import ID_TYPES  # loaded with the recipe: not when enabling

    out = {}
    for p in recipe.params:
        value = getattr(settings, p.id)
        if p.type == "FLOAT":
            value = _unclamped(value)
        elif p.type in ("COLOR", "VECTOR"):
            value = tuple(_unclamped(v) for v in value)
        elif p.type in ID_TYPES and not isinstance(value, str):
            value = value.name if value is not None else ""
        out[p.id] = value
    return out


def store(settings, recipe: registry.Recipe, params: dict) -> None:
    """Write checked parameter values (``Recipe.resolve``'s) into a settings group: the reverse of ``values_of``,
    datablock names as pointers."""
    from .registry import ID_TYPES

    for p in recipe.params:
        value = params[p.id]
        if p.type in ID_TYPES:
            value = getattr(bpy.data, ID_TYPES[p.type]).get(value) if value else None
        setattr(settings, p.id, value)


def base_dir():
    """Folder of the saved .blend, for PATH parameters written Blender's relative way (//file.cube)."""
    return bpy.path.abspath("//") if bpy.data.filepath else None


def scene_params(context, recipe: registry.Recipe) -> dict:
    """The recipe's checked parameters from the scene's sidebar settings (defaults where it has none)."""
    settings = getattr(context.scene.urp, recipe.id, None) if hasattr(context.scene, "urp") else None
    return recipe.resolve(values_of(settings, recipe) if settings else None, base_dir(), given=())  # a panel's


def set_values(target, settings, recipe: registry.Recipe, only_unset: bool = False) -> None:
    """Copy a settings group's values onto an operator (``target``), OBJECT pointers as names."""
    for p, value in values_of(settings, recipe).items():
        if only_unset and target.is_property_set(p):
            continue
        setattr(target, p, value)


_SCENE: list = []  # the registered URPSceneSettings
_ADDED: dict = {}  # recipe id -> its registered settings group
_KNOWN: dict = {}  # recipe id -> its catalogue entry, for the recipes of the enabled add-on


def _missing(self, name):
    """``scene.urp.<recipe id>`` before that recipe's group is registered: registered now, on first use. Where
    Blender allows no registering (a panel's draw) it stays missing: the sidebar registers it from a timer."""
    entry = _KNOWN.get(name)
    if entry is None or name in _ADDED:
        raise AttributeError(f"'URPSceneSettings' object has no attribute {name!r}")
    try:
        add(entry)
    except (RuntimeError, AttributeError):  # Blender's read-only state (drawing): not now
        raise AttributeError(f"{name!r}: the recipe's settings are not registered yet") from None
    return getattr(self, name)


def has(recipe_id: str) -> bool:
    """Whether the recipe's settings group is registered."""
    return recipe_id in _ADDED


def add(entry) -> None:
    """Register a recipe's settings group (its catalogue entry's, or a Recipe's) as ``Scene.urp.<id>``, once."""
    if entry.id in _ADDED or not _SCENE:
        return
    cls = settings_class(entry)
    bpy.utils.register_class(cls)
    try:
        setattr(_SCENE[0], entry.id, bpy.props.PointerProperty(type=cls, name=entry.title))
    except BaseException:
        bpy.utils.unregister_class(cls)
        raise
    _ADDED[entry.id] = cls


def register():
    # No recipe's group yet: each is added on first use (``add``), from plain catalogue data (no declaration).
    scene_settings = type(
        "URPSceneSettings",
        (bpy.types.PropertyGroup,),
        {"__doc__": "URP Cookbook settings of this scene", "__getattr__": _missing},
    )
    bpy.utils.register_class(scene_settings)
    _SCENE[:] = [scene_settings]
    _KNOWN.clear()
    _KNOWN.update((e.id, e) for e in catalogue.entries())
    bpy.types.Scene.urp = bpy.props.PointerProperty(type=scene_settings, name="URP Cookbook")


def unregister():
    del bpy.types.Scene.urp
    for cls in _SCENE:
        bpy.utils.unregister_class(cls)
    for cls in reversed(list(_ADDED.values())):
        bpy.utils.unregister_class(cls)
    _SCENE.clear()
    _ADDED.clear()
    _KNOWN.clear()
