"""Decal projectors in Blender: the wire box, its receivers' tagged nodes and drivers, the splat image, placing
(the e-book's AddDecal) and removing; a scene recipe whose Clear removes every projector."""

from __future__ import annotations

import math
import random
from collections.abc import Mapping

import bpy
import numpy as np
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Matrix, Vector

from ...node_groups import builder
from .. import applying, editable, kinds, ownership, shading, stage
from ..registry import RecipeError
from ..recipes.decal import (DECAL, DEFAULT_IMAGE, ID_KEY, INHERIT, LINKED_INPUTS, RECEIVERS_KEY, SCALE_INVARIANT,
                             SURFACE_OFFSET)

# ---------------------------------------------------------------------------------------------- projectors


def projectors(scene=None):
    obs = scene.objects if scene is not None else bpy.data.objects
    return [ob for ob in ownership.find_all(obs, DECAL.id) if ID_KEY in ob]


def _box_mesh(name, width, height, depth, pivot):
    cx, cy, cz = pivot[0], pivot[1], -pivot[2]  # Unity's forward +Z is Blender's -Z
    xs, ys, zs = (cx - width / 2, cx + width / 2), (cy - height / 2, cy + height / 2), (cz - depth / 2, cz + depth / 2)
    verts = [(x, y, z) for z in zs for y in ys for x in xs]
    edges = [(0, 1), (1, 3), (3, 2), (2, 0), (4, 5), (5, 7), (7, 6), (6, 4), (0, 4), (1, 5), (2, 6), (3, 7)]
    # The projection direction: a short arrow from the box's top face centre.
    verts += [(cx, cy, zs[1]), (cx, cy, zs[1] - min(depth, width, height) * 0.4)]
    edges.append((8, 9))
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, edges, [])
    return mesh


def box_centre(params) -> Vector:
    """The box's centre in its frame (``box_frame``): Pivot, whose +Z (Unity's forward) is Blender's -Z."""
    x, y, z = params["pivot"]
    return Vector((x, y, -z))


def box_frame(matrix, scale_mode: str) -> Matrix:
    """The space in which a projector placed at ``matrix`` has its box, Width x Height x Projection Depth around
    ``box_centre``: under Inherit from Hierarchy the projector's own (its scale multiplies the box); under Scale
    Invariant the same with each axis made unit length, the scale dropped as the group's Projector Scale and the
    URP Decal Box modifier drop it (the e-book's "URP Decal Projection properties", Scale Mode)."""
    matrix = Matrix(matrix)
    if scale_mode == INHERIT:
        return matrix
    return matrix @ Matrix.Diagonal([1.0 / matrix.col[i].xyz.length for i in range(3)] + [1.0])


def _new_projector(scene, matrix, params, box_group=None):
    """The projector object: its wire box mesh from Width, Height, Projection Depth and Pivot, and under Scale
    Invariant (``box_group``) the URP Decal Box modifier that keeps the box at that size whatever the scale."""
    mesh = _box_mesh("URP Decal", params["width"], params["height"], params["projection_depth"], params["pivot"])
    ob = bpy.data.objects.new("URP Decal", mesh)
    if box_group is not None:
        ob.modifiers.new(box_group.name, "NODES").node_group = box_group
    ob.matrix_world = matrix
    ob.display_type = "WIRE"
    ob.hide_render = True
    ob.visible_camera = ob.visible_shadow = False
    taken = {p[ID_KEY] for p in projectors()}
    ownership.mark(ob, DECAL.id, **{ID_KEY: next(i for i in iter(lambda: random.randrange(1, 2**31 - 1), None)
                                                 if i not in taken)})
    scene.collection.objects.link(ob)
    return ob


def _box_corners_local(matrix, ob):
    """The receiver's world bounding box corners in the space of a projector placed at ``matrix``."""
    to_local = matrix.inverted() @ ob.matrix_world
    return [to_local @ Vector(c) for c in ob.bound_box]


def receivers(scene, matrix, params):
    """Mesh objects whose bounds meet the box of a projector placed at ``matrix`` (their bounding boxes in its
    space overlap it). Linked ones too: their materials are refused (``_materials``), not passed over unseen."""
    half = (params["width"] / 2, params["height"] / 2, params["projection_depth"] / 2)
    centre = box_centre(params)
    frame = box_frame(matrix, params["scale_mode"])
    out = []
    shown = applying.rendered_collections(scene)
    for ob in scene.objects:
        if ob.type != "MESH" or ownership.is_ours(ob, DECAL.id) or not applying.renders(ob, scene, shown):
            continue
        corners = _box_corners_local(frame, ob)
        if all(min(c[a] for c in corners) <= centre[a] + half[a] and max(c[a] for c in corners) >= centre[a] - half[a]
               for a in range(3)):
            out.append(ob)
    return out


# ---------------------------------------------------------------------------------------------- receivers


def _principled(material):
    if material is None or material.node_tree is None:
        return None
    return next((n for n in material.node_tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled"), None)


def _tag(node, decal_id):
    node[ID_KEY] = decal_id
    return node


def _attach(material, projector, group, image, values, scale_mode, normal_image=None):
    """Add the decal's nodes to ``material`` in front of its Principled BSDF's Base Color (and Normal, with a
    normal map)."""
    tree = material.node_tree
    bsdf = _principled(material)
    decal_id = projector[ID_KEY]
    base = bsdf.inputs["Base Color"]
    x, y = bsdf.location.x - 900, bsdf.location.y + 300 + 60 * len([n for n in tree.nodes if ID_KEY in n])
    coords = _tag(tree.nodes.new("ShaderNodeTexCoord"), decal_id)
    coords.object = projector
    coords.label = f"Decal space: {projector.name}"
    node = _tag(tree.nodes.new("ShaderNodeGroup"), decal_id)
    node.node_tree = group
    node.label = f"URP Decal: {projector.name}"
    texture = _tag(tree.nodes.new("ShaderNodeTexImage"), decal_id)
    texture.image = image
    texture.extension = "REPEAT"  # Tiling repeats the image; the group's Mask keeps it inside the box
    amount = _tag(tree.nodes.new("ShaderNodeMath"), decal_id)
    amount.operation = "MULTIPLY"
    amount.label = "Mask × alpha"
    mix = _tag(tree.nodes.new("ShaderNodeMix"), decal_id)
    mix.data_type = "RGBA"
    mix.label = f"Decal {projector.name}"
    for i, n in enumerate((coords, node, texture, amount, mix)):
        n.location = (x + 190 * i, y)
    ins = {s.identifier: s for s in mix.inputs}
    outs = {s.identifier: s for s in mix.outputs}
    if base.is_linked:
        tree.links.new(base.links[0].from_socket, ins["A_Color"])
    else:
        ins["A_Color"].default_value = tuple(base.default_value)
    tree.links.new(coords.outputs["Object"], node.inputs["Coordinates"])
    tree.links.new(node.outputs["UV"], texture.inputs["Vector"])
    tree.links.new(node.outputs["Mask"], amount.inputs[0])
    tree.links.new(texture.outputs["Alpha"], amount.inputs[1])
    tree.links.new(amount.outputs[0], ins["Factor_Float"])
    tree.links.new(texture.outputs["Color"], ins["B_Color"])
    tree.links.new(outs["Result_Color"], base)
    shading.set_inputs(node, values)
    _drive_axis(tree, node, projector)
    if scale_mode == SCALE_INVARIANT:
        _drive_scale(tree, node, projector)
    else:
        node.inputs["Projector Scale"].default_value = (1.0, 1.0, 1.0)
    if normal_image is not None:
        _attach_normal(tree, bsdf, node, amount, normal_image, decal_id, (x, y - 260))


def _attach_normal(tree, bsdf, node, amount, image, decal_id, location):
    """The decal's normal map, mixed over the surface's normal by the same mask × alpha."""
    texture = _tag(tree.nodes.new("ShaderNodeTexImage"), decal_id)
    texture.image = image
    texture.extension = "REPEAT"  # tiled as the base colour image
    normal_map = _tag(tree.nodes.new("ShaderNodeNormalMap"), decal_id)
    mix = _tag(tree.nodes.new("ShaderNodeMix"), decal_id)
    mix.data_type = "VECTOR"
    mix.label = "Decal normal"
    for i, n in enumerate((texture, normal_map, mix)):
        n.location = (location[0] + 380 + 190 * i, location[1])
    ins = {s.identifier: s for s in mix.inputs}
    outs = {s.identifier: s for s in mix.outputs}
    target = bsdf.inputs["Normal"]
    if target.is_linked:
        tree.links.new(target.links[0].from_socket, ins["A_Vector"])
    else:
        geometry = _tag(tree.nodes.new("ShaderNodeNewGeometry"), decal_id)
        geometry.location = (location[0] + 190, location[1] - 200)
        tree.links.new(geometry.outputs["Normal"], ins["A_Vector"])
    tree.links.new(node.outputs["UV"], texture.inputs["Vector"])
    tree.links.new(texture.outputs["Color"], normal_map.inputs["Color"])
    tree.links.new(normal_map.outputs["Normal"], ins["B_Vector"])
    tree.links.new(amount.outputs[0], ins["Factor_Float"])
    tree.links.new(outs["Result_Vector"], target)


def _drive_axis(tree, node, projector):
    """The projector's world +Z on the group's Projector Axis, from its world rotation (simple expressions)."""
    quat = [(c, "TRANSFORMS", projector, "ROT_" + c.upper()) for c in "wxyz"]
    path = shading.socket_path(node, "Projector Axis")
    for axis, expr in enumerate(("2*(x*z+w*y)", "2*(y*z-w*x)", "1-2*(x*x+y*y)")):
        shading.driver(tree, path, axis, expr, quat)


def _drive_scale(tree, node, projector):
    """Scale Invariant: the projector's world scale (the length of each axis of its world matrix) on the group's
    Projector Scale, with simple expressions, so the projector's scale cancels out of its object coordinates."""
    path = shading.socket_path(node, "Projector Scale")
    for axis, name in enumerate("XYZ"):
        shading.driver(tree, path, axis, "s", [("s", "TRANSFORMS", projector, "SCALE_" + name)])


def _detach(material, decal_id):
    """Remove the decal's nodes (and drivers) from ``material``, reconnecting what fed them. True if any."""
    tree = material.node_tree
    ours = [n for n in tree.nodes if n.get(ID_KEY) == decal_id]
    if not ours:
        return False
    for mix in [n for n in ours if n.bl_idname == "ShaderNodeMix"]:
        kind = "Vector" if mix.data_type == "VECTOR" else "Color"
        ins = {s.identifier: s for s in mix.inputs}
        outs = {s.identifier: s for s in mix.outputs}
        a = ins[f"A_{kind}"]
        source = a.links[0].from_socket if a.is_linked else None
        if source is not None and source.node.get(ID_KEY) == decal_id:
            source = None  # the Geometry normal we added: the input goes back to unlinked
        for target in [link.to_socket for link in outs[f"Result_{kind}"].links]:
            if source is not None:
                tree.links.new(source, target)
            else:
                for link in list(target.links):
                    tree.links.remove(link)
                if kind == "Color":
                    target.default_value = tuple(a.default_value)
    if tree.animation_data:
        names = {n.name for n in ours}
        for fc in list(tree.animation_data.drivers):
            if any(f'nodes["{name}"]' in fc.data_path for name in names):
                tree.animation_data.drivers.remove(fc)
    for n in ours:
        tree.nodes.remove(n)
    return True


def prune() -> int:
    """Remove the nodes of decals whose projector is gone (deleted by hand): without it their Texture
    Coordinate would fall back to the receiver's own space and show the decal there. Returns materials changed."""
    changed = 0
    for mat in bpy.data.materials:
        if mat.node_tree is None or editable.problem(mat, override_keeps=False) is not None:
            continue
        orphans = {n[ID_KEY] for n in mat.node_tree.nodes
                   if ID_KEY in n and n.bl_idname == "ShaderNodeTexCoord" and n.object is None}
        changed += sum(_detach(mat, decal_id) for decal_id in orphans)
    return changed


def remove_decal(projector) -> int:
    """Remove a projector and everything it added to its receivers; returns the materials it had changed."""
    decal_id = projector[ID_KEY]
    changed = sum(_detach(m, decal_id) for m in bpy.data.materials
                  if m.node_tree is not None and editable.problem(m, override_keeps=False) is None)
    bpy.data.objects.remove(projector)
    return changed


# ---------------------------------------------------------------------------------------------- placing


def decal_image(params):
    """The decal's base colour image: the file in ``image``, or a splat made by the add-on (packed)."""
    if params["image"]:
        return shading.load_image(params["image"])
    return ownership.find(bpy.data.images, DECAL.id) or _splat_image()


def _normal_image(params):
    """The optional normal map (tangent space, read as data), or None."""
    return shading.load_image(params["normal_map"], colorspace="Non-Color") if params["normal_map"] else None


def _splat_image():
    """A paint splat with soft edges and transparent surroundings, in the e-book's decal colours."""
    n = 256
    y, x = np.mgrid[0:n, 0:n] / (n - 1) * 2 - 1
    angle, radius = np.arctan2(y, x), np.hypot(x, y)
    edge = 0.62 + 0.1 * np.sin(7 * angle) + 0.05 * np.sin(13 * angle + 1.0)
    alpha = np.clip((edge - radius) / 0.04, 0.0, 1.0)
    rgba = np.zeros((n, n, 4))
    rgba[..., 0], rgba[..., 1], rgba[..., 2] = 0.95, 0.45 * (1 - radius), 0.08
    rgba[..., 3] = alpha
    return ownership.mark(shading.packed_image(DEFAULT_IMAGE, rgba), DECAL.id)


def add_decal(scene, matrix, params):
    """A projector with ``matrix`` (its -Z is the projection direction) and its receivers. Returns the projector."""
    _check_scene(scene)
    matrix = _check_matrix(matrix)
    materials = _materials(receivers(scene, matrix, params))  # checks first: a material it cannot go into
    image = decal_image(params)
    normal_image = _normal_image(params)
    projection, box = DECAL.groups()
    group = builder.build(projection)
    values = DECAL.socket_values(params)
    applying.require_inputs(group, [*LINKED_INPUTS, *values])
    invariant = params["scale_mode"] == SCALE_INVARIANT
    projector = _new_projector(scene, matrix, params, builder.build(box) if invariant else None)
    for mat in materials:
        _attach(mat, projector, group, image, values, params["scale_mode"], normal_image)
    projector[RECEIVERS_KEY] = sorted(mat.name for mat in materials)
    return projector


def _materials(objects) -> list:
    """The materials of ``objects`` the decal goes into (those with a Principled BSDF), each once; a ParamError for
    one Blender would not keep the decal's nodes in (linked from a library, or a library override)."""
    found = {}
    for ob in objects:
        for slot in ob.material_slots:
            mat = slot.material
            if mat is not None and mat.name_full not in found and _principled(mat) is not None:
                editable.require(mat, f"The decal's box meets {ob.name!r}, whose material",
                                 "the decal's nodes added to it", override_keeps=False,
                                 fix="Place the decal elsewhere, or make the material local")
                found[mat.name_full] = mat
    return list(found.values())


def _vector(value, what: str) -> Vector:
    """Three finite numbers as a Vector, or ValueError naming the argument (before anything changes)."""
    try:
        numbers = [float(v) for v in value]
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be three numbers (x, y, z), not {value!r}") from None
    if len(numbers) != 3 or not all(math.isfinite(v) for v in numbers):
        raise ValueError(f"{what} must be three finite numbers (x, y, z), not {tuple(numbers)}")
    return Vector(numbers)


def _check_matrix(matrix) -> Matrix:
    """A 4 x 4 placement of finite numbers whose axes span space (a projector needs a box), or ValueError."""
    try:
        matrix = Matrix(matrix)
    except (TypeError, ValueError):
        raise ValueError(f"matrix must be a 4 x 4 matrix, not {matrix!r}") from None
    if len(matrix.row) != 4 or len(matrix.col) != 4 or not all(math.isfinite(v) for row in matrix for v in row):
        raise ValueError("matrix must be a 4 x 4 matrix of finite numbers")
    if abs(matrix.to_3x3().determinant()) < 1e-12:
        raise ValueError("matrix has a zero scale (its axes are flat): the decal's box would have no volume")
    return matrix


def placement(point, normal, roll: float):
    """The e-book's AddDecal: at ``point`` moved SURFACE_OFFSET along ``normal``, projecting along -normal
    (local -Z), turned by ``roll`` radians about the normal. A 4 x 4 Matrix; ValueError for a point or normal that
    is not three finite numbers, a zero normal, or a roll that is not a finite number."""
    point = _vector(point, "point")
    normal = _vector(normal, "normal")
    if normal.length < 1e-9:
        raise ValueError(f"normal must point somewhere: {tuple(normal)} has no direction")
    try:
        roll = float(roll)
    except (TypeError, ValueError):
        raise ValueError(f"roll must be a number of radians, not {roll!r}") from None
    if not math.isfinite(roll):
        raise ValueError(f"roll must be a finite number of radians, not {roll}")
    z = normal.normalized()
    helper = Vector((0.0, 0.0, 1.0)) if abs(z.z) < 0.9 else Vector((1.0, 0.0, 0.0))
    x = helper.cross(z).normalized()
    y = z.cross(x)
    basis = Matrix((x, y, z)).transposed() @ Matrix.Rotation(roll, 3, "Z")
    matrix = basis.to_4x4()
    matrix.translation = point + SURFACE_OFFSET * z
    return matrix


def place_decal(scene, point, normal, params=None, roll=None):
    """Add a decal on a surface at ``point`` with ``normal`` (the e-book's AddDecal): a random roll about the
    normal unless ``roll`` (radians) is given. For scripts; the click tool calls it too.

    Bad arguments (a NaN point, a zero normal, unknown or out-of-range parameters) raise ValueError or KeyError
    naming them before anything changes."""
    _check_scene(scene)
    if params is not None and not isinstance(params, Mapping):
        raise ValueError(f"params must be a dict of parameter values, not {params!r}")
    params = DECAL.resolve(params or {})
    if roll is None:
        roll = random.uniform(0.0, 2.0 * math.pi)
    return add_decal(scene, placement(point, normal, roll), params)


def _check_scene(scene):
    if not isinstance(scene, bpy.types.Scene):
        raise ValueError(f"scene must be a bpy.types.Scene, not {scene!r}")
    if scene.library is not None:
        raise ValueError(f"scene {scene.name!r} is linked from another file and can't be changed here")


def _camera_ray(camera, target):
    """(origin, direction) of the camera's ray through the world point ``target`` (orthographic cameras too)."""
    view = (camera.matrix_world.to_3x3() @ Vector((0.0, 0.0, -1.0))).normalized()
    eye = camera.matrix_world.translation
    if camera.data.type == "ORTHO":
        return target - view * ((target - eye).dot(view) + 1.0), view
    return eye.copy(), (target - eye).normalized()


def facing_hit(scene, objects):
    """(object, point, normal) where the scene camera sees the first of ``objects`` (meshes that render), on the
    ray through its bounds' centre; None when there is no camera or no ray meets one of them."""
    camera = scene.camera
    if camera is None:
        return None
    depsgraph = bpy.context.evaluated_depsgraph_get()
    for ob in applying.rendered([o for o in objects if o.type == "MESH"], scene):
        centre = ob.matrix_world @ (sum((Vector(c) for c in ob.bound_box), Vector()) / 8)
        origin, direction = _camera_ray(camera, centre)
        to_local = ob.matrix_world.inverted()
        hit, point, normal, _index = ob.ray_cast(to_local @ origin, (to_local.to_3x3() @ direction).normalized(),
                                                 depsgraph=depsgraph)
        if hit:
            world_normal = (to_local.to_3x3().transposed() @ normal).normalized()
            if world_normal.dot(direction) > 0:  # the back of a one-sided surface: face the camera anyway
                world_normal = -world_normal
            return ob, ob.matrix_world @ point, world_normal
    return None


def _apply(scene, objects, params):
    """Apply to Scene: with meshes given (the selection, the CLI's --objects), a decal on the first one's surface
    where the camera sees it, facing the camera; with none, at the 3D cursor, projecting along its -Z."""
    meshes = [ob for ob in objects if ob.type == "MESH"]
    if meshes:
        found = facing_hit(scene, meshes)
        if found is None:
            why = "the scene has no camera" if scene.camera is None else "the camera sees none of them"
            raise RecipeError(f"Cannot place the decal on {', '.join(ob.name for ob in meshes[:4])}: {why}")
        ob, point, normal = found
        projector = add_decal(scene, placement(point, normal, 0.0), params)
        where = f"on {ob.name!r} at ({', '.join(f'{v:.3g}' for v in point)}) facing the camera"
    else:
        projector = add_decal(scene, scene.cursor.matrix.copy(), params)
        where = "at the 3D cursor"
    count = len(projector[RECEIVERS_KEY])
    return f"URP Decal {projector.name!r} {where}: {count} material(s) receive it"


def unseen(scene, objects, params):
    """Why the newest decal does not show in the render (no visible surface receives it, or it is out of the
    camera's view), or None."""
    made = projectors(scene)
    if not made:
        return None
    # A new projector is linked last into the scene's own collection (scene.objects lists it first).
    newest = [ob for ob in scene.collection.objects if ob in made]
    projector = (newest or made)[-1]
    if not projector.get(RECEIVERS_KEY):
        return (f"the decal {projector.name!r} is on no visible surface: no rendering mesh with a Principled BSDF "
                "material meets its box")
    camera = scene.camera
    if camera is None:
        return f"the decal {projector.name!r} cannot be seen: the scene has no camera"
    centre = box_frame(projector.matrix_world, params["scale_mode"]) @ box_centre(params)
    x, y, depth = world_to_camera_view(scene, camera, centre)
    if depth <= 0 or not (0 <= x <= 1 and 0 <= y <= 1):
        return f"the decal {projector.name!r} is outside the camera's view"
    return None


def _clear(scene):
    for projector in projectors(scene):
        remove_decal(projector)


# ------------------------------------------------------------------------------------------------------ demo


def _demo(scene, params):
    """The chapter's scene: a few shapes on a floor, decals wrapping a step's corner and a curved object."""

    def box(name, size, location, color):
        return stage.mesh_object(scene, name, stage.box(name, size), location, name, color)

    box("Floor", (10, 10, 0.1), (0, 0, -0.05), (0.55, 0.55, 0.58))
    box("Step", (2.0, 1.6, 0.8), (-1.4, 0.4, 0.4), (0.35, 0.45, 0.6))
    stage.mesh_object(scene, "Ball", stage.uv_sphere("Ball", radius=0.8), (1.5, 0.2, 0.8), "Ball", (0.8, 0.8, 0.75))
    stage.demo_setting(scene, sun_energy=3.0, sun_rotation=(40, 0, 30), camera_location=(0.2, -7.6, 4.4),
                       camera_rotation=(62, 0, 2), world_name="URP Decal World", world_color=(0.3, 0.32, 0.36),
                       samples=(16, 8))
    # Over the step's front corner, tilted so it wraps the top and the front face.
    corner = placement((-1.4, -0.4, 0.8), (0.0, -0.6, 0.8), math.radians(15))
    add_decal(scene, corner, params)
    # On the ball, through the placement function as a click would.
    place_decal(scene, (1.5, -0.35, 1.35), (0.0, -0.7, 0.7), params, roll=math.radians(40))
    # Straight down on the floor.
    place_decal(scene, (0.2, -1.6, 0.0), (0.0, 0.0, 1.0), {**params, "width": 1.2, "height": 1.2}, roll=0.3)


HOOKS = {
    DECAL.id: kinds.scene(DECAL, apply=_apply, clear=_clear, build_demo=_demo, unseen=unseen, uses_objects=True),
}
