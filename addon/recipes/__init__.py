"""Recipe modules: importing one registers its recipes. Add a module here to add a chapter."""

from . import toon  # noqa: F401
