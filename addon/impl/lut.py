"""The Color Lookup in Blender: a compositor stage fed by a packed strip image made from the LUT file or look."""

from __future__ import annotations

import os

import bpy
import numpy as np

from ... import compat
from ..color import LUT_FILE_FORMATS, LUT_WRITE_FORMATS, lut, ocio
from .. import applying, imagecheck, kinds, outputs, paths, shading, stage
from ..recipes.lut import IMAGE_KEY, LUT_GRADING, STAGE, VIEW_TRANSFORM
from ..registry import ParamError, RecipeError


def _stamp(path: str) -> str:
    """The file's path, time and size, and those of every file it reads through CLF/CTF <Reference> ops: a change
    to any of them reads the LUT again."""
    stamps = []
    for name in input_files(path):
        st = os.stat(name)
        stamps.append(f"{os.path.abspath(name)}|{st.st_mtime_ns}|{st.st_size}")
    return "|".join(stamps)


def input_files(path: str) -> list[str]:
    """``path`` and, for a LUT file, every file it reads through <Reference> ops (``ocio.inputs``): the files an
    output must not be. A reference that cannot be followed is left out here: reading the file refuses it."""
    if isinstance(path, str) and is_lut_file(path) and os.path.isfile(path):
        try:
            return [name for name in ocio.inputs(path) if os.path.isfile(name)]
        except lut.LUTError:
            pass
    return [path]


def is_lut_file(path: str) -> bool:
    """Whether ``path`` names a LUT file read through OpenColorIO (not a strip image)."""
    return ocio.extension(path) in LUT_FILE_FORMATS


def read_table(path: str):
    """The (N, N, N, 3) table in a strip image or a LUT file (any format OpenColorIO reads), as an operator or
    script reads it."""
    if not isinstance(path, str) or not os.path.isfile(path):
        raise ParamError(f"no LUT file at {path!r}" if isinstance(path, str) else f"a LUT file's path, not {path!r}")
    if is_lut_file(path):
        try:
            return ocio.read(path)
        except lut.LUTError as exc:
            raise ParamError(str(exc)) from None
    image = _load_strip_image(path)
    try:
        return lut.strip_to_table(_pixels(image))
    finally:
        if image.users == 0 and not image.get(IMAGE_KEY):
            bpy.data.images.remove(image)


def _pixels(image):
    width, height = image.size
    buf = np.empty(width * height * 4, dtype=np.float32)
    image.pixels.foreach_get(buf)
    with np.errstate(invalid="ignore"):  # a signalling NaN in a damaged float file: check_strip refuses it
        return buf.reshape(height, width, 4)[..., :3].astype(np.float64)


def _load_strip_image(path: str):
    """Load a strip image as data (no colour conversion, Unity's sRGB off), refusing other sizes."""
    name = os.path.basename(path)
    image = shading.load_image(path, check_existing=False)
    try:
        lut.strip_size(*image.size)
    except lut.LUTError as exc:
        bpy.data.images.remove(image)
        raise ParamError(f"{name}: {exc}") from None
    image.colorspace_settings.name = "Non-Color"
    try:
        lut.check_strip(_pixels(image), name)  # NaN or inf texels (a float EXR can hold them)
    except lut.LUTError as exc:
        bpy.data.images.remove(image)
        raise ParamError(str(exc)) from None
    return image


def _image_from_table(table, name: str, key: str):
    """A packed float strip image holding ``table`` exactly (EXR, float32, no colour conversion)."""
    strip = lut.table_to_strip(table)
    rgba = np.ones((*strip.shape[:2], 4), dtype=np.float32)
    rgba[..., :3] = strip
    image = shading.packed_image(name, rgba, colorspace="Non-Color", file_format="OPEN_EXR")
    image[IMAGE_KEY] = key
    return image


def _image_from_shaper(shaper, power: float, name: str, key: str):
    """A packed float W x 1 image holding a LUT file's 1D part (``ocio.Parts.shaper``), its power stored on it."""
    rgba = np.ones((1, len(shaper), 4), dtype=np.float32)
    rgba[0, :, :3] = shaper
    image = shading.packed_image(name, rgba, colorspace="Non-Color", file_format="OPEN_EXR")
    image[IMAGE_KEY] = key
    image[SHAPER_POWER] = float(power)
    return image


SHAPER_POWER = "urp_lut_power"  # on a Shaper image: the spacing of its texels (Shaper Power)
DOMAIN = "urp_lut_domain"  # on a strip made from a LUT file's parts: Domain Min and Domain Max, six numbers


def _cached(key: str):
    return next((im for im in bpy.data.images if im.library is None and im.get(IMAGE_KEY) == key
                 and im.packed_file is not None), None)


def strip_image(params):
    """(image, N) for the recipe's LUT: the file in ``lut`` if set, else the example ``look``. Checks come
    first: a file that is not a usable LUT raises RecipeError and leaves no image behind."""
    path = params["lut"]
    if not path:
        look, mode = params["look"], params["grading_mode"]
        # An HDR look is its own table (of ACEScc values, addon/color/lut.py grade_hdr), cached under its own key.
        key = f"look:{look}:{lut.DEFAULT_SIZE}" + (":HDR" if mode == "HDR" else "")
        name = f"URP LUT {lut.LOOKS[look][0]}" + (" HDR" if mode == "HDR" else "")
        image = _cached(key) or _image_from_table(lut.look_table(look, lut.DEFAULT_SIZE, mode), name, key)
        return image, lut.DEFAULT_SIZE
    key = f"file:{_stamp(path)}"
    image = _cached(key)
    if image is None and is_lut_file(path):
        parts = read_parts(path)
        image = _image_from_table(parts.table, f"URP LUT {os.path.splitext(os.path.basename(path))[0]}", key)
        image[DOMAIN] = [*map(float, parts.low), *map(float, parts.high)]
    elif image is None:
        image = _load_strip_image(path)
        image.pack()
        image[IMAGE_KEY] = key
    return image, image.size[1]


def read_parts(path: str):
    """A LUT file's 1D and 3D parts as the compositor group applies them (``ocio.read_parts``), ParamError
    naming the file for anything unusable."""
    if not isinstance(path, str) or not os.path.isfile(path):
        raise ParamError(f"no LUT file at {path!r}" if isinstance(path, str) else f"a LUT file's path, not {path!r}")
    try:
        return ocio.read_parts(path)
    except lut.LUTError as exc:
        raise ParamError(str(exc)) from None


def shaper_image(params):
    """The Shaper image for the recipe's LUT: a LUT file's 1D part, or the 2 x 1 identity (strips and looks).
    Called after ``strip_image``, whose reading of the file it reuses (the file's stamp is the key)."""
    path = params["lut"]
    if path and is_lut_file(path):
        key = f"file:{_stamp(path)}:shaper"
        image = _cached(key)
        if image is None:
            parts = read_parts(path)
            image = _image_from_shaper(parts.shaper, parts.power,
                                       f"URP LUT {os.path.splitext(os.path.basename(path))[0]} 1D", key)
        return image
    return _cached("shaper:identity") or _image_from_shaper(np.array([[0.0] * 3, [1.0] * 3]), 1.0,
                                                            "URP LUT Identity 1D", "shaper:identity")


def _images(params):
    """Every check on the LUT first (the file read once, both images made from it), then the images."""
    path = params["lut"]
    if path and is_lut_file(path) and not (_cached(f"file:{_stamp(path)}") and _cached(f"file:{_stamp(path)}:shaper")):
        parts = read_parts(path)  # refusals before any image exists
        key = f"file:{_stamp(path)}"
        stem = os.path.splitext(os.path.basename(path))[0]
        for old in (key, key + ":shaper"):
            if _cached(old) is not None:
                bpy.data.images.remove(_cached(old))
        strip = _image_from_table(parts.table, f"URP LUT {stem}", key)
        strip[DOMAIN] = [*map(float, parts.low), *map(float, parts.high)]
        _image_from_shaper(parts.shaper, parts.power, f"URP LUT {stem} 1D", key + ":shaper")
    return {"Lookup Texture": strip_image(params)[0], "Shaper": shaper_image(params)}


STRIP_EXTENSIONS = (".png", ".exr")  # strips Export LUT writes (8-bit like Unity's NeutralLUT.png, or float)


def export_target(path: str, what: str = "Export LUT") -> str:
    """``path`` (``//`` relative to the saved .blend) checked for writing a LUT (paths.output_file): a strip or a
    LUT file OpenColorIO writes, in a folder that exists and can be written, never the open .blend file."""
    try:
        path = paths.output_file(path, what, extensions=(*STRIP_EXTENSIONS, *("." + e for e in LUT_WRITE_FORMATS)),
                                 base_dir=os.path.dirname(bpy.data.filepath) or None,
                                 protect=[(bpy.data.filepath, paths.OPEN_BLEND)])
    except paths.PathError as exc:  # the user's path is wrong: an argument error (the CLI exits 2)
        raise ParamError(str(exc)) from None
    outputs.require([(path, what)])  # nor a file the open .blend reads (its images, libraries, bake folders)
    return path


def _save_strip(path: str, table, target: str) -> None:
    """Blender's image writer: ``table`` as a strip at ``path`` (the temporary file of ``target``)."""
    strip = lut.table_to_strip(table)
    height, width = strip.shape[:2]
    is_float = path.lower().endswith(".exr")
    image = bpy.data.images.new("URP LUT export", width, height, alpha=False, float_buffer=is_float)
    try:
        image.colorspace_settings.name = "Non-Color"
        rgba = np.ones((height, width, 4), dtype=np.float32)
        rgba[..., :3] = strip
        image.pixels.foreach_set(rgba.ravel())
        image.filepath_raw = path
        image.file_format = "OPEN_EXR" if is_float else "PNG"
        try:
            image.save()
        except RuntimeError as exc:
            raise RecipeError(f"{os.path.basename(target)}: Blender cannot write it "
                              f"({str(exc).replace(path, target)})") from None
    finally:
        bpy.data.images.remove(image)


# The title (a .cube's comment, a .csp's metadata, a .clf's or .ctf's Description) naming what a LUT file maps.
TITLES = {"LDR": "URP Cookbook LUT",
          "HDR": "URP Cookbook HDR LUT: ACEScc in, ACEScc out (ACEScc: Academy S-2014-003, AP1 primaries; "
                 "input 0-1 is scene linear 0.0012-223)"}


def export_parts(source: str, target: str):
    """A LUT file's 1D part and 3D table for Export LUT to write as a 1D LUT before the 3D one (``ocio.bake_parts``)
    where ``target``'s format holds that (``ocio.SHAPER_WRITE_FORMATS``) and ``source`` has a 1D part before the
    op that mixes channels (a shaper, a 1D LUT, a CDL's slope/offset/power, a log); else None, and the grade is
    written on one 3D lattice (also where no even 1D grid agrees with OpenColorIO within 1/1023)."""
    if not (is_lut_file(source) and ocio.extension(target) in ocio.SHAPER_WRITE_FORMATS):
        return None
    try:
        parts = ocio.read_parts(source, uniform=True)
    except lut.LUTError:
        return None  # the one-lattice read says what is wrong, or resamples what no even grid holds
    return parts if parts.first_mixing > 0 else None


def export_lut(path: str, table, what: str = "Export LUT", mode: str = "LDR", parts=None) -> str:
    """Write ``table`` as a strip image (.png: 8-bit like Unity's NeutralLUT.png; .exr: float) or a LUT file that
    OpenColorIO bakes (.cube, .3dl, .csp, ...: ``LUT_WRITE_FORMATS``); returns the path written. ``mode`` HDR: the
    table maps ACEScc to ACEScc (the recipe's HDR grading mode reads it so), which the file's title says where the
    format has one (``TITLES``); a .png, 8-bit, cannot hold the values beyond [0, 1] such a table may have.

    Everything is checked before anything is written (the path: ``export_target``; the table's shape and values);
    the file is written beside the target, read back and moved in when whole (``paths.write``), so a failed
    write (a full disk) keeps the old file. ``parts`` (``export_parts``): a LUT file's 1D part and 3D table, written
    as a 1D LUT before the 3D one (Resolve's .cube layout, or a CLF/CTF LUT1D and LUT3D) instead of ``table``."""
    path = export_target(path, what)
    try:
        table = np.asarray(table, dtype=np.float64)
    except (TypeError, ValueError):
        raise RecipeError(f"{what}: the LUT must be an (N, N, N, 3) table of numbers, not {type(table).__name__}") from None
    if table.ndim != 4 or table.shape[-1] != 3 or not table.shape[0] == table.shape[1] == table.shape[2]:
        raise RecipeError(f"{what}: a 3D LUT table has shape (N, N, N, 3), not {table.shape}")
    if not np.isfinite(table).all():
        raise RecipeError(f"{what}: the LUT holds values that are not finite numbers")
    if mode not in TITLES:
        raise RecipeError(f"{what}: grading mode {mode!r} is not one of {', '.join(TITLES)}")
    name = os.path.basename(path)
    if mode == "HDR" and ocio.extension(path) == "png" and (table.min() < 0.0 or table.max() > 1.0):
        raise RecipeError(f"{name}: the HDR LUT's ACEScc values reach {table.min():.3g} to "
                          f"{table.max():.3g}, which an 8-bit .png clips to [0, 1]: write a .exr strip or a LUT "
                          "file (.cube)")
    try:
        if parts is not None:
            text = ocio.bake_parts(parts, ocio.extension(path), TITLES[mode])
        else:
            text = (ocio.bake(table, ocio.extension(path), TITLES[mode]) if ocio.extension(path) in LUT_WRITE_FORMATS
                    else None)
    except lut.LUTError as exc:
        raise RecipeError(f"{name}: {exc}") from None
    try:
        if text is not None:
            paths.write_text(path, text)
        else:
            height, width = lut.table_to_strip(table).shape[:2]
            paths.write(path, lambda temp: _save_strip(temp, table, path),
                        lambda temp: imagecheck.whole(temp, (width, height)))
    except OSError as exc:
        raise RecipeError(f"{what}: {paths.os_error(exc, path)}") from None
    return path


def _finish(scene, node, params):
    """The LUT's size from the strip the node reads (N blocks of N x N), and the view transform of the grading
    mode: LDR, Standard (the LUT grades display values); HDR, the scene's own where it maps highlights (AgX,
    Filmic, ACES...: compat.HIGHLIGHT_VIEW_TRANSFORMS), else AgX (the LUT grades ACEScc values of the scene-linear
    image, and the view transform maps what it gives to the display)."""
    image = node.inputs["Lookup Texture"].links[0].from_node.image
    size = node.inputs["LUT Size"].default_value = image.size[1]
    shaper = node.inputs["Shaper"].links[0].from_node.image
    node.inputs["Shaper Size"].default_value = shaper.size[0]
    node.inputs["Shaper Power"].default_value = float(shaper.get(SHAPER_POWER, 1.0))
    domain = [float(v) for v in image.get(DOMAIN, (0.0, 0.0, 0.0, 1.0, 1.0, 1.0))]
    node.inputs["Domain Min"].default_value = domain[:3]
    node.inputs["Domain Max"].default_value = domain[3:]
    hdr = params["grading_mode"] == "HDR"
    node.inputs["HDR"].default_value = 1.0 if hdr else 0.0
    note = f": {image.name} ({size} blocks), contribution {params['contribution']:.3g}"
    current = scene.view_settings.view_transform
    if hdr:
        note += ", HDR (ACEScc)"
        if current not in compat.HIGHLIGHT_VIEW_TRANSFORMS:
            note += (f"; view transform {current} -> {compat.HDR_VIEW_TRANSFORM} (HDR grading keeps highlights "
                     "above 1 for a view transform that maps them)")
            scene.view_settings.view_transform = compat.HDR_VIEW_TRANSFORM
            scene.view_settings.look = "None"
    elif current != VIEW_TRANSFORM:
        note += f"; view transform {current} -> {VIEW_TRANSFORM} (the LUT grades display values)"
        scene.view_settings.view_transform = VIEW_TRANSFORM
        scene.view_settings.look = "None"
    return note


def _demo(scene, params):
    stage.demo_stage(scene)
    applying.apply_recipe(LUT_GRADING, scene, [], params)


HOOKS = {
    LUT_GRADING.id: kinds.compositor_stage(LUT_GRADING, STAGE, images=_images,
                                           needs=("LUT Size", "Shaper Size", "Shaper Power", "Domain Min",
                                                  "Domain Max", "HDR"), finish=_finish, build_demo=_demo),
}
