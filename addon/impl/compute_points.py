"""ParticleFun's points as the e-book draws them: a constant size in pixels and alpha blended by life.

The URP Particles group (node_groups/compute.py, ``particles``) sizes each point from the active camera and the
render's width in pixels; the width reaches it through two drivers on its node ``WIDTH_NODE``, each of one
Context Property variable reading the active scene (resolution x, resolution percentage): no expression and no
function of ours, so a saved file renders the same without the add-on, and in whichever scene renders it.
The material blends (URP Particle Color mixes a Transparent BSDF by alpha): EEVEE sorts it as one blended
surface, Cycles traces the transparency.
"""

from __future__ import annotations

from ...node_groups import compute as specs

VARIABLE = "urp_render"  # the one variable of each of our drivers


def drive_render_width(group) -> None:
    """(Re)make the drivers of the group's render-width node; the group was just built, or is current (then
    its drivers are replaced by the same)."""
    node = group.nodes.get(specs.WIDTH_NODE)
    if node is None:
        return
    for index, path in specs.WIDTH_DRIVERS:
        data_path = f'nodes["{node.name}"].inputs[{index}].default_value'
        if group.animation_data is not None:
            for fc in [fc for fc in group.animation_data.drivers if fc.data_path == data_path]:
                group.animation_data.drivers.remove(fc)
        drv = group.driver_add(data_path).driver
        drv.type = "AVERAGE"  # the one variable's value: evaluated without Python
        var = drv.variables.new()
        var.name = VARIABLE
        var.type = "CONTEXT_PROP"
        var.targets[0].context_property = "ACTIVE_SCENE"
        var.targets[0].data_path = path


def blended(material) -> None:
    """EEVEE draws the particles' material alpha-blended (one sorted layer; the Transparent BSDF's share shows
    what lies behind), as Unity's alpha would; Cycles needs nothing more."""
    material.surface_render_method = "BLENDED"


def unshadowed(ob) -> None:
    """The points cast no shadow: Unity's RenderPrimitives draws them unlit with shadow casting off (RenderParams'
    default), and EEVEE 4.5 spends minutes on the shadows of 100,000 pixel-sized transparent spheres."""
    ob.visible_shadow = False
