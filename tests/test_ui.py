"""The sidebar, the Add menus and the node-editor operator, driven the way Blender's UI drives them."""

import importlib

import bpy
import pytest

import helpers


class Recorder:
    """Stands in for a UILayout: records what a panel or menu would show."""

    def __init__(self, log):
        self.log = log

    def __getattr__(self, name):
        if name in {"column", "row", "box", "split"}:
            return lambda *a, **k: self
        if name == "panel":  # a section of the panel, drawn open: (header, body)
            return lambda *a, **k: self._record(name, a, k) or (self, self)
        return lambda *a, **k: self._record(name, a, k)

    def __setattr__(self, name, value):
        if name == "log":
            object.__setattr__(self, name, value)
        elif name == "active":  # greyed out (a row's, before its prop)
            self.log.append(("active", value, None))
        # use_property_split and friends: layout flags, nothing to show

    def _record(self, kind, args, kwargs):
        self.log.append((kind, args, kwargs))
        return OperatorProps(self.log) if kind == "operator" else None


class OperatorProps:
    def __init__(self, log):
        object.__setattr__(self, "log", log)

    def __setattr__(self, name, value):
        self.log.append(("set", name, value))


def _draw(cls, context):
    log = []
    fake = type("Fake", (), {"layout": Recorder(log)})()
    cls.draw(fake, context)
    return log


def _sections(log):
    """The panel's log cut into its recipe sections: {recipe id: what the section showed}."""
    out, current = {}, None
    for kind, args, kwargs in log:
        if kind == "panel":
            current = out.setdefault(args[0].removeprefix("urp_"), [])
        elif current is not None:
            current.append((kind, args, kwargs))
    return out


def test_each_recipe_section_shows_its_parameters_and_buttons(fresh, registry):
    context = bpy.context
    sections = _sections(_draw(bpy.types.VIEW3D_PT_urp, context))
    assert list(sections) == [r.id for r in registry.recipes()]  # a section each, in the registry's order
    for recipe in registry.recipes():
        log = sections[recipe.id]
        assert log[0] == ("label", (), {"text": recipe.title})  # the section's header
        shown = [args[1] for kind, args, _ in log if kind == "prop"]
        assert shown == [p.id for p in recipe.params]
        operators = [args[0] for kind, args, _ in log if kind == "operator"]
        steps = [f"urp.{hook}" for hook in ("bake", "clear") if recipe.hook(hook)]
        own = [cls.bl_idname for cls in recipe.operators]
        look = ["urp.bake_look", "urp.clear_look"] if recipe.look_textures else []
        assert operators == ["urp.apply_" + recipe.id, *steps, *own, *look, "urp.create_demo_scene"]
        assert all(hasattr(bpy.types, cls.__name__) for cls in recipe.operators)
        assert ("set", "recipe", recipe.id) in log
    # The tab lives in the 3D View sidebar under "URP".
    panel = bpy.types.VIEW3D_PT_urp
    assert (panel.bl_space_type, panel.bl_region_type, panel.bl_category) == ("VIEW_3D", "UI", "URP")


def _greyed(log):
    """The properties a section drew greyed out (a row made inactive just before them)."""
    out, greyed = set(), False
    for kind, args, _ in log:
        if kind == "active":
            greyed = not args
        elif kind == "prop":
            if greyed:
                out.add(args[1])
            greyed = False
    return out


def test_a_setting_that_another_turns_off_is_greyed_out(fresh, registry):
    """Each parameter with active_when (Normal Quality with Source Depth Normals, a Lens setting in Mode Silhouette)
    is drawn greyed out while the setting it works with has another value, and not once it has its value."""
    context, checked = bpy.context, 0
    for recipe in registry.recipes():
        for p in recipe.params:
            for other, values in p.active_when:
                settings = getattr(context.scene.urp, recipe.id)
                unused = next(c[0] for c in recipe.param(other).choices if c[0] not in values)
                for value, greyed in ((unused, True), (values[0], False)):
                    setattr(settings, other, value)
                    log = _sections(_draw(bpy.types.VIEW3D_PT_urp, context))[recipe.id]
                    assert (p.id in _greyed(log)) is greyed, (recipe.id, p.id, other, value)
                    assert other not in _greyed(log)
                setattr(settings, other, recipe.param(other).default)
                checked += 1
    assert checked >= 8  # ssao's Normal Quality, stencil_xray's seven mode settings


def test_add_menu_offers_every_demo_scene(fresh, registry):
    log = _draw(bpy.types.VIEW3D_MT_urp_add, bpy.context)
    assert [value for kind, name, value in log if kind == "set" and name == "recipe"] == [
        r.id for r in registry.recipes()
    ]
    assert any(getattr(f, "__name__", "") == "_draw_view3d_add" for f in bpy.types.VIEW3D_MT_add._dyn_ui_initialize())


@pytest.fixture
def node_editor(fresh):
    scene = fresh
    ob = helpers.mesh_object(scene, "Ball", "sphere", color=(1, 1, 1))
    bpy.context.view_layer.objects.active = ob
    with helpers.node_editor(ob.active_material.node_tree) as tree:
        yield tree


def test_add_node_group_adds_a_built_group_node(node_editor, urp):
    toon = importlib.import_module(urp.__name__ + ".node_groups.toon")
    tree = node_editor
    assert bpy.ops.urp.add_node_group(group="URP Toon Ramp") == {"FINISHED"}
    added = tree.nodes.active
    assert added.bl_idname == "ShaderNodeGroup" and added.node_tree.name == "URP Toon Ramp"
    assert added.node_tree.get("urp_version") == next(s for s in toon.all_specs() if s.name == "URP Toon Ramp").version
    # Adding it again reuses the group.
    bpy.ops.urp.add_node_group(group="URP Toon Ramp")
    assert "URP Toon Ramp.001" not in bpy.data.node_groups


def test_add_node_group_refuses_the_wrong_tree_type(node_editor):
    tree = node_editor
    count = len(tree.nodes)
    with pytest.raises(RuntimeError, match="GeometryNodeTree"):
        bpy.ops.urp.add_node_group(group="URP Outline Hull")
    assert len(tree.nodes) == count and "URP Outline Hull" not in bpy.data.node_groups


def test_update_node_groups_rebuilds_outdated_groups_in_place(fresh, registry):
    scene = fresh
    helpers.sun(scene, (0.5, 0, 0))
    ob = helpers.mesh_object(scene, "Ball", "sphere", color=(1, 0, 0))
    registry.get("toon_simple").hooks.apply(scene, [ob], registry.get("toon_simple").resolve())
    assert not bpy.ops.urp.update_node_groups.poll()
    group = bpy.data.node_groups["URP Toon Simple"]
    pointer = group.as_pointer()
    group.nodes.remove(group.nodes["round"])
    group["urp_version"] = 0
    log = _draw(bpy.types.VIEW3D_PT_urp, bpy.context)
    assert ("operator", ("urp.update_node_groups",), {"text": "Update 1 Node Group(s)", "icon": "FILE_REFRESH"}) in log
    assert bpy.ops.urp.update_node_groups() == {"FINISHED"}
    group = bpy.data.node_groups["URP Toon Simple"]
    assert group.as_pointer() == pointer and "round" in group.nodes and group["urp_version"] >= 1
    assert ob.active_material.node_tree.nodes["URP"].node_tree == group


def test_a_scene_recipe_section_offers_apply_to_scene_bake_and_clear(urp, registry):
    import importlib
    from types import SimpleNamespace

    ui = importlib.import_module(urp.__name__ + ".addon.ui")
    recipe = registry.Recipe(
        "test_scene", "Test Scene", "Test", "A scene recipe", ("cycles",), target="SCENE",
        extra_params=(registry.Param("count", "Count", "INT", 2, min=1, description="How many"),),
        impl=registry.Hooks(lambda *a: "", lambda *a: None, bake=lambda scene, params: iter(()),
                            clear=lambda scene: None))
    log = []
    ui.draw_recipe(Recorder(log), SimpleNamespace(scene=None), recipe, SimpleNamespace(count=5))
    buttons = [(args[0], kwargs.get("text")) for kind, args, kwargs in log if kind == "operator"]
    assert buttons == [("urp.apply_test_scene", "Apply to Scene"), ("urp.bake", None), ("urp.clear", None),
                       ("urp.create_demo_scene", None)]
    assert ("set", "count", 5) in log and ("set", "recipe", "test_scene") in log


def test_post_groups_go_into_a_compositor_tree_of_the_users(fresh):
    tree = helpers.compat.new_compositor_tree(fresh, "My Compositing")
    with helpers.node_editor(tree):
        for name in ("URP Color Lookup", "URP Sobel Outline", "URP Ambient Occlusion", "URP Stencil"):
            assert bpy.ops.urp.add_node_group(group=name) == {"FINISHED"}
            assert tree.nodes.active.bl_idname == "CompositorNodeGroup" and tree.nodes.active.node_tree.name == name
        with pytest.raises(RuntimeError, match="ShaderNodeTree"):
            bpy.ops.urp.add_node_group(group="URP Toon Ramp")


def test_compositor_sections_and_redo_panels_hold_no_pass_or_image_input(fresh, registry):
    """Only real parameters are parameters: a compositor recipe's sidebar settings and its operator (the redo
    panel) hold its parameters and none of the inputs the apply links (render passes, images, the chain)."""
    found = 0
    for recipe in registry.recipes():
        if not recipe.specs or recipe.groups()[0].tree_type != "CompositorNodeTree":
            continue
        found += 1
        linked = {registry.snake(s.name) for s in recipe.groups()[0].linked_inputs()}
        settings = {p.identifier for p in getattr(fresh.urp, recipe.id).bl_rna.properties} - {"rna_type", "name"}
        redo = {p.identifier for p in getattr(bpy.ops.urp, "apply_" + recipe.id).get_rna_type().properties}
        params = {p.id for p in recipe.params}
        assert settings == params and redo - {"rna_type"} == params, recipe.id
        assert linked and not linked & params, recipe.id
    assert found >= 4
