"""Colour helpers without bpy: LUT tables, Unity's strip layout, example looks and .cube files (``lut``).

The constants live here so the registry can read them without importing numpy (enabling the add-on imports
neither numpy nor colour-science).
"""

# Unity's LUT sizes for strips (URP Asset > Post-processing > LUT size).
STRIP_SIZES = (16, 32)
DEFAULT_SIZE = 32
# .cube sizes accepted: DaVinci Resolve and Photoshop write 17, 33 and 65; 2 is the smallest table.
CUBE_SIZE_RANGE = (2, 65)

# Example looks made in code (the e-book grades a screen grab in Photoshop; these stand in for that step).
LOOKS = {
    "NIGHT": ("Night", "Day for night: darker, desaturated and shifted towards blue"),
    "BLACK_WHITE": ("High-Contrast B&W", "The chapter's Gradient Map example: luminance through a steep S-curve"),
    "NEUTRAL": ("Neutral", "The identity: the image is unchanged"),
}
