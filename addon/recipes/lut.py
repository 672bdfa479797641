"""Chapter "LUT for color grading": URP's Color Lookup as a compositor group fed by a LUT strip.

The LUT comes from a strip image (Unity's layout, 16 or 32 blocks, e.g. a NeutralLUT.png graded in Krita or
Photoshop), from a LUT file of any format OpenColorIO reads (.cube from DaVinci Resolve or Photoshop, .3dl, .csp, .spi3d,
.clf...; through the PyOpenColorIO Blender ships), or from one of the example looks made in code. Whatever the source, the file gets a packed strip image, so it renders on another machine
without the add-on and without the LUT file (addon/impl/lut.py; the Export LUT operator: addon/impl/lut_tools.py).
"""

from __future__ import annotations

from ...node_groups import lut as specs
from .. import color
from ..base import IMAGE_EXTENSIONS
from ..registry import Param, Recipe, register_recipe

CHAPTER = "LUT for color grading"
STAGE = "color_grading"
# LDR grades display values: Standard is the view transform that leaves them as they are. HDR grades ACEScc values
# of the scene-linear image before a view transform that maps highlights (compat.HIGHLIGHT_VIEW_TRANSFORMS).
VIEW_TRANSFORM = "Standard"
LUT_FILE_EXTENSIONS = tuple("." + ext for ext in color.LUT_FILE_FORMATS)
IMAGE_KEY = "urp_lut"  # on images the recipe made or loaded: what they hold (look, or LUT or strip file + stamp)

LUT_GRADING = register_recipe(
    Recipe(
        "lut_grading",
        "LUT Color Grading",
        f"{CHAPTER} > Color Lookup",
        "The image in display space looked up in a LUT strip (blue picks the block, red along x, green along y), "
        "trilinear, mixed by Contribution (Unity: Volume > Color Lookup with a graded NeutralLUT.png)",
        ("eevee", "cycles"),
        technique=("Compositor group URP Color Lookup: a Unity strip or any LUT file "
                   "OpenColorIO reads, trilinear on display or ACEScc"),
        impl="lut",
        tools="lut_tools",
        specs=(specs.color_lookup,),
        skip=("Image", "Lookup Texture", "LUT Size", "Shaper", "Shaper Size", "Shaper Power", "Domain Min",
              "Domain Max", "HDR"),
        extra_params=(
            Param("lut", "LUT", "PATH", "", extensions=(*IMAGE_EXTENSIONS, *LUT_FILE_EXTENSIONS),
                  description="A LUT strip image (1024 x 32 or 256 x 16, Unity's layout) or a LUT file "
                  "(.cube, .3dl, .csp, .spi3d, .clf and the other formats OpenColorIO reads); empty uses Look"),
            Param("look", "Look", "ENUM", "NIGHT", choices=tuple((k, v[0], v[1]) for k, v in color.LOOKS.items()),
                  description="Example LUT made by the add-on, used when no LUT file is given"),
            Param("grading_mode", "Grading Mode", "ENUM", "LDR",
                  choices=tuple((k, v[0], v[1]) for k, v in color.GRADING_MODES.items()),
                  description="LDR: the LUT grades display values (Standard view transform); HDR: it grades "
                  "the scene-linear image encoded as ACEScc, before a view transform that maps highlights (AgX), "
                  "and a LUT file or strip is read as an ACEScc LUT (Unity: Color Grading > Grading Mode)"),
        ),
        target="SCENE",
    )
)
