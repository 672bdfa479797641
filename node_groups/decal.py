"""Node group of the "Decals" chapter: URP's Decal Projector as a projection inside the receivers' materials."""

from .spec import GroupSpec, Node, Socket, math_node

DEGREES = 57.29577951308232


def _vec(op, label="", frame="", **inputs):
    return Node("ShaderNodeVectorMath", label=label, frame=frame, props={"operation": op}, inputs=inputs)


def decal_projection() -> GroupSpec:
    """Where a decal projector's box covers the shaded point, and the decal's UV there.

    Coordinates are the point in the projector's space (Texture Coordinate > Object with the projector). The
    box is Width x Height x Projection Depth around the pivot, projecting along the projector's local -Z (URP's
    +Z forward is Blender's -Z), so Pivot (0, 0, 0.5) puts the box from the projector to Depth in front of it.
    Coordinates are first multiplied by Projector Scale: the projector's world scale under URP's Scale Invariant
    (driven, so the transform's scale cancels out and only Width, Height and Projection Depth size the box), and
    (1, 1, 1) under Inherit from Hierarchy (the transform's scale multiplies the box, Pivot included).
    UV = the point across the box's width and height, × Tiling + Offset. Mask = inside the box × angle fade
    (the angle between the projector's backward axis and the surface normal, from Angle Fade Start to End, in
    degrees) × distance fade (from Start Fade × Draw Distance to Draw Distance from the camera) × Opacity.
    """
    return GroupSpec(
        name="URP Decal Projection",
        tree_type="ShaderNodeTree",
        version=2,
        description="URP Decal Projector: the box a decal covers, its UV and fades",
        inputs=[
            Socket("Coordinates", "VECTOR", default=(0.0, 0.0, 0.0), hide_value=True,
                   description="The point in the projector's space (Texture Coordinate > Object: the projector)"),
            Socket("Projector Axis", "VECTOR", default=(0.0, 0.0, 1.0), subtype="DIRECTION",
                   description="The projector's local +Z in world space (away from what it projects on); "
                   "driven by the projector"),
            Socket("Projector Scale", "VECTOR", default=(1.0, 1.0, 1.0), subtype="XYZ",
                   description="Multiplies Coordinates: the projector's world scale under Scale Invariant (driven "
                   "by the projector, so its scale does not size the box), (1, 1, 1) under Inherit from Hierarchy"),
            Socket("Width", "FLOAT", default=2.38, min=0.001, max=1000.0, subtype="DISTANCE",
                   description="Size of the decal along the projector's X (Unity: Width)"),
            Socket("Height", "FLOAT", default=1.15, min=0.001, max=1000.0, subtype="DISTANCE",
                   description="Size of the decal along the projector's Y (Unity: Height)"),
            Socket("Projection Depth", "FLOAT", default=1.0, min=0.001, max=1000.0, subtype="DISTANCE",
                   description="Depth of the box along the projection (Unity: Projection Depth)"),
            Socket("Pivot", "VECTOR", default=(0.0, 0.0, 0.5), min=-1000.0, max=1000.0, subtype="TRANSLATION",
                   description="Centre of the box from the projector's origin, Unity's axes: +Z is forward, along "
                   "the projection (Unity: Pivot)"),
            Socket("Tiling", "VECTOR", default=(1.0, 1.0, 0.0), min=-100.0, max=100.0, subtype="XYZ",
                   description="How many times the image repeats across the box's width (X) and height (Y); Z is "
                   "unused (Unity: Tiling)"),
            Socket("Offset", "VECTOR", default=(0.0, 0.0, 0.0), min=-100.0, max=100.0, subtype="XYZ",
                   description="Added to the image coordinates after Tiling, in images: +X moves the image towards "
                   "the box's -X, +Y towards its -Y; Z is unused (Unity: Offset)"),
            Socket("Opacity", "FLOAT", default=1.0, min=0.0, max=1.0, subtype="FACTOR",
                   description="0: transparent, 1: as opaque as the image (Unity: Opacity)"),
            Socket("Draw Distance", "FLOAT", default=1000.0, min=0.0, max=100000.0, subtype="DISTANCE",
                   description="Distance from the camera where the decal is gone (Unity: Draw Distance)"),
            Socket("Start Fade", "FLOAT", default=0.9, min=0.0, max=1.0, subtype="FACTOR",
                   description="Fraction of Draw Distance where the fade out begins (Unity: Start Fade)"),
            Socket("Angle Fade Start", "FLOAT", default=180.0, min=0.0, max=180.0,
                   description="Angle in degrees between the projector's back and the surface normal where the "
                   "decal starts to fade (Unity: Angle Fade)"),
            Socket("Angle Fade End", "FLOAT", default=180.0, min=0.0, max=180.0,
                   description="Angle in degrees where the decal is gone (Unity: Angle Fade)"),
        ],
        outputs=[Socket("UV", "VECTOR", description="Decal image coordinates"),
                 Socket("Mask", "FLOAT", description="How much of the decal shows here, 0..1")],
        frames={"box": "In the projector's box", "uv": "UV", "angle": "Angle fade", "distance": "Distance fade",
                "mask": "Mask"},
        nodes={
            "pivot": Node("ShaderNodeSeparateXYZ", label="Pivot", frame="box"),
            "forward": math_node("MULTIPLY", "Unity +Z is Blender -Z", "box", Value_001=-1.0),
            "centre": Node("ShaderNodeCombineXYZ", label="Box centre", frame="box"),
            "size": Node("ShaderNodeCombineXYZ", label="Box size", frame="box"),
            "scaled": _vec("MULTIPLY", "× Projector Scale", "box"),
            "local": _vec("SUBTRACT", "From the centre", "box"),
            "unit": _vec("DIVIDE", "In box units (-½..½)", "box"),
            "abs": _vec("ABSOLUTE", "|p|", "box"),
            "abs_xyz": Node("ShaderNodeSeparateXYZ", frame="box"),
            "max_xy": math_node("MAXIMUM", "max x, y", "box"),
            "max_xyz": math_node("MAXIMUM", "max x, y, z", "box"),
            "inside": math_node("LESS_THAN", "Inside the box", "box", Value_001=0.5),
            "uv_centred": _vec("ADD", "+ ½", "uv", Vector_001=(0.5, 0.5, 0.0)),
            "uv_flat": _vec("MULTIPLY", "Drop z", "uv", Vector_001=(1.0, 1.0, 0.0)),
            "uv": _vec("MULTIPLY_ADD", "× Tiling + Offset", "uv"),
            "geometry": Node("ShaderNodeNewGeometry", frame="angle", hide_unused=True),
            "facing": _vec("DOT_PRODUCT", "N · back", "angle"),
            "cosine": math_node("MINIMUM", "Clamp ≤ 1", "angle", Value_001=1.0),
            "cosine_low": math_node("MAXIMUM", "Clamp ≥ -1", "angle", Value_001=-1.0),
            "angle": math_node("ARCCOSINE", "Angle", "angle"),
            "degrees": math_node("MULTIPLY", "In degrees", "angle", Value_001=DEGREES),
            "past_start": math_node("SUBTRACT", "Angle - start", "angle"),
            "span": math_node("SUBTRACT", "End - start", "angle"),
            "span_safe": math_node("MAXIMUM", "(no zero)", "angle", Value_001=0.0001),
            "angle_t": math_node("DIVIDE", "Through the fade", "angle", True),
            "angle_fade": math_node("SUBTRACT", "Angle fade", "angle", Value=1.0),
            "camera": Node("ShaderNodeCameraData", frame="distance", hide_unused=True),
            "left": math_node("SUBTRACT", "Draw Distance - distance", "distance"),
            "fade_span": math_node("SUBTRACT", "1 - Start Fade", "distance", Value=1.0),
            "fade_length": math_node("MULTIPLY", "Fade length", "distance"),
            "fade_safe": math_node("MAXIMUM", "(no zero)", "distance", Value_001=0.0001),
            "distance_fade": math_node("DIVIDE", "Distance fade", "distance", True),
            "box_angle": math_node("MULTIPLY", "Box × angle", "mask"),
            "with_distance": math_node("MULTIPLY", "× distance", "mask"),
            "mask": math_node("MULTIPLY", "× Opacity", "mask", True),
        },
        links=[
            ("in:Pivot", "pivot:Vector"),
            ("pivot:Z", "forward:Value"),
            ("pivot:X", "centre:X"),
            ("pivot:Y", "centre:Y"),
            ("forward:Value", "centre:Z"),
            ("in:Width", "size:X"),
            ("in:Height", "size:Y"),
            ("in:Projection Depth", "size:Z"),
            ("in:Coordinates", "scaled:Vector"),
            ("in:Projector Scale", "scaled:Vector_001"),
            ("scaled:Vector", "local:Vector"),
            ("centre:Vector", "local:Vector_001"),
            ("local:Vector", "unit:Vector"),
            ("size:Vector", "unit:Vector_001"),
            ("unit:Vector", "abs:Vector"),
            ("abs:Vector", "abs_xyz:Vector"),
            ("abs_xyz:X", "max_xy:Value"),
            ("abs_xyz:Y", "max_xy:Value_001"),
            ("max_xy:Value", "max_xyz:Value"),
            ("abs_xyz:Z", "max_xyz:Value_001"),
            ("max_xyz:Value", "inside:Value"),
            ("unit:Vector", "uv_centred:Vector"),
            ("uv_centred:Vector", "uv_flat:Vector"),
            ("uv_flat:Vector", "uv:Vector"),
            ("in:Tiling", "uv:Vector_001"),
            ("in:Offset", "uv:Vector_002"),
            ("uv:Vector", "out:UV"),
            ("geometry:Normal", "facing:Vector"),
            ("in:Projector Axis", "facing:Vector_001"),
            ("facing:Value", "cosine:Value"),
            ("cosine:Value", "cosine_low:Value"),
            ("cosine_low:Value", "angle:Value"),
            ("angle:Value", "degrees:Value"),
            ("degrees:Value", "past_start:Value"),
            ("in:Angle Fade Start", "past_start:Value_001"),
            ("in:Angle Fade End", "span:Value"),
            ("in:Angle Fade Start", "span:Value_001"),
            ("span:Value", "span_safe:Value"),
            ("past_start:Value", "angle_t:Value"),
            ("span_safe:Value", "angle_t:Value_001"),
            ("angle_t:Value", "angle_fade:Value_001"),
            ("in:Draw Distance", "left:Value"),
            ("camera:View Distance", "left:Value_001"),
            ("in:Start Fade", "fade_span:Value_001"),
            ("fade_span:Value", "fade_length:Value"),
            ("in:Draw Distance", "fade_length:Value_001"),
            ("fade_length:Value", "fade_safe:Value"),
            ("left:Value", "distance_fade:Value"),
            ("fade_safe:Value", "distance_fade:Value_001"),
            ("inside:Value", "box_angle:Value"),
            ("angle_fade:Value", "box_angle:Value_001"),
            ("box_angle:Value", "with_distance:Value"),
            ("distance_fade:Value", "with_distance:Value_001"),
            ("with_distance:Value", "mask:Value"),
            ("in:Opacity", "mask:Value_001"),
            ("mask:Value", "out:Mask"),
        ],
    )


def decal_box() -> GroupSpec:
    """The projector's wire box under URP's Scale Invariant: its mesh divided by the projector's world scale, which
    the projector's transform multiplies back, so the box shows Width x Height x Projection Depth whatever the
    scale, as the projection does (``decal_projection``'s Projector Scale). The scale is the length of each axis
    of the world matrix, as a driver's Scale variable reads it (a mirrored projector's too)."""
    return GroupSpec(
        name="URP Decal Box",
        tree_type="GeometryNodeTree",
        version=1,
        description="URP Decal Projector, Scale Invariant: the projector's box kept at its size whatever its scale",
        inputs=[Socket("Geometry", "GEOMETRY")],
        outputs=[Socket("Geometry", "GEOMETRY")],
        nodes={
            "self": Node("GeometryNodeSelfObject"),
            "self_info": Node("GeometryNodeObjectInfo", label="Projector transform",
                              props={"transform_space": "ORIGINAL"}),
            "size": _vec("ABSOLUTE", "|scale|"),
            "inverse": _vec("DIVIDE", "1 / scale", Vector=(1.0, 1.0, 1.0)),
            "unscale": Node("GeometryNodeTransform", label="Unscaled"),
        },
        links=[
            ("self:Self Object", "self_info:Object"),
            ("self_info:Scale", "size:Vector"),
            ("size:Vector", "inverse:Vector_001"),
            ("in:Geometry", "unscale:Geometry"),
            ("inverse:Vector", "unscale:Scale"),
            ("unscale:Geometry", "out:Geometry"),
        ],
        modifier=True,
    )
