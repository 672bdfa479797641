"""The 3D View sidebar tab "URP" (a section per recipe) and the Add > URP menus, all read from the registry."""

import bpy

from . import catalogue, operators, properties, registry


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


def recipe_panel_class(entry):
    """A recipe's sidebar section, made from its catalogue entry (``addon/catalogue.py``; a ``registry.Recipe``
    does too): the recipe and its Blender side are loaded the first time the section is drawn."""

    def draw(self, context):
        from . import farm  # the bake states' types: loaded with the first section drawn, not when enabling

        recipe = catalogue.recipe(entry)
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = getattr(context.scene.urp, recipe.id)
        col = layout.column()
        for p in recipe.params:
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
        layout.operator("urp.create_demo_scene", icon="SCENE_DATA").recipe = recipe.id
        layout.label(text=f"Engines: {', '.join(e.upper() if e == 'eevee' else e.title() for e in recipe.engines)}")

    return type(
        "VIEW3D_PT_urp_" + entry.id,
        (bpy.types.Panel,),
        {
            "bl_space_type": "VIEW_3D",
            "bl_region_type": "UI",
            "bl_category": "URP",
            "bl_parent_id": "VIEW3D_PT_urp",
            "bl_label": entry.title,
            "bl_options": {"DEFAULT_CLOSED"},
            "bl_description": entry.chapter,
            "draw": draw,
        },
    )


class VIEW3D_MT_urp_add(bpy.types.Menu):
    bl_idname = "VIEW3D_MT_urp_add"
    bl_label = "URP"

    def draw(self, context):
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
    classes[:] = [VIEW3D_PT_urp, *(recipe_panel_class(r) for r in catalogue.entries()), VIEW3D_MT_urp_add,
                  NODE_MT_urp_add]
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.VIEW3D_MT_add.append(_draw_view3d_add)
    bpy.types.NODE_MT_add.append(_draw_node_add)


def unregister():
    bpy.types.NODE_MT_add.remove(_draw_node_add)
    bpy.types.VIEW3D_MT_add.remove(_draw_view3d_add)
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
    classes.clear()
