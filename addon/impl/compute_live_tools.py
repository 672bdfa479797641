"""The compute recipes' tools: Export VAT (addon/impl/compute_tools.py), and Live mode's handlers and its jump
operator (the work is addon/impl/compute_live.py's, imported on the first frame change that finds a system).

The three recipes share this module, so the add-on adds each handler once per recipe: a second call for the
same frame finds every state at that frame already and does nothing."""
# No `from __future__ import annotations` here: Blender evaluates a registered class's string annotations.

import bpy
from bpy.app.handlers import persistent

from ..base import Tools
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
def on_load(*_args):
    """Another file: the live sessions of the one before end (their processes stop)."""
    import sys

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


TOOLS = Tools(operators=(URP_OT_export_vat,),
              handlers={"frame_change_post": on_frame_change, "load_post": on_load, "save_pre": on_save_pre,
                        "save_post": on_save_post})
