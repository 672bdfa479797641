"""LUT files through OpenColorIO, the colour library Blender ships: read any 3D (or 1D, CDL) look OCIO reads into
our (N, N, N, 3) table, and bake a table into the formats OCIO writes.

No bpy here. Blender's Python finds ``PyOpenColorIO`` in Blender's own bundled ``site-packages``; the bpy module
from PyPI carries the same folder (``bpy/<version>/python/lib/python3.x/site-packages``) without putting it on
``sys.path``, so ``module()`` imports it from there (``addon/bundled.py``), taking nothing else from that folder.

Reading, for the grade (``read_parts``), splits the file's processor into its 1D part (the ops before the first
that mixes channels: 1D LUTs, shapers, CDL slope/offset/power, gammas, logs) and the rest: the 1D part becomes a
per-channel lookup (the Shaper, at the file's own 1D size where it is one plain 1D LUT, else a fine grid), the rest
is sampled on a lattice over the range the Shaper gives (a 3D LUT's own grid), and the pair is kept only where it
matches OCIO applying the whole file within ``TOLERANCE`` (1/1023; else the file is refused naming its ops).
Reading for Export LUT (``read``) samples the file's transform on the identity lattice of its own 3D grid size
(exactly the file's texels where it is a plain 3D LUT; a 1D LUT or a CDL at ``DEFAULT_SIZE``). Either way any
domain, shaper or bit depth the format has is applied by OCIO itself. It runs in a child Python (``ocio_read.py``) with a time and memory
limit: fuzzing found OCIO parsers that loop forever on a damaged file. Writing bakes a ``Lut3DTransform`` holding the table
through ``Baker`` between two colour spaces of our own: OCIO's ``Config.CreateRaw()`` space is marked as data, and a
processor between data spaces does nothing. ``bake_parts`` writes a file's 1D part and 3D table as a 1D LUT before a 3D
one (Export LUT). A CLF/CTF's ``<Reference path=...>`` files are followed (``inputs``, ``_prepare``): each path read
relative to the file that names it, and OCIO given copies whose paths are absolute.
"""

from __future__ import annotations

import html
import json
import os
import re
import subprocess
import sys
import tempfile
from xml.sax import saxutils

import numpy as np

from .. import bundled
from . import CUBE_SIZE_RANGE, DEFAULT_SIZE, LUT_FILE_FORMATS, LUT_WRITE_FORMATS
from .lut import FLOAT32_MAX, LUTError, check_cube, check_numbers


def module():
    """PyOpenColorIO as Blender ships it, or LUTError saying where it was looked for."""
    found = bundled.module("PyOpenColorIO")
    if found is None:
        folders = bundled.site_packages("PyOpenColorIO")
        where = ", ".join(folders) or "Blender's bundled site-packages (not found next to the bpy module)"
        raise LUTError("LUT files are read with OpenColorIO's Python module (PyOpenColorIO), which Blender "
                       f"ships; this Python has none (looked on sys.path and in {where})")
    return found


def version() -> str:
    return module().__version__


def extension(path: str) -> str:
    return os.path.splitext(path)[1].lower().lstrip(".")


def _short(message: str, path: str) -> str:
    """OCIO's error, without its preamble, each format's reason once, with the file's name for its full path."""
    name = os.path.basename(path)
    message = re.sub(r"\s+", " ", message.replace(os.path.abspath(path), name).replace(path, name)).strip()
    reasons = [r.strip() for r in re.split(r"'[^']+' failed with:", message)[1:]]
    # The formats of one extension (Flame and Lustre .3dl) often give the same reason.
    return "; ".join(dict.fromkeys(reasons)) if reasons else message


READ_TIMEOUT = 30.0  # seconds a child may take to read one LUT file (a 65³ .cube takes well under one)
_WORKER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "ocio_read.py")


def _read_in_child(path: str) -> np.ndarray:
    """The file's transform sampled by ``ocio_read.py`` in a child Python with a time and memory limit."""
    name = os.path.basename(path)
    site = os.path.dirname(os.path.dirname(os.path.abspath(module().__file__)))
    command = [sys.executable, "-I", _WORKER, site, os.path.abspath(path), str(DEFAULT_SIZE), *map(str, CUBE_SIZE_RANGE)]
    result, body = _run_child(command, name, path, b"")
    size = int(result["size"])
    values = np.frombuffer(body, dtype=np.float32)
    if values.size != size**3 * 3:
        raise LUTError(f"{name}: OpenColorIO gave {values.size} values for a {size}³ LUT")
    return values.reshape(size, size, size, 3).astype(np.float64)


# Formats whose OpenColorIO parser keeps NaN and inf entries as they are (a CLF/CTF 1D LUT on a half-float domain
# holds them for the inputs NaN and inf): read_parts accepts them where the output over [0, 1] stays finite.
NON_FINITE_FORMATS = ("clf", "ctf")
TOLERANCE = 1.0 / 1023  # a file's parts agree with OpenColorIO applying it within this over [0, 1] (10-bit step)


def _readable(path: str, folder: str) -> str:
    """``path``, or a copy in ``folder`` (same name) without its TITLE lines where it is a Resolve-style .cube
    (a 1D shaper and a 3D table, or a LUT_1D_INPUT_RANGE / LUT_3D_INPUT_RANGE line, which only Resolve's layout
    has): OpenColorIO's Resolve reader refuses TITLE, which Resolve writes (its Iridas reader, for the other .cube
    files, reads it)."""
    if extension(path) != "cube":
        return path
    with open(path, "rb") as fh:
        lines = fh.read().splitlines(keepends=True)
    words = [line.split(None, 1)[0].upper() if line.split() else b"" for line in lines]
    found = set(w.lstrip(b"\xef\xbb\xbf") for w in words)
    resolve = {b"LUT_1D_SIZE", b"LUT_3D_SIZE"} <= found or found & {b"LUT_1D_INPUT_RANGE", b"LUT_3D_INPUT_RANGE"}
    if b"TITLE" not in found or not resolve:
        return path
    copy = os.path.join(folder, os.path.basename(path))
    with open(copy, "wb") as fh:
        fh.writelines(line for line, word in zip(lines, words) if word.lstrip(b"\xef\xbb\xbf") != b"TITLE")
    return copy


# CLF and CTF files may hold <Reference path="..."> ops: another LUT file's transform applied in place, its path
# read relative to the referencing file's folder (a nested file's to its own; docs/recipes.md, LUT files).
# OpenColorIO looks a relative path up on its config's search path (the raw config has none: the process's working
# folder) and a nested one there too, so ``_prepare`` gives it copies whose paths are all absolute. A
# <Reference alias="..."> names one of a config's named transforms, which a LUT file alone does not have: refused.
REFERENCE_FORMATS = ("clf", "ctf")
REFERENCE_LIMIT = 64  # distinct files one LUT file may read through its references (a fan-out bound)
_REFERENCE = re.compile(rb"<!--.*?-->|<Reference\b[^>]*>", re.S)
_ATTRIBUTE = re.compile(rb"([\w:.-]+)\s*=\s*(?:\"([^\"]*)\"|'([^']*)')")


def _references(path: str) -> list:
    """The <Reference> tags of a CLF/CTF file: (match span, {attribute: value}) each, comments skipped."""
    if extension(path) not in REFERENCE_FORMATS:
        return []
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError:
        return []
    if b"<Reference" not in data:
        return []
    found = []
    for match in _REFERENCE.finditer(data):
        if match.group().startswith(b"<!--"):
            continue
        attributes = {key.decode("utf-8", "replace"): html.unescape((a or b).decode("utf-8", "replace"))
                      for key, a, b in _ATTRIBUTE.findall(match.group())}
        found.append((match.span(), attributes))
    return found


def _walk(path: str, top: str, chain: tuple, seen: dict, visit) -> None:
    """Follow ``path``'s references depth first: ``visit(path, tags, targets)`` for each referencing file, once;
    LUTError naming ``top`` and the construct for an alias, a missing file, a loop, too many files."""
    real = os.path.normcase(os.path.realpath(path))
    if real in chain:
        raise LUTError(f"{top}: <Reference> in {os.path.basename(chain[-1])} leads back to {os.path.basename(path)}: "
                       "its references form a loop")
    if real in seen:
        return
    tags = _references(path)
    seen[real] = path
    if len(seen) > REFERENCE_LIMIT:
        raise LUTError(f"{top}: it reads more than {REFERENCE_LIMIT} files through <Reference> ops")
    where = "" if not chain else f" (in {os.path.basename(path)})"
    targets = []
    for _span, attributes in tags:
        if "alias" in attributes:
            raise LUTError(f'{top}: <Reference alias="{attributes["alias"][:80]}">{where} names a transform of an '
                           "OpenColorIO config, which a LUT file alone has none of: reference a file with "
                           "path=\"...\" instead")
        if not attributes.get("path"):  # (a basePath, naming a folder of Autodesk's tools, is ignored as OCIO does)
            raise LUTError(f"{top}: a <Reference> without a path=\"...\"{where} is not read here: reference a "
                           "file by its path")
        target = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(path)), attributes["path"]))
        if not os.path.isfile(target):
            raise LUTError(f'{top}: <Reference path="{attributes["path"][:200]}">{where} names {target}, which '
                           "is not a file")
        try:
            _check(target)
        except LUTError as exc:
            raise LUTError(f'{top}: <Reference path="{attributes["path"][:200]}">{where}: {exc}') from None
        _walk(target, top, (*chain, real), seen, visit)
        targets.append(target)
    if tags:
        visit(path, tags, targets)


def inputs(path: str) -> list:
    """``path`` and every file it reads through <Reference> ops (nested), absolute: what a LUT's reload stamp
    and the output guard count. LUTError as ``_walk`` for a reference that cannot be followed."""
    seen: dict = {}
    _walk(path, os.path.basename(path), (), seen, lambda *_: None)
    return [os.path.abspath(p) for p in seen.values()]


def _prepare(path: str, folder: str) -> str:
    """The file OpenColorIO is given for ``path``: ``_readable``'s, or, where it references other files, a copy
    in ``folder`` (same name) whose references name absolute paths of such copies (each in a subfolder of its own)."""
    made: dict = {}  # real path of a file -> the file OpenColorIO reads for it

    def used(target):
        real = os.path.normcase(os.path.realpath(target))
        if real not in made:
            sub = os.path.join(folder, str(len(made)))
            os.makedirs(sub)
            made[real] = _readable(target, sub)
        return made[real]

    def visit(source, tags, targets):
        with open(source, "rb") as fh:
            data = fh.read()
        out, at = [], 0
        for ((start, end), _attributes), target in zip(tags, targets):
            value = saxutils.quoteattr(os.path.abspath(used(target))).encode("utf-8")
            tag = _ATTRIBUTE.sub(lambda m: m.group(1) + b"=" + value if m.group(1) == b"path" else m.group(),
                                 data[start:end])
            out += [data[at:start], tag]
            at = end
        out.append(data[at:])
        real = os.path.normcase(os.path.realpath(source))
        sub = folder if real == top else os.path.join(folder, str(len(made)))
        os.makedirs(sub, exist_ok=True)
        made[real] = os.path.join(sub, os.path.basename(source))
        with open(made[real], "wb") as fh:
            fh.write(b"".join(out))

    top = os.path.normcase(os.path.realpath(path))
    _walk(path, os.path.basename(path), (), {}, visit)
    return made.get(top) or _readable(path, folder)


def _check(path: str) -> None:
    name = os.path.basename(path)
    ext = extension(path)
    if ext not in LUT_FILE_FORMATS:
        raise LUTError(f"{name}: not a LUT file OpenColorIO reads here ({', '.join('.' + e for e in LUT_FILE_FORMATS)})")
    if not os.path.isfile(path):
        raise LUTError(f"{name}: no file at {path}")
    if ext == "cube":
        check_cube(path)  # names the line of a non-finite or out-of-range value, which OCIO lets through
    else:  # the same for NaN, inf and beyond-32-bit numbers in the other text formats
        check_numbers(path, non_finite=ext in NON_FINITE_FORMATS)


def points() -> np.ndarray:
    """The colours over [0, 1]³ a file's parts are checked on against OpenColorIO: grey and per-channel ramps
    (65537 and 4097 steps, and 400 steps geometric from 1e-7, where gammas and logs are steep), a 21³ grid and
    4096 random colours."""
    ramp = np.linspace(0.0, 1.0, 65537)
    steep = np.geomspace(1e-7, 1.0, 400)
    grey = np.repeat(np.concatenate([ramp, steep])[:, None], 3, axis=1)
    fine = np.linspace(0.0, 1.0, 4097)
    channels = []
    for c in range(3):
        one = np.full((fine.size, 3), 0.5)
        one[:, c] = fine
        channels.append(one)
    axis = np.linspace(0.0, 1.0, 21)
    grid = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1).reshape(-1, 3)
    rand = np.random.default_rng(1023).random((4096, 3))
    return np.concatenate([grey, *channels, grid, rand]).astype(np.float32)


class Parts:
    """A LUT file as the compositor group applies it (``lut.apply_parts``): ``shaper`` (W, 3), the 1D part sampled
    at (i / (W - 1)) ** (1 / ``power``); ``table`` (N, N, N, 3), the 3D part on its lattice spanning [``low``,
    ``high``]; ``error``, the largest difference from OpenColorIO applying the file over ``points()`` (relative
    above 1); ``ops``, the names of OpenColorIO's ops, ``first_mixing`` the index of the first that mixes channels."""

    def __init__(self, shaper, power, table, low, high, error, ops, first_mixing):
        self.shaper, self.power, self.table = shaper, power, table
        self.low, self.high, self.error, self.ops, self.first_mixing = low, high, error, ops, first_mixing

    def apply(self, rgb):
        from .lut import apply_parts

        return apply_parts(self.shaper, self.power, self.table, self.low, self.high, rgb)


def read_parts(path: str, uniform: bool = False) -> Parts:
    """A LUT file of any format in ``LUT_FILE_FORMATS`` split as the compositor group applies it: its per-channel
    part (1D LUTs, shapers, CDL slope/offset/power, gammas, logs) as a 1D lookup, the rest (a 3D LUT on its own
    lattice, a CDL's saturation...) as a 3D lookup; of the grids ``ocio_read.py`` tries, the pair closest to
    OpenColorIO applying the file itself. ``uniform``: only Shapers sampled evenly (power 1), as a file's 1D LUT
    is (Export LUT's ``bake_parts``). LUTError naming the file: for what ``read`` refuses, for an output over
    [0, 1] that is not finite, and for ops that no grid applies within ``TOLERANCE`` (naming them)."""
    from .lut import apply_parts

    name = os.path.basename(path)
    _check(path)
    colours = points()
    with tempfile.TemporaryDirectory(prefix="urp_lut_") as folder:
        used = _prepare(path, folder)
        site = os.path.dirname(os.path.dirname(os.path.abspath(module().__file__)))
        command = [sys.executable, "-I", _WORKER, site, os.path.abspath(used), "parts", str(CUBE_SIZE_RANGE[1])]
        header, body = _run_child(command, name, used, colours.tobytes())
    blocks, at = [], 0
    values = np.frombuffer(body, dtype=np.float32).astype(np.float64)
    for block in header["blocks"]:
        blocks.append((block, values[at:at + block["count"]].reshape(-1, 3)))
        at += block["count"]
    if at != values.size:
        raise LUTError(f"{name}: OpenColorIO gave {values.size} values where {at} were expected")
    reference = blocks[0][1]
    # OpenColorIO may turn an inf entry into the largest 32-bit float: that is not a finite grade either.
    bad = ~(np.isfinite(reference) & (np.abs(reference) < FLOAT32_MAX)).all(axis=-1)
    if bad.any():
        where = colours[np.argmax(bad)]
        raise LUTError(f"{name}: the LUT gives a value that is not a finite number over [0, 1] (at r, g, b = "
                       f"{', '.join(f'{v:.3g}' for v in where)})")
    shapers = [(b, v) for b, v in blocks if b["kind"] == "shaper" and np.isfinite(v).all()
               and (not uniform or b["power"] == 1.0)]
    lattices = [(b, v.reshape(b["size"], b["size"], b["size"], 3)) for b, v in blocks
                if b["kind"] == "lattice" and np.isfinite(v).all()]
    scale = np.maximum(1.0, np.abs(reference))
    best = None
    for shaper_block, shaper in shapers:
        for lattice_block, table in lattices:
            ours = apply_parts(shaper, shaper_block["power"], table, lattice_block["lo"], lattice_block["hi"], colours)
            error = float(np.nanmax(np.abs(ours - reference) / scale)) if np.isfinite(ours).all() else np.inf
            if best is None or error < best[0]:
                best = (error, shaper_block, shaper, lattice_block, table)
            if error <= TOLERANCE / 8:  # the smallest grids that do (they come first)
                break
        if best is not None and best[0] <= TOLERANCE / 8:
            break
    ops, first = header["ops"], header["first_mixing"]
    if best is None or best[0] > TOLERANCE:
        part = ops[first:] if first < len(ops) else ops
        off = f"off by up to {best[0]:.2g}" if best is not None and np.isfinite(best[0]) else "not finite"
        raise LUTError(f"{name}: its {', '.join(dict.fromkeys(part))} op(s) cannot be applied here within 1/1023 of "
                       f"OpenColorIO ({off} over [0, 1] inputs)")
    error, shaper_block, shaper, lattice_block, table = best
    return Parts(shaper, float(shaper_block["power"]), table, np.array(lattice_block["lo"]),
                 np.array(lattice_block["hi"]), error, ops, first)


def _run_child(command, name: str, used: str, data: bytes):
    """Run ``ocio_read.py``: (its JSON header, the bytes after it), or LUTError naming the file."""
    try:
        run = subprocess.run(command, input=data, capture_output=True, timeout=READ_TIMEOUT)
    except subprocess.TimeoutExpired:
        raise LUTError(f"{name}: OpenColorIO did not finish reading it in {READ_TIMEOUT:g} s (a malformed file makes "
                       "some of its parsers loop)") from None
    except OSError as exc:
        raise LUTError(f"{name}: cannot start Python ({sys.executable}) to read it: {exc}") from None
    header, _, body = run.stdout.partition(b"\n")
    try:
        result = json.loads(header) if run.returncode == 0 else None
    except ValueError:
        result = None
    if result is None:
        tail = run.stderr.decode("utf-8", "replace").strip().splitlines()[-1:] or [f"exit code {run.returncode}"]
        raise LUTError(f"{name}: OpenColorIO failed on it ({tail[0][:200]})")
    if "error" in result:
        raise LUTError(f"{name}: OpenColorIO cannot read it: {_short(result['error'], used)}")
    return result, body


def read(path: str) -> np.ndarray:
    """The table of a LUT file of any format in ``LUT_FILE_FORMATS``; LUTError naming the file (and, where the
    parser says it, the line) for anything unusable.

    The file's transform is sampled on the identity lattice of its own 3D grid size (exactly its texels when it
    is a plain 3D LUT; a 1D LUT or CDL at ``DEFAULT_SIZE``; sizes clamped to ``CUBE_SIZE_RANGE``), by a child
    Python (``ocio_read.py``): OpenColorIO's parsers hang on some malformed files.
    """
    name = os.path.basename(path)
    _check(path)
    with tempfile.TemporaryDirectory(prefix="urp_lut_") as folder:
        table = _read_in_child(_prepare(path, folder))
    if not np.isfinite(table).all():
        size = table.shape[0]
        bad = np.argwhere(~np.isfinite(table).all(axis=-1))[0]
        raise LUTError(f"{name}: the LUT gives a value that is not a finite number (at r, g, b = "
                       f"{', '.join(f'{v / (size - 1):.3g}' for v in bad)})")
    return table


def transform(table: np.ndarray):
    """A Lut3DTransform holding ``table`` (OCIO's order is ours: blue varies fastest)."""
    ocio = module()
    table = np.asarray(table, dtype=np.float32)
    if table.ndim != 4 or table.shape[-1] != 3 or not table.shape[0] == table.shape[1] == table.shape[2]:
        raise LUTError(f"a 3D LUT table has shape (N, N, N, 3), not {table.shape}")
    if not np.isfinite(table).all():
        raise LUTError("the LUT holds values that are not finite numbers")
    lut = ocio.Lut3DTransform(gridSize=table.shape[0])
    lut.setData(np.ascontiguousarray(table).ravel())
    lut.setInterpolation(ocio.INTERP_LINEAR)
    return lut


def bake(table: np.ndarray, ext: str, title: str = "URP Cookbook LUT") -> str:
    """The text of ``table`` in the format written for extension ``ext`` (a key of LUT_WRITE_FORMATS)."""
    if ext not in LUT_WRITE_FORMATS:
        raise LUTError(f".{ext}: OpenColorIO writes {', '.join('.' + e for e in LUT_WRITE_FORMATS)}")
    ocio = module()
    source = ocio.ColorSpace(name="urp_source")
    graded = ocio.ColorSpace(name="urp_graded")
    graded.setTransform(transform(table), ocio.COLORSPACE_DIR_FROM_REFERENCE)
    config = ocio.Config()
    for space in (source, graded):
        space.setIsData(False)
        config.addColorSpace(space)
    config.setRole(ocio.ROLE_SCENE_LINEAR, source.getName())
    baker = ocio.Baker()
    baker.setConfig(config)
    baker.setFormat(LUT_WRITE_FORMATS[ext])
    baker.setInputSpace(source.getName())
    baker.setTargetSpace(graded.getName())
    baker.setCubeSize(int(table.shape[0]))
    if hasattr(baker, "getFormatMetadata"):
        baker.getFormatMetadata().addChildElement("Description", title)
    try:
        return baker.bake()
    except Exception as exc:
        raise LUTError(f".{ext}: OpenColorIO cannot write it ({exc})") from None


# Formats Export LUT writes a file's 1D part into as a 1D LUT before its 3D table (``bake_parts``): DaVinci Resolve's
# .cube layout (LUT_1D_SIZE and LUT_3D_SIZE in one file) and CLF/CTF (a LUT1D and a LUT3D op).
SHAPER_WRITE_FORMATS = ("cube", "clf", "ctf")


def shaper_and_table(parts: Parts):
    """(shaper, table) of ``parts`` (read with ``uniform``) as a 1D LUT on [0, 1] inputs followed by a 3D LUT on
    [0, 1]: the Shaper's values mapped from [low, high] onto [0, 1] per channel (a linear map, so its linear
    interpolation is unchanged), the table as it is (it was sampled over [low, high])."""
    if parts.power != 1.0:
        raise LUTError(f"a shaper for a file must be sampled evenly (power 1), not at power {parts.power:g}")
    low, high = np.asarray(parts.low, dtype=np.float64), np.asarray(parts.high, dtype=np.float64)
    return (np.asarray(parts.shaper, dtype=np.float64) - low) / (high - low), np.asarray(parts.table, np.float64)


def bake_parts(parts: Parts, ext: str, title: str = "URP Cookbook LUT") -> str:
    """The text of a file's 1D part and 3D table (``read_parts(..., uniform=True)``) in one of
    ``SHAPER_WRITE_FORMATS``: a Resolve-layout .cube (its title a comment: OpenColorIO's Resolve reader refuses
    TITLE) or a CLF/CTF of a LUT1D and a LUT3D op."""
    if ext not in SHAPER_WRITE_FORMATS:
        raise LUTError(f".{ext}: a 1D and a 3D LUT are written to {', '.join('.' + e for e in SHAPER_WRITE_FORMATS)}")
    shaper, table = shaper_and_table(parts)
    if not (np.isfinite(shaper).all() and np.isfinite(table).all()):
        raise LUTError("the LUT holds values that are not finite numbers")
    size = table.shape[0]
    if ext == "cube":
        rows = table.transpose(2, 1, 0, 3).reshape(-1, 3)  # red fastest
        lines = [f"# {' '.join(title.split())}", f"LUT_1D_SIZE {len(shaper)}", "LUT_1D_INPUT_RANGE 0 1",
                 f"LUT_3D_SIZE {size}", "LUT_3D_INPUT_RANGE 0 1"]
        lines += ["%.9g %.9g %.9g" % tuple(row) for row in np.asarray(shaper, dtype=np.float32)]
        lines += ["%.9g %.9g %.9g" % tuple(row) for row in np.asarray(rows, dtype=np.float32)]
        return "\n".join(lines) + "\n"
    ocio = module()
    one = ocio.Lut1DTransform(length=len(shaper))
    one.setData(np.ascontiguousarray(shaper, dtype=np.float32).ravel())
    one.setInterpolation(ocio.INTERP_LINEAR)
    group = ocio.GroupTransform()
    group.appendTransform(one)
    group.appendTransform(transform(table))
    group.getFormatMetadata().addChildElement("Description", title)
    try:
        return group.write(formatName=LUT_WRITE_FORMATS[ext], config=ocio.Config.CreateRaw())
    except Exception as exc:
        raise LUTError(f".{ext}: OpenColorIO cannot write it ({exc})") from None


def write(path: str, table: np.ndarray, title: str = "URP Cookbook LUT") -> None:
    """Write ``table`` to ``path`` in the format its extension names."""
    text = bake(table, extension(path), title)
    try:
        with open(path, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
    except OSError as exc:
        raise LUTError(f"{os.path.basename(path)}: cannot write it ({exc.strerror or exc})") from None
