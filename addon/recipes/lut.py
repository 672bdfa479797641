"""Chapter "LUT for color grading": URP's Color Lookup as a compositor group fed by a LUT strip.

The LUT comes from a strip image (Unity's layout, 16 or 32 blocks, e.g. a NeutralLUT.png graded in Krita or
Photoshop), from a .cube file (DaVinci Resolve, Photoshop; read by colour-science), or from one of the example
looks made in code. Whatever the source, the file gets a packed strip image, so it renders on another machine
without the add-on and without the LUT file.
"""

from __future__ import annotations

import os
from types import SimpleNamespace

from ...node_groups import post as specs
from .. import color
from ..registry import Param, Recipe, RecipeError, register_recipe

CHAPTER = "LUT for color grading"
STAGE = "color_grading"
IMAGE_EXTENSIONS = (".png", ".exr", ".tif", ".tiff", ".tga", ".bmp", ".jpg", ".jpeg")
# The grade is applied to display values: Standard is the view transform that leaves them as they are.
VIEW_TRANSFORM = "Standard"
IMAGE_KEY = "urp_lut"  # on images the recipe made or loaded: what they hold (look, .cube or strip file + stamp)


def _lut():
    from ..color import lut

    return lut


def _stamp(path: str) -> str:
    st = os.stat(path)
    return f"{os.path.abspath(path)}|{st.st_mtime_ns}|{st.st_size}"


def read_table(path: str):
    """The (N, N, N, 3) table in a strip image or .cube file, as an operator or script reads it."""
    lut = _lut()
    if path.lower().endswith(".cube"):
        return lut.read_cube(path)
    import bpy

    image = _load_strip_image(path)
    try:
        return lut.strip_to_table(_pixels(image))
    finally:
        if image.users == 0 and not image.get(IMAGE_KEY):
            bpy.data.images.remove(image)


def _pixels(image):
    import numpy as np

    width, height = image.size
    buf = np.empty(width * height * 4, dtype=np.float32)
    image.pixels.foreach_get(buf)
    return buf.reshape(height, width, 4)[..., :3].astype(np.float64)


def _load_strip_image(path: str):
    """Load a strip image as data (no colour conversion, Unity's sRGB off), refusing other sizes."""
    lut = _lut()
    import bpy

    from .. import kit

    name = os.path.basename(path)
    image = kit.load_image(path, check_existing=False)
    try:
        lut.strip_size(*image.size)
    except lut.LUTError as exc:
        bpy.data.images.remove(image)
        raise RecipeError(f"{name}: {exc}") from None
    image.colorspace_settings.name = "Non-Color"
    return image


def _image_from_table(table, name: str, key: str):
    """A packed float strip image holding ``table`` exactly (EXR, float32, no colour conversion)."""
    import numpy as np

    from .. import kit

    strip = _lut().table_to_strip(table)
    rgba = np.ones((*strip.shape[:2], 4), dtype=np.float32)
    rgba[..., :3] = strip
    image = kit.packed_image(name, rgba, colorspace="Non-Color", file_format="OPEN_EXR")
    image[IMAGE_KEY] = key
    return image


def _cached(key: str):
    import bpy

    return next((im for im in bpy.data.images if im.library is None and im.get(IMAGE_KEY) == key
                 and im.packed_file is not None), None)


def strip_image(params):
    """(image, N) for the recipe's LUT: the file in ``lut`` if set, else the example ``look``. Checks come
    first: a file that is not a usable LUT raises RecipeError and leaves no image behind."""
    lut = _lut()
    path = params["lut"]
    if not path:
        look = params["look"]
        key = f"look:{look}:{lut.DEFAULT_SIZE}"
        image = _cached(key) or _image_from_table(lut.look_table(look, lut.DEFAULT_SIZE),
                                                  f"URP LUT {lut.LOOKS[look][0]}", key)
        return image, lut.DEFAULT_SIZE
    key = f"file:{_stamp(path)}"
    image = _cached(key)
    if image is None and path.lower().endswith(".cube"):
        try:
            table = lut.read_cube(path)
        except lut.LUTError as exc:
            raise RecipeError(str(exc)) from None
        image = _image_from_table(table, f"URP LUT {os.path.splitext(os.path.basename(path))[0]}", key)
    elif image is None:
        image = _load_strip_image(path)
        image.pack()
        image[IMAGE_KEY] = key
    return image, image.size[1]


def export_lut(path: str, table) -> None:
    """Write ``table`` as a strip image (.png: 8-bit like Unity's NeutralLUT.png; .exr: float) or a .cube."""
    lut = _lut()
    lower = path.lower()
    if lower.endswith(".cube"):
        lut.write_cube(path, table)
        return
    if not lower.endswith((".png", ".exr")):
        raise RecipeError(f"{os.path.basename(path)}: write a .png or .exr strip, or a .cube file")
    import bpy
    import numpy as np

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


def _apply(scene, objects, params):
    from ...node_groups import builder
    from .. import compositor, kit

    image, size = strip_image(params)  # every check on the LUT comes first
    (group,) = builder.build_all(LUT_GRADING.groups())
    kit.require_inputs(group, ["Image", "Lookup Texture", "LUT Size", "Contribution"])
    node = compositor.place(scene, LUT_GRADING.id, group, compositor.STAGES[STAGE],
                            images={"Lookup Texture": image})
    node.inputs["LUT Size"].default_value = size
    kit.set_inputs(node, LUT_GRADING.socket_values(params))
    note = ""
    if scene.view_settings.view_transform != VIEW_TRANSFORM:
        note = f"; view transform {scene.view_settings.view_transform} -> {VIEW_TRANSFORM} (the LUT grades display values)"
        scene.view_settings.view_transform = VIEW_TRANSFORM
        scene.view_settings.look = "None"
    return f"Color Lookup: {image.name} ({size} blocks), contribution {params['contribution']:.3g}{note}"


def _clear(scene):
    from .. import compositor

    compositor.remove(scene, LUT_GRADING.id)


def _demo(scene, params):
    from .. import kit

    kit.demo_stage(scene)
    kit.apply_recipe(LUT_GRADING, scene, [], params)


def _operators():
    from . import lut_tools

    return lut_tools.classes()


LUT_GRADING = register_recipe(
    Recipe(
        "lut_grading",
        "LUT Color Grading",
        f"{CHAPTER} > Color Lookup",
        "The image in display space looked up in a LUT strip (blue picks the block, red along x, green along y), "
        "trilinear, mixed by Contribution (Unity: Volume > Color Lookup with a graded NeutralLUT.png)",
        ("eevee", "cycles"),
        specs=(specs.color_lookup,),
        skip=("Image", "Lookup Texture", "LUT Size"),
        extra_params=(
            Param("lut", "LUT", "PATH", "", extensions=(*IMAGE_EXTENSIONS, ".cube"),
                  description="A LUT strip image (1024 x 32 or 256 x 16, Unity's layout) or a .cube file; "
                  "empty uses Look"),
            Param("look", "Look", "ENUM", "NIGHT", choices=tuple((k, v[0], v[1]) for k, v in color.LOOKS.items()),
                  description="Example LUT made by the add-on, used when no LUT file is given"),
        ),
        target="SCENE",
        apply=_apply,
        build_demo=_demo,
        hooks=SimpleNamespace(clear=_clear, operators=_operators),
    )
)
