"""Chapter "Procedural noise" > Procedural heightmap example: the Perlin terrain, live, and its heightmap export.

The terrain is a geometry-nodes modifier (**URP Perlin Terrain**) that makes the Resolution x Resolution grid
and raises it by Perlin noise x Depth; changing a parameter re-evaluates it at once (the script's Update()).
Export Heightmap writes what the terrain holds as a 16-bit PNG (Resolution x Resolution, top row = +Y) or as
the 16-bit little-endian RAW Unity's Terrain imports, resampled to Resolution + 1 (2^n + 1: 257 for 256).
"""

from __future__ import annotations

import os
from types import SimpleNamespace

from ...node_groups import terrain as specs
from ..registry import Param, Recipe, RecipeError, register_recipe

CHAPTER = "Procedural noise"
MODIFIER = "URP Terrain"
EXPORT_EXTENSIONS = (".png", ".raw")


def _modifier(ob):
    from ...node_groups import builder

    spec = TERRAIN.groups()[0]
    for mod in ob.modifiers:
        if mod.type == "NODES" and mod.node_group is not None and builder.is_ours(mod.node_group, spec):
            return mod
    return None


def heights(ob):
    """The terrain's heights in metres as a (Resolution, Resolution) array, row 0 at -Y, column 0 at -X, and the
    modifier's (depth, size, resolution)."""
    import bpy
    import numpy as np

    from ... import compat
    from ...node_groups import builder

    mod = _modifier(ob)
    if mod is None:
        raise RecipeError(f"{ob.name!r} has no URP Terrain modifier: apply the Perlin Terrain recipe first")
    ids = builder.socket_identifiers(mod.node_group)
    depth, size, res = (compat.modifier_input(mod, ids[k]) for k in ("Depth", "Size", "Resolution"))
    mesh = ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    try:
        co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", co)
    finally:
        ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh_clear()
    co = co.reshape(-1, 3)
    step = size / (res - 1)
    i = np.rint((co[:, 0] + size / 2) / step).astype(int)
    j = np.rint((co[:, 1] + size / 2) / step).astype(int)
    grid = np.zeros((res, res), dtype=np.float64)
    grid[j, i] = co[:, 2]
    return grid, float(depth), float(size), int(res)


def unity_resample(grid):
    """(N, N) samples spanning the terrain -> (N + 1, N + 1) spanning the same extent, bilinear: Unity's
    heightmap resolution is 2^n + 1."""
    import numpy as np

    n = grid.shape[0]
    t = np.linspace(0.0, n - 1, n + 1)
    rows = np.array([np.interp(t, np.arange(n), r) for r in grid])
    return np.array([np.interp(t, np.arange(n), c) for c in rows.T]).T


def export_heightmap(ob, path: str) -> str:
    """Write the terrain's heightmap, normalised by Depth to 0..65535: .png (16-bit grey, Resolution², top row
    = +Y) or .raw (16-bit little-endian, (Resolution + 1)², row 0 = -Y, as Unity's Import Raw reads it)."""
    import numpy as np

    grid, depth, _size, res = heights(ob)
    unit = np.clip(grid / depth if depth > 0 else np.zeros_like(grid), 0.0, 1.0)
    lower = path.lower()
    if lower.endswith(".raw"):
        data = np.rint(unity_resample(unit) * 65535).astype("<u2")
        try:
            data.tofile(path)
        except OSError as exc:
            raise RecipeError(f"{os.path.basename(path)}: cannot write it ({exc})") from None
        return f"{path}: {res + 1} x {res + 1} 16-bit little-endian RAW (Unity: Import Raw, Depth 16 Bit, Windows)"
    if not lower.endswith(".png"):
        raise RecipeError(f"{os.path.basename(path)}: export a .png or a .raw heightmap")
    try:
        import OpenImageIO as oiio
    except ImportError:
        raise RecipeError("16-bit PNG export needs OpenImageIO in Blender's Python; export a .raw instead") from None
    pixels = np.ascontiguousarray(np.rint(unit[::-1, :, None] * 65535).astype(np.uint16))  # rows: top (+Y) first
    out = oiio.ImageOutput.create(path)
    if out is None or not out.open(path, oiio.ImageSpec(res, res, 1, oiio.UINT16)):
        raise RecipeError(f"{os.path.basename(path)}: cannot write it ({oiio.geterror()})")
    out.write_image(pixels)
    out.close()
    return f"{path}: {res} x {res} 16-bit PNG"


def _apply(scene, objects, params):
    import bpy

    from ...node_groups import builder
    from .. import kit

    export = params["export"]
    if export and not export.lower().endswith(EXPORT_EXTENSIONS):
        raise RecipeError(f"Export: {os.path.basename(export)!r} is not a .png or .raw file")
    if export and not os.path.isdir(os.path.dirname(os.path.abspath(export))):
        raise RecipeError(f"Export: no folder {os.path.dirname(os.path.abspath(export))}")
    (group,) = builder.build_all(TERRAIN.groups())
    kit.require_inputs(group, list(TERRAIN.socket_values(params)))
    for ob in objects:
        kit.group_modifier(ob, group, MODIFIER, {**TERRAIN.socket_values(params), "Material": ob.active_material})
    message = (f"Perlin terrain on {len(objects)} object(s): {params['resolution']}² samples, depth "
               f"{params['depth']:.3g}, scale {params['scale']:.3g}, seed {params['seed']}")
    if export:
        bpy.context.view_layer.update()
        message += "; wrote " + export_heightmap(objects[0], export)
    return message


def _material():
    """Grass low, rock and snow high, from the stored 0..1 height."""
    import bpy
    from ... import compat

    mat = compat.new_material("URP Terrain")
    tree = mat.node_tree
    bsdf = tree.nodes["Principled BSDF"]
    attr = tree.nodes.new("ShaderNodeAttribute")
    attr.attribute_name = "height"
    ramp = tree.nodes.new("ShaderNodeValToRGB")
    stops = ((0.0, (0.08, 0.2, 0.05)), (0.45, (0.18, 0.3, 0.08)), (0.65, (0.35, 0.3, 0.25)), (0.85, (0.9, 0.9, 0.92)))
    ramp.color_ramp.elements[0].position, ramp.color_ramp.elements[0].color = stops[0][0], (*stops[0][1], 1)
    ramp.color_ramp.elements[1].position, ramp.color_ramp.elements[1].color = stops[1][0], (*stops[1][1], 1)
    for pos, color in stops[2:]:
        ramp.color_ramp.elements.new(pos).color = (*color, 1)
    attr.location, ramp.location = (-700, 300), (-450, 300)
    tree.links.new(attr.outputs["Fac"], ramp.inputs["Fac"])
    tree.links.new(ramp.outputs["Color"], bsdf.inputs["Base Color"])
    return mat


def _demo(scene, params):
    """The e-book's Terrain scene: a 256 m Perlin terrain (depth 17, as in the sample's scene) under a sun."""
    import bpy

    from .. import kit

    mesh = bpy.data.meshes.new("Terrain")
    mesh.materials.append(_material())
    terrain = bpy.data.objects.new("Terrain", mesh)
    scene.collection.objects.link(terrain)
    kit.demo_setting(scene, sun_energy=4.0, sun_rotation=(55, 0, 40), camera_location=(0.0, -190.0, 95.0),
                     camera_rotation=(64, 0, 0), lens=30, clip_end=2000, world_name="URP Terrain Sky",
                     world_color=(0.45, 0.6, 0.85), samples=(16, 8))
    kit.apply_recipe(TERRAIN, scene, [terrain], {**params, "depth": params["depth"] * 17 / 20, "export": ""})


def _operators():
    from . import terrain_tools

    return terrain_tools.classes()


TERRAIN = register_recipe(
    Recipe(
        "terrain_heightmap",
        "Perlin Terrain",
        f"{CHAPTER} > Procedural heightmap example",
        "A Resolution² grid raised by Perlin noise (x / width x Scale + offset) x Depth, offsets from Seed, "
        "optional fBm octaves, live on every change; heightmaps export as 16-bit PNG or Unity RAW (Unity: the "
        "ProceduralHeight script on a Terrain)",
        ("eevee", "cycles"),
        specs=(specs.perlin_terrain,),
        extra_params=(
            Param("export", "Export", "STRING", "",
                  description="Also write the heightmap here after applying: a .png (16-bit) or .raw (Unity)"),
        ),
        apply=_apply,
        build_demo=_demo,
        hooks=SimpleNamespace(operators=_operators),
    )
)
