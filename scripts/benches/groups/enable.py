"""sizes: recipes, modules (the add-on's Python modules the enable loaded), declarations (of those, the recipes'
declaration modules: a startup imports none)

enable add-on, first    enabling the installed extension (zip built and installed into a temporary user
                        folder) the first time, which also imports its modules and writes the recipe
                        catalogue (addon/catalogue.py) into the extension's user folder
                        anchor: enabling the bundled Node Wrangler add-on
enable add-on, startup  enabling it with its modules compiled but not imported and its catalogue written: what
                        every Blender start after the first costs (Python wrote the .pyc files at the first
                        enable, into the extension's folder; compileall does that here, where
                        PYTHONDONTWRITEBYTECODE may be set)
                        anchor: enabling the bundled Node Wrangler add-on
enable add-on, startup, 100 recipes
                        the same with a catalogue of 100 recipes (the real ones, repeated under other ids):
                        how the startup grows with the number of recipes (their declarations are not imported)
                        anchor: enabling the bundled Node Wrangler add-on
enable add-on, again    enabling it again (modules already imported)
                        anchor: enabling the bundled Node Wrangler add-on
"""

from __future__ import annotations

import compileall
import json
import os
import pathlib
import statistics
import sys
import time
from importlib import import_module

from ..framework import Context, Figure, timing

ORDER = 20
SYNTHETIC = 100  # recipes in the grown catalogue


def _ours(module):
    return [m for m in sys.modules if m == module or m.startswith(module + ".")]


def run(ctx: Context) -> list[Figure]:
    import bpy  # noqa: F401  (addon_utils is importable once bpy is)
    import addon_utils

    module = ctx.extension()

    def cycle(name):
        start = time.perf_counter()
        addon_utils.enable(name, default_set=True)
        took = time.perf_counter() - start
        addon_utils.disable(name, default_set=True)
        return took

    first = cycle(module)  # the first enable also imports the modules and writes the catalogue
    first_modules = len(_ours(module))
    recipes = len(import_module(f"{module}.addon.registry").recipes())
    catalogue = import_module(f"{module}.addon.catalogue")
    path = os.path.join(catalogue.folder(), catalogue.FILE)
    root = pathlib.Path(sys.modules[module].__file__).parent
    compileall.compile_dir(str(root), quiet=1)
    loaded = []

    def startup():
        for name in _ours(module):
            del sys.modules[name]  # as in a new Blender: nothing of ours imported, the .pyc files on disk
        start = time.perf_counter()
        addon_utils.enable(module, default_set=True)
        took = time.perf_counter() - start
        loaded[:] = [len(_ours(module)), len([m for m in sys.modules if m.startswith(f"{module}.addon.recipes.")])]
        addon_utils.disable(module, default_set=True)
        return took

    started = statistics.median([startup() for _ in range(ctx.repeat)])
    modules, declarations = loaded
    real = pathlib.Path(path).read_text(encoding="utf-8")
    data = json.loads(real)
    entries = data["recipes"]
    grown = [{**e, "id": f"{e['id']}_{n}", "tools": None} if n else e
             for n in range(-(-SYNTHETIC // len(entries))) for e in entries][:SYNTHETIC]
    pathlib.Path(path).write_text(json.dumps({**data, "recipes": grown}), encoding="utf-8")
    try:
        grown_time = statistics.median([startup() for _ in range(ctx.repeat)])
    finally:
        pathlib.Path(path).write_text(real, encoding="utf-8")
    startup()  # leave the real catalogue's add-on imported
    ours = statistics.median([cycle(module) for _ in range(ctx.repeat)])
    cycle("node_wrangler")
    anchor = statistics.median([cycle("node_wrangler") for _ in range(ctx.repeat)])
    return [
        timing("enable add-on, first", first, "enable Node Wrangler", anchor, recipes=recipes, modules=first_modules),
        timing("enable add-on, startup", started, "enable Node Wrangler", anchor, recipes=recipes, modules=modules,
               declarations=declarations),
        timing("enable add-on, startup, 100 recipes", grown_time, "enable Node Wrangler", anchor, recipes=len(grown),
               modules=modules, declarations=declarations),
        timing("enable add-on, again", ours, "enable Node Wrangler", anchor, recipes=recipes, modules=first_modules),
    ]
