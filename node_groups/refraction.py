"""Node groups of the "Screen space refraction" chapter: refraction with a normal map, tinted by Opacity.

Method Traced: URP Refraction, a Refraction BSDF that both engines trace. Method Screen: the e-book's graph, in
two parts: URP Screen Space Refraction (the material) writes the screen UV the e-book samples Scene Color at into
an AOV, and URP Refraction Scene Color (the compositor) samples the render without the refractive objects there.
"""

from .compositing import lookup, mix
from .spec import GroupSpec, Node, Socket, math_node

# The AOV the screen-space material writes (a Color AOV of the main view layer) and the view layer's custom
# property that tells the material it is rendering the scene colour (the scene without it): Attribute node, type
# View Layer. Both are read by addon/impl/refraction.py.
AOV_NAME = "URP Refraction"
SCENE_COLOR_PROPERTY = "urp_refraction_scene_color"


IOR_TOOLTIP = ("Index of refraction (Unity: IOR, slider 1-6). Traced: how strongly what lies behind is bent. Screen: "
               "the e-book's Refract(view, normal, 1/IOR), whose offset is largest at 1")
NORMAL_STRENGTH_TOOLTIP = ("How much the normal map bends the refraction (Unity: Normal Strength). Traced: the Normal "
                           "Map node's Strength. Screen: the map's x, y times it, added to the UV offset")


def _inputs() -> list:
    """The inputs of both methods' groups, with the same defaults (the recipe's parameters come from them)."""
    return [
        Socket("IOR", "FLOAT", default=1.36, min=1.0, max=6.0, description=IOR_TOOLTIP),
        Socket("Normal Map", "COLOR", default=(0.5, 0.5, 1.0, 1.0),
               description="Tangent-space normal map; flat (0.5, 0.5, 1) when nothing is connected"),
        Socket("Normal Strength", "FLOAT", default=0.073, min=0.0, max=1.0, subtype="FACTOR",
               description=NORMAL_STRENGTH_TOOLTIP),
        Socket("Color", "COLOR", default=(0.2, 0.6, 0.9, 1.0), description="Tint (Unity: Color)"),
        Socket("Opacity", "FLOAT", default=0.0, min=0.0, max=1.0, subtype="FACTOR",
               description="0: only the refracted scene; 1: only Color (Unity: Opacity)"),
    ]


def refraction() -> GroupSpec:
    """Refraction of what lies behind, bent by IOR and the surface normal (perturbed by a normal map at Normal
    Strength), then lerped to Color by Opacity: the chapter's lerp(Scene Color(refracted UV), Color, Opacity).
    Where Unity offsets the screen's opaque texture, both Blender engines trace the refraction (EEVEE with
    raytraced refraction), so what shows through is the real scene behind."""
    return GroupSpec(
        name="URP Refraction",
        tree_type="ShaderNodeTree",
        version=2,
        description="Refraction with a normal map and a tint (the e-book's screen space refraction graph)",
        inputs=[
            *_inputs(),
            Socket("Smoothness", "FLOAT", default=1.0, min=0.0, max=1.0, subtype="FACTOR",
                   description="1: sharp refraction; lower blurs it (Unity: Smoothness, roughness = 1 - it). "
                   "Method Traced only"),
        ],
        outputs=[Socket("Shader", "SHADER")],
        nodes={
            "normal": Node("ShaderNodeNormalMap", label="Normal map"),
            "roughness": Node("ShaderNodeMath", label="1 - Smoothness", props={"operation": "SUBTRACT"},
                              inputs={"Value": 1.0}),
            "refract": Node("ShaderNodeBsdfRefraction", label="Refracted scene", inputs={"Color": (1, 1, 1, 1)}),
            "tint": Node("ShaderNodeEmission", label="Color", inputs={"Strength": 1.0}),
            "lerp": Node("ShaderNodeMixShader", label="Lerp by Opacity"),
        },
        links=[
            ("in:Normal Map", "normal:Color"),
            ("in:Normal Strength", "normal:Strength"),
            ("in:Smoothness", "roughness:Value_001"),
            ("roughness:Value", "refract:Roughness"),
            ("in:IOR", "refract:IOR"),
            ("normal:Normal", "refract:Normal"),
            ("in:Color", "tint:Color"),
            ("in:Opacity", "lerp:Fac"),
            ("refract:BSDF", "lerp:Shader"),
            ("tint:Emission", "lerp:Shader_001"),
            ("lerp:Shader", "out:Shader"),
        ],
    )


def screen_refraction() -> GroupSpec:
    """The e-book's graph up to the Scene Color lookup, for the compositor to finish (URP Refraction Scene Color).

    UV = Screen Position + Transform(World -> Tangent, Direction)(Refract(normalize(View Direction),
    normalize(Normal), 1 / IOR)).xy + Normal Strength(Normal Map).xy: Screen Position is Window (0..1 across the
    frame), View Direction is Geometry > Incoming (from the surface to the camera, as Shader Graph's), the tangent
    frame is the UV map's tangent T, B = N x T and N, and Unity's Normal Strength node scales the map's x and y.
    Blender's Refract is GLSL's: eta I - (eta N.I + sqrt(k)) N, k = 1 - eta² (1 - (N.I)²), 0 where k < 0.

    The AOV holds (u w, v w, w) with w = 1 - Opacity: the weight of the scene colour in lerp(Scene Color, Color,
    Opacity). Blender filters an AOV like the image, so at an edge pixel covered by a fraction c of it the AOV
    holds c times these, the compositor divides the UV by the weight, and adds the scene colour times the weight
    to the image, in which the surface shows Color x Opacity: c lerp(Scene Color, Color, Opacity) in all.

    Only camera rays of the main view layer see the surface: the view layer with the Scene Color property (the
    opaque scene behind), shadows, reflections and bounces see through it, so both layers show the same scene.
    """
    frames = {"refract": "Refract(view, normal, 1 / IOR) in tangent space", "normal": "Normal Strength(Normal Map)",
              "uv": "Screen Position + offset, weighted by 1 - Opacity", "shade": "Seen by the main camera only"}
    return GroupSpec(
        name="URP Screen Space Refraction",
        tree_type="ShaderNodeTree",
        version=1,
        description="The e-book's screen-space refraction: the refracted screen UV into the URP Refraction AOV, for "
        "the compositor group URP Refraction Scene Color",
        inputs=[
            *_inputs(),
        ],
        outputs=[Socket("Shader", "SHADER")],
        frames=frames,
        used_when={"method": ("SCREEN",)},  # the recipe's Method Screen only (addon/recipes/refraction.py)
        nodes={
            "geometry": Node("ShaderNodeNewGeometry", frame="refract", hide_unused=True),
            "view": Node("ShaderNodeVectorMath", label="Normalize View Direction", frame="refract",
                         props={"operation": "NORMALIZE"}),
            "normal": Node("ShaderNodeVectorMath", label="Normalize Normal", frame="refract",
                           props={"operation": "NORMALIZE"}),
            "eta": math_node("DIVIDE", "1 / IOR (IORSource 1 / IORMedium)", "refract", Value=1.0),
            "refract": Node("ShaderNodeVectorMath", label="Refract", frame="refract", props={"operation": "REFRACT"}),
            "tangent": Node("ShaderNodeTangent", label="Tangent (UV map)", frame="refract",
                            props={"direction_type": "UV_MAP"}),
            "bitangent": Node("ShaderNodeVectorMath", label="Bitangent N x T", frame="refract",
                              props={"operation": "CROSS_PRODUCT"}),
            "along_t": Node("ShaderNodeVectorMath", label="Tangent-space x", frame="refract",
                            props={"operation": "DOT_PRODUCT"}),
            "along_b": Node("ShaderNodeVectorMath", label="Tangent-space y", frame="refract",
                            props={"operation": "DOT_PRODUCT"}),
            "tangent_xy": Node("ShaderNodeCombineXYZ", label="Refracted, tangent x, y", frame="refract"),
            "unpack": Node("ShaderNodeVectorMath", label="Colour to normal: 2 c - 1", frame="normal",
                           props={"operation": "MULTIPLY_ADD"},
                           inputs={"Vector_001": (2.0, 2.0, 2.0), "Vector_002": (-1.0, -1.0, -1.0)}),
            "strength": Node("ShaderNodeCombineXYZ", label="Strength on x, y", frame="normal"),
            "offset": Node("ShaderNodeVectorMath", label="Normal Strength + refracted", frame="normal",
                           props={"operation": "MULTIPLY_ADD"}),
            "coords": Node("ShaderNodeTexCoord", label="Screen Position", frame="uv", hide_unused=True),
            "screen": Node("ShaderNodeVectorMath", label="Window x, y and 1", frame="uv",
                           props={"operation": "MULTIPLY_ADD"},
                           inputs={"Vector_001": (1.0, 1.0, 0.0), "Vector_002": (0.0, 0.0, 1.0)}),
            "uv": Node("ShaderNodeVectorMath", label="Refracted UV", frame="uv", props={"operation": "ADD"}),
            "weight": math_node("SUBTRACT", "Weight of Scene Color: 1 - Opacity", "uv", Value=1.0),
            "weighted": Node("ShaderNodeVectorMath", label="(u w, v w, w)", frame="uv", props={"operation": "SCALE"}),
            "aov": Node("ShaderNodeOutputAOV", label=AOV_NAME, frame="uv", props={"aov_name": AOV_NAME}),
            "layer": Node("ShaderNodeAttribute", label="Rendering the scene colour", frame="shade",
                          props={"attribute_type": "VIEW_LAYER", "attribute_name": SCENE_COLOR_PROPERTY}),
            "path": Node("ShaderNodeLightPath", frame="shade", hide_unused=True),
            "not_layer": math_node("SUBTRACT", "Not that view layer", "shade", Value=1.0),
            "seen": math_node("MULTIPLY", "Camera ray of the main view layer", "shade", clamp=True),
            "tint": Node("ShaderNodeEmission", label="Color x Opacity", frame="shade"),
            "through": Node("ShaderNodeBsdfTransparent", label="Unseen", frame="shade"),
            "show": Node("ShaderNodeMixShader", label="Seen or not", frame="shade"),
        },
        links=[
            ("geometry:Incoming", "view:Vector"),
            ("geometry:Normal", "normal:Vector"),
            ("in:IOR", "eta:Value#2"),
            ("view:Vector", "refract:Vector"),
            ("normal:Vector", "refract:Vector#2"),
            ("eta:Value", "refract:Scale"),
            ("normal:Vector", "bitangent:Vector"),
            ("tangent:Tangent", "bitangent:Vector#2"),
            ("tangent:Tangent", "along_t:Vector"),
            ("refract:Vector", "along_t:Vector#2"),
            ("bitangent:Vector", "along_b:Vector"),
            ("refract:Vector", "along_b:Vector#2"),
            ("along_t:Value", "tangent_xy:X"),
            ("along_b:Value", "tangent_xy:Y"),
            ("in:Normal Map", "unpack:Vector"),
            ("in:Normal Strength", "strength:X"),
            ("in:Normal Strength", "strength:Y"),
            ("unpack:Vector", "offset:Vector"),
            ("strength:Vector", "offset:Vector#2"),
            ("tangent_xy:Vector", "offset:Vector#3"),
            ("coords:Window", "screen:Vector"),
            ("screen:Vector", "uv:Vector"),
            ("offset:Vector", "uv:Vector#2"),
            ("in:Opacity", "weight:Value#2"),
            ("uv:Vector", "weighted:Vector"),
            ("weight:Value", "weighted:Scale"),
            ("weighted:Vector", "aov:Color"),
            ("layer:Fac", "not_layer:Value#2"),
            ("path:Is Camera Ray", "seen:Value"),
            ("not_layer:Value", "seen:Value#2"),
            ("in:Color", "tint:Color"),
            ("in:Opacity", "tint:Strength"),
            ("seen:Value", "show:Fac"),
            ("through:BSDF", "show:Shader"),
            ("tint:Emission", "show:Shader_001"),
            ("show:Shader", "out:Shader"),
        ],
    )


def scene_color_refraction() -> GroupSpec:
    """The e-book's Scene Color node at the refracted UV and its Lerp to Color, in the compositor: the render of
    the view layer without the refractive objects (Unity's Opaque Texture) sampled bilinearly at the UV the
    material wrote (the AOV's x, y over its weight), clamped at the frame's edges as Unity's sampler is, and
    added times the weight to the image (which shows Color x Opacity there)."""
    return GroupSpec(
        name="URP Refraction Scene Color",
        tree_type="CompositorNodeTree",
        version=1,
        used_when={"method": ("SCREEN",)},  # the recipe's Method Screen only
        description="The scene behind the refractive objects sampled at the refracted UV of the URP Refraction AOV "
        "(Unity: Scene Color at the refracted Screen Position, lerped to Color by Opacity)",
        inputs=[
            Socket("Image", "COLOR", default=(0.0, 0.0, 0.0, 1.0), description="The render"),
            Socket("Scene Color", "COLOR", default=(0.0, 0.0, 0.0, 1.0), hide_value=True,
                   description="The render of the view layer without the refractive objects (Unity: the Opaque "
                   "Texture)"),
            Socket("Refraction", "COLOR", default=(0.0, 0.0, 0.0, 1.0), hide_value=True,
                   description="The URP Refraction AOV: the refracted UV times its weight 1 - Opacity, and the "
                   "weight"),
        ],
        outputs=[Socket("Image", "COLOR")],
        nodes={
            "split": Node("ShaderNodeSeparateXYZ", label="u w, v w, w"),
            "u": math_node("DIVIDE", "u"),
            "v": math_node("DIVIDE", "v"),
            "uv": Node("ShaderNodeCombineXYZ", label="Refracted UV", inputs={"Z": 1.0}),
            # The GPU compositor's Map UV reads a Render Layers pass of a Cycles render ignoring its Interpolation
            # (Nearest, Bilinear and Anisotropic alike blur where the UV jumps, at an object's edge: seen on 5.3.1),
            # and reads the compositor's own copy of it as asked.
            "copy": Node("CompositorNodeSetAlpha", label="Copy of Scene Color",
                         inputs={"Type": "Apply Mask", "Alpha": 1.0}),
            "sample": lookup("Scene Color at the UV", ""),
            "add": mix("Image + w Scene Color", blend="ADD"),
            "alpha_of": Node("CompositorNodeSeparateColor", label="Alpha", hide_unused=True),
            "alpha": Node("CompositorNodeSetAlpha", label="Keep alpha", inputs={"Type": "Replace Alpha"}),
        },
        links=[
            ("in:Refraction", "split:Vector"),
            ("split:X", "u:Value"),
            ("split:Z", "u:Value#2"),
            ("split:Y", "v:Value"),
            ("split:Z", "v:Value#2"),
            ("u:Value", "uv:X"),
            ("v:Value", "uv:Y"),
            ("in:Scene Color", "copy:Image"),
            ("copy:Image", "sample:Image"),
            ("uv:Vector", "sample:UV"),
            ("split:Z", "add:Factor_Float"),
            ("in:Image", "add:A_Color"),
            ("sample:Image", "add:B_Color"),
            ("add:Result_Color", "alpha:Image"),
            ("in:Image", "alpha_of:Image"),
            ("alpha_of:Alpha", "alpha:Alpha"),
            ("alpha:Image", "out:Image"),
        ],
    )
