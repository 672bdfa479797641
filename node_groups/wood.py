"""Node groups of the "Procedural noise" chapter's wood: the stylised wood graph, node for node."""

from .spec import GroupSpec, Node, Socket, math_node, srgb_to_linear

# REFERENCE.md: ColorA #7D490B, ColorB #BB905D (sRGB), as linear values for the colour sockets.


def _linear(hex_color):
    return srgb_to_linear(int(hex_color[i:i + 2], 16) / 255.0 for i in (0, 2, 4)) + (1.0,)


COLOR_A, COLOR_B = _linear("7D490B"), _linear("BB905D")


def wood_stylised() -> GroupSpec:
    """The chapter's 17 steps. n = Gradient Noise(UV0, scale 5); a = v × Frequency + n × NoiseScale;
    f = frac(a); t = u + (f × (1 - f) × Contrast) ^ PatternIntensity; colour = lerp(ColorA, ColorB, t), unclamped
    as Shader Graph's Lerp. Blender's Perlin noise (2D, one octave) stands in for Unity's Gradient Noise."""
    return GroupSpec(
        name="URP Wood Stylised",
        tree_type="ShaderNodeTree",
        version=1,
        description="Stylised wood rings from UV and gradient noise (the e-book's stylised wood Shader Graph)",
        inputs=[
            Socket("Color A", "COLOR", default=COLOR_A, description="Ring colour (Unity: ColorA, #7D490B)"),
            Socket("Color B", "COLOR", default=COLOR_B, description="Wood colour (Unity: ColorB, #BB905D)"),
            Socket("Frequency", "FLOAT", default=2.0, min=0.0, max=1000.0,
                   description="Rings along V (Unity: Frequency)"),
            Socket("Noise Scale", "FLOAT", default=6.0, min=0.0, max=1000.0,
                   description="How far the noise bends the rings (Unity: NoiseScale)"),
            Socket("Pattern Intensity", "FLOAT", default=0.6, min=0.0, max=100.0,
                   description="Power on the ring profile (Unity: PatternIntensity)"),
            Socket("Contrast", "FLOAT", default=4.0, min=0.0, max=100.0,
                   description="Scale of the ring profile (Unity: Contrast)"),
        ],
        outputs=[
            Socket("BSDF", "SHADER"),
            Socket("Color", "COLOR", description="The wood colour (step 16)"),
            Socket("Noise", "FLOAT", description="The gradient noise of step 4"),
            Socket("UV", "VECTOR", description="The UV0 coordinates of step 3"),
        ],
        frames={"steps": "Steps 3-16 of the chapter"},
        nodes={
            "uv": Node("ShaderNodeUVMap", label="3. UV0", frame="steps"),
            "noise": Node("ShaderNodeTexNoise", label="4. Gradient Noise (scale 5)", frame="steps",
                          props={"noise_dimensions": "2D", "normalize": True},
                          inputs={"Scale": 5.0, "Detail": 0.0, "Distortion": 0.0}),
            "scaled_noise": math_node("MULTIPLY", "5. × NoiseScale"),
            "split": Node("ShaderNodeSeparateXYZ", label="7. Split", frame="steps"),
            "rings": math_node("MULTIPLY", "8. V × Frequency"),
            "sum": math_node("ADD", "6. Add"),
            "fraction": math_node("FRACT", "10. Fraction"),
            "one_minus": math_node("SUBTRACT", "11. One Minus", Value=1.0),
            "contrast": math_node("MULTIPLY", "12. × Contrast"),
            "profile": math_node("MULTIPLY", "13. Multiply"),
            "power": math_node("POWER", "14. Power"),
            "t": math_node("ADD", "15. U + pattern"),
            "lerp": Node("ShaderNodeMix", label="16. Lerp", frame="steps",
                         props={"data_type": "RGBA", "clamp_factor": False}),
            "bsdf": Node("ShaderNodeBsdfPrincipled", label="17. Base Color", frame="steps",
                         inputs={"Roughness": 0.55}),
        },
        links=[
            ("uv:UV", "noise:Vector"),
            ("noise:Fac", "scaled_noise:Value"),
            ("in:Noise Scale", "scaled_noise:Value_001"),
            ("uv:UV", "split:Vector"),
            ("split:Y", "rings:Value"),
            ("in:Frequency", "rings:Value_001"),
            ("rings:Value", "sum:Value"),
            ("scaled_noise:Value", "sum:Value_001"),
            ("sum:Value", "fraction:Value"),
            ("fraction:Value", "one_minus:Value_001"),
            ("one_minus:Value", "contrast:Value"),
            ("in:Contrast", "contrast:Value_001"),
            ("fraction:Value", "profile:Value"),
            ("contrast:Value", "profile:Value_001"),
            ("profile:Value", "power:Value"),
            ("in:Pattern Intensity", "power:Value_001"),
            ("split:X", "t:Value"),
            ("power:Value", "t:Value_001"),
            ("t:Value", "lerp:Factor_Float"),
            ("in:Color A", "lerp:A_Color"),
            ("in:Color B", "lerp:B_Color"),
            ("lerp:Result_Color", "bsdf:Base Color"),
            ("bsdf:BSDF", "out:BSDF"),
            ("lerp:Result_Color", "out:Color"),
            ("noise:Fac", "out:Noise"),
            ("uv:UV", "out:UV"),
        ],
    )
