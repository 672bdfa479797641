"""The decal recipe's tools: click surfaces in the 3D Viewport to add decals (the e-book's AddDecal), remove the
selected decals with everything they added to their receivers, and the handlers that take away the decals of
projectors deleted by hand."""
# No `from __future__ import annotations` here: Blender evaluates a registered class's string annotations (about
# 0.15 ms a class when the add-on is enabled).

import bpy
from bpy.app.handlers import persistent
from bpy_extras import view3d_utils

from .. import ownership, properties
from ..base import RecipeError, Tools

RECIPE = "decal"


def _decal():
    """The decal recipe, its declaration imported on first use (registering the add-on imports none)."""
    from ..recipes.decal import DECAL

    return DECAL


def _view_region(context):
    """The 3D View's main region and its view, wherever the tool was started from (the sidebar included)."""
    area = context.area
    region = next((r for r in area.regions if r.type == "WINDOW"), None) if area is not None else None
    return region, area.spaces.active.region_3d if region is not None else None


def hit_under_mouse(context, event):
    """(point, normal) of the surface under the mouse in the 3D View (ray-cast through the scene), or None."""
    region, rv3d = _view_region(context)
    if region is None or rv3d is None:
        return None
    coord = (event.mouse_x - region.x, event.mouse_y - region.y)  # window -> region coordinates
    if not (0 <= coord[0] < region.width and 0 <= coord[1] < region.height):
        return None
    origin = view3d_utils.region_2d_to_origin_3d(region, rv3d, coord)
    direction = view3d_utils.region_2d_to_vector_3d(region, rv3d, coord)
    depsgraph = context.evaluated_depsgraph_get()
    hit, point, normal, _index, ob, _matrix = context.scene.ray_cast(depsgraph, origin, direction)
    if not hit or ownership.is_ours(ob, RECIPE):
        return None
    return point, normal


def handle_event(operator, context, event):
    """One event of the click tool: a left click on a surface adds a decal there; Esc or a right click ends.
    Returns the operator's result set."""
    if event.type in {"ESC", "RIGHTMOUSE"} and event.value == "PRESS":
        context.workspace.status_text_set(None) if context.workspace else None
        operator.report({"INFO"}, f"Placed {operator.placed} decal(s)")
        return {"FINISHED"} if operator.placed else {"CANCELLED"}
    if event.type == "LEFTMOUSE" and event.value == "PRESS":
        found = hit_under_mouse(context, event)
        if found is None:
            return {"RUNNING_MODAL"}
        try:
            decal = _decal()
            params = decal.resolve(operator.values)
            decal.implementation.place_decal(context.scene, found[0], found[1], params)
        except (RecipeError, ValueError, KeyError) as exc:
            operator.report({"ERROR"}, str(exc.args[0]) if isinstance(exc, KeyError) else str(exc))
            return {"CANCELLED"}
        except OSError as exc:  # an image file that went away or cannot be read: a line, not a traceback
            operator.report({"ERROR"}, f"{operator.bl_label}: {exc.strerror or exc}")
            return {"CANCELLED"}
        operator.placed += 1
        return {"RUNNING_MODAL"}
    return {"PASS_THROUGH"}


class URP_OT_place_decal(bpy.types.Operator):
    """Click surfaces to add decals there, facing them with a random roll (the e-book's AddDecal); Esc or right
    click ends"""

    bl_idname = "urp.place_decal"
    bl_label = "Place Decals"
    bl_options = {"REGISTER", "UNDO"}
    urp_icon = "MOUSE_LMB"

    @classmethod
    def poll(cls, context):
        if context.area is None or context.area.type != "VIEW_3D":
            cls.poll_message_set("Use it in a 3D Viewport")
            return False
        if context.mode != "OBJECT":
            cls.poll_message_set("Switch to Object Mode first")
            return False
        return True

    def invoke(self, context, event):
        settings = getattr(context.scene.urp, RECIPE, None) if hasattr(context.scene, "urp") else None
        self.values = properties.values_of(settings, _decal()) if settings else {}
        self.placed = 0
        if context.workspace:
            context.workspace.status_text_set("Click a surface to add a decal · Esc / right click: done")
        context.window_manager.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        return handle_event(self, context, event)


class URP_OT_remove_decal(bpy.types.Operator):
    """Remove the selected decal projectors and everything they added to their receivers' materials"""

    bl_idname = "urp.remove_decal"
    bl_label = "Remove Selected Decals"
    bl_options = {"REGISTER", "UNDO"}
    urp_icon = "TRASH"

    @classmethod
    def poll(cls, context):
        if not [ob for ob in context.selected_objects if ob in _decal().implementation.projectors()]:
            cls.poll_message_set("Select decal projectors first")
            return False
        return True

    def execute(self, context):
        implementation = _decal().implementation
        chosen = [ob for ob in context.selected_objects if ob in implementation.projectors()]
        changed = sum(implementation.remove_decal(ob) for ob in chosen)
        self.report({"INFO"}, f"Removed {len(chosen)} decal(s) from {changed} material(s)")
        return {"FINISHED"}


# ---------------------------------------------------------------------------------------------- handlers

_OBJECT_COUNT = [0]


@persistent
def on_depsgraph_update(scene, depsgraph=None):
    """After an object was deleted (the count of objects dropped), prune decals left without a projector."""
    count = len(bpy.data.objects)
    if count < _OBJECT_COUNT[0]:
        _decal().implementation.prune()
    _OBJECT_COUNT[0] = count


@persistent
def on_load(*_args):
    _decal().implementation.prune()  # decals whose projector was deleted while the add-on was off
    _OBJECT_COUNT[0] = 0


TOOLS = Tools(operators=(URP_OT_place_decal, URP_OT_remove_decal),
              handlers={"depsgraph_update_post": on_depsgraph_update, "load_post": on_load})
