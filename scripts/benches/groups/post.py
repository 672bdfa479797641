"""sizes: width, height (1920 x 1080), lut (its size)

compositor RECIPE       each post-processing recipe's compositor group on the frame's passes (a Cycles
                        render of the ambient occlusion demo, one EXR per pass, read by Image nodes)
                        anchor: the same frame through an empty compositor (image to output)
lut, compositor         the Color Lookup group with a 33³ LUT
                        anchor: colour-science's LUT3D.apply (trilinear, numpy) on the same display values
lut, max abs difference the compositor's grade against colour-science's, display values
                        anchor: the target, 1e-4
                        With --recipe, only the named recipes' rows (the lut rows are lut_grading's).
"""

from __future__ import annotations

import pathlib
import shutil
import tempfile

from ..framework import Context, Figure, timing
from ..framework import compat as _compat

ORDER = 40
RECIPES = ("ssao", "outline_sobel", "lut_grading", "stencil_xray")  # a compositor row each, in this order


POST_SIZE = (1920, 1080)
# The LUT size the issue measures against colour-science (a .cube size; strips hold 16 or 32).
LUT_BENCH_SIZE = 33


def _exr(path, pixels):
    import numpy as np
    import OpenImageIO as oiio

    pixels = np.ascontiguousarray(pixels, dtype=np.float32)
    h, w = pixels.shape[:2]
    channels = 1 if pixels.ndim == 2 else pixels.shape[2]
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(w, h, channels, oiio.FLOAT))
    out.write_image(pixels)
    out.close()


def _passes_frame(ctx, folder):
    """A 1920 x 1080 Cycles frame of the ambient occlusion demo with every pass the post recipes read, one EXR
    per pass (rows top first, as files store them). Returns {pass name: path}."""
    import bpy
    import OpenImageIO as oiio

    registry, applying = ctx.source("addon.registry"), ctx.applying()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    applying.build_demo(registry.get("ssao"), scene, registry.get("ssao").resolve())
    scene.render.resolution_x, scene.render.resolution_y = POST_SIZE
    scene.render.engine = "CYCLES"
    scene.cycles.samples = 1
    scene.cycles.use_denoising = False
    _compat().set_compositor_tree(scene, None)
    settings = scene.render.image_settings
    _compat().set_file_format(settings, "OPEN_EXR_MULTILAYER")
    scene.render.filepath = str(folder / "frame.exr")
    scene.render.use_file_extension = False
    bpy.ops.render.render(write_still=True)
    paths = {}
    inp = oiio.ImageInput.open(str(folder / "frame.exr"))
    index = 0
    while inp.seek_subimage(index, 0):  # 5.x writes a part per pass, 4.5 one part with every channel
        names = inp.spec().channelnames
        pixels = inp.read_image(index, 0, 0, len(names), oiio.FLOAT)
        passes: dict = {}
        for channel, name in enumerate(names):
            layer, kind = name.split(".")[:2]
            if layer != "Composite":
                passes.setdefault(kind, []).append(channel)
        for kind, channels in passes.items():
            kind = _compat().pass_name(kind)
            paths[kind] = folder / f"{kind}.exr"
            _exr(paths[kind], pixels[..., channels])
        index += 1
    inp.close()
    return paths


def _compositor_scene(paths, feeds, build=None):
    """A new file whose compositor reads ``feeds`` (group input -> pass name) from image files into the group
    ``build()`` makes (none: the image straight to the output). No Render Layers node, so rendering runs the
    compositor only."""
    import bpy

    bpy.ops.wm.read_factory_settings(use_empty=True)
    group = build() if build is not None else None
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = POST_SIZE
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = "Standard"
    compat = _compat()
    tree = compat.new_compositor_tree(scene, "Bench")
    out = compat.compositor_output(tree)
    images = {}
    for name in {"Combined", *feeds.values()}:
        node = tree.nodes.new("CompositorNodeImage")
        node.image = bpy.data.images.load(str(paths[name]))
        if name != "Combined":
            node.image.colorspace_settings.name = "Non-Color"
        images[name] = node
    if group is None:
        tree.links.new(images["Combined"].outputs["Image"], out.inputs[0])
    else:
        node = tree.nodes.new("CompositorNodeGroup")
        node.node_tree = group
        tree.links.new(images["Combined"].outputs["Image"], node.inputs["Image"])
        for group_input, name in feeds.items():
            tree.links.new(images[name].outputs["Image"], node.inputs[group_input])
        tree.links.new(node.outputs["Image"], out.inputs[0])
    return scene, node if group is not None else None


def _composite(scene):
    import bpy

    bpy.ops.render.render(write_still=False, scene=scene.name)


def run(ctx: Context) -> list[Figure]:
    """Each post-processing recipe's compositor group on a 1920 x 1080 frame, and the LUT against colour-science."""
    import warnings

    import bpy
    import numpy as np
    import OpenImageIO as oiio

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import colour

    builder, lut = ctx.source("node_groups.builder"), ctx.source("addon.color.lut")
    ssao, sobel, lut_group, stencil = (ctx.source(f"node_groups.{name}")
                                       for name in ("ssao", "sobel", "lut", "stencil"))
    lut_recipe = ctx.source("addon.impl.lut")
    folder = pathlib.Path(tempfile.mkdtemp(prefix="urp_bench_post_"))  # removed at the end
    paths = _passes_frame(ctx, folder)
    sizes = {"width": POST_SIZE[0], "height": POST_SIZE[1]}
    cases = {
        # The group the recipe places at its defaults (the ssao group measures the other options).
        "ssao": (lambda: ssao.variant(4, "INTERLEAVED_GRADIENT", False), dict(ssao.AO_PASSES), {}),
        "outline_sobel": (sobel.sobel_outline, {"Normal": "Normal"}, {}),
        "lut_grading": (lut_group.color_lookup, {}, {"Contribution": 1.0}),
        "stencil_xray": (stencil.stencil, {"Without See-Through": "Combined", "Mask": "Ambient Occlusion"}, {}),
    }
    assert tuple(cases) == RECIPES, "RECIPES names the cases' recipes"
    figures = []
    plain, _ = _compositor_scene(paths, {}, None)
    _composite(plain)
    anchor = ctx.measure(lambda: _composite(plain))
    for recipe_id, (factory, feeds, values) in cases.items():
        if not ctx.wants(recipe_id):
            continue
        scene, node = _compositor_scene(paths, feeds, lambda: builder.build(factory()))
        for name, value in values.items():
            node.inputs[name].default_value = value
        if recipe_id == "lut_grading":
            table = lut.look_table("NIGHT", LUT_BENCH_SIZE)
            strip = lut_recipe._image_from_table(table, "Bench LUT", "bench")
            tree = _compat().compositor_tree(scene)
            source = tree.nodes.new("CompositorNodeImage")
            source.image = strip
            tree.links.new(source.outputs["Image"], node.inputs["Lookup Texture"])
            node.inputs["LUT Size"].default_value = LUT_BENCH_SIZE
        _composite(scene)  # the first run compiles and caches
        took = ctx.measure(lambda: _composite(scene))
        figures.append(timing(f"compositor {recipe_id}", took, "compositor, image only", anchor, **sizes))
        if recipe_id == "lut_grading":
            scene.render.image_settings.file_format = "OPEN_EXR"
            scene.render.image_settings.color_depth = "32"
            scene.render.filepath = str(folder / "graded.exr")
            scene.render.use_file_extension = False
            bpy.ops.render.render(write_still=True, scene=scene.name)
            graded = oiio.ImageBuf(str(folder / "graded.exr")).get_pixels(oiio.FLOAT)[..., :3]
            linear = oiio.ImageBuf(str(paths["Combined"])).get_pixels(oiio.FLOAT)[..., :3]
            display = np.clip(colour.cctf_encoding(np.clip(linear, 0, None), function="sRGB"), 0, 1)
            reference = colour.LUT3D(table)
            apply = lambda: reference.apply(display, interpolator=colour.algebra.table_interpolation_trilinear)  # noqa: E731
            expected = apply()
            numpy_time = ctx.measure(apply)
            diff = float(np.abs(colour.cctf_encoding(np.clip(graded, 0, None), function="sRGB") - expected).max())
            lut_sizes = {**sizes, "lut": LUT_BENCH_SIZE}
            figures.append(timing("lut, compositor", took, "colour-science LUT3D.apply", numpy_time, **lut_sizes))
            figures.append(Figure("lut, max abs difference", diff, "target", 1e-4, "", lut_sizes))
    shutil.rmtree(folder, ignore_errors=True)
    return figures
