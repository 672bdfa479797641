"""What render.py and farm.py share about their arguments (no bpy): the exit-2 error, the one-line parser, the
arguments after "--", --set KEY=VALUE, --blend and --objects. bake.py keeps its own few lines: farm.py copies it
next to a job's .blend, where it runs alone.

Exit 2 means something the user gave is wrong (an option, a --set value, --blend, --out, --objects, a value the
file cannot take); exit 1 a run that failed after it started.
"""

from __future__ import annotations

import argparse
import pathlib


class ArgumentError(Exception):
    """Something the user gave is wrong: one line, exit 2."""


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse would print the whole usage first)
        raise ArgumentError(message)


def script_args(argv):
    if "--" in argv:
        return argv[argv.index("--") + 1 :]
    # Plain Python with the bpy module: every argument is ours. Inside Blender without "--": none are.
    return argv[1:] if argv and argv[0].endswith(".py") else []


def set_values(items, recipe) -> dict:
    """--set KEY=VALUE items as {key: text}; a key given twice is refused (which of the values was meant?)."""
    values = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep:
            raise ArgumentError(f"--set needs KEY=VALUE, not {item!r}; keys: " + ", ".join(p.id for p in recipe.params))
        key = key.strip()
        if key in values:
            raise ArgumentError(f"--set {key} is given twice ({values[key]!r} and {value!r}): give it once")
        values[key] = value
    return values


# How a .blend file starts: plain, gzip-compressed (before 3.0) or zstd-compressed (3.0 and later).
BLEND_MAGIC = (b"BLENDER", b"\x1f\x8b", b"\x28\xb5\x2f\xfd")


def check_blend(path) -> None:
    """--blend names a readable file that starts as a .blend does, else ArgumentError (before Blender opens it)."""
    file = pathlib.Path(path)
    if not file.is_file():
        raise ArgumentError(f"--blend {str(path)!r} is not a file")
    try:
        with open(file, "rb") as handle:
            head = handle.read(len(BLEND_MAGIC[0]))
    except OSError as exc:
        raise ArgumentError(f"--blend {str(path)!r} cannot be read: {exc.strerror}") from None
    if not head.startswith(BLEND_MAGIC):
        raise ArgumentError(f"--blend {str(path)!r} is not a .blend file (Blender cannot open it)")


def last_line(exc) -> str:
    """The last non-empty line of an exception's text (Blender's RuntimeErrors carry a few)."""
    lines = [line.strip() for line in str(exc).strip().splitlines() if line.strip()]
    return lines[-1] if lines else type(exc).__name__


def object_names(text: str) -> list[str]:
    """--objects NAME[,NAME...] as a list of names, each once."""
    names = [name.strip() for name in text.split(",")]
    if not all(names):
        raise ArgumentError(f"--objects needs object names separated by commas, not {text!r}")
    return list(dict.fromkeys(names))


def pick_objects(names, recipe, view_layer, applying, registry) -> list:
    """The meshes --objects names, from the open file: each must exist, be a mesh in the view layer, and be local
    (as the panel asks of a selection)."""
    import bpy

    picked = []
    for name in names:
        ob = bpy.data.objects.get(name)
        if ob is None:
            meshes = ", ".join(sorted(o.name for o in view_layer.objects if o.type == "MESH")[:8]) or "none"
            raise ArgumentError(f"--objects: no object named {name!r} in the file; meshes: {meshes}")
        if ob.type != "MESH":
            raise ArgumentError(f"--objects: {name!r} is a {ob.type.lower()}, not a mesh: {recipe.id} acts on meshes")
        if view_layer.objects.get(name) != ob:
            raise ArgumentError(f"--objects: {name!r} is not in the view layer {view_layer.name!r} of the scene")
        picked.append(ob)
    try:
        return applying.require_meshes(picked)
    except registry.RecipeError as exc:
        raise ArgumentError(f"--objects: {exc}") from None


def check_objects(names, recipe, blend) -> list[str] | None:
    """--objects for ``recipe`` on the file ``blend``: its names, or ArgumentError where it cannot be honoured
    (no file: a demo acts on its own objects; a scene recipe that uses no objects)."""
    if names is None:
        return None
    names = object_names(names)
    if not blend:
        raise ArgumentError("--objects names objects of your file: give --blend FILE too (a demo scene acts on its "
                            "own objects)")
    try:
        uses_objects = recipe.target == "OBJECTS" or recipe.hooks.uses_objects
    except ImportError:  # farm.py without bpy: it refuses --recipe itself
        return names
    if not uses_objects:
        raise ArgumentError(f"recipe {recipe.id} acts on the scene and uses no objects: leave out --objects")
    return names
