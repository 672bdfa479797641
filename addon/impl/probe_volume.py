"""Probe volumes in Blender: fitting and placing the global and local volumes once per scenario, switching
scenarios, baking into copies swapped in at the end, clearing the bakes, and the e-book's light probes to compare
with (a scene recipe with a bake and a gallery view)."""

from __future__ import annotations

import math

import bmesh
import bpy
import numpy as np
from mathutils import Vector
from mathutils.bvhtree import BVHTree

from ... import compat
from .. import applying, compositor, farm, kinds, ownership, stage
from ..recipes.probe_volume import (ACTIVE_KEY, ADAPTIVE_DENSITY, ADAPTIVE_KEY, ADAPTIVE_MAX_BOXES, BLEND_LAYER,
                                    BLEND_LAYER_ROLE, DEBUG_COLLECTION, KIND_KEY, LAYERS_ROLE,
                                    MASK_KEY, MASK_LAYER, MASK_LAYER_ROLE, MASK_ROLE, MAX_MASKS, MIX_ROLE, OVER_ROLE,
                                    PROBE_VOLUME, ROLE_KEY, SCENARIO_COLLECTION, SCENARIO_KEY, SCENARIO_ROLE,
                                    SCENARIOS, TAG_KEY, VOLUME_NAMES, WORLD_KEY, fit, fit_walls)
from ..registry import ParamError, RecipeError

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
              "capture_world": not params["sky_occlusion"],  # off: the world lit through the baked sky visibility
              "bake_samples": params["samples"]}
    for key, value in values.items():
        if getattr(data, key) != value and not (isinstance(value, float) and abs(getattr(data, key) - value) < 1e-6):
            setattr(data, key, value)  # only what changed, so an unchanged volume keeps its bake


# ------------------------------------------------------------------------------------------------ adaptive placement
# Unity's APV subdivides its bricks where the scene's geometry is (e-book l. 1336: "Probes are at their densest
# where there is the most geometry"); EEVEE's volumes are regular grids, and where two overlap the smaller one wins,
# so the subdivision is a few nested local volumes (docs/recipes.md, probe_volume, says the algorithm).

BRICK_BYTES = 4 * 4 * (4 * 4 + 1) * 8  # a brick of EEVEE's volume pool: 4³ probes, L1 in 4 RGBA halfs, validity
GRID_MAX = 63  # volumes EEVEE renders at once (its 64 grids, one of them the world's)
ADAPTIVE_MAX_CELLS = 8_000_000  # the cells one level of adaptive placement looks into (about 11 bytes a cell)
ADAPTIVE_MAX_SAMPLES = 4_000_000  # surface samples (their memory while placing: about 80 bytes each)


def pool_bricks(scene) -> int:
    """The bricks EEVEE's volume pool holds (Render > Light Probes > Volumes Pool Size, MB), the world's one off."""
    return int(scene.eevee.gi_irradiance_pool_size) * 1024 * 1024 // BRICK_BYTES - 1


def bricks(probes) -> int:
    """Bricks of the pool one volume of ``probes`` per axis takes: 3 probes a brick each way, a padding probe
    on each side."""
    return math.prod(-(-(n + 2) // 3) for n in probes)


def surface_samples(objects, step):
    """Points over the surfaces of the meshes ``objects`` (evaluated, world space), about ``step`` apart (wider
    where there would be more than ADAPTIVE_MAX_SAMPLES), and the area each stands for: each triangle cut into k²
    equal ones, k = its longest edge / ``step``, each one's centre."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    corners = [np.zeros((0, 3, 3))]
    for ob in objects:
        evaluated = ob.evaluated_get(depsgraph)
        mesh = evaluated.to_mesh()
        mesh.calc_loop_triangles()
        co = np.empty(len(mesh.vertices) * 3, dtype=np.float64)
        mesh.vertices.foreach_get("co", co)
        tris = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int64)
        mesh.loop_triangles.foreach_get("vertices", tris)
        matrix = np.array(evaluated.matrix_world, dtype=np.float64)
        evaluated.to_mesh_clear()
        co = co.reshape(-1, 3) @ matrix[:3, :3].T + matrix[:3, 3]
        corners.append(co[tris].reshape(-1, 3, 3))
    corners = np.concatenate(corners)
    a, b, c = corners[:, 0], corners[:, 1], corners[:, 2]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    longest = np.max([np.linalg.norm(b - a, axis=1), np.linalg.norm(c - b, axis=1), np.linalg.norm(a - c, axis=1)],
                     axis=0) if len(area) else area
    cuts = np.clip(np.ceil(longest / step), 1, 256)
    total = float((cuts * cuts).sum())
    if total > ADAPTIVE_MAX_SAMPLES:
        cuts = np.clip(np.floor(cuts * math.sqrt(ADAPTIVE_MAX_SAMPLES / total)), 1, 256)
    cuts = cuts.astype(np.int64)
    points, areas = [np.zeros((0, 3))], [np.zeros(0)]
    for k in np.unique(cuts):
        i, j = np.meshgrid(np.arange(k), np.arange(k), indexing="ij")
        up, down = i + j <= k - 1, i + j <= k - 2  # the k² small triangles: k(k+1)/2 pointing up, the rest down
        u = np.concatenate([(i[up] + 1 / 3) / k, (i[down] + 2 / 3) / k])
        v = np.concatenate([(j[up] + 1 / 3) / k, (j[down] + 2 / 3) / k])
        sel = cuts == k
        ta, tb, tc = a[sel], b[sel], c[sel]
        points.append((ta[:, None] + u[None, :, None] * (tb - ta)[:, None] + v[None, :, None] * (tc - ta)[:, None])
                      .reshape(-1, 3))
        areas.append(np.repeat(area[sel] / (k * k), len(u)))
    return np.concatenate(points), np.concatenate(areas)


def merge_boxes(mask, most=ADAPTIVE_MAX_BOXES):
    """Boxes (low, high) of cell indices (high exclusive) covering the True cells of the 3D ``mask``: greedily
    from the first free cell, as far as it goes along x, then rows along y, then slabs along z; then, while there
    are more than ``most``, the two whose bounding box adds the least empty volume become that box (past 8 times
    ``most``, first neighbours in sorted order, pairwise)."""
    free, boxes = mask.copy(), []
    n = mask.shape
    for x, y, z in np.argwhere(mask):
        if not free[x, y, z]:
            continue
        x1, y1, z1 = x + 1, y + 1, z + 1
        while x1 < n[0] and free[x1, y, z]:
            x1 += 1
        while y1 < n[1] and free[x:x1, y1, z].all():
            y1 += 1
        while z1 < n[2] and free[x:x1, y:y1, z1].all():
            z1 += 1
        free[x:x1, y:y1, z:z1] = False
        boxes.append(((x, y, z), (x1, y1, z1)))
    boxes = [(tuple(int(v) for v in lo), tuple(int(v) for v in hi)) for lo, hi in boxes]

    def union(p, q):
        return tuple(map(min, p[0], q[0])), tuple(map(max, p[1], q[1]))

    def volume(p):
        return math.prod(h - l for l, h in zip(*p))

    while len(boxes) > 8 * most:  # scattered geometry: neighbours in sorted order paired first, halving the count
        boxes.sort()
        boxes = [union(*boxes[i:i + 2]) if i + 1 < len(boxes) else boxes[i] for i in range(0, len(boxes), 2)]
    while len(boxes) > most:
        def added(ij):
            p, q = boxes[ij[0]], boxes[ij[1]]
            return volume(union(p, q)) - volume(p) - volume(q)

        i, j = min(((i, j) for i in range(len(boxes)) for j in range(i + 1, len(boxes))), key=added)
        merged = union(boxes[i], boxes[j])
        boxes = [b for k, b in enumerate(boxes) if k not in (i, j) and union(b, merged) != merged] + [merged]
    return boxes


def adaptive_levels(points, areas, origin, spacing, cells, finest, most_cells=ADAPTIVE_MAX_CELLS):
    """The nested levels of adaptive placement: ([(probe spacing, [(low, high) world corners of a box])], coarsest
    first; the spacing it stopped short of for the size of its cell grid, or None). ``origin`` is the global
    volume's first probe, ``cells`` its cells per axis at ``spacing``. A cell whose surfaces hold more than
    ADAPTIVE_DENSITY of its face area becomes a brick of the next level, 3 times finer, and so on inside those
    bricks (a grid over their bounding box, at most ``most_cells`` cells), down to ``finest``; each level's bricks
    merged into a few boxes."""
    origin, levels = np.asarray(origin, dtype=np.float64), []
    base, region, size = np.zeros(3, dtype=np.int64), np.ones(cells, dtype=bool), spacing
    while size / 3 >= finest - 1e-6:
        if region.size > most_cells:
            return levels, size / 3
        index = np.floor((points - origin) / size).astype(np.int64) - base
        inside = np.all((index >= 0) & (index < np.array(region.shape)), axis=1)
        flat = np.ravel_multi_index(tuple(index[inside].T), region.shape)
        area = np.bincount(flat, weights=areas[inside], minlength=region.size).reshape(region.shape)
        dense = region & (area > ADAPTIVE_DENSITY * size * size)
        if not dense.any():
            break
        boxes = merge_boxes(dense)
        levels.append((size / 3, [(origin + (base + lo) * size, origin + (base + hi) * size) for lo, hi in boxes]))
        low, high = np.min([lo for lo, _ in boxes], axis=0), np.max([hi for _, hi in boxes], axis=0)
        covered = np.zeros(high - low, dtype=bool)
        for lo, hi in boxes:
            covered[lo[0] - low[0]:hi[0] - low[0], lo[1] - low[1]:hi[1] - low[1], lo[2] - low[2]:hi[2] - low[2]] = True
        region = covered.repeat(3, 0).repeat(3, 1).repeat(3, 2)  # the next level looks inside these bricks only
        base, size = (base + low) * 3, size / 3
    return levels, None


def _adaptive_plan(scene, params, bounds, pool):
    """Every check of Adaptive Placement, before any change: (the placements [(tag, spacing, (centre, half,
    probes))], a line for the message). Levels past EEVEE's volume pool are dropped (finest first); refused where
    not even the first fits."""
    spacing, finest = float(params["spacing"][:-1]), float(params["local_spacing"][:-1])
    kept = volumes(scene, "GLOBAL", params["scenario"]) if not params["recalculate"] else []
    if kept:
        ob = kept[0]
        probes = (ob.data.resolution_x, ob.data.resolution_y, ob.data.resolution_z)
        cell = [2 * s / n for s, n in zip(ob.scale, probes)]
        spacing = cell[0]
        origin = [c - s + d / 2 for c, s, d in zip(ob.location, ob.scale, cell)]
    else:
        centre, half, probes = fit(*bounds, spacing)
        origin = [c - h + spacing / 2 for c, h in zip(centre, half)]
    if finest > spacing / 3 + 1e-6:
        where = "the kept global volume's (Recalculate Positions moves it)" if kept else "Probe Spacing"
        raise ParamError(f"Adaptive Placement: Local Spacing ({finest:g} m) must be finer than {where} "
                         f"({spacing:.3g} m): the levels run from one down to the other, each 3 times finer")
    cells = tuple(max(1, n - 1) for n in probes)
    points, areas = surface_samples(_meshes(scene, pool), finest / 2)
    levels, short = adaptive_levels(points, areas, origin, spacing, cells, finest)
    placements = []
    for size, boxes in levels:
        for i, (lo, hi) in enumerate(boxes):
            # one probe more each side: the surfaces lie past the band where EEVEE dithers into the coarser volume
            placements.append((f" adaptive {size:g} m {i + 1}", size, fit(lo - size, hi + size, size)))
    others = [ob for ob in volumes(scene, "LOCAL", params["scenario"]) if ADAPTIVE_KEY not in ob]
    used = bricks(probes) + sum(bricks((ob.data.resolution_x, ob.data.resolution_y, ob.data.resolution_z))
                                for ob in others)
    room = pool_bricks(scene)
    note = (f" (none at {short:g} m or finer: the bricks to look into span more than {ADAPTIVE_MAX_CELLS:,} cells)"
            if short else "")
    while placements and used + sum(bricks(p[2][2]) for p in placements) > room:
        finest_now = min(p[1] for p in placements)
        need = used + sum(bricks(p[2][2]) for p in placements)
        placements = [p for p in placements if p[1] != finest_now]
        note = (f" (the {finest_now:g} m level dropped: {need} bricks pass EEVEE's "
                f"{scene.eevee.gi_irradiance_pool_size} MB volume pool of {room}, Render > Light Probes > Volumes "
                "Pool Size)")
    if levels and not placements:
        raise RecipeError(f"Adaptive Placement: not even the {levels[0][0]:g} m level fits EEVEE's "
                          f"{scene.eevee.gi_irradiance_pool_size} MB volume pool ({room} bricks): a larger Volumes "
                          "Pool Size (Render > Light Probes) or a wider Probe Spacing")
    if 1 + len(others) + len(placements) > GRID_MAX:
        raise RecipeError(f"Adaptive Placement: {1 + len(others) + len(placements)} probe volumes, EEVEE renders "
                          f"at most {GRID_MAX}: remove local volumes or turn Adaptive Placement off")
    count = sum(math.prod(p[2][2]) for p in placements)
    spacings = sorted({p[1] for p in placements}, reverse=True)
    line = (f"; adaptive: {len(placements)} local volume(s) at {', '.join(f'{s:g}' for s in spacings)} m, "
            f"{count} probes" if placements else "; adaptive: no geometry dense enough to subdivide") + note
    return placements, line


def _place_adaptive(scene, placements):
    """The adaptive volumes of ``placements`` in every scenario, unchanged ones kept (with their bake); the other
    adaptive volumes removed."""
    tags = {tag for tag, _, _ in placements}
    remove_adaptive(scene, keep=tags)
    for tag, size, placement in placements:
        for s in SCENARIOS:
            ob = _place(scene, "LOCAL", placement, s[0], tag)
            ob[ADAPTIVE_KEY] = size


def remove_adaptive(scene, keep=()):
    """Remove the volumes Adaptive Placement made (and their data), but those tagged in ``keep``."""
    for ob in [ob for ob in volumes(scene, "LOCAL") if ADAPTIVE_KEY in ob and ob.get(TAG_KEY) not in keep]:
        data = ob.data
        bpy.data.objects.remove(ob)
        if data.users == 0 and data.library is None:
            bpy.data.lightprobes.remove(data)


# ------------------------------------------------------------------------------------------------ scenarios


def set_scenario(scene, scenario, blend=True):
    """Show the scenario's volumes, lights and world; hide the others' (their bakes stay). While scenario blending
    is set up (and ``blend``), both blended scenarios' volumes render: their collections decide which view layer
    sees which."""
    blending = set(_scenario_collections(scene)) if blend and _blend_layer(scene) is not None else set()
    for ob in scene.objects:
        tag = ob.get(SCENARIO_KEY)
        if tag is None or ob.type not in ("LIGHT", "LIGHT_PROBE"):
            continue
        ob.hide_render = ob.hide_viewport = tag != scenario and not (ob.type == "LIGHT_PROBE" and tag in blending)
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
    if params["blend"] > 0:
        if params["blend_to"] == params["scenario"]:
            raise ParamError(f"Blend Target: pick a scenario other than Scenario ({params['scenario'].title()}) "
                             "to blend towards, or Scenario Blend 0")
        compositor.check(scene)
        if not _main_layers(scene):
            raise RecipeError("The scene has no view layer to render")
    masks = _masks(scene, params) if params["rendering_layers"] else []
    if masks:
        compositor.check(scene)
    adaptive = _adaptive_plan(scene, params, bounds, pool) if params["adaptive"] else ([], "")
    if params["debug"] != "NONE":
        kept = [ob for ob in volumes(scene, "GLOBAL", params["scenario"])] if not params["recalculate"] else []
        count = (kept[0].data.resolution_x * kept[0].data.resolution_y * kept[0].data.resolution_z if kept
                 else math.prod(fit(*bounds, float(params["spacing"][:-1]))[2]))
        count += sum(ob.data.resolution_x * ob.data.resolution_y * ob.data.resolution_z
                     for ob in volumes(scene, "LOCAL", params["scenario"]) if ADAPTIVE_KEY not in ob)
        count += sum(math.prod(placement[2]) for _, _, placement in adaptive[0])
        if count > DEBUG_MAX_PROBES:
            raise RecipeError(f"{count} probes are too many to show (at most {DEBUG_MAX_PROBES}): pick a wider "
                              "spacing or Debug View None")
    return bounds, masks, adaptive


def _apply(scene, objects, params):
    (low, high), masks, (adaptive, adaptive_line) = _check(scene, params)
    spacing = float(params["spacing"][:-1])
    kept = bool(volumes(scene, "GLOBAL")) and not params["recalculate"]
    made = [(volumes(scene, "GLOBAL", s[0]) or [None])[0] if kept else None for s in SCENARIOS]
    made = [ob or _place(scene, "GLOBAL", fit(low, high, spacing), s[0]) for ob, s in zip(made, SCENARIOS)]
    _place_adaptive(scene, adaptive)  # none: the adaptive volumes of an earlier apply removed
    for ob in volumes(scene):
        _settings(ob.data, params)
    if params["blend"] > 0:
        _set_blend(scene, params)
    else:
        remove_blend(scene)
    if masks:
        added = sum(tag is None for _, tag in masks)
        _set_layers(scene, masks, params)
    else:
        remove_layers(scene)
    set_scenario(scene, params["scenario"])
    shown = set_debug(scene, params)
    probes = made[0].data
    scenario = f"scenario {params['scenario'].title()}" + adaptive_line + (f"; {shown} probes shown" if shown else "")
    if params["blend"] > 0:
        scenario += f", blended {params['blend']:.2f} towards {params['blend_to'].title()}"
    if masks:
        scenario += f"; Rendering Layers: {', '.join(repr(child.name) for child, _ in masks)} lit by their own probes"
        if added:
            scenario += f" ({added} local volume(s) added around them: bake to light them)"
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
    tag = f" {len({ob.get(TAG_KEY) for ob in volumes(scene, 'LOCAL') if ADAPTIVE_KEY not in ob}) + 1}"
    made = [_place(scene, "LOCAL", fit_walls(low, high, spacing), s[0], tag) for s in SCENARIOS]
    for ob in made:
        _settings(ob.data, params)
    set_scenario(scene, scene.get(ACTIVE_KEY, params["scenario"]))
    r = made[0].data
    return (f"Local probe volume at {spacing:g} m spacing: {r.resolution_x} x {r.resolution_y} x {r.resolution_z} "
            f"probes, its outer probes in the walls on {sides} of 6 sides")


# ------------------------------------------------------------------------------------------------ scenario blending
# EEVEE samples one volume per point (overlapping volumes do not sum), so a blend of two bakes is two renders: the
# user's view layers see the nearer scenario's volumes, the recipe's view layer BLEND_LAYER the other's (each
# scenario's volumes in a collection of their own, excluded where the other is seen: EEVEE then ignores its baked
# data, docs/recipes.md, probe_volume), and a Mix node in the compositor blends the two images by the factor.
# Lights and world stay Scenario's in both, as Unity's Scenario Blending blends the baked probe data only.


def _main_layers(scene):
    return [layer for layer in scene.view_layers if layer.use and not ownership.is_ours(layer, PROBE_VOLUME.id)]


def _blend_layer(scene):
    return ownership.find(scene.view_layers, PROBE_VOLUME.id, **{ROLE_KEY: BLEND_LAYER_ROLE})


def _scenario_collections(scene) -> dict:
    """The recipe's scenario collections in ``scene``, by scenario id."""
    return {c[SCENARIO_KEY]: c for c in ownership.find_all(scene.collection.children, PROBE_VOLUME.id,
                                                           **{ROLE_KEY: SCENARIO_ROLE}) if c.get(SCENARIO_KEY)}


def _layer_collection(layer, collection):
    return next((lc for lc in layer.layer_collection.children if lc.collection == collection), None)


def _blend_nodes(scene):
    """(the Mix node, the blend layer's Render Layers node) in the scene's compositor, either None."""
    tree = compat.compositor_tree(scene)
    if tree is None or tree.library is not None:
        return None, None
    return tuple(ownership.find(tree.nodes, PROBE_VOLUME.id, **{ROLE_KEY: role}) for role in (MIX_ROLE, LAYERS_ROLE))


def _socket(sockets, identifier):
    return next(s for s in sockets if s.identifier == identifier)


def _volume_collections(scene) -> list:
    """The recipe's collections of volumes: a scenario's (blending) or a mask's (Rendering Layers)."""
    return [c for c in ownership.find_all(scene.collection.children, PROBE_VOLUME.id)
            if c.get(ROLE_KEY) in (SCENARIO_ROLE, MASK_ROLE)]


def _move(ob, coll):
    """``ob`` (one of our volumes) into ``coll`` and out of every other collection."""
    if coll not in ob.users_collection:
        coll.objects.link(ob)
    for home in [c for c in ob.users_collection if c != coll]:
        home.objects.unlink(ob)


def _unsplice(tree, node, inp, out):
    """Remove ``node``, which was put between a socket and what it fed: that socket feeds it again."""
    source = inp.links[0].from_socket if inp.is_linked else None
    for link in list(out.links):
        if source is not None:
            tree.links.new(source, link.to_socket)
    tree.nodes.remove(node)


def _set_blend(scene, params):
    scenario, target, blend = params["scenario"], params["blend_to"], params["blend"]
    near, far = (scenario, target) if blend <= 0.5 else (target, scenario)
    labels = dict((s[0], s[1]) for s in SCENARIOS)
    collections = _scenario_collections(scene)
    for s in (scenario, target):
        coll = collections.get(s)
        if coll is None:
            coll = ownership.mark(bpy.data.collections.new(f"{SCENARIO_COLLECTION} [{labels[s]}]"), PROBE_VOLUME.id,
                                  **{ROLE_KEY: SCENARIO_ROLE, SCENARIO_KEY: s})
            scene.collection.children.link(coll)
            collections[s] = coll
        for ob in volumes(scene, scenario=s):
            _move(ob, coll)
    main = _main_layers(scene)
    for layer in main:
        _layer_collection(layer, collections[near]).exclude = False
        _layer_collection(layer, collections[far]).exclude = True
    layer = _blend_layer(scene)
    if layer is None:
        layer = ownership.mark(scene.view_layers.new(BLEND_LAYER), PROBE_VOLUME.id, **{ROLE_KEY: BLEND_LAYER_ROLE})
    applying.copy_layer_visibility(main[0], layer)
    layer.use = True
    _layer_collection(layer, collections[near]).exclude = True
    _layer_collection(layer, collections[far]).exclude = False
    layer[SCENARIO_KEY] = far

    tree = compositor.ensure_tree(scene)
    mix, shown = _blend_nodes(scene)
    if mix is None:
        source = compositor.render_layers(tree, scene)
        mix = ownership.mark(tree.nodes.new("ShaderNodeMix"), PROBE_VOLUME.id, **{ROLE_KEY: MIX_ROLE})
        mix.data_type, mix.blend_type, mix.label = "RGBA", "MIX", "URP Probe Scenario Blend"
        mix.location = (source.location.x + 200, source.location.y + 300)
        for link in list(source.outputs["Image"].links):  # whatever the image fed, the blend feeds now
            tree.links.new(_socket(mix.outputs, "Result_Color"), link.to_socket)
        tree.links.new(source.outputs["Image"], _socket(mix.inputs, "A_Color"))
    if shown is None:
        shown = ownership.mark(tree.nodes.new("CompositorNodeRLayers"), PROBE_VOLUME.id, **{ROLE_KEY: LAYERS_ROLE})
        shown.location = (mix.location.x - 260, mix.location.y - 300)
    shown.scene, shown.layer, shown.label = scene, layer.name, f"{BLEND_LAYER} ({labels[far]})"
    tree.links.new(shown.outputs["Image"], _socket(mix.inputs, "B_Color"))
    _socket(mix.inputs, "Factor_Float").default_value = min(blend, 1.0 - blend)


def remove_blend(scene):
    """Remove what scenario blending added: the Mix node (what fed it feeds what it fed), the Render Layers node,
    the view layer, the scenario collections (their volumes back in the scene's collection)."""
    mix, shown = _blend_nodes(scene)
    tree = compat.compositor_tree(scene)
    if mix is not None:
        _unsplice(tree, mix, _socket(mix.inputs, "A_Color"), _socket(mix.outputs, "Result_Color"))
    if shown is not None:
        tree.nodes.remove(shown)
    layer = _blend_layer(scene)
    if layer is not None and len(scene.view_layers) > 1:
        scene.view_layers.remove(layer)
    for coll in _scenario_collections(scene).values():
        _remove_volume_collection(scene, coll)


def _remove_volume_collection(scene, coll):
    for ob in list(coll.objects):
        if not ob.users_collection[1:]:
            scene.collection.objects.link(ob)
    for layer in scene.view_layers:  # no exclusion of it is left behind
        lc = _layer_collection(layer, coll)
        if lc is not None:
            lc.exclude = False
    bpy.data.collections.remove(coll)


# ------------------------------------------------------------------------------------------------ rendering layers
# Unity's APV Rendering Layers restrict which probes a mask's objects sample. EEVEE samples every volume a point
# lies in, so each mask gets a view layer of its own: only its volumes render there (the others' collections
# excluded, as for blending) and the other masks' objects are holdouts (they still occlude and cast shadows); the
# user's view layers render the rest with the masks' objects as holdouts and only the volumes no mask has. Alpha
# Over lays the main render over the masks' renders, each over the next: a pixel shows the front surface's mask.

_FINAL = "OVER_MAIN"  # the Alpha Over with the main render in front (its foreground the user's image)


def _layer_collections(layer, collection) -> list:
    """Every layer collection of ``collection`` in ``layer`` (a collection may sit under several parents)."""
    found, stack = [], [layer.layer_collection]
    while stack:
        lc = stack.pop()
        if lc.collection == collection:
            found.append(lc)
        stack.extend(lc.children)
    return found


def _mask_collections(scene) -> list:
    """The masks (user's collections) the recipe's mask view layers render now."""
    return [c[MASK_KEY] for c in _volume_collections(scene)
            if c.get(ROLE_KEY) == MASK_ROLE and isinstance(c.get(MASK_KEY), bpy.types.Collection)]


def _masks(scene, params) -> list:
    """Every check of Rendering Layers, before any change: [(mask collection, the tag of its local volumes, or None
    where no local volume holds the mask's centre: the apply adds one around its meshes)]."""
    name = params["rendering_layers"]
    parent = bpy.data.collections[name]
    if params["blend"] > 0:
        raise ParamError("Rendering Layers: not with Scenario Blend (each renders the scene once more per view layer "
                         "it adds): set Scenario Blend 0 or Rendering Layers empty")
    if ownership.is_ours(parent):
        raise ParamError(f"Rendering Layers: {name!r} is one of the add-on's own collections")
    main = _main_layers(scene)
    if not main:
        raise RecipeError("The scene has no view layer to render")
    if not _layer_collections(main[0], parent):
        raise ParamError(f"Rendering Layers: the collection {name!r} is not in the scene {scene.name!r}")
    if parent.as_pointer() not in applying.rendered_collections(scene):
        raise ParamError(f"Rendering Layers: the collection {name!r} does not render (it, or a collection above it, "
                         "is Disabled in Renders or Excluded from the view layer)")
    children = list(parent.children) or [parent]  # no child collections: the collection is the one mask
    if len(children) > MAX_MASKS:
        raise ParamError(f"Rendering Layers: {name!r} has {len(children)} child collections, at most {MAX_MASKS} "
                         "masks (Unity: four Rendering Layers)")
    ours = {c.as_pointer() for c in _mask_collections(scene)}
    held = [c.name for c in children for layer in main for lc in _layer_collections(layer, c)
            if lc.holdout and c.as_pointer() not in ours]
    if held:
        raise ParamError(f"Rendering Layers: {held[0]!r} is a Holdout in a view layer already: the masks become "
                         "holdouts there, turn it off first")
    inside = [ob for ob in volumes(scene, "LOCAL", params["scenario"]) if ADAPTIVE_KEY not in ob]  # not refitted ones
    masks, taken = [], {}
    for child in children:
        bounds = scene_bounds(scene, child.all_objects)
        if bounds is None:
            raise ParamError(f"Rendering Layers: the mask {child.name!r} holds no mesh that renders")
        centre = Vector([(a + b) / 2 for a, b in zip(*bounds)])
        around = [ob for ob in inside if all(abs(c) <= 1.0 for c in ob.matrix_world.inverted() @ centre)]
        if not around:
            masks.append((child, None))
            continue
        tag = min(around, key=lambda ob: ob.scale.x * ob.scale.y * ob.scale.z)[TAG_KEY]
        if tag in taken:
            raise ParamError(f"Rendering Layers: the masks {taken[tag]!r} and {child.name!r} lie in the same local "
                             "probe volume: give each mask a local volume of its own")
        taken[tag] = child.name
        masks.append((child, tag))
    return masks


def _set_layers(scene, masks, params):
    remove_layers(scene)  # made again from the masks as they are now
    for i, (child, tag) in enumerate(masks):
        if tag is None:  # a local volume around the mask's meshes, as Add Local Probe Volume makes (bake to light it)
            add_local(scene, list(child.all_objects), params)
            masks[i] = (child, max((ob for ob in volumes(scene, "LOCAL") if ADAPTIVE_KEY not in ob),
                                   key=lambda ob: int(ob[TAG_KEY]))[TAG_KEY])
    by_tag = {tag: child for child, tag in masks}

    def volume_collection(mask, label):
        coll = ownership.mark(bpy.data.collections.new(f"{SCENARIO_COLLECTION} [{label}]"), PROBE_VOLUME.id,
                              **{ROLE_KEY: MASK_ROLE})
        coll[MASK_KEY] = mask if mask is not None else ""
        scene.collection.children.link(coll)
        return coll

    rest = volume_collection(None, "Default")
    own = {child.as_pointer(): volume_collection(child, child.name) for child, _ in masks}
    for ob in volumes(scene):
        child = by_tag.get(ob.get(TAG_KEY)) if ob[KIND_KEY] == "LOCAL" else None
        _move(ob, own[child.as_pointer()] if child is not None else rest)
    main = _main_layers(scene)
    for layer in main:
        for child, _ in masks:
            for lc in _layer_collections(layer, child):
                lc.holdout = True
        _layer_collection(layer, rest).exclude = False
        for coll in own.values():
            _layer_collection(layer, coll).exclude = True
    tree = compositor.ensure_tree(scene)
    source = compositor.render_layers(tree, scene)
    shown = []
    for row, (child, _) in enumerate(masks):
        layer = ownership.mark(scene.view_layers.new(f"{MASK_LAYER} {child.name}"), PROBE_VOLUME.id,
                               **{ROLE_KEY: MASK_LAYER_ROLE})
        layer[MASK_KEY] = child
        applying.copy_layer_visibility(main[0], layer)
        layer.use = True
        for other, _ in masks:
            for lc in _layer_collections(layer, other):
                lc.holdout = other != child
        _layer_collection(layer, rest).exclude = True
        for coll in own.values():
            _layer_collection(layer, coll).exclude = coll != own[child.as_pointer()]
        node = ownership.mark(tree.nodes.new("CompositorNodeRLayers"), PROBE_VOLUME.id, **{ROLE_KEY: MASK_LAYER_ROLE})
        node.scene, node.layer, node.label = scene, layer.name, layer.name
        node.location = (source.location.x, source.location.y - 300 * (row + 1))
        shown.append(node)
    below = shown[-1].outputs["Image"]
    for row, node in enumerate(reversed(shown[:-1])):
        over = ownership.mark(tree.nodes.new("CompositorNodeAlphaOver"), PROBE_VOLUME.id, **{ROLE_KEY: OVER_ROLE})
        over.location = (source.location.x + 220, node.location.y)
        background, foreground = compat.alpha_over_inputs(over)
        tree.links.new(below, background)
        tree.links.new(node.outputs["Image"], foreground)
        below = over.outputs["Image"]
    final = ownership.mark(tree.nodes.new("CompositorNodeAlphaOver"), PROBE_VOLUME.id, **{ROLE_KEY: _FINAL})
    final.label, final.location = "URP Probe Rendering Layers", (source.location.x + 440, source.location.y)
    background, foreground = compat.alpha_over_inputs(final)
    for link in list(source.outputs["Image"].links):  # whatever the image fed, the masks' composite feeds now
        tree.links.new(final.outputs["Image"], link.to_socket)
    tree.links.new(source.outputs["Image"], foreground)
    tree.links.new(below, background)


def remove_layers(scene):
    """Remove what Rendering Layers added: the compositor's Alpha Over and Render Layers nodes (the main image feeds
    what they fed), the masks' view layers, the masks' holdouts in the user's view layers, the volume collections
    (their volumes back in the scene's collection)."""
    tree = compat.compositor_tree(scene)
    if tree is not None and tree.library is None:
        final = ownership.find(tree.nodes, PROBE_VOLUME.id, **{ROLE_KEY: _FINAL})
        if final is not None:
            _unsplice(tree, final, compat.alpha_over_inputs(final)[1], final.outputs["Image"])
        for node in [n for n in tree.nodes if ownership.is_ours(n, PROBE_VOLUME.id)
                     and n.get(ROLE_KEY) in (OVER_ROLE, MASK_LAYER_ROLE)]:
            tree.nodes.remove(node)
    for layer in ownership.find_all(scene.view_layers, PROBE_VOLUME.id, **{ROLE_KEY: MASK_LAYER_ROLE}):
        if len(scene.view_layers) > 1:
            scene.view_layers.remove(layer)
    for mask in _mask_collections(scene):
        for layer in scene.view_layers:
            for lc in _layer_collections(layer, mask):
                lc.holdout = False
    for coll in [c for c in _volume_collections(scene) if c.get(ROLE_KEY) == MASK_ROLE]:
        _remove_volume_collection(scene, coll)


# ------------------------------------------------------------------------------------------------ debug views

DEBUG_KEY = "urp_probe_debug"  # on the debug collection, its mesh, mesh data and material
DEBUG_MAX_PROBES = 4096  # spheres past this many would make the debug mesh heavier than the scene


def probe_positions(ob):
    """World positions of the volume ``ob``'s probes, x fastest (its cell centres: the volume spans -1..1 in its
    own space, resolution cells per axis)."""
    n = (ob.data.resolution_x, ob.data.resolution_y, ob.data.resolution_z)
    return [ob.matrix_world @ Vector([(i + 0.5) / m * 2.0 - 1.0 for i, m in zip((x, y, z), n)])
            for z in range(n[2]) for y in range(n[1]) for x in range(n[0])]


def scene_tree(scene):
    """A BVH tree of the meshes that render in ``scene`` (not ours), in world space, or None without faces."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    verts, faces = [], []
    for mesh_ob in _meshes(scene, scene.objects):
        evaluated = mesh_ob.evaluated_get(depsgraph)
        mesh = evaluated.to_mesh()
        start = len(verts)
        verts.extend(evaluated.matrix_world @ v.co for v in mesh.vertices)
        faces.extend([start + i for i in p.vertices] for p in mesh.polygons)
        evaluated.to_mesh_clear()
    return BVHTree.FromPolygons(verts, faces) if faces else None


def _directions(count=32):
    """``count`` directions spread evenly over the sphere (a Fibonacci lattice)."""
    golden = np.pi * (3.0 - np.sqrt(5.0))
    z = 1.0 - (np.arange(count) + 0.5) * 2.0 / count
    r = np.sqrt(1.0 - z * z)
    return [Vector((r[i] * np.cos(golden * i), r[i] * np.sin(golden * i), z[i])) for i in range(count)]


def validity(tree, point, directions):
    """The share of rays from ``point`` that do not meet a back face first (1: a valid probe); EEVEE's validity
    (and Unity's) counts back faces the same way, its own bake's values are not readable from Python."""
    back = 0
    for d in directions:
        location, normal, _, _ = tree.ray_cast(point, d)
        back += location is not None and normal.dot(d) > 0
    return 1.0 - back / len(directions)


def sampling_weights(ob, point):
    """The trilinear weight of each of ``ob``'s probes at the world ``point`` (0 outside the 8 it samples)."""
    n = (ob.data.resolution_x, ob.data.resolution_y, ob.data.resolution_z)
    local = ob.matrix_world.inverted() @ Vector(point)
    grid = [min(max((c + 1.0) / 2.0 * m - 0.5, 0.0), m - 1.0) for c, m in zip(local, n)]
    base = [min(int(g), m - 2) if m > 1 else 0 for g, m in zip(grid, n)]
    frac = [g - b for g, b in zip(grid, base)]
    weights = [0.0] * (n[0] * n[1] * n[2])
    if any(abs(c) > 1.0 for c in local):
        return weights  # outside the volume it samples none of them
    for dz in (0, 1):
        for dy in (0, 1):
            for dx in (0, 1):
                w = 1.0
                for f, d in zip(frac, (dx, dy, dz)):
                    w *= f if d else 1.0 - f
                x, y, z = base[0] + dx, base[1] + dy, base[2] + dz
                if x < n[0] and y < n[1] and z < n[2]:
                    weights[x + n[0] * (y + n[1] * z)] += w
    return weights


def remove_debug(scene):
    """Remove the debug spheres (their collection, mesh and material) and the viewport's probe display."""
    for coll in [c for c in bpy.data.collections if c.get(DEBUG_KEY) and c.library is None]:
        for ob in list(coll.objects):
            if ob.get(DEBUG_KEY):
                bpy.data.objects.remove(ob)
            elif not ob.users_collection[1:]:  # a user's object put in it: kept, in the scene's collection
                scene.collection.objects.link(ob)
        bpy.data.collections.remove(coll)
    for data in [d for d in (*bpy.data.meshes, *bpy.data.materials)
                 if d.get(DEBUG_KEY) and not d.users and d.library is None]:
        (bpy.data.meshes if isinstance(data, bpy.types.Mesh) else bpy.data.materials).remove(data)
    for ob in volumes(scene):
        if ob.data.use_data_display:
            ob.data.use_data_display = False


def _debug_material():
    mat = compat.new_material("URP Probe Debug")
    mat[DEBUG_KEY] = True
    tree = compat.node_tree(mat)
    tree.nodes.clear()
    attribute, emission = tree.nodes.new("ShaderNodeAttribute"), tree.nodes.new("ShaderNodeEmission")
    output = tree.nodes.new("ShaderNodeOutputMaterial")
    attribute.attribute_name = DEBUG_KEY
    tree.links.new(attribute.outputs["Color"], emission.inputs["Color"])
    tree.links.new(emission.outputs["Emission"], output.inputs["Surface"])
    return mat


def set_debug(scene, params):
    """The debug view ``params["debug"]``: the shown volumes' own data display in the viewport (its size a fifth
    of a cell) and, for renders, an emissive sphere per probe in the collection DEBUG_COLLECTION: PROBES colours
    each by validity (green valid to red at the Validity Threshold's share of back faces), SAMPLING by its
    trilinear weight at the 3D cursor (white at 1, dim blue where unused)."""
    remove_debug(scene)
    if params["debug"] == "NONE":
        return 0
    bpy.context.view_layer.update()  # the volumes' matrices, placed or moved just now
    shown = [ob for ob in volumes(scene) if not ob.hide_render]
    for ob in shown:
        cell = min(2.0 * s / m for s, m in zip(ob.scale, (ob.data.resolution_x, ob.data.resolution_y,
                                                          ob.data.resolution_z)))
        ob.data.use_data_display, ob.data.data_display_size = True, cell * 0.2
    points, colours, radii = [], [], []
    tree = scene_tree(scene) if params["debug"] == "PROBES" else None
    directions = _directions()
    for ob in shown:
        positions = probe_positions(ob)
        cell = min(2.0 * s / m for s, m in zip(ob.scale, (ob.data.resolution_x, ob.data.resolution_y,
                                                          ob.data.resolution_z)))
        if params["debug"] == "PROBES":
            for point in positions:
                v = validity(tree, point, directions) if tree is not None else 1.0
                invalid = min(1.0, (1.0 - v) / max(params["validity_threshold"], 1e-6))
                colours.append((invalid, 1.0 - invalid, 0.0))
        else:
            weights = sampling_weights(ob, scene.cursor.location)
            colours.extend((w, w, w) if w > 0 else (0.0, 0.0, 0.05) for w in weights)
        points.extend(positions)
        radii.extend([cell * 0.1] * len(positions))
    bm = bmesh.new()
    layer = bm.verts.layers.float_color.new(DEBUG_KEY)
    for point, colour, radius in zip(points, colours, radii):
        made = bmesh.ops.create_icosphere(bm, subdivisions=1, radius=radius)["verts"]
        for v in made:
            v.co += point
            v[layer] = (*colour, 1.0)
    mesh = bpy.data.meshes.new(DEBUG_COLLECTION)
    bm.to_mesh(mesh)
    bm.free()
    mesh[DEBUG_KEY] = True
    mesh.materials.append(_debug_material())
    coll = bpy.data.collections.new(DEBUG_COLLECTION)
    coll[DEBUG_KEY] = True
    scene.collection.children.link(coll)
    ob = bpy.data.objects.new(DEBUG_COLLECTION, mesh)
    ob[DEBUG_KEY], ob[KIND_KEY] = True, "DEBUG"  # KIND_KEY: not a mesh the volumes fit to (_meshes)
    ob.visible_shadow = False
    coll.objects.link(ob)
    return len(points)


def debug_objects(scene):
    return [ob for ob in scene.objects if ob.get(DEBUG_KEY)]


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
    debug = [ob for ob in debug_objects(scene) if not ob.hide_render]
    # While blending, one scenario's collection is excluded from the view layer the bake runs in: in for the bake.
    # So is a mask's (Rendering Layers), and the masks' objects are holdouts there: lifted for the bake too.
    excluded = [lc for lc in (_layer_collection(bpy.context.view_layer, c) for c in _volume_collections(scene))
                if lc is not None and lc.exclude]
    held = [lc for mask in _mask_collections(scene) for lc in _layer_collections(bpy.context.view_layer, mask)
            if lc.holdout]
    try:
        for lc in excluded:
            lc.exclude = False
        for lc in held:
            lc.holdout = False
        for ob in debug:
            ob.hide_render = True  # the emissive debug spheres are no light of the scene
        for i, ob in enumerate(todo):
            set_scenario(scene, ob[SCENARIO_KEY], blend=False)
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
        for ob in debug:
            ob.hide_render = False
        for lc in excluded:
            lc.exclude = True
        for lc in held:
            lc.holdout = True
        set_scenario(scene, active)


def _clear(scene):
    remove_debug(scene)
    remove_blend(scene)
    remove_layers(scene)
    set_scenario(scene, scene.get(ACTIVE_KEY, "DAY"))
    remove_adaptive(scene)  # placed by the apply, refitted by the next one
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
