#!/usr/bin/env python3
"""Render a recipe headless: its demo scene, or your own .blend with the recipe applied.

    python scripts/render.py --list [--json]
    python scripts/render.py --recipe toon_ramp --engine cycles --out renders/toon.png
    blender -b scene.blend --python-exit-code 1 --python scripts/render.py -- --recipe toon_simple --out x.png

Object recipes change the meshes --objects names, else the file's selected meshes (all meshes if none is
selected); scene recipes change the file's scene (the decal goes on those meshes, where the camera sees them). A
recipe with a bake runs it after applying, one progress line per step; for a baked simulation, --frame N bakes at
least up to frame N first. A simulation applied to a file in Mode: Live (the default) is not baked: Live's jump runs
it from its start state to the frame rendered, writing nothing (docs/cli.md). A result the render cannot show (a
decal on no visible surface) is said in the last line.

Exit status: 0 done; 1 the run failed after it started (the file lacks what the recipe needs, such as a sun; a
render error); 2 anything wrong with what was given (arguments, --blend, --out, --objects, a parameter's value the
file cannot take, a value the run would not use, an option given twice or one that does nothing here, a bake over
the limit), one line naming it; 130 stopped by Ctrl-C, 143 by SIGTERM (a bake's staging removed). Every argument is
checked before any work, including values Blender would silently clamp; --out is never --blend or the open file.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import _package  # noqa: E402
from _cli import (FRAMES, SAMPLES, ArgumentError, Parser, check_blend, check_objects, given,  # noqa: E402
                  last_line, number, pick_objects, run_main, script_args, set_values, size, unused)

FORMATS = {".png": "PNG", ".exr": "OPEN_EXR", ".jpg": "JPEG", ".jpeg": "JPEG", ".tif": "TIFF", ".tiff": "TIFF"}


def _recipe_help(registry):
    lines = ["recipes:"]
    for r in registry.recipes():
        lines.append(f"  {r.id:<14} {r.title} ({', '.join(r.engines)}; acts on the {r.target.lower()})")
        for p in r.params:
            rng = f" [{p.min}..{p.max}]" if p.min is not None else ""
            if p.type == "ENUM":
                rng = f" [{'|'.join(c[0] for c in p.choices)}]"
            elif p.type in ("PATH", "OBJECT", "COLLECTION", "STRING"):
                rng = f" ({p.type.lower()})"
            default = ",".join(f"{v:.4g}" for v in p.default) if p.type in ("COLOR", "VECTOR") else p.default
            lines.append(f"      {p.id}={default}{rng}  {p.description}")
    return "\n".join(lines)


def _bake_arguments(args, demo: bool):
    """--bake-limit (this run's Bake Limit), and the bake's frames and size from its parameters (a demo's: what it
    bakes with), checked before any work: before a demo is built. The bake checks its size again when it starts
    (addon/sim/budget.py), with the bake format of this Blender."""
    from importlib import import_module

    hooks = args.recipe.hooks
    if hooks.bake is None:
        unused(args, ["--bake-limit"], f"does nothing for {args.recipe.id}, which bakes nothing")
        return
    pkg = _package.load().__name__
    budget = import_module(f"{pkg}.addon.sim.budget")
    preferences = import_module(f"{pkg}.addon.preferences")
    params = hooks.demo_values(args.params) if demo and hooks.demo_values is not None else args.params
    try:
        preferences.set_bake_limit(args.bake_limit)
        if args.live:  # no bake: Live's jump to --frame, bounded as Live bounds it (the scene's frame: once open)
            if args.frame is not None:
                _live(pkg).check_frame(args.recipe, params, args.frame)
            return
        if {"frame_start", "frame_end"} <= set(params):
            budget.check_frames(params["frame_start"], params["frame_end"])
        if hooks.estimate is not None:
            budget.check(hooks.estimate(params), *preferences.bake_limit(), first=params["frame_start"])
    except ValueError as exc:  # BakeTooLarge too
        raise ArgumentError(str(exc)) from None


def parse(argv, registry, opened=""):
    args = _parser(registry).parse_args(argv)
    if args.list:
        unused(args, [name for name in given(args) if name not in ("--list", "--json")],
               "does nothing with --list (it lists the recipes and renders nothing)")
        return args
    unused(args, ["--json"], "is for --list (it prints the list as JSON)")
    _recipe_and_engine(args, registry)
    values = set_values(args.set, args.recipe)
    blend = _file(args, values, opened)
    # PATH parameters written Blender's way (//lut.cube), and --out, are relative to the .blend the recipe acts on.
    base_dir = str(pathlib.Path(blend).resolve().parent) if blend else None
    args.params = _params(args.recipe, values, base_dir)
    _render_settings(args)
    _frame_in_bake(args, values, base_dir)
    # Mode: Live applied to a file renders the frame by Live's jump, with no bake (docs/cli.md); a demo bakes itself.
    args.live = bool(blend) and args.recipe.hooks.bake is not None and args.params.get("mode") == "LIVE"
    _bake_arguments(args, demo=not blend)
    args.out = _out(args.out, args.blend, opened, base_dir)
    return args


def _parser(registry):
    parser = Parser(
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
    parser.add_argument("--bake-limit", type=float, metavar="GB",
                        help="refuse a bake that would write more than this (default: the Bake Limit preference)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="set a recipe parameter")
    parser.add_argument("--blend", help="apply the recipe to this file's selected meshes (all if none selected)")
    parser.add_argument("--objects", metavar="NAME[,NAME...]",
                        help="the meshes of the file an object recipe acts on (the decal: goes on), instead of the "
                        "selection")
    parser.add_argument("--out", help="output image path (.png, .exr, .jpg, .tif)")
    return parser


def _recipe_and_engine(args, registry) -> None:
    """--recipe as the recipe, --engine one it supports (default: its first)."""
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


def _file(args, values, opened) -> str:
    """The .blend the recipe acts on (--blend, else the open file; "" for the demo scene), --blend and --objects
    checked against it, and no --set value that the demo would not use."""
    if args.blend:
        check_blend(args.blend)
    blend = args.blend or opened
    args.objects = check_objects(args.objects, args.recipe, blend)
    if not blend:  # the demo scene sets some parameters itself: a value given for them would not be used
        fixed = [key for key in values if key in args.recipe.hooks.demo_fixed]
        if fixed:
            raise ArgumentError(f"the {args.recipe.id} demo sets {', '.join(fixed)} itself, so --set "
                                f"{fixed[0]}=... would not be used: give --blend FILE to apply it to your scene")
    return blend


def _params(recipe, values, base_dir) -> dict:
    try:
        return recipe.resolve(values, base_dir)
    except KeyError as exc:
        raise ArgumentError(exc.args[0]) from None
    except ValueError as exc:
        raise ArgumentError(str(exc)) from None


def _render_settings(args) -> None:
    """--resolution (as (w, h)), --samples and --frame within what Blender accepts for the engine (it would clamp
    others silently: _cli's limits)."""
    if args.resolution is not None:
        args.resolution = size(args.resolution, "--resolution")
    if args.samples is not None:
        number(args.samples, "--samples", *SAMPLES[args.engine], f" for {args.engine}")
    if args.frame is not None:
        number(args.frame, "--frame", *FRAMES)


def _frame_in_bake(args, values, base_dir) -> None:
    """A simulation rendered at --frame: bake at least up to the frame rendered (Live: the frames applied so)."""
    if args.frame is None or not any(p.id == "frame_end" for p in args.recipe.params):
        return
    if args.frame < args.params["frame_start"]:
        raise ArgumentError(f"--frame {args.frame} is before the bake's first frame "
                            f"(frame_start {args.params['frame_start']})")
    end = max(args.frame, args.params["frame_end"]) if "frame_end" in values else args.frame
    args.params = args.recipe.resolve({**values, "frame_end": end}, base_dir)


def _out(out, blend, opened, base_dir) -> pathlib.Path:
    """--out checked for writing; ``//`` is relative to the folder of the .blend the recipe acts on (``base_dir``),
    as in Blender."""
    if not out:
        raise ArgumentError("--out PATH is required; formats: " + ", ".join(FORMATS))
    paths = _paths()
    try:  # the one rule for files written: the folder, the format, and never the file read (--blend, the open one)
        return pathlib.Path(paths.output_file(out, "--out", extensions=tuple(FORMATS), base_dir=base_dir,
                                              protect=[(blend, "the --blend file"), (opened, paths.OPEN_BLEND)]))
    except paths.PathError as exc:
        raise ArgumentError(str(exc)) from None


def step(n, total, text):
    print(f"[{n}/{total}] {text}", flush=True)


def run(args, registry):
    import bpy

    applying = _applying(registry)
    opened = bpy.data.filepath  # "blender -b FILE --python render.py": the open file counts as --blend
    # A demo bakes itself; a recipe applied to a file is baked after applying, or in Mode: Live run to the frame.
    bake = args.recipe.hooks.bake if (args.blend or opened) else None
    total = 5 if bake else 4
    try:
        if args.blend or opened:
            _open(args.blend, total)
            _outputs().require_recipe(args.recipe, args.params, outputs=[(str(args.out), "--out")])
            scene, unseen = _apply_to_file(args, registry, applying, opened, total)
        else:
            _outputs().require_recipe(args.recipe, args.params, outputs=[(str(args.out), "--out")])
            scene, unseen = _build_demo(args, applying, total), None
        if bake and not args.live:
            step(3, total, f"baking {args.recipe.id}")
            applying.run_bake(args.recipe, scene, args.params,
                              report=lambda line: print("       " + line, flush=True))
        if (args.blend or opened) and _has_live(scene):  # also a file's other live systems, at the frame change
            _run_live(scene, args, total, 3 if args.live else None)
        _set_up_render(scene, args)
        _render(scene, args, total)
    finally:  # no simulation process outlives the run
        live = sys.modules.get(f"{_package.load().__name__}.addon.impl.compute_live")
        if live is not None:
            live.stop_all()
    if unseen:
        print(f"warning: {unseen}", flush=True)  # the last line: what the image does not show


def _has_live(scene) -> bool:
    """Whether the scene holds a system of the compute recipes (one may be live: it steps at the frame change)."""
    from importlib import import_module

    owners = import_module(f"{_package.load().__name__}.addon.impl.compute_live_tools").OWNERS
    return any(ob.get("urp_recipe") in owners for ob in scene.objects)


def _run_live(scene, args, total, n) -> None:
    """The file's live systems from their start state to the frame rendered (--frame, else the scene's), by Live's
    jump: every jump's bound checked first (exit 2 with the estimate), one progress line a step, nothing written
    (addon/impl/compute_live.py, ``run_to``). ``n``: this run's step number (None: a file's other systems)."""
    frame = scene.frame_current if args.frame is None else args.frame
    if n is not None:
        step(n, total, f"simulating {args.recipe.id} live to frame {frame} (Mode: Live: no bake, nothing written)")
    _live(_package.load().__name__).run_to(scene, frame, report=lambda line: print("       " + line, flush=True))


def _open(blend, total) -> None:
    """--blend opened (the open file is used as it is)."""
    import bpy

    if not blend:
        return
    step(1, total, f"opening {blend}")
    try:
        bpy.ops.wm.open_mainfile(filepath=str(pathlib.Path(blend).resolve()))
    except RuntimeError as exc:  # a damaged file that starts as a .blend: still the argument's fault
        raise ArgumentError(f"--blend {blend!r}: Blender cannot open it ({last_line(exc)})") from None


def _apply_to_file(args, registry, applying, opened, total):
    """The recipe applied to the file's meshes (--objects, else its selection) or its scene. Returns the scene and
    what the render will not show (None: all of it)."""
    import bpy

    recipe = args.recipe
    scene = bpy.context.scene
    view_layer = bpy.context.view_layer
    try:  # an OBJECT parameter can only be checked once the file is open: still an argument error
        applying.require_objects(recipe, args.params)
    except registry.RecipeError as exc:
        raise ArgumentError(str(exc)) from None
    if args.objects is not None:
        targets = pick_objects(args.objects, recipe, view_layer, applying, registry)
    else:
        targets = applying.file_targets(recipe, view_layer)
    if not args.blend:
        step(1, total, f"using the open file {opened}")
    names = ", ".join(ob.name for ob in targets[:6]) + (", ..." if len(targets) > 6 else "")
    step(2, total, f"applying {recipe.id} to the scene {scene.name!r}" if recipe.target == "SCENE"
         and not targets else f"applying {recipe.id} to {len(targets)} mesh(es): {names}")
    print("       " + applying.apply_recipe(recipe, scene, targets, args.params), flush=True)
    unseen = recipe.hooks.unseen(scene, targets, args.params) if recipe.hooks.unseen is not None else None
    return scene, unseen


def _build_demo(args, applying, total):
    """The recipe's demo scene, in a new empty file. Returns its scene."""
    import bpy

    step(1, total, f"building the {args.recipe.id} demo scene")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    step(2, total, f"applying {args.recipe.id}")
    applying.build_demo(args.recipe, scene, args.params)
    return scene


def _set_up_render(scene, args) -> None:
    """The engine, --samples, --resolution, --frame and the output file (its format from --out's suffix)."""
    render = scene.render
    render.engine = _compat().ENGINES[args.engine]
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
    _compat().set_file_format(render.image_settings, FORMATS[args.out.suffix.lower()])
    render.use_file_extension = False


def _render(scene, args, total) -> None:
    import bpy

    render = scene.render
    step(total - 1, total, f"rendering with {args.engine} at {render.resolution_x}x{render.resolution_y}")
    start = time.perf_counter()
    size = (render.resolution_x * render.resolution_percentage // 100,
            render.resolution_y * render.resolution_percentage // 100)

    def produce(temp):  # Blender writes the render beside --out; paths.write reads it back before it moves in
        render.filepath = temp
        bpy.ops.render.render(write_still=True)
        if not os.path.isfile(temp):
            raise RuntimeError(f"the render wrote no file at {args.out}")

    paths = _paths()
    paths.write(str(args.out), produce, lambda temp: _imagecheck().whole(temp, size))
    render.filepath = str(args.out)
    step(total, total, f"wrote {args.out} in {time.perf_counter() - start:.1f} s")


def _live(pkg):
    """The compute recipes' Live mode (addon/impl/compute_live.py: imported with their hooks)."""
    from importlib import import_module

    return import_module(f"{pkg}.addon.impl.compute_live")


def _compat():
    """The package's compat module (what differs between Blender versions)."""
    from importlib import import_module

    return import_module(f"{_package.load().__name__}.compat")


def _outputs():
    """The package's outputs module (no output of a run is one of its inputs)."""
    from importlib import import_module

    return import_module(f"{_package.load().__name__}.addon.outputs")


def _imagecheck():
    """The package's imagecheck module (whether an image file is whole; no bpy)."""
    from importlib import import_module

    return import_module(f"{_package.load().__name__}.addon.imagecheck")


def _applying(registry):
    from importlib import import_module

    return import_module(registry.__name__.rsplit(".", 1)[0] + ".applying")


def _paths():
    """The package's paths module (the one rule for files written; no bpy)."""
    from importlib import import_module

    return import_module(f"{_package.load().__name__}.addon.paths")


def main(argv=None) -> int:
    pkg = _package.load()
    from importlib import import_module

    registry = import_module(f"{pkg.__name__}.addon").load()  # the declarations only: no bpy yet
    budget, stop, staging = (import_module(f"{pkg.__name__}.addon.sim.{name}")
                             for name in ("budget", "stop", "staging"))
    # A farm's or timeout's SIGTERM, or Ctrl-C, stops a bake cleanly (its staging removed): exit 143 or 130. Put
    # back on return, for callers that run main in their own process.
    previous = stop.on_signals()
    try:
        return _main(sys.argv if argv is None else argv, registry, budget, staging)
    except stop.Terminated as exc:
        return _fail(f"stopped by {exc.name}: a bake's staging is removed, the previous bake kept, nothing written",
                     exc.exit_code)
    finally:
        stop.restore(previous)


def _main(argv, registry, budget, staging) -> int:
    arguments = script_args(argv)
    try:
        if "--list" in arguments:  # no Blender needed: nothing but the listing reaches stdout (5.3 may log there)
            opened = ""
        else:
            import bpy

            opened = bpy.data.filepath
        args = parse(arguments, registry, opened=opened)
    except ArgumentError as exc:
        return _fail(exc, 2)
    if args.list:
        described = [r.describe() for r in registry.recipes()]
        if args.json:
            print(json.dumps(described, indent=2))
        else:
            print(_recipe_help(registry))
        return 0
    try:
        with staging.scratch():  # the file is not saved: its own bakes on disk are read, never replaced
            run(args, registry)
    except budget.BakeTooLarge as exc:  # refused by the bake's estimate before it started
        return _fail(exc, 2)
    except (ArgumentError, registry.ParamError) as exc:  # ParamError: a value the file cannot take (before changes)
        return _fail(exc, 2)
    except registry.RecipeError as exc:
        return _fail(exc, 1)
    except OSError as exc:  # a file that could not be written: the one there is kept
        return _fail(_paths().os_error(exc), 1)
    except Exception as exc:  # a render farm needs a status, not a hang or a 0
        return _fail(f"{type(exc).__name__}: {exc}", 1)
    return 0


def _fail(message, code: int) -> int:
    """Say what stopped the run in one line on stderr; returns ``code``, the exit status: main returns it rather than
    exits, for callers that run it in their own process (the tests, once per case)."""
    print(f"render.py: error: {message}", file=sys.stderr, flush=True)
    return code


if __name__ == "__main__":
    run_main(main, "render.py")
