"""The recipes' declarations: one module per chapter, each registering its recipes when imported.

A declaration module imports no bpy: the CLI, the tests and the add-on's panel read it without Blender doing any
work. What a recipe does in Blender lives in ``addon/impl/<its impl>.py``. Importing this package imports no
declaration: ``load()`` (through ``addon.load()``, or the registry's first ``recipes()``) imports them all, and a
module that needs one recipe (its tools) imports that one alone. To add a chapter, add a module here (and its
implementation there) and its name to ``MODULES``.
"""

import sys
from importlib import import_module

from .. import registry

# The chapters, in the order the panel, the Add menu, ``--list`` and the gallery show their recipes.
MODULES = ("toon", "sobel", "lut", "ssao", "stencil", "grass", "decal", "terrain", "wood", "noise_gallery",
           "refraction", "water", "cloud", "probe_volume", "compute")


def load():
    """Import every declaration (those imported already are kept) and put the recipes in ``MODULES`` order, then
    those of any other module of this package already imported (one a line below imports)."""
    modules = [import_module(f"{__name__}.{name}") for name in MODULES]
    modules += [m for name, m in sys.modules.items() if name.startswith(__name__ + ".") and m not in modules]
    registry.declare([value.id for module in modules for value in vars(module).values()
                      if isinstance(value, registry.Recipe)])
