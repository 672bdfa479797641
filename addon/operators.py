"""Operators under bpy.ops.urp: apply a recipe to the selection, create a demo scene, add a URP node group."""

import bpy

from . import properties, registry


def _selected_meshes(context):
    return [ob for ob in context.selected_objects if ob.type == "MESH"]


def apply_operator_class(recipe: registry.Recipe):
    """One operator per recipe, so its redo panel shows that recipe's parameters."""

    def poll(cls, context):
        if context.mode != "OBJECT":
            cls.poll_message_set("Switch to Object Mode first")
            return False
        if recipe.needs_mesh and not _selected_meshes(context):
            cls.poll_message_set("Select one or more mesh objects")
            return False
        return True

    def invoke(self, context, event):
        # Start from the panel's values; the redo panel then tweaks this run only.
        settings = getattr(context.scene.urp, recipe.id)
        for p in recipe.params:
            if not self.properties.is_property_set(p.id):
                setattr(self, p.id, getattr(settings, p.id))
        return self.execute(context)

    def execute(self, context):
        try:
            params = recipe.resolve(properties.values_of(self, recipe))
            message = recipe.apply(context.scene, _selected_meshes(context), params)
        except (registry.RecipeError, ValueError) as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, message)
        return {"FINISHED"}

    return type(
        "OBJECT_OT_urp_apply_" + recipe.id,
        (bpy.types.Operator,),
        {
            "bl_idname": "urp.apply_" + recipe.id,
            "bl_label": "Apply " + recipe.title,
            "bl_description": recipe.description,
            "bl_options": {"REGISTER", "UNDO"},
            "__annotations__": {p.id: properties.bpy_property(p) for p in recipe.params},
            "poll": classmethod(poll),
            "invoke": invoke,
            "execute": execute,
        },
    )


# Blender needs Python to keep the strings of dynamic enum items alive, so the lists are kept here.
_ENUM_CACHE = {}


def _recipe_items(self, context):
    _ENUM_CACHE["recipes"] = [(r.id, r.title, r.description) for r in registry.recipes()]
    return _ENUM_CACHE["recipes"]


class SCENE_OT_urp_create_demo_scene(bpy.types.Operator):
    """Create a new scene with the recipe's demo (the e-book's scene) and switch to it"""

    bl_idname = "urp.create_demo_scene"
    bl_label = "Create Demo Scene"
    bl_options = {"REGISTER", "UNDO"}

    recipe: bpy.props.EnumProperty(name="Recipe", items=_recipe_items, description="Recipe to demonstrate")

    def execute(self, context):
        recipe = registry.get(self.recipe)
        settings = getattr(context.scene.urp, recipe.id, None) if hasattr(context.scene, "urp") else None
        try:
            params = recipe.resolve(properties.values_of(settings, recipe) if settings else None)
        except (KeyError, ValueError) as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        scene = bpy.data.scenes.new(f"URP Demo: {recipe.title}")
        try:
            recipe.build_demo(scene, params)
        except registry.RecipeError as exc:
            bpy.data.scenes.remove(scene)
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        if context.window is not None:
            context.window.scene = scene
        self.report({"INFO"}, f"Created scene {scene.name!r}")
        return {"FINISHED"}


def _group_specs():
    return {spec.name: spec for r in registry.recipes() for spec in r.groups()}


def _group_items(self, context):
    _ENUM_CACHE["groups"] = [(name, name, spec.description) for name, spec in _group_specs().items()]
    return _ENUM_CACHE["groups"]


class NODE_OT_urp_add_node_group(bpy.types.Operator):
    """Add a URP node group to the edited node tree, building or updating the group first"""

    bl_idname = "urp.add_node_group"
    bl_label = "Add URP Node Group"
    bl_options = {"REGISTER", "UNDO"}

    group: bpy.props.EnumProperty(name="Group", items=_group_items)

    @classmethod
    def poll(cls, context):
        space = context.space_data
        if space is None or space.type != "NODE_EDITOR" or space.edit_tree is None:
            cls.poll_message_set("Open a node tree in a node editor first")
            return False
        return True

    def execute(self, context):
        from ..node_groups import builder

        spec = _group_specs()[self.group]
        tree = context.space_data.edit_tree
        if tree.bl_idname != spec.tree_type:
            self.report({"ERROR"}, f"{spec.name} belongs in a {spec.tree_type}, not a {tree.bl_idname}")
            return {"CANCELLED"}
        try:
            group = builder.build(spec)
        except builder.SpecError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        for node in tree.nodes:
            node.select = False
        node = tree.nodes.new(spec.tree_type.replace("Tree", "Group"))
        node.node_tree = group
        node.location = context.space_data.cursor_location
        node.select = True
        tree.nodes.active = node
        return {"FINISHED"}


def outdated_groups():
    """Groups in the file that an older add-on built: (group, spec) pairs."""
    from ..node_groups import builder

    found = []
    for name, spec in _group_specs().items():
        group = bpy.data.node_groups.get(name)
        if group is not None and group.bl_idname == spec.tree_type and group.get(builder.VERSION_KEY, 0) < spec.version:
            found.append((group, spec))
    return found


class NODE_OT_urp_update_node_groups(bpy.types.Operator):
    """Rebuild the URP node groups that an older version of the add-on made, in place: materials and
    modifiers keep using them and keep their values"""

    bl_idname = "urp.update_node_groups"
    bl_label = "Update URP Node Groups"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not outdated_groups():
            cls.poll_message_set("All URP node groups in this file are up to date")
            return False
        return True

    def execute(self, context):
        from ..node_groups import builder

        groups = outdated_groups()
        for _group, spec in groups:
            builder.build(spec)
        self.report({"INFO"}, f"Updated {len(groups)} node group(s): {', '.join(s.name for _, s in groups)}")
        return {"FINISHED"}


classes = []


def register():
    classes[:] = [apply_operator_class(r) for r in registry.recipes()]
    classes.extend((SCENE_OT_urp_create_demo_scene, NODE_OT_urp_add_node_group, NODE_OT_urp_update_node_groups))
    for cls in classes:
        bpy.utils.register_class(cls)


def unregister():
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
    classes.clear()
