"""Compositor groups of the stencil recipe: the render without the see-through objects shown where the mask is (the
lens), and chosen objects drawn in a flat colour where other geometry hides them (the silhouette)."""

from .compositing import mix
from .spec import GroupSpec, Node, Socket, math_node

# The widest outline the silhouette draws, in pixels.
OUTLINE_MAX = 64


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
            "mix": mix("Show without see-through"),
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


def silhouette() -> GroupSpec:
    """The e-book's motivation for stencils (TUNIC's character drawn as a silhouette where props hide him) as a
    mix: hidden = the chosen objects' full coverage (rendered alone) minus their coverage where seen (rendered with
    everything), drawn in a flat colour. The outline is the silhouette's own edge: the full coverage minus itself
    eroded by Outline pixels, as a share of the coverage (1 across the ring, anti-aliased edge pixels included)."""
    return GroupSpec(
        name="URP Silhouette",
        tree_type="CompositorNodeTree",
        version=1,
        description="Draw the chosen objects in a flat colour, with an outline, where other geometry hides them",
        inputs=[
            Socket("Image", "COLOR", default=(0.0, 0.0, 0.0, 1.0), description="The full render"),
            Socket("Full", "FLOAT", default=0.0, min=0.0, max=1.0, subtype="FACTOR", hide_value=True,
                   description="Coverage of the chosen objects rendered alone (all of them, hidden or not)"),
            Socket("Seen", "FLOAT", default=0.0, min=0.0, max=1.0, subtype="FACTOR", hide_value=True,
                   description="Coverage of the chosen objects where they are seen (rendered with everything)"),
            Socket("Color", "COLOR", default=(0.0, 0.0, 0.0, 1.0), description="The silhouette's flat colour"),
            Socket("Outline", "INT", default=0, min=0, max=OUTLINE_MAX,
                   description="Width of the silhouette's outline in pixels, inside its edge (0: none)"),
            Socket("Outline Color", "COLOR", default=(1.0, 1.0, 1.0, 1.0), description="The outline's colour"),
        ],
        outputs=[Socket("Image", "COLOR")],
        nodes={
            "hidden": math_node("SUBTRACT", "Hidden: full - seen", "", True),
            "size": math_node("MULTIPLY", "Erode: -Outline", "", Value_001=-1.0),
            "erode": Node("CompositorNodeDilateErode", label="Full, eroded by Outline"),
            "ring": math_node("SUBTRACT", "Edge ring", "", True),
            "share": math_node("DIVIDE", "Ring share of the coverage", "", True),
            "fill": mix("Flat colour, outline on the ring"),
            "mix": mix("Silhouette where hidden"),
        },
        links=[
            ("in:Full", "hidden:Value"),
            ("in:Seen", "hidden:Value#2"),
            ("in:Outline", "size:Value"),
            ("in:Full", "erode:Mask"),
            ("size:Value", "erode:Size"),
            ("in:Full", "ring:Value"),
            ("erode:Mask", "ring:Value#2"),
            ("ring:Value", "share:Value"),
            ("in:Full", "share:Value#2"),
            ("share:Value", "fill:Factor_Float"),
            ("in:Color", "fill:A_Color"),
            ("in:Outline Color", "fill:B_Color"),
            ("hidden:Value", "mix:Factor_Float"),
            ("in:Image", "mix:A_Color"),
            ("fill:Result_Color", "mix:B_Color"),
            ("mix:Result_Color", "out:Image"),
        ],
    )
