"""Chapter "Ambient occlusion": URP's Screen Space Ambient Occlusion renderer feature.

By default the compositor group computes URP's SSAO from the depth and normal passes and the camera (samples in
the normal's hemisphere within Radius, rotated per pixel by interleaved gradient or blue noise), so both engines
give the same image from the same passes. Method Engine takes each engine's own AO pass over Radius instead
(EEVEE: horizon scan; Cycles: AO rays). Either is applied as URP does in its lit pass (ambient light darkened fully,
the lights' light by Direct Lighting Strength, split the same way in both engines), or with After Opaque to the whole
image, with Intensity, Falloff Distance, URP's blur of Blur Quality (High: depth-guided bilateral; Medium: Gaussian;
Low: Kawase) and optional half resolution (addon/impl/ssao.py). Source Depth rebuilds the normals from the depth
pass as URP's ReconstructNormal does (Normal Quality: 1, 5 or 9 depth texels) instead of reading the Normal pass.
"""

from __future__ import annotations

from ...node_groups import ssao as specs
from ..registry import Param, Recipe, register_recipe

CHAPTER = "Ambient occlusion"
STAGE = "ambient_occlusion"
QUALITY = (("LOW", "Low", ""), ("MEDIUM", "Medium", ""), ("HIGH", "High", ""))
# URP's sample counts per quality; EEVEE's horizon scan takes them as steps with Method Engine (Cycles uses the
# render samples).
SAMPLES = {"LOW": 4, "MEDIUM": 8, "HIGH": 12}
# URP's blur qualities: Low Kawase, Medium Gaussian, High bilateral (node_groups/ssao.py BLUR_TAPS; the group's
# Blur Quality input 0, 1, 2); High's bilateral blur (Blender's Bilateral Blur) reaches BLUR_SIZE pixels.
BLUR = {"LOW": 0, "MEDIUM": 1, "HIGH": 2}
BLUR_SIZE = 4
METHODS = (
    ("INTERLEAVED_GRADIENT", "Interleaved Gradient", "URP's SSAO in the compositor, the kernel rotated per pixel "
     "by interleaved gradient noise"),
    ("BLUE_NOISE", "Blue Noise", "URP's SSAO in the compositor, the kernel rotated per pixel by a tileable "
     "blue-noise texture"),
    ("ENGINE", "Engine", "The engine's own AO pass over Radius (EEVEE: horizon scan; Cycles: AO rays), applied as "
     "URP applies its occlusion"),
)
SOURCES = (  # Unity: Source (node_groups/ssao.py SOURCES)
    ("DEPTH_NORMALS", "Depth Normals", "The normals of the Normal pass"),
    ("DEPTH", "Depth", "Normals rebuilt from the depth pass as URP's ReconstructNormal does (Normal Quality); no "
     "Normal pass read"),
)
# The passes the group reads (the engine's AO pass too, linked for Method Engine whichever method is chosen; Cycles'
# indirect light, which EEVEE's Diffuse and Glossy Light passes already hold).
PASSES = ("use_pass_ambient_occlusion", "use_pass_z", "use_pass_normal", "use_pass_diffuse_direct",
          "use_pass_diffuse_indirect", "use_pass_diffuse_color", "use_pass_glossy_direct", "use_pass_glossy_indirect",
          "use_pass_glossy_color", "use_pass_emit")
# Group inputs the apply sets (the rest of the group's inputs are parameters).
SET_BY_APPLY = ("Image", *specs.AO_PASSES, *specs.INDIRECT_PASSES,
                "Blur Quality", "Blur Size", "Samples", "Blue Noise", "Blue Noise Texture",
                "Use Engine Occlusion", "Ambient", "After Opaque", *specs.CAMERA_INPUTS)


SSAO = register_recipe(
    Recipe(
        "ssao",
        "Ambient Occlusion",
        f"{CHAPTER} > SSAO properties",
        "URP's SSAO computed in the compositor from the depth and normal passes (or the engine's AO pass): "
        "samples in the normal's hemisphere within Radius, scaled by Intensity, faded out towards Falloff "
        "Distance, blurred with depth and normals as the guide, darkening ambient light fully and the lights' light "
        "by Direct Lighting Strength, or the whole image with After Opaque (Unity: Screen Space Ambient Occlusion "
        "renderer feature)",
        ("eevee", "cycles"),
        technique=("Compositor group URP Ambient Occlusion: URP's SSAO from the Depth and "
                   "Normal passes, alike in both engines"),
        impl="ssao",
        specs=(specs.ambient_occlusion,),
        skip=SET_BY_APPLY,
        extra_params=(
            Param("method", "Method", "ENUM", "INTERLEAVED_GRADIENT", choices=METHODS,
                  description="Unity: Method (Interleaved Gradient, Blue Noise), or Engine: the engine's own AO "
                  "pass instead of URP's SSAO"),
            Param("samples", "Samples", "ENUM", "LOW", choices=QUALITY,
                  description="Unity: Samples (Low 4, Medium 8, High 12 per pixel); EEVEE horizon-scan steps with "
                  "Method Engine. Cycles' AO pass traces one AO ray per render sample"),
            Param("blur_quality", "Blur Quality", "ENUM", "HIGH", choices=QUALITY,
                  description="Unity: Blur Quality: Low Kawase (one pass of 4 half-texel taps), Medium Gaussian "
                  "(7 texels along x then y), High bilateral (guided by depth and normals, 4 pixels)"),
            Param("source", "Source", "ENUM", "DEPTH_NORMALS", choices=SOURCES,
                  description="Unity: Source: Depth Normals reads the Normal pass; Depth rebuilds each pixel's "
                  "normal from the depth pass (Normal Quality) and reads no Normal pass"),
            Param("normal_quality", "Normal Quality", "ENUM", "MEDIUM", choices=QUALITY,
                  active_when=(("source", ("DEPTH",)),),
                  description="Unity: Normal Quality, with Source Depth: depth texels read to rebuild a normal "
                  "(Low 1: next texel; Medium 5: the nearer neighbour; High 9: the better extrapolation)"),
            Param("after_opaque", "After Opaque", "BOOL", False,
                  description="Unity: After Opaque: the whole image multiplied by 1 - occlusion after the render, "
                  "instead of darkening the lighting (ambient fully, lights by Direct Lighting Strength, which "
                  "After Opaque ignores)"),
        ),
        target="SCENE",
    )
)
