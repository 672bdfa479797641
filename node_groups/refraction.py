"""Node group of the "Screen space refraction" chapter: refraction with a normal map, tinted by Opacity."""

from .spec import GroupSpec, Node, Socket


def refraction() -> GroupSpec:
    """Refraction of what lies behind, bent by IOR and the surface normal (perturbed by a normal map at Normal
    Strength), then lerped to Color by Opacity: the chapter's lerp(Scene Color(refracted UV), Color, Opacity).
    Where Unity offsets the screen's opaque texture, both Blender engines trace the refraction (EEVEE with
    raytraced refraction), so what shows through is the real scene behind."""
    return GroupSpec(
        name="URP Refraction",
        tree_type="ShaderNodeTree",
        version=1,
        description="Refraction with a normal map and a tint (the e-book's screen space refraction graph)",
        inputs=[
            Socket("IOR", "FLOAT", default=1.36, min=1.0, max=6.0,
                   description="How strongly what lies behind is bent (Unity: IOR, slider 1-6)"),
            Socket("Normal Map", "COLOR", default=(0.5, 0.5, 1.0, 1.0),
                   description="Tangent-space normal map; flat (0.5, 0.5, 1) when nothing is connected"),
            Socket("Normal Strength", "FLOAT", default=0.073, min=0.0, max=1.0, subtype="FACTOR",
                   description="How much the normal map bends the refraction (Unity: Normal Strength)"),
            Socket("Color", "COLOR", default=(0.2, 0.6, 0.9, 1.0), description="Tint (Unity: Color)"),
            Socket("Opacity", "FLOAT", default=0.0, min=0.0, max=1.0, subtype="FACTOR",
                   description="0: only the refracted scene; 1: only Color (Unity: Opacity)"),
            Socket("Smoothness", "FLOAT", default=1.0, min=0.0, max=1.0, subtype="FACTOR",
                   description="1: sharp refraction; lower blurs it (Unity: Smoothness, roughness = 1 - it)"),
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
