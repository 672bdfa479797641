"""The one description of every recipe: the panel, Add menu, operators, CLI, gallery and tests all read it.

This module imports no ``bpy`` so the CLI can list recipes and check arguments before Blender does any work.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable


# The engine names recipes, the CLI and the gallery use, and Blender's ids for them.
ENGINES = {"eevee": "BLENDER_EEVEE", "cycles": "CYCLES"}


class RecipeError(Exception):
    """Bad input for a recipe (wrong selection, missing light, bad value): shown to the user, nothing changed."""


@dataclass(frozen=True)
class Param:
    id: str
    name: str
    type: str  # 'INT', 'FLOAT', 'COLOR', 'BOOL'
    default: Any
    min: float | None = None
    max: float | None = None
    description: str = ""
    subtype: str = "NONE"  # e.g. 'DISTANCE', 'FACTOR' for floats

    def coerce(self, value):
        """Turn ``value`` (a Python value or CLI text) into this parameter's type, or raise ValueError."""
        if self.type == "BOOL":
            if isinstance(value, str):
                low = value.strip().lower()
                if low in {"1", "true", "yes", "on"}:
                    return True
                if low in {"0", "false", "no", "off"}:
                    return False
                raise ValueError(f"{self.id} must be true or false, not {value!r}")
            return bool(value)
        if self.type == "COLOR":
            if isinstance(value, str):
                text = value.strip()
                try:
                    if text.startswith("#") and len(text) == 7:
                        # Hex colours are sRGB display values, as in Blender's colour picker.
                        chans = [int(text[i : i + 2], 16) / 255.0 for i in (1, 3, 5)]
                        value = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in chans]
                    else:
                        value = [float(v) for v in text.split(",")]
                except ValueError:
                    raise ValueError(f"{self.id} must be R,G,B in 0..1 or #RRGGBB, not {value!r}") from None
            value = tuple(float(v) for v in value)
            if len(value) != 3 or not all(0.0 <= v <= 1.0 for v in value):
                raise ValueError(f"{self.id} must be three values R,G,B in 0..1 or #RRGGBB")
            return value
        try:
            number = int(value) if self.type == "INT" else float(value)
            if self.type == "INT" and isinstance(value, (str, float)) and float(value) != number:
                raise ValueError
        except (TypeError, ValueError):
            kind = "an integer" if self.type == "INT" else "a number"
            raise ValueError(f"{self.id} must be {kind}, not {value!r}") from None
        if (self.min is not None and number < self.min) or (self.max is not None and number > self.max):
            raise ValueError(f"{self.id} must be between {self.min} and {self.max}, not {number}")
        return number

    def describe(self) -> dict:
        return {
            "id": self.id,
            "name": self.name,
            "type": self.type.lower(),
            "default": list(self.default) if self.type == "COLOR" else self.default,
            "min": self.min,
            "max": self.max,
            "description": self.description,
        }


@dataclass(frozen=True)
class Recipe:
    id: str
    title: str
    chapter: str  # the e-book chapter and section it reproduces
    description: str
    engines: tuple[str, ...]  # keys of ENGINES
    params: tuple[Param, ...]
    # apply(scene, objects, params) -> str: changes the objects, returns a report line; raises RecipeError first.
    apply: Callable = field(compare=False)
    # build_demo(scene, params) -> None: fills an empty scene with the recipe's demo and applies the recipe.
    build_demo: Callable = field(compare=False)
    # The node groups the recipe builds (specs), so benchmarks and tests can reach them.
    groups: Callable = field(compare=False, default=lambda: ())
    needs_mesh: bool = True

    def param(self, pid: str) -> Param:
        for p in self.params:
            if p.id == pid:
                return p
        raise KeyError(pid)

    def resolve(self, values: dict | None = None) -> dict:
        """Defaults overlaid with ``values``, each checked; unknown names raise KeyError naming the choices."""
        out = {p.id: p.default for p in self.params}
        for key, value in (values or {}).items():
            if key not in out:
                choices = ", ".join(out) or "none"
                raise KeyError(f"unknown parameter {key!r} for recipe {self.id}; choices: {choices}")
            out[key] = self.param(key).coerce(value)
        return out

    def describe(self) -> dict:
        return {
            "id": self.id,
            "title": self.title,
            "chapter": self.chapter,
            "description": self.description,
            "engines": list(self.engines),
            "parameters": [p.describe() for p in self.params],
        }


_RECIPES: dict[str, Recipe] = {}


def register_recipe(recipe: Recipe) -> Recipe:
    """Add a recipe; a module reloaded by Blender replaces its own recipes by id."""
    _RECIPES[recipe.id] = recipe
    return recipe


def recipes() -> list[Recipe]:
    from . import recipes as _modules  # noqa: F401  (importing the modules fills the registry)

    return list(_RECIPES.values())


def get(recipe_id: str) -> Recipe:
    found = {r.id: r for r in recipes()}
    if recipe_id not in found:
        raise KeyError(f"unknown recipe {recipe_id!r}; choices: {', '.join(found)}")
    return found[recipe_id]
