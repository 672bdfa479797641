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
    recipe.hooks.apply(scene, [sphere], recipe.resolve({"shades": 4}))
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
    recipe.hooks.apply(scene, [sphere], recipe.resolve({"shades": 4}))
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
    mat = helpers.compat.new_material("M")
    node = mat.node_tree.nodes.new("ShaderNodeGroup")
    node.node_tree = group
    node.inputs["Light Color"].default_value = (0.42, 0.42, 0.42, 1.0)
    group["urp_version"] = 0
    builder.build(spec)
    assert tuple(node.inputs["Light Color"].default_value) == pytest.approx((0.42, 0.42, 0.42, 1.0))


def test_group_from_a_newer_addon_is_left_alone(fresh, builder, specs):
    toon = specs[0]
    group = builder.build(toon)
    group.nodes.remove(group.nodes["round"])
    group["urp_version"] = toon.version + 5
    builder.build(toon)
    assert "round" not in group.nodes and group["urp_version"] == toon.version + 5


def test_a_users_tree_with_our_name_is_never_touched(fresh, registry, builder):
    scene = fresh
    sphere = helpers.side_lit_sphere(scene, size=64)
    mine = bpy.data.node_groups.new("URP Toon Simple", "ShaderNodeTree")
    mine.nodes.new("ShaderNodeMath").name = "my math"
    other = bpy.data.node_groups.new("URP Outline Hull", "ShaderNodeTree")  # another tree type, same name
    recipe = registry.get("toon_simple")
    recipe.hooks.apply(scene, [sphere], recipe.resolve({"shades": 4}))
    assert [n.name for n in mine.nodes] == ["my math"] and builder.SPEC_KEY not in mine
    ours = sphere.active_material.node_tree.nodes["URP"].node_tree
    assert ours != mine and ours[builder.SPEC_KEY] == "URP Toon Simple"
    values = helpers.render(scene, "cycles", samples=4, name="beside_users")
    covered = values[..., 0][values[..., 3] > 0.999]
    assert helpers.share_near(covered, [k / 4 for k in range(5)]) > 0.9
    hull = builder.build(registry.get("outline_hull").groups()[0])
    assert hull != other and hull.bl_idname == "GeometryNodeTree" and len(other.nodes) == 0


def test_an_edited_group_is_noticed_and_rebuilt(fresh, registry, builder, urp):
    import importlib

    operators = importlib.import_module(urp.__name__ + ".addon.operators")
    scene = fresh
    sphere = helpers.side_lit_sphere(scene, size=64)
    recipe = registry.get("toon_simple")
    recipe.hooks.apply(scene, [sphere], recipe.resolve({"shades": 4}))
    group = sphere.active_material.node_tree.nodes["URP"].node_tree
    assert operators.stale_groups(cached=True) == []
    group.nodes.remove(group.nodes["round"])  # same version, different contents
    assert [(g.name, state) for g, _s, state in operators.stale_groups(cached=True)] == [(group.name, "modified")]
    applying = importlib.import_module(urp.__name__ + ".addon.applying")
    message = applying.apply_recipe(recipe, scene, [sphere], recipe.resolve({"shades": 4}))
    assert "rebuilt the edited node group(s) URP Toon Simple" in message
    assert "round" in group.nodes and operators.stale_groups() == []
    values = helpers.render(scene, "cycles", samples=4, name="edited_rebuilt")
    covered = values[..., 0][values[..., 3] > 0.999]
    assert helpers.share_near(covered, [k / 4 for k in range(5)]) > 0.9


def test_an_apply_builds_the_groups_its_values_use(fresh, registry, builder):
    """``Recipe.groups_for``: the groups whose ``used_when`` the values leave out stay unbuilt (Refraction's
    Method Screen groups under Method Traced, the Noise Gallery's other kinds and dimensions), the first always;
    the chosen groups' nested groups are built with them, each factory made once."""
    refraction = registry.get("refraction")
    traced = refraction.groups_for(refraction.resolve({"method": "TRACED"}))
    assert [s.name for s in traced] == ["URP Refraction"]
    screen = refraction.groups_for(refraction.resolve({"method": "SCREEN"}))
    assert [s.name for s in screen] == [s.name for s in refraction.groups()]
    noise = registry.get("noise_gallery")
    chosen = noise.groups_for(noise.resolve({"noise": "SIMPLEX", "dimensions": "2D"}))
    assert [s.name for s in chosen] == ["URP Gradient Noise", "URP Simplex Noise 2D"]
    memo: dict = {}
    assert [s.name for s in builder.nested(chosen[1], memo)] == ["URP Simplex Corners", "URP Simplex Octave 2D"]
    assert builder.nested(chosen[1], memo)[0] is builder.nested(chosen[1], memo)[0]  # made once
    builder.build_all(chosen)
    assert sorted(bpy.data.node_groups.keys()) == ["URP Gradient Noise", "URP Simplex Corners",
                                                   "URP Simplex Noise 2D", "URP Simplex Octave 2D"]


def _points_object(scene, count=3):
    mesh = bpy.data.meshes.new("Points")
    mesh.from_pydata([(float(i), 0.0, 0.0) for i in range(count)], [], [])
    ob = bpy.data.objects.new("Points", mesh)
    scene.collection.objects.link(ob)
    return ob


def _evaluated_positions(ob):
    evaluated = ob.evaluated_get(bpy.context.evaluated_depsgraph_get())
    return [tuple(v.co) for v in evaluated.data.vertices]


def test_simulation_zone_moves_points_frame_by_frame(fresh, builder, spec):
    """Points fall under gravity: velocity is zone state, position += velocity × Δt, velocity += g × Δt."""
    S, N, Z = spec.Socket, spec.Node, spec.Zone
    falling = spec.GroupSpec(
        "URP Test Falling", "GeometryNodeTree", 1, modifier=True,
        inputs=[S("Geometry", "GEOMETRY"), S("Gravity", "FLOAT", default=-9.81)],
        outputs=[S("Geometry", "GEOMETRY")],
        nodes={
            "sim_in": N("GeometryNodeSimulationInput"),
            "sim_out": N("GeometryNodeSimulationOutput"),
            "g": N("ShaderNodeCombineXYZ", label="(0, 0, g)"),
            "dv": N("ShaderNodeVectorMath", label="g Δt", props={"operation": "SCALE"}),
            "v": N("ShaderNodeVectorMath", label="v + g Δt", props={"operation": "ADD"}),
            "dx": N("ShaderNodeVectorMath", label="v Δt", props={"operation": "SCALE"}),
            "move": N("GeometryNodeSetPosition"),
        },
        zones=[Z("SIMULATION", "sim_in", "sim_out", items=[("VECTOR", "Velocity")])],
        links=[
            ("in:Geometry", "sim_in:Geometry"),
            ("in:Gravity", "g:Z"),
            ("g:Vector", "dv:Vector"), ("sim_in:Delta Time", "dv:Scale"),
            ("sim_in:Velocity", "v:Vector"), ("dv:Vector", "v:Vector#2"),
            ("v:Vector", "dx:Vector"), ("sim_in:Delta Time", "dx:Scale"),
            ("sim_in:Geometry", "move:Geometry"), ("dx:Vector", "move:Offset"),
            ("move:Geometry", "sim_out:Geometry"), ("v:Vector", "sim_out:Velocity"),
            ("sim_out:Geometry", "out:Geometry"),
        ],
    )
    scene = fresh
    scene.render.fps = 24
    ob = _points_object(scene)
    mod = ob.modifiers.new("Falling", "NODES")
    mod.node_group = builder.build(falling)
    dt, z, v = 1 / 24, 0.0, 0.0
    for frame in range(1, 7):
        scene.frame_set(frame)
        if frame > 1:  # the start frame is the initial state
            v += -9.81 * dt
            z += v * dt
        got = _evaluated_positions(ob)
        assert [p[0] for p in got] == pytest.approx([0.0, 1.0, 2.0])
        assert [p[2] for p in got] == pytest.approx([z] * 3, abs=1e-5), frame
    assert z < -0.2


def test_items_ramps_curves_and_nested_groups_work(fresh, builder, spec):
    S, N = spec.Socket, spec.Node
    lift = spec.GroupSpec(
        "URP Test Lift", "GeometryNodeTree", 1,
        inputs=[S("Geometry", "GEOMETRY"), S("Height", "FLOAT", default=1.0)],
        outputs=[S("Geometry", "GEOMETRY")],
        nodes={"z": N("ShaderNodeCombineXYZ"), "move": N("GeometryNodeSetPosition")},
        links=[("in:Height", "z:Z"), ("in:Geometry", "move:Geometry"), ("z:Vector", "move:Offset"),
               ("move:Geometry", "out:Geometry")],
    )
    outer = spec.GroupSpec(
        "URP Test Outer", "GeometryNodeTree", 1, modifier=True,
        inputs=[S("Geometry", "GEOMETRY")], outputs=[S("Geometry", "GEOMETRY")],
        nodes={
            "menu": N("GeometryNodeMenuSwitch", props={"data_type": "FLOAT"},
                      items=[("", "Low"), ("", "High"), ("", "Higher")], inputs={"Menu": "High", "High": 2.0}),
            "index": N("GeometryNodeIndexSwitch", props={"data_type": "FLOAT"}, items=[("", "")] * 3,
                       inputs={"Index": 2, "2": 0.5}),
            "sum": N("ShaderNodeMath", props={"operation": "ADD"}),
            "lift": N("GeometryNodeGroup", group=lift),
            "capture": N("GeometryNodeCaptureAttribute", items=[("FLOAT", "Height"), ("VECTOR", "Where")]),
            "bake": N("GeometryNodeBake", items=[("GEOMETRY", "Geometry")]),
        },
        links=[("menu:Output", "sum:Value"), ("index:Output", "sum:Value#2"),
               ("in:Geometry", "capture:Geometry"), ("capture:Geometry", "lift:Geometry"),
               ("sum:Value", "lift:Height"), ("lift:Geometry", "bake:Geometry"), ("bake:Geometry", "out:Geometry")],
    )
    shader = spec.GroupSpec(
        "URP Test Ramp", "ShaderNodeTree", 1, outputs=[S("Color", "COLOR")],
        nodes={
            "ramp": N("ShaderNodeValToRGB", ramp=[(0.0, (0, 0, 0, 1)), (0.3, (0.5, 0.5, 0.5, 1)), (0.8, (1, 1, 1, 1))],
                      ramp_interpolation="CONSTANT"),
            "curve": N("ShaderNodeFloatCurve", curves=[[(0.0, 1.0), (0.5, 0.5), (1.0, 0.0)]]),
        },
        links=[("curve:Value", "ramp:Fac"), ("ramp:Color", "out:Color")],  # "Factor" since 5.0: by identifier
    )
    scene = fresh
    ob = _points_object(scene, 2)
    mod = ob.modifiers.new("Outer", "NODES")
    mod.node_group = builder.build(outer)
    assert [p[2] for p in _evaluated_positions(ob)] == pytest.approx([2.5, 2.5])  # menu "High" + index 2
    assert [g.name for g in bpy.data.node_groups].count("URP Test Lift") == 1
    capture = mod.node_group.nodes["capture"]
    # The items' outputs in item order (5.3 adds a Selection output beside them).
    assert [s.name for s in capture.outputs if s.name in ("Height", "Where")] == ["Height", "Where"]
    group = builder.build(shader)
    ramp = group.nodes["ramp"].color_ramp
    assert [round(ramp.evaluate(x)[0], 3) for x in (0.1, 0.5, 0.9)] == [0.0, 0.5, 1.0]
    mapping = group.nodes["curve"].mapping
    assert mapping.evaluate(mapping.curves[0], 0.5) == pytest.approx(0.5, abs=1e-3)
    assert mapping.evaluate(mapping.curves[0], 0.0) == pytest.approx(1.0, abs=1e-3)


def test_every_socket_kind_builds_or_is_a_clear_spec_error(fresh, builder, spec):
    built, refused = set(), set()
    for tree_type in spec.TREE_TYPES:
        for kind in spec.SOCKET_TYPES:
            s = spec.GroupSpec(f"URP Test {kind} {tree_type}", tree_type, 1, inputs=[spec.Socket("X", kind)])
            try:
                group = builder.build(s)
            except builder.SpecError as exc:
                assert kind in str(exc) and tree_type in str(exc)
                refused.add((kind, tree_type))
            else:
                assert [it.socket_type for it in builder.interface_sockets(group, "INPUT")] == [spec.SOCKET_TYPES[kind]]
                built.add((kind, tree_type))
    assert {("ROTATION", "GeometryNodeTree"), ("MATRIX", "GeometryNodeTree"), ("MENU", "GeometryNodeTree"),
            ("COLLECTION", "GeometryNodeTree"), ("IMAGE", "GeometryNodeTree"), ("SHADER", "ShaderNodeTree")} <= built
    assert ("GEOMETRY", "CompositorNodeTree") in refused and ("ROTATION", "ShaderNodeTree") in refused
    assert not [g for g in bpy.data.node_groups if builder.SPEC_KEY not in g], "a failed build left a group behind"
    with pytest.raises(spec.SpecError, match="unknown kind 'QUATERNION'"):
        spec.Socket("Q", "QUATERNION")


def test_compositor_settings_as_attributes_or_input_sockets(fresh, builder, spec):
    N = spec.Node
    blur = spec.GroupSpec(
        "URP Test Blur", "CompositorNodeTree", 1,
        inputs=[spec.Socket("Image", "COLOR")], outputs=[spec.Socket("Image", "COLOR")],
        nodes={"blur": N("CompositorNodeBlur", props={"Size": (3.0, 4.0), "Type": "Gaussian"}),
               "mix": N("ShaderNodeMix", props={"data_type": "RGBA", "blend_type": "MULTIPLY"},
                        inputs={"Factor_Float": 1.0})},
        links=[("in:Image", "blur:Image"), ("blur:Image", "mix:A_Color"), ("mix:Result_Color", "out:Image")],
    )
    group = builder.build(blur)
    assert tuple(group.nodes["blur"].inputs["Size"].default_value) == pytest.approx((3.0, 4.0))
    blur_node = group.nodes["blur"]  # the filter is a menu socket since 5.0, a property before
    assert (blur_node.inputs["Type"].default_value if "Type" in blur_node.inputs else blur_node.filter_type) in (
        "Gaussian", "GAUSS")
    assert group.nodes["mix"].blend_type == "MULTIPLY"
    wrong = spec.GroupSpec("URP Test Wrong", "CompositorNodeTree", 1,
                           nodes={"blur": N("CompositorNodeBlur", props={"Radius": 3})})
    with pytest.raises(builder.SpecError, match="no setting or input 'Radius'"):
        builder.build(wrong)


def test_links_to_sockets_the_node_does_not_offer_are_refused_naming_the_link(fresh, builder, spec):
    """A Mix node set to Color has float and vector sockets too, unavailable; Random Value set to Float has one Max
    on 5.3 and three (two unavailable) before: a link to an unavailable socket would build a group that silently
    computes something else, on one version only, so the builder refuses it on every version."""
    N = spec.Node

    def group(name, links, nodes):
        return spec.GroupSpec(name, "GeometryNodeTree", 1, inputs=[spec.Socket("X", "FLOAT")],
                              outputs=[spec.Socket("Y", "FLOAT")], nodes=nodes, links=links)

    mix = {"mix": N("ShaderNodeMix", props={"data_type": "RGBA"})}
    with pytest.raises(builder.SpecError, match=r"link in:X -> mix:A_Float: socket 'A_Float' is unavailable"):
        builder.build(group("URP Test Unavailable", [("in:X", "mix:A_Float")], mix))
    random = {"random": N("FunctionNodeRandomValue", props={"data_type": "FLOAT"})}
    # 5.3 has one Max; 4.5 three, two of them unavailable: refused either way.
    with pytest.raises(builder.SpecError, match=r"link in:X -> random:Max#2: (no socket|socket 'Max#2' is unavail)"):
        builder.build(group("URP Test Second Max", [("in:X", "random:Max#2")], random))
    # By name, the one available socket of that name is taken, on every version.
    built = builder.build(group("URP Test Max", [("in:X", "random:Max"), ("random:Value", "out:Y")], random))
    node = built.nodes["random"]
    linked = [s for s in node.inputs if s.is_linked]
    assert [s.name for s in linked] == ["Max"] and helpers.compat.socket_available(linked[0])
    assert helpers.compat.socket_available(next(s for s in node.outputs if s.is_linked))
    assert not [g for g in bpy.data.node_groups if builder.SPEC_KEY not in g], "a failed build left a group behind"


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
