"""Node group of the "Procedural noise" chapter's heightmap example: a Perlin terrain as geometry nodes."""

from .spec import GroupSpec, Node, Socket, math_node

RESOLUTION = 256  # the e-book's width and height, in samples and in metres
OFFSET_MAX = 9999.0  # Unity: Random.Range(0f, 9999f)
UV_MAP = "UVMap"  # the grid's UV map (0..1 over the terrain), by Blender's default name: bakes and exports use it


def perlin_terrain() -> GroupSpec:
    """The e-book's GenerateHeights on a Resolution x Resolution grid (sample x at x / width, from the grid's
    positions, so it does not depend on the grid's vertex order): height = Perlin(x / width × Scale + offset
    x, y / height × Scale + offset y) × Depth, the offsets random in 0..9999 from Seed, one octave (Unity's
    Mathf.PerlinNoise) or more (fBm: each octave at twice the frequency and half the amplitude). Offset X and Y
    (metres) move the sampled section, x being the grid's x + Offset X: sections Size apart with offsets Size
    apart share their edge heights, the e-book's endless terrain in sections ("Benefits of procedural noise").
    The grid's UV map is kept as UV_MAP, for baked textures and exports. Geometry nodes evaluate it again
    whenever an input changes: the script's Update()."""
    return GroupSpec(
        name="URP Perlin Terrain",
        tree_type="GeometryNodeTree",
        version=2,
        modifier=True,
        description="A Perlin-noise heightmap terrain (the e-book's ProceduralHeight script)",
        inputs=[
            Socket("Geometry", "GEOMETRY"),
            Socket("Depth", "FLOAT", default=20.0, min=0.0, max=10000.0, subtype="DISTANCE",
                   description="Highest height of the terrain (Unity: depth)"),
            Socket("Scale", "FLOAT", default=20.0, min=0.001, max=10000.0,
                   description="Noise periods across the terrain: higher, more and smaller hills (Unity: scale)"),
            Socket("Seed", "INT", default=0, min=0, max=1000000,
                   description="Picks the random offsets in 0..9999 (Unity: offsetX, offsetY at Start)"),
            Socket("Octaves", "INT", default=1, min=1, max=16,
                   description="1: single Perlin noise as in the e-book; more: fractal (fBm) detail"),
            Socket("Size", "FLOAT", default=float(RESOLUTION), min=0.01, max=100000.0, subtype="DISTANCE",
                   description="Side of the terrain in metres (Unity: terrainData.size x and z)"),
            Socket("Resolution", "INT", default=RESOLUTION, min=2, max=4096,
                   description="Height samples along each side (Unity: width and height)"),
            Socket("Offset X", "FLOAT", default=0.0, min=-1e6, max=1e6, subtype="DISTANCE",
                   description="Where this section of an endless terrain lies along X, in metres: a section of "
                   "the same Seed, Size and Scale placed Size further with Offset X larger by Size meets this "
                   "one without a seam"),
            Socket("Offset Y", "FLOAT", default=0.0, min=-1e6, max=1e6, subtype="DISTANCE",
                   description="Where this section of an endless terrain lies along Y, in metres (as Offset X)"),
            Socket("Material", "MATERIAL", description="Material of the terrain (the recipe sets the object's "
                   "first material); it can read the stored 0..1 'height' attribute"),
        ],
        outputs=[Socket("Geometry", "GEOMETRY")],
        frames={"grid": "Grid", "coords": "Noise coordinates", "height": "Height"},
        nodes={
            "grid": Node("GeometryNodeMeshGrid", frame="grid"),
            "position": Node("GeometryNodeInputPosition", frame="coords"),
            "xy": Node("ShaderNodeSeparateXYZ", frame="coords"),
            "section_x": math_node("ADD", "x + offset x", "coords"),
            "section_y": math_node("ADD", "y + offset y", "coords"),
            "per_metre": math_node("DIVIDE", "1 / size", "coords", Value=1.0),
            "last": math_node("SUBTRACT", "width - 1", "coords", Value_001=1.0),
            "ratio": math_node("DIVIDE", "(width - 1) / width", "coords"),
            "x01": math_node("MULTIPLY_ADD", "0..1 across", "coords", Value_002=0.5),
            "y01": math_node("MULTIPLY_ADD", "0..1 along", "coords", Value_002=0.5),
            "u": math_node("MULTIPLY", "x / width", "coords"),
            "v": math_node("MULTIPLY", "y / height", "coords"),
            # One offset per terrain, not per point: the ID is a constant (unlinked, it would be the index).
            "id_x": Node("FunctionNodeInputInt", label="ID 0", frame="coords", props={"integer": 0}),
            "id_y": Node("FunctionNodeInputInt", label="ID 1", frame="coords", props={"integer": 1}),
            "offset_x": Node("FunctionNodeRandomValue", label="offset x", frame="coords",
                             props={"data_type": "FLOAT"}, inputs={"Max": OFFSET_MAX}),
            "offset_y": Node("FunctionNodeRandomValue", label="offset y", frame="coords",
                             props={"data_type": "FLOAT"}, inputs={"Max": OFFSET_MAX}),
            "x_coord": math_node("MULTIPLY_ADD", "x / width × scale + offset x", "coords"),
            "y_coord": math_node("MULTIPLY_ADD", "y / height × scale + offset y", "coords"),
            "coords": Node("ShaderNodeCombineXYZ", label="Noise position", frame="coords"),
            "detail": math_node("SUBTRACT", "Octaves - 1", "height", Value_001=1.0),
            "perlin": Node("ShaderNodeTexNoise", label="Perlin", frame="height",
                           props={"noise_dimensions": "2D", "noise_type": "FBM", "normalize": True},
                           inputs={"Scale": 1.0, "Roughness": 0.5, "Lacunarity": 2.0, "Distortion": 0.0}),
            "unit": math_node("MULTIPLY", "Saturate", "height", True, Value_001=1.0),
            "height": math_node("MULTIPLY", "× Depth", "height"),
            "lift": Node("ShaderNodeCombineXYZ", label="(0, 0, height)", frame="height"),
            "set": Node("GeometryNodeSetPosition", frame="height"),
            "material": Node("GeometryNodeSetMaterial", frame="height"),
            "store": Node("GeometryNodeStoreNamedAttribute", label="height (0..1)", frame="height",
                          props={"data_type": "FLOAT", "domain": "POINT"}, inputs={"Name": "height"}),
            "uv": Node("GeometryNodeStoreNamedAttribute", label="UV map", frame="grid",
                       props={"data_type": "FLOAT2", "domain": "CORNER"}, inputs={"Name": UV_MAP}),
        },
        links=[
            ("in:Size", "grid:Size X"),
            ("in:Size", "grid:Size Y"),
            ("in:Resolution", "grid:Vertices X"),
            ("in:Resolution", "grid:Vertices Y"),
            ("position:Position", "xy:Vector"),
            ("in:Size", "per_metre:Value_001"),
            ("in:Resolution", "last:Value"),
            ("last:Value", "ratio:Value"),
            ("in:Resolution", "ratio:Value_001"),
            ("xy:X", "section_x:Value"),
            ("in:Offset X", "section_x:Value_001"),
            ("section_x:Value", "x01:Value"),
            ("per_metre:Value", "x01:Value_001"),
            ("xy:Y", "section_y:Value"),
            ("in:Offset Y", "section_y:Value_001"),
            ("section_y:Value", "y01:Value"),
            ("per_metre:Value", "y01:Value_001"),
            ("x01:Value", "u:Value"),
            ("ratio:Value", "u:Value_001"),
            ("y01:Value", "v:Value"),
            ("ratio:Value", "v:Value_001"),
            ("id_x:Integer", "offset_x:ID"),
            ("id_y:Integer", "offset_y:ID"),
            ("in:Seed", "offset_x:Seed"),
            ("in:Seed", "offset_y:Seed"),
            ("u:Value", "x_coord:Value"),
            ("in:Scale", "x_coord:Value_001"),
            ("offset_x:Value", "x_coord:Value_002"),
            ("v:Value", "y_coord:Value"),
            ("in:Scale", "y_coord:Value_001"),
            ("offset_y:Value", "y_coord:Value_002"),
            ("x_coord:Value", "coords:X"),
            ("y_coord:Value", "coords:Y"),
            ("in:Octaves", "detail:Value"),
            ("detail:Value", "perlin:Detail"),
            ("coords:Vector", "perlin:Vector"),
            ("perlin:Fac", "unit:Value"),
            ("unit:Value", "height:Value"),
            ("in:Depth", "height:Value_001"),
            ("height:Value", "lift:Z"),
            ("grid:Mesh", "uv:Geometry"),
            ("grid:UV Map", "uv:Value"),
            ("uv:Geometry", "set:Geometry"),
            ("lift:Vector", "set:Offset"),
            ("set:Geometry", "store:Geometry"),
            ("unit:Value", "store:Value"),
            ("store:Geometry", "material:Geometry"),
            ("in:Material", "material:Material"),
            ("material:Geometry", "out:Geometry"),
        ],
    )
