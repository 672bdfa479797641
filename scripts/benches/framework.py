"""What every group uses: Figure and timing (a figure next to its anchor), Context (the repeat count, the recipe
filter, the command line's options, the repository's package and the installed extension) and a few helpers."""

from __future__ import annotations

import argparse
import os
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from importlib import import_module
from typing import Callable

SCRIPTS = pathlib.Path(__file__).resolve().parent.parent
BENCH = SCRIPTS / "bench.py"  # the command; groups that measure in a process of their own run it again
if str(SCRIPTS) not in sys.path:
    sys.path.insert(0, str(SCRIPTS))
import _package  # noqa: E402  (bpy-free: loading the package imports nothing from Blender)

EXTENSION = f"bl_ext.user_default.{_package.NAME}"

# The add-on's modules with apply_recipe, build_demo and run_bake (APPLYING) and demo_stage (STAGE): the one place
# the bench names them (groups call ctx.applying() and ctx.stage()).
APPLYING, STAGE = "addon.applying", "addon.stage"


@dataclass(frozen=True)
class Figure:
    """One measured figure next to its anchor, measured in the same run."""

    name: str
    value: float
    anchor: str
    anchor_value: float
    unit: str = "ms"
    sizes: dict = field(default_factory=dict)  # how much work was measured, e.g. {"groups": 4, "nodes": 95}
    group: str = ""  # the group that measured it (filled in by the runner)
    ratio: float | None = field(init=False)  # value / anchor_value; None when the anchor is zero

    def __post_init__(self):
        object.__setattr__(self, "ratio", self.value / self.anchor_value if self.anchor_value > 0 else None)


def timing(name: str, seconds: float, anchor: str, anchor_seconds: float, **sizes) -> Figure:
    """A figure from two times in seconds, shown in milliseconds."""
    return Figure(name, seconds * 1000.0, anchor, anchor_seconds * 1000.0, "ms", dict(sizes))


class Context:
    """What the groups share: the repeat count, the recipes asked for (``wants``), the parsed command line
    (``options``: the groups' own options too), and the package and extension, each loaded once."""

    def __init__(self, repeat: int, recipes=None, options: argparse.Namespace | None = None):
        self.repeat = repeat
        self.recipes = None if recipes is None else frozenset(recipes)  # None: every recipe
        self.options = options if options is not None else argparse.Namespace()
        self._extension: str | None = None

    def wants(self, recipe_id: str) -> bool:
        """Whether the figures of recipe ``recipe_id`` are asked for (``--recipe``; every recipe without it)."""
        return self.recipes is None or recipe_id in self.recipes

    def measure(self, fn: Callable[[], object], setup: Callable[[], object] | None = None) -> float:
        """Median seconds of ``repeat`` runs of ``fn``; ``setup`` runs untimed before each."""
        times = []
        for _ in range(self.repeat):
            if setup is not None:
                setup()
            start = time.perf_counter()
            fn()
            times.append(time.perf_counter() - start)
        return statistics.median(times)

    def source(self, module: str):
        """A module of the repository's own package (``urp_cookbook``, not installed), every recipe loaded."""
        return source(module)

    def applying(self):
        """The add-on module with ``apply_recipe``, ``build_demo`` and ``run_bake``."""
        return self.source(APPLYING)

    def stage(self):
        """The add-on module with ``demo_stage``."""
        return self.source(STAGE)

    def extension(self) -> str:
        """Build the extension zip and install it (disabled) into the temporary user folder, once; its module."""
        if self._extension is None:
            import bpy

            cli = pathlib.Path(bpy.utils.system_resource("SCRIPTS")) / "addons_core" / "bl_pkg" / "cli" / "blender_ext.py"
            out = tempfile.mkdtemp(prefix="urp_bench_dist_")
            subprocess.run([sys.executable, str(cli), "build", "--source-dir", str(_package.ROOT), "--output-dir", out],
                           check=True, capture_output=True)
            (zip_path,) = pathlib.Path(out).glob(f"{_package.NAME}-*.zip")
            bpy.ops.wm.read_factory_settings(use_empty=True)
            bpy.ops.extensions.package_install_files(filepath=str(zip_path), repo="user_default",
                                                     enable_on_install=False)
            shutil.rmtree(out, ignore_errors=True)  # installed: the zip is not needed again
            self._extension = EXTENSION
        return self._extension


def source(module: str):
    """A module of the repository's own package (``urp_cookbook``, not installed), every recipe loaded."""
    pkg = _package.load()
    import_module(f"{pkg.__name__}.addon").load()  # the declarations fill the registry
    return import_module(f"{pkg.__name__}.{module}")


def recipe_ids() -> list[str]:
    """The registry's recipe ids, in its order (bpy-free)."""
    return [recipe.id for recipe in source("addon.registry").recipes()]


def compat():
    """The repository's compat module (the version differences)."""
    return source("compat")


def all_specs(specs, builder):
    """The specs and the groups they use in the running Blender, each once, in build order."""
    found = {}
    for spec in specs:
        for s in builder.nested(spec) + [spec]:
            found.setdefault(s.name, s)
    return list(found.values())


def rss_mb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
