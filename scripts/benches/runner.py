"""The runner: the groups found in ``benches.groups``, the command line, and the table or JSON output."""

from __future__ import annotations

import argparse
import atexit
import inspect
import json
import os
import pkgutil
import shutil
import sys
import tempfile
from dataclasses import asdict, dataclass, replace
from importlib import import_module
from typing import Callable

from . import groups as _groups
from .framework import Context, Figure, recipe_ids
from _cli import ArgumentError, Parser, given, unused  # isort: skip  (scripts/ is on sys.path once framework loads)


@dataclass(frozen=True)
class Group:
    """One benchmark group: a module of ``benches.groups`` (its docstring says what that module defines)."""

    name: str
    order: int
    run: Callable[[Context], list[Figure]]
    recipes: tuple[str, ...] = ()  # the registry ids of the recipes it measures; () when it is tied to none
    options: Callable[[argparse._ArgumentGroup], None] | None = None
    check: Callable[[argparse.Namespace], str | None] | None = None
    doc: str = ""


def load_group(module) -> Group:
    name = module.__name__.rpartition(".")[2]
    for needed in ("ORDER", "run"):
        if not hasattr(module, needed):
            raise TypeError(f"benchmark group {name} ({module.__file__}) defines no {needed}")
    return Group(name, module.ORDER, module.run, tuple(getattr(module, "RECIPES", ())),
                 getattr(module, "options", None), getattr(module, "check", None),
                 inspect.cleandoc(module.__doc__ or ""))


def discover() -> dict[str, Group]:
    """Every module of ``benches.groups`` (but those named ``_...``), by ORDER and then name. Imports no bpy."""
    found = [load_group(import_module(f"{_groups.__name__}.{info.name}"))
             for info in pkgutil.iter_modules(_groups.__path__) if not info.name.startswith("_")]
    return {g.name: g for g in sorted(found, key=lambda g: (g.order, g.name))}


def describe(groups: dict[str, Group]) -> str:
    """The groups and their figures, from their docstrings (the end of ``--help``)."""
    lines = ["Groups, in the order they run, and their figures (``sizes`` in each figure says how much work it",
             "measured); each is a module of scripts/benches/groups/:", ""]
    for g in groups.values():
        first, _, rest = g.doc.partition("\n")
        lines.append(f"  {g.name:<13} {first}")
        if g.recipes:
            lines.append(f"  {'':<13} recipes: {', '.join(g.recipes)}")
        lines += [f"    {line}".rstrip() for line in rest.strip("\n").splitlines()]
        lines.append("")
    return "\n".join(lines)


# ------------------------------------------------------------------------------------------------ output


def _ms(value: float) -> str:
    return f"{value:9.3f} ms"


def table_row(fig: Figure) -> str:
    ratio = "inf" if fig.ratio is None else f"{fig.ratio:8.3f}"
    value = _ms(fig.value) if fig.unit == "ms" else f"{fig.value:9.3g} {fig.unit:<2}"
    anchor = _ms(fig.anchor_value) if fig.unit == "ms" else f"{fig.anchor_value:9.3g} {fig.unit:<2}"
    sizes = ", ".join(f"{k} {v}" for k, v in fig.sizes.items())
    return f"{fig.name:<22} {value}   {fig.anchor:<28} {anchor}   ratio {ratio:>8}   ({sizes})"


def json_record(fig: Figure) -> str:
    record = asdict(fig)
    keys = ("group", "name", "value", "unit", "anchor", "anchor_value", "ratio", "sizes")
    return json.dumps({k: record[k] for k in keys})


def _claim_stdout():
    """Point fd 1 at stderr for the rest of the process (Blender and its add-ons print there, some from C, some
    buffered until exit) and return a text file on the original stdout, for the figures alone."""
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    return os.fdopen(saved, "w", buffering=1)


# ------------------------------------------------------------------------------------------------ main


def _plural(items) -> str:
    return "s" if len(items) > 1 else ""


def _parser(groups: dict[str, Group], description: str):
    """The command line, and the options each group adds (its name -> their long names)."""
    parser = Parser(prog="bench.py", description=description, epilog=describe(groups),
                    formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=5, help="runs per figure (the median is printed)")
    parser.add_argument("--list", action="store_true", help="print the group names, one a line, and stop")
    # "extend": --only a --only b runs both (a list option: a name given twice is refused, as any repeat)
    parser.add_argument("--only", nargs="+", action="extend", metavar="GROUP", help="run just these groups")
    parser.add_argument("--recipe", nargs="+", action="extend", metavar="ID",
                        help="limit the per-recipe figures to these recipes (ids from the add-on's registry)")
    parser.add_argument("--json", action="store_true", help="print one JSON object per figure and line")
    owned = {}
    for g in groups.values():
        if g.options is not None:
            section = parser.add_argument_group(f"{g.name} group")
            g.options(section)
            owned[g.name] = [max(a.option_strings, key=len) for a in section._group_actions]
    return parser, owned


def parse(argv, groups: dict[str, Group], description: str = "URP Cookbook benchmarks"):
    """The arguments, checked before Blender starts (ArgumentError: one line, exit 2). Returns them, the groups
    that run, in the defined order, and the recipes wanted (None: all)."""
    parser, owned = _parser(groups, description)
    args = parser.parse_args(argv)
    if args.list:
        unused(args, [name for name in given(args) if name != "--list"],
               "does nothing with --list (it prints the group names and runs none)")
        return args, [], None
    if args.repeat < 1:
        raise ArgumentError(f"--repeat must be at least 1, not {args.repeat}")
    if args.only:
        unknown = [name for name in args.only if name not in groups]
        if unknown:
            raise ArgumentError(f"unknown group{_plural(unknown)} {', '.join(map(repr, unknown))}; "
                                f"choices: {', '.join(groups)}")
    selected = [g for g in groups.values() if not args.only or g.name in args.only]  # always in the defined order
    wanted = None
    if args.recipe:  # the registry is bpy-free: read before Blender starts
        ids = recipe_ids()
        unknown = [rid for rid in args.recipe if rid not in ids]
        if unknown:
            raise ArgumentError(f"unknown recipe{_plural(unknown)} {', '.join(map(repr, unknown))}; "
                                f"choices: {', '.join(ids)}")
        for g in selected:
            stale = [rid for rid in g.recipes if rid not in ids]
            if stale:
                raise ArgumentError(f"group {g.name!r} names recipe{_plural(stale)} {', '.join(map(repr, stale))}, "
                                    "not in the registry")
        wanted = set(args.recipe)
    running = {g.name for g in selected if wanted is None or not g.recipes or wanted.intersection(g.recipes)}
    for name, options in owned.items():
        if name not in running:  # its options would do nothing
            unused(args, options, f"is an option of the {name} group, which does not run here")
    for g in selected:
        problem = g.check(args) if g.check is not None else None
        if problem:
            raise ArgumentError(problem)
    return args, selected, wanted


def main(argv=None, description: str = "URP Cookbook benchmarks") -> int:
    groups = discover()
    try:
        args, selected, wanted = parse(sys.argv[1:] if argv is None else argv, groups, description)
    except ArgumentError as exc:
        print(f"bench.py: error: {exc}", file=sys.stderr)
        return 2
    if args.list:
        for name in groups:
            print(name)
        return 0

    # Before bpy is imported: install into a throwaway user folder, never the user's own.
    if "BLENDER_USER_RESOURCES" not in os.environ:
        os.environ["BLENDER_USER_RESOURCES"] = tempfile.mkdtemp(prefix="urp_bench_user_")
        atexit.register(shutil.rmtree, os.environ["BLENDER_USER_RESOURCES"], ignore_errors=True)
    out = _claim_stdout()
    ctx = Context(args.repeat, wanted, args)
    for g in selected:
        if wanted is not None and g.recipes and not wanted.intersection(g.recipes):
            print(f"bench: {g.name} skipped (its recipes, {', '.join(g.recipes)}, not in --recipe)", file=sys.stderr)
            continue
        print(f"bench: {g.name} ...", file=sys.stderr, flush=True)
        for fig in g.run(ctx):
            fig = replace(fig, group=g.name)
            out.write((json_record(fig) if args.json else table_row(fig)) + "\n")
            out.flush()
    return 0
