"""The add-on's preferences (Edit > Preferences > Add-ons > URP Cookbook): the opt-in node group asset library."""

import bpy

from . import assets

# Why the last switch-on failed, shown under the switch until the next try.
_STATE = {"error": ""}


def _toggled(self, context):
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
    bl_idname = assets.PACKAGE

    use_asset_library: bpy.props.BoolProperty(
        name="Node Group Asset Library",
        description=f"Build every recipe's node groups into a library in the add-on's user folder and list it as "
                    f"\"{assets.LIBRARY_NAME}\" under File Paths > Asset Libraries: the Asset Browser and the node "
                    "editors' Add menus then offer the groups, one catalog per e-book chapter. Off removes the "
                    "entry",
        default=False,
        update=_toggled,
    )

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "use_asset_library")
        if _STATE["error"]:
            layout.label(text=_STATE["error"], icon="ERROR")
        if self.use_asset_library:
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
    addon = bpy.context.preferences.addons.get(assets.PACKAGE)
    return addon.preferences if addon is not None else None


def register():
    bpy.utils.register_class(URPCookbookPreferences)
    prefs = preferences()
    if prefs is not None and prefs.use_asset_library:
        try:  # after an upgrade of the add-on or of Blender the library is rebuilt, and listed again
            assets.enable()
        except assets.LibraryError as exc:
            _STATE["error"] = str(exc)
            print(f"URP Cookbook: {exc}")


def unregister():
    assets.disable()
    bpy.utils.unregister_class(URPCookbookPreferences)
