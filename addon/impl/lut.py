"""The Color Lookup in Blender: a compositor stage fed by a packed strip image made from the LUT file or look."""

from __future__ import annotations

import os

import bpy
import numpy as np

from ..color import LUT_FILE_FORMATS, LUT_WRITE_FORMATS, lut, ocio
from .. import applying, kinds, shading, stage
from ..recipes.lut import IMAGE_KEY, LUT_GRADING, STAGE, VIEW_TRANSFORM
from ..registry import RecipeError


def _stamp(path: str) -> str:
    st = os.stat(path)
    return f"{os.path.abspath(path)}|{st.st_mtime_ns}|{st.st_size}"


def is_lut_file(path: str) -> bool:
    """Whether ``path`` names a LUT file read through OpenColorIO (not a strip image)."""
    return ocio.extension(path) in LUT_FILE_FORMATS


def read_table(path: str):
    """The (N, N, N, 3) table in a strip image or a LUT file (any format OpenColorIO reads), as an operator or
    script reads it."""
    if is_lut_file(path):
        try:
            return ocio.read(path)
        except lut.LUTError as exc:
            raise RecipeError(str(exc)) from None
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
    return buf.reshape(height, width, 4)[..., :3].astype(np.float64)


def _load_strip_image(path: str):
    """Load a strip image as data (no colour conversion, Unity's sRGB off), refusing other sizes."""
    name = os.path.basename(path)
    image = shading.load_image(path, check_existing=False)
    try:
        lut.strip_size(*image.size)
    except lut.LUTError as exc:
        bpy.data.images.remove(image)
        raise RecipeError(f"{name}: {exc}") from None
    image.colorspace_settings.name = "Non-Color"
    return image


def _image_from_table(table, name: str, key: str):
    """A packed float strip image holding ``table`` exactly (EXR, float32, no colour conversion)."""
    strip = lut.table_to_strip(table)
    rgba = np.ones((*strip.shape[:2], 4), dtype=np.float32)
    rgba[..., :3] = strip
    image = shading.packed_image(name, rgba, colorspace="Non-Color", file_format="OPEN_EXR")
    image[IMAGE_KEY] = key
    return image


def _cached(key: str):
    return next((im for im in bpy.data.images if im.library is None and im.get(IMAGE_KEY) == key
                 and im.packed_file is not None), None)


def strip_image(params):
    """(image, N) for the recipe's LUT: the file in ``lut`` if set, else the example ``look``. Checks come
    first: a file that is not a usable LUT raises RecipeError and leaves no image behind."""
    path = params["lut"]
    if not path:
        look = params["look"]
        key = f"look:{look}:{lut.DEFAULT_SIZE}"
        image = _cached(key) or _image_from_table(lut.look_table(look, lut.DEFAULT_SIZE),
                                                  f"URP LUT {lut.LOOKS[look][0]}", key)
        return image, lut.DEFAULT_SIZE
    key = f"file:{_stamp(path)}"
    image = _cached(key)
    if image is None and is_lut_file(path):
        table = read_table(path)
        image = _image_from_table(table, f"URP LUT {os.path.splitext(os.path.basename(path))[0]}", key)
    elif image is None:
        image = _load_strip_image(path)
        image.pack()
        image[IMAGE_KEY] = key
    return image, image.size[1]


def export_lut(path: str, table) -> None:
    """Write ``table`` as a strip image (.png: 8-bit like Unity's NeutralLUT.png; .exr: float) or a LUT file that
    OpenColorIO bakes (.cube, .3dl, .csp, ...: ``LUT_WRITE_FORMATS``)."""
    lower = path.lower()
    if ocio.extension(path) in LUT_WRITE_FORMATS:
        try:
            ocio.write(path, table)
        except lut.LUTError as exc:
            raise RecipeError(str(exc)) from None
        return
    if not lower.endswith((".png", ".exr")):
        raise RecipeError(f"{os.path.basename(path)}: write a .png or .exr strip, or a LUT file ("
                          f"{', '.join('.' + e for e in LUT_WRITE_FORMATS)})")
    strip = lut.table_to_strip(table)
    height, width = strip.shape[:2]
    is_float = lower.endswith(".exr")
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
            raise RecipeError(f"{os.path.basename(path)}: cannot write it ({exc})") from None
    finally:
        bpy.data.images.remove(image)


def _finish(scene, node, params):
    """The LUT's size from the strip the node reads (N blocks of N x N), and Standard view: the LUT grades display
    values."""
    image = node.inputs["Lookup Texture"].links[0].from_node.image
    size = node.inputs["LUT Size"].default_value = image.size[1]
    note = f": {image.name} ({size} blocks), contribution {params['contribution']:.3g}"
    if scene.view_settings.view_transform != VIEW_TRANSFORM:
        note += (f"; view transform {scene.view_settings.view_transform} -> {VIEW_TRANSFORM} (the LUT grades "
                 "display values)")
        scene.view_settings.view_transform = VIEW_TRANSFORM
        scene.view_settings.look = "None"
    return note


def _demo(scene, params):
    stage.demo_stage(scene)
    applying.apply_recipe(LUT_GRADING, scene, [], params)


HOOKS = {
    LUT_GRADING.id: kinds.compositor_stage(LUT_GRADING, STAGE, images=lambda p: {"Lookup Texture": strip_image(p)[0]},
                                           needs=("LUT Size",), finish=_finish, build_demo=_demo),
}
