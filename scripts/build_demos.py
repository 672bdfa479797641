#!/usr/bin/env python3
"""Build the demo gallery: every registered recipe's demo scene, saved to demo_blend/ and rendered into
renders/ in each engine it supports, plus a labelled contact sheet (renders/contact_sheet.png).

    python scripts/build_demos.py [--recipes toon_simple,outline_hull] [--resolution 640x360] [--samples N]
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import _package  # noqa: E402

LABEL_HEIGHT = 28


def parse(argv, registry):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--recipes", help="comma-separated recipe ids (default: all)")
    parser.add_argument("--resolution", default="640x360", help="WxH of each render")
    parser.add_argument("--samples", type=int, help="render samples (default: the demo scene's)")
    parser.add_argument("--renders", default=str(_package.ROOT / "renders"), help="folder for the images")
    parser.add_argument("--blends", default=str(_package.ROOT / "demo_blend"), help="folder for the .blend files")
    args = parser.parse_args(argv)
    known = {r.id: r for r in registry.recipes()}
    wanted = args.recipes.split(",") if args.recipes else list(known)
    unknown = [w for w in wanted if w not in known]
    if unknown:
        parser.error(f"unknown recipe {unknown[0]!r}; choices: {', '.join(known)}")
    args.recipes = [known[w] for w in wanted]
    try:
        args.resolution = tuple(int(v) for v in args.resolution.lower().split("x"))
        assert len(args.resolution) == 2 and min(args.resolution) > 0
    except (ValueError, AssertionError):
        parser.error(f"--resolution must be WxH, not {args.resolution!r}")
    return args


def contact_sheet(tiles, path):
    """Tiles (label, image path) in rows per recipe, one column per engine, each labelled under the image."""
    import OpenImageIO as oiio

    rows = {}
    for recipe, engine, image in tiles:
        rows.setdefault(recipe, []).append((engine, image))
    bufs = {image: oiio.ImageBuf(str(image)) for _, _, image in tiles}
    width = max(b.spec().width for b in bufs.values())
    height = max(b.spec().height for b in bufs.values()) + LABEL_HEIGHT
    columns = max(len(r) for r in rows.values())
    sheet = oiio.ImageBuf(oiio.ImageSpec(width * columns, height * len(rows), 3, oiio.UINT8))
    oiio.ImageBufAlgo.fill(sheet, (0.08, 0.08, 0.09))
    for row, (recipe, items) in enumerate(rows.items()):
        for col, (engine, image) in enumerate(items):
            x, y = col * width, row * height
            oiio.ImageBufAlgo.paste(sheet, x, y, 0, 0, bufs[image], nthreads=1)
            ok = oiio.ImageBufAlgo.render_text(sheet, x + 8, y + height - 8, f"{recipe.title} ({recipe.id}) - {engine}",
                                               18, "", (0.95, 0.95, 0.95))
            if not ok:  # a build of OpenImageIO without fonts still gets the pictures
                print(f"  (no label: {oiio.geterror()})")
    if not sheet.write(str(path)):
        raise RuntimeError(oiio.geterror())


def main(argv=None) -> int:
    pkg = _package.load()
    from importlib import import_module

    registry = import_module(f"{pkg.__name__}.addon").load()
    args = parse(sys.argv[1:] if argv is None else argv, registry)
    import bpy

    applying = import_module(f"{pkg.__name__}.addon.applying")
    compat = import_module(f"{pkg.__name__}.compat")

    renders, blends = pathlib.Path(args.renders), pathlib.Path(args.blends)
    renders.mkdir(parents=True, exist_ok=True)
    blends.mkdir(parents=True, exist_ok=True)
    tiles = []
    jobs = [(r, e) for r in args.recipes for e in r.engines]
    done = 0
    for recipe in args.recipes:
        bpy.ops.wm.read_factory_settings(use_empty=True)
        scene = bpy.context.scene
        applying.build_demo(recipe, scene, recipe.resolve())
        scene.render.resolution_x, scene.render.resolution_y = args.resolution
        blend = blends / f"{recipe.id}.blend"
        bpy.ops.wm.save_as_mainfile(filepath=str(blend))
        print(f"saved {blend}", flush=True)
        for engine in recipe.engines:
            done += 1
            scene.render.engine = compat.ENGINES[engine]
            if args.samples:
                scene.cycles.samples = args.samples
                scene.eevee.taa_render_samples = args.samples
            out = renders / f"{recipe.id}_{engine}.png"
            scene.render.image_settings.file_format = "PNG"
            scene.render.filepath = str(out)
            scene.render.use_file_extension = False
            start = time.perf_counter()
            print(f"[{done}/{len(jobs)}] rendering {recipe.id} with {engine}", flush=True)
            bpy.ops.render.render(write_still=True)
            if not out.is_file():
                print(f"build_demos.py: error: {recipe.id} ({engine}) wrote no image", file=sys.stderr)
                return 1
            print(f"        wrote {out} in {time.perf_counter() - start:.1f} s", flush=True)
            tiles.append((recipe, engine, out))
        views = recipe.hooks.views
        for label, engine, prepare in views(scene) if views else ():
            restore = prepare()
            scene.render.engine = compat.ENGINES[engine]
            out = renders / f"{recipe.id}_{bpy.path.clean_name(label).lower()}.png"
            scene.render.filepath = str(out)
            start = time.perf_counter()
            bpy.ops.render.render(write_still=True)
            restore()
            print(f"        wrote {out} ({label}) in {time.perf_counter() - start:.1f} s", flush=True)
            tiles.append((recipe, f"{engine}, {label}", out))
    sheet = renders / "contact_sheet.png"
    contact_sheet(tiles, sheet)
    print(f"wrote {sheet}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
