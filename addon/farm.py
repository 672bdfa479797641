"""What a render farm needs of a file's bakes: for each recipe with a bake, where its bake is stored (in the
.blend, or in a folder next to it that must travel with it) and whether it is missing or stale.

The sidebar shows it, ``scripts/bake.py`` bakes what it lists, and ``scripts/farm.py`` decides from it whether a
job bakes first. Each recipe answers for its own bakes through its ``bake_states`` hook; a recipe without one
is left out. The rule for a bake of a frame range (the simulations') is here, with no ``bpy``: its hook reads the
file and asks ``frame_range_state``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Callable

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


def frame_range_state(recipe: str, name: str, record: str, folder: str, path: str,
                      applied: Callable[[], tuple[int, int, str] | None],
                      settings: tuple[int, int, str] | None) -> BakeState:
    """The state of a bake of a frame range: missing (never baked, its folder next to the .blend gone) or stale
    (applied since with another frame range or storage; where nothing says what it was applied with, set so in the
    sidebar).

    ``record`` is what the bake kept when it went in ("START END STORAGE"; anything else: not baked), ``folder``
    its folder as Blender stores it (//urp_bake/...) and ``path`` that folder on disk ("" in an unsaved file).
    ``applied`` says the (frame_start, frame_end, storage) it was last applied with (None: no record), asked for
    a bake only; ``settings`` is the sidebar's (None: no settings). Storage is "PACKED" or "DISK".
    """
    baked = record.split()
    if len(baked) != 3 or baked[2] not in ("PACKED", "DISK"):
        return BakeState(recipe, name, IN_FILE, "not baked")
    frames, storage = (int(baked[0]), int(baked[1])), baked[2]
    where = NEXT_TO_FILE if storage == "DISK" else IN_FILE
    folder = folder if storage == "DISK" else ""
    problem = ""
    if storage == "DISK" and (not path or not os.path.isdir(path) or not os.listdir(path)):
        problem = f"has lost its bake folder {folder} (keep it next to the .blend)"
    wanted, said = applied(), "it was applied with"
    if wanted is None:
        wanted, said = settings, "the settings say"
    if not problem and wanted is not None and wanted != (*frames, storage):
        problem = (f"is stale: baked frames {frames[0]}-{frames[1]} {storage.lower()}, {said} "
                   f"{wanted[0]}-{wanted[1]} {wanted[2].lower()}")
    return BakeState(recipe, name, where, problem, folder, frames)
