"""sizes: recipes, modules (the add-on's Python modules loaded)

enable add-on, first    enabling the installed extension (zip built and installed into a temporary user
                        folder) the first time, which also imports its modules
                        anchor: enabling the bundled Node Wrangler add-on
enable add-on, startup  enabling it with its modules compiled but not imported: what every Blender start after
                        the first costs (Python wrote the .pyc files at the first enable, into the extension's
                        folder; compileall does that here, where PYTHONDONTWRITEBYTECODE may be set)
                        anchor: enabling the bundled Node Wrangler add-on
enable add-on, again    enabling it again (modules already imported)
                        anchor: enabling the bundled Node Wrangler add-on
"""

from __future__ import annotations

import compileall
import pathlib
import statistics
import sys
import time
from importlib import import_module

from ..framework import Context, Figure, timing

ORDER = 20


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

    first = cycle(module)  # the first enable also imports the modules
    registry = import_module(f"{module}.addon.registry")
    sizes = {"recipes": len(registry.recipes()),
             "modules": len([m for m in sys.modules if m == module or m.startswith(module + ".")])}
    root = pathlib.Path(sys.modules[module].__file__).parent
    compileall.compile_dir(str(root), quiet=1)

    def startup():
        for name in [m for m in sys.modules if m == module or m.startswith(module + ".")]:
            del sys.modules[name]  # as in a new Blender: nothing of ours imported, the .pyc files on disk
        return cycle(module)

    started = statistics.median([startup() for _ in range(ctx.repeat)])
    ours = statistics.median([cycle(module) for _ in range(ctx.repeat)])
    cycle("node_wrangler")
    anchor = statistics.median([cycle("node_wrangler") for _ in range(ctx.repeat)])
    return [
        timing("enable add-on, first", first, "enable Node Wrangler", anchor, **sizes),
        timing("enable add-on, startup", started, "enable Node Wrangler", anchor, **sizes),
        timing("enable add-on, again", ours, "enable Node Wrangler", anchor, **sizes),
    ]
