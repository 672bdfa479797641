"""What the post-processing recipes' compositor groups share: the colour Mix node, and a bilinear Map UV lookup (on
Blender 4.5, whose Map UV has no bilinear filter, the URP Bilinear Sample group built here)."""

from .spec import GroupSpec, Node, Socket, math_node


def mix(label="", frame="", blend="MIX", **inputs):
    return Node("ShaderNodeMix", label=label, frame=frame, props={"data_type": "RGBA", "blend_type": blend},
                inputs=inputs)


def lookup(label, frame):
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
        "mix_u0": mix("Along u, lower row", "mix"),
        "mix_u1": mix("Along u, upper row", "mix"),
        "mix_v": mix("Along v", "mix"),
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
