"""The registry's light part: what the Blender side needs of it when the add-on is enabled, without the
registry's dataclasses (they are the costliest import of an enable; ``registry`` imports this and re-exports it).

No bpy and nothing else of the package: the recipes' tools modules (``addon/impl/*_tools.py``) and the operators
import this at their top, the registry when a recipe is first used.
"""

from __future__ import annotations

from importlib import import_module
from typing import Callable, Mapping

# Where a recipe's Blender side lives: ``addon/impl/<Recipe.impl>.py`` (its ``HOOKS``, one per recipe id) and the
# module its sidebar operators come from, ``addon/impl/<Recipe.tools>.py`` (its ``TOOLS``).
IMPL_PACKAGE = __name__.rpartition(".")[0] + ".impl"


# The image files an image parameter takes (a decal's image, a normal map, a texture, a LUT strip): the formats
# Blender reads that image editors write.
IMAGE_EXTENSIONS = (".png", ".exr", ".tif", ".tiff", ".tga", ".bmp", ".jpg", ".jpeg", ".webp")


# Bake Look to Textures (addon/looks.py, docs/export.md): the textures a material recipe's look can be baked into
# (``Recipe.look_textures``), and the textures' size in pixels: smallest, default, largest.
LOOK_TEXTURES = ("base_color", "roughness", "emission", "radiance")
LOOK_SIZES = (64, 1024, 8192)


class RecipeError(Exception):
    """Bad input for a recipe (wrong selection, missing light, bad value): shown to the user, nothing changed."""


class ParamError(RecipeError):
    """A parameter's value the file cannot take (no such object, an unreadable image, a missing vertex group, a
    required pick left empty): the user's argument is wrong, so the CLI exits 2, not 1."""


class Tools:
    """A recipe's own operators and app handlers, registered with the add-on (``addon/impl/<Recipe.tools>.py``).

    ``operators``: shown in the recipe's sidebar section (e.g. exporting a LUT strip). ``handlers``: a
    bpy.app.handlers name -> function. Read-only once made.
    """

    __slots__ = ("operators", "handlers")

    def __init__(self, operators: tuple[type, ...] = (), handlers: Mapping[str, Callable] | None = None):
        object.__setattr__(self, "operators", tuple(operators))
        object.__setattr__(self, "handlers", dict(handlers or {}))

    def __setattr__(self, name, value):
        raise AttributeError(f"Tools is read-only: {name}")

    def __eq__(self, other):
        return isinstance(other, Tools) and (self.operators, self.handlers) == (other.operators, other.handlers)

    __hash__ = None

    def __repr__(self):
        return f"Tools(operators={self.operators!r}, handlers={self.handlers!r})"


NO_TOOLS = Tools()


def tools_of(tools: str | Tools | None) -> Tools:
    """A recipe's ``tools`` as its Tools: the module under addon/impl is imported (its ``TOOLS``)."""
    if tools is None or isinstance(tools, Tools):
        return tools or NO_TOOLS
    return import_module(f"{IMPL_PACKAGE}.{tools}").TOOLS
