"""Chapter "Toon and outline shading": simple toon, toon with light colour and shadows, inverted-hull outline.

Parameters come from the groups' inputs (node_groups/toon.py): names, defaults, ranges and tooltips are written
there once.
"""

from __future__ import annotations

from types import SimpleNamespace

from ...node_groups import toon as specs
from ..registry import Recipe, register_recipe

CHAPTER = "Toon and outline shading"


def _build(recipe):
    from ...node_groups import builder

    return builder.build_all(recipe.groups())


def _toon_apply(recipe_id, outputs):
    def apply(scene, objects, params):
        from .. import kit

        recipe = RECIPES[recipe_id]
        spec = recipe.groups()[0]
        title = spec.name
        light = [name for name in kit.LIGHT_INPUTS if name in [s.name for s in spec.inputs]]
        # Every check comes before the first change.
        sun = kit.require_main_light(scene)
        values = recipe.socket_values(params)
        (group,) = _build(recipe)
        kit.require_inputs(group, ["Base Color", *values, *light])

        def make(source):
            name = kit.material_name(title, source)
            mat, node = kit.group_material(name, group, recipe_id, outputs, source)
            kit.set_inputs(node, values)
            kit.bind_main_light(mat.node_tree, node, sun, *(n if n in light else None for n in kit.LIGHT_INPUTS))
            return mat

        made = kit.replace_materials(objects, make)
        return f"{title}: {len(objects)} object(s), {len(made)} material(s), lit by {sun.name}"

    return apply


def _demo(recipe_id):
    def build_demo(scene, params):
        from .. import kit

        shapes, ground = kit.demo_stage(scene)
        if recipe_id == "outline_hull":
            # As in the e-book's Simple Toon Shading scene: the outline is a second look over simple toon.
            kit.apply_recipe(TOON_SIMPLE, scene, shapes + [ground], TOON_SIMPLE.resolve())
            kit.apply_recipe(OUTLINE_HULL, scene, shapes, params)
        else:
            kit.apply_recipe(RECIPES[recipe_id], scene, shapes + [ground], params)

    return build_demo


TOON_SIMPLE = register_recipe(
    Recipe(
        "toon_simple",
        "Simple Toon",
        f"{CHAPTER} > Simple toon shading",
        "Lambert term of the main light remapped from [-1, 1] to [1, 0] and rounded to Shades steps, "
        "times the base colour or texture (Unity: Main Light Direction, Dot Product, Remap, Round)",
        ("eevee", "cycles"),
        specs=(specs.toon_simple,),
        skip=("Base Color",),
        apply=_toon_apply("toon_simple", {"ALL": "Shader"}),
        build_demo=_demo("toon_simple"),
    )
)


def _ramp_rule(params):
    if params["mid_threshold"] >= params["lit_threshold"]:
        raise ValueError(f"mid_threshold ({params['mid_threshold']:.3g}) must be below lit_threshold "
                         f"({params['lit_threshold']:.3g})")


TOON_RAMP = register_recipe(
    Recipe(
        "toon_ramp",
        "Toon Ramp",
        f"{CHAPTER} > Toon shading",
        "Base colour × main light colour × a stepped three-band ramp of shadow × clamp(N·L); "
        "cast shadows fall in the darkest band (Unity: Main Light subgraph + Sample Gradient)",
        ("eevee", "cycles"),
        specs=(specs.toon_ramp,),
        skip=("Base Color", "Light Color"),
        hooks=SimpleNamespace(validate=_ramp_rule),
        apply=_toon_apply("toon_ramp", {"EEVEE": "EEVEE", "CYCLES": "Cycles"}),
        build_demo=_demo("toon_ramp"),
    )
)


OUTLINE_MODIFIER = "URP Outline"
OUTLINE_MATERIAL = "URP Outline"


def _outline_material(surface_group):
    from .. import kit

    mat, _node = kit.group_material(OUTLINE_MATERIAL, surface_group, "outline_hull", {"ALL": "Shader"})
    mat.use_backface_culling = True  # EEVEE and the viewport skip the shell's front side outright
    mat.use_backface_culling_shadow = True
    mat.use_transparent_shadow = True
    mat.surface_render_method = "DITHERED"
    mat.diffuse_color = (0.0, 0.0, 0.0, 1.0)
    return mat


def _outline_apply(scene, objects, params):
    from .. import kit

    hull, surface = _build(OUTLINE_HULL)
    kit.require_inputs(hull, ["Thickness", "Color", "Material"])
    mat = _outline_material(surface)
    values = OUTLINE_HULL.socket_values(params)
    values["Material"] = mat
    for ob in objects:
        kit.group_modifier(ob, hull, OUTLINE_MODIFIER, values)
    return f"URP Outline: {len(objects)} object(s), thickness {params['thickness']:.3g}"


OUTLINE_HULL = register_recipe(
    Recipe(
        "outline_hull",
        "Outline (Inverted Hull)",
        f"{CHAPTER} > Simple toon shading > Outlining",
        "A shell pushed out along the vertex normals by Thickness, drawn back faces only in the outline "
        "colour (Unity: VertexOutline second material, Render Face Back); the mesh data is left untouched",
        ("eevee", "cycles"),
        specs=(specs.outline_hull, specs.outline_surface),
        apply=_outline_apply,
        build_demo=_demo("outline_hull"),
    )
)

RECIPES = {r.id: r for r in (TOON_SIMPLE, TOON_RAMP, OUTLINE_HULL)}
