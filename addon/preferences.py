"""The add-on's preferences (Edit > Preferences > Add-ons > URP Cookbook): the opt-in node group asset library,
and the Bake Limit (the largest bake the add-on starts).

The asset library's module (``assets``, which imports the registry and the node-group builder) is imported when
the library is switched on, drawn or unlisted, not when the add-on is enabled with the library off.
"""

import bpy

from . import catalogue
from .sim import budget


def _assets():
    from . import assets

    return assets

# Why the last switch-on failed, shown under the switch until the next try; the CLI's --bake-limit for its run.
_STATE = {"error": "", "bake_limit": None}
WHERE_LIMIT = "Preferences > Add-ons > URP Cookbook > Bake Limit"


def _toggled(self, context):
    assets = _assets()
    if not self.use_asset_library:
        assets.disable()
        return
    try:
        assets.enable()
        _STATE["error"] = ""
    except assets.LibraryError as exc:
        _STATE["error"] = str(exc)
        print(f"URP Cookbook: {exc}")
        self.use_asset_library = False  # runs this again, off: nothing half made stays listed


class URPCookbookPreferences(bpy.types.AddonPreferences):
    bl_idname = catalogue.PACKAGE  # the extension's module

    use_asset_library: bpy.props.BoolProperty(
        name="Node Group Asset Library",
        description="Build every recipe's node groups into a library in the add-on's user folder and list it under "
                    "File Paths > Asset Libraries: the Asset Browser and the node editors' Add menus then offer the "
                    "groups, one catalog per e-book chapter. Off removes the entry",
        default=False,
        update=_toggled,
    )
    bake_limit: bpy.props.FloatProperty(
        name="Bake Limit (GB)",
        description="The largest bake the add-on starts, in gigabytes: a simulation bake that would write more is "
                    "refused before it starts, its size and time estimated in the message (raise this for a bigger "
                    "one; the command line's --bake-limit sets it for one run)",
        default=budget.DEFAULT_LIMIT_GB, min=budget.LIMIT_RANGE_GB[0], max=budget.LIMIT_RANGE_GB[1],
        soft_min=0.1, soft_max=1000.0, precision=1,
    )

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "bake_limit")
        layout.prop(self, "use_asset_library")
        if _STATE["error"]:
            layout.label(text=_STATE["error"], icon="ERROR")
        if self.use_asset_library:
            assets = _assets()
            try:
                path = assets.folder(create=False)
            except assets.LibraryError as exc:
                layout.label(text=str(exc), icon="ERROR")
                return
            col = layout.column(align=True)
            col.label(text=f"{len(assets.assets())} node groups in \"{assets.LIBRARY_NAME}\"", icon="ASSET_MANAGER")
            col.label(text=path, icon="FILE_FOLDER")


def preferences():
    """This add-on's preferences, or None when it is not enabled (the package is imported by a script)."""
    addon = bpy.context.preferences.addons.get(catalogue.PACKAGE)
    return addon.preferences if addon is not None else None


def bake_limit() -> tuple:
    """(the bake limit in GB, where the user raises it) for bakes in this process: the CLI's --bake-limit for its
    run, else the preference, else its default (the package imported by a script, not enabled)."""
    if _STATE["bake_limit"] is not None:
        return _STATE["bake_limit"], "--bake-limit GB"
    prefs = preferences()
    if prefs is not None:
        return prefs.bake_limit, WHERE_LIMIT
    return budget.DEFAULT_LIMIT_GB, "--bake-limit GB on the command line, or the add-on's Bake Limit preference"


def set_bake_limit(gb) -> None:
    """The bake limit of this run (scripts' --bake-limit), None for the preference's: a ValueError for a value
    the preference could not hold."""
    _STATE["bake_limit"] = None if gb is None else budget.check_limit(gb)


def register():
    bpy.utils.register_class(URPCookbookPreferences)
    prefs = preferences()
    if prefs is not None and prefs.use_asset_library:
        assets = _assets()
        try:  # after an upgrade of the add-on or of Blender the library is rebuilt, and listed again
            assets.enable()
        except assets.LibraryError as exc:
            _STATE["error"] = str(exc)
            print(f"URP Cookbook: {exc}")


def unregister():
    _assets().disable()
    bpy.utils.unregister_class(URPCookbookPreferences)
