"""Colour helpers without bpy: LUT tables, Unity's strip layout and example looks (``lut``), LUT files through
the OpenColorIO Blender ships (``ocio``).

The constants live here so the registry can read them without importing numpy (enabling the add-on imports
neither numpy nor OpenColorIO).
"""

# Unity's LUT sizes for strips (URP Asset > Post-processing > LUT size).
STRIP_SIZES = (16, 32)
DEFAULT_SIZE = 32
# 3D LUT sizes read from files: DaVinci Resolve and Photoshop write 17, 33 and 65; 2 is the smallest table. A
# larger file is sampled at 65.
CUBE_SIZE_RANGE = (2, 65)
# 1D LUT lengths a .cube may declare (LUT_1D_SIZE).
CUBE_1D_SIZE_RANGE = (2, 65536)

# LUT files read through OpenColorIO (every extension its FileTransform reads that holds a look, not a profile):
# extension -> what writes it. tests/test_lut.py checks each against the running Blender's OCIO.
LUT_FILE_FORMATS = {
    "cube": "Adobe/Iridas or DaVinci Resolve .cube (Resolve, Photoshop, most graders)",
    "3dl": "Autodesk Flame or Lustre 3D LUT",
    "csp": "Cinespace LUT (shaper + 3D)",
    "spi3d": "Sony Pictures Imageworks 3D LUT",
    "spi1d": "Sony Pictures Imageworks 1D LUT",
    "cub": "Truelight cube",
    "clf": "Academy/ASC Common LUT Format",
    "ctf": "Autodesk Color Transform Format",
    "itx": "Iridas ITX",
    "look": "Iridas look",
    "mga": "Pandora MGA",
    "m3d": "Pandora M3D",
    "vf": "Nuke vectorfield",
    "lut": "Houdini or Discreet 1D LUT",
    "cc": "ASC CDL colour correction",
}
# LUT files written (Export LUT): extension -> OpenColorIO Baker format.
LUT_WRITE_FORMATS = {
    "cube": "iridas_cube",
    "3dl": "flame",
    "csp": "cinespace",
    "spi3d": "spi3d",
    "cub": "truelight",
    "clf": "Academy/ASC Common LUT Format",
    "ctf": "Color Transform Format",
    "itx": "iridas_itx",
}

# Grading modes (Unity: Color Grading > Grading Mode). LDR: the LUT grades display values (scene linear through
# sRGB, the Standard view transform). HDR: the LUT grades ACEScc values of the scene-linear image, before a view
# transform that maps highlights, so values above 1 keep their grade (Unity's HDR grading grades in a log space;
# HDRP's Color Lookup reads ACEScc LUTs).
GRADING_MODES = {
    "LDR": ("Low Dynamic Range", "The LUT grades display values (Standard view transform): values above 1 clip"),
    "HDR": ("High Dynamic Range", "The LUT grades the scene-linear image encoded as ACEScc, before a view "
            "transform that maps highlights (AgX): values above 1 keep their grade"),
}
# ACEScc, Academy S-2014-003 ("ACEScc: A Logarithmic Encoding of ACES Data for use within Color Grading Systems",
# sections 4.4 and 4.5), on AP1 (ACEScg) linear values:
#   lin <= 0:          (log2(2^-16) + 9.72) / 17.52
#   lin < 2^-15:       (log2(2^-16 + lin / 2) + 9.72) / 17.52
#   otherwise:         (log2(lin) + 9.72) / 17.52
# and back: cc < (9.72 - 15) / 17.52: (2^(cc 17.52 - 9.72) - 2^-16) 2; cc < (log2(65504) + 9.72) / 17.52:
# 2^(cc 17.52 - 9.72); above: 65504. ACEScc [0, 1] is scene linear 2^-9.72 (0.0012) to 2^7.8 (223).
ACESCC_OFFSET = 9.72
ACESCC_SCALE = 17.52
ACESCC_TOE = 2.0**-15  # below it the encoding's linear toe (2^-16 + lin / 2)
ACESCC_HALF_MAX = 65504.0  # the largest half float: the decoding's ceiling
# The colour space holding ACEScc's primaries (AP1) in Blender's OpenColorIO config (4.5 and later).
ACESCC_LINEAR_SPACE = "ACEScg"

# Example looks made in code (the e-book grades a screen grab in Photoshop; these stand in for that step).
LOOKS = {
    "NIGHT": ("Night", "Day for night: darker, desaturated and shifted towards blue"),
    "BLACK_WHITE": ("High-Contrast B&W", "The chapter's Gradient Map example: luminance through a steep S-curve"),
    "NEUTRAL": ("Neutral", "The identity: the image is unchanged"),
}
