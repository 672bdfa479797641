"""Node groups of the "Toon and outline shading" chapter: simple toon, toon ramp and bands, inverted-hull outline."""

import re

from .spec import GroupSpec, Node, Socket, srgb_to_linear

LUMA = (0.2126, 0.7152, 0.0722)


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


# The toon ramp's bands (docs/recipes.md#toon_ramp): the stops of a Color Ramp in Constant mode, written as the CLI's
# --set and the sidebar take them, POSITION:#RRGGBB separated by commas, positions increasing in 0..1, colours as
# Blender's hex field shows them (sRGB). Unity's Gradient, which the e-book's Sample Gradient reads ("Toon
# shading"), holds at most 8 keys.
MAX_BANDS = 8
BANDS_FORMAT = "POSITION:#RRGGBB stops separated by commas, such as 0:#202030,0.45:#808080,0.8:#ffffff"
# The sample project's Sample Gradient (docs/reference-values.md#toon_ramp): the ramp values 0.094, 0.604 and 1.0
# from the light levels 0, 0.118 and 0.656, each as its nearest sRGB hex (#565656 is 0.0931, #cccccc 0.6038).
DEFAULT_BANDS = "0:#565656,0.118:#cccccc,0.656:#ffffff"
_HEX = re.compile(r"#[0-9a-fA-F]{6}")
_CHANNELS = ("red", "green", "blue")


def _rgb255(hex_color: str) -> tuple[int, int, int]:
    return tuple(int(hex_color[i:i + 2], 16) for i in (1, 3, 5))


def parse_bands(text) -> list[tuple[float, str]]:
    """'0:#202030,0.45:#808080' -> [(0.0, '#202030'), (0.45, '#808080')], or a ValueError that names ``bands`` and
    says what is wrong. The first band is the one shadows fall in, so no other band may be darker than it in any
    channel: Cycles builds each band by adding the sun's light to the first (toon_ramp below)."""
    if not isinstance(text, str):
        raise ValueError(f"bands must be text, {BANDS_FORMAT}, not {text!r}")
    if not text.strip():
        raise ValueError(f"bands is empty: give 1 to {MAX_BANDS} {BANDS_FORMAT}")
    items = text.split(",")
    if len(items) > MAX_BANDS:
        raise ValueError(f"bands has {len(items)} stops: a ramp takes 1 to {MAX_BANDS} (as Unity's Gradient)")
    stops: list[tuple[float, str]] = []
    for number, item in enumerate(items, 1):
        where = f"bands: stop {number} ({item.strip()!r})"
        position, colon, color = (part.strip() for part in item.partition(":"))
        if not colon or not position or not color:
            raise ValueError(f"{where} is no POSITION:#RRGGBB pair: give {BANDS_FORMAT}")
        try:
            value = float(position)
        except ValueError:
            raise ValueError(f"{where}: the position {position!r} is no number in 0..1") from None
        if not 0.0 <= value <= 1.0:  # NaN fails the comparison too
            raise ValueError(f"{where}: the position must be a finite number in 0..1, not {position}")
        if not _HEX.fullmatch(color):
            raise ValueError(f"{where}: the colour must be #RRGGBB, sRGB hex as Blender's colour picker shows it, "
                             f"not {color!r}")
        if stops and value <= stops[-1][0]:
            raise ValueError(f"{where}: positions must increase, and {value:g} is not after {stops[-1][0]:g}")
        stops.append((value, color.lower()))
    first = _rgb255(stops[0][1])
    for number, (value, color) in enumerate(stops[1:], 2):
        darker = [name for name, low, own in zip(_CHANNELS, first, _rgb255(color)) if own < low]
        if darker:
            raise ValueError(f"bands: the first band ({stops[0][1]}) is the one shadows fall in, so no band may be "
                             f"darker: stop {number} ({color} at {value:g}) is darker in {', '.join(darker)}")
    return stops


def band_stops(text: str) -> list[tuple[float, tuple]]:
    """The Color Ramp's stops for ``bands`` text: (position, linear RGBA), as a ramp element holds its colour."""
    return [(position, (*srgb_to_linear(c / 255.0 for c in _rgb255(color)), 1.0))
            for position, color in parse_bands(text)]


def toon_bands() -> GroupSpec:
    """The bands: a Color Ramp in Constant mode (Unity: Sample Gradient of a Fixed gradient), in a group of its
    own, so URP Toon Ramp reads the one ramp at each light level it needs and a user edits it in one place."""
    return GroupSpec(
        name="URP Toon Bands",
        tree_type="ShaderNodeTree",
        version=1,
        description="The toon bands: the colour of the band a light level falls in (a Color Ramp in Constant "
        "mode). Every URP Toon Ramp material reads this one ramp; applying Toon Ramp writes it from Bands",
        inputs=[
            Socket("Level", "FLOAT", default=0.0, min=0.0, max=1.0, subtype="FACTOR",
                   description="Light level: the main light's shadow × clamp(N·L)"),
        ],
        outputs=[Socket("Color", "COLOR", description="The colour of the band Level falls in")],
        nodes={"ramp": Node("ShaderNodeValToRGB", label="Bands", ramp=band_stops(DEFAULT_BANDS),
                            ramp_interpolation="CONSTANT")},
        links=[("in:Level", "ramp:Fac"), ("ramp:Color", "out:Color")],
    )


def toon_ramp() -> GroupSpec:
    """Base × light colour × the band (URP Toon Bands) of shadow × clamp(N·L), with one output per engine.

    EEVEE reads the shadowed light with Shader to RGB and looks its band up. Cycles has no Shader to RGB, so it
    builds the same colour from light itself: an emission of the first band (the one shadows fall in) plus a
    Toon BSDF of Size 1 and Smooth 0, coloured by the band of the unshadowed N·L (from the driven Light
    Direction) less the first band. A Toon BSDF returns a constant wherever the light reaches the lit side and
    nothing in shadow, so the sum is the first band in shadow and the band of N·L in the light: the ramp of
    shadow × N·L. Its radiance at Size 1 is half a diffuse surface's facing the light, which the weight 2 undoes.
    Light only adds, so a band darker than the first would show the first there: parse_bands refuses such bands,
    and EEVEE takes the same floor, so a ramp edited by hand renders alike in both engines.
    """
    return GroupSpec(
        name="URP Toon Ramp",
        tree_type="ShaderNodeTree",
        version=2,
        description="Toon with main light colour and cast shadows stepped through the bands of URP Toon Bands; "
        "shadows fall in the first band. Connect EEVEE to an EEVEE Material Output and Cycles to a Cycles one",
        inputs=[
            Socket("Base Color", "COLOR", default=(1.0, 1.0, 1.0, 1.0), description="Colour or texture to shade"),
            Socket(
                "Light Color",
                "COLOR",
                default=(1.0, 1.0, 1.0, 1.0),
                description="Main light colour × strength / π (the light a white diffuse surface facing it "
                "reflects); driven by the sun the recipe was applied with",
            ),
            Socket(
                "Light Direction",
                "VECTOR",
                default=(0.0, 0.0, -1.0),
                subtype="DIRECTION",
                description="World-space direction the main light travels (Unity's Main Light Direction), for "
                "Cycles' bands; driven by the sun the recipe was applied with",
            ),
        ],
        outputs=[Socket("EEVEE", "SHADER"), Socket("Cycles", "SHADER")],
        frames={
            "ramp": "The first band, where shadows fall (shared)",
            "eevee": "EEVEE: the band of the shadowed light, through Shader to RGB",
            "cycles": "Cycles: first band + a Toon BSDF adding the band of N·L",
        },
        nodes={
            "base_light": Node(
                "ShaderNodeMix",
                label="Base × Light",
                frame="ramp",
                props={"data_type": "RGBA", "blend_type": "MULTIPLY"},
                inputs={"Factor": 1.0},
            ),
            "shadow_band": Node("ShaderNodeGroup", label="First band", frame="ramp", group=toon_bands,
                                inputs={"Level": 0.0}),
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
            "eevee_band": Node("ShaderNodeGroup", label="Band of shadow × N·L", frame="eevee", group=toon_bands),
            "eevee_floor": Node(
                "ShaderNodeVectorMath", label="No darker than the first", frame="eevee", props={"operation": "MAXIMUM"}
            ),
            "eevee_color": Node(
                "ShaderNodeVectorMath", label="Base × Light × Band", frame="eevee", props={"operation": "MULTIPLY"}
            ),
            "eevee_emit": Node("ShaderNodeEmission", frame="eevee"),
            # Cycles.
            "shadow_color": Node(
                "ShaderNodeVectorMath", label="Base × Light × First", frame="cycles", props={"operation": "MULTIPLY"}
            ),
            "shadow_emit": Node("ShaderNodeEmission", label="First band", frame="cycles"),
            "geometry": Node("ShaderNodeNewGeometry", frame="cycles", hide_unused=True),
            "n_dot_l": Node("ShaderNodeVectorMath", label="N · direction", frame="cycles",
                            props={"operation": "DOT_PRODUCT"}),
            "toward": Node("ShaderNodeMath", label="clamp(N·L)", frame="cycles",
                           props={"operation": "MULTIPLY", "use_clamp": True}, inputs={"Value#2": -1.0}),
            "cycles_band": Node("ShaderNodeGroup", label="Band of N·L", frame="cycles", group=toon_bands),
            "lift": Node(
                "ShaderNodeVectorMath", label="Band − First", frame="cycles", props={"operation": "SUBTRACT"}
            ),
            "lift_color": Node(
                "ShaderNodeVectorMath", label="Base × (Band − 1st)", frame="cycles", props={"operation": "MULTIPLY"}
            ),
            "lift_gain": Node(
                "ShaderNodeVectorMath",
                label="× 2 (Toon BSDF at Size 1)",
                frame="cycles",
                props={"operation": "SCALE"},
                inputs={"Scale": 2.0},
            ),
            "toon": Node(
                "ShaderNodeBsdfToon",
                label="Bands where light arrives",
                frame="cycles",
                props={"component": "DIFFUSE"},
                inputs={"Size": 1.0, "Smooth": 0.0},
            ),
            "add": Node("ShaderNodeAddShader", frame="cycles"),
            # Unity's toon takes only the main light: toon surfaces bounce no light onto diffuse surfaces.
            "light_path": Node("ShaderNodeLightPath", frame="cycles", hide_unused=True),
            "no_bounce": Node("ShaderNodeMixShader", label="Black to diffuse rays", frame="cycles"),
        },
        links=[
            ("in:Base Color", "base_light:A_Color"),
            ("in:Light Color", "base_light:B_Color"),
            # EEVEE
            ("diffuse:BSDF", "to_rgb:Shader"),
            ("to_rgb:Color", "light_luma:Vector"),
            ("in:Light Color", "source_luma:Vector"),
            ("light_luma:Value", "level:Value"),
            ("source_luma:Value", "level:Value#2"),
            ("level:Value", "eevee_band:Level"),
            ("eevee_band:Color", "eevee_floor:Vector"),
            ("shadow_band:Color", "eevee_floor:Vector#2"),
            ("base_light:Result_Color", "eevee_color:Vector"),
            ("eevee_floor:Vector", "eevee_color:Vector#2"),
            ("eevee_color:Vector", "eevee_emit:Color"),
            ("eevee_emit:Emission", "out:EEVEE"),
            # Cycles
            ("base_light:Result_Color", "shadow_color:Vector"),
            ("shadow_band:Color", "shadow_color:Vector#2"),
            ("shadow_color:Vector", "shadow_emit:Color"),
            ("geometry:Normal", "n_dot_l:Vector"),
            ("in:Light Direction", "n_dot_l:Vector#2"),
            ("n_dot_l:Value", "toward:Value"),
            ("toward:Value", "cycles_band:Level"),
            ("cycles_band:Color", "lift:Vector"),
            ("shadow_band:Color", "lift:Vector#2"),
            ("in:Base Color", "lift_color:Vector"),
            ("lift:Vector", "lift_color:Vector#2"),
            ("lift_color:Vector", "lift_gain:Vector"),
            ("lift_gain:Vector", "toon:Color"),
            ("shadow_emit:Emission", "add:Shader"),
            ("toon:BSDF", "add:Shader#2"),
            ("add:Shader", "no_bounce:Shader"),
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
    return [toon_simple(), toon_bands(), toon_ramp(), outline_hull(), outline_surface()]
