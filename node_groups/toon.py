"""Node groups of the "Toon and outline shading" chapter: simple toon, toon ramp, inverted-hull outline."""

from .spec import GroupSpec, Node, Socket

LUMA = (0.2126, 0.7152, 0.0722)
HALF_PI = 1.5707963267948966


def toon_simple() -> GroupSpec:
    """Lambert term from the main light, remapped [-1, 1] -> [1, 0] and rounded to Shades steps (e-book graph)."""
    return GroupSpec(
        name="URP Toon Simple",
        tree_type="ShaderNodeTree",
        version=1,
        description="Simple toon: N·L of the main light remapped to 0..1 and rounded to Shades steps, "
        "times the base colour. Unlit, so it looks the same in EEVEE and Cycles",
        inputs=[
            Socket("Base Color", "COLOR", default=(1.0, 1.0, 1.0, 1.0), description="Colour or texture to shade"),
            Socket("Shades", "INT", default=3, min=1, max=32, description="Number of lit steps between black and full"),
            Socket(
                "Light Direction",
                "VECTOR",
                default=(0.0, 0.0, -1.0),
                subtype="DIRECTION",
                description="World-space direction the main light travels (Unity's Main Light Direction); "
                "driven by the sun the recipe was applied with",
            ),
        ],
        outputs=[Socket("Shader", "SHADER"), Socket("Level", "FLOAT", description="The stepped light level")],
        frames={"lambert": "Lambert term", "steps": "Quantise to Shades steps", "color": "Colour"},
        nodes={
            "geometry": Node("ShaderNodeNewGeometry", frame="lambert", hide_unused=True),
            "n_dot_l": Node("ShaderNodeVectorMath", label="N · L", frame="lambert", props={"operation": "DOT_PRODUCT"}),
            "remap": Node(
                "ShaderNodeMapRange",
                label="Remap [-1, 1] → [1, 0]",
                frame="lambert",
                props={"clamp": True},
                inputs={"From Min": -1.0, "From Max": 1.0, "To Min": 1.0, "To Max": 0.0},
            ),
            "times_shades": Node("ShaderNodeMath", label="× Shades", frame="steps", props={"operation": "MULTIPLY"}),
            "round": Node("ShaderNodeMath", label="Round", frame="steps", props={"operation": "ROUND"}),
            "level": Node("ShaderNodeMath", label="÷ Shades", frame="steps", props={"operation": "DIVIDE"}),
            "tint": Node("ShaderNodeVectorMath", label="Base × Level", frame="color", props={"operation": "SCALE"}),
            "emission": Node("ShaderNodeEmission", frame="color", inputs={"Strength": 1.0}),
            # Unlit like Unity's graph: seen by the camera and in reflections, but it lights nothing else.
            "light_path": Node("ShaderNodeLightPath", frame="color", hide_unused=True),
            "no_bounce": Node("ShaderNodeMixShader", label="Black to diffuse rays", frame="color"),
        },
        links=[
            ("geometry:Normal", "n_dot_l:Vector"),
            ("in:Light Direction", "n_dot_l:Vector#2"),
            ("n_dot_l:Value", "remap:Value"),
            ("remap:Result", "times_shades:Value"),
            ("in:Shades", "times_shades:Value#2"),
            ("times_shades:Value", "round:Value"),
            ("round:Value", "level:Value"),
            ("in:Shades", "level:Value#2"),
            ("in:Base Color", "tint:Vector"),
            ("level:Value", "tint:Scale"),
            ("tint:Vector", "emission:Color"),
            ("emission:Emission", "no_bounce:Shader"),
            ("light_path:Is Diffuse Ray", "no_bounce:Fac"),
            ("no_bounce:Shader", "out:Shader"),
            ("level:Value", "out:Level"),
        ],
    )


RAMP_INPUTS = [
    Socket(
        "Shadow Value",
        "FLOAT",
        default=0.094,
        min=0.0,
        max=1.0,
        subtype="FACTOR",
        description="Ramp value below Mid Threshold (and in shadow)",
    ),
    Socket(
        "Mid Threshold",
        "FLOAT",
        default=0.118,
        min=0.0,
        max=1.0,
        subtype="FACTOR",
        description="Light level where the middle band starts",
    ),
    Socket(
        "Mid Value",
        "FLOAT",
        default=0.604,
        min=0.0,
        max=1.0,
        subtype="FACTOR",
        description="Ramp value of the middle band",
    ),
    Socket(
        "Lit Threshold",
        "FLOAT",
        default=0.656,
        min=0.0,
        max=1.0,
        subtype="FACTOR",
        description="Light level where the lit band starts",
    ),
    Socket(
        "Lit Value", "FLOAT", default=1.0, min=0.0, max=1.0, subtype="FACTOR", description="Ramp value of the lit band"
    ),
]


def toon_ramp() -> GroupSpec:
    """Base × light colour × stepped ramp(shadow × clamp(N·L)), with one output per engine.

    EEVEE reads the shadowed light with Shader to RGB and steps it. Cycles has no Shader to RGB, so the same
    ramp is built from light itself: an emission for the shadow band plus one Toon BSDF per step. A Toon BSDF
    returns a constant where the angle to the light is under its Size, and nothing in shadow, so the sum is
    exactly the stepped ramp of shadow × N·L. Its band radiance is 1 / (2 (1 - cos angle)) of a diffuse
    surface facing the light, which the colour weights undo.
    """
    return GroupSpec(
        name="URP Toon Ramp",
        tree_type="ShaderNodeTree",
        version=1,
        description="Toon with main light colour and cast shadows stepped through a three-band ramp. "
        "Connect EEVEE to an EEVEE Material Output and Cycles to a Cycles one",
        inputs=[
            Socket("Base Color", "COLOR", default=(1.0, 1.0, 1.0, 1.0), description="Colour or texture to shade"),
            Socket(
                "Light Color",
                "COLOR",
                default=(1.0, 1.0, 1.0, 1.0),
                description="Main light colour × strength / π (the light a white diffuse surface facing it "
                "reflects); driven by the sun the recipe was applied with",
            ),
            *RAMP_INPUTS,
        ],
        outputs=[Socket("EEVEE", "SHADER"), Socket("Cycles", "SHADER")],
        frames={
            "ramp": "Ramp steps (shared)",
            "eevee": "EEVEE: shadowed light through Shader to RGB",
            "cycles": "Cycles: emission + one Toon BSDF per step",
        },
        nodes={
            # Ramp deltas, used by both engines.
            "mid_delta": Node("ShaderNodeMath", label="Mid − Shadow", frame="ramp", props={"operation": "SUBTRACT"}),
            "lit_delta": Node("ShaderNodeMath", label="Lit − Mid", frame="ramp", props={"operation": "SUBTRACT"}),
            "base_light": Node(
                "ShaderNodeMix",
                label="Base × Light",
                frame="ramp",
                props={"data_type": "RGBA", "blend_type": "MULTIPLY"},
                inputs={"Factor": 1.0},
            ),
            # EEVEE.
            "diffuse": Node("ShaderNodeBsdfDiffuse", frame="eevee", inputs={"Color": (1.0, 1.0, 1.0, 1.0)}),
            "to_rgb": Node("ShaderNodeShaderToRGB", frame="eevee"),
            "light_luma": Node(
                "ShaderNodeVectorMath",
                label="Luminance",
                frame="eevee",
                props={"operation": "DOT_PRODUCT"},
                inputs={"Vector#2": LUMA},
            ),
            "source_luma": Node(
                "ShaderNodeVectorMath",
                label="Light luminance",
                frame="eevee",
                props={"operation": "DOT_PRODUCT"},
                inputs={"Vector#2": LUMA},
            ),
            "level": Node(
                "ShaderNodeMath", label="Shadow × N·L", frame="eevee", props={"operation": "DIVIDE", "use_clamp": True}
            ),
            "step_mid": Node("ShaderNodeMath", label="≥ Mid", frame="eevee", props={"operation": "GREATER_THAN"}),
            "step_lit": Node("ShaderNodeMath", label="≥ Lit", frame="eevee", props={"operation": "GREATER_THAN"}),
            "ramp_mid": Node(
                "ShaderNodeMath", label="Add mid step", frame="eevee", props={"operation": "MULTIPLY_ADD"}
            ),
            "ramp_lit": Node(
                "ShaderNodeMath", label="Add lit step", frame="eevee", props={"operation": "MULTIPLY_ADD"}
            ),
            "eevee_color": Node(
                "ShaderNodeVectorMath", label="Colour × Ramp", frame="eevee", props={"operation": "SCALE"}
            ),
            "eevee_emit": Node("ShaderNodeEmission", frame="eevee"),
            # Cycles.
            "shadow_color": Node(
                "ShaderNodeVectorMath", label="× Shadow Value", frame="cycles", props={"operation": "SCALE"}
            ),
            "shadow_emit": Node("ShaderNodeEmission", label="Shadow band", frame="cycles"),
            "mid_angle": Node("ShaderNodeMath", label="acos", frame="cycles", props={"operation": "ARCCOSINE"}),
            "mid_size": Node(
                "ShaderNodeMath",
                label="Angle → Size",
                frame="cycles",
                props={"operation": "DIVIDE"},
                inputs={"Value#2": HALF_PI},
            ),
            "lit_angle": Node("ShaderNodeMath", label="acos", frame="cycles", props={"operation": "ARCCOSINE"}),
            "lit_size": Node(
                "ShaderNodeMath",
                label="Angle → Size",
                frame="cycles",
                props={"operation": "DIVIDE"},
                inputs={"Value#2": HALF_PI},
            ),
            "mid_gain": Node(
                "ShaderNodeMath",
                label="2 (1 − t)",
                frame="cycles",
                props={"operation": "MULTIPLY_ADD"},
                inputs={"Value#2": -2.0, "Value#3": 2.0},
            ),
            "lit_gain": Node(
                "ShaderNodeMath",
                label="2 (1 − t)",
                frame="cycles",
                props={"operation": "MULTIPLY_ADD"},
                inputs={"Value#2": -2.0, "Value#3": 2.0},
            ),
            "mid_weight": Node("ShaderNodeMath", label="Step weight", frame="cycles", props={"operation": "MULTIPLY"}),
            "lit_weight": Node("ShaderNodeMath", label="Step weight", frame="cycles", props={"operation": "MULTIPLY"}),
            "mid_color": Node(
                "ShaderNodeVectorMath", label="Base × weight", frame="cycles", props={"operation": "SCALE"}
            ),
            "lit_color": Node(
                "ShaderNodeVectorMath", label="Base × weight", frame="cycles", props={"operation": "SCALE"}
            ),
            "mid_toon": Node(
                "ShaderNodeBsdfToon",
                label="Mid band",
                frame="cycles",
                props={"component": "DIFFUSE"},
                inputs={"Smooth": 0.0},
            ),
            "lit_toon": Node(
                "ShaderNodeBsdfToon",
                label="Lit band",
                frame="cycles",
                props={"component": "DIFFUSE"},
                inputs={"Smooth": 0.0},
            ),
            "add_mid": Node("ShaderNodeAddShader", frame="cycles"),
            "add_lit": Node("ShaderNodeAddShader", frame="cycles"),
            # Unity's toon takes only the main light: toon surfaces bounce no light onto diffuse surfaces.
            "light_path": Node("ShaderNodeLightPath", frame="cycles", hide_unused=True),
            "no_bounce": Node("ShaderNodeMixShader", label="Black to diffuse rays", frame="cycles"),
        },
        links=[
            ("in:Mid Value", "mid_delta:Value"),
            ("in:Shadow Value", "mid_delta:Value#2"),
            ("in:Lit Value", "lit_delta:Value"),
            ("in:Mid Value", "lit_delta:Value#2"),
            ("in:Base Color", "base_light:A_Color"),
            ("in:Light Color", "base_light:B_Color"),
            # EEVEE
            ("diffuse:BSDF", "to_rgb:Shader"),
            ("to_rgb:Color", "light_luma:Vector"),
            ("in:Light Color", "source_luma:Vector"),
            ("light_luma:Value", "level:Value"),
            ("source_luma:Value", "level:Value#2"),
            ("level:Value", "step_mid:Value"),
            ("in:Mid Threshold", "step_mid:Value#2"),
            ("level:Value", "step_lit:Value"),
            ("in:Lit Threshold", "step_lit:Value#2"),
            ("step_mid:Value", "ramp_mid:Value"),
            ("mid_delta:Value", "ramp_mid:Value#2"),
            ("in:Shadow Value", "ramp_mid:Value#3"),
            ("step_lit:Value", "ramp_lit:Value"),
            ("lit_delta:Value", "ramp_lit:Value#2"),
            ("ramp_mid:Value", "ramp_lit:Value#3"),
            ("base_light:Result_Color", "eevee_color:Vector"),
            ("ramp_lit:Value", "eevee_color:Scale"),
            ("eevee_color:Vector", "eevee_emit:Color"),
            ("eevee_emit:Emission", "out:EEVEE"),
            # Cycles
            ("base_light:Result_Color", "shadow_color:Vector"),
            ("in:Shadow Value", "shadow_color:Scale"),
            ("shadow_color:Vector", "shadow_emit:Color"),
            ("in:Mid Threshold", "mid_angle:Value"),
            ("mid_angle:Value", "mid_size:Value"),
            ("in:Lit Threshold", "lit_angle:Value"),
            ("lit_angle:Value", "lit_size:Value"),
            ("in:Mid Threshold", "mid_gain:Value"),
            ("in:Lit Threshold", "lit_gain:Value"),
            ("mid_gain:Value", "mid_weight:Value"),
            ("mid_delta:Value", "mid_weight:Value#2"),
            ("lit_gain:Value", "lit_weight:Value"),
            ("lit_delta:Value", "lit_weight:Value#2"),
            ("in:Base Color", "mid_color:Vector"),
            ("mid_weight:Value", "mid_color:Scale"),
            ("in:Base Color", "lit_color:Vector"),
            ("lit_weight:Value", "lit_color:Scale"),
            ("mid_color:Vector", "mid_toon:Color"),
            ("mid_size:Value", "mid_toon:Size"),
            ("lit_color:Vector", "lit_toon:Color"),
            ("lit_size:Value", "lit_toon:Size"),
            ("shadow_emit:Emission", "add_mid:Shader"),
            ("mid_toon:BSDF", "add_mid:Shader#2"),
            ("add_mid:Shader", "add_lit:Shader"),
            ("lit_toon:BSDF", "add_lit:Shader#2"),
            ("add_lit:Shader", "no_bounce:Shader"),
            ("light_path:Is Diffuse Ray", "no_bounce:Fac"),
            ("no_bounce:Shader", "out:Cycles"),
        ],
    )


def outline_hull() -> GroupSpec:
    """Inverted hull: a copy of the mesh pushed out along its vertex normals, faces flipped, outline material."""
    return GroupSpec(
        name="URP Outline Hull",
        tree_type="GeometryNodeTree",
        version=1,
        modifier=True,
        description="Adds an outline shell: the mesh moved out by Thickness along its normals with flipped "
        "faces, so only its back faces show around the silhouette. The original mesh is kept as it is",
        inputs=[
            Socket("Geometry", "GEOMETRY"),
            Socket(
                "Thickness",
                "FLOAT",
                default=0.02,
                min=0.0,
                max=10.0,
                subtype="DISTANCE",
                description="Outline width in object units",
            ),
            Socket("Color", "COLOR", default=(0.0, 0.0, 0.0, 1.0), description="Outline colour"),
            Socket("Material", "MATERIAL", description="Material of the shell (URP Outline)"),
        ],
        outputs=[Socket("Geometry", "GEOMETRY")],
        frames={"shell": "Shell pushed out along the normals", "look": "Outline look"},
        nodes={
            "normal": Node("GeometryNodeInputNormal", frame="shell"),
            "offset": Node(
                "ShaderNodeVectorMath", label="Normal × Thickness", frame="shell", props={"operation": "SCALE"}
            ),
            "push": Node("GeometryNodeSetPosition", frame="shell"),
            "flip": Node("GeometryNodeFlipFaces", frame="shell"),
            "color": Node(
                "GeometryNodeStoreNamedAttribute",
                label="Store outline colour",
                frame="look",
                props={"data_type": "FLOAT_COLOR", "domain": "POINT"},
                inputs={"Name": "urp_outline_color"},
            ),
            "material": Node("GeometryNodeSetMaterial", frame="look"),
            "join": Node("GeometryNodeJoinGeometry"),
        },
        links=[
            ("normal:Normal", "offset:Vector"),
            ("in:Thickness", "offset:Scale"),
            ("in:Geometry", "push:Geometry"),
            ("offset:Vector", "push:Offset"),
            ("push:Geometry", "flip:Mesh"),
            ("flip:Mesh", "color:Geometry"),
            ("in:Color", "color:Value"),
            ("color:Geometry", "material:Geometry"),
            ("in:Material", "material:Material"),
            ("in:Geometry", "join:Geometry"),
            ("material:Geometry", "join:Geometry"),
            ("join:Geometry", "out:Geometry"),
        ],
    )


def outline_surface() -> GroupSpec:
    """Shader of the shell: outline colour to the camera, invisible from behind and to every other ray."""
    return GroupSpec(
        name="URP Outline Surface",
        tree_type="ShaderNodeTree",
        version=1,
        description="Outline shell shader: emits the colour stored by URP Outline Hull on faces that face "
        "away from the object, and is transparent on the rest and to shadow and bounce rays",
        inputs=[],
        outputs=[Socket("Shader", "SHADER")],
        frames={"mask": "Show only the shell's back side, to camera rays"},
        nodes={
            "attribute": Node(
                "ShaderNodeAttribute",
                label="Outline colour",
                props={"attribute_type": "GEOMETRY", "attribute_name": "urp_outline_color"},
            ),
            "emission": Node("ShaderNodeEmission", inputs={"Strength": 1.0}),
            "transparent": Node("ShaderNodeBsdfTransparent", inputs={"Color": (1.0, 1.0, 1.0, 1.0)}),
            "geometry": Node("ShaderNodeNewGeometry", frame="mask"),
            "light_path": Node("ShaderNodeLightPath", frame="mask"),
            "not_camera": Node(
                "ShaderNodeMath",
                label="1 − camera ray",
                frame="mask",
                props={"operation": "SUBTRACT"},
                inputs={"Value": 1.0},
            ),
            "hidden": Node("ShaderNodeMath", label="Hidden", frame="mask", props={"operation": "MAXIMUM"}),
            "mix": Node("ShaderNodeMixShader"),
        },
        links=[
            ("attribute:Color", "emission:Color"),
            ("light_path:Is Camera Ray", "not_camera:Value#2"),
            ("geometry:Backfacing", "hidden:Value"),
            ("not_camera:Value", "hidden:Value#2"),
            ("hidden:Value", "mix:Fac"),
            ("emission:Emission", "mix:Shader"),
            ("transparent:BSDF", "mix:Shader#2"),
            ("mix:Shader", "out:Shader"),
        ],
    )


def all_specs():
    return [toon_simple(), toon_ramp(), outline_hull(), outline_surface()]
