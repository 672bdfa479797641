"""Compositor group of the Sobel outline recipe: outlines where the normal pass or the colour changes across a
pixel's neighbours."""

from .compositing import lookup, mix
from .spec import GroupSpec, Node, Socket, math_node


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
        "base": mix("Overlay: image, else black", "combine", A_Color=(0.0, 0.0, 0.0, 1.0)),
        "outline": mix("Lerp to Outline Color", "combine"),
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
            nodes[f"{buffer}_{side}"] = lookup(f"{buffer.title()} {side}", frame)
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
