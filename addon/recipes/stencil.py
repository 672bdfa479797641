"""Chapter "Stencils": the magnifying glass that sees through the desk (Render Objects with a stencil reference).

URP draws the lens into the stencil buffer only and then the desk where the stencil is not 1. Blender has no
stencil buffer; the same image comes from view layers and a mask:
- the lens goes into its own collection, left out of the render layers, so it never shows (ColorMask 0);
- "URP See-Through Hidden" renders the scene without the see-through collection (the desk);
- "URP Stencil Mask" renders everything in plain black with a Cryptomatte pass, and the lens's matte is the
  stencil: its coverage, following the lens however it moves;
- the "URP Stencil" compositor group shows the layer without the desk where the mask is (Compare Not Equal) or
  outside it (Equal).
Clear puts the lens back in its collections and removes the layers.

Mode Silhouette is the chapter's motivation (TUNIC's character drawn as a silhouette where props hide him): the
chosen collection's objects drawn in a flat colour, with an optional outline, wherever other geometry hides them.
"URP Silhouette Full" renders them alone and "URP Silhouette Seen" with everything, both in plain black with a
Cryptomatte pass: full coverage minus seen coverage is what is hidden, and the "URP Silhouette" compositor group
paints it. What it does in Blender: addon/impl/stencil.py.
"""

from __future__ import annotations

from ...node_groups import stencil as specs
from ..registry import Param, Recipe, register_recipe

CHAPTER = "Stencils"
STAGE = "stencil"
MASK_COLLECTION = "URP Stencil Mask"
HIDDEN_LAYER = "URP See-Through Hidden"
MASK_LAYER = "URP Stencil Mask"
MASK_MATERIAL = "URP Stencil Mask"
HOME_KEY = "urp_stencil_collections"  # on the lens: the collections it was in before
COMPARE = (("NOT_EQUAL", "Not Equal", "The see-through objects are hidden inside the lens (Unity: Not Equal)"),
           ("EQUAL", "Equal", "The see-through objects show only inside the lens (Unity: Equal)"))
# Samples of the mask layer: enough for an anti-aliased lens edge, whatever the scene's (0 would use those).
MASK_SAMPLES = 4
LENS_TYPES = ("MESH", "CURVE", "SURFACE", "META", "FONT")
# The group inputs the recipe links or sets itself (no parameters).
INPUTS = ("Image", "Without See-Through", "Mask", "Equal")
MODES = (("LENS", "Lens", "A lens object reveals what the see-through collection hides (the chapter's magnifying "
          "glass)"),
         ("SILHOUETTE", "Silhouette", "The silhouette collection's objects are drawn in a flat colour wherever "
          "other geometry hides them (the chapter's TUNIC character)"))
# The settings of one mode (Param.active_when: greyed in the sidebar in the other mode).
LENS_ONLY, SILHOUETTE_ONLY = (("mode", ("LENS",)),), (("mode", ("SILHOUETTE",)),)
FULL_LAYER = "URP Silhouette Full"  # the chosen objects alone: their full coverage
SEEN_LAYER = "URP Silhouette Seen"  # everything: the chosen objects' coverage where they are seen
SILHOUETTE_INPUTS = ("Image", "Full", "Seen", "Color", "Outline", "Outline Color")
# A flat, saturated blue: a silhouette reads as "behind" in any lighting (TUNIC's is one flat colour).
SILHOUETTE_COLOR = (0.05, 0.3, 1.0)
OUTLINE_COLOR = (0.9, 0.95, 1.0)

STENCIL_XRAY = register_recipe(
    Recipe(
        "stencil_xray",
        "Stencil X-Ray Lens",
        f"{CHAPTER} > Renderer Features",
        "A lens object reveals what the see-through collection hides: view layers without the see-through "
        "objects and a Cryptomatte mask of the lens, mixed by Compare (Unity: Render Objects Mask and "
        "SeeThrough with stencil reference 1, Compare Not Equal / Equal)",
        ("eevee", "cycles"),
        technique=("Two more view layers (without the see-through, a Cryptomatte lens mask; or silhouette "
                   "coverage) in the compositor"),
        impl="stencil",
        # Only the first group could give parameters (param_groups), and skip takes all its inputs: they are below.
        specs=(specs.stencil, specs.silhouette),
        skip=INPUTS,
        extra_params=(
            Param("mode", "Mode", "ENUM", "LENS", choices=MODES,
                  description="Lens: a lens reveals what the see-through collection hides. Silhouette: the "
                  "silhouette collection is drawn in a flat colour where other geometry hides it"),
            Param("lens", "Lens", "OBJECT", "", object_types=LENS_TYPES, active_when=LENS_ONLY,
                  description="The object whose outline reveals (Unity: the lens in the Mask layer); it is not "
                  "rendered itself"),
            Param("see_through", "See-Through", "COLLECTION", "", active_when=LENS_ONLY,
                  description="The collection the lens sees through (Unity: the SeeThrough layer, the desk)"),
            Param("compare", "Compare", "ENUM", "NOT_EQUAL", choices=COMPARE, active_when=LENS_ONLY,
                  description="Not Equal: hidden inside the lens. Equal: shown only inside it"),
            Param("silhouette", "Silhouette", "COLLECTION", "", active_when=SILHOUETTE_ONLY,
                  description="Mode Silhouette: the collection whose objects show as a silhouette where other "
                  "geometry hides them (the character)"),
            Param("color", "Color", "COLOR", SILHOUETTE_COLOR, active_when=SILHOUETTE_ONLY,
                  description="Mode Silhouette: the silhouette's flat colour"),
            Param("outline", "Outline", "INT", 2, min=0, max=specs.OUTLINE_MAX, active_when=SILHOUETTE_ONLY,
                  description="Mode Silhouette: width of the silhouette's outline in pixels, inside its edge "
                  "(0: none)"),
            Param("outline_color", "Outline Color", "COLOR", OUTLINE_COLOR, active_when=SILHOUETTE_ONLY,
                  description="Mode Silhouette: the outline's colour"),
        ),
        target="SCENE",
    )
)
