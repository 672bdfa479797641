"""Applying a recipe: every check, then the change, all or nothing; demos and bakes run the same way.

``apply_recipe`` is what the operator, the CLI, the gallery and the tests call; a recipe's own ``apply`` (its
Hooks, usually from ``addon/kinds.py``) runs inside its transaction.
"""

from __future__ import annotations

from contextlib import contextmanager

import bpy

from ..node_groups import builder
from . import editable, outputs
from .registry import ParamError, RecipeError


def require_meshes(objects) -> list:
    """The meshes among ``objects``, each one the recipe may change (``editable.require_objects``: not linked
    from a library, nor a library override that is not editable, nor its mesh), or a RecipeError."""
    meshes = [ob for ob in objects if ob is not None and ob.type == "MESH"]
    if not meshes:
        raise RecipeError("Select at least one mesh object")
    editable.require_objects(meshes)
    return meshes


def rendered_collections(scene) -> set:
    """Pointers of the collections whose objects render in ``scene`` (Blender's rule): reached from the scene's
    collection through collections none of which is Disabled in Renders, in a view layer that renders (Use for
    Rendering) where none of the path is Excluded. An object in any of them renders unless its own flag hides it."""
    shown = set()
    for layer in render_layers(scene):
        if layer.layer_collection is None:
            # A view layer Blender has not synced yet (a scene made a moment ago): it excludes nothing yet.
            stack = [scene.collection]
            while stack:
                collection = stack.pop()
                if collection.hide_render:
                    continue
                shown.add(collection.as_pointer())
                stack.extend(collection.children)
            continue
        stack = [layer.layer_collection]
        while stack:
            lc = stack.pop()
            if lc.exclude or lc.collection.hide_render:
                continue  # hides everything below it, whatever the children say
            shown.add(lc.collection.as_pointer())
            stack.extend(lc.children)
    return shown


def renders(ob, scene, shown: set | None = None) -> bool:
    """Whether ``ob`` shows in ``scene``'s render: its own Disable in Renders, every collection above it (nested),
    and the view layers' exclusions and render use, as Blender decides. The one rule for "does it render?" (main
    lights, decal receivers, probe bounds); ``shown`` (``rendered_collections(scene)``) saves recomputing it in a
    loop."""
    if ob is None or ob.hide_render:
        return False
    shown = rendered_collections(scene) if shown is None else shown
    return any(c.as_pointer() in shown for c in ob.users_collection)


def rendered(objects, scene) -> list:
    """The objects among ``objects`` that render in ``scene`` (``renders``), in order."""
    shown = rendered_collections(scene)
    return [ob for ob in objects if renders(ob, scene, shown)]


def file_targets(recipe, view_layer) -> list:
    """What a recipe applied to a whole file acts on (the CLI, the farm's copy) when no objects are named: nothing
    for a scene recipe that uses none, else the view layer's selected meshes, or every mesh when none is
    selected."""
    if recipe.target == "SCENE" and not recipe.hooks.uses_objects:
        return []
    meshes = [ob for ob in view_layer.objects if ob.type == "MESH"]
    return [ob for ob in meshes if ob.select_get()] or meshes


def require_inputs(group, names) -> None:
    """Refuse, before any change, a group that lacks an input the recipe sets (made by a newer add-on)."""
    have = {it.name for it in builder.interface_sockets(group, "INPUT")}
    missing = [n for n in names if n not in have]
    if missing:
        raise RecipeError(f"The node group {group.name!r} has no input {', '.join(map(repr, missing))}: it was made "
                          "by another version of the add-on. Update the add-on, or delete the group to rebuild it")


# Datablock collections a recipe may add to; objects first, so data they use is free when it is removed.
_ID_COLLECTIONS = ("objects", "scenes", "meshes", "materials", "node_groups", "lights", "cameras", "worlds",
                   "images", "collections", "textures", "curves", "pointclouds", "volumes", "lightprobes", "actions")


@contextmanager
def transaction(objects=(), view_layers=()):
    """All or nothing: if the body raises, the datablocks it made are removed, and the given objects' material
    slots and modifiers and the view layers' pass settings are put back, so a failed apply leaves the file as
    it was. Checks still come first: this is the safety net under them."""
    before = {name: {i.as_pointer() for i in getattr(bpy.data, name)} for name in _ID_COLLECTIONS}
    slots = [(ob, len(ob.data.materials), [s.material for s in ob.material_slots], [m.name for m in ob.modifiers])
             for ob in objects]
    passes = [(layer, {p.identifier: getattr(layer, p.identifier) for p in layer.bl_rna.properties
                       if p.identifier.startswith("use_pass_")}) for layer in view_layers]
    try:
        yield
    except BaseException:
        for ob, count, materials, modifiers in slots:
            for mod in [m for m in ob.modifiers if m.name not in modifiers]:
                ob.modifiers.remove(mod)
            while len(ob.data.materials) > count:
                ob.data.materials.pop()
            for slot, mat in zip(ob.material_slots, materials):
                slot.material = mat
        for layer, values in passes:
            for key, value in values.items():
                setattr(layer, key, value)
        for name in _ID_COLLECTIONS:
            coll = getattr(bpy.data, name)
            for made in [i for i in coll if i.as_pointer() not in before[name]]:
                coll.remove(made)
        raise


def require_objects(recipe, params) -> None:
    """OBJECT and COLLECTION parameters name datablocks that exist, objects of an accepted type (checked before
    any change)."""
    for p in recipe.params:
        if p.type == "COLLECTION" and params.get(p.id) and bpy.data.collections.get(params[p.id]) is None:
            raise ParamError(f"{p.name}: no collection named {params[p.id]!r}")
        if p.type != "OBJECT" or not params.get(p.id):
            continue
        ob = bpy.data.objects.get(params[p.id])
        if ob is None:
            raise ParamError(f"{p.name}: no object named {params[p.id]!r}")
        if p.object_types and ob.type not in p.object_types:
            raise ParamError(f"{p.name}: {ob.name!r} is a {ob.type.lower()}, not a "
                             f"{' or '.join(t.lower() for t in p.object_types)}")


def render_layers(scene) -> list:
    return [layer for layer in scene.view_layers if layer.use]


def copy_layer_visibility(source, target) -> None:
    """Exclude, holdout and indirect only of view layer ``source``'s collections onto ``target``'s (a view layer a
    recipe adds shows what the user's shows)."""
    pairs = [(source.layer_collection, target.layer_collection)]
    while pairs:
        a, b = pairs.pop()
        for ca in a.children:
            cb = b.children.get(ca.name)
            if cb is not None:
                cb.exclude, cb.holdout, cb.indirect_only = ca.exclude, ca.holdout, ca.indirect_only
                pairs.append((ca, cb))


def apply_recipe(recipe, scene, objects, params) -> str:
    """Apply ``recipe`` with checked ``params`` (from ``recipe.resolve``): every check, then the change, all or
    nothing. Object recipes take the meshes among ``objects``; scene recipes ignore them, except one that goes on
    them (``Hooks.uses_objects``: the decal), which gets the meshes among them, if any."""
    require_objects(recipe, params)
    outputs.require_recipe(recipe, params)  # an output parameter's file is none the run reads
    editable.require(scene, "The scene", "the recipe's changes to it")
    hooks = recipe.hooks
    if recipe.target == "OBJECTS":
        targets = require_meshes(objects)
    else:
        targets = require_meshes(objects) if hooks.uses_objects and any(ob.type == "MESH" for ob in objects) else []
    layers = render_layers(scene) if hooks.passes else []
    # Our groups edited by hand are rebuilt by the apply: say so, since the edit is gone.
    edited = [spec.name for spec in recipe.groups()
              if (group := builder.find(spec)) is not None and builder.status(group, spec) == "modified"]
    with transaction(targets, layers):
        for layer in layers:
            for name in hooks.passes:
                setattr(layer, name, True)
        message = hooks.apply(scene, targets, params)
    if edited:
        message += f"; rebuilt the edited node group(s) {', '.join(edited)} from the add-on's spec"
    return message


def build_demo(recipe, scene, params) -> None:
    """Fill ``scene`` with the recipe's demo; on failure nothing it made is left behind."""
    with transaction():
        recipe.hooks.build_demo(scene, params)


def create_demo_scene(recipe, params, name: str):
    """A new scene holding the recipe's demo; on failure the scene and all it made are removed."""
    with transaction():
        scene = bpy.data.scenes.new(name)
        recipe.hooks.build_demo(scene, params)
    return scene


def run_bake(recipe, scene, params, report=print) -> None:
    """Run a recipe's bake to the end outside the UI, one progress line per step (background mode, CLI)."""
    steps = recipe.hooks.bake(scene, params)
    try:
        for done, total, text in steps:
            report(f"[{done}/{total}] {text}")
    finally:
        steps.close()
