"""Chapter "Toon and outline shading": simple toon, toon with light colour and shadows, inverted-hull outline."""

from __future__ import annotations

from ..registry import Param, Recipe, RecipeError, register_recipe

CHAPTER = "Toon and outline shading"


def _specs():
    from ...node_groups import toon

    return toon


def _build(spec_name):
    from ...node_groups import builder

    return builder.build(getattr(_specs(), spec_name)())


def _set_inputs(node, values: dict):
    for name, value in values.items():
        sock = node.inputs[name]
        if sock.type == "RGBA" and len(value) == 3:
            value = (*value, 1.0)
        sock.default_value = value


def _toon_apply(recipe_id, title, spec_name, outputs, inputs_of):
    def apply(scene, objects, params):
        from .. import kit

        # Every check comes before the first change.
        meshes = kit.require_meshes(objects)
        sun = kit.require_main_light(scene)
        values = inputs_of(params)
        group = _build(spec_name)

        def make(source):
            name = f"{source.name} ({title})" if source is not None else title
            mat, node = kit.group_material(name, group, recipe_id, outputs, source)
            _set_inputs(node, values)
            kit.bind_main_light(mat.node_tree, node, sun, *(n if n in node.inputs else None for n in kit.LIGHT_INPUTS))
            return mat

        made = kit.replace_materials(meshes, make)
        return f"{title}: {len(meshes)} object(s), {len(made)} material(s), lit by {sun.name}"

    return apply


def _demo(recipe_id, outline=False):
    def build_demo(scene, params):
        from .. import kit
        from ..registry import get

        shapes, ground = kit.demo_stage(scene)
        if outline:
            # As in the e-book's Simple Toon Shading scene: the outline is a second look over simple toon.
            get("toon_simple").apply(scene, shapes + [ground], get("toon_simple").resolve())
            get(recipe_id).apply(scene, shapes, params)
        else:
            get(recipe_id).apply(scene, shapes + [ground], params)

    return build_demo


TOON_SIMPLE = register_recipe(
    Recipe(
        id="toon_simple",
        title="Simple Toon",
        chapter=f"{CHAPTER} > Simple toon shading",
        description="Lambert term of the main light remapped from [-1, 1] to [1, 0] and rounded to Shades steps, "
        "times the base colour or texture (Unity: Main Light Direction, Dot Product, Remap, Round)",
        engines=("eevee", "cycles"),
        params=(
            Param("shades", "Shades", "INT", 3, 1, 32, "Number of lit brightness steps (Unity: Shades)"),
        ),
        apply=_toon_apply(
            "toon_simple",
            "URP Toon Simple",
            "toon_simple",
            {"ALL": "Shader"},
            lambda p: {"Shades": p["shades"]},
        ),
        build_demo=_demo("toon_simple"),
        groups=lambda: [_specs().toon_simple()],
    )
)


def _ramp_inputs(p):
    if p["mid_threshold"] >= p["lit_threshold"]:
        raise RecipeError(
            f"Mid Threshold ({p['mid_threshold']:.3g}) must be below Lit Threshold ({p['lit_threshold']:.3g})"
        )
    return {
        "Shadow Value": p["shadow_value"],
        "Mid Threshold": p["mid_threshold"],
        "Mid Value": p["mid_value"],
        "Lit Threshold": p["lit_threshold"],
        "Lit Value": p["lit_value"],
    }


TOON_RAMP = register_recipe(
    Recipe(
        id="toon_ramp",
        title="Toon Ramp",
        chapter=f"{CHAPTER} > Toon shading",
        description="Base colour × main light colour × a stepped three-band ramp of shadow × clamp(N·L); "
        "cast shadows fall in the darkest band (Unity: Main Light subgraph + Sample Gradient)",
        engines=("eevee", "cycles"),
        params=(
            Param("shadow_value", "Shadow Value", "FLOAT", 0.094, 0.0, 1.0, "Darkest band, also in shadow", "FACTOR"),
            Param("mid_threshold", "Mid Threshold", "FLOAT", 0.118, 0.0, 1.0, "Light level starting the middle band",
                  "FACTOR"),
            Param("mid_value", "Mid Value", "FLOAT", 0.604, 0.0, 1.0, "Middle band", "FACTOR"),
            Param("lit_threshold", "Lit Threshold", "FLOAT", 0.656, 0.0, 1.0, "Light level starting the lit band",
                  "FACTOR"),
            Param("lit_value", "Lit Value", "FLOAT", 1.0, 0.0, 1.0, "Lit band", "FACTOR"),
        ),
        apply=_toon_apply(
            "toon_ramp",
            "URP Toon Ramp",
            "toon_ramp",
            {"EEVEE": "EEVEE", "CYCLES": "Cycles"},
            _ramp_inputs,
        ),
        build_demo=_demo("toon_ramp"),
        groups=lambda: [_specs().toon_ramp()],
    )
)


OUTLINE_MODIFIER = "URP Outline"
OUTLINE_MATERIAL = "URP Outline"


def _outline_material(surface_group):
    import bpy

    from .. import kit

    mat, _node = kit.group_material(OUTLINE_MATERIAL, surface_group, "outline_hull", {"ALL": "Shader"})
    mat.use_backface_culling = True  # EEVEE and the viewport skip the shell's front side outright
    mat.use_backface_culling_shadow = True
    mat.use_transparent_shadow = True
    mat.surface_render_method = "DITHERED"
    mat.diffuse_color = (0.0, 0.0, 0.0, 1.0)
    return bpy.data.materials[mat.name]


def _modifier_input(mod, name):
    for item in mod.node_group.interface.items_tree:
        if item.item_type == "SOCKET" and item.in_out == "INPUT" and item.name == name:
            return item.identifier
    raise KeyError(name)


def _outline_apply(scene, objects, params):
    from .. import kit

    meshes = kit.require_meshes(objects)
    hull = _build("outline_hull")
    surface = _build("outline_surface")
    mat = _outline_material(surface)
    for ob in meshes:
        mod = ob.modifiers.get(OUTLINE_MODIFIER)
        if mod is None or mod.type != "NODES":
            mod = ob.modifiers.new(OUTLINE_MODIFIER, "NODES")
        mod.node_group = hull
        mod[_modifier_input(mod, "Thickness")] = float(params["thickness"])
        mod[_modifier_input(mod, "Color")] = (*params["color"], 1.0)
        mod[_modifier_input(mod, "Material")] = mat
        ob.update_tag()
    return f"URP Outline: {len(meshes)} object(s), thickness {params['thickness']:.3g}"


OUTLINE_HULL = register_recipe(
    Recipe(
        id="outline_hull",
        title="Outline (Inverted Hull)",
        chapter=f"{CHAPTER} > Simple toon shading > Outlining",
        description="A shell pushed out along the vertex normals by Thickness, drawn back faces only in the outline "
        "colour (Unity: VertexOutline second material, Render Face Back); the mesh data is left untouched",
        engines=("eevee", "cycles"),
        params=(
            Param("thickness", "Thickness", "FLOAT", 0.02, 0.0, 10.0, "Outline width in object units", "DISTANCE"),
            Param("color", "Color", "COLOR", (0.0, 0.0, 0.0), description="Outline colour"),
        ),
        apply=_outline_apply,
        build_demo=_demo("outline_hull", outline=True),
        groups=lambda: [_specs().outline_hull(), _specs().outline_surface()],
    )
)
