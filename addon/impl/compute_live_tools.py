"""The compute recipes' tools: Export VAT (addon/impl/compute_tools.py), Follow Mouse (the target moved under the
mouse in the 3D View as the animation plays, its projection in addon/impl/follow_mouse.py), and Live mode's handlers
(the work is addon/impl/compute_live.py's, imported on the first frame change that finds a system).

The three recipes share this module, so the add-on adds each handler once per recipe: a second call for the
same frame finds every state at that frame already and does nothing."""
# No `from __future__ import annotations` here: Blender evaluates a registered class's string annotations.

import bpy
import mathutils
from bpy.app.handlers import persistent
from bpy_extras import anim_utils

from ..base import RecipeError, Tools
from .compute_tools import URP_OT_export_vat

OWNERS = ("particles", "flocking", "flocking_skinned")


def _live():
    from . import compute_live

    return compute_live


def _has_systems(scene) -> bool:
    """Cheap: whether any object of the scene is a compute system (before importing the implementation)."""
    return any(ob.get("urp_recipe") in OWNERS for ob in scene.objects)


@persistent
def on_frame_change(scene, depsgraph=None):
    """Live systems step to the new frame (viewport playback, scene.frame_set, the CLI)."""
    if scene is not None and _has_systems(scene):
        _live().on_frame_change(scene)


@persistent
def on_frame_change_pre(scene, depsgraph=None):
    """Live systems with a still target step before the new frame is evaluated (one evaluation a frame); while
    Follow Mouse keys the target, frame_change_post does it (the target's key is made in frame_change_pre)."""
    import sys

    module = sys.modules.get(__name__.rpartition(".")[0] + ".compute_live")
    if scene is not None and module is not None and module.SESSIONS and not FOLLOW:
        module.on_frame_change_pre(scene)


@persistent
def on_load(*_args):
    """Another file: the live sessions of the one before end (their processes stop)."""
    import sys

    FOLLOW.clear()  # a Follow Mouse running ends (its modal sees no state)
    module = sys.modules.get(__name__.rpartition(".")[0] + ".compute_live")
    if module is not None:
        module.stop_all()


@persistent
def on_save_pre(*_args):
    import sys

    module = sys.modules.get(__name__.rpartition(".")[0] + ".compute_live")
    if module is not None:
        module.before_save()


@persistent
def on_save_post(*_args):
    import sys

    module = sys.modules.get(__name__.rpartition(".")[0] + ".compute_live")
    if module is not None:
        module.after_save()


# ------------------------------------------------------------------------------------------------ Follow Mouse

# The recipes whose target the mouse moves, and the plane it moves on (addon/impl/follow_mouse.py): ParticleFun's
# particles live on the system's z = 0 plane; a flock's position (its Target) moves on the plane facing the view.
FOLLOW_PLANES = {"particles": "SYSTEM", "flocking": "VIEW", "flocking_skinned": "VIEW"}
FOLLOW: dict = {}  # the running Follow Mouse: {"target", "keyframe", "before"}; empty when none runs


def _follow():
    from . import follow_mouse

    return follow_mouse


def follow_recipe(ob):
    """The recipe id of ``ob`` where it is a compute system whose target the mouse can move, else None."""
    if ob is None or ob.type != "MESH" or ob.library is not None:
        return None
    recipe_id = ob.get("urp_recipe")
    return recipe_id if recipe_id in FOLLOW_PLANES else None


def follow_target(scene, system):
    """The object the system reads its target from (the live simulation's rule: the Target, else the one it was
    applied with); RecipeError where it has none."""
    live = _live()
    recipe = next(r for r in live.RECIPES if r.id == system.get("urp_recipe"))
    params = live._params(scene, system, recipe)
    if recipe.id == "particles":
        return live._target(system, params)
    target = live.compute.flock_target_of(params)
    if target is None:
        raise RecipeError(f"{system.name} has no Target: set one (an empty) for the mouse to move, and the "
                               "flock follows it")
    return target


def follow_plane(system, target, rv3d):
    """(point, normal) in world space of the plane the target moves on."""
    fm = _follow()
    if FOLLOW_PLANES[system.get("urp_recipe")] == "SYSTEM":
        return fm.system_plane(system.matrix_world)
    return fm.view_plane(target.matrix_world.translation, rv3d.view_matrix)


def follow_step(system, target, region, rv3d, coord):
    """Follow Mouse's move: the target's origin to the point under ``coord`` (region pixels) on its plane; its
    rotation and scale stay. Returns the world point, or None (nothing moved) where the mouse's ray misses it."""
    point = _follow().project(region, rv3d, coord, follow_plane(system, target, rv3d))
    if point is None:
        return None
    # The location that puts the origin there: through the parent (constraints aside), less the delta location.
    parent = mathutils.Matrix.Identity(4) if target.parent is None else \
        target.parent.matrix_world @ target.matrix_parent_inverse
    target.location = parent.inverted_safe() @ mathutils.Vector(point) - target.delta_location
    return point


def _location_curves(target):
    """The target's location F-curves by index (its action's channels for its slot), or {}."""
    anim = target.animation_data
    if anim is None or anim.action is None:
        return {}
    bag = anim_utils.action_get_channelbag_for_slot(anim.action, anim.action_slot)
    if bag is None:
        return {}
    return {fc.array_index: fc for fc in bag.fcurves if fc.data_path == "location"}


def follow_begin(target, keyframe: bool) -> None:
    """Start following: what cancelling puts back (the location, and each key a new key replaces)."""
    anim = target.animation_data
    FOLLOW.clear()
    FOLLOW.update(target=target, keyframe=keyframe, location=tuple(target.location), keyed={},
                  had_anim=anim is not None, had_action=anim is not None and anim.action is not None)


@persistent
def on_follow_frame(scene, depsgraph=None):
    """frame_change_pre while Follow Mouse keys: the target's location keyed at the new frame before the frame is
    evaluated, so the simulation reads at that frame the point drawn, as a bake of the keys does."""
    target = FOLLOW.get("target")
    if not FOLLOW.get("keyframe") or target is None:
        return
    import sys

    module = sys.modules.get(__name__.rpartition(".")[0] + ".compute_live")
    if module is not None and module._BUSY[0]:  # a jump or a bake reading the targets: no drawing
        return
    try:
        frame = scene.frame_current
        if frame not in FOLLOW["keyed"]:
            curves = _location_curves(target)
            FOLLOW["keyed"][frame] = {i: _key_at(fc, frame) for i, fc in curves.items()}
        target.keyframe_insert("location", frame=frame)
    except ReferenceError:  # the target was removed
        FOLLOW.clear()


def _key_at(fcurve, frame):
    """The key of ``fcurve`` at ``frame`` as (value, interpolation, left handle, right handle), or None."""
    for key in fcurve.keyframe_points:
        if abs(key.co[0] - frame) < 1e-4:
            return (key.co[1], key.interpolation, tuple(key.handle_left), tuple(key.handle_right))
    return None


def follow_end(cancel: bool) -> None:
    """Stop following; ``cancel``: the location back and the keys made removed (a key replaced comes back)."""
    state = dict(FOLLOW)
    FOLLOW.clear()
    target = state.get("target")
    if not cancel or target is None:
        return
    try:
        for frame, before in state["keyed"].items():
            curves = _location_curves(target)
            for i, fc in curves.items():
                old = before.get(i)
                for key in list(fc.keyframe_points):
                    if abs(key.co[0] - frame) < 1e-4:
                        fc.keyframe_points.remove(key)
                        break
                if old is not None:
                    key = fc.keyframe_points.insert(frame, old[0])
                    key.interpolation = old[1]
                    key.handle_left, key.handle_right = old[2], old[3]
                fc.update()
        anim = target.animation_data
        if anim is not None and not state["had_action"] and anim.action is not None:
            action = anim.action
            if not any(fc.keyframe_points for fc in _location_curves(target).values()):
                anim.action = None
                if action.users == 0:
                    bpy.data.actions.remove(action)
        if anim is not None and not state["had_anim"] and anim.action is None:
            target.animation_data_clear()
        target.location = state["location"]
    except ReferenceError:  # the target was removed meanwhile
        pass


def _handler_on(on: bool) -> None:
    handlers = bpy.app.handlers.frame_change_pre
    while on_follow_frame in handlers:
        handlers.remove(on_follow_frame)
    if on:
        handlers.append(on_follow_frame)


class URP_OT_follow_mouse(bpy.types.Operator):
    """Move the system's target under the mouse while the animation plays, as the e-book's mouse position does
    (Particles: on the system's z = 0 plane; a flock's Target: on the plane facing the view); Keyframe keys the
    path so a bake replays it. Left-click or Enter keeps it, Esc or right-click cancels: the target goes back and
    the keys made are removed"""

    bl_idname = "urp.follow_mouse"
    bl_label = "Follow Mouse"
    bl_options = {"REGISTER", "UNDO"}
    urp_icon = "MOUSE_MOVE"

    keyframe: bpy.props.BoolProperty(
        name="Keyframe", default=False,
        description="Key the target's location at each frame while it follows, so a bake reproduces the path")
    play: bpy.props.BoolProperty(name="Play", default=True,
                                 description="Start the animation playing if it is not (and stop it at the end)")

    @classmethod
    def poll(cls, context):
        area = context.area
        if area is None or area.type != "VIEW_3D":
            cls.poll_message_set("Run it in a 3D View")
            return False
        if follow_recipe(context.active_object) is None:
            cls.poll_message_set("Make a Particles or Flocking system the active object: its target follows "
                                 "the mouse")
            return False
        if FOLLOW:
            cls.poll_message_set("Follow Mouse is running already")
            return False
        return True

    def invoke(self, context, event):
        region = context.region
        if region is None or region.type != "WINDOW" or context.region_data is None:
            region = next((r for r in context.area.regions if r.type == "WINDOW"), None)
            if region is None:
                self.report({"ERROR"}, "The 3D View has no view region to follow the mouse in")
                return {"CANCELLED"}
        self._region = region
        self._rv3d = context.space_data.region_3d
        system = context.active_object
        try:
            target = follow_target(context.scene, system)
        except RecipeError as err:  # the system keeps no record, or has no target (or a ParamError: a bad value)
            self.report({"ERROR"}, str(err))
            return {"CANCELLED"}
        if target.library is not None or getattr(target, "override_library", None) is not None \
                and target.override_library.is_system_override:
            self.report({"ERROR"}, f"{target.name} is linked from a library: it cannot be moved")
            return {"CANCELLED"}
        self._system, self._target = system, target
        follow_begin(target, self.keyframe)
        if self.keyframe:
            _handler_on(True)
        screen = context.screen
        self._played = bool(self.play and screen is not None and not screen.is_animation_playing)
        if self._played:
            bpy.ops.screen.animation_play()
        context.window_manager.modal_handler_add(self)
        if context.workspace is not None:
            context.workspace.status_text_set("Follow Mouse: move the target; left-click or Enter keeps it, "
                                              "Esc or right-click cancels")
        return {"RUNNING_MODAL"}

    def _finish(self, context, cancel):
        _handler_on(False)
        if self._played and context.screen is not None and context.screen.is_animation_playing:
            bpy.ops.screen.animation_cancel(restore_frame=False)
        follow_end(cancel)
        if context.workspace is not None:
            context.workspace.status_text_set(None)
        if context.area is not None:
            context.area.tag_redraw()
        return {"CANCELLED"} if cancel else {"FINISHED"}

    def modal(self, context, event):
        if not FOLLOW:  # the file changed, or the target went away
            return self._finish(context, cancel=False)
        if event.type in {"ESC", "RIGHTMOUSE"} and event.value == "PRESS":
            return self._finish(context, cancel=True)
        if event.type in {"LEFTMOUSE", "RET", "NUMPAD_ENTER"} and event.value == "PRESS":
            return self._finish(context, cancel=False)
        if event.type == "MOUSEMOVE":
            region = self._region
            coord = (event.mouse_x - region.x, event.mouse_y - region.y)
            if not (0 <= coord[0] < region.width and 0 <= coord[1] < region.height):
                return {"RUNNING_MODAL"}  # off the view: the target stays
            try:
                follow_step(self._system, self._target, region, self._rv3d, coord)
            except ReferenceError:  # the system or the target was removed
                return self._finish(context, cancel=False)
            return {"RUNNING_MODAL"}
        return {"PASS_THROUGH"}  # the view still turns and zooms, Space toggles playback, timers run


TOOLS = Tools(operators=(URP_OT_export_vat, URP_OT_follow_mouse),
              handlers={"frame_change_pre": on_frame_change_pre, "frame_change_post": on_frame_change,
                        "load_post": on_load, "save_pre": on_save_pre, "save_post": on_save_post})
