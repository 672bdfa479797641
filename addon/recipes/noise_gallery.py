"""Chapter "Procedural noise" > Types of procedural noise: Gradient, Simplex and Voronoi noise and fBm, each a
reusable shader group in 2D and 3D, shown side by side on labelled tiles (addon/impl/noise_gallery.py)."""

from __future__ import annotations

from ...node_groups import noise as specs
from ..registry import Param, Recipe, register_recipe

CHAPTER = "Procedural noise"
KIND_KEY = "urp_noise"  # on the recipe's materials: the noise they show
KIND_CHOICES = tuple((k, label, f"{label} noise") for k, (label, _f) in specs.KINDS.items())
# Blender's Noise Texture's Dimensions, its names and tooltips.
DIMENSION_CHOICES = (("2D", "2D", "Use the 2D vector (X, Y) as input. The Z component is ignored"),
                     ("3D", "3D", "Use the 3D vector (X, Y, Z) as input"))
# Octaves of each demo tile: one noise each, as the e-book's Gradient, Simplex and Voronoi pictures, and a
# six-octave fBm.
DEMO_OCTAVES = {"GRADIENT": 1, "SIMPLEX": 1, "VORONOI": 1, "FBM": 6}

NOISE = register_recipe(
    Recipe(
        "noise_gallery",
        "Noise Gallery",
        f"{CHAPTER} > Types of procedural noise",
        "Gradient (Perlin), Simplex and Voronoi (Worley) noise and fBm, 2D or 3D, as shader groups with frequency, "
        "amplitude, octaves, lacunarity and gain, shown as emission (Unity: Gradient Noise, Voronoi)",
        ("eevee", "cycles"),
        technique=("Shader groups for Gradient, Simplex (from math nodes), Voronoi and fBm noise "
                   "with Frequency, Octaves, Gain"),
        impl="noise_gallery",
        specs=specs.SPECS,
        skip=("Vector",),
        extra_params=(Param("noise", "Noise", "ENUM", "GRADIENT", choices=KIND_CHOICES,
                            description="Which noise the material shows"),
                      Param("dimensions", "Dimensions", "ENUM", "3D", choices=DIMENSION_CHOICES,
                            description="The noise's dimensions, as Blender's Noise Texture's: 2D reads the "
                                        "vector's X and Y, 3D all three")),
        look_textures=("emission",),  # the noise is shown unlit, as emitted light
    )
)
