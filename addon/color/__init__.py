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

# Example looks made in code (the e-book grades a screen grab in Photoshop; these stand in for that step).
LOOKS = {
    "NIGHT": ("Night", "Day for night: darker, desaturated and shifted towards blue"),
    "BLACK_WHITE": ("High-Contrast B&W", "The chapter's Gradient Map example: luminance through a steep S-curve"),
    "NEUTRAL": ("Neutral", "The identity: the image is unchanged"),
}
