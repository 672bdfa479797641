"""Compositor group of the Color Lookup (LUT) recipe: URP's Color Lookup, a display-space lookup in a Unity LUT
strip (LDR), or a lookup of ACEScc values (HDR grading)."""

from ..addon.color import ACESCC_HALF_MAX, ACESCC_LINEAR_SPACE, ACESCC_OFFSET, ACESCC_SCALE, ACESCC_TOE
from .compositing import lookup, mix
from .spec import GroupSpec, Node, Socket, math_node


def _acescc_nodes():
    """Nodes and links of scene linear -> ACEScc and back (Academy S-2014-003, the constants in
    ``addon/color/__init__.py``), per channel on AP1 (ACEScg) values. Encoding: x = max(lin, 0), knee = max(x,
    2^-16 + x / 2) (the toe below 2^-15, x above), cc = (log2 knee + 9.72) / 17.52. Decoding: e = 2^(cc 17.52 -
    9.72), lin = min(e, 2 e - 2^-15, 65504)."""
    nodes = {
        "to_ap1": Node("CompositorNodeConvertColorSpace", label="Linear → ACEScg (AP1)", frame="log",
                       props={"from_color_space": "scene_linear", "to_color_space": ACESCC_LINEAR_SPACE}),
        "ap1_split": Node("ShaderNodeSeparateXYZ", label="r, g, b", frame="log"),
        "cc": Node("ShaderNodeCombineXYZ", label="ACEScc", frame="log"),
        "cc_split": Node("ShaderNodeSeparateXYZ", label="r, g, b", frame="unlog"),
        "ap1": Node("ShaderNodeCombineXYZ", label="AP1 linear", frame="unlog"),
        "from_ap1": Node("CompositorNodeConvertColorSpace", label="ACEScg (AP1) → linear", frame="unlog",
                         props={"from_color_space": ACESCC_LINEAR_SPACE, "to_color_space": "scene_linear"}),
    }
    # (cc_split's input, the contribution's result, is linked by the group)
    links = [("in:Image", "to_ap1:Image"), ("to_ap1:Image", "ap1_split:Vector"), ("ap1:Vector", "from_ap1:Image")]
    for a, c in zip("XYZ", "rgb"):
        nodes |= {
            f"positive_{c}": math_node("MAXIMUM", f"max({c}, 0)", "log", Value_001=0.0),
            f"toe_{c}": math_node("MULTIPLY_ADD", "2^-16 + x / 2", "log", Value_001=0.5, Value_002=ACESCC_TOE / 2),
            f"knee_{c}": math_node("MAXIMUM", "Toe below 2^-15", "log"),
            f"log_{c}": math_node("LOGARITHM", "log2", "log", Value_001=2.0),
            f"cc_{c}": math_node("MULTIPLY_ADD", "(log2 + 9.72) / 17.52", "log", Value_001=1.0 / ACESCC_SCALE,
                                 Value_002=ACESCC_OFFSET / ACESCC_SCALE),
            f"stops_{c}": math_node("MULTIPLY_ADD", "cc 17.52 - 9.72", "unlog", Value_001=ACESCC_SCALE,
                                    Value_002=-ACESCC_OFFSET),
            f"exp_{c}": math_node("POWER", "2^", "unlog", Value=2.0),
            f"toe_back_{c}": math_node("MULTIPLY_ADD", "2 e - 2^-15", "unlog", Value_001=2.0, Value_002=-ACESCC_TOE),
            f"lin_{c}": math_node("MINIMUM", "Toe below 2^-15", "unlog"),
            f"cap_{c}": math_node("MINIMUM", "At most 65504", "unlog", Value_001=ACESCC_HALF_MAX),
        }
        links += [
            (f"ap1_split:{a}", f"positive_{c}:Value"),
            (f"positive_{c}:Value", f"toe_{c}:Value"),
            (f"positive_{c}:Value", f"knee_{c}:Value"), (f"toe_{c}:Value", f"knee_{c}:Value#2"),
            (f"knee_{c}:Value", f"log_{c}:Value"),
            (f"log_{c}:Value", f"cc_{c}:Value"),
            (f"cc_{c}:Value", f"cc:{a}"),
            (f"cc_split:{a}", f"stops_{c}:Value"),
            (f"stops_{c}:Value", f"exp_{c}:Value#2"),
            (f"exp_{c}:Value", f"toe_back_{c}:Value"),
            (f"exp_{c}:Value", f"lin_{c}:Value"), (f"toe_back_{c}:Value", f"lin_{c}:Value#2"),
            (f"lin_{c}:Value", f"cap_{c}:Value"),
            (f"cap_{c}:Value", f"ap1:{a}"),
        ]
    return nodes, links


def color_lookup() -> GroupSpec:
    """URP's Color Lookup: a display-space lookup in a Unity LUT strip, trilinear, mixed by Contribution.

    Display values are the scene-linear image through the sRGB transfer function: the Standard view transform
    on an sRGB display, URP's LDR grading. For a strip of N blocks the display colour (r, g, b), clamped to
    [0, 1], reads texel centres u = (block × N + r (N - 1) + ½) / N², v = (g (N - 1) + ½) / N in the blue blocks
    either side of b (N - 1), each bilinearly, and mixes the two by the fraction. One clamped vector Map Range
    makes all three coordinates; values of N alone are worked out once, not per pixel. The upper block is always
    the lower one + 1: at b = 1 it lies past the strip, with weight exactly 0.

    A LUT file's per-channel part (its 1D LUTs, shapers, CDL slope/offset/power, gammas, logs: ``ocio.read_parts``)
    comes first, on the clamped display colour: each channel c raised to Shaper Power and read at u = (c^p (W - 1)
    + ½) / W in the W x 1 Shaper image, linearly; the 3D lookup then spans Domain Min to Domain Max (its lattice
    over what the 1D part gives, or [0, 1] for a 3D LUT's own texels). A strip or a look feeds the 2 x 1 identity
    shaper (0 and 1), which changes nothing.

    HDR at 1 (the recipe's Grading Mode HDR) grades ACEScc values instead of display values: the scene-linear
    image converted to AP1 (ACEScg) and encoded as ACEScc (``_acescc_nodes``) goes through the same lookup, which
    spans ACEScc [0, 1] (scene linear 0.0012 to 223); how far a colour lies beyond [0, 1] is added back to the
    graded value, so past the LUT's edges the grade goes on with the edge's offset (an identity LUT changes no
    value). Contribution lerps in ACEScc, and the result is decoded to linear for the view transform, which maps
    the highlights (AgX). Both ways are worked out and HDR picks one: a Mix at factor 0 or 1 gives one input
    exactly, so LDR's pixels are those of the group without the HDR nodes.
    """
    log_nodes, log_links = _acescc_nodes()
    return GroupSpec(
        name="URP Color Lookup",
        tree_type="CompositorNodeTree",
        version=4,
        description="Colour grading through a LUT strip (Unity's Color Lookup), in display space (expects the "
        "Standard view transform) or, with HDR, on ACEScc values (expects a view transform that maps highlights)",
        inputs=[
            Socket("Image", "COLOR", default=(0.0, 0.0, 0.0, 1.0), description="The image to grade"),
            Socket("Lookup Texture", "COLOR", default=(0.0, 0.0, 0.0, 1.0), hide_value=True,
                   description="The LUT strip (Image node, Non-Color): N blocks of N x N, blue per block, red "
                   "along x, green along y from the bottom"),
            Socket("LUT Size", "INT", default=32, min=2, max=256,
                   description="Blocks in the strip (its height): 32 or 16 for Unity strips"),
            Socket("Shaper", "COLOR", default=(0.0, 0.0, 0.0, 1.0), hide_value=True,
                   description="The LUT's 1D part (Image node, Non-Color): W x 1, texel i the red, green and blue "
                   "outputs at (i / (W - 1)) ^ (1 / Shaper Power)"),
            Socket("Shaper Size", "INT", default=2, min=2, max=65536, description="Texels in the Shaper (its width)"),
            Socket("Shaper Power", "FLOAT", default=1.0, min=0.01, max=1.0,
                   description="The Shaper's spacing: each channel is raised to it before the lookup (below 1: "
                   "more texels near black)"),
            Socket("Domain Min", "VECTOR", default=(0.0, 0.0, 0.0), min=-1e6, max=1e6,
                   description="What the strip's first texels stand for, per channel (after the Shaper)"),
            Socket("Domain Max", "VECTOR", default=(1.0, 1.0, 1.0), min=-1e6, max=1e6,
                   description="What the strip's last texels stand for, per channel (after the Shaper)"),
            Socket("Contribution", "FLOAT", default=0.743, min=0.0, max=1.0, subtype="FACTOR",
                   description="How much of the graded colour replaces the original (Unity: Contribution)"),
            Socket("HDR", "FLOAT", default=0.0, min=0.0, max=1.0, subtype="FACTOR",
                   description="0: the LUT grades display values (LDR); 1: it grades ACEScc values of the "
                   "scene-linear image, whose highlights keep their grade (HDR)"),
        ],
        outputs=[Socket("Image", "COLOR")],
        frames={"size": "From the LUT size (once)", "display": "To display values", "shaper": "1D part (Shaper)",
                "coords": "Strip coordinates",
                "lookup": "Trilinear lookup", "back": "Back to scene linear",
                "log": "Scene linear → ACEScc (HDR)", "unlog": "ACEScc → scene linear (HDR)"},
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
            **log_nodes,
            "encoded": mix("Display (LDR) or ACEScc (HDR)", "display"),
            "shaper_clamp": Node("ShaderNodeMapRange", label="Clamp to [0, 1]", frame="shaper",
                                 props={"data_type": "FLOAT_VECTOR", "clamp": True}),
            "shaper_split": Node("ShaderNodeSeparateXYZ", label="r, g, b", frame="shaper"),
            **{f"power_{c}": math_node("POWER", f"{c} ^ Shaper Power", "shaper") for c in "rgb"},
            "shaper_join": Node("ShaderNodeCombineXYZ", label="Spaced", frame="shaper"),
            "shaper_top": math_node("SUBTRACT", "W - ½", "shaper", Value_001=0.5),
            "shaper_min": math_node("DIVIDE", "½ / W", "shaper", Value=0.5),
            "shaper_max": math_node("DIVIDE", "(W - ½) / W", "shaper"),
            "shaper_coords": Node("ShaderNodeMapRange", label="To texel centres", frame="shaper",
                                  props={"data_type": "FLOAT_VECTOR", "clamp": True}),
            "shaper_u": Node("ShaderNodeSeparateXYZ", label="u of r, g, b", frame="shaper"),
            **{f"shaper_uv_{c}": Node("ShaderNodeCombineXYZ", label=f"UV of {c}", frame="shaper",
                                      inputs={"Y": 0.5, "Z": 1.0}) for c in "rgb"},
            **{f"shape_{c}": lookup(f"Shaper at {c}", "shaper") for c in "rgb"},
            **{f"shape_{c}_of": Node("CompositorNodeSeparateColor", label=f"Channel {c}", frame="shaper",
                                     hide_unused=True) for c in "rgb"},
            "shaped": Node("ShaderNodeCombineXYZ", label="Shaped colour", frame="shaper"),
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
            "beyond": mix("Beyond [0, 1] (HDR)", "lookup", blend="SUBTRACT", Factor_Float=1.0),
            "extended": mix("Past the edges: + beyond (HDR)", "lookup", blend="ADD"),
            "contribution": mix("Contribution", "lookup"),
            "to_linear": Node("CompositorNodeConvertColorSpace", label="sRGB display → linear", frame="back",
                              props={"from_color_space": "sRGB", "to_color_space": "scene_linear"}),
            "decoded": mix("Linear from display (LDR) or ACEScc (HDR)", "back"),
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
            *log_links,
            ("in:HDR", "encoded:Factor_Float"),
            ("to_display:Image", "encoded:A_Color"),
            ("cc:Vector", "encoded:B_Color"),
            ("encoded:Result_Color", "shaper_clamp:Vector"),
            ("shaper_clamp:Vector", "shaper_split:Vector"),
            *((f"shaper_split:{a}", f"power_{c}:Value") for a, c in zip("XYZ", "rgb")),
            *(("in:Shaper Power", f"power_{c}:Value#2") for c in "rgb"),
            *((f"power_{c}:Value", f"shaper_join:{a}") for a, c in zip("XYZ", "rgb")),
            ("in:Shaper Size", "shaper_top:Value"),
            ("in:Shaper Size", "shaper_min:Value#2"),
            ("shaper_top:Value", "shaper_max:Value"),
            ("in:Shaper Size", "shaper_max:Value#2"),
            ("shaper_join:Vector", "shaper_coords:Vector"),
            ("shaper_min:Value", "shaper_coords:To_Min_FLOAT3"),
            ("shaper_max:Value", "shaper_coords:To_Max_FLOAT3"),
            ("shaper_coords:Vector", "shaper_u:Vector"),
            *((f"shaper_u:{a}", f"shaper_uv_{c}:X") for a, c in zip("XYZ", "rgb")),
            *(("in:Shaper", f"shape_{c}:Image") for c in "rgb"),
            *((f"shaper_uv_{c}:Vector", f"shape_{c}:UV") for c in "rgb"),
            *((f"shape_{c}:Image", f"shape_{c}_of:Image") for c in "rgb"),
            ("shape_r_of:Red", "shaped:X"),
            ("shape_g_of:Green", "shaped:Y"),
            ("shape_b_of:Blue", "shaped:Z"),
            ("shaped:Vector", "coords:Vector"),
            ("in:Domain Min", "coords:From_Min_FLOAT3"),
            ("in:Domain Max", "coords:From_Max_FLOAT3"),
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
            ("encoded:Result_Color", "beyond:A_Color"),
            ("shaper_clamp:Vector", "beyond:B_Color"),
            ("in:HDR", "extended:Factor_Float"),
            ("trilinear:Result_Color", "extended:A_Color"),
            ("beyond:Result_Color", "extended:B_Color"),
            ("in:Contribution", "contribution:Factor_Float"),
            ("encoded:Result_Color", "contribution:A_Color"),
            ("extended:Result_Color", "contribution:B_Color"),
            ("contribution:Result_Color", "to_linear:Image"),
            ("contribution:Result_Color", "cc_split:Vector"),
            ("in:HDR", "decoded:Factor_Float"),
            ("to_linear:Image", "decoded:A_Color"),
            ("from_ap1:Image", "decoded:B_Color"),
            ("decoded:Result_Color", "alpha:Image"),
            ("in:Image", "alpha_of:Image"),
            ("alpha_of:Alpha", "alpha:Alpha"),
            ("alpha:Image", "out:Image"),
        ],
    )
