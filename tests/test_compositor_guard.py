"""Compositor trees the chain cannot edit are refused before anything changes: our nodes linked by the user into a
loop (which the chain followed forever), and a tree linked from a library (whose added nodes Blender would not
save). Every post-processing recipe's Apply, and Clear, on each."""

from __future__ import annotations

import bpy
import pytest

import helpers
from conftest import RECIPE_IDS

# The post-processing recipes, and the values each needs to apply on a bare scene with a camera.
POST = {"lut_grading": {}, "outline_sobel": {}, "ssao": {"method": "ENGINE"},
        "stencil_xray": {"lens": "Lens", "see_through": "Desk"}}


@pytest.fixture
def stage(fresh):
    scene = fresh
    desk = bpy.data.collections.new("Desk")
    scene.collection.children.link(desk)
    helpers.mesh_object(scene, "Lens", "plane", size=1.0, location=(0, 0, 1))
    top = helpers.mesh_object(scene, "Top", "plane", size=2.0)
    for collection in list(top.users_collection):
        collection.objects.unlink(top)
    desk.objects.link(top)
    helpers.ortho_camera(scene, (0, 0, 10), (0, 0, 0), 4.0)
    return scene


def _state(scene):
    """The compositor tree's nodes and links, the view layers and every datablock's name: what an apply changes."""
    tree = helpers.compat.compositor_tree(scene)
    links = sorted((link.from_node.name, link.from_socket.identifier, link.to_node.name, link.to_socket.identifier)
                   for link in tree.links)
    blocks = {kind: sorted(getattr(bpy.data, kind).keys()) for kind in
              ("node_groups", "images", "collections", "objects", "materials", "scenes", "worlds")}
    return sorted(n.name for n in tree.nodes), links, [layer.name for layer in scene.view_layers], blocks


def test_the_post_recipes_are_the_registrys_compositor_recipes(registry):
    assert set(POST) <= set(RECIPE_IDS)


@pytest.mark.parametrize("recipe_id", sorted(POST))
def test_a_loop_of_our_nodes_is_refused_by_apply_and_clear_and_nothing_changes(stage, applying, registry,
                                                                               recipe_id):
    scene = stage
    lut, sobel = registry.get("lut_grading"), registry.get("outline_sobel")
    applying.apply_recipe(lut, scene, [], lut.resolve({}))
    applying.apply_recipe(sobel, scene, [], sobel.resolve({}))
    tree = helpers.compat.compositor_tree(scene)
    ours = {node.node_tree.name: node for node in tree.nodes if node.bl_idname == "CompositorNodeGroup"}
    # The chain is Render Layers -> Sobel -> Color Lookup -> output; the user feeds the lookup back into Sobel.
    tree.links.new(ours["URP Color Lookup"].outputs[0], ours["URP Sobel Outline"].inputs[0])
    before = _state(scene)
    recipe = registry.get(recipe_id)
    with pytest.raises(registry.RecipeError, match="loop"):
        applying.apply_recipe(recipe, scene, [], recipe.resolve(POST[recipe_id]))
    assert _state(scene) == before
    with pytest.raises(RuntimeError, match="loop"):  # the operator's one-line error (background mode raises it)
        bpy.ops.urp.clear(recipe="lut_grading")
    assert _state(scene) == before


@pytest.mark.skipif(not helpers.compat.COMPOSITOR_IS_GROUP,
                    reason="on 4.5 the compositor tree is the scene's own: it is linked only with a linked scene")
@pytest.mark.parametrize("recipe_id", sorted(POST))
def test_a_compositor_tree_linked_from_a_library_is_refused(stage, applying, registry, tmp_path, recipe_id):
    scene = stage
    library = tmp_path / "compositing.blend"
    tree = helpers.compat.new_compositor_tree(scene, "Studio Compositing")
    tree.use_fake_user = True
    bpy.data.libraries.write(str(library), {tree})
    helpers.compat.set_compositor_tree(scene, None)
    bpy.data.node_groups.remove(tree)
    with bpy.data.libraries.load(str(library), link=True) as (source, target):
        target.node_groups = ["Studio Compositing"]
    (linked,) = target.node_groups
    helpers.compat.set_compositor_tree(scene, linked)
    before = _state(scene)
    recipe = registry.get(recipe_id)
    with pytest.raises(registry.RecipeError, match="Make it local"):
        applying.apply_recipe(recipe, scene, [], recipe.resolve(POST[recipe_id]))
    assert _state(scene) == before
