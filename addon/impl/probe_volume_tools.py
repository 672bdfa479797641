"""The probe volume recipe's operators: a denser local volume around the selection, and the scenario switch."""
# No `from __future__ import annotations` here: Blender evaluates a registered class's string annotations (about
# 0.15 ms a class when the add-on is enabled).

import bpy

from .. import catalogue, properties
from ..base import RecipeError, Tools

RECIPE = "probe_volume"
# The scenarios, as the recipe's Scenario parameter lists them: read from the recipe catalogue, so registering
# the add-on imports no declaration.
SCENARIOS = catalogue.choices(RECIPE, "scenario")


def _declaration():
    """The probe volume recipe's declaration module, imported on first use."""
    from ..recipes import probe_volume

    return probe_volume


class URP_OT_add_local_probe_volume(bpy.types.Operator):
    """Add a denser probe volume around the selected meshes, in every scenario; it wins over the global volume
    inside (Unity: a Local Adaptive Probe Volume with Override Probe Spacing)"""

    bl_idname = "urp.add_local_probe_volume"
    bl_label = "Add Local Probe Volume"
    bl_options = {"REGISTER", "UNDO"}
    urp_icon = "LIGHTPROBE_VOLUME"

    @classmethod
    def poll(cls, context):
        if not any(ob.type == "MESH" for ob in context.selected_objects):
            cls.poll_message_set("Select the meshes the local volume should surround")
            return False
        return True

    def execute(self, context):
        try:
            recipe = _declaration().PROBE_VOLUME
            params = properties.scene_params(context, recipe)
            message = recipe.implementation.add_local(context.scene, context.selected_objects, params)
        except (RecipeError, ValueError) as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, message)
        return {"FINISHED"}


class URP_OT_set_lighting_scenario(bpy.types.Operator):
    """Show a lighting scenario's baked probes, lights and world, without baking (Unity: the active Lighting
    Scenario)"""

    bl_idname = "urp.set_lighting_scenario"
    bl_label = "Set Lighting Scenario"
    bl_options = {"REGISTER", "UNDO"}
    urp_icon = "LIGHT_SUN"

    scenario: bpy.props.EnumProperty(name="Scenario", items=SCENARIOS, description="The scenario to show")

    def execute(self, context):
        _declaration().PROBE_VOLUME.implementation.set_scenario(context.scene, self.scenario)
        self.report({"INFO"}, f"Lighting scenario: {self.scenario.title()}")
        return {"FINISHED"}


class URP_OT_assign_lighting_scenario(bpy.types.Operator):
    """Make the selected lights light only one scenario, or every scenario again (they are shown and hidden
    with it, and baked into its probes only)"""

    bl_idname = "urp.assign_lighting_scenario"
    bl_label = "Assign Lights to Scenario"
    bl_options = {"REGISTER", "UNDO"}
    urp_icon = "LIGHT"

    scenario: bpy.props.EnumProperty(
        name="Scenario", items=(*SCENARIOS, ("ALL", "All Scenarios", "Light every scenario")),
        description="The scenario the selected lights belong to")

    @classmethod
    def poll(cls, context):
        if not any(ob.type == "LIGHT" for ob in context.selected_objects):
            cls.poll_message_set("Select the lights to assign")
            return False
        return True

    def execute(self, context):
        declaration = _declaration()
        lights = [ob for ob in context.selected_objects if ob.type == "LIGHT"]
        for ob in lights:
            if self.scenario == "ALL":
                ob.pop(declaration.SCENARIO_KEY, None)
                ob.hide_render = ob.hide_viewport = False
            else:
                ob[declaration.SCENARIO_KEY] = self.scenario
        active = context.scene.get(declaration.ACTIVE_KEY, "DAY")
        declaration.PROBE_VOLUME.implementation.set_scenario(context.scene, active)
        where = "every scenario" if self.scenario == "ALL" else f"the {self.scenario.title()} scenario"
        self.report({"INFO"}, f"{len(lights)} light(s) now light {where}")
        return {"FINISHED"}


TOOLS = Tools(operators=(URP_OT_add_local_probe_volume, URP_OT_set_lighting_scenario,
                         URP_OT_assign_lighting_scenario))
