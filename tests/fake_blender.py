"""A stand-in for the `blender` executable, for the farm test's Flamenco Worker: no Blender binary exists here,
only the bpy module. It runs bpy the way Blender runs these arguments, in order (what the job type uses):

    -b / --background, -y / --enable-autoexec, FILE.blend      open the file
    --python-exit-code N, --python SCRIPT, --python-expr CODE  run a script (sys.argv as Blender gives it)
    -o / --render-output PATH, -F / --render-format FORMAT, -E / --engine ENGINE, -s, -e
    -f / --render-frame LIST (1,3,5..7), -a / --render-anim     render frames, "Saved: 'PATH'" per frame
    --                                                          the rest belongs to the script

With URP_FAKE_BLENDER_EXTENSION set to a checkout, the URP Cookbook is registered first, as an enabled extension
is in a Blender that has it; without it this is a plain Blender. The farm test writes a wrapper that runs this file
with the test's Python.
"""

from __future__ import annotations

import os
import pathlib
import runpy
import sys
import traceback

import bpy

FORMATS = ("PNG", "JPEG", "OPEN_EXR", "OPEN_EXR_MULTILAYER", "TIFF", "BMP")
ENGINES = {"CYCLES": "CYCLES", "BLENDER_WORKBENCH": "BLENDER_WORKBENCH", "WORKBENCH": "BLENDER_WORKBENCH"}


class Fail(Exception):
    pass


def _package():
    root = os.environ.get("URP_FAKE_BLENDER_EXTENSION")
    if not root:
        return None
    sys.path.insert(0, str(pathlib.Path(root) / "scripts"))
    import _package as loader

    package = loader.load()
    package.register()
    return package


def _frames(text: str) -> list[int]:
    out = []
    for part in text.split(","):
        low, sep, high = part.partition("..")
        out.extend(range(int(low), int(high) + 1) if sep else [int(low)])
    return out


def _render(scene, frames):
    render = scene.render
    pattern = render.filepath
    for frame in frames:
        scene.frame_set(frame)
        path = render.frame_path(frame=frame)
        render.filepath = path
        keep = render.use_file_extension
        render.use_file_extension = False
        try:
            bpy.ops.render.render(write_still=True)
        finally:
            render.filepath, render.use_file_extension = pattern, keep
        if not os.path.isfile(path):
            raise Fail(f"frame {frame}: no file written at {path}")
        print(f"Fra:{frame} Saved: '{path}'", flush=True)


def _run_script(kind, value, argv, exit_code):
    sys.argv = argv
    try:
        if kind == "--python":
            runpy.run_path(value, run_name="__main__")
        else:
            exec(compile(value, "<string>", "exec"), {"__name__": "__main__"})
    except SystemExit:
        raise
    except Exception:
        traceback.print_exc()
        if exit_code:
            raise SystemExit(exit_code) from None


def main(argv) -> int:
    _package()
    args, i, exit_code = argv[1:], 0, 0
    compat = None
    while i < len(args):
        arg = args[i]
        value = args[i + 1] if i + 1 < len(args) else None
        scene = bpy.context.scene
        if arg == "--":
            break
        if arg in ("-b", "--background", "-y", "--enable-autoexec", "--factory-startup"):
            i += 1
            continue
        if arg in ("--python-exit-code",):
            exit_code = int(value)
        elif arg in ("--python", "-P", "--python-expr"):
            _run_script("--python" if arg != "--python-expr" else arg, value, [sys.argv[0], *args], exit_code)
        elif arg in ("-o", "--render-output"):
            scene.render.filepath = value
        elif arg in ("-F", "--render-format"):
            if value not in FORMATS:
                raise Fail(f"unknown render format {value}")
            if compat is None:
                compat = _compat()
            compat.set_file_format(scene.render.image_settings, value)
        elif arg in ("-E", "--engine"):
            scene.render.engine = ENGINES.get(value, value)
        elif arg in ("-s", "--frame-start"):
            scene.frame_start = int(value)
        elif arg in ("-e", "--frame-end"):
            scene.frame_end = int(value)
        elif arg in ("-f", "--render-frame"):
            _render(scene, _frames(value))
        elif arg in ("-a", "--render-anim"):
            _render(scene, range(scene.frame_start, scene.frame_end + 1))
            i += 1
            continue
        elif arg.endswith(".blend"):
            if not os.path.isfile(arg):
                raise Fail(f"cannot read file {arg!r}: no such file")
            bpy.ops.wm.open_mainfile(filepath=arg)
            i += 1
            continue
        else:
            raise Fail(f"the stand-in Blender does not know the argument {arg!r}")
        i += 2
    return 0


def _compat():
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "scripts"))
    import _package as loader
    from importlib import import_module

    return import_module(f"{loader.load().__name__}.compat")


def _exit(code) -> None:
    """End the process as Blender does, without Python's finalisation (with its output in a file, 4.5's bpy
    module can hang there after the leak report)."""
    code = code if isinstance(code, int) else (0 if code is None else 1)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    try:
        status = main(sys.argv)
    except SystemExit as exc:
        status = exc.code
    except Fail as exc:
        print(f"Error: {exc}", file=sys.stderr, flush=True)
        status = 1
    _exit(status)
