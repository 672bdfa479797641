"""Recipe kinds: the common apply (and clear) of each kind of recipe, so a recipe of a known kind is a short
declaration plus only what is its own.

    material     one URP material per original material of the selected meshes, from the recipe's first group
    compositor   one group node in the scene's compositor chain, at its URP stage, fed by render passes or images
    modifier     a geometry-nodes modifier running the recipe's group on each selected mesh
    scene        a recipe that adds its own marked things to the scene, and a Clear that removes them

Each returns the recipe's ``Hooks``. The functions a recipe passes in get checked parameters; those named
``finish`` and ``configure`` run inside the apply's transaction, after every check.
"""

from __future__ import annotations

from typing import Callable

from ..node_groups import builder
from . import applying, compositor, shading
from .registry import Hooks, Params, Recipe


def _summary(summary, params) -> str:
    return summary(params) if summary else ""


def material(recipe: Recipe, *, build_demo: Callable, outputs: dict[str, str] | None = None, light: bool = False,
             prepare: Callable[[Params], Params] | None = None, finish: Callable | None = None,
             configure: Callable | None = None, summary: Callable[[Params], str] | None = None,
             needs: tuple[str, ...] = (), **hooks) -> Hooks:
    """A material recipe. ``outputs``: Material Output target -> group output ('ALL': 'Shader' by default).

    ``light``: the group's Light Direction / Light Color inputs are driven by the main sun (required).
    ``prepare(params)``: the values to use (a preset filled in). ``finish(material, node, params)``: the
    recipe's own touches on each material. ``configure(scene, objects, params) -> str``: scene or object
    settings after the materials, returning a note for the report. ``summary(params) -> str``: more report.
    ``needs``: group inputs without a parameter that the recipe's materials use (e.g. Base Color).
    """
    outputs = outputs or {"ALL": "Shader"}

    def apply(scene, objects, params):
        params = prepare(params) if prepare else params
        group = builder.build_all(recipe.groups_for(params))[0]  # the groups these values use (a method's)
        title = group.name
        values = recipe.socket_values(params)
        names = [s.name for s in recipe.groups()[0].inputs]
        light_inputs = [n for n in shading.LIGHT_INPUTS if light and n in names]
        # Every check before the first change.
        sun = shading.require_main_light(scene) if light else None
        applying.require_inputs(group, [*needs, *values, *light_inputs])

        def make(source):
            mat, node = shading.group_material(shading.material_name(title, source), group, recipe.id, outputs,
                                               source)
            if finish:
                finish(mat, node, params)
            shading.set_inputs(node, values)
            if sun is not None:
                shading.bind_main_light(mat.node_tree, node, sun,
                                        *(n if n in light_inputs else None for n in shading.LIGHT_INPUTS))
            return mat

        made = shading.replace_materials(objects, make)
        note = configure(scene, objects, params) if configure else ""
        lit = f", lit by {sun.name}" if sun is not None else ""
        return (f"{title}: {len(objects)} object(s), {len(made)} material(s){lit}{_summary(summary, params)}"
                f"{note or ''}")

    return Hooks(apply, build_demo, **hooks)


def _linked_only(recipe: Recipe, inputs, what: str) -> None:
    """The rule that keeps pass and image inputs out of the parameters: an input the apply links is one of the
    group's ``linked_inputs`` (``hide_value``), so no parameter comes from it. A TypeError (a declaration's bug)."""
    linked = {s.name for s in recipe.groups()[0].linked_inputs()}
    wrong = [name for name in inputs if name not in linked]
    if wrong:
        raise TypeError(f"recipe {recipe.id}: {what} inputs {wrong} of {recipe.groups()[0].name} need hide_value "
                        "(an input to link is no parameter)")


def compositor_stage(recipe: Recipe, stage: str, *, build_demo: Callable, passes: dict[str, str] | None = None,
                     images: Callable[[Params], dict] | None = None, finish: Callable | None = None,
                     summary: Callable[[Params], str] | None = None, view_passes: tuple[str, ...] = (),
                     clear: Callable | None = None, needs: tuple[str, ...] = (),
                     group: Callable[[Params], object] | None = None, **hooks) -> Hooks:
    """A post-processing recipe: the recipe's group as one node of the compositor chain at ``stage`` (one of
    ``compositor.STAGES``), its parameters on the node's inputs.

    ``passes``: group input -> render pass linked to it (an input with ``hide_value``: no parameter comes from
    it); ``view_passes``: the view-layer settings that make
    those passes (turned on with the apply). ``images(params) -> {group input: image}`` (checks first: it may
    raise RecipeError). ``finish(scene, node, params) -> str``: the recipe's own settings, a note for the
    report. ``clear(scene)``: more to remove than the node. Clear takes the node out and relinks the chain.
    ``needs``: group inputs without a parameter that ``finish`` sets. ``group(params) -> GroupSpec``: the group
    built for these values instead of the recipe's first (a variant holding only what they use: the compositor
    evaluates every linked node).
    """
    passes = passes or {}
    _linked_only(recipe, passes, "render pass")

    def apply(scene, objects, params):
        compositor.check(scene)  # a linked tree or a loop of our nodes: refused before anything changes
        sources = images(params) if images else {}  # every check on the recipe's files comes first
        _linked_only(recipe, sources, "image")
        (built,) = builder.build_all([group(params)] if group else recipe.groups_for(params))
        values = recipe.socket_values(params)
        applying.require_inputs(built, ["Image", *needs, *passes, *sources, *values])
        node = compositor.place(scene, recipe.id, built, compositor.STAGES[stage], passes=passes, images=sources)
        shading.set_inputs(node, values)
        note = finish(scene, node, params) if finish else ""
        return f"{built.name}{_summary(summary, params)}{note or ''}"

    def remove(scene):
        compositor.remove(scene, recipe.id)
        if clear:
            clear(scene)

    return Hooks(apply, build_demo, passes=tuple(view_passes), clear=remove, **hooks)


def modifier(recipe: Recipe, name: str, *, build_demo: Callable, inputs: Callable | None = None,
             check: Callable | None = None, configure: Callable | None = None,
             summary: Callable[[Params], str] | None = None, **hooks) -> Hooks:
    """A geometry-nodes recipe: a modifier ``name`` running the recipe's first group on each selected mesh (the
    one already running it is reused, whatever the user renamed it to).

    ``check(scene, objects, params)``: the recipe's own refusals (RecipeError), before any change.
    ``inputs(scene, ob, params) -> {group input: value}``: inputs with no parameter (objects, materials), per
    object. ``configure(scene, objects, params) -> str``: more after the modifiers, a note for the report.
    """

    def apply(scene, objects, params):
        if check:
            check(scene, objects, params)
        group = builder.build_all(recipe.groups_for(params))[0]
        values = recipe.socket_values(params)
        extra = {ob.name: inputs(scene, ob, params) for ob in objects} if inputs else {}
        applying.require_inputs(group, [*values, *(next(iter(extra.values()), {}))])
        for ob in objects:
            shading.group_modifier(ob, group, name, {**values, **extra.get(ob.name, {})})
        note = configure(scene, objects, params) if configure else ""
        return f"{group.name}: {len(objects)} object(s){_summary(summary, params)}{note or ''}"

    return Hooks(apply, build_demo, **hooks)


def scene(recipe: Recipe, *, apply: Callable, build_demo: Callable, clear: Callable, **hooks) -> Hooks:
    """A scene recipe: its apply adds things it marks as its own (``ownership.mark``); Clear removes them.

    The kind's part is the contract, checked here: a scene recipe always has a Clear.
    """
    if recipe.target != "SCENE":
        raise TypeError(f"recipe {recipe.id}: a scene recipe has target SCENE, not {recipe.target}")
    return Hooks(apply, build_demo, clear=clear, **hooks)
