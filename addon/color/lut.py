"""3D LUTs as numpy tables, Unity's strip layout, example looks, and the .cube checker (files: ``ocio``).

No bpy here: the recipe moves pixels between these arrays and Blender images, and the tests and the benchmark
use the same functions.

A table has shape (N, N, N, 3) and is indexed ``table[r, g, b]`` (colour-science's ``LUT3D.table`` layout).
Unity's strip (the e-book's NeutralLUT.png) is N blocks of N x N side by side: the block is blue, x inside a
block is red, y is green with green 0 on the bottom row. Strips here are arrays of shape (N, N * N, 3) whose
row 0 is that bottom row (Blender's pixel order); image files store the top row first, so readers and writers
flip. Values are display values, read without any colour-space conversion (Unity: sRGB (Color Texture) off).
"""

from __future__ import annotations

import codecs
import math
import os
import re

import numpy as np

from . import CUBE_1D_SIZE_RANGE, CUBE_SIZE_RANGE, DEFAULT_SIZE, LOOKS, STRIP_SIZES  # noqa: F401  (constants without numpy)
from . import ACESCC_HALF_MAX, ACESCC_OFFSET, ACESCC_SCALE, ACESCC_TOE, GRADING_MODES

# Rec. 709 luma weights, applied to display values as a paint program's gradient map does.
_LUMA = np.array([0.2126, 0.7152, 0.0722])


class LUTError(ValueError):
    """A LUT file or strip that cannot be used; the message names the file and, for .cube, the line."""


def neutral(size: int = DEFAULT_SIZE) -> np.ndarray:
    """The identity table: ``table[r, g, b] = (r, g, b) / (size - 1)``."""
    axis = np.linspace(0.0, 1.0, size)
    r, g, b = np.meshgrid(axis, axis, axis, indexing="ij")
    return np.stack([r, g, b], axis=-1)


def _smoothstep(x, lo, hi):
    t = np.clip((x - lo) / (hi - lo), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def grade(rgb: np.ndarray, look: str) -> np.ndarray:
    """Apply an example look to display RGB values in [0, 1] (any shape ending in 3)."""
    rgb = np.asarray(rgb, dtype=np.float64)
    if look == "NEUTRAL":
        return rgb.copy()
    luma = rgb @ _LUMA
    if look == "BLACK_WHITE":
        return np.repeat(_smoothstep(luma, 0.25, 0.75)[..., None], 3, axis=-1)
    if look == "NIGHT":
        # Half the saturation, darker through a gamma, tinted blue: near the sample project's NightLUT.png.
        desaturated = luma[..., None] + 0.5 * (rgb - luma[..., None])
        dark = np.clip(desaturated, 0.0, 1.0) ** 1.2
        return np.clip(dark * np.array([0.19, 0.33, 0.64]) + np.array([0.0, 0.0, 0.02]), 0.0, 1.0)
    raise LUTError(f"unknown look {look!r}; looks: {', '.join(LOOKS)}")


def look_table(look: str, size: int = DEFAULT_SIZE, mode: str = "LDR") -> np.ndarray:
    """The example ``look`` as a table: of display values (``mode`` LDR, ``grade``) or of ACEScc values (HDR,
    ``grade_hdr``)."""
    if mode == "HDR":
        return grade_hdr(neutral(size), look)
    if mode != "LDR":
        raise LUTError(f"unknown grading mode {mode!r}; modes: {', '.join(GRADING_MODES)}")
    return grade(neutral(size), look)


# ----------------------------------------------------------------------------------------- ACEScc (HDR mode)

# AP1 (ACEScg) luminance weights: the Y row of AP1 to XYZ, Academy TB-2014-004.
_LUMA_AP1 = np.array([0.2722287168, 0.6740817658, 0.0536895174])


def acescc_encode(linear) -> np.ndarray:
    """AP1 linear -> ACEScc (S-2014-003; the formula in ``addon/color/__init__.py``), as the compositor group
    computes it: max(x, 2^-16 + x / 2) is the toe below 2^-15 and x above, x = max(lin, 0)."""
    x = np.maximum(np.asarray(linear, dtype=np.float64), 0.0)
    knee = np.maximum(x, ACESCC_TOE / 2 + x / 2)
    return (np.log2(knee) + ACESCC_OFFSET) / ACESCC_SCALE


def acescc_decode(cc) -> np.ndarray:
    """ACEScc -> AP1 linear (S-2014-003): min(e, 2 e - 2^-15) with e = 2^(cc 17.52 - 9.72), at most 65504."""
    e = np.exp2(np.asarray(cc, dtype=np.float64) * ACESCC_SCALE - ACESCC_OFFSET)
    return np.minimum(np.minimum(e, 2.0 * e - ACESCC_TOE), ACESCC_HALF_MAX)


# The LDR Night look's white, display (0.19, 0.33, 0.64), is Rec.709 linear (0.03, 0.09, 0.39): on AP1, about these.
_NIGHT_GAINS = np.array([0.067, 0.089, 0.349])
ACESCC_GREY = float(acescc_encode(0.18))  # 18 % grey in ACEScc (0.4136): the pivot of the HDR looks' contrast


def grade_hdr(cc: np.ndarray, look: str) -> np.ndarray:
    """Apply an example look to ACEScc values (any shape ending in 3), giving ACEScc values: the looks of
    ``grade`` made for HDR grading, in log space and without a clip, so highlights keep their order (two values
    above 1 stay distinct). Night: half the saturation (in linear), a contrast of 1.2 about 18 % grey (the LDR
    look's gamma 1.2) and the LDR look's tint as gains on AP1, _NIGHT_GAINS (darker and blue);
    High-Contrast B&W: the AP1 luminance with a contrast of 1.6 about 18 % grey; Neutral: the identity."""
    cc = np.asarray(cc, dtype=np.float64)
    if look == "NEUTRAL":
        return cc.copy()
    linear = acescc_decode(cc)
    luma = linear @ _LUMA_AP1
    if look == "BLACK_WHITE":
        y = acescc_encode(luma)
        return np.repeat((ACESCC_GREY + 1.6 * (y - ACESCC_GREY))[..., None], 3, axis=-1)
    if look == "NIGHT":
        desaturated = acescc_encode(luma[..., None] + 0.5 * (linear - luma[..., None]))
        tint = np.log2(_NIGHT_GAINS) / ACESCC_SCALE
        return ACESCC_GREY + 1.2 * (desaturated - ACESCC_GREY) + tint
    raise LUTError(f"unknown look {look!r}; looks: {', '.join(LOOKS)}")


def apply_hdr(table: np.ndarray, cc: np.ndarray, contribution: float = 1.0) -> np.ndarray:
    """The HDR lookup as the compositor group makes it, on ACEScc values: trilinear in ``table`` over ACEScc [0,
    1] (clamped there), plus how far the input lies beyond [0, 1] (so past the LUT's edges the grade goes on with
    the edge's offset: an identity LUT changes no value, however dark or bright), lerped by ``contribution``."""
    cc = np.asarray(cc, dtype=np.float64)
    inside = np.clip(cc, 0.0, 1.0)
    graded = apply_trilinear(table, inside) + (cc - inside)
    return cc + contribution * (graded - cc)


# --------------------------------------------------------------------------------------------------- strips


def strip_size(width: int, height: int, sizes=STRIP_SIZES) -> int:
    """N for a strip of N blocks of N x N (width N * N, height N), or LUTError naming what is accepted."""
    if height in sizes and width == height * height:
        return height
    accepted = " or ".join(f"{n * n} x {n}" for n in sizes)
    raise LUTError(f"a LUT strip is {accepted} pixels ({' or '.join(map(str, sizes))} blocks), not "
                   f"{width} x {height}")


def table_to_strip(table: np.ndarray) -> np.ndarray:
    """(N, N, N, 3) table -> (N, N * N, 3) strip, row 0 = green 0: ``strip[g, b * N + r] = table[r, g, b]``."""
    n = table.shape[0]
    return np.ascontiguousarray(table.transpose(1, 2, 0, 3).reshape(n, n * n, 3))


def strip_to_table(strip: np.ndarray) -> np.ndarray:
    """The inverse of ``table_to_strip``; extra channels (alpha) are dropped."""
    strip = np.asarray(strip)
    n = strip_size(strip.shape[1], strip.shape[0], sizes=range(2, 257))
    return np.ascontiguousarray(strip[..., :3].reshape(n, n, n, 3).transpose(2, 0, 1, 3))


def check_strip(strip: np.ndarray, name: str) -> None:
    """LUTError naming the first texel of a strip (rows bottom first, as Blender stores them) that is not a finite
    number: float images (EXR) can hold NaN and inf, which would grade every colour near them to NaN."""
    bad = ~np.isfinite(np.asarray(strip, dtype=np.float64)).all(axis=-1)
    if bad.any():
        row, column = (int(v) for v in np.argwhere(bad)[0])
        value = strip[row, column]
        raise LUTError(f"{name}: pixel x {column}, y {strip.shape[0] - 1 - row} (from the top left) is "
                       f"({', '.join(f'{v:g}' for v in value)}), not finite numbers")


def apply_shaper(shaper: np.ndarray, power: float, rgb: np.ndarray) -> np.ndarray:
    """The 1D part of a LUT file as the compositor group applies it: each channel of ``rgb``, clamped to [0, 1],
    raised to ``power`` and looked up linearly in its column of ``shaper`` (W, 3), texel i at (i / (W - 1)) ** (1 /
    power) (texel centres of a W x 1 image)."""
    shaper = np.asarray(shaper, dtype=np.float64)
    pos = np.clip(np.asarray(rgb, dtype=np.float64), 0.0, 1.0) ** power * (len(shaper) - 1)
    lo = np.minimum(np.floor(pos).astype(np.intp), len(shaper) - 2)
    f = pos - lo
    columns = np.arange(3)
    return shaper[lo, columns] * (1.0 - f) + shaper[lo + 1, columns] * f


def apply_parts(shaper, power, table, low, high, rgb) -> np.ndarray:
    """A LUT file's parts as the compositor group applies them: the 1D part (``apply_shaper``), then the 3D part,
    trilinear on its lattice spanning [low, high] per channel (clamped there)."""
    shaped = apply_shaper(shaper, power, rgb)
    low, high = np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)
    return apply_trilinear(table, (shaped - low) / (high - low))


def neutral_strip(size: int = DEFAULT_SIZE) -> np.ndarray:
    return table_to_strip(neutral(size))


def apply_trilinear(table: np.ndarray, rgb: np.ndarray) -> np.ndarray:
    """Trilinear lookup of display RGB (clamped to [0, 1]) in ``table``: what the compositor group computes."""
    n = table.shape[0]
    pos = np.clip(np.asarray(rgb, dtype=np.float64), 0.0, 1.0) * (n - 1)
    lo = np.minimum(np.floor(pos).astype(np.intp), n - 2)
    f = pos - lo
    out = 0.0
    for corner in range(8):
        bits = [(corner >> axis) & 1 for axis in range(3)]
        weight = np.prod([f[..., a] if bit else 1.0 - f[..., a] for a, bit in enumerate(bits)], axis=0)
        idx = tuple(lo[..., a] + bit for a, bit in enumerate(bits))
        out = out + weight[..., None] * table[idx]
    return out


# ------------------------------------------------------------------------------------------------ .cube files

_CUBE_KEYWORDS = {"TITLE": None, "LUT_3D_SIZE": 1, "LUT_1D_SIZE": 1, "DOMAIN_MIN": 3, "DOMAIN_MAX": 3,
                  "LUT_3D_INPUT_RANGE": 2, "LUT_1D_INPUT_RANGE": 2}
FLOAT32_MAX = 3.4028234663852886e38  # OpenColorIO reads LUT values as 32-bit floats


def _size(where: str, keyword: str, value: float, line: str, limits) -> int:
    if value != int(value) or not limits[0] <= value <= limits[1]:
        raise LUTError(f"{where}: {keyword} must be a whole number from {limits[0]} to {limits[1]}: {line!r}")
    return int(value)


def check_cube(path: str) -> int:
    """Check a .cube file (Adobe/Iridas or Resolve, 3D, 1D or both) line by line; returns its 3D size (0: 1D only).

    Raises LUTError naming the line at fault, for what OpenColorIO's own parser lets through too (NaN rows,
    values beyond 32-bit floats) and with a shorter message for the rest.
    """
    name = os.path.basename(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise LUTError(f"{name}: cannot read it ({exc.strerror or exc})") from None
    # OpenColorIO reads bytes: a UTF-8 byte-order mark and a TITLE in Latin-1 (as older tools write them) are text
    # it accepts, and the numbers are ASCII in any of them.
    data = data.removeprefix(codecs.BOM_UTF8)
    try:
        lines = data.decode("utf-8").splitlines()
    except UnicodeDecodeError:
        lines = data.decode("latin-1").splitlines()
    size3, size1, rows = 0, 0, 0
    domain = {}  # DOMAIN_MIN / DOMAIN_MAX -> (values, line number, line)
    for number, raw in enumerate(lines, 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        where = f"{name}, line {number}"
        words = line.split()
        keyword = words[0].upper()
        if keyword in _CUBE_KEYWORDS:
            count = _CUBE_KEYWORDS[keyword]
            if count is None:
                continue
            if len(words) != count + 1:
                raise LUTError(f"{where}: {keyword} takes {count} value(s): {line!r}")
            try:
                values = [float(w) for w in words[1:]]
            except ValueError:
                raise LUTError(f"{where}: {keyword} takes numbers: {line!r}") from None
            if not all(math.isfinite(v) and abs(v) <= FLOAT32_MAX for v in values):
                raise LUTError(f"{where}: {keyword} takes finite 32-bit numbers: {line!r}")
            if keyword in ("LUT_3D_SIZE", "LUT_1D_SIZE") and rows:
                raise LUTError(f"{where}: {keyword} comes after table rows")
            if keyword == "LUT_3D_SIZE":
                size3 = _size(where, keyword, values[0], line, CUBE_SIZE_RANGE)
            elif keyword == "LUT_1D_SIZE":
                size1 = _size(where, keyword, values[0], line, CUBE_1D_SIZE_RANGE)
            elif keyword.endswith("INPUT_RANGE") and not values[0] < values[1]:
                raise LUTError(f"{where}: {keyword} needs its low end below its high end: {line!r}")
            elif keyword.startswith("DOMAIN"):
                domain[keyword] = (values, number, line)
            continue
        if len(words) != 3:
            raise LUTError(f"{where}: a table row has three numbers: {line!r}")
        try:
            values = [float(w) for w in words]
        except ValueError:
            raise LUTError(f"{where}: not a number in {line!r}") from None
        if not all(math.isfinite(v) and abs(v) <= FLOAT32_MAX for v in values):
            raise LUTError(f"{where}: not a finite 32-bit number in {line!r}")
        if not size3 and not size1:
            raise LUTError(f"{where}: a table row before LUT_3D_SIZE or LUT_1D_SIZE")
        rows += 1
        if rows > size1 + size3**3:
            raise LUTError(f"{where}: more rows than the sizes declared allow ({size1 + size3 ** 3})")
    if not size3 and not size1:
        raise LUTError(f"{name}: no LUT_3D_SIZE or LUT_1D_SIZE line: not a .cube LUT")
    low = domain.get("DOMAIN_MIN", ((0.0, 0.0, 0.0), 0, ""))[0]
    high, number, line = domain.get("DOMAIN_MAX", ((1.0, 1.0, 1.0), 0, ""))
    if not all(a < b for a, b in zip(low, high)):  # OpenColorIO divides by the difference
        number, line = max((number, line), domain.get("DOMAIN_MIN", (0, 0, ""))[1:])
        raise LUTError(f"{name}, line {number}: DOMAIN_MAX must be above DOMAIN_MIN in each channel: {line!r}")
    if rows != size1 + size3**3:
        raise LUTError(f"{name}, line {len(lines)}: {rows} table rows, the sizes declared need {size1 + size3 ** 3}")
    return size3


_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
# A word OpenColorIO's number parser reads as NaN or inf: the spelling, and whatever digits follow it ("nan00000",
# "inf0", "1.#QNAN0"), where the parser stops after the spelling. A word going on in letters ("info") is a word.
_NON_FINITE_START = re.compile(r"[+-]?(?:nan|inf(?:inity)?|1\.#(?:inf|ind|qnan))(?![a-z])", re.I)
_SEPARATORS = re.compile(r"[\s,;<>=\"'{}()\[\]]+")
SCAN_LIMIT = 64 << 20  # bytes of a LUT file scanned for numbers (a 65³ .cube is under 10 MB)


def check_numbers(path: str, non_finite: bool = False) -> None:
    """Check the numbers of a text LUT file of any format, line by line: LUTError naming the first line holding
    NaN or inf in a line of numbers (the tables and headers of .3dl, .csp, .spi3d, .clf... are such lines:
    OpenColorIO reads NaN as a table value and turns it into 0 or NaN silently), or a number beyond 32-bit floats
    anywhere (OpenColorIO reads values as 32-bit floats: it becomes inf). Words in titles and comments are left
    alone. A file that is not text is left to OpenColorIO's parser. ``non_finite``: NaN, inf and beyond-32-bit
    numbers are let through (formats whose parser keeps them as they are, such as a half-float domain's entries:
    ``ocio.read_parts`` refuses the file only where they reach the output over [0, 1])."""
    if non_finite:
        return
    name = os.path.basename(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read(SCAN_LIMIT)
    except OSError as exc:
        raise LUTError(f"{name}: cannot read it ({exc.strerror or exc})") from None
    if b"\x00" in data:
        return
    spi1d = path.lower().endswith(".spi1d")
    for number, line in enumerate(data.decode("utf-8", "replace").splitlines(), 1):
        words = [w for w in _SEPARATORS.split(line) if w]
        if not words:
            continue
        lowered = [w.lower() for w in words]
        numbers = [w for w in words if _NUMBER.fullmatch(w)]
        if any(abs(float(w)) > FLOAT32_MAX for w in numbers):
            raise LUTError(f"{name}, line {number}: not a finite 32-bit number in {line.strip()[:80]!r}")
        non_finite = [bool(_NON_FINITE_START.match(w)) for w in lowered]
        if any(non_finite) and all(_NUMBER.fullmatch(w) or bad for w, bad in zip(lowered, non_finite)):
            raise LUTError(f"{name}, line {number}: not a finite number in {line.strip()[:80]!r}")
        if spi1d and lowered[0] == "from" and len(numbers) == 2 and not float(numbers[0]) < float(numbers[1]):
            # an empty input range: OpenColorIO divides by it and grades every colour to 0 without a word
            raise LUTError(f"{name}, line {number}: From needs its low end below its high end: {line.strip()[:80]!r}")
