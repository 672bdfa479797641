"""Probe volumes in Blender: fitting and placing the global and local volumes once per scenario, switching
scenarios, baking into copies swapped in at the end, clearing the bakes, and the e-book's light probes to compare
with (a scene recipe with a bake and a gallery view)."""

from __future__ import annotations

import bpy
import numpy as np
from mathutils import Vector
from mathutils.bvhtree import BVHTree

from ... import compat
from .. import applying, farm, kinds, stage
from ..recipes.probe_volume import (ACTIVE_KEY, KIND_KEY, PROBE_VOLUME, SCENARIO_KEY, SCENARIOS, TAG_KEY,
                                    VOLUME_NAMES, WORLD_KEY, fit, fit_walls)
from ..registry import RecipeError

# ------------------------------------------------------------------------------------------------ placement


def _meshes(scene, objects):
    """The meshes among ``objects`` that render in ``scene``, not ours."""
    return [ob for ob in applying.rendered(objects, scene) if ob.type == "MESH" and KIND_KEY not in ob]


def scene_bounds(scene, objects):
    """World-space (low, high) corners of the meshes among ``objects`` that render in ``scene``, or None."""
    bpy.context.view_layer.update()  # objects made or moved since the last update hold stale matrices
    corners = [ob.matrix_world @ Vector(c) for ob in _meshes(scene, objects) for c in ob.bound_box]
    if not corners:
        return None
    return ([min(c[i] for c in corners) for i in range(3)], [max(c[i] for c in corners) for i in range(3)])


def volumes(scene, kind=None, scenario=None):
    return [ob for ob in scene.objects if ob.type == "LIGHT_PROBE" and ob.get(KIND_KEY)
            and (kind is None or ob[KIND_KEY] == kind) and (scenario is None or ob.get(SCENARIO_KEY) == scenario)]


def walls(objects, low, high):
    """The middles of the walls enclosing the inside of the box ``low``..``high`` (world space) among the meshes
    ``objects``: (low, high) planes per axis, and how many of the six sides have a wall. From points across the
    box's middle, rays go both ways along each axis; where both first meet a surface facing them (the inside of
    an enclosure, not the inside of a solid or an opening), the wall runs from that surface to where its solid
    ends. Each side takes its outermost wall (a table in the way is nearer); a side no ray pair finds enclosed
    keeps the box's side."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    points, faces = [], []
    for ob in objects:
        evaluated = ob.evaluated_get(depsgraph)
        mesh = evaluated.to_mesh()
        co = np.empty(len(mesh.vertices) * 3, dtype=np.float64)
        mesh.vertices.foreach_get("co", co)
        matrix = np.array(evaluated.matrix_world, dtype=np.float64)
        co = co.reshape(-1, 3) @ matrix[:3, :3].T + matrix[:3, 3]
        flip = evaluated.matrix_world.determinant() < 0  # mirrored: the winding, so the normals, turn over
        start = len(points)
        faces.extend([start + v for v in (reversed(p.vertices) if flip else p.vertices)] for p in mesh.polygons)
        points.extend(map(tuple, co))
        evaluated.to_mesh_clear()
    found = [list(low), list(high)]
    if not faces:
        return found[0], found[1], 0
    tree = BVHTree.FromPolygons(points, faces)

    def wall(origin, axis, sign):
        direction = Vector([0.0, 0.0, 0.0])
        direction[axis] = sign
        location, normal, _, _ = tree.ray_cast(origin, direction)
        if location is None or normal.dot(direction) >= 0:
            return None  # nothing that way (an opening), or the ray starts inside a solid
        end, normal_out, _, _ = tree.ray_cast(location + direction * 1e-4, direction)
        return (location[axis] + end[axis]) / 2 if end is not None and normal_out.dot(direction) > 0 else location[axis]

    sides = 0
    ts = (0.1, 0.3, 0.5, 0.7, 0.9)
    for axis in range(3):
        u, v = [a for a in range(3) if a != axis]
        pairs = []
        for tu in ts:
            for tv in ts:
                origin = Vector([0.0, 0.0, 0.0])
                origin[axis] = (low[axis] + high[axis]) / 2
                origin[u] = low[u] + (high[u] - low[u]) * tu
                origin[v] = low[v] + (high[v] - low[v]) * tv
                a, b = wall(origin, axis, -1.0), wall(origin, axis, 1.0)
                if a is not None and b is not None:
                    pairs.append((a, b))
        if pairs:
            found[0][axis], found[1][axis] = min(p[0] for p in pairs), max(p[1] for p in pairs)
            sides += 2
    return found[0], found[1], sides


def _place(scene, kind, placement, scenario, name_suffix=""):
    centre, half, probes = placement
    found = [ob for ob in volumes(scene, kind, scenario) if ob.get(TAG_KEY, "") == name_suffix]
    if found:
        ob = found[0]
    else:
        data = bpy.data.lightprobes.new(f"{VOLUME_NAMES[kind]}{name_suffix}", "VOLUME")
        label = dict((s[0], s[1]) for s in SCENARIOS)[scenario]
        ob = bpy.data.objects.new(f"{VOLUME_NAMES[kind]}{name_suffix} [{label}]", data)
        scene.collection.objects.link(ob)
        ob[KIND_KEY], ob[SCENARIO_KEY], ob[TAG_KEY] = kind, scenario, name_suffix
    same = (all(abs(a - b) < 1e-5 for a, b in zip((*ob.location, *ob.scale, *ob.rotation_euler), (*centre, *half, 0, 0, 0)))
            and (ob.data.resolution_x, ob.data.resolution_y, ob.data.resolution_z) == tuple(probes))
    if not same:  # touching the placement at all drops the bake: leave an unchanged one alone
        ob.location, ob.scale, ob.rotation_euler = centre, half, (0, 0, 0)
        ob.data.resolution_x, ob.data.resolution_y, ob.data.resolution_z = probes
    return ob


def _settings(data, params):
    """The APV fixes on EEVEE's volume settings."""
    values = {"validity_threshold": params["validity_threshold"],
              "dilation_threshold": params["dilation_threshold"] if params["dilation"] else 0.0,
              "dilation_radius": params["dilation_radius"] if params["dilation"] else 0.0,
              "surface_bias": params["virtual_offset"], "escape_bias": params["virtual_offset"] * 2.0,
              "normal_bias": params["normal_bias"], "view_bias": params["view_bias"],
              "facing_bias": 0.0 if params["leak_reduction"] == "VALIDITY_NORMAL" else 0.5,
              "capture_world": params["sky_occlusion"], "bake_samples": params["samples"]}
    for key, value in values.items():
        if getattr(data, key) != value and not (isinstance(value, float) and abs(getattr(data, key) - value) < 1e-6):
            setattr(data, key, value)  # only what changed, so an unchanged volume keeps its bake


# ------------------------------------------------------------------------------------------------ scenarios


def set_scenario(scene, scenario):
    """Show the scenario's volumes, lights and world; hide the others' (their bakes stay)."""
    for ob in scene.objects:
        tag = ob.get(SCENARIO_KEY)
        if tag is None or ob.type not in ("LIGHT", "LIGHT_PROBE"):
            continue
        ob.hide_render = ob.hide_viewport = tag != scenario
    world = bpy.data.worlds.get(scene.get(WORLD_KEY + scenario, ""))
    if world is not None:
        scene.world = world
    scene[ACTIVE_KEY] = scenario


def _check(scene, params):
    pool = bpy.context.selected_objects if params["fit"] == "SELECTION" else scene.objects
    bounds = scene_bounds(scene, pool)
    if bounds is None:
        where = "selected" if params["fit"] == "SELECTION" else "in the scene"
        raise RecipeError(f"No mesh {where} to fit the probe volume to")
    return bounds


def _apply(scene, objects, params):
    low, high = _check(scene, params)
    spacing = float(params["spacing"][:-1])
    kept = bool(volumes(scene, "GLOBAL")) and not params["recalculate"]
    made = [(volumes(scene, "GLOBAL", s[0]) or [None])[0] if kept else None for s in SCENARIOS]
    made = [ob or _place(scene, "GLOBAL", fit(low, high, spacing), s[0]) for ob, s in zip(made, SCENARIOS)]
    for ob in volumes(scene):
        _settings(ob.data, params)
    set_scenario(scene, params["scenario"])
    probes = made[0].data
    scenario = f"scenario {params['scenario'].title()}"
    if kept:
        return (f"Probe volumes kept where they are ({probes.resolution_x} x {probes.resolution_y} x "
                f"{probes.resolution_z} probes; Recalculate Positions moves them); {scenario}")
    size = " x ".join(f"{b - a:.3g}" for a, b in zip(low, high))
    return (f"Probe volume over {size} m at {spacing:g} m spacing: {probes.resolution_x} x {probes.resolution_y} x "
            f"{probes.resolution_z} probes, one per scenario; {scenario}. Bake to light it")


def add_local(scene, objects, params):
    """A denser volume for the inside of ``objects`` (a room, a tent), in every scenario; where volumes overlap
    EEVEE uses the smaller one, so it wins inside. Its boundary probes lie in the enclosure's walls (``walls``,
    ``fit_walls``): invalid there, EEVEE fills them from the room's side, so the bright outside does not leak
    in; one more layer of probes lies beyond the walls, so EEVEE does not blend the coarse global volume in
    along them. Where no wall encloses a side, the volume reaches one spacing past the objects there."""
    bounds = scene_bounds(scene, objects)
    if bounds is None:
        raise RecipeError("Select the meshes the local probe volume should surround")
    spacing = float(params["local_spacing"][:-1])
    low, high, sides = walls(_meshes(scene, objects), *bounds)
    tag = f" {len({ob.get(TAG_KEY) for ob in volumes(scene, 'LOCAL')}) + 1}"
    made = [_place(scene, "LOCAL", fit_walls(low, high, spacing), s[0], tag) for s in SCENARIOS]
    for ob in made:
        _settings(ob.data, params)
    set_scenario(scene, scene.get(ACTIVE_KEY, params["scenario"]))
    r = made[0].data
    return (f"Local probe volume at {spacing:g} m spacing: {r.resolution_x} x {r.resolution_y} x {r.resolution_z} "
            f"probes, its outer probes in the walls on {sides} of 6 sides")


# ------------------------------------------------------------------------------------------------ bake, clear


def _bake_one(ob):
    with bpy.context.temp_override(active_object=ob, object=ob, selected_objects=[ob]):
        bpy.ops.object.lightprobe_cache_bake("EXEC_DEFAULT", subset="ACTIVE")


def _bake(scene, params):
    """Each scenario's volumes under its lighting, baked into copies; the copies replace the volumes after the
    last step (closing the generator early discards them: the previous bake stays)."""
    todo = [ob for s in SCENARIOS for ob in volumes(scene, scenario=s[0])]
    if params["bake_selected"]:
        todo = [ob for ob in todo if ob.select_get() or any(o.select_get() and o.get(TAG_KEY) ==
                                                              ob.get(TAG_KEY) and o.get(KIND_KEY) ==
                                                              ob.get(KIND_KEY) for o in volumes(scene))]
    if not todo:
        raise RecipeError("No probe volume to bake: apply Probe Volume first" if not params["bake_selected"]
                          else "No probe volume selected")
    active = scene.get(ACTIVE_KEY, params["scenario"])
    staged, committed = [], False
    try:
        for i, ob in enumerate(todo):
            set_scenario(scene, ob[SCENARIO_KEY])
            copy = ob.copy()
            for coll in ob.users_collection:
                coll.objects.link(copy)
            ob.hide_render = ob.hide_viewport = True
            copy.hide_render = copy.hide_viewport = False
            staged.append((ob, copy))
            _bake_one(copy)
            yield i + 1, len(todo), f"{ob.name}: {ob.data.resolution_x * ob.data.resolution_y * ob.data.resolution_z} probes"
        for ob, copy in staged:
            name = ob.name
            bpy.data.objects.remove(ob)
            copy.name = name
            copy[BAKED_KEY] = _fingerprint(copy)
        committed = True
    finally:
        if not committed:
            for ob, copy in staged:
                bpy.data.objects.remove(copy)
        set_scenario(scene, active)


def _clear(scene):
    found = volumes(scene)
    for ob in found:
        with bpy.context.temp_override(active_object=ob, object=ob, selected_objects=[ob]):
            bpy.ops.object.lightprobe_cache_free("EXEC_DEFAULT", subset="ACTIVE")
        ob.pop(BAKED_KEY, None)
    return f"Cleared the baked data of {len(found)} probe volume(s)"


BAKED_KEY = "urp_baked"  # on a baked volume: its placement and settings when baked (_fingerprint)
_BAKED_SETTINGS = ("resolution_x", "resolution_y", "resolution_z", "bake_samples", "capture_world", "capture_indirect",
                   "capture_emission", "surfel_density", "capture_distance")


def _fingerprint(ob) -> str:
    """What the volume's bake depends on and Blender stores no flag for: where it is and how it samples."""
    placement = [round(v, 5) for v in (*ob.matrix_world.col[0], *ob.matrix_world.col[1], *ob.matrix_world.col[2],
                                       *ob.matrix_world.col[3])]
    settings = [getattr(ob.data, key) for key in _BAKED_SETTINGS if hasattr(ob.data, key)]
    return repr((placement, [round(v, 5) if isinstance(v, float) else v for v in settings]))


def _bake_states(scene):
    """What a farm needs of the probe volumes' bakes (addon/farm.py): EEVEE keeps them in the .blend; one never
    baked, or moved or changed since its bake, needs a bake. Blender has no flag for a baked volume: the add-on's
    bake records each volume's fingerprint."""
    found = volumes(scene)
    if not found:
        return []
    unbaked = [ob.name for ob in found if BAKED_KEY not in ob]
    changed = [ob.name for ob in found if BAKED_KEY in ob and ob[BAKED_KEY] != _fingerprint(ob)]
    problem = ""
    if unbaked:
        problem = f"not baked ({', '.join(unbaked)})" if len(unbaked) < len(found) else "not baked"
    elif changed:
        problem = f"is stale: {', '.join(changed)} moved or changed since the bake"
    return [farm.BakeState(PROBE_VOLUME.id, f"{len(found)} probe volume(s)", farm.IN_FILE, problem)]


def light_probes(scene, objects, samples):
    """The e-book's "light probes" to compare APV with: 8 probes at the corners of ``objects``' bounds (a
    baked 2 x 2 x 2 volume, in no scenario). Returns the probe object; remove it when done."""
    low, high = scene_bounds(scene, objects)
    ob = bpy.data.objects.new("URP Light Probes", bpy.data.lightprobes.new("URP Light Probes", "VOLUME"))
    scene.collection.objects.link(ob)
    ob.location = [(a + b) / 2 for a, b in zip(low, high)]
    ob.scale = [(b - a) / 2 * 2.0 for a, b in zip(low, high)]  # 2 cells per axis: centres at ± half the size
    ob.data.resolution_x = ob.data.resolution_y = ob.data.resolution_z = 2
    ob.data.bake_samples = samples
    _bake_one(ob)
    return ob


def _views(scene):
    """The e-book's light probes vs APV: the demo in EEVEE with 8 probes at the room's corners instead."""

    def prepare():
        shown = [ob for ob in volumes(scene) if not ob.hide_render]
        for ob in shown:
            ob.hide_render = True
        probes = light_probes(scene, [ob for ob in scene.objects if ob.type == "MESH" and not ob.animation_data],
                              PROBE_VOLUME.param("samples").default)

        def restore():
            bpy.data.objects.remove(probes)
            for ob in shown:
                ob.hide_render = False
        return restore

    return [("light probes", "eevee", prepare)]


# ------------------------------------------------------------------------------------------------ demo


def _demo(scene, params):
    """A room with a wide opening in its south wall: the sun falls through onto the floor, the bounce lights
    the room (what the probes capture); a ball moves through the room (a dynamic object lit by them). The
    global volume at 3 m spacing leaks the bright outside in through the walls; a local 1 m volume around
    the room is the fix (interior and exterior on separate volumes)."""
    room = bpy.data.collections.new("Room")
    scene.collection.children.link(room)
    walls = (("Floor", (0, 0, -0.1), (8, 8, 0.2)), ("Ceiling", (0, 0, 3.1), (8, 8, 0.2)),
             ("North Wall", (0, 4.1, 1.5), (8.4, 0.2, 3.4)), ("West Wall", (-4.1, 0, 1.5), (0.2, 8.4, 3.4)),
             ("East Wall", (4.1, 0, 1.5), (0.2, 8.4, 3.4)), ("South Wall West", (-2.6, -4.1, 1.5), (3.2, 0.2, 3.4)),
             ("South Wall East", (2.6, -4.1, 1.5), (3.2, 0.2, 3.4)), ("Lintel", (0, -4.1, 2.75), (2.0, 0.2, 0.9)))
    for name, location, size in walls:
        stage.mesh_object(scene, name, stage.box(name, size), location, "Plaster", (0.8, 0.78, 0.74), room)
    stage.mesh_object(scene, "Table", stage.box("Table", (1.6, 1.0, 0.8)), (-1.8, 1.8, 0.4), "Wood",
                      (0.5, 0.3, 0.15), room)
    ball = stage.mesh_object(scene, "Ball", stage.uv_sphere("Ball"), (-2.0, -1.5, 0.6), "Ball", (0.9, 0.9, 0.9))
    ball.scale = (0.5, 0.5, 0.5)
    for frame, x in ((1, -2.0), (48, 2.0)):
        ball.location.x = x
        ball.keyframe_insert("location", frame=frame)
    stage.demo_setting(scene, sun_energy=5.0, sun_rotation=(55, 0, 20), camera_location=(3.3, 3.3, 2.4),
                       camera_rotation=(72, 0, 135), lens=16, world_name="URP Day Sky",
                       world_color=(0.45, 0.6, 0.9), samples=(16, 16), view_transform="AgX")
    sun = scene.objects["Sun"]
    sun[SCENARIO_KEY] = "DAY"
    night = compat.new_world("URP Night Sky")
    night.node_tree.nodes["Background"].inputs["Color"].default_value = (0.005, 0.007, 0.02, 1.0)
    scene[WORLD_KEY + "DAY"], scene[WORLD_KEY + "NIGHT"] = scene.world.name, night.name
    lamp = bpy.data.objects.new("Lamp", bpy.data.lights.new("Lamp", "POINT"))
    lamp.data.energy, lamp.data.color = 300.0, (1.0, 0.75, 0.45)
    lamp.location = (1.5, 1.5, 2.5)
    lamp[SCENARIO_KEY] = "NIGHT"
    scene.collection.objects.link(lamp)
    # The chapter's run-time fix as well (its Adaptive Probe Volume Options override): Normal Bias pushes the
    # sampling point away from the walls, View Bias towards the camera, keeping it on the camera's side of a wall.
    # In this room they take the bright lines off the joins (pixels 0.1 brighter than Cycles: 0.47 % -> 0.03 %;
    # GI error 0.0269 -> 0.0256 at 160 x 90) where EEVEE's defaults (0.3, 0) sample a wall's probes.
    params = {**params, "fit": "SCENE", "normal_bias": 0.6, "view_bias": 0.5}
    applying.apply_recipe(PROBE_VOLUME, scene, [], params)
    # Against the coarse global probes outside the walls leaking in: a 1 m volume around the room.
    add_local(scene, list(room.objects), {**params, "local_spacing": "1M"})
    # The bake renders with the scene's shadow pool: Blender's 512 MB is the process's memory on a machine without
    # a GPU (the bake's peak 2.1 GB at 512 MB, 1.3 GB at 128 MB); the room's few shadows fit in 128.
    scene.eevee.shadow_pool_size = "128"
    applying.run_bake(PROBE_VOLUME, scene, params, report=lambda line: None)


HOOKS = {
    PROBE_VOLUME.id: kinds.scene(PROBE_VOLUME, apply=_apply, clear=_clear, build_demo=_demo, bake=_bake,
                                 views=_views, bake_states=_bake_states,
                                 # the demo fits the scene, its room at 1 m, with the chapter's biases
                                 demo_fixed=("fit", "local_spacing", "normal_bias", "view_bias")),
}
