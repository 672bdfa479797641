"""The node-group builder: idempotent, versioned rebuilds in place, readable layout."""

import importlib
import itertools

import bpy
import pytest

import helpers
from conftest import MODULE


@pytest.fixture
def specs(urp):
    return importlib.import_module(f"{MODULE}.node_groups.toon").all_specs()


def test_building_twice_gives_one_group(fresh, builder, specs):
    first = [builder.build(s) for s in specs]
    counts = [len(g.nodes) for g in first]
    second = [builder.build(s) for s in specs]
    assert [g.as_pointer() for g in first] == [g.as_pointer() for g in second]
    assert sorted(bpy.data.node_groups.keys()) == sorted(s.name for s in specs)
    assert [len(g.nodes) for g in second] == counts
    # Forcing a rebuild also keeps one group of each name.
    [builder.build(s, force=True) for s in specs]
    assert sorted(bpy.data.node_groups.keys()) == sorted(s.name for s in specs)


def test_interface_follows_spec(fresh, builder, specs):
    for spec in specs:
        group = builder.build(spec)
        items = [it for it in group.interface.items_tree if it.item_type == "SOCKET"]
        assert [it.name for it in items if it.in_out == "INPUT"] == [s.name for s in spec.inputs]
        assert [it.name for it in items if it.in_out == "OUTPUT"] == [s.name for s in spec.outputs]
        for s in spec.inputs:
            item = next(it for it in items if it.name == s.name and it.in_out == "INPUT")
            if s.default is not None and hasattr(item, "default_value"):
                assert tuple(item.default_value) == pytest.approx(s.default) if s.kind in {"COLOR", "VECTOR"} \
                    else item.default_value == pytest.approx(s.default)


def test_outdated_group_is_rebuilt_in_place_and_renders_right_again(fresh, registry, builder, specs):
    scene = fresh
    sphere = helpers.side_lit_sphere(scene, size=64)
    recipe = registry.get("toon_simple")
    recipe.apply(scene, [sphere], recipe.resolve({"shades": 4}))
    material = sphere.active_material
    group = bpy.data.node_groups["URP Toon Simple"]
    pointer = group.as_pointer()

    # An older add-on's group: the rounding step is missing, so the sphere shades smoothly.
    group.nodes.remove(group.nodes["round"])
    group["urp_version"] = 0
    values = helpers.render(scene, "cycles", samples=4, name="old_group")
    covered = values[..., 0][values[..., 3] > 0.999]
    steps = [k / 4 for k in range(5)]
    assert helpers.share_near(covered, steps) < 0.6, "the sabotaged group should render a gradient"

    # A newer add-on rebuilds the same datablock: the material keeps using it and keeps its Shades value.
    recipe.apply(scene, [sphere], recipe.resolve({"shades": 4}))
    group = bpy.data.node_groups["URP Toon Simple"]
    assert group.as_pointer() == pointer and "URP Toon Simple.001" not in bpy.data.node_groups
    assert group["urp_version"] == next(s for s in specs if s.name == group.name).version
    assert material.node_tree.nodes["URP"].node_tree == group
    assert material.node_tree.nodes["URP"].inputs["Shades"].default_value == 4
    values = helpers.render(scene, "cycles", samples=4, name="rebuilt_group")
    covered = values[..., 0][values[..., 3] > 0.999]
    assert helpers.share_near(covered, steps) > 0.9


def test_rebuild_keeps_values_set_on_group_nodes(fresh, builder, specs):
    spec = next(s for s in specs if s.name == "URP Toon Ramp")
    group = builder.build(spec)
    mat = bpy.data.materials.new("M")
    node = mat.node_tree.nodes.new("ShaderNodeGroup")
    node.node_tree = group
    node.inputs["Mid Value"].default_value = 0.42
    group["urp_version"] = 0
    builder.build(spec)
    assert node.inputs["Mid Value"].default_value == pytest.approx(0.42)


def test_group_from_a_newer_addon_is_left_alone(fresh, builder, specs):
    spec = specs[0]
    group = builder.build(spec)
    group.nodes.remove(group.nodes["round"])
    group["urp_version"] = spec.version + 5
    builder.build(spec)
    assert "round" not in group.nodes and group["urp_version"] == spec.version + 5


def test_name_clash_with_another_tree_type_is_a_clear_error(fresh, builder, specs):
    spec = specs[0]
    bpy.data.node_groups.new(spec.name, "GeometryNodeTree")
    with pytest.raises(builder.SpecError, match="rename it"):
        builder.build(spec)


def _absolute(node):
    return node.location_absolute if hasattr(node, "location_absolute") else node.location


def test_layout_is_readable_frames_and_no_overlaps(fresh, builder, specs):
    for spec in specs:
        group = builder.build(spec)
        for key, node_spec in spec.nodes.items():
            node = group.nodes[key]
            if node_spec.frame:
                assert node.parent is not None and node.parent.label == spec.frames[node_spec.frame]
        boxes = []
        for node in group.nodes:
            if node.bl_idname == "NodeFrame":
                continue
            x, y = _absolute(node)
            boxes.append((node.name, x, x + node.width, y - builder.estimated_height(node), y))
        for a, b in itertools.combinations(boxes, 2):
            overlap = a[1] < b[2] and b[1] < a[2] and a[3] < b[4] and b[3] < a[4]
            assert not overlap, f"{spec.name}: {a[0]} overlaps {b[0]}"
        # Links run left to right, so the tree reads from the inputs to the outputs.
        for link in group.links:
            assert _absolute(link.from_node)[0] < _absolute(link.to_node)[0], (spec.name, link.from_node.name)
