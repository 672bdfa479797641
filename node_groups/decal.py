"""Node group of the "Decals" chapter: URP's Decal Projector as a projection inside the receivers' materials."""

from .spec import GroupSpec, Node, Socket

DEGREES = 57.29577951308232


def _math(op, label="", frame="", clamp=False, **inputs):
    return Node("ShaderNodeMath", label=label, frame=frame, props={"operation": op, "use_clamp": clamp},
                inputs=inputs)


def _vec(op, label="", frame="", **inputs):
    return Node("ShaderNodeVectorMath", label=label, frame=frame, props={"operation": op}, inputs=inputs)


def decal_projection() -> GroupSpec:
    """Where a decal projector's box covers the shaded point, and the decal's UV there.

    Coordinates are the point in the projector's space (Texture Coordinate > Object with the projector). The
    box is Width x Height x Projection Depth around the pivot, projecting along the projector's local -Z (URP's
    +Z forward is Blender's -Z), so Pivot (0, 0, 0.5) puts the box from the projector to Depth in front of it.
    UV = the point across the box's width and height, × Tiling + Offset. Mask = inside the box × angle fade
    (the angle between the projector's backward axis and the surface normal, from Angle Fade Start to End, in
    degrees) × distance fade (from Start Fade × Draw Distance to Draw Distance from the camera) × Opacity.
    """
    return GroupSpec(
        name="URP Decal Projection",
        tree_type="ShaderNodeTree",
        version=1,
        description="URP Decal Projector: the box a decal covers, its UV and fades",
        inputs=[
            Socket("Coordinates", "VECTOR", default=(0.0, 0.0, 0.0), hide_value=True,
                   description="The point in the projector's space (Texture Coordinate > Object: the projector)"),
            Socket("Projector Axis", "VECTOR", default=(0.0, 0.0, 1.0), subtype="DIRECTION",
                   description="The projector's local +Z in world space (away from what it projects on); "
                   "driven by the projector"),
            Socket("Width", "FLOAT", default=2.38, min=0.001, max=1000.0, subtype="DISTANCE",
                   description="Size of the decal along the projector's X (Unity: Width)"),
            Socket("Height", "FLOAT", default=1.15, min=0.001, max=1000.0, subtype="DISTANCE",
                   description="Size of the decal along the projector's Y (Unity: Height)"),
            Socket("Projection Depth", "FLOAT", default=1.0, min=0.001, max=1000.0, subtype="DISTANCE",
                   description="Depth of the box along the projection (Unity: Projection Depth)"),
            Socket("Pivot", "VECTOR", default=(0.0, 0.0, 0.5), subtype="TRANSLATION",
                   description="Centre of the box from the projector, Unity's axes: +Z is forward (Unity: Pivot)"),
            Socket("Tiling", "VECTOR", default=(1.0, 1.0, 0.0), description="UV tiling (Unity: Tiling)"),
            Socket("Offset", "VECTOR", default=(0.0, 0.0, 0.0), description="UV offset (Unity: Offset)"),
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
            "forward": _math("MULTIPLY", "Unity +Z is Blender -Z", "box", Value_001=-1.0),
            "centre": Node("ShaderNodeCombineXYZ", label="Box centre", frame="box"),
            "size": Node("ShaderNodeCombineXYZ", label="Box size", frame="box"),
            "local": _vec("SUBTRACT", "From the centre", "box"),
            "unit": _vec("DIVIDE", "In box units (-½..½)", "box"),
            "abs": _vec("ABSOLUTE", "|p|", "box"),
            "abs_xyz": Node("ShaderNodeSeparateXYZ", frame="box"),
            "max_xy": _math("MAXIMUM", "max x, y", "box"),
            "max_xyz": _math("MAXIMUM", "max x, y, z", "box"),
            "inside": _math("LESS_THAN", "Inside the box", "box", Value_001=0.5),
            "uv_centred": _vec("ADD", "+ ½", "uv", Vector_001=(0.5, 0.5, 0.0)),
            "uv_flat": _vec("MULTIPLY", "Drop z", "uv", Vector_001=(1.0, 1.0, 0.0)),
            "uv": _vec("MULTIPLY_ADD", "× Tiling + Offset", "uv"),
            "geometry": Node("ShaderNodeNewGeometry", frame="angle", hide_unused=True),
            "facing": _vec("DOT_PRODUCT", "N · back", "angle"),
            "cosine": _math("MINIMUM", "Clamp ≤ 1", "angle", Value_001=1.0),
            "cosine_low": _math("MAXIMUM", "Clamp ≥ -1", "angle", Value_001=-1.0),
            "angle": _math("ARCCOSINE", "Angle", "angle"),
            "degrees": _math("MULTIPLY", "In degrees", "angle", Value_001=DEGREES),
            "past_start": _math("SUBTRACT", "Angle - start", "angle"),
            "span": _math("SUBTRACT", "End - start", "angle"),
            "span_safe": _math("MAXIMUM", "(no zero)", "angle", Value_001=0.0001),
            "angle_t": _math("DIVIDE", "Through the fade", "angle", True),
            "angle_fade": _math("SUBTRACT", "Angle fade", "angle", Value=1.0),
            "camera": Node("ShaderNodeCameraData", frame="distance", hide_unused=True),
            "left": _math("SUBTRACT", "Draw Distance - distance", "distance"),
            "fade_span": _math("SUBTRACT", "1 - Start Fade", "distance", Value=1.0),
            "fade_length": _math("MULTIPLY", "Fade length", "distance"),
            "fade_safe": _math("MAXIMUM", "(no zero)", "distance", Value_001=0.0001),
            "distance_fade": _math("DIVIDE", "Distance fade", "distance", True),
            "box_angle": _math("MULTIPLY", "Box × angle", "mask"),
            "with_distance": _math("MULTIPLY", "× distance", "mask"),
            "mask": _math("MULTIPLY", "× Opacity", "mask", True),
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
            ("in:Coordinates", "local:Vector"),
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
