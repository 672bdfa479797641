"""The 3D View sidebar tab "URP" (a section per recipe) and the Add menus, all read from the registry.

Each recipe is a section of the one sidebar panel (``layout.panel``), from its catalogue entry. A recipe's
Blender classes (its settings group ``Scene.urp.<id>`` and its Apply operator ``urp.apply_<id>``) are registered
when it is first used (``load``), so enabling the add-on costs the same however many recipes there are:
- in a background Blender (scripts, the CLI, the farm, the tests) every recipe's at once when the add-on is
  enabled, since a script may call ``bpy.ops.urp.apply_<id>`` at once and nothing of ours runs before it;
- in an interactive Blender a recipe's the first time its section opens (from a timer: a panel's draw may not
  register anything; the section reads "Loading" for that redraw), and the others a few at a time from a timer
  after the window is up (``IDLE_MS`` a tick), so shortcuts, Quick Favorites and the Python console find them.
``URP_COOKBOOK_LAZY=1`` in the environment gives a background Blender the interactive way (the bench and the
tests measure and check it there).
"""

import os
import time

import bpy

from . import catalogue, operators, properties

IDLE_MS = 2.0  # the most a timer tick spends registering recipes in an interactive Blender
IDLE_DELAY = 0.05  # seconds between those ticks (the first after the window is up)


def load(entry) -> None:
    """Register a recipe's settings group and Apply operator, once (its entry's, or a Recipe's)."""
    properties.add(entry)
    operators.add(entry)


def loaded(recipe_id: str) -> bool:
    return properties.has(recipe_id) and operators.has(recipe_id)


def eager() -> bool:
    """Whether enabling registers every recipe at once: in a background Blender, unless URP_COOKBOOK_LAZY=1."""
    return bpy.app.background and os.environ.get("URP_COOKBOOK_LAZY") != "1"


_REQUESTED: dict = {}  # recipe id -> entry: sections drawn before their recipe was registered


def _redraw_sidebars():
    for window in getattr(bpy.context.window_manager, "windows", ()):
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                area.tag_redraw()


def _load_requested():
    """Timer: the recipes whose sections were drawn before they were registered, then the sidebars redrawn."""
    for entry in list(_REQUESTED.values()):
        load(entry)
    _REQUESTED.clear()
    _redraw_sidebars()
    return None


def request(entry) -> None:
    """A section drawn before its recipe is registered: registered at the next timer tick."""
    _REQUESTED[entry.id] = entry
    if not bpy.app.timers.is_registered(_load_requested):
        bpy.app.timers.register(_load_requested, first_interval=0.0)


def _load_rest():
    """Timer (interactive Blender): register the recipes not used yet, a few a tick, until every one is."""
    start = time.perf_counter()
    for entry in catalogue.entries():
        if not loaded(entry.id):
            load(entry)
            if (time.perf_counter() - start) * 1e3 >= IDLE_MS:
                return IDLE_DELAY
    return None


class VIEW3D_PT_urp(bpy.types.Panel):
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "URP"
    bl_label = "URP Cookbook"

    def draw(self, context):
        layout = self.layout
        count = len([ob for ob in context.selected_objects if ob.type == "MESH"])
        layout.label(text=f"{count} mesh(es) selected", icon="MESH_DATA")
        stale = operators.stale_groups(cached=True)
        if stale:
            layout.operator("urp.update_node_groups", text=f"Update {len(stale)} Node Group(s)", icon="FILE_REFRESH")
        for entry in catalogue.entries():
            header, body = layout.panel("urp_" + entry.id, default_closed=True)
            header.label(text=entry.title)
            if body is None:  # closed: nothing of the recipe is needed
                continue
            settings = getattr(context.scene.urp, entry.id, None) if loaded(entry.id) else None
            if settings is None:
                body.label(text="Loading...", icon="TIME")
                request(entry)
                continue
            draw_recipe(body, context, catalogue.recipe(entry), settings)


def draw_recipe(layout, context, recipe, settings):
    """A recipe's section: its settings, Apply (and Bake, Clear), its status, own operators (and Bake Look to
    Textures, Clear Baked Look) and demo. The recipe is loaded (its declaration, and its Blender side for the
    hooks) the first time its section is drawn."""
    from . import farm  # the bake states' types: loaded with the first section drawn, not when enabling

    layout.use_property_split = True
    layout.use_property_decorate = False
    col = layout.column()
    # Greyed, as Blender greys what another setting overrides or turns off: what the preset chosen replaces, and
    # what the other settings leave unused (Param.active_when).
    greyed = {*recipe.preset_sets({pid: getattr(settings, pid) for pid in recipe.presets}),
              *recipe.inactive({other: getattr(settings, other) for p in recipe.params
                                for other, _values in p.active_when})}
    for p in recipe.params:
        if p.id in greyed:
            row = col.row()
            row.active = False
            row.prop(settings, p.id)
        else:
            col.prop(settings, p.id)
    row = layout.row(align=True)
    text = "Apply to Scene" if recipe.target == "SCENE" else "Apply to Selected"
    op = row.operator("urp.apply_" + recipe.id, text=text, icon="CHECKMARK")
    properties.set_values(op, settings, recipe)  # the panel's values go in; the redo panel can change them
    hooks = recipe.hooks  # the recipe's Blender side, imported the first time its section is drawn
    if hooks.bake or hooks.clear:
        row = layout.row(align=True)
        if hooks.bake:
            row.operator("urp.bake", icon="RENDER_ANIMATION").recipe = recipe.id
        if hooks.clear:
            row.operator("urp.clear", icon="TRASH").recipe = recipe.id
    if hooks.status:  # a line each (a simulation's: what was applied, what is baked)
        for line in hooks.status(context.scene).splitlines():
            layout.label(text=line, icon="INFO")
    if hooks.bake:  # what a render farm needs: where the bake is stored, and a warning when it is not usable
        for text, warning in farm.panel_lines(context.scene, recipe):
            layout.label(text=text, icon="ERROR" if warning else "FILE_BLEND")
    for cls in recipe.operators:
        layout.operator(cls.bl_idname, icon=getattr(cls, "urp_icon", "NONE"))
    if recipe.look_textures:  # its material's look bakes to textures for glTF and FBX (docs/export.md)
        row = layout.row(align=True)
        for cls in operators.LOOK_OPERATORS:
            row.operator(cls.bl_idname, icon=cls.urp_icon)
    layout.operator("urp.create_demo_scene", icon="SCENE_DATA").recipe = recipe.id
    layout.label(text=f"Engines: {', '.join(e.upper() if e == 'eevee' else e.title() for e in recipe.engines)}")


class VIEW3D_MT_urp_add(bpy.types.Menu):
    bl_idname = "VIEW3D_MT_urp_add"
    bl_label = "URP"

    def draw(self, context):
        from . import registry  # every declaration: loaded when the menu is first shown

        layout = self.layout
        for r in registry.recipes():
            layout.operator("urp.create_demo_scene", text=f"{r.title} Demo Scene", icon="SCENE_DATA").recipe = r.id


class NODE_MT_urp_add(bpy.types.Menu):
    bl_idname = "NODE_MT_urp_add"
    bl_label = "URP"

    def draw(self, context):
        tree = context.space_data.edit_tree
        for spec in operators.group_specs().values():
            if tree is not None and spec.tree_type == tree.bl_idname:
                self.layout.operator("urp.add_node_group", text=spec.name, icon="NODETREE").group = spec.name


def _draw_view3d_add(self, context):
    self.layout.separator()
    self.layout.menu(VIEW3D_MT_urp_add.bl_idname, icon="SHADING_RENDERED")


def _draw_node_add(self, context):
    tree = getattr(context.space_data, "edit_tree", None)
    if tree is not None and tree.bl_idname in {"ShaderNodeTree", "GeometryNodeTree", "CompositorNodeTree"}:
        self.layout.separator()
        self.layout.menu(NODE_MT_urp_add.bl_idname, icon="SHADING_RENDERED")


classes = []


def register():
    classes[:] = [VIEW3D_PT_urp, VIEW3D_MT_urp_add, NODE_MT_urp_add]
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.VIEW3D_MT_add.append(_draw_view3d_add)
    bpy.types.NODE_MT_add.append(_draw_node_add)
    if eager():
        for entry in catalogue.entries():
            load(entry)
    else:
        bpy.app.timers.register(_load_rest, first_interval=IDLE_DELAY, persistent=True)


def unregister():
    for timer in (_load_rest, _load_requested):
        if bpy.app.timers.is_registered(timer):
            bpy.app.timers.unregister(timer)
    _REQUESTED.clear()
    bpy.types.NODE_MT_add.remove(_draw_node_add)
    bpy.types.VIEW3D_MT_add.remove(_draw_view3d_add)
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
    classes.clear()
