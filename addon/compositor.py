"""One compositor tree that every post-processing recipe shares, chained in URP's order.

Each recipe is one group node in the scene's compositor tree (``compat.compositor_tree``: the node group on
``scene.compositing_node_group`` in 5.x, the scene's own tree in 4.5), marked with its recipe id and its stage.
The chain of our nodes sits right in front of the tree's output (Group Output in 5.x, Composite in 4.5): whatever fed the output before
(Render Layers, or the user's own nodes) feeds the first of ours. Placing a recipe adds or updates its node and
relinks the chain in stage order; removing one takes its node out and reconnects the rest. Nodes the user added
are kept as they are.
"""

from __future__ import annotations

from .. import compat
from . import editable, ownership
from .base import RecipeError

TREE_NAME = "URP Compositing"
STAGE_KEY = "urp_stage"
# Helper nodes a recipe's group node reads from (an Image node with a LUT strip): "recipe id:group input".
HELPER_KEY = "urp_helper"

# URP's post-processing order: ambient occlusion first, then outlines, masks, colour grading last. Refraction's
# screen-space method is no post-process: URP draws it with the transparent objects, after the opaque ones (and
# their ambient occlusion) and before post-processing.
STAGES = {"ambient_occlusion": 100, "refraction": 150, "outline": 200, "stencil": 300, "color_grading": 400}

_SPACING = 260.0


def _output(tree):
    return compat.compositor_output(tree)


def render_layers(tree, scene):
    """The tree's Render Layers node for ``scene`` (made when there is none)."""
    for node in tree.nodes:
        if node.bl_idname == "CompositorNodeRLayers" and node.scene in (scene, None):
            return node
    node = tree.nodes.new("CompositorNodeRLayers")
    node.scene = scene
    node.location = (-400, 0)
    return node


def ensure_tree(scene):
    """The scene's compositor tree: the user's own if there is one, else a new one rendering the image."""
    tree = compat.compositor_tree(scene)
    if tree is None:
        tree = compat.new_compositor_tree(scene, TREE_NAME)
        out = _output(tree)
        tree.links.new(render_layers(tree, scene).outputs["Image"], out.inputs[0])
    return tree


def _ours(node, recipe_id: str | None = None) -> bool:
    """One of the recipes' group nodes in the chain (any recipe's, or ``recipe_id``'s)."""
    return node.bl_idname == "CompositorNodeGroup" and ownership.is_ours(node, recipe_id)


def find(tree, recipe_id: str):
    """The recipe's node in ``tree``, or None; none in a tree linked from a library (or an override of one): it is
    the library's, and Clear leaves it alone."""
    if tree is None or editable.problem(tree, override_keeps=False) is not None:
        return None
    return next((n for n in tree.nodes if _ours(n, recipe_id)), None)


def check(scene) -> None:
    """Refuse, before any change, a compositor tree the chain cannot edit: one linked from a library (or an
    override of one), whose nodes Blender would not save (a ParamError: the file cannot take the apply), or one where
    our nodes were linked into a loop, which the chain would follow forever (a RecipeError). Each names what to do."""
    tree = compat.compositor_tree(scene)
    if tree is None:
        return
    # 4.5: the scene's own tree, linked or overridden with the scene.
    owner, what = (scene, "The compositor node tree of the scene") if tree.is_embedded_data else \
        (tree, "The compositor node tree")
    editable.require(owner, what, "the nodes added to it", override_keeps=False,
                     fix="Make it local (or give the scene a compositor tree of its own)")
    chain(tree)


def chain(tree):
    """(source socket, our nodes from first to last) feeding the Group Output's first input. Our nodes linked into
    a loop (the user's link from one's output into another's input) are a RecipeError, not an endless walk."""
    target = _output(tree).inputs[0]
    nodes = []
    source = target.links[0].from_socket if target.is_linked else None
    while source is not None and _ours(source.node):
        if source.node in nodes:
            raise RecipeError(f"The compositor's URP nodes are linked in a loop through {source.node.label!r}: "
                              "remove the link that feeds one of them back into another, then apply again")
        nodes.insert(0, source.node)
        first = source.node.inputs[0]
        source = first.links[0].from_socket if first.is_linked else None
    return source, nodes


def _relink(tree, source, nodes):
    out = _output(tree)
    previous = source
    x = out.location.x - _SPACING * len(nodes)
    for node in nodes:
        if previous is not None:
            tree.links.new(previous, node.inputs[0])
        elif node.inputs[0].is_linked:
            tree.links.remove(node.inputs[0].links[0])
        previous = node.outputs[0]
        node.location = (x, out.location.y)
        x += _SPACING
    if previous is not None:
        tree.links.new(previous, out.inputs[0])


def helper(tree, recipe_id: str, key: str, bl_idname: str, node, row: int = 0):
    """The recipe's helper node ``key`` (made when missing) of type ``bl_idname``, placed below ``node``."""
    tag = f"{recipe_id}:{key}"
    found = next((n for n in tree.nodes if n.get(HELPER_KEY) == tag and n.bl_idname == bl_idname), None)
    if found is None:
        found = tree.nodes.new(bl_idname)
        found[HELPER_KEY] = tag
        found.label = f"{key} ({node.label})"
    found.location = (node.location.x - 60, node.location.y - 260 * (row + 1))
    return found


def place(scene, recipe_id: str, group, stage: int, passes: dict[str, str] | None = None,
          images: dict | None = None):
    """Add or update the recipe's group node in the chain. ``passes`` links group inputs to render passes
    (group input name -> Render Layers output name); ``images`` feeds group inputs from Image nodes showing
    the given images (group input name -> bpy Image). Returns the node."""
    tree = ensure_tree(scene)
    source, nodes = chain(tree)
    node = find(tree, recipe_id)
    if node is None:
        node = tree.nodes.new("CompositorNodeGroup")
        ownership.mark(node, recipe_id)
    elif node in nodes:
        nodes.remove(node)
    node.node_tree = group
    node.label = group.name
    node[STAGE_KEY] = stage
    nodes.append(node)
    nodes.sort(key=lambda n: n[STAGE_KEY])
    _relink(tree, source, nodes)
    if passes:
        layers = render_layers(tree, scene)
        for group_input, pass_name in passes.items():
            tree.links.new(compat.render_pass(layers, pass_name), node.inputs[group_input])
    for row, (group_input, image) in enumerate((images or {}).items()):
        source = helper(tree, recipe_id, group_input, "CompositorNodeImage", node, row)
        source.image = image
        tree.links.new(source.outputs["Image"], node.inputs[group_input])
    return node


def remove(scene, recipe_id: str) -> bool:
    """Take the recipe's node out of the chain and reconnect the rest; False when it was not there."""
    tree = compat.compositor_tree(scene)
    node = find(tree, recipe_id)
    if node is None:
        return False
    source, nodes = chain(tree)
    if node in nodes:
        nodes.remove(node)
    tree.nodes.remove(node)
    for extra in [n for n in tree.nodes if str(n.get(HELPER_KEY, "")).startswith(recipe_id + ":")]:
        tree.nodes.remove(extra)
    _relink(tree, source, nodes)
    return True
