"""sizes: width, height (1920 x 1080), lut (the 3D table's size), shaper (the Shaper's texels), power

lut_shaper, 3D table only    the Color Lookup group as the recipe places it for a file with no 1D part: a 33³
                             table and the 2-texel identity Shaper
lut_shaper, 1D N + 3D table  the same with a file's 1D part as the Shaper: 4096 texels (a 1D LUT or a fine
                             shaper, power 1) and 16384 texels at power ½ (a steep curve near black)
                             anchor (each): the same frame through an empty compositor (image to output),
                             measured in turn with the cases, round after round (--repeat rounds, medians)
lut_shaper, 1D N + 3D vs 3D  the 1D + 3D time again, against the 3D-only time of the same run: what the Shaper's
                             texture size costs over the identity Shaper every lookup reads anyway
                             The frame is 1920 x 1080 colours in [0, 1.2) (a gradient and noise), read by an Image
                             node; no render engine runs.
"""

from __future__ import annotations

import pathlib
import shutil
import tempfile

from ..framework import Context, Figure, timing
from . import post

ORDER = 42
RECIPES = ("lut_grading",)
TABLE_SIZE = 33
SHAPERS = ((4096, 1.0), (16384, 0.5))  # (texels, power): the Shaper grids ocio_read.py tries first


def _frame(folder: pathlib.Path) -> dict:
    import numpy as np

    width, height = post.POST_SIZE
    x = np.linspace(0.0, 1.2, width)[None, :, None]
    y = np.linspace(0.0, 1.0, height)[:, None, None]
    rng = np.random.default_rng(42)
    pixels = np.clip(x * np.array([1.0, 0.7, 0.4]) + 0.3 * y + 0.1 * rng.random((height, width, 3)), 0.0, None)
    path = folder / "Combined.exr"
    post._exr(path, pixels)
    return {"Combined": path}


def run(ctx: Context) -> list[Figure]:
    import statistics
    import time

    import numpy as np

    builder, lut, lut_group = (ctx.source(m) for m in ("node_groups.builder", "addon.color.lut", "node_groups.lut"))
    recipe = ctx.source("addon.impl.lut")
    compat = post._compat()
    folder = pathlib.Path(tempfile.mkdtemp(prefix="urp_bench_lut_shaper_"))  # removed at the end
    paths = _frame(folder)
    table = lut.look_table("NIGHT", TABLE_SIZE)
    cases = [("lut_shaper, 3D table only", 2, 1.0)]
    cases += [(f"lut_shaper, 1D {texels} (power {power:g}) + 3D table", texels, power) for texels, power in SHAPERS]
    # One file, one group node per case beside the image: each run links the output to one of them (the
    # compositor evaluates only what reaches the output), so the cases and the anchor are measured in turn,
    # round after round, and a change of load on a shared machine falls on all of them alike.
    scene, first = post._compositor_scene(paths, {}, lambda: builder.build(lut_group.color_lookup()))
    tree = compat.compositor_tree(scene)
    out = compat.compositor_output(tree)
    image = first.inputs["Image"].links[0].from_node
    strip = recipe._image_from_table(table, "Bench LUT", "bench:table")
    outputs = {"compositor, image only": image.outputs["Image"]}
    for index, (name, texels, power) in enumerate(cases):
        node = first if index == 0 else tree.nodes.new("CompositorNodeGroup")
        node.node_tree = first.node_tree
        tree.links.new(image.outputs["Image"], node.inputs["Image"])
        ramp = np.linspace(0.0, 1.0, texels) ** (1.0 / power)
        shaper = np.stack([ramp ** 0.9, ramp, ramp ** 1.1], axis=-1)  # per channel, within [0, 1]
        feeds = {"Lookup Texture": strip,
                 "Shaper": recipe._image_from_shaper(shaper, power, f"Bench Shaper {texels}", f"bench:shaper:{texels}")}
        for socket, data in feeds.items():
            source = tree.nodes.new("CompositorNodeImage")
            source.image = data
            tree.links.new(source.outputs["Image"], node.inputs[socket])
        values = {"Contribution": 1.0, "LUT Size": TABLE_SIZE, "Shaper Size": texels, "Shaper Power": power}
        for key, value in values.items():
            node.inputs[key].default_value = value
        outputs[name] = node.outputs["Image"]
    runs: dict = {name: [] for name in outputs}
    for _round in range(ctx.repeat):
        for name, socket in outputs.items():
            tree.links.new(socket, out.inputs[0])
            post._composite(scene)  # the first run after relinking builds the new evaluation
            start = time.perf_counter()
            post._composite(scene)
            runs[name].append(time.perf_counter() - start)
    times = {name: statistics.median(values) for name, values in runs.items()}
    anchor = "compositor, image only"
    figures = []
    for name, texels, power in cases:
        sizes = {"width": post.POST_SIZE[0], "height": post.POST_SIZE[1], "lut": TABLE_SIZE, "shaper": texels,
                 "power": power}
        figures.append(timing(name, times[name], anchor, times[anchor], **sizes))
    base = cases[0][0]
    for name, texels, power in cases[1:]:
        figures.append(timing(name.replace(" + 3D table", " + 3D vs 3D"), times[name], base, times[base],
                              width=post.POST_SIZE[0], height=post.POST_SIZE[1], lut=TABLE_SIZE, shaper=texels,
                              power=power))
    shutil.rmtree(folder, ignore_errors=True)
    return figures
