"""Scene.urp: one settings group per recipe, generated from the registry, used by the panel and operators."""

import bpy

from . import registry


def _class_name(recipe_id: str, suffix: str) -> str:
    return "URP" + "".join(part.title() for part in recipe_id.split("_")) + suffix


def bpy_property(param: registry.Param):
    """The bpy property for a registry parameter (shared by settings groups and operator redo panels)."""
    common = dict(name=param.name, description=param.description, default=param.default)
    if param.type == "INT":
        return bpy.props.IntProperty(min=int(param.min), max=int(param.max), **common)
    if param.type == "FLOAT":
        return bpy.props.FloatProperty(
            min=param.min, max=param.max, subtype=param.subtype, precision=3, step=1, **common
        )
    if param.type == "BOOL":
        return bpy.props.BoolProperty(**common)
    if param.type == "COLOR":
        return bpy.props.FloatVectorProperty(subtype="COLOR", size=3, min=0.0, max=1.0, **common)
    raise TypeError(f"parameter type {param.type!r}")


def settings_class(recipe: registry.Recipe):
    annotations = {p.id: bpy_property(p) for p in recipe.params}
    return type(
        _class_name(recipe.id, "Settings"),
        (bpy.types.PropertyGroup,),
        {"__annotations__": annotations, "__doc__": f"Settings of the {recipe.title} recipe"},
    )


def values_of(settings, recipe: registry.Recipe) -> dict:
    out = {}
    for p in recipe.params:
        value = getattr(settings, p.id)
        out[p.id] = tuple(value) if p.type == "COLOR" else value
    return out


classes = []


def register():
    per_recipe = [settings_class(r) for r in registry.recipes()]
    scene_settings = type(
        "URPSceneSettings",
        (bpy.types.PropertyGroup,),
        {
            "__annotations__": {
                r.id: bpy.props.PointerProperty(type=cls, name=r.title)
                for r, cls in zip(registry.recipes(), per_recipe)
            },
            "__doc__": "URP Cookbook settings of this scene",
        },
    )
    classes[:] = per_recipe + [scene_settings]
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.urp = bpy.props.PointerProperty(type=scene_settings, name="URP Cookbook")


def unregister():
    del bpy.types.Scene.urp
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
    classes.clear()
