"""Scene recipes: the shared compositor chain in URP's order (measured in pixels), pass hooks, bakes with progress
and cancel, clears, and all-or-nothing applies. Test recipes are registered for the test and removed after."""

import contextlib
import math

import bpy
import numpy as np
import pytest

import helpers


@contextlib.contextmanager
def registered(registry, recipe):
    registry.register_recipe(recipe)
    try:
        yield recipe
    finally:
        registry.unregister_recipe(recipe.id)


def _grade_spec(spec, name, blend, value):
    """A compositor group: Image (blend) value, e.g. MULTIPLY 0.5 or ADD 0.25."""
    return spec.GroupSpec(
        name, "CompositorNodeTree", 1,
        inputs=[spec.Socket("Image", "COLOR", default=(0, 0, 0, 1))], outputs=[spec.Socket("Image", "COLOR")],
        nodes={"mix": spec.Node("ShaderNodeMix", props={"data_type": "RGBA", "blend_type": blend},
                                inputs={"Factor_Float": 1.0, "B_Color": (value, value, value, 1.0)})},
        links=[("in:Image", "mix:A_Color"), ("mix:Result_Color", "out:Image")],
    )


def _post_recipe(registry, compositor, builder, spec, recipe_id, stage, blend, value):
    group_spec = _grade_spec(spec, f"URP Test {recipe_id}", blend, value)

    def apply(scene, objects, params):
        compositor.place(scene, recipe_id, builder.build(group_spec), compositor.STAGES[stage])
        return f"placed {recipe_id}"

    def clear(scene):
        compositor.remove(scene, recipe_id)

    return registry.Recipe(recipe_id, recipe_id, "Test", "A test post-process", ("cycles",), target="SCENE",
                           impl=registry.Hooks(apply, lambda scene, params: None, clear=clear))


@pytest.fixture
def post(urp, registry, builder, spec):
    import importlib

    compositor = importlib.import_module(urp.__name__ + ".addon.compositor")
    half = _post_recipe(registry, compositor, builder, spec, "test_half", "ambient_occlusion", "MULTIPLY", 0.5)
    lift = _post_recipe(registry, compositor, builder, spec, "test_lift", "color_grading", "ADD", 0.25)
    with registered(registry, half), registered(registry, lift):
        yield half, lift, compositor


def _white_card(scene):
    """A plane emitting exactly 1.0 filling an 8 x 8 orthographic view: every pixel is 1 before compositing."""
    plane = helpers.mesh_object(scene, "Card", "plane", size=4)
    mat = helpers.compat.new_material("White")
    tree = mat.node_tree
    tree.nodes.clear()
    emit = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(emit.outputs[0], tree.nodes.new("ShaderNodeOutputMaterial").inputs[0])
    plane.data.materials.append(mat)
    helpers.black_world(scene)
    helpers.ortho_camera(scene, (0, 0, 5), (0, 0, 0), 2.0)
    helpers.setup(scene, 8, 8)
    scene.render.film_transparent = False


def _value(scene, name):
    return float(np.median(helpers.render(scene, "cycles", samples=1, name=name)[..., 0]))


def test_post_processes_chain_in_urps_order_whatever_the_apply_order(fresh, applying, post):
    half, lift, compositor = post
    scene = fresh
    _white_card(scene)
    assert _value(scene, "plain") == pytest.approx(1.0, abs=1e-3)
    applying.apply_recipe(lift, scene, [], {})  # grading applied first...
    applying.apply_recipe(half, scene, [], {})  # ...still runs after ambient occlusion: 1 × 0.5 + 0.25
    assert _value(scene, "both") == pytest.approx(0.75, abs=1e-3)
    applying.apply_recipe(half, scene, [], {})  # applying again updates its node, adds none
    assert len([n for n in helpers.compat.compositor_tree(scene).nodes if n.bl_idname == "CompositorNodeGroup"]) == 2
    assert bpy.ops.urp.clear(recipe="test_half") == {"FINISHED"}  # removal reconnects the chain: 1 + 0.25
    assert _value(scene, "lift_only") == pytest.approx(1.25, abs=1e-3)
    bpy.ops.urp.clear(recipe="test_lift")
    assert _value(scene, "none") == pytest.approx(1.0, abs=1e-3)


def test_a_users_compositor_tree_is_kept_and_ours_goes_in_front_of_its_output(fresh, applying, post):
    half, lift, compositor = post
    scene = fresh
    _white_card(scene)
    tree = helpers.compat.new_compositor_tree(scene, "My Compositing")
    layers = tree.nodes.new("CompositorNodeRLayers")
    mine = tree.nodes.new("ShaderNodeMix")
    mine.name = "My dimmer"
    mine.data_type, mine.blend_type = "RGBA", "MULTIPLY"
    socket = {s.identifier: s for s in [*mine.inputs, *mine.outputs]}
    socket["Factor_Float"].default_value = 1.0
    socket["B_Color"].default_value = (0.8, 0.8, 0.8, 1.0)
    out = helpers.compat.compositor_output(tree)
    tree.links.new(layers.outputs["Image"], socket["A_Color"])
    tree.links.new(socket["Result_Color"], out.inputs[0])
    applying.apply_recipe(lift, scene, [], {})
    assert helpers.compat.compositor_tree(scene) == tree and "My dimmer" in tree.nodes
    assert _value(scene, "user_then_lift") == pytest.approx(0.8 + 0.25, abs=1e-3)
    compositor.remove(scene, "test_lift")
    assert _value(scene, "user_only") == pytest.approx(0.8, abs=1e-3)


class _Baker:
    """Hooks of a test scene recipe: a bake in four steps that commits only after its last one."""

    def __init__(self):
        self.fail = False

    passes = ("use_pass_normal", "use_pass_z")

    def bake(self, scene, params):
        staged = []
        for i in range(4):
            staged.append(params["count"] * (i + 1))
            yield i + 1, 4, f"step {i + 1}"
        scene["urp_test_bake"] = staged  # commit: reached only when the bake ran to its end

    def clear(self, scene):
        scene.pop("urp_test_bake", None)


@pytest.fixture
def baker(urp, registry):
    hooks = _Baker()

    def apply(scene, objects, params):
        bpy.data.meshes.new("made by the apply")
        if hooks.fail:
            raise registry.RecipeError("failed half way")
        return "applied"

    recipe = registry.Recipe(
        "test_bake", "Test Bake", "Test", "A scene recipe with a bake", ("cycles",), target="SCENE",
        extra_params=(registry.Param("count", "Count", "INT", 2, description="Count (no minimum on purpose)"),),
        impl=registry.Hooks(apply, lambda scene, params: None, passes=hooks.passes, bake=hooks.bake,
                            clear=hooks.clear))
    with registered(registry, recipe):
        yield recipe, hooks


def test_scene_recipe_enables_its_passes_and_bakes_with_progress(fresh, applying, baker, capfd):
    recipe, hooks = baker
    scene = fresh
    layer = scene.view_layers[0]
    layer.use_pass_normal = layer.use_pass_z = False
    assert applying.apply_recipe(recipe, scene, [], recipe.resolve()) == "applied"
    assert layer.use_pass_normal and layer.use_pass_z
    capfd.readouterr()
    assert bpy.ops.urp.bake(recipe="test_bake") == {"FINISHED"}
    lines = [line for line in capfd.readouterr().out.splitlines() if line.startswith("[")]
    assert lines == ["[1/4] step 1", "[2/4] step 2", "[3/4] step 3", "[4/4] step 4"]
    assert list(scene["urp_test_bake"]) == [2, 4, 6, 8]
    bpy.ops.urp.clear(recipe="test_bake")
    assert "urp_test_bake" not in scene


def test_a_cancelled_bake_keeps_the_previous_bake(fresh, applying, baker):
    recipe, hooks = baker
    scene = fresh
    applying.run_bake(recipe, scene, recipe.resolve(), report=lambda line: None)
    steps = hooks.bake(scene, recipe.resolve({"count": 10}))
    next(steps), next(steps)
    steps.close()  # what Esc does in the modal operator
    assert list(scene["urp_test_bake"]) == [2, 4, 6, 8]


def test_a_failed_apply_leaves_the_file_as_it_was(fresh, applying, baker, registry):
    recipe, hooks = baker
    scene = fresh
    hooks.fail = True
    layer = scene.view_layers[0]
    layer.use_pass_normal = False
    meshes = len(bpy.data.meshes)
    with pytest.raises(registry.RecipeError, match="half way"):
        applying.apply_recipe(recipe, scene, [], recipe.resolve())
    assert len(bpy.data.meshes) == meshes and not layer.use_pass_normal


def test_a_failed_demo_leaves_no_scene_or_data_behind(fresh, stage, registry):
    def build_demo(scene, params):
        stage.demo_stage(scene)
        raise registry.RecipeError("the demo failed after making its objects")

    recipe = registry.Recipe("test_bad_demo", "Bad Demo", "Test", "Fails", ("cycles",), target="SCENE",
                             impl=registry.Hooks(lambda *a: "", build_demo))
    counts = {name: len(getattr(bpy.data, name)) for name in ("scenes", "objects", "meshes", "materials", "lights",
                                                              "cameras", "worlds")}
    with registered(registry, recipe):
        with pytest.raises(RuntimeError, match="failed after"):
            bpy.ops.urp.create_demo_scene(recipe="test_bad_demo")
    assert {name: len(getattr(bpy.data, name)) for name in counts} == counts


def test_parameters_of_every_kind_become_properties(urp, registry):
    import importlib

    properties = importlib.import_module(urp.__name__ + ".addon.properties")
    P = registry.Param
    params = [P("n", "N", "INT", 3, description="no minimum"), P("x", "X", "FLOAT", math.pi, description="free"),
              P("look", "Look", "ENUM", "a", choices=(("a", "A", ""), ("b", "B", "")), description="choice"),
              P("lut", "LUT", "PATH", "", description="file"), P("bed", "Bed", "OBJECT", "", description="object"),
              P("label", "Label", "STRING", "", description="text")]
    for p in params:
        for operator in (False, True):
            assert properties.bpy_property(p, operator=operator) is not None, p.id
