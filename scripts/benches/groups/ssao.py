"""sizes: width, height (1920 x 1080), samples, nodes (per-pixel nodes evaluated, nested groups counted whole)

ssao, all samples built   URP Ambient Occlusion, the general group (the Add menu's): 12 samples, both noises,
                          both resolutions and the engine's path evaluated at every pixel, Samples 4
ssao, METHOD SAMPLES ...  the group the recipe's apply places for those values (``node_groups.ssao.variant``):
                          Low / Medium / High with interleaved gradient, Low with blue noise, Low downsampled,
                          Method Engine; each on the frame's passes of the post group (a Cycles render of the
                          ambient occlusion demo, read by Image nodes), Blur Quality High (Blur Size 4)
ssao, blur 0              the default's group with Blur Size 0: what the depth-guided blur costs
ssao, Blur Quality ...    the default's samples and method with URP's Medium (Gaussian) or Low (Kawase) blur
                          instead of High's bilateral one
ssao, Source Depth, ...   the default's group with Source Depth: the normals rebuilt from the depth pass at Normal
                          Quality Low / Medium / High (1 / 5 / 9 depth texels), no Normal pass read
                          anchor (each): the same frame through an empty compositor (image to output), measured
                          just before it in the same run
ssao, max |default - all samples built|
                          the default's image against the general group's at Samples 4 (1e-4: the target)
ssao, Downsample vs full resolution
                          the Downsample row's time against the default's (full resolution), both measured above in
                          the same run: the placed Downsample group computes and blurs the occlusion on a
                          half-resolution buffer and brings it back bilinearly
"""

from __future__ import annotations

import pathlib
import shutil
import tempfile

from ..framework import Context, Figure, timing
from . import post

ORDER = 41
RECIPES = ("ssao",)
DEFAULT = "ssao, interleaved gradient, Low (4), the default"
DOWNSAMPLE = "ssao, interleaved gradient, Low (4), Downsample"


def _per_pixel_nodes(group) -> int:
    """Nodes a pixel passes through: group nodes counted by their contents."""
    count = 0
    for node in group.nodes:
        if node.bl_idname == "CompositorNodeGroup" and node.node_tree is not None:
            count += _per_pixel_nodes(node.node_tree)
        elif node.bl_idname not in ("NodeGroupInput", "NodeGroupOutput", "NodeFrame", "NodeReroute"):
            count += 1
    return count


def _render_pixels(scene, path):
    import bpy
    import OpenImageIO as oiio

    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.render.filepath = str(path)
    scene.render.use_file_extension = False
    bpy.ops.render.render(write_still=True, scene=scene.name)
    return oiio.ImageBuf(str(path)).get_pixels(oiio.FLOAT)[..., :3]


def run(ctx: Context) -> list[Figure]:
    import numpy as np

    builder, ssao = ctx.source("node_groups.builder"), ctx.source("node_groups.ssao")
    impl = ctx.source("addon.impl.ssao")
    compat = ctx.source("compat")
    folder = pathlib.Path(tempfile.mkdtemp(prefix="urp_bench_ssao_"))  # removed at the end
    paths = post._passes_frame(ctx, folder)
    gradient, blue = "INTERLEAVED_GRADIENT", "BLUE_NOISE"
    cases = [  # name, spec factory, input values
        ("ssao, all samples built", ssao.ambient_occlusion, {"Samples": 4}),
        ("ssao, interleaved gradient, Low (4), the default", lambda: ssao.variant(4, gradient, False), {"Samples": 4}),
        ("ssao, interleaved gradient, Medium (8)", lambda: ssao.variant(8, gradient, False), {"Samples": 8}),
        ("ssao, interleaved gradient, High (12)", lambda: ssao.variant(12, gradient, False), {"Samples": 12}),
        ("ssao, blue noise, Low (4)", lambda: ssao.variant(4, blue, False), {"Samples": 4, "Blue Noise": True}),
        ("ssao, interleaved gradient, Low (4), Downsample", lambda: ssao.variant(4, gradient, True),
         {"Samples": 4, "Downsample": True}),
        ("ssao, Method Engine", lambda: ssao.variant(4, "ENGINE", False), {"Use Engine Occlusion": True}),
        ("ssao, blur 0", lambda: ssao.variant(4, gradient, False), {"Samples": 4, "Blur Size": 0}),
        ("ssao, Blur Quality Medium (Gaussian)", lambda: ssao.variant(4, gradient, False, "MEDIUM"),
         {"Samples": 4, "Blur Quality": 1}),
        ("ssao, Blur Quality Low (Kawase)", lambda: ssao.variant(4, gradient, False, "LOW"),
         {"Samples": 4, "Blur Quality": 0}),
        *((f"ssao, Source Depth, Normal Quality {quality.title()} ({ssao.NORMAL_TAPS[quality]})",
           lambda quality=quality: ssao.variant(4, gradient, False, source="DEPTH", normal_quality=quality),
           {"Samples": 4}) for quality in ssao.NORMAL_QUALITIES),
    ]
    figures, images, took_by_name = [], {}, {}
    for name, factory, values in cases:
        plain, _ = post._compositor_scene(paths, {}, None)
        post._composite(plain)
        anchor = ctx.measure(lambda: post._composite(plain))
        scene, node = post._compositor_scene(paths, dict(ssao.AO_PASSES), lambda: builder.build(factory()))
        for key, value in values.items():
            node.inputs[key].default_value = value
        if values.get("Blue Noise"):
            tree = compat.compositor_tree(scene)
            source = tree.nodes.new("CompositorNodeImage")
            source.image = impl.blue_noise_image()
            tree.links.new(source.outputs["Image"], node.inputs["Blue Noise Texture"])
        post._composite(scene)  # the first run compiles and caches
        took = ctx.measure(lambda: post._composite(scene))
        took_by_name[name] = took
        figures.append(timing(name, took, "compositor, image only", anchor, width=post.POST_SIZE[0],
                              height=post.POST_SIZE[1], samples=values.get("Samples", 0),
                              nodes=_per_pixel_nodes(node.node_tree)))
        if name in ("ssao, all samples built", "ssao, interleaved gradient, Low (4), the default"):
            images[name] = _render_pixels(scene, folder / "image.exr")
    diff = float(np.abs(images["ssao, all samples built"]
                        - images["ssao, interleaved gradient, Low (4), the default"]).max())
    figures.append(Figure("ssao, max |default - all samples built|", diff, "target", 1e-4, ""))
    figures.append(timing("ssao, Downsample vs full resolution", took_by_name[DOWNSAMPLE],
                          "the default (full resolution)", took_by_name[DEFAULT], width=post.POST_SIZE[0],
                          height=post.POST_SIZE[1], samples=4))
    shutil.rmtree(folder, ignore_errors=True)
    return figures
