"""Node groups of the "Procedural noise" chapter's wood: the stylised graph node for node, and the realistic wood."""

import math

from .spec import GroupSpec, Node, Socket, math_node, srgb_to_linear

# docs/reference-values.md: ColorA #7D490B, ColorB #BB905D (sRGB), as linear values for the colour sockets.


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


# docs/reference-values.md: the realistic wood's grain-line and base colours (shader values, linear), and the
# chapter's third colour, the light late wood the brightest pattern runs to.
GRAIN_COLOR, BASE_COLOR, LIGHT_COLOR = (0.03, 0.012, 0.003, 1.0), (0.25, 0.11, 0.04, 1.0), (0.52, 0.32, 0.19, 1.0)


def _fbm(label, frame, octaves, roughness, lacunarity, normalize, distortion=0.0):
    """Blender's fBm Noise Texture as the chapter's fbm (normalised, unsigned) or musgraveFbm (a signed sum,
    amplitude × lacunarity^-dimension per octave: Roughness = that factor)."""
    return Node("ShaderNodeTexNoise", label=label, frame=frame,
                props={"noise_dimensions": "3D", "noise_type": "FBM", "normalize": normalize},
                inputs={"Scale": 1.0, "Detail": float(octaves - 1), "Roughness": roughness,
                        "Lacunarity": lacunarity, "Distortion": distortion})


def _remap(label, frame, low, high, smooth=False):
    return Node("ShaderNodeMapRange", label=label, frame=frame,
                props={"data_type": "FLOAT", "interpolation_type": "SMOOTHSTEP" if smooth else "LINEAR",
                       "clamp": True},
                inputs={"From Min": low, "From Max": high, "To Min": 0.0, "To Max": 1.0})


def _scale(label, frame, factors):
    return Node("ShaderNodeVectorMath", label=label, frame=frame, props={"operation": "MULTIPLY"},
                inputs={"Vector_001": factors})


def wood_realistic() -> GroupSpec:
    """The chapter's matWood, ported onto Blender's noise nodes (the algorithm, not the Shadertoy code). From the
    object position p × Scale:
    n1 = lerp(fbmDistorted(p × (7.8, 1.17, 1.17)), 1, 0.2) (8 octaves, roughness 0.5, distortion 1.12);
    n2 = lerp(musgraveFbm((n1, n1, n1) × 4.6; 8 octaves, dimension 0, lacunarity 2.5), n1, 0.85);
    dirt = 1 - 0.4 × musgraveFbm(waveX(p × (0.01, 0.15, 0.15)); 15, 0.26, 2.4), waveX(q) = (sin(20 q.x +
    0.4 fbm(3 q; 3 octaves)) / 2 + 1/2, q.y, q.z) (a Wave Texture, phase-matched);
    grain = 1 - 0.2 × smoothstep(0.2, 1, musgraveFbm(p × (500, 6, 1); 2, 2, 2.5));
    pattern = n2 × dirt × grain; colour = lerp(lerp(Grain, Wood, remap(pattern, 0.19, 0.56)), (0.52, 0.32,
    0.19), remap(pattern, 0.56, 1)) ^ 0.4545. Blender's Perlin noise stands in for the chapter's value noise.
    The 0.4545 gamma encodes the colour for the display, as the Shadertoy original shows it: Color is that
    display value; the BSDF's Base Color, a linear value in Blender, takes the colour before it (lit and then
    encoded once by the view transform, where the encoded colour would be encoded twice, pale and flat)."""
    return GroupSpec(
        name="URP Wood Realistic",
        tree_type="ShaderNodeTree",
        version=2,
        description="Realistic wood from distorted fBm, musgrave fBm, wave dirt and fine grain (the e-book's "
                    "realistic wood custom function)",
        inputs=[
            Socket("Grain Color", "COLOR", default=GRAIN_COLOR,
                   description="Colour of the grain lines (the chapter's colA, 0.03, 0.012, 0.003)"),
            Socket("Wood Color", "COLOR", default=BASE_COLOR,
                   description="Colour of the wood between them (the chapter's colB, 0.25, 0.11, 0.04)"),
            Socket("Scale", "FLOAT", default=1.0, min=0.0001, max=10000.0,
                   description="Multiplies the object position: higher, finer wood (the chapter: 1)"),
        ],
        outputs=[
            Socket("BSDF", "SHADER"),
            Socket("Color", "COLOR", description="The wood colour, after the 0.4545 gamma: a display value (the "
                   "BSDF takes the linear colour before it)"),
            Socket("Pattern", "FLOAT", description="n2 × dirt × grain, the value the colours are picked by"),
        ],
        frames={"p": "Object position", "n1": "n1: distorted fBm", "n2": "n2: musgrave fBm of n1",
                "dirt": "Dirt: wave noise along x", "grain": "Fine grain", "colour": "Colour"},
        nodes={
            "coords": Node("ShaderNodeTexCoord", frame="p"),
            "p": Node("ShaderNodeVectorMath", label="p × Scale", frame="p", props={"operation": "SCALE"}),
            "p1": _scale("p × (7.8, 1.17, 1.17)", "n1", (7.8, 1.17, 1.17)),
            "fbm_distorted": _fbm("fbmDistorted (8 octaves, roughness 0.5, distortion 1.12)", "n1", 8, 0.5, 2.0,
                                  True, distortion=1.12),
            "n1": math_node("MULTIPLY_ADD", "lerp(n, 1, 0.2)", "n1", Value_001=0.8, Value_002=0.2),
            "n1_scaled": math_node("MULTIPLY", "× 4.6", "n2", Value_001=4.6),
            "n1_vector": Node("ShaderNodeCombineXYZ", label="(n1, n1, n1) × 4.6", frame="n2"),
            "musgrave": _fbm("musgraveFbm (8 octaves, dimension 0, lacunarity 2.5)", "n2", 8, 1.0, 2.5, False),
            "n2": Node("ShaderNodeMix", label="lerp(musgrave, n1, 0.85)", frame="n2",
                       props={"data_type": "FLOAT", "clamp_factor": True}, inputs={"Factor_Float": 0.85}),
            "q": _scale("q = p × (0.01, 0.15, 0.15)", "dirt", (0.01, 0.15, 0.15)),
            # Blender's bands: 1/2 + sin(20 x + phase - pi/2 + d (2 fbm - 1)) / 2; d = 0.2 and phase pi/2 + 0.2
            # give the chapter's sin(20 x + 0.4 fbm) / 2 + 1/2.
            "wave": Node("ShaderNodeTexWave", label="waveFbmX: sin(20 q.x + 0.4 fbm(3 q))", frame="dirt",
                         props={"wave_type": "BANDS", "bands_direction": "X", "wave_profile": "SIN"},
                         inputs={"Scale": 1.0, "Distortion": 0.2, "Detail": 2.0, "Detail Scale": 3.0,
                                 "Detail Roughness": 1.0, "Phase Offset": math.pi / 2 + 0.2}),
            "q_split": Node("ShaderNodeSeparateXYZ", frame="dirt"),
            "wave_vector": Node("ShaderNodeCombineXYZ", label="(wave, q.y, q.z)", frame="dirt"),
            "dirt_fbm": _fbm("musgraveFbm (15 octaves, dimension 0.26, lacunarity 2.4)", "dirt", 15,
                             2.4 ** -0.26, 2.4, False),
            "dirt": math_node("MULTIPLY_ADD", "1 - 0.4 × musgrave", "dirt", Value_001=-0.4, Value_002=1.0),
            "g": _scale("p × (500, 6, 1)", "grain", (500.0, 6.0, 1.0)),
            "grain_fbm": _fbm("musgraveFbm (2 octaves, dimension 2, lacunarity 2.5)", "grain", 2, 2.5 ** -2.0,
                              2.5, False),
            "grain_step": _remap("smoothstep(0.2, 1, musgrave)", "grain", 0.2, 1.0, smooth=True),
            "grain": math_node("MULTIPLY_ADD", "1 - 0.2 × smoothstep", "grain", Value_001=-0.2, Value_002=1.0),
            "dirty": math_node("MULTIPLY", "n2 × dirt", "colour"),
            "pattern": math_node("MULTIPLY", "× grain", "colour"),
            "t1": _remap("remap01(pattern, 0.19, 0.56)", "colour", 0.19, 0.56),
            "t2": _remap("remap01(pattern, 0.56, 1)", "colour", 0.56, 1.0),
            "wood": Node("ShaderNodeMix", label="lerp(Grain, Wood)", frame="colour",
                         props={"data_type": "RGBA", "clamp_factor": True}),
            "light": Node("ShaderNodeMix", label="lerp(…, (0.52, 0.32, 0.19))", frame="colour",
                          props={"data_type": "RGBA", "clamp_factor": True}, inputs={"B_Color": LIGHT_COLOR}),
            "gamma": Node("ShaderNodeGamma", label="pow(colour, 0.4545)", frame="colour",
                          inputs={"Gamma": 0.4545}),
            "bsdf": Node("ShaderNodeBsdfPrincipled", frame="colour", inputs={"Roughness": 0.55}),
        },
        links=[
            ("coords:Object", "p:Vector"),
            ("in:Scale", "p:Scale"),
            ("p:Vector", "p1:Vector"),
            ("p1:Vector", "fbm_distorted:Vector"),
            ("fbm_distorted:Fac", "n1:Value"),
            ("n1:Value", "n1_scaled:Value"),
            ("n1_scaled:Value", "n1_vector:X"),
            ("n1_scaled:Value", "n1_vector:Y"),
            ("n1_scaled:Value", "n1_vector:Z"),
            ("n1_vector:Vector", "musgrave:Vector"),
            ("musgrave:Fac", "n2:A_Float"),
            ("n1:Value", "n2:B_Float"),
            ("p:Vector", "q:Vector"),
            ("q:Vector", "wave:Vector"),
            ("q:Vector", "q_split:Vector"),
            ("wave:Fac", "wave_vector:X"),
            ("q_split:Y", "wave_vector:Y"),
            ("q_split:Z", "wave_vector:Z"),
            ("wave_vector:Vector", "dirt_fbm:Vector"),
            ("dirt_fbm:Fac", "dirt:Value"),
            ("p:Vector", "g:Vector"),
            ("g:Vector", "grain_fbm:Vector"),
            ("grain_fbm:Fac", "grain_step:Value"),
            ("grain_step:Result", "grain:Value"),
            ("n2:Result_Float", "dirty:Value"),
            ("dirt:Value", "dirty:Value_001"),
            ("dirty:Value", "pattern:Value"),
            ("grain:Value", "pattern:Value_001"),
            ("pattern:Value", "t1:Value"),
            ("pattern:Value", "t2:Value"),
            ("t1:Result", "wood:Factor_Float"),
            ("in:Grain Color", "wood:A_Color"),
            ("in:Wood Color", "wood:B_Color"),
            ("t2:Result", "light:Factor_Float"),
            ("wood:Result_Color", "light:A_Color"),
            ("light:Result_Color", "gamma:Color"),
            ("light:Result_Color", "bsdf:Base Color"),
            ("bsdf:BSDF", "out:BSDF"),
            ("gamma:Color", "out:Color"),
            ("pattern:Value", "out:Pattern"),
        ],
    )
