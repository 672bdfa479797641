"""What a render farm needs of a file's bakes: for each recipe with a bake, where its bake is stored (in the
.blend, or in a folder next to it that must travel with it) and whether it is missing or stale.

The sidebar shows it, ``scripts/bake.py`` bakes what it lists, and ``scripts/farm.py`` decides from it whether a
job bakes first. Each recipe answers for its own bakes through its ``bake_states`` hook; a recipe without one
is left out.
"""

from __future__ import annotations

from dataclasses import dataclass

from . import registry

IN_FILE, NEXT_TO_FILE = "in the .blend", "next to the .blend"


@dataclass(frozen=True)
class BakeState:
    recipe: str  # recipe id
    name: str  # what is baked (the system object, the probe volumes)
    where: str  # IN_FILE or NEXT_TO_FILE (a folder the farm's copy needs beside the file)
    problem: str = ""  # empty when baked and current; else what is wrong ("not baked", "stale: ...")
    folder: str = ""  # NEXT_TO_FILE: the bake's folder, as Blender stores it (//urp_bake/...)
    frames: tuple[int, int] | None = None  # the frame range baked, where the bake has one


def states(scene, recipe: registry.Recipe | None = None) -> list[BakeState]:
    """The bakes ``scene`` holds (of ``recipe`` only, when given): one state per baked thing."""
    out = []
    for r in [recipe] if recipe is not None else registry.recipes():
        answer = r.hook("bake_states")
        if answer is not None:
            out.extend(answer(scene))
    return out


def panel_lines(scene, recipe: registry.Recipe) -> list[tuple[str, bool]]:
    """(text, is_a_warning) lines for the recipe's sidebar section: what a farm needs of its bake."""
    lines = []
    for state in states(scene, recipe):
        if state.problem:
            lines.append((f"Farm: {state.name} {state.problem}; a farm job bakes it first", True))
        elif state.where == NEXT_TO_FILE:
            lines.append((f"Farm: bake next to the .blend ({state.folder}): copy it with the file", False))
        else:
            lines.append(("Farm: bake stored in the .blend: renders need no add-on", False))
    return lines
