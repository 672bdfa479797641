"""sizes: recipes, modules (the add-on's Python modules the enable loaded), declarations (of those, the recipes'
declaration modules: a startup imports none), min_ms (the fastest of the runs; the median is the figure)

Every figure here is the CPU time of the enabling thread (``time.thread_time`` around ``addon_utils.enable``),
not the wall clock: on a shared machine the wall clock mostly measures the other processes.

enable add-on, first    enabling the installed extension (zip built and installed into a temporary user
                        folder) the first time, which also imports its modules and writes the recipe
                        catalogue (addon/catalogue.py) into the extension's user folder
                        anchor: enabling the bundled Node Wrangler add-on
enable add-on, startup  enabling it with its modules compiled but not imported and its catalogue written, the
                        way an interactive Blender does (URP_COOKBOOK_LAZY=1: each recipe's settings group and
                        Apply operator registered when first used, addon/ui.py): what every Blender start after
                        the first costs (Python wrote the .pyc files at the first enable, into the extension's
                        folder; compileall does that here, where PYTHONDONTWRITEBYTECODE may be set)
                        anchor: enabling the bundled Node Wrangler add-on
enable add-on, startup, 100 recipes / 200 recipes
                        the same with a catalogue of 100 and of 200 recipes (the real ones, repeated under other
                        ids): how the startup grows with the number of recipes
                        anchor: enabling the bundled Node Wrangler add-on
enable add-on, startup, background
                        the startup of a background Blender (scripts, the CLI, the farm): every recipe's settings
                        group and Apply operator registered at once, since a script may call
                        bpy.ops.urp.apply_<id> before anything else of the add-on's runs
                        anchor: enabling the bundled Node Wrangler add-on
enable add-on, again    enabling it again (modules already imported; the interactive way)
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
GROWN = (100, 200)  # recipes in the grown catalogues
LAZY = "URP_COOKBOOK_LAZY"  # addon/ui.py: registering the interactive way in a background process


def _ours(module):
    return [m for m in sys.modules if m == module or m.startswith(module + ".")]


def _cpu(fn) -> float:
    start = time.thread_time()
    fn()
    return time.thread_time() - start


def run(ctx: Context) -> list[Figure]:
    import bpy  # noqa: F401  (addon_utils is importable once bpy is)
    import addon_utils

    module = ctx.extension()
    before = os.environ.get(LAZY)
    os.environ[LAZY] = "1"

    def enable(name):
        return _cpu(lambda: addon_utils.enable(name, default_set=True))

    def cycle(name):
        took = enable(name)
        addon_utils.disable(name, default_set=True)
        return took

    loaded = []

    def startup():
        for name in _ours(module):
            del sys.modules[name]  # as in a new Blender: nothing of ours imported, the .pyc files on disk
        took = enable(module)
        loaded[:] = [len(_ours(module)), len([m for m in sys.modules if m.startswith(f"{module}.addon.recipes.")])]
        addon_utils.disable(module, default_set=True)
        return took

    def startups():
        times = [startup() for _ in range(ctx.repeat)]
        return statistics.median(times), round(min(times) * 1000.0, 2)

    try:
        first = cycle(module)  # the first enable also imports the modules and writes the catalogue
        first_modules = len(_ours(module))
        recipes = len(import_module(f"{module}.addon.registry").recipes())
        catalogue = import_module(f"{module}.addon.catalogue")
        path = os.path.join(catalogue.folder(), catalogue.FILE)
        root = pathlib.Path(sys.modules[module].__file__).parent
        compileall.compile_dir(str(root), quiet=1)
        started, fastest = startups()
        modules, declarations = loaded
        real = pathlib.Path(path).read_text(encoding="utf-8")
        data = json.loads(real)
        entries = data["recipes"]
        grown = {}
        try:
            for size in GROWN:
                more = [{**e, "id": f"{e['id']}_{n}", "tools": None} if n else e
                        for n in range(-(-size // len(entries))) for e in entries][:size]
                pathlib.Path(path).write_text(json.dumps({**data, "recipes": more}), encoding="utf-8")
                grown[size] = (*startups(), *loaded)
        finally:
            pathlib.Path(path).write_text(real, encoding="utf-8")
        del os.environ[LAZY]
        background, background_fastest = startups()
        background_modules = loaded[0]
        os.environ[LAZY] = "1"
        startup()  # leave the real catalogue's add-on imported
        again = statistics.median([cycle(module) for _ in range(ctx.repeat)])
    finally:
        if before is None:
            os.environ.pop(LAZY, None)
        else:
            os.environ[LAZY] = before
    cycle("node_wrangler")
    anchor = statistics.median([cycle("node_wrangler") for _ in range(ctx.repeat)])
    anchored = ("enable Node Wrangler", anchor)
    return [
        timing("enable add-on, first", first, *anchored, recipes=recipes, modules=first_modules),
        timing("enable add-on, startup", started, *anchored, recipes=recipes, modules=modules,
               declarations=declarations, min_ms=fastest),
        *(timing(f"enable add-on, startup, {size} recipes", value, *anchored, recipes=size, modules=mods,
                 declarations=decls, min_ms=low) for size, (value, low, mods, decls) in grown.items()),
        timing("enable add-on, startup, background", background, *anchored, recipes=recipes,
               modules=background_modules, min_ms=background_fastest),
        timing("enable add-on, again", again, *anchored, recipes=recipes, modules=first_modules),
    ]
