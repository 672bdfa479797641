"""The toon recipes in Blender: two material recipes lit by the main sun, and the outline modifier."""

from __future__ import annotations

from ...node_groups import builder
from ...node_groups import toon as specs
from .. import applying, kinds, shading, stage
from ..recipes.toon import OUTLINE_HULL, OUTLINE_MATERIAL, OUTLINE_MODIFIER, TOON_RAMP, TOON_SIMPLE


def _demo(recipe):
    def build_demo(scene, params):
        shapes, ground = stage.demo_stage(scene)
        if recipe is OUTLINE_HULL:
            # As in the e-book's Simple Toon Shading scene: the outline is a second look over simple toon.
            applying.apply_recipe(TOON_SIMPLE, scene, shapes + [ground], TOON_SIMPLE.resolve())
            applying.apply_recipe(OUTLINE_HULL, scene, shapes, params)
        else:
            applying.apply_recipe(recipe, scene, shapes + [ground], params)

    return build_demo


def _outline_material(scene, ob, params):
    """The shell's material (one for every outlined object), drawn back faces only."""
    surface = builder.build_all(OUTLINE_HULL.groups())[1]
    mat, _node = shading.group_material(OUTLINE_MATERIAL, surface, OUTLINE_HULL.id, {"ALL": "Shader"})
    mat.use_backface_culling = True  # EEVEE and the viewport skip the shell's front side outright
    mat.use_backface_culling_shadow = True
    mat.use_transparent_shadow = True
    mat.surface_render_method = "DITHERED"
    mat.diffuse_color = (0.0, 0.0, 0.0, 1.0)
    return {"Material": mat}


BANDS_KEY = "urp_bands"  # on URP Toon Bands: the bands last written into its ramp


def bands_group():
    """Our URP Toon Bands group in the open file (found by its marker), or None."""
    return builder.find(specs.toon_bands())


def ramp_stops(ramp) -> list[tuple[float, tuple]]:
    """A Color Ramp's stops as (position, linear RGBA), in order."""
    return [(element.position, tuple(element.color)) for element in ramp.elements]


def _same_stops(a, b) -> bool:
    return len(a) == len(b) and all(abs(pa - pb) < 1e-6 and all(abs(x - y) < 1e-6 for x, y in zip(ca, cb))
                                    for (pa, ca), (pb, cb) in zip(a, b))


def _write_bands(scene, objects, params) -> str:
    """Write ``bands`` into the one ramp every Toon Ramp material reads: applying wins over an edit made in the
    node editor since (docs/recipes.md#toon_ramp). Runs after the materials, inside the apply's transaction."""
    group = bands_group()  # built with URP Toon Ramp, which nests it
    ramp = group.nodes["ramp"].color_ramp
    stops = specs.band_stops(params["bands"])  # checked by the recipe's validate before anything changed
    note = f", {len(stops)} bands"
    current = ramp_stops(ramp)
    if _same_stops(current, stops) and ramp.interpolation == "CONSTANT":
        group[BANDS_KEY] = params["bands"]
        return note  # unchanged: EEVEE keeps its compiled shaders
    try:
        last = specs.band_stops(group.get(BANDS_KEY, specs.DEFAULT_BANDS))
    except ValueError:  # not what we wrote: someone's edit
        last = None
    edited = last is None or not _same_stops(current, last) or ramp.interpolation != "CONSTANT"
    ramp.interpolation = "CONSTANT"
    elements = ramp.elements
    while len(elements) > 1:  # a ramp keeps at least one element
        elements.remove(elements[-1])
    elements[0].position, elements[0].color = stops[0]
    for position, color in stops[1:]:  # increasing positions: each new element goes last
        elements.new(position).color = color
    group[BANDS_KEY] = params["bands"]
    return (f"{note} written into {group.name}, which every Toon Ramp material shares"
            + ("; the ramp edited there is replaced" if edited else ""))


HOOKS = {
    TOON_SIMPLE.id: kinds.material(TOON_SIMPLE, light=True, needs=("Base Color",), build_demo=_demo(TOON_SIMPLE)),
    TOON_RAMP.id: kinds.material(TOON_RAMP, light=True, needs=("Base Color",),
                                 outputs={"EEVEE": "EEVEE", "CYCLES": "Cycles"}, configure=_write_bands,
                                 build_demo=_demo(TOON_RAMP)),
    OUTLINE_HULL.id: kinds.modifier(OUTLINE_HULL, OUTLINE_MODIFIER, inputs=_outline_material,
                                    summary=lambda params: f", thickness {params['thickness']:.3g}",
                                    build_demo=_demo(OUTLINE_HULL)),
}
