"""Compositor group of the Color Lookup (LUT) recipe: URP's Color Lookup, a display-space lookup in a Unity LUT
strip."""

from .compositing import lookup, mix
from .spec import GroupSpec, Node, Socket, math_node


def color_lookup() -> GroupSpec:
    """URP's Color Lookup: a display-space lookup in a Unity LUT strip, trilinear, mixed by Contribution.

    Display values are the scene-linear image through the sRGB transfer function: the Standard view transform
    on an sRGB display, URP's LDR grading. For a strip of N blocks the display colour (r, g, b), clamped to
    [0, 1], reads texel centres u = (block × N + r (N - 1) + ½) / N², v = (g (N - 1) + ½) / N in the blue blocks
    either side of b (N - 1), each bilinearly, and mixes the two by the fraction. One clamped vector Map Range
    makes all three coordinates; values of N alone are worked out once, not per pixel. The upper block is always
    the lower one + 1: at b = 1 it lies past the strip, with weight exactly 0.
    """
    return GroupSpec(
        name="URP Color Lookup",
        tree_type="CompositorNodeTree",
        version=2,
        description="Colour grading through a LUT strip (Unity's Color Lookup), in display space: expects the "
        "Standard view transform",
        inputs=[
            Socket("Image", "COLOR", default=(0.0, 0.0, 0.0, 1.0), description="The image to grade"),
            Socket("Lookup Texture", "COLOR", default=(0.0, 0.0, 0.0, 1.0), hide_value=True,
                   description="The LUT strip (Image node, Non-Color): N blocks of N x N, blue per block, red "
                   "along x, green along y from the bottom"),
            Socket("LUT Size", "INT", default=32, min=2, max=256,
                   description="Blocks in the strip (its height): 32 or 16 for Unity strips"),
            Socket("Contribution", "FLOAT", default=0.743, min=0.0, max=1.0, subtype="FACTOR",
                   description="How much of the graded colour replaces the original (Unity: Contribution)"),
        ],
        outputs=[Socket("Image", "COLOR")],
        frames={"size": "From the LUT size (once)", "display": "To display values", "coords": "Strip coordinates",
                "lookup": "Trilinear lookup", "back": "Back to scene linear"},
        nodes={
            "squared": math_node("MULTIPLY", "N²", "size"),
            "last": math_node("SUBTRACT", "N - 1", "size", Value_001=1.0),
            "top": math_node("SUBTRACT", "N - ½", "size", Value_001=0.5),
            "u_min": math_node("DIVIDE", "½ / N²", "size", Value=0.5),
            "v_min": math_node("DIVIDE", "½ / N", "size", Value=0.5),
            "u_max": math_node("DIVIDE", "(N - ½) / N²", "size"),
            "v_max": math_node("DIVIDE", "(N - ½) / N", "size"),
            "block": math_node("DIVIDE", "1 / N", "size", Value=1.0),
            "to_min": Node("ShaderNodeCombineXYZ", label="To min", frame="size"),
            "to_max": Node("ShaderNodeCombineXYZ", label="To max", frame="size"),
            "to_display": Node("CompositorNodeConvertColorSpace", label="Linear → sRGB display", frame="display",
                               props={"from_color_space": "scene_linear", "to_color_space": "sRGB"}),
            "coords": Node("ShaderNodeMapRange", label="Clamp, to texel centres", frame="coords",
                           props={"data_type": "FLOAT_VECTOR", "clamp": True}),
            "split": Node("ShaderNodeSeparateXYZ", label="u in block, v, slice", frame="coords"),
            "lower": math_node("FLOOR", "Lower block", "coords"),
            "fraction": math_node("FRACT", "Between blocks", "coords"),
            "u0": math_node("MULTIPLY_ADD", "u lower", "coords"),
            "u1": math_node("ADD", "u upper", "coords"),
            "uv0": Node("ShaderNodeCombineXYZ", label="UV lower", frame="coords", inputs={"Z": 1.0}),
            "uv1": Node("ShaderNodeCombineXYZ", label="UV upper", frame="coords", inputs={"Z": 1.0}),
            "sample0": lookup("Lower blue block", "lookup"),
            "sample1": lookup("Upper blue block", "lookup"),
            "trilinear": mix("Mix blocks", "lookup"),
            "contribution": mix("Contribution", "lookup"),
            "to_linear": Node("CompositorNodeConvertColorSpace", label="sRGB display → linear", frame="back",
                              props={"from_color_space": "sRGB", "to_color_space": "scene_linear"}),
            "alpha_of": Node("CompositorNodeSeparateColor", label="Alpha", frame="back", hide_unused=True),
            "alpha": Node("CompositorNodeSetAlpha", label="Keep alpha", frame="back",
                          inputs={"Type": "Replace Alpha"}),
        },
        links=[
            ("in:LUT Size", "squared:Value"),
            ("in:LUT Size", "squared:Value#2"),
            ("in:LUT Size", "last:Value"),
            ("in:LUT Size", "top:Value"),
            ("squared:Value", "u_min:Value#2"),
            ("in:LUT Size", "v_min:Value#2"),
            ("top:Value", "u_max:Value"),
            ("squared:Value", "u_max:Value#2"),
            ("top:Value", "v_max:Value"),
            ("in:LUT Size", "v_max:Value#2"),
            ("in:LUT Size", "block:Value#2"),
            ("u_min:Value", "to_min:X"),
            ("v_min:Value", "to_min:Y"),
            ("u_max:Value", "to_max:X"),
            ("v_max:Value", "to_max:Y"),
            ("last:Value", "to_max:Z"),
            ("in:Image", "to_display:Image"),
            ("to_display:Image", "coords:Vector"),
            ("to_min:Vector", "coords:To_Min_FLOAT3"),
            ("to_max:Vector", "coords:To_Max_FLOAT3"),
            ("coords:Vector", "split:Vector"),
            ("split:Z", "lower:Value"),
            ("split:Z", "fraction:Value"),
            ("lower:Value", "u0:Value"),
            ("block:Value", "u0:Value#2"),
            ("split:X", "u0:Value#3"),
            ("u0:Value", "u1:Value"),
            ("block:Value", "u1:Value#2"),
            ("u0:Value", "uv0:X"),
            ("split:Y", "uv0:Y"),
            ("u1:Value", "uv1:X"),
            ("split:Y", "uv1:Y"),
            ("in:Lookup Texture", "sample0:Image"),
            ("uv0:Vector", "sample0:UV"),
            ("in:Lookup Texture", "sample1:Image"),
            ("uv1:Vector", "sample1:UV"),
            ("fraction:Value", "trilinear:Factor_Float"),
            ("sample0:Image", "trilinear:A_Color"),
            ("sample1:Image", "trilinear:B_Color"),
            ("in:Contribution", "contribution:Factor_Float"),
            ("to_display:Image", "contribution:A_Color"),
            ("trilinear:Result_Color", "contribution:B_Color"),
            ("contribution:Result_Color", "to_linear:Image"),
            ("to_linear:Image", "alpha:Image"),
            ("in:Image", "alpha_of:Image"),
            ("alpha_of:Alpha", "alpha:Alpha"),
            ("alpha:Image", "out:Image"),
        ],
    )
