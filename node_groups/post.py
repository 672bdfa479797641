"""Compositor groups of the post-processing chapters: Color Lookup (LUT), Sobel outline, ambient occlusion and
the stencil mask. Each works as a group node in any compositor tree, not only the one the recipes manage."""

from .spec import GroupSpec, Node, Socket, math_node


def _mix(label="", frame="", blend="MIX", **inputs):
    return Node("ShaderNodeMix", label=label, frame=frame, props={"data_type": "RGBA", "blend_type": blend},
                inputs=inputs)


def _lookup(label, frame):
    # Bilinear inside a blue slice; the pixel-centre UVs keep each sample inside its block. Where Map UV has no
    # bilinear filter (4.5), the same interpolation is made of four nearest texels.
    return Node("CompositorNodeMapUV", label=label, frame=frame,
                inputs={"Interpolation": "Bilinear", "Extension X": "Extend", "Extension Y": "Extend"},
                requires="map_uv_bilinear",
                otherwise=Node("CompositorNodeGroup", label=label, frame=frame, group=bilinear_sample))


def bilinear_sample() -> GroupSpec:
    """Map UV with bilinear filtering, from four nearest texels: for x = u W - ½, the texels floor(x) and
    floor(x) + 1 read at their centres and mixed by frac(x), and the same along v. Edge texels extend outwards,
    as Map UV's Extend does. Built where Map UV has no Bilinear (Blender 4.5); the same sockets as Map UV."""
    nodes = {
        "info": Node("CompositorNodeImageInfo", frame="texels", hide_unused=True),
        "size": Node("ShaderNodeSeparateXYZ", label="Width, height", frame="texels"),
        "uv": Node("ShaderNodeSeparateXYZ", label="u, v", frame="texels"),
        "mix_u0": _mix("Along u, lower row", "mix"),
        "mix_u1": _mix("Along u, upper row", "mix"),
        "mix_v": _mix("Along v", "mix"),
    }
    links = [("in:Image", "info:Image"), ("info:Resolution", "size:Vector"), ("in:UV", "uv:Vector")]
    for axis, size in (("X", "size:X"), ("Y", "size:Y")):
        a = axis.lower()
        nodes |= {
            f"{a}": math_node("MULTIPLY_ADD", f"{a} = {'u' if a == 'x' else 'v'} size - ½", "texels",
                              Value_002=-0.5),
            f"{a}_last": math_node("SUBTRACT", "Last texel", "texels", Value_001=1.0),
            f"{a}_inside": math_node("MINIMUM", "Extend: at most the last", "texels"),
            f"{a}_clamped": math_node("MAXIMUM", "Extend: at least the first", "texels", Value_001=0.0),
            f"{a}0": math_node("FLOOR", "Lower texel", "texels"),
            f"{a}_frac": math_node("SUBTRACT", "Between texels", "texels"),
            f"{a}1": math_node("ADD", "Upper texel", "texels", Value_001=1.0),
            f"{a}1_inside": math_node("MINIMUM", "Extend: at most the last", "texels"),
            f"{a}0_uv": math_node("ADD", "Centre", "texels", Value_001=0.5),
            f"{a}1_uv": math_node("ADD", "Centre", "texels", Value_001=0.5),
            f"{a}0_n": math_node("DIVIDE", "Normalised", "texels"),
            f"{a}1_n": math_node("DIVIDE", "Normalised", "texels"),
        }
        links += [
            (f"uv:{axis}", f"{a}:Value"), (size, f"{a}:Value#2"),
            (size, f"{a}_last:Value"),
            (f"{a}:Value", f"{a}_inside:Value"), (f"{a}_last:Value", f"{a}_inside:Value#2"),
            (f"{a}_inside:Value", f"{a}_clamped:Value"),
            (f"{a}_clamped:Value", f"{a}0:Value"),
            (f"{a}_clamped:Value", f"{a}_frac:Value"), (f"{a}0:Value", f"{a}_frac:Value#2"),
            (f"{a}0:Value", f"{a}1:Value"),
            (f"{a}1:Value", f"{a}1_inside:Value"), (f"{a}_last:Value", f"{a}1_inside:Value#2"),
            (f"{a}0:Value", f"{a}0_uv:Value"), (f"{a}1_inside:Value", f"{a}1_uv:Value"),
            (f"{a}0_uv:Value", f"{a}0_n:Value"), (size, f"{a}0_n:Value#2"),
            (f"{a}1_uv:Value", f"{a}1_n:Value"), (size, f"{a}1_n:Value#2"),
        ]
    for i in (0, 1):
        for j in (0, 1):
            nodes[f"uv{i}{j}"] = Node("ShaderNodeCombineXYZ", label=f"Texel ({i}, {j})", frame="taps",
                                      inputs={"Z": 1.0})
            nodes[f"tap{i}{j}"] = Node("CompositorNodeMapUV", label=f"Texel ({i}, {j})", frame="taps",
                                       inputs={"Interpolation": "Nearest"})
            links += [(f"x{i}_n:Value", f"uv{i}{j}:X"), (f"y{j}_n:Value", f"uv{i}{j}:Y"),
                      ("in:Image", f"tap{i}{j}:Image"), (f"uv{i}{j}:Vector", f"tap{i}{j}:UV")]
    links += [
        ("x_frac:Value", "mix_u0:Factor_Float"), ("tap00:Image", "mix_u0:A_Color"), ("tap10:Image", "mix_u0:B_Color"),
        ("x_frac:Value", "mix_u1:Factor_Float"), ("tap01:Image", "mix_u1:A_Color"), ("tap11:Image", "mix_u1:B_Color"),
        ("y_frac:Value", "mix_v:Factor_Float"), ("mix_u0:Result_Color", "mix_v:A_Color"),
        ("mix_u1:Result_Color", "mix_v:B_Color"), ("mix_v:Result_Color", "out:Image"),
    ]
    return GroupSpec(
        name="URP Bilinear Sample",
        tree_type="CompositorNodeTree",
        version=1,
        description="Map UV with bilinear filtering made of four nearest texels (for Blender versions whose Map UV "
        "has no Bilinear)",
        inputs=[Socket("Image", "COLOR", default=(0.0, 0.0, 0.0, 1.0), description="The image to sample"),
                Socket("UV", "VECTOR", default=(0.0, 0.0, 1.0), description="Where to sample it, 0..1")],
        outputs=[Socket("Image", "COLOR")],
        frames={"texels": "The two texels along u and v", "taps": "Four nearest texels", "mix": "Bilinear mix"},
        nodes=nodes,
        links=links,
    )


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
            "sample0": _lookup("Lower blue block", "lookup"),
            "sample1": _lookup("Upper blue block", "lookup"),
            "trilinear": _mix("Mix blocks", "lookup"),
            "contribution": _mix("Contribution", "lookup"),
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


_NEIGHBOURS = {"right": (1, 0), "left": (-1, 0), "up": (0, 1), "down": (0, -1)}


def sobel_outline() -> GroupSpec:
    """The chapter's edge detector, after its graph step by step.

    Offset = Thickness / image size; the normal pass and the colour are each read at ±offset to the right, left,
    up and down; |right - left| + |up - down| is stepped at the threshold (1 where it reaches it); the two steps
    are added and saturated, and the result lerps the image (Overlay on) or black (off) to Outline Color.
    """
    nodes = {
        "coords": Node("CompositorNodeImageCoordinates", frame="offsets", hide_unused=True),
        "info": Node("CompositorNodeImageInfo", frame="offsets", hide_unused=True),
        "size": Node("ShaderNodeSeparateXYZ", label="Width, height", frame="offsets"),
        "dx": math_node("DIVIDE", "Thickness / width", "offsets"),
        "dy": math_node("DIVIDE", "Thickness / height", "offsets"),
        "-dx": math_node("MULTIPLY", "-dx", "offsets", Value_001=-1.0),
        "-dy": math_node("MULTIPLY", "-dy", "offsets", Value_001=-1.0),
        "lines": math_node("ADD", "Saturate", "combine", True),
        "base": _mix("Overlay: image, else black", "combine", A_Color=(0.0, 0.0, 0.0, 1.0)),
        "outline": _mix("Lerp to Outline Color", "combine"),
    }
    links = [
        ("in:Image", "coords:Image"),
        ("in:Image", "info:Image"),
        ("info:Resolution", "size:Vector"),
        ("in:Thickness", "dx:Value"),
        ("size:X", "dx:Value#2"),
        ("in:Thickness", "dy:Value"),
        ("size:Y", "dy:Value#2"),
        ("dx:Value", "-dx:Value"),
        ("dy:Value", "-dy:Value"),
    ]
    for side, (sx, sy) in _NEIGHBOURS.items():
        nodes[f"offset_{side}"] = Node("ShaderNodeCombineXYZ", label=f"Offset {side}", frame="offsets",
                                       inputs={"X": 0.0, "Y": 0.0, "Z": 1.0})
        nodes[f"uv_{side}"] = Node("ShaderNodeVectorMath", label=f"UV {side}", frame="offsets",
                                   props={"operation": "ADD"})
        links += [("coords:Normalized", f"uv_{side}:Vector"), (f"offset_{side}:Vector", f"uv_{side}:Vector#2")]
        if sx:
            links.append(("dx:Value" if sx > 0 else "-dx:Value", f"offset_{side}:X"))
        else:
            links.append(("dy:Value" if sy > 0 else "-dy:Value", f"offset_{side}:Y"))
    for buffer, source, threshold in (("normal", "in:Normal", "in:Normal Threshold"),
                                      ("color", "in:Image", "in:Color Threshold")):
        frame = f"{buffer}_edges"
        for side in _NEIGHBOURS:
            nodes[f"{buffer}_{side}"] = _lookup(f"{buffer.title()} {side}", frame)
            links += [(source, f"{buffer}_{side}:Image"), (f"uv_{side}:Vector", f"{buffer}_{side}:UV")]
        for axis, (a, b) in (("x", ("right", "left")), ("y", ("up", "down"))):
            nodes[f"{buffer}_d{axis}"] = Node("ShaderNodeVectorMath", label=f"{a.title()} - {b}", frame=frame,
                                              props={"operation": "SUBTRACT"})
            nodes[f"{buffer}_len{axis}"] = Node("ShaderNodeVectorMath", label="Length", frame=frame,
                                                props={"operation": "LENGTH"})
            links += [(f"{buffer}_{a}:Image", f"{buffer}_d{axis}:Vector"),
                      (f"{buffer}_{b}:Image", f"{buffer}_d{axis}:Vector#2"),
                      (f"{buffer}_d{axis}:Vector", f"{buffer}_len{axis}:Vector")]
        nodes[f"{buffer}_sum"] = math_node("ADD", "Total difference", frame)
        nodes[f"{buffer}_below"] = math_node("LESS_THAN", "Below threshold", frame)
        nodes[f"{buffer}_step"] = math_node("SUBTRACT", "Step", frame, Value=1.0)
        links += [(f"{buffer}_lenx:Value", f"{buffer}_sum:Value"), (f"{buffer}_leny:Value", f"{buffer}_sum:Value#2"),
                  (f"{buffer}_sum:Value", f"{buffer}_below:Value"), (threshold, f"{buffer}_below:Value#2"),
                  (f"{buffer}_below:Value", f"{buffer}_step:Value#2")]
    links += [
        ("normal_step:Value", "lines:Value"),
        ("color_step:Value", "lines:Value#2"),
        ("in:Overlay", "base:Factor_Float"),
        ("in:Image", "base:B_Color"),
        ("lines:Value", "outline:Factor_Float"),
        ("base:Result_Color", "outline:A_Color"),
        ("in:Outline Color", "outline:B_Color"),
        ("outline:Result_Color", "out:Image"),
        ("lines:Value", "out:Lines"),
    ]
    return GroupSpec(
        name="URP Sobel Outline",
        tree_type="CompositorNodeTree",
        version=1,
        description="Outlines where the normal pass or the colour changes across a pixel's neighbours (Unity: "
        "the Outline full-screen Shader Graph)",
        inputs=[
            Socket("Image", "COLOR", default=(0.0, 0.0, 0.0, 1.0), description="The image to outline"),
            Socket("Normal", "VECTOR", default=(0.0, 0.0, 0.0), hide_value=True,
                   description="World-space normals: the render's Normal pass"),
            Socket("Thickness", "FLOAT", default=1.0, min=0.0, max=16.0,
                   description="Distance in pixels to the neighbours compared (Unity: Outline Thickness)"),
            Socket("Normal Threshold", "FLOAT", default=0.64, min=0.0, max=4.0,
                   description="Summed normal difference that makes an edge"),
            Socket("Color Threshold", "FLOAT", default=3.26, min=0.0, max=4.0,
                   description="Summed colour difference that makes an edge"),
            Socket("Outline Color", "COLOR", default=(0.0, 0.0, 0.0, 1.0), description="Colour of the lines"),
            Socket("Overlay", "BOOL", default=True,
                   description="On: lines over the image. Off: the outline colour on lines, black elsewhere"),
        ],
        outputs=[Socket("Image", "COLOR"), Socket("Lines", "FLOAT", description="1 on lines, 0 elsewhere")],
        frames={"offsets": "Neighbour offsets (Thickness / image size)", "normal_edges": "Edges in the normals",
                "color_edges": "Edges in the colour", "combine": "Add, saturate, lerp"},
        nodes=nodes,
        links=links,
    )


AO_PASSES = {  # group input -> Render Layers output (the same names in EEVEE and Cycles)
    "Occlusion": "Ambient Occlusion",
    "Depth": "Depth",
    "Normal": "Normal",
    "Diffuse Direct": "Diffuse Direct",
    "Diffuse Color": "Diffuse Color",
    "Glossy Direct": "Glossy Direct",
    "Glossy Color": "Glossy Color",
    "Emission": "Emission",
}


def _pass(name, kind="COLOR", description=""):
    default = {"COLOR": (0.0, 0.0, 0.0, 1.0), "VECTOR": (0.0, 0.0, 0.0), "FLOAT": 0.0}[kind]
    return Socket(name, kind, default=default, hide_value=True, description=description or f"The {name} pass")


def ambient_occlusion() -> GroupSpec:
    """URP's SSAO applied in the lighting, rebuilt from the render passes.

    occlusion = saturate((1 - AO pass) × Intensity), blurred with the depth and normals as the guide (half
    resolution when downsampled), × saturate(1 - depth / Falloff Distance) after the blur, so that nothing beyond
    the falloff distance darkens. As URP does in its lit pass, indirect
    light is multiplied by 1 - occlusion and direct light by 1 - Direct Lighting Strength × occlusion; emission
    is left alone. Direct light = Diffuse Direct × Diffuse Color + Glossy Direct × Glossy Color; the rest of the
    image counts as indirect.
    """
    return GroupSpec(
        name="URP Ambient Occlusion",
        tree_type="CompositorNodeTree",
        version=1,
        description="Screen-space ambient occlusion as URP's renderer feature applies it: Intensity, Falloff "
        "Distance, Direct Lighting Strength, a depth-guided blur, optional half resolution",
        inputs=[
            Socket("Image", "COLOR", default=(0.0, 0.0, 0.0, 1.0), description="The rendered image"),
            _pass("Occlusion", "FLOAT", "The Ambient Occlusion pass (1 = open, 0 = fully occluded)"),
            _pass("Depth", "FLOAT"),
            _pass("Normal", "VECTOR"),
            _pass("Diffuse Direct"),
            _pass("Diffuse Color"),
            _pass("Glossy Direct"),
            _pass("Glossy Color"),
            _pass("Emission"),
            Socket("Intensity", "FLOAT", default=4.02, min=0.0, max=10.0,
                   description="Strength of the darkening (Unity: Intensity)"),
            Socket("Falloff Distance", "FLOAT", default=100.02, min=0.0, max=10000.0, subtype="DISTANCE",
                   description="Distance from the camera beyond which nothing is occluded (Unity: Falloff Distance)"),
            Socket("Direct Lighting Strength", "FLOAT", default=0.901, min=0.0, max=1.0, subtype="FACTOR",
                   description="How much of the occlusion also darkens direct light (Unity: Direct Lighting "
                   "Strength)"),
            Socket("Blur Size", "INT", default=4, min=0, max=16,
                   description="Radius in pixels of the depth-guided blur of the occlusion"),
            Socket("Downsample", "BOOL", default=False,
                   description="Compute the blurred occlusion at half resolution (Unity: Downsample)"),
        ],
        outputs=[Socket("Image", "COLOR"), Socket("Occlusion", "FLOAT", description="The occlusion applied, 0..1")],
        frames={"amount": "Occlusion × Intensity, falloff", "blur": "Depth-guided blur (half resolution if asked) × falloff",
                "light": "Indirect × (1 - occlusion), direct × (1 - strength × occlusion)"},
        nodes={
            "open": math_node("SUBTRACT", "1 - AO pass", "amount", Value=1.0),
            "by_depth": math_node("DIVIDE", "Depth / Falloff", "amount"),
            "falloff": math_node("SUBTRACT", "Falloff", "amount", True, Value=1.0),
            "intense": math_node("MULTIPLY", "× Intensity", "amount"),
            "amount": math_node("MULTIPLY", "Saturate", "amount", True, Value_001=1.0),
            "log_depth": math_node("LOGARITHM", "ln depth", "blur", Value_001=2.718281828459045),
            "guide_depth": math_node("MULTIPLY", "Depth guide", "blur", Value_001=4.0),
            "normal_xyz": Node("ShaderNodeSeparateXYZ", frame="blur"),
            "guide": Node("CompositorNodeCombineColor", label="Guide: depth, normal", frame="blur",
                          inputs={"Alpha": 1.0}),
            "half": math_node("MULTIPLY_ADD", "Scale: 1 or ½", "blur", Value_001=-0.5, Value_002=1.0),
            "back": math_node("DIVIDE", "Scale back", "blur", Value=1.0),
            "shrink": Node("CompositorNodeScale", label="Downsample", frame="blur", inputs={"Type": "Relative"}),
            "shrink_guide": Node("CompositorNodeScale", label="Downsample guide", frame="blur",
                                 inputs={"Type": "Relative"}),
            "blur": Node("CompositorNodeBilateralblur", label="Depth-guided blur", frame="blur",
                         inputs={"Threshold": 0.1}),
            "grow": Node("CompositorNodeScale", label="Back to full size", frame="blur", inputs={"Type": "Relative"}),
            "blurred": Node("ShaderNodeSeparateXYZ", label="Blurred", frame="blur"),
            "occlusion": math_node("MULTIPLY", "× falloff", "blur", True),
            "indirect_factor": math_node("SUBTRACT", "1 - occlusion", "light", Value=1.0),
            "direct_amount": math_node("MULTIPLY", "Strength × occlusion", "light"),
            "direct_factor": math_node("SUBTRACT", "1 - strength × occlusion", "light", Value=1.0),
            "diffuse": _mix("Diffuse direct × colour", "light", "MULTIPLY", Factor_Float=1.0),
            "glossy": _mix("Glossy direct × colour", "light", "MULTIPLY", Factor_Float=1.0),
            "direct": _mix("Direct light", "light", "ADD", Factor_Float=1.0),
            "lit": _mix("Direct + emission", "light", "ADD", Factor_Float=1.0),
            "indirect": _mix("Image - direct - emission", "light", "SUBTRACT", Factor_Float=1.0),
            "indirect_ao": _mix("Indirect × factor", "light", "MULTIPLY", Factor_Float=1.0),
            "direct_ao": _mix("Direct × factor", "light", "MULTIPLY", Factor_Float=1.0),
            "sum": _mix("Indirect + direct", "light", "ADD", Factor_Float=1.0),
            "with_emission": _mix("+ emission", "light", "ADD", Factor_Float=1.0),
            "split": Node("CompositorNodeSeparateColor", frame="light"),
            "alpha": Node("CompositorNodeSetAlpha", label="Keep alpha", frame="light", inputs={"Type": "Replace Alpha"}),
        },
        links=[
            ("in:Occlusion", "open:Value#2"),
            ("in:Depth", "by_depth:Value"),
            ("in:Falloff Distance", "by_depth:Value#2"),
            ("by_depth:Value", "falloff:Value#2"),
            ("open:Value", "intense:Value"),
            ("in:Intensity", "intense:Value#2"),
            ("intense:Value", "amount:Value"),
            ("in:Depth", "log_depth:Value"),
            ("log_depth:Value", "guide_depth:Value"),
            ("in:Normal", "normal_xyz:Vector"),
            ("guide_depth:Value", "guide:Red"),
            ("normal_xyz:X", "guide:Green"),
            ("normal_xyz:Z", "guide:Blue"),
            ("in:Downsample", "half:Value"),
            ("half:Value", "back:Value#2"),
            ("amount:Value", "shrink:Image"),
            ("half:Value", "shrink:X"),
            ("half:Value", "shrink:Y"),
            ("guide:Image", "shrink_guide:Image"),
            ("half:Value", "shrink_guide:X"),
            ("half:Value", "shrink_guide:Y"),
            ("shrink:Image", "blur:Image"),
            ("shrink_guide:Image", "blur:Determinator"),
            ("in:Blur Size", "blur:Size"),
            ("blur:Image", "grow:Image"),
            ("back:Value", "grow:X"),
            ("back:Value", "grow:Y"),
            ("grow:Image", "blurred:Vector"),
            ("blurred:X", "occlusion:Value"),
            ("falloff:Value", "occlusion:Value#2"),
            ("occlusion:Value", "indirect_factor:Value#2"),
            ("in:Direct Lighting Strength", "direct_amount:Value"),
            ("occlusion:Value", "direct_amount:Value#2"),
            ("direct_amount:Value", "direct_factor:Value#2"),
            ("in:Diffuse Direct", "diffuse:A_Color"),
            ("in:Diffuse Color", "diffuse:B_Color"),
            ("in:Glossy Direct", "glossy:A_Color"),
            ("in:Glossy Color", "glossy:B_Color"),
            ("diffuse:Result_Color", "direct:A_Color"),
            ("glossy:Result_Color", "direct:B_Color"),
            ("direct:Result_Color", "lit:A_Color"),
            ("in:Emission", "lit:B_Color"),
            ("in:Image", "indirect:A_Color"),
            ("lit:Result_Color", "indirect:B_Color"),
            ("indirect:Result_Color", "indirect_ao:A_Color"),
            ("indirect_factor:Value", "indirect_ao:B_Color"),
            ("direct:Result_Color", "direct_ao:A_Color"),
            ("direct_factor:Value", "direct_ao:B_Color"),
            ("indirect_ao:Result_Color", "sum:A_Color"),
            ("direct_ao:Result_Color", "sum:B_Color"),
            ("sum:Result_Color", "with_emission:A_Color"),
            ("in:Emission", "with_emission:B_Color"),
            ("in:Image", "split:Image"),
            ("with_emission:Result_Color", "alpha:Image"),
            ("split:Alpha", "alpha:Alpha"),
            ("alpha:Image", "out:Image"),
            ("occlusion:Value", "out:Occlusion"),
        ],
    )


def stencil() -> GroupSpec:
    """The two Render Objects passes of the chapter as a mix: where the mask covers the image (Compare Not
    Equal) the render without the see-through objects shows; Equal keeps them only inside the mask."""
    return GroupSpec(
        name="URP Stencil",
        tree_type="CompositorNodeTree",
        version=1,
        description="Show the render without the see-through objects where the mask is (Unity: Render Objects "
        "with a stencil reference, Compare Not Equal or Equal)",
        inputs=[
            Socket("Image", "COLOR", default=(0.0, 0.0, 0.0, 1.0), description="The full render"),
            Socket("Without See-Through", "COLOR", default=(0.0, 0.0, 0.0, 1.0), hide_value=True,
                   description="The render of the view layer without the see-through objects"),
            Socket("Mask", "FLOAT", default=0.0, min=0.0, max=1.0, subtype="FACTOR", hide_value=True,
                   description="Coverage of the mask object (the lens): Unity's stencil value 1"),
            Socket("Equal", "BOOL", default=False,
                   description="Compare Equal: the see-through objects show only inside the mask. Off: Not "
                   "Equal, they are hidden inside it"),
        ],
        outputs=[Socket("Image", "COLOR")],
        nodes={
            "compare": math_node("SUBTRACT", "Equal - mask"),
            "factor": math_node("ABSOLUTE", "Where the see-through is hidden"),
            "mix": _mix("Show without see-through"),
        },
        links=[
            ("in:Equal", "compare:Value"),
            ("in:Mask", "compare:Value#2"),
            ("compare:Value", "factor:Value"),
            ("factor:Value", "mix:Factor_Float"),
            ("in:Image", "mix:A_Color"),
            ("in:Without See-Through", "mix:B_Color"),
            ("mix:Result_Color", "out:Image"),
        ],
    )
