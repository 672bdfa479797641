"""Node group of the "Volumetrics" chapter: the raymarched cloud as a volume shader in a unit-cube domain.

Unity marches the view ray through the cube in a custom function, adding up density samples, and marches a
second ray to the light from each sample. Both Blender engines march volumes themselves, so the group gives
them the density the chapter samples, per unit of length (a sample per Step Size, times Density Scale), and
the engines do the marching: EEVEE in its froxel grid with Volume Shadows, Cycles exactly.
"""

from .spec import GroupSpec, Node, Socket, math_node, srgb_to_linear

STAGES = {1: "Sphere", 2: "3D texture", 3: "Lit"}  # the chapter's Raymarchv1, v2 and v3 shaders
OFFSET = (0.52, 0.5, 0.5)  # docs/reference-values.md: moves the 3D texture inside the cube
SHADOW_COLOR = srgb_to_linear((0.53, 0.61, 0.69)) + (1.0,)
SPHERE_STEP_DENSITY = 0.1  # the chapter's v1 adds 0.1 per step inside the sphere


def cloud() -> GroupSpec:
    """sample = 0.1 inside the sphere (stage 1) or the cloud texture at clamp(p + Offset, 0, 1) (stages 2 and 3);
    density per unit of length = sample × Density Scale / Step Size. Stages 1 and 2 are unlit as in the
    chapter: the volume glows white by its density and hides what lies behind by it (alpha = 1 - e^-density).
    Stage 3 is the chapter's lerp(Shadow Color, Color, light) with light = Darkness Threshold + (1 - Darkness
    Threshold) × the sunlight reaching each sample: extinction = density × Light Absorb; where no sunlight
    reaches, the volume glows lerp(Shadow Color, Color, Darkness Threshold); it scatters the sun with albedo
    (Color - Shadow Color) × (1 - Darkness Threshold) × Transmittance, so a sun of strength 4π (12.57) in full
    adds up to Color (single scattering, isotropic)."""
    return GroupSpec(
        name="URP Cloud",
        tree_type="ShaderNodeTree",
        version=1,
        description="Raymarched cloud density and lighting for a cube domain (the e-book's Raymarch shaders)",
        inputs=[
            Socket("Stage", "INT", default=3, min=1, max=3,
                   description="1: a sphere of density (Raymarchv1); 2: density from a 3D texture (v2); "
                   "3: lit by the sun, with absorption and shadow colour (v3)"),
            Socket("Step Size", "FLOAT", default=0.02, min=0.0001, max=10.0, subtype="DISTANCE",
                   description="Distance between the chapter's density samples: each sample counts for this "
                   "length (Unity: stepSize)"),
            Socket("Density Scale", "FLOAT", default=0.11, min=0.0, max=100.0,
                   description="Density added per sample (Unity: densityScale)"),
            Socket("Sphere Radius", "FLOAT", default=0.45, min=0.0, max=10.0, subtype="DISTANCE",
                   description="Stage 1: radius of the sphere at the object's origin (Unity: sphere.w)"),
            Socket("Offset", "VECTOR", default=OFFSET, min=-100.0, max=100.0, subtype="TRANSLATION",
                   description="Stages 2 and 3: moves the 3D texture inside the cube (Unity: offset)"),
            Socket("Light Absorb", "FLOAT", default=2.02, min=0.0, max=100.0,
                   description="Stage 3: how much light the cloud absorbs and scatters away per density "
                   "(Unity: lightAbsorb)"),
            Socket("Darkness Threshold", "FLOAT", default=0.15, min=0.0, max=1.0, subtype="FACTOR",
                   description="Stage 3: the light left where none reaches, in Shadow Color (Unity: "
                   "darknessThreshold)"),
            Socket("Transmittance", "FLOAT", default=0.97, min=0.0, max=1.0, subtype="FACTOR",
                   description="Stage 3: scales the light the cloud scatters (Unity: transmittance, the "
                   "starting value)"),
            Socket("Color", "COLOR", default=(1.0, 1.0, 1.0, 1.0), description="Stage 3: lit colour (Unity: color)"),
            Socket("Shadow Color", "COLOR", default=SHADOW_COLOR,
                   description="Stage 3: colour where no light reaches (Unity: shadowColor)"),
        ],
        outputs=[Socket("Volume", "SHADER"), Socket("Density", "FLOAT", description="Density per unit of length")],
        frames={"sphere": "Stage 1: sphere", "texture": "Stages 2 and 3: 3D texture at p + Offset (clamped)",
                "density": "Density per unit of length", "unlit": "Stages 1 and 2: unlit",
                "lit": "Stage 3: lit"},
        nodes={
            "coords": Node("ShaderNodeTexCoord", frame="sphere"),
            "radius": Node("ShaderNodeVectorMath", label="distance to the centre", frame="sphere",
                           props={"operation": "LENGTH"}),
            "inside": math_node("LESS_THAN", "inside the sphere", "sphere"),
            "sphere": math_node("MULTIPLY", f"× {SPHERE_STEP_DENSITY:g} per step", "sphere",
                                Value_001=SPHERE_STEP_DENSITY),
            "shifted": Node("ShaderNodeVectorMath", label="p + Offset", frame="texture", props={"operation": "ADD"}),
            "clamp_low": Node("ShaderNodeVectorMath", label="clamp (Unity: sampler Clamp)", frame="texture",
                              props={"operation": "MAXIMUM"}, inputs={"Vector_001": (0.0, 0.0, 0.0)}),
            "uvw": Node("ShaderNodeVectorMath", label="0..1", frame="texture", props={"operation": "MINIMUM"},
                        inputs={"Vector_001": (1.0, 1.0, 1.0)}),
            "noise": Node("ShaderNodeTexNoise", label="Cloud noise (fBm)", frame="texture",
                          props={"noise_dimensions": "3D", "noise_type": "FBM", "normalize": True},
                          inputs={"Scale": 4.0, "Detail": 5.0, "Roughness": 0.55, "Lacunarity": 2.0,
                                  "Distortion": 0.0}),
            "puffs": Node("ShaderNodeMapRange", label="puffs: noise 0.35..0.68 → 0..1", frame="texture",
                          props={"data_type": "FLOAT", "interpolation_type": "LINEAR", "clamp": True},
                          inputs={"From Min": 0.35, "From Max": 0.68}),
            "centred": Node("ShaderNodeVectorMath", label="uvw - 0.5", frame="texture",
                            props={"operation": "SUBTRACT"}, inputs={"Vector_001": (0.5, 0.5, 0.5)}),
            "reach": Node("ShaderNodeVectorMath", label="distance to the texture's centre", frame="texture",
                          props={"operation": "LENGTH"}),
            "envelope": Node("ShaderNodeMapRange", label="fades out towards the texture's edge", frame="texture",
                             props={"data_type": "FLOAT", "interpolation_type": "SMOOTHSTEP", "clamp": True},
                             inputs={"From Min": 0.48, "From Max": 0.15}),
            "texture": math_node("MULTIPLY", "3D texture sample", "texture"),
            "is_sphere": math_node("COMPARE", "Stage 1?", "density", Value_001=1.0, Value_002=0.5),
            "sample": Node("ShaderNodeMix", label="sample", frame="density",
                           props={"data_type": "FLOAT", "clamp_factor": True}),
            "per_step": math_node("MULTIPLY", "× Density Scale", "density"),
            "density": math_node("DIVIDE", "/ Step Size", "density"),
            "glow": Node("ShaderNodeEmission", label="glows by density", frame="unlit",
                         inputs={"Color": (1.0, 1.0, 1.0, 1.0)}),
            "hide": Node("ShaderNodeVolumeAbsorption", label="hides what is behind", frame="unlit",
                         inputs={"Color": (0.0, 0.0, 0.0, 1.0)}),
            "unlit": Node("ShaderNodeAddShader", frame="unlit"),
            "extinction": math_node("MULTIPLY", "density × Light Absorb", "lit"),
            "share": Node("ShaderNodeMix", label="Color - Shadow Color: the sun's share", frame="lit",
                          props={"data_type": "RGBA", "blend_type": "SUBTRACT", "clamp_result": True},
                          inputs={"Factor_Float": 1.0}),
            "keep": math_node("SUBTRACT", "1 - Darkness Threshold", "lit", Value=1.0),
            "sunlit": math_node("MULTIPLY", "× Transmittance", "lit"),
            "albedo": Node("ShaderNodeVectorMath", label="scattered share", frame="lit",
                           props={"operation": "SCALE"}),
            "scatter": Node("ShaderNodeVolumeScatter", label="scatters the sun (density × albedo)", frame="lit",
                            inputs={"Anisotropy": 0.0}),
            # Volume Scatter's colour scales its extinction too: absorbing the rest keeps the extinction at
            # density × Light Absorb in every channel, whatever the colours.
            "absorb": Node("ShaderNodeVolumeAbsorption", label="absorbs the rest (density × (1 - albedo))",
                           frame="lit"),
            "medium": Node("ShaderNodeAddShader", frame="lit"),
            "floor_color": Node("ShaderNodeMix", label="lerp(Shadow Color, Color, Darkness Threshold)",
                                frame="lit", props={"data_type": "RGBA", "clamp_factor": True}),
            "shadow": Node("ShaderNodeEmission", label="the light of full shadow", frame="lit"),
            "lit": Node("ShaderNodeAddShader", frame="lit"),
            "is_lit": math_node("COMPARE", "Stage 3?", "lit", Value_001=3.0, Value_002=0.5),
            "stage": Node("ShaderNodeMixShader", label="Stage", frame="lit"),
        },
        links=[
            ("coords:Object", "radius:Vector"),
            ("radius:Value", "inside:Value"),
            ("in:Sphere Radius", "inside:Value_001"),
            ("inside:Value", "sphere:Value"),
            ("coords:Object", "shifted:Vector"),
            ("in:Offset", "shifted:Vector_001"),
            ("shifted:Vector", "clamp_low:Vector"),
            ("clamp_low:Vector", "uvw:Vector"),
            ("uvw:Vector", "noise:Vector"),
            ("noise:Fac", "puffs:Value"),
            ("uvw:Vector", "centred:Vector"),
            ("centred:Vector", "reach:Vector"),
            ("reach:Value", "envelope:Value"),
            ("puffs:Result", "texture:Value"),
            ("envelope:Result", "texture:Value_001"),
            ("in:Stage", "is_sphere:Value"),
            ("is_sphere:Value", "sample:Factor_Float"),
            ("texture:Value", "sample:A_Float"),
            ("sphere:Value", "sample:B_Float"),
            ("sample:Result_Float", "per_step:Value"),
            ("in:Density Scale", "per_step:Value_001"),
            ("per_step:Value", "density:Value"),
            ("in:Step Size", "density:Value_001"),
            ("density:Value", "glow:Strength"),
            ("density:Value", "hide:Density"),
            ("glow:Emission", "unlit:Shader"),
            ("hide:Volume", "unlit:Shader_001"),
            ("density:Value", "extinction:Value"),
            ("in:Light Absorb", "extinction:Value_001"),
            ("in:Color", "share:A_Color"),
            ("in:Shadow Color", "share:B_Color"),
            ("in:Darkness Threshold", "keep:Value_001"),
            ("keep:Value", "sunlit:Value"),
            ("in:Transmittance", "sunlit:Value_001"),
            ("share:Result_Color", "albedo:Vector"),
            ("sunlit:Value", "albedo:Scale"),
            ("albedo:Vector", "scatter:Color"),
            ("extinction:Value", "scatter:Density"),
            ("albedo:Vector", "absorb:Color"),
            ("extinction:Value", "absorb:Density"),
            ("scatter:Volume", "medium:Shader"),
            ("absorb:Volume", "medium:Shader_001"),
            ("in:Darkness Threshold", "floor_color:Factor_Float"),
            ("in:Shadow Color", "floor_color:A_Color"),
            ("in:Color", "floor_color:B_Color"),
            ("floor_color:Result_Color", "shadow:Color"),
            ("extinction:Value", "shadow:Strength"),
            ("medium:Shader", "lit:Shader"),
            ("shadow:Emission", "lit:Shader_001"),
            ("in:Stage", "is_lit:Value"),
            ("is_lit:Value", "stage:Fac"),
            ("unlit:Shader", "stage:Shader"),
            ("lit:Shader", "stage:Shader_001"),
            ("stage:Shader", "out:Volume"),
            ("density:Value", "out:Density"),
        ],
    )
