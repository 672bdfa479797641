#!/usr/bin/env python3
"""Render a recipe headless: its demo scene, or your own .blend with the recipe applied.

    python scripts/render.py --list [--json]
    python scripts/render.py --recipe toon_ramp --engine cycles --out renders/toon.png
    blender -b scene.blend --python-exit-code 1 --python scripts/render.py -- --recipe toon_simple --out x.png

Exit status: 0 done, 1 the run failed (bad scene, render error), 2 bad arguments.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import _package  # noqa: E402

FORMATS = {".png": "PNG", ".exr": "OPEN_EXR", ".jpg": "JPEG", ".jpeg": "JPEG", ".tif": "TIFF", ".tiff": "TIFF"}


class ArgumentError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse would print the whole usage first)
        raise ArgumentError(message)


def _script_args(argv):
    if "--" in argv:
        return argv[argv.index("--") + 1 :]
    # Plain Python with the bpy module: every argument is ours. Inside Blender without "--": none are.
    return argv[1:] if argv and argv[0].endswith(".py") else []


def _recipe_help(registry):
    lines = ["recipes:"]
    for r in registry.recipes():
        lines.append(f"  {r.id:<14} {r.title} ({', '.join(r.engines)})")
        for p in r.params:
            rng = f" [{p.min}..{p.max}]" if p.min is not None else ""
            lines.append(f"      {p.id}={p.default}{rng}  {p.description}")
    return "\n".join(lines)


def parse(argv, registry):
    parser = _Parser(
        prog="render.py",
        description="Render a URP Cookbook recipe headless.",
        epilog=_recipe_help(registry),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--list", action="store_true", help="list the recipes and their parameters")
    parser.add_argument("--json", action="store_true", help="with --list: print JSON")
    parser.add_argument("--recipe", help="recipe id")
    parser.add_argument("--engine", choices=sorted(registry.ENGINES), help="engine (default: the recipe's first)")
    parser.add_argument("--samples", type=int, help="render samples")
    parser.add_argument("--resolution", help="WxH in pixels")
    parser.add_argument("--frame", type=int, help="frame to render")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="set a recipe parameter")
    parser.add_argument("--blend", help="apply the recipe to this file's selected meshes (all if none selected)")
    parser.add_argument("--out", help="output image path (.png, .exr, .jpg, .tif)")
    args = parser.parse_args(argv)
    if args.list:
        return args
    if not args.recipe:
        raise ArgumentError("--recipe is required; choices: " + ", ".join(r.id for r in registry.recipes()))
    try:
        args.recipe = registry.get(args.recipe)
    except KeyError as exc:
        raise ArgumentError(exc.args[0]) from None
    if args.engine is None:
        args.engine = args.recipe.engines[0]
    elif args.engine not in args.recipe.engines:
        raise ArgumentError(f"recipe {args.recipe.id} does not support --engine {args.engine}; "
                            f"choices: {', '.join(args.recipe.engines)}")
    values = {}
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep:
            raise ArgumentError(f"--set needs KEY=VALUE, not {item!r}; keys: "
                                + ", ".join(p.id for p in args.recipe.params))
        values[key.strip()] = value
    try:
        args.params = args.recipe.resolve(values)
    except KeyError as exc:
        raise ArgumentError(exc.args[0]) from None
    except ValueError as exc:
        raise ArgumentError(str(exc)) from None
    if args.resolution is not None:
        try:
            w, h = (int(v) for v in args.resolution.lower().split("x"))
            if not (0 < w <= 16384 and 0 < h <= 16384):
                raise ValueError
        except ValueError:
            raise ArgumentError(f"--resolution must be WxH with sizes 1..16384, e.g. 320x180, not {args.resolution!r}")
        args.resolution = (w, h)
    if args.samples is not None and args.samples < 1:
        raise ArgumentError("--samples must be at least 1")
    if not args.out:
        raise ArgumentError("--out PATH is required; formats: " + ", ".join(FORMATS))
    args.out = pathlib.Path(args.out).resolve()
    if args.out.suffix.lower() not in FORMATS:
        raise ArgumentError(f"--out must end in one of {', '.join(FORMATS)}, not {args.out.name!r}")
    if args.blend and not pathlib.Path(args.blend).is_file():
        raise ArgumentError(f"--blend {args.blend!r} is not a file")
    return args


def step(n, total, text):
    print(f"[{n}/{total}] {text}", flush=True)


def run(args, registry):
    import bpy

    recipe = args.recipe
    opened = bpy.data.filepath  # "blender -b FILE --python render.py": the open file counts as --blend
    total = 4
    if args.blend:
        step(1, total, f"opening {args.blend}")
        bpy.ops.wm.open_mainfile(filepath=str(pathlib.Path(args.blend).resolve()))
    if args.blend or opened:
        scene = bpy.context.scene
        meshes = [ob for ob in bpy.context.view_layer.objects if ob.type == "MESH"]
        selected = [ob for ob in meshes if ob.select_get()]
        targets = selected or meshes
        if not args.blend:
            step(1, total, f"using the open file {opened}")
        step(2, total, f"applying {recipe.id} to {len(targets)} mesh(es)")
        print("       " + recipe.apply(scene, targets, args.params), flush=True)
    else:
        step(1, total, f"building the {recipe.id} demo scene")
        bpy.ops.wm.read_factory_settings(use_empty=True)
        scene = bpy.context.scene
        step(2, total, f"applying {recipe.id}")
        recipe.build_demo(scene, args.params)

    render = scene.render
    render.engine = registry.ENGINES[args.engine]
    if args.samples:
        if args.engine == "cycles":
            scene.cycles.samples = args.samples
        else:
            scene.eevee.taa_render_samples = args.samples
    if args.resolution:
        render.resolution_x, render.resolution_y = args.resolution
        render.resolution_percentage = 100
    if args.frame is not None:
        scene.frame_set(args.frame)
    render.image_settings.media_type = "IMAGE"
    render.image_settings.file_format = FORMATS[args.out.suffix.lower()]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    render.filepath = str(args.out)
    render.use_file_extension = False
    step(3, total, f"rendering with {args.engine} at {render.resolution_x}x{render.resolution_y}")
    start = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    if not args.out.is_file():
        raise RuntimeError(f"the render wrote no file at {args.out}")
    step(4, total, f"wrote {args.out} in {time.perf_counter() - start:.1f} s")


def main(argv=None) -> int:
    pkg = _package.load()
    from importlib import import_module

    registry = import_module(f"{pkg.__name__}.addon.registry")
    argv = sys.argv if argv is None else argv
    try:
        args = parse(_script_args(argv), registry)
    except ArgumentError as exc:
        print(f"render.py: error: {exc}", file=sys.stderr, flush=True)
        return 2
    if args.list:
        described = [r.describe() for r in registry.recipes()]
        if args.json:
            print(json.dumps(described, indent=2))
        else:
            print(_recipe_help(registry))
        return 0
    try:
        run(args, registry)
    except registry.RecipeError as exc:
        print(f"render.py: error: {exc}", file=sys.stderr, flush=True)
        return 1
    except Exception as exc:  # a render farm needs a status, not a hang or a 0
        print(f"render.py: error: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
