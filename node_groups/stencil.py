"""Compositor group of the stencil recipe: the render without the see-through objects shown where the mask is."""

from .compositing import mix
from .spec import GroupSpec, Socket, math_node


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
