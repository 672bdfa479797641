#!/usr/bin/env python3
"""Benchmarks. Each figure is printed next to an anchor measured in the same run, as a ratio, because
absolute times depend on the machine. Every time is the median of ``--repeat`` runs.

    python scripts/bench.py [--repeat N] [--only GROUP [GROUP ...]] [--json]
    python scripts/bench.py --list

Output: by default a table, one row per figure (label, value, anchor label, anchor value, ratio, sizes).
``--json`` writes one JSON object per figure and line instead (keys: group, name, value, unit, anchor,
anchor_value, ratio, sizes); ``ratio`` is null when the anchor took no measurable time. ``--list`` writes the
group names, one a line, without starting Blender. Only figures go to stdout: progress and everything Blender
prints go to stderr.

Groups and their figures (``sizes`` in each figure says how much work it measured):

  node_groups   sizes: recipes, groups (nested groups included), nodes
    node groups, cold       building every recipe's node groups in an empty file
                            anchor: copying the same finished groups (Blender's own datablock copy)
    node groups, warm       building them again when they are current (the no-op path every apply takes)
                            anchor: node groups, cold
  enable        sizes: recipes, modules (the add-on's Python modules loaded)
    enable add-on, first    enabling the installed extension (zip built and installed into a temporary user
                            folder) the first time, which also imports its modules
                            anchor: enabling the bundled Node Wrangler add-on
    enable add-on, again    enabling it again (modules already imported)
                            anchor: enabling the bundled Node Wrangler add-on
  panel         sizes: recipes, panels, groups (URP groups in the file)
    panel draw              one draw of the URP sidebar tab: VIEW3D_PT_urp and every recipe's sub-panel, with
                            every recipe's node groups built in the file and their statuses cached (a redraw)
                            anchor: the same draw in a file with no URP groups
    panel draw, first       the same draw right after the groups changed (the status cache empty, so every
                            group's status is worked out again)
                            anchor: the same draw in a file with no URP groups
    panel draw, 20 recipes  the redraw with twenty recipes' worth of groups in the file (the recipes' groups
                            copied under other names) and twenty recipe sections drawn
                            anchor: the same draw in a file with no URP groups (the real recipes' sections)
                            The panels' draw functions run with a stand-in layout (as tests/test_ui.py does, so
                            this works in background mode): the figures are the add-on's Python side of a draw,
                            not Blender's layout and drawing.

  post          sizes: width, height (1920 x 1080), lut (its size)
    compositor RECIPE       each post-processing recipe's compositor group on the frame's passes (a Cycles
                            render of the ambient occlusion demo, one EXR per pass, read by Image nodes)
                            anchor: the same frame through an empty compositor (image to output)
    lut, compositor         the Color Lookup group with a 33³ LUT
                            anchor: colour-science's LUT3D.apply (trilinear, numpy) on the same display values
    lut, max abs difference the compositor's grade against colour-science's, display values
                            anchor: the target, 1e-4

  grass         sizes: blades (--blades N, 62,500 by default: the chapter's field)
    objects, ...            the blades as separate objects, each with its own copy of the blade mesh (Unity:
                            a prefab instantiated per blade): create, evaluate (depsgraph), memory (RSS growth),
                            Cycles 64 x 64 at 1 sample
    linked duplicates, ...  the same with every object sharing one mesh
                            anchors: the same figure for geometry-node instances (the recipe's modifier)
    instances, re-evaluate  the instancer evaluated again (a parameter changed, or a frame of wind)
                            anchor: the target, 1 s (for 1,000,000 blades)
    instances, memory       the RSS growth of the instanced field
                            anchor: 64 bytes per blade, the 4 x 4 float transform every instance stores
                            Each way runs in a fresh process of its own, so its memory is its own.
                            Above 250,000 blades only the instances are measured (objects would take minutes).

  terrain       sizes: samples (256 x 256)
    terrain, regenerate     the Perlin terrain evaluated again after its Scale changed (the e-book's Update())
                            anchor: the 50 ms target
    terrain vs numpy        the same time
                            anchor: numpy computing sin x · cos y on the same grid

  recipes       sizes: groups (the recipe's, nested included), objects (in its demo)
    RECIPE, groups          building the recipe's node groups in an empty file
    RECIPE, demo            building its demo scene (groups, objects, materials, the apply)
                            anchor: building the toon demo stage with no recipe
    RECIPE, Cycles 160x90   a Cycles render of its demo at 4 samples (warm)
                            anchor: the same render of the bare demo stage

A new group is a function ``fn(ctx) -> list[Figure]`` decorated with ``@group("name")``; groups run in the order
they are defined here. Each group sets up the state it needs itself (empty file, add-on enabled or not).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, field, replace
from importlib import import_module
from typing import Callable

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import _package  # noqa: E402  (bpy-free: loading the package imports nothing from Blender)

EXTENSION = f"bl_ext.user_default.{_package.NAME}"


@dataclass(frozen=True)
class Figure:
    """One measured figure next to its anchor, measured in the same run."""

    name: str
    value: float
    anchor: str
    anchor_value: float
    unit: str = "ms"
    sizes: dict = field(default_factory=dict)  # how much work was measured, e.g. {"groups": 4, "nodes": 95}
    group: str = ""  # the group that measured it (filled in by the runner)
    ratio: float | None = field(init=False)  # value / anchor_value; None when the anchor is zero

    def __post_init__(self):
        object.__setattr__(self, "ratio", self.value / self.anchor_value if self.anchor_value > 0 else None)


def timing(name: str, seconds: float, anchor: str, anchor_seconds: float, **sizes) -> Figure:
    """A figure from two times in seconds, shown in milliseconds."""
    return Figure(name, seconds * 1000.0, anchor, anchor_seconds * 1000.0, "ms", dict(sizes))


GROUPS: dict[str, Callable[["Context"], list[Figure]]] = {}


def group(name: str):
    """Register ``fn(ctx) -> list[Figure]`` as the benchmark group ``name``."""

    def add(fn):
        if name in GROUPS:
            raise ValueError(f"benchmark group {name!r} defined twice")
        GROUPS[name] = fn
        return fn

    return add


class Context:
    """What the groups share: the repeat count, and the package and extension, each loaded once."""

    def __init__(self, repeat: int, blades: int = 62_500, grass_variant: str = ""):
        self.repeat = repeat
        self.blades = blades  # the grass group's size
        self.grass_variant = grass_variant  # set in the grass group's child processes
        self._extension: str | None = None

    def measure(self, fn: Callable[[], object], setup: Callable[[], object] | None = None) -> float:
        """Median seconds of ``repeat`` runs of ``fn``; ``setup`` runs untimed before each."""
        times = []
        for _ in range(self.repeat):
            if setup is not None:
                setup()
            start = time.perf_counter()
            fn()
            times.append(time.perf_counter() - start)
        return statistics.median(times)

    def source(self, module: str):
        """A module of the repository's own package (``urp_cookbook``, not installed), every recipe loaded."""
        pkg = _package.load()
        import_module(f"{pkg.__name__}.addon.recipes")  # the registry is a leaf: the recipe modules fill it
        return import_module(f"{pkg.__name__}.{module}")

    def extension(self) -> str:
        """Build the extension zip and install it (disabled) into the temporary user folder, once; its module."""
        if self._extension is None:
            import bpy

            cli = pathlib.Path(bpy.utils.system_resource("SCRIPTS")) / "addons_core" / "bl_pkg" / "cli" / "blender_ext.py"
            out = tempfile.mkdtemp(prefix="urp_bench_dist_")
            subprocess.run([sys.executable, str(cli), "build", "--source-dir", str(_package.ROOT), "--output-dir", out],
                           check=True, capture_output=True)
            (zip_path,) = pathlib.Path(out).glob(f"{_package.NAME}-*.zip")
            bpy.ops.wm.read_factory_settings(use_empty=True)
            bpy.ops.extensions.package_install_files(filepath=str(zip_path), repo="user_default",
                                                     enable_on_install=False)
            self._extension = EXTENSION
        return self._extension


def _compat():
    """The repository's compat module (the version differences)."""
    return import_module(f"{_package.load().__name__}.compat")


def _all_specs(specs, builder):
    """The specs and the groups they use in the running Blender, each once, in build order."""
    found = {}
    for spec in specs:
        for s in builder.nested(spec) + [spec]:
            found.setdefault(s.name, s)
    return list(found.values())


@group("node_groups")
def bench_node_groups(ctx: Context) -> list[Figure]:
    import bpy

    registry = ctx.source("addon.registry")
    builder = ctx.source("node_groups.builder")
    recipes = registry.recipes()
    specs = [spec for r in recipes for spec in r.groups()]
    every = _all_specs(specs, builder)
    sizes = {"recipes": len(recipes), "groups": len(every), "nodes": sum(len(s.nodes) for s in every)}

    def build():
        for spec in specs:
            builder.build(spec)

    cold = ctx.measure(build, setup=lambda: bpy.ops.wm.read_factory_settings(use_empty=True))
    warm = ctx.measure(build)
    originals = [bpy.data.node_groups[s.name] for s in every]

    def drop_copies():
        for g in [g for g in bpy.data.node_groups if g not in originals]:
            bpy.data.node_groups.remove(g)

    copy = ctx.measure(lambda: [g.copy() for g in originals], setup=drop_copies)
    drop_copies()
    return [
        timing("node groups, cold", cold, "copy of the same groups", copy, **sizes),
        timing("node groups, warm", warm, "node groups, cold", cold, **sizes),
    ]


@group("enable")
def bench_enable(ctx: Context) -> list[Figure]:
    import bpy  # noqa: F401  (addon_utils is importable once bpy is)
    import addon_utils

    module = ctx.extension()

    def cycle(name):
        start = time.perf_counter()
        addon_utils.enable(name, default_set=True)
        took = time.perf_counter() - start
        addon_utils.disable(name, default_set=True)
        return took

    first = cycle(module)  # the first enable also imports the modules
    registry = import_module(f"{module}.addon.registry")
    sizes = {"recipes": len(registry.recipes()),
             "modules": len([m for m in sys.modules if m == module or m.startswith(module + ".")])}
    ours = statistics.median([cycle(module) for _ in range(ctx.repeat)])
    cycle("node_wrangler")
    anchor = statistics.median([cycle("node_wrangler") for _ in range(ctx.repeat)])
    return [
        timing("enable add-on, first", first, "enable Node Wrangler", anchor, **sizes),
        timing("enable add-on, again", ours, "enable Node Wrangler", anchor, **sizes),
    ]


class _Layout:
    """Stands in for a UILayout (as tests/test_ui.py's Recorder does): takes every call, shows nothing."""

    def __getattr__(self, name):
        if name in {"column", "row", "box", "split", "grid_flow", "column_flow"}:
            return lambda *a, **k: self
        if name == "operator":
            return lambda *a, **k: _OperatorProps()
        return lambda *a, **k: None

    def __setattr__(self, name, value):
        pass  # use_property_split and friends: layout flags


class _OperatorProps:
    def __setattr__(self, name, value):
        pass


TWENTY = 20


@group("panel")
def bench_panel(ctx: Context) -> list[Figure]:
    import bpy
    import addon_utils

    module = ctx.extension()
    addon_utils.enable(module, default_set=True)
    try:
        bpy.ops.wm.read_homefile(use_empty=True)  # an empty file; the add-on stays enabled
        registry = import_module(f"{module}.addon.registry")
        operators = import_module(f"{module}.addon.operators")
        builder = import_module(f"{module}.node_groups.builder")
        recipes = registry.recipes()
        panels = [bpy.types.VIEW3D_PT_urp] + [getattr(bpy.types, "VIEW3D_PT_urp_" + r.id) for r in recipes]
        owners = [type(cls.__name__, (), {"layout": _Layout()})() for cls in panels]  # stands in for `self`
        context = bpy.context

        def draw():
            for cls, owner in zip(panels, owners):
                cls.draw(owner, context)

        draw()  # warm up (the add-on's spec cache)
        empty = ctx.measure(draw)
        specs = [spec for r in recipes for spec in r.groups()]
        for spec in specs:
            builder.build(spec)
        built = [s for s in _all_specs(specs, builder) if builder.find(s) is not None]
        sizes = {"recipes": len(recipes), "panels": len(panels), "groups": len(built)}
        draw()  # fills the status cache, as the first redraw after building does
        redraw = ctx.measure(draw)
        # The status cache is keyed on each group's pointer, version and counts: emptying it is what a change to
        # the groups does to the next draw.
        first = ctx.measure(draw, setup=operators._STATUS_CACHE.clear)

        # Twenty recipes: the recipes' groups copied under other names until there are twenty recipes' worth,
        # known to the add-on's spec table, built in the file, and a recipe section drawn per recipe.
        copies = -(-TWENTY // len(recipes))
        table = operators.group_specs()
        extra = {}
        for i in range(1, copies):
            for spec in _all_specs(specs, builder):
                clone = dataclasses.replace(spec, name=f"{spec.name} (copy {i})")
                extra[clone.name] = clone
        table.update(extra)
        for spec in extra.values():
            builder.build(spec)
        many = ([panels[0]] + (panels[1:] * copies)[:TWENTY], [owners[0]] + (owners[1:] * copies)[:TWENTY])

        def draw_twenty():
            for cls, owner in zip(*many):
                cls.draw(owner, context)

        draw_twenty()
        twenty = ctx.measure(draw_twenty)
        twenty_sizes = {"recipes": TWENTY, "panels": len(many[0]), "groups": len(built) + len(extra)}
        for name in extra:
            del table[name]
    finally:
        addon_utils.disable(module, default_set=True)
    return [
        timing("panel draw", redraw, "panel draw, no URP groups", empty, **sizes),
        timing("panel draw, first", first, "panel draw, no URP groups", empty, **sizes),
        timing("panel draw, 20 recipes", twenty, "panel draw, no URP groups", empty, **twenty_sizes),
    ]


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

    registry, kit = ctx.source("addon.registry"), ctx.source("addon.kit")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    kit.build_demo(registry.get("ssao"), scene, registry.get("ssao").resolve())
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


@group("post")
def bench_post(ctx: Context) -> list[Figure]:
    """Each post-processing recipe's compositor group on a 1920 x 1080 frame, and the LUT against colour-science."""
    import warnings

    import bpy
    import numpy as np
    import OpenImageIO as oiio

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import colour

    builder, post, lut = ctx.source("node_groups.builder"), ctx.source("node_groups.post"), ctx.source("addon.color.lut")
    lut_recipe = ctx.source("addon.recipes.lut")
    folder = pathlib.Path(tempfile.mkdtemp(prefix="urp_bench_post_"))  # removed at the end
    paths = _passes_frame(ctx, folder)
    sizes = {"width": POST_SIZE[0], "height": POST_SIZE[1]}
    cases = {
        "ssao": (post.ambient_occlusion, dict(post.AO_PASSES), {}),
        "outline_sobel": (post.sobel_outline, {"Normal": "Normal"}, {}),
        "lut_grading": (post.color_lookup, {}, {"Contribution": 1.0}),
        "stencil_xray": (post.stencil, {"Without See-Through": "Combined", "Mask": "Ambient Occlusion"}, {}),
    }
    figures = []
    plain, _ = _compositor_scene(paths, {}, None)
    _composite(plain)
    anchor = ctx.measure(lambda: _composite(plain))
    for recipe_id, (factory, feeds, values) in cases.items():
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


# Separate objects take minutes beyond this many blades (about 70 µs to create and 175 µs to evaluate each
# here): above it the grass group measures the instances alone, against the target.
GRASS_OBJECTS_MAX = 250_000
GRASS_EVAL_TARGET_S = 1.0  # the target for 1,000,000 instanced blades


def _rss_mb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


@group("grass")
def bench_grass(ctx: Context) -> list[Figure]:
    """The chapter's lesson: the same blades as (a) objects with their own mesh, (b) linked duplicates sharing one
    mesh, (c) geometry-node instances. Create, evaluate, memory and a small Cycles render, against (c)."""
    import math

    import bpy
    import numpy as np

    grass = ctx.source("addon.recipes.grass")
    registry, kit = ctx.source("addon.registry"), ctx.source("addon.kit")
    side = max(1, round(math.sqrt(ctx.blades)))
    blades = side * side
    size = 40.0
    sizes = {"blades": blades}

    def fresh():
        bpy.ops.wm.read_factory_settings(use_empty=True)
        scene = bpy.context.scene
        scene.render.engine = "CYCLES"
        scene.cycles.samples = 1
        scene.cycles.use_denoising = False
        scene.render.resolution_x = scene.render.resolution_y = 64
        cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
        cam.location = (0, -25, 8)
        cam.rotation_euler = (math.radians(72), 0, 0)
        scene.collection.objects.link(cam)
        scene.camera = cam
        scene.render.filepath = os.path.join(tempfile.gettempdir(), "urp_bench_grass.png")
        return scene

    def render(scene):
        start = time.perf_counter()
        bpy.ops.render.render(write_still=False, scene=scene.name)
        return time.perf_counter() - start

    def layout():
        rng = np.random.default_rng(0)
        cell = size / side
        i, j = np.meshgrid(np.arange(side), np.arange(side))
        xy = (np.stack([i.ravel(), j.ravel()], 1) + 0.5 + rng.uniform(-0.5, 0.5, (blades, 2))) * cell - size / 2
        return xy, rng.uniform(0, 2 * math.pi, blades)

    def as_objects(shared):
        scene = fresh()
        blade = grass.blade_object()
        xy, yaw = layout()
        rss = _rss_mb()
        start = time.perf_counter()
        coll = bpy.data.collections.new("Blades")
        for k in range(blades):
            ob = bpy.data.objects.new("Blade", blade.data if shared else blade.data.copy())
            ob.location = (xy[k, 0], xy[k, 1], 0.0)
            ob.rotation_euler = (0.0, 0.0, yaw[k])
            coll.objects.link(ob)
        scene.collection.children.link(coll)
        create = time.perf_counter() - start
        start = time.perf_counter()
        bpy.context.view_layer.update()
        evaluate = time.perf_counter() - start
        return create, evaluate, _rss_mb() - rss, render(scene)

    def as_instances():
        scene = fresh()
        builder = ctx.source("node_groups.builder")
        builder.build_all(registry.get("grass_instancing").groups())  # as the blade exists for (a) and (b)
        grass.blade_object()
        rss = _rss_mb()
        start = time.perf_counter()
        mesh = bpy.data.meshes.new("Ground")
        h = size / 2
        mesh.from_pydata([(-h, -h, 0), (h, -h, 0), (h, h, 0), (-h, h, 0)], [], [(0, 1, 2, 3)])
        ground = bpy.data.objects.new("Ground", mesh)
        scene.collection.objects.link(ground)
        recipe = registry.get("grass_instancing")
        kit.apply_recipe(recipe, scene, [ground], recipe.resolve({"density": side, "field_size": size}))
        create = time.perf_counter() - start
        start = time.perf_counter()
        bpy.context.view_layer.update()
        evaluate = time.perf_counter() - start
        return create, evaluate, _rss_mb() - rss, render(scene)

    def reevaluate():
        ob = bpy.data.objects["Ground"]
        ob.update_tag()
        bpy.context.view_layer.update()

    if ctx.grass_variant:  # a child process measuring one way alone (its memory is then its own)
        result = as_instances() if ctx.grass_variant == "instances" else as_objects(ctx.grass_variant == "linked")
        again = ctx.measure(reevaluate) if ctx.grass_variant == "instances" else 0.0
        print(json.dumps({"variant": ctx.grass_variant, "result": [*result, again]}), file=sys.stderr)
        return []

    def variant(name):
        """Run one way in a fresh process: memory (RSS growth) is only comparable between fresh processes."""
        run = subprocess.run([sys.executable, __file__, "--only", "grass", "--repeat", str(ctx.repeat),
                              "--blades", str(blades), "--grass-variant", name], capture_output=True, text=True)
        for line in run.stderr.splitlines()[::-1]:
            if line.startswith('{"variant"'):
                return json.loads(line)["result"]
        raise RuntimeError(f"grass bench ({name}) failed:\n{run.stderr[-2000:]}")

    *inst, again = variant("instances")
    figures = []
    if blades <= GRASS_OBJECTS_MAX:
        for label, name in (("objects", "objects"), ("linked duplicates", "linked")):
            create, evaluate, memory, rendered, _ = variant(name)
            figures += [
                timing(f"{label}, create", create, "instances, create", inst[0], **sizes),
                timing(f"{label}, evaluate", evaluate, "instances, evaluate", inst[1], **sizes),
                Figure(f"{label}, memory", memory, "instances, memory", inst[2], "MB", sizes),
                timing(f"{label}, Cycles 64²", rendered, "instances, Cycles 64²", inst[3], **sizes),
            ]
    figures.append(timing("instances, re-evaluate", again, f"target {GRASS_EVAL_TARGET_S:g} s",
                          GRASS_EVAL_TARGET_S, **sizes))
    figures.append(Figure("instances, memory", inst[2], "64 bytes per blade (its 4 x 4 transform)",
                          blades * 64 / 2**20, "MB", sizes))
    return figures


@group("terrain")
def bench_terrain(ctx: Context) -> list[Figure]:
    """The Perlin terrain's regeneration after a parameter change (the e-book's Update()), 256 x 256 samples."""
    import bpy
    import numpy as np

    registry, kit, builder = ctx.source("addon.registry"), ctx.source("addon.kit"), ctx.source("node_groups.builder")
    compat = _compat()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    ob = bpy.data.objects.new("Terrain", bpy.data.meshes.new("Terrain"))
    scene.collection.objects.link(ob)
    recipe = registry.get("terrain_heightmap")
    kit.apply_recipe(recipe, scene, [ob], recipe.resolve())
    bpy.context.view_layer.update()
    mod = ob.modifiers[0]
    ids = builder.socket_identifiers(mod.node_group)
    res = compat.modifier_input(mod, ids["Resolution"])
    scales = iter(np.linspace(5.0, 60.0, 10_000))

    def regenerate():
        compat.set_modifier_input(mod, ids["Scale"], float(next(scales)))  # a new value each time, as dragging the slider does
        ob.update_tag()  # what the UI does when a modifier input changes
        bpy.context.view_layer.update()

    took = ctx.measure(regenerate)

    def numpy_heights():  # the e-book's loop, vectorised: the same 256² samples of a noise-free surface
        x = np.arange(res) / res * 20.0
        return np.sin(x)[:, None] * np.cos(x)[None, :]

    anchor = ctx.measure(numpy_heights)
    return [timing("terrain, regenerate", took, "target 50 ms", 0.050, samples=res * res),
            timing("terrain vs numpy", took, "numpy sin·cos of the same grid", anchor, samples=res * res)]


@group("probe_volume")
def bench_probe_volume(ctx: Context) -> list[Figure]:
    """The probe volume demo: building and baking it (both scenarios, the 3 m global and the 1 m local
    volume), and the GI error of EEVEE against a Cycles render of the same view (160 x 90): unbaked, baked
    (the global volume alone), baked with the leak fix (the local volume), and the e-book's light probes
    (8 probes at the room's corners) against the APV volumes."""
    import time

    import bpy
    import numpy as np

    registry, kit = ctx.source("addon.registry"), ctx.source("addon.kit")
    module = ctx.source("addon.recipes.probe_volume")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    recipe = registry.get("probe_volume")
    start = time.perf_counter()
    kit.build_demo(recipe, scene, recipe.resolve())  # builds the room and bakes every scenario
    build_and_bake = time.perf_counter() - start
    scene.render.resolution_x, scene.render.resolution_y = 160, 90
    folder = pathlib.Path(tempfile.mkdtemp(prefix="urp_bench_probes_"))  # removed at the end

    def render(engine, samples, name):
        scene.render.engine = engine
        scene.cycles.samples, scene.eevee.taa_render_samples = samples, samples
        scene.render.image_settings.file_format = "OPEN_EXR"
        scene.render.filepath = str(folder / f"{name}.exr")
        bpy.ops.render.render(write_still=True)
        image = bpy.data.images.load(scene.render.filepath)
        pixels = np.array(image.pixels[:], dtype=np.float32).reshape(image.size[1], image.size[0], 4)[..., :3]
        bpy.data.images.remove(image)
        return pixels

    start = time.perf_counter()
    reference = render("CYCLES", 64, "cycles")
    cycles_time = time.perf_counter() - start
    fixed = render(_compat().EEVEE, 16, "fixed")
    local = module.volumes(scene, "LOCAL")
    for ob in local:
        ob.hide_render = True
    leaking = render(_compat().EEVEE, 16, "leaking")
    for ob in module.volumes(scene):
        ob.hide_render = True
    unbaked = render(_compat().EEVEE, 16, "unbaked")
    errors = {name: float(np.abs(image - reference).mean()) for name, image in
              (("unbaked", unbaked), ("baked", leaking), ("baked with the leak fix", fixed))}
    # The e-book's "light probes vs APV": a few probes placed by hand (one at each corner of the room, a
    # 2 x 2 x 2 volume) against the fitted volumes.
    for ob in module.volumes(scene):
        ob.hide_render = True
    sparse = module.light_probes(scene, [ob for ob in scene.objects if ob.type == "MESH" and not ob.animation_data],
                                 recipe.param("samples").default)
    errors["light probes"] = float(np.abs(render(_compat().EEVEE, 16, "sparse") - reference).mean())
    bpy.data.objects.remove(sparse)
    module.set_scenario(scene, "DAY")
    shutil.rmtree(folder, ignore_errors=True)
    probes = sum(ob.data.resolution_x * ob.data.resolution_y * ob.data.resolution_z for ob in module.volumes(scene))
    return [timing("probe_volume, build and bake", build_and_bake, "Cycles reference render", cycles_time,
                   probes=probes),
            Figure("probe_volume, GI error baked", errors["baked"], "unbaked", errors["unbaked"],
                   "mean |EEVEE - Cycles|"),
            Figure("probe_volume, GI error with the leak fix", errors["baked with the leak fix"], "baked",
                   errors["baked"], "mean |EEVEE - Cycles|"),
            Figure("probe_volume, GI error APV vs light probes", errors["baked with the leak fix"],
                   "8 hand-placed probes", errors["light probes"], "mean |EEVEE - Cycles|")]


PARTICLE_COUNT = 1_000_000


@group("particles")
def bench_particles(ctx: Context) -> list[Figure]:
    """ParticleFun at 1,000,000 particles: ms per step in numpy and compiled (numba, warm), against the memory
    floor: the 7 float32 arrays read and written once (56 MB) at the bandwidth of a numpy copy measured here."""
    import numpy as np

    particles, compiled = ctx.source("addon.sim.particles"), ctx.source("addon.sim.compiled")
    state = particles.initial(PARTICLE_COUNT, seed=1)
    moved = 7 * 4 * PARTICLE_COUNT * 2  # bytes read and written per step
    src, dst = np.ones(moved // 8, np.float32), np.empty(moved // 8, np.float32)  # a copy moving as many bytes
    floor = ctx.measure(lambda: np.copyto(dst, src))
    targets = iter([(np.cos(i / 30), np.sin(i / 30)) for i in range(100_000)])
    figures = [timing("particles, numpy step", ctx.measure(lambda: particles.step_numpy(state, next(targets), 1 / 60)),
                      "memory floor (56 MB moved)", floor, particles=PARTICLE_COUNT)]
    if compiled.available():
        compiled.step_particles(state, (0.0, 0.0), 1 / 60)  # compile (or load the cache) first
        figures.append(timing("particles, compiled step",
                              ctx.measure(lambda: compiled.step_particles(state, next(targets), 1 / 60)),
                              "memory floor (56 MB moved)", floor, particles=PARTICLE_COUNT))
        figures.append(timing("particles, full frame (step + attribute API)", _attribute_frame(ctx, state, targets),
                              "target 15 ms", 0.015, particles=PARTICLE_COUNT))
    figures += _bake_figures(ctx, "particles", {"count": PARTICLE_COUNT}, point_bytes=16)  # position, life
    return figures


def _attribute_frame(ctx, state, targets) -> float:
    """Seconds for a step plus writing positions and lives into a point cloud through the attribute API."""
    import bpy
    import numpy as np

    compiled = ctx.source("addon.sim.compiled")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    mesh = bpy.data.meshes.new("Points")
    mesh.vertices.add(state.count)
    ob = bpy.data.objects.new("Points", mesh)
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    ob.select_set(True)
    bpy.ops.object.convert(target="POINTCLOUD")  # Python cannot resize a point cloud: convert a mesh
    cloud = bpy.context.view_layer.objects.active.data
    position, life = cloud.attributes["position"], cloud.attributes.new("life", "FLOAT", "POINT")
    xyz = np.empty((state.count, 3), np.float32)

    def frame():
        compiled.step_particles(state, next(targets), 1 / 60)
        xyz[:, 0], xyz[:, 1], xyz[:, 2] = state.x, state.y, state.z
        position.data.foreach_set("vector", xyz.ravel())
        life.data.foreach_set("value", state.life)

    return ctx.measure(frame)


BAKE_FRAMES = 100


def _bake_figures(ctx, recipe_id: str, values: dict, point_bytes: int) -> list[Figure]:
    """The recipe's bake of BAKE_FRAMES frames into the .blend: seconds (against numpy writing as many bytes),
    saved-file megabytes (against the baked arrays' own bytes, ``point_bytes`` per point and frame), Blender's
    memory growth while the simulation runs (peak RSS beyond its start; against one frame in the file), and the
    simulation process's peak memory over BAKE_FRAMES frames against its peak over 2 (flat: it holds no more
    frames however long the bake)."""
    import bpy

    registry, kit = ctx.source("addon.registry"), ctx.source("addon.kit")
    recipe = registry.get(recipe_id)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    params = recipe.resolve({**values, "frame_end": BAKE_FRAMES})
    kit.apply_recipe(recipe, scene, [], params)
    short = []  # the last progress line of a 2-frame bake (also the warm-up: numba's cache, the page cache)
    kit.run_bake(recipe, scene, recipe.resolve({**params, "frame_end": 2}), report=short.append)
    base, peak, lines = _rss_mb(), [0.0], []

    def report(line):
        peak[0] = max(peak[0], _rss_mb())
        lines.append(line)

    start = time.perf_counter()
    kit.run_bake(recipe, scene, params, report=report)
    took = time.perf_counter() - start
    folder = tempfile.mkdtemp(prefix="urp_bench_bake_")
    blend = os.path.join(folder, "bake.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    size = os.path.getsize(blend) / 1e6
    shutil.rmtree(folder, ignore_errors=True)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    per_frame = size / BAKE_FRAMES
    sizes = {"frames": BAKE_FRAMES, **values}
    # The anchor of the bake time: writing as many bytes to a file with numpy, frame by frame.
    import numpy as np

    chunk = np.ones(max(int(per_frame * 1e6) // 4, 1), np.float32)
    start = time.perf_counter()
    with tempfile.TemporaryFile() as out:
        for _ in range(BAKE_FRAMES):
            chunk.tofile(out)
        out.flush()
    written = time.perf_counter() - start
    return [
        timing(f"{recipe_id}, bake {BAKE_FRAMES} frames", took, "numpy writing the same bytes", written, **sizes),
        Figure(f"{recipe_id}, .blend size, {BAKE_FRAMES} frames", size, "the baked arrays' bytes",
               values["count"] * point_bytes * BAKE_FRAMES / 1e6, "MB", sizes),
        Figure(f"{recipe_id}, Blender's memory while baking", max(peak[0] - base, 0.0), "one frame in the file",
               per_frame, "MB", sizes),
        *([Figure(f"{recipe_id}, simulation process peak, {BAKE_FRAMES} frames", _peak(lines[-1]),
                  "its peak over 2 frames", _peak(short[-1]), "MB", sizes)] if _peak(lines[-1]) else []),
    ]


def _peak(line: str) -> float | None:
    """The simulation process's peak memory from its progress line ("..., 123 MB peak"), if it gave one."""
    import re

    found = re.search(r"([\d.]+) MB peak", line)
    return float(found.group(1)) if found else None


FLOCK_COUNTS = (1000, 5000, 20_000, 100_000)
FLOCK_FORMING = 300  # steps before measuring: neighbour counts rise and fall as the flock forms
FLOCK_FORMING_SECONDS = 30.0  # ... or this long, whichever comes first (100,000 boids)


def _legacy_boids(count: int, frames: int = 20) -> float:
    """Seconds per frame_set of Blender's own particle boids, ``count`` of them, after a few frames."""
    import bpy

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    mesh = bpy.data.meshes.new("Emitter")
    mesh.from_pydata([(-10, -10, 0), (10, -10, 0), (10, 10, 0), (-10, 10, 0)], [], [(0, 1, 2, 3)])
    emitter = bpy.data.objects.new("Emitter", mesh)
    scene.collection.objects.link(emitter)
    settings = emitter.modifiers.new("Boids", "PARTICLE_SYSTEM").particle_system.settings
    settings.count, settings.physics_type = count, "BOIDS"
    settings.frame_start = settings.frame_end = 1
    settings.lifetime = 100_000
    scene.frame_end = frames + 10
    for frame in range(1, 6):
        scene.frame_set(frame)
    start = time.perf_counter()
    for frame in range(6, 6 + frames):
        scene.frame_set(frame)
    return (time.perf_counter() - start) / frames


@group("flocking")
def bench_flocking(ctx: Context) -> list[Figure]:
    """Flocking ms per step after the flock has formed, compiled (the grid) and the numpy fallback (the same
    grid in numpy), against Blender's legacy particle boids (ms per frame_set, the same count) and the O(N²)
    reference (one step; not at 100,000)."""
    flocking, compiled = ctx.source("addon.sim.flocking"), ctx.source("addon.sim.compiled")
    if not compiled.available():
        return []
    figures = []
    for count in FLOCK_COUNTS:
        flock = flocking.initial(count, seed=1)
        compiled.step_flock(flock, 1 / 60)  # compile (or load the cache) first
        start, formed = time.perf_counter(), 0
        while formed < FLOCK_FORMING and time.perf_counter() - start < FLOCK_FORMING_SECONDS:
            compiled.step_flock(flock, 1 / 60)
            formed += 1
        took = ctx.measure(lambda: compiled.step_flock(flock, 1 / 60))
        sizes = {"boids": count, "formed steps": formed,
                 "neighbours": round(float(compiled.flock_sums(flock)[-1].mean()) - 1, 1)}
        if count <= 20_000:
            legacy = _legacy_boids(count)
            figures.append(timing(f"flocking {count}, grid", took, "legacy particle boids", legacy, **sizes))
            fallback = flock.copy()
            numpy_took = ctx.measure(lambda: flocking.step_numpy(fallback, 1 / 60))
            figures.append(timing(f"flocking {count}, numpy grid", numpy_took, "legacy particle boids", legacy,
                                  **sizes))
            reference = flock.copy()
            start = time.perf_counter()
            flocking.step_reference(reference, 1 / 60)
            figures.append(timing(f"flocking {count}, grid", took, "brute force O(N²)", time.perf_counter() - start,
                                  **sizes))
        else:
            figures.append(timing(f"flocking {count}, grid", took, "target 100 ms", 0.100, **sizes))
    figures += _bake_figures(ctx, "flocking", {"count": 1000}, point_bytes=24)  # position, heading
    figures += _bake_figures(ctx, "flocking_skinned", {"count": 2000}, point_bytes=28)  # and frame
    return figures


RECIPE_RENDER = (160, 90)


@group("recipes")
def bench_recipes(ctx: Context) -> list[Figure]:
    """Every recipe: building its node groups in an empty file, building its demo, and a Cycles render of the
    demo at 160 x 90 with 4 samples, each against the same step for an empty demo (no recipe)."""
    import bpy

    registry, builder, kit = ctx.source("addon.registry"), ctx.source("node_groups.builder"), ctx.source("addon.kit")

    def empty():
        bpy.ops.wm.read_factory_settings(use_empty=True)
        return bpy.context.scene

    def render(scene):
        scene.render.engine = "CYCLES"
        scene.cycles.samples = 4
        scene.cycles.use_denoising = False
        scene.render.resolution_x, scene.render.resolution_y = RECIPE_RENDER
        scene.render.resolution_percentage = 100
        scene.render.filepath = os.path.join(tempfile.gettempdir(), "urp_bench_recipe.png")
        bpy.ops.render.render(write_still=False, scene=scene.name)

    def stage_only():  # the anchor: the toon demo stage with no recipe applied
        scene = empty()
        kit.demo_stage(scene)
        return scene

    stage_build = ctx.measure(stage_only)
    stage = stage_only()
    render(stage)
    stage_render = ctx.measure(lambda: render(stage))
    figures = []
    for recipe in registry.recipes():
        specs = recipe.groups()
        groups = ctx.measure(lambda: builder.build_all(specs), setup=empty)
        demo = ctx.measure(lambda: kit.build_demo(recipe, bpy.context.scene, recipe.resolve()), setup=empty)
        render(bpy.context.scene)  # first render: BVH, shaders and bakes warm
        rendered = ctx.measure(lambda: render(bpy.context.scene))
        sizes = {"groups": len(_all_specs(specs, builder)), "objects": len(bpy.context.scene.objects)}
        figures += [
            timing(f"{recipe.id}, groups", groups, "demo stage, build", stage_build, **sizes),
            timing(f"{recipe.id}, demo", demo, "demo stage, build", stage_build, **sizes),
            timing(f"{recipe.id}, Cycles {RECIPE_RENDER[0]}x{RECIPE_RENDER[1]}", rendered, "demo stage, render",
                   stage_render, **sizes),
        ]
    return figures


# ------------------------------------------------------------------------------------------------ output


def _ms(value: float) -> str:
    return f"{value:9.3f} ms"


def table_row(fig: Figure) -> str:
    ratio = "inf" if fig.ratio is None else f"{fig.ratio:8.3f}"
    value = _ms(fig.value) if fig.unit == "ms" else f"{fig.value:9.3g} {fig.unit:<2}"
    anchor = _ms(fig.anchor_value) if fig.unit == "ms" else f"{fig.anchor_value:9.3g} {fig.unit:<2}"
    sizes = ", ".join(f"{k} {v}" for k, v in fig.sizes.items())
    return f"{fig.name:<22} {value}   {fig.anchor:<28} {anchor}   ratio {ratio:>8}   ({sizes})"


def json_record(fig: Figure) -> str:
    record = asdict(fig)
    keys = ("group", "name", "value", "unit", "anchor", "anchor_value", "ratio", "sizes")
    return json.dumps({k: record[k] for k in keys})


def _claim_stdout():
    """Point fd 1 at stderr for the rest of the process (Blender and its add-ons print there, some from C, some
    buffered until exit) and return a text file on the original stdout, for the figures alone."""
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    return os.fdopen(saved, "w", buffering=1)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="URP Cookbook benchmarks")
    parser.add_argument("--repeat", type=int, default=5, help="runs per figure (the median is printed)")
    parser.add_argument("--list", action="store_true", help="print the group names, one a line, and stop")
    parser.add_argument("--only", nargs="+", metavar="GROUP", help="run just these groups")
    parser.add_argument("--json", action="store_true", help="print one JSON object per figure and line")
    parser.add_argument("--blades", type=int, default=62_500, help="grass blades for the grass group (62,500)")
    parser.add_argument("--grass-variant", choices=("objects", "linked", "instances"), help=argparse.SUPPRESS)
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)

    if args.list:
        for name in GROUPS:
            print(name)
        return 0
    if args.repeat < 1:
        print(f"bench.py: --repeat must be at least 1, not {args.repeat}", file=sys.stderr)
        return 2
    if args.only:
        unknown = [name for name in args.only if name not in GROUPS]
        if unknown:
            print(f"bench.py: unknown group{'s' if len(unknown) > 1 else ''} {', '.join(map(repr, unknown))}; choices: {', '.join(GROUPS)}",
                  file=sys.stderr)
            return 2
    selected = [name for name in GROUPS if not args.only or name in args.only]  # always in the defined order

    # Before bpy is imported: install into a throwaway user folder, never the user's own.
    os.environ.setdefault("BLENDER_USER_RESOURCES", tempfile.mkdtemp(prefix="urp_bench_user_"))
    out = _claim_stdout()
    if args.blades < 1:
        print(f"bench.py: --blades must be at least 1, not {args.blades}", file=sys.stderr)
        return 2
    ctx = Context(args.repeat, args.blades, args.grass_variant or "")
    for name in selected:
        print(f"bench: {name} ...", file=sys.stderr, flush=True)
        for fig in GROUPS[name](ctx):
            fig = replace(fig, group=name)
            out.write((json_record(fig) if args.json else table_row(fig)) + "\n")
            out.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
