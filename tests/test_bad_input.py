"""The review's bad-input classes, tried as a user would: non-finite numbers, failed applies, our data recognised by
its marker and never by its name, light drivers bound by socket identity, linked trees."""

import math

import bpy
import pytest

import helpers
from helpers import compat


def _ball(scene, name="Ball"):
    helpers.sun(scene, (0.5, 0, 0))
    ob = helpers.mesh_object(scene, name, "sphere", color=(1, 0, 0))
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob
    return ob


@pytest.mark.parametrize("op, values", [("apply_toon_ramp", {"bands": "nan:#000000"}),
                                        ("apply_outline_hull", {"thickness": math.inf}),
                                        ("apply_outline_hull", {"thickness": math.nan})])
def test_operators_refuse_non_finite_numbers(fresh, op, values):
    ob = _ball(fresh)
    try:
        result = getattr(bpy.ops.urp, op)(**values)
    except RuntimeError as exc:  # the operator reported an error
        assert "finite" in str(exc)
        result = {"CANCELLED"}
    if result == {"FINISHED"}:  # Blender clamped the value to the property's range: it must be finite now
        for mod in ob.modifiers:
            for value, _attribute in compat.modifier_inputs(mod).values():
                assert not isinstance(value, float) or math.isfinite(value)
        node = ob.active_material.node_tree.nodes.get("URP")
        if node is not None:
            assert all(math.isfinite(s.default_value) for s in node.inputs if s.type == "VALUE")
    else:
        assert ob.active_material.name == "Ball" and not ob.modifiers


def test_a_group_with_another_interface_is_refused_and_the_users_material_kept(fresh, registry, builder):
    scene = fresh
    ob = _ball(scene)
    recipe = registry.get("toon_simple")
    recipe.hooks.apply(scene, [ob], recipe.resolve())
    toon = ob.active_material
    group = toon.node_tree.nodes["URP"].node_tree
    nodes = sorted(n.name for n in toon.node_tree.nodes)
    # A newer add-on's group: another interface and a higher version, which this add-on never downgrades.
    shades = next(it for it in builder.interface_sockets(group, "INPUT") if it.name == "Shades")
    group.interface.remove(shades)
    group[builder.VERSION_KEY] = 99
    with pytest.raises(RuntimeError, match="has no input 'Shades'"):
        bpy.ops.urp.apply_toon_simple(shades=5)
    assert ob.active_material == toon and sorted(n.name for n in toon.node_tree.nodes) == nodes
    assert toon.node_tree.nodes["URP"].node_tree == group


def test_our_data_is_found_by_marker_not_by_name(fresh, registry):
    scene = fresh
    ob = _ball(scene)
    # The user's own modifier and material under our names.
    mine = bpy.data.node_groups.new("Mine", "GeometryNodeTree")  # passes the geometry through
    for in_out in ("INPUT", "OUTPUT"):
        mine.interface.new_socket("Geometry", in_out=in_out, socket_type="NodeSocketGeometry")
    mine.links.new(mine.nodes.new("NodeGroupInput").outputs[0], mine.nodes.new("NodeGroupOutput").inputs[0])
    users_mod = ob.modifiers.new("URP Outline", "NODES")
    users_mod.node_group = mine
    users_mat = helpers.compat.new_material("URP Outline")
    outline = registry.get("outline_hull")
    for _ in range(3):
        assert bpy.ops.urp.apply_outline_hull(thickness=0.05) == {"FINISHED"}
    assert users_mod.node_group == mine and users_mat.get("urp_recipe") is None
    ours = [m for m in ob.modifiers if m.node_group is not None and m.node_group.get("urp_spec")]
    assert len(ours) == 1, "applying again stacked a second hull"
    assert len([m for m in bpy.data.materials if m.get("urp_recipe") == "outline_hull"]) == 1
    assert not [m.name for m in bpy.data.materials if m.name.startswith("URP Outline.00")][1:]
    ours[0].name = "My renamed outline"
    outline.hooks.apply(scene, [ob], outline.resolve({"thickness": 0.07}))
    assert len([m for m in ob.modifiers if m.node_group == ours[0].node_group]) == 1
    evaluated = ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    assert len(evaluated.vertices) == 2 * len(ob.data.vertices)


def test_light_drivers_follow_the_socket_not_its_position(fresh, registry, builder):
    scene = fresh
    ob = _ball(scene)
    recipe = registry.get("toon_simple")
    recipe.hooks.apply(scene, [ob], recipe.resolve())
    tree = ob.active_material.node_tree
    group = tree.nodes["URP"].node_tree
    # A later spec inserts an input before Light Direction.
    extra = group.interface.new_socket("Inserted", in_out="INPUT", socket_type="NodeSocketFloat")
    group.interface.move(extra, 1)
    paths = {fc.data_path.rsplit(".", 1)[0] for fc in tree.animation_data.drivers}
    assert [tree.path_resolve(p).name for p in paths] == ["Light Direction"]
    sun = next(o for o in scene.objects if o.type == "LIGHT")
    scene.frame_set(1)
    direction = tuple(tree.nodes["URP"].inputs["Light Direction"].default_value)
    expected = tuple(-sun.matrix_world.to_3x3().col[2])
    assert direction == pytest.approx(expected, abs=1e-4)


def test_add_node_group_refuses_a_linked_tree(fresh, tmp_path):
    library = tmp_path / "library.blend"
    mat = helpers.compat.new_material("Shared")
    mat.use_fake_user = True
    bpy.data.libraries.write(str(library), {mat})
    bpy.ops.wm.read_homefile(use_empty=True)
    with bpy.data.libraries.load(str(library), link=True) as (src, dst):
        dst.materials = ["Shared"]
    linked = bpy.data.materials["Shared"]
    assert linked.library is not None
    with helpers.node_editor(linked.node_tree):
        count = len(linked.node_tree.nodes)
        with pytest.raises(RuntimeError, match="linked from another file"):
            bpy.ops.urp.add_node_group(group="URP Toon Ramp")
        assert len(linked.node_tree.nodes) == count and "URP Toon Ramp" not in bpy.data.node_groups


def _path_params():
    from conftest import _source_registry

    return [(r.id, p.id, p.extensions[0]) for r in _source_registry().recipes() for p in r.params
            if p.type == "PATH" and p.extensions and not p.output]  # files read (an output is written: test_paths)


def _counts():
    return {name: len(getattr(bpy.data, name)) for name in ("images", "materials", "node_groups", "objects")}


@pytest.mark.parametrize("recipe_id, param, ext", _path_params())
def test_a_damaged_file_is_refused_naming_it_and_nothing_changes(fresh, applying, registry, tmp_path, recipe_id, param,
                                                                 ext):
    """Every file parameter, handed a file that is not what its name says (as a truncated download is)."""
    ob = _ball(fresh)
    # A camera that sees the ball: the decal's placement (on the ball, facing the camera) is checked first.
    helpers.ortho_camera(fresh, (0, -6, 0), (math.pi / 2, 0, 0), 4)
    damaged = tmp_path / f"damaged{ext}"
    damaged.write_bytes(b"\x89PNG\r\n not really\x00\x01")
    recipe = registry.get(recipe_id)
    before, materials = _counts(), [s.material for s in ob.material_slots]
    with pytest.raises(registry.RecipeError, match=f"damaged\\{ext}"):
        applying.apply_recipe(recipe, fresh, [ob], recipe.resolve({param: str(damaged)}))
    assert _counts() == before
    assert [s.material for s in ob.material_slots] == materials and not ob.modifiers
    assert compat.compositor_tree(fresh) is None
