"""Compositor groups of the post-processing chapters: Color Lookup (LUT), Sobel outline, ambient occlusion and
the stencil mask. Each works as a group node in any compositor tree, not only the one the recipes manage."""

from .spec import GroupSpec, Node, Socket


def _math(op, label="", frame="", clamp=False, **inputs):
    return Node("ShaderNodeMath", label=label, frame=frame, props={"operation": op, "use_clamp": clamp},
                inputs=inputs)


def _mix(label="", frame="", blend="MIX", **inputs):
    return Node("ShaderNodeMix", label=label, frame=frame, props={"data_type": "RGBA", "blend_type": blend},
                inputs=inputs)


def _lookup(label, frame):
    # Bilinear inside a blue slice; the pixel-centre UVs keep each sample inside its block.
    return Node("CompositorNodeMapUV", label=label, frame=frame,
                inputs={"Interpolation": "Bilinear", "Extension X": "Extend", "Extension Y": "Extend"})


def color_lookup() -> GroupSpec:
    """URP's Color Lookup: a display-space lookup in a Unity LUT strip, trilinear, mixed by Contribution.

    Display values are the scene-linear image through the sRGB transfer function: the Standard view transform
    on an sRGB display, URP's LDR grading. For a strip of N blocks the display colour (r, g, b), clamped to
    [0, 1], reads texel centres u = (block * N + r (N - 1) + 0.5) / N², v = (g (N - 1) + 0.5) / N in the two
    blue blocks either side of b (N - 1), each bilinearly, and mixes them by the fraction.
    """
    return GroupSpec(
        name="URP Color Lookup",
        tree_type="CompositorNodeTree",
        version=1,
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
        frames={"display": "To display values", "coords": "Strip coordinates", "lookup": "Trilinear lookup",
                "back": "Back to scene linear"},
        nodes={
            "to_display": Node("CompositorNodeConvertColorSpace", label="Linear → sRGB display", frame="display",
                               props={"from_color_space": "scene_linear", "to_color_space": "sRGB"}),
            "split": Node("CompositorNodeSeparateColor", frame="display"),
            "r": _math("MULTIPLY", "Saturate R", "display", True, Value_001=1.0),
            "g": _math("MULTIPLY", "Saturate G", "display", True, Value_001=1.0),
            "b": _math("MULTIPLY", "Saturate B", "display", True, Value_001=1.0),
            "last": _math("SUBTRACT", "N - 1", "coords", Value_001=1.0),
            "blocks": _math("MULTIPLY", "N²", "coords"),
            "slice": _math("MULTIPLY", "b (N - 1)", "coords"),
            "lower": _math("FLOOR", "Lower block", "coords"),
            "fraction": _math("FRACT", "Between blocks", "coords"),
            "next": _math("ADD", "Lower + 1", "coords", Value_001=1.0),
            "upper": _math("MINIMUM", "Upper block", "coords"),
            "red": _math("MULTIPLY_ADD", "r (N - 1) + ½", "coords", Value_002=0.5),
            "green": _math("MULTIPLY_ADD", "g (N - 1) + ½", "coords", Value_002=0.5),
            "v": _math("DIVIDE", "v", "coords"),
            "x0": _math("MULTIPLY_ADD", "Lower × N + red", "coords"),
            "x1": _math("MULTIPLY_ADD", "Upper × N + red", "coords"),
            "u0": _math("DIVIDE", "u lower", "coords"),
            "u1": _math("DIVIDE", "u upper", "coords"),
            "uv0": Node("ShaderNodeCombineXYZ", label="UV lower", frame="coords", inputs={"Z": 1.0}),
            "uv1": Node("ShaderNodeCombineXYZ", label="UV upper", frame="coords", inputs={"Z": 1.0}),
            "sample0": _lookup("Lower blue block", "lookup"),
            "sample1": _lookup("Upper blue block", "lookup"),
            "trilinear": _mix("Mix blocks", "lookup"),
            "contribution": _mix("Contribution", "lookup"),
            "to_linear": Node("CompositorNodeConvertColorSpace", label="sRGB display → linear", frame="back",
                              props={"from_color_space": "sRGB", "to_color_space": "scene_linear"}),
            "alpha": Node("CompositorNodeSetAlpha", label="Keep alpha", frame="back",
                          inputs={"Type": "Replace Alpha"}),
        },
        links=[
            ("in:Image", "to_display:Image"),
            ("to_display:Image", "split:Image"),
            ("split:Red", "r:Value"),
            ("split:Green", "g:Value"),
            ("split:Blue", "b:Value"),
            ("in:LUT Size", "last:Value"),
            ("in:LUT Size", "blocks:Value"),
            ("in:LUT Size", "blocks:Value#2"),
            ("b:Value", "slice:Value"),
            ("last:Value", "slice:Value#2"),
            ("slice:Value", "lower:Value"),
            ("slice:Value", "fraction:Value"),
            ("lower:Value", "next:Value"),
            ("next:Value", "upper:Value"),
            ("last:Value", "upper:Value#2"),
            ("r:Value", "red:Value"),
            ("last:Value", "red:Value#2"),
            ("g:Value", "green:Value"),
            ("last:Value", "green:Value#2"),
            ("green:Value", "v:Value"),
            ("in:LUT Size", "v:Value#2"),
            ("lower:Value", "x0:Value"),
            ("in:LUT Size", "x0:Value#2"),
            ("red:Value", "x0:Value#3"),
            ("upper:Value", "x1:Value"),
            ("in:LUT Size", "x1:Value#2"),
            ("red:Value", "x1:Value#3"),
            ("x0:Value", "u0:Value"),
            ("blocks:Value", "u0:Value#2"),
            ("x1:Value", "u1:Value"),
            ("blocks:Value", "u1:Value#2"),
            ("u0:Value", "uv0:X"),
            ("v:Value", "uv0:Y"),
            ("u1:Value", "uv1:X"),
            ("v:Value", "uv1:Y"),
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
            ("split:Alpha", "alpha:Alpha"),
            ("alpha:Image", "out:Image"),
        ],
    )
