#!/usr/bin/env python3
"""Write the parts of README.md and docs/ that the registry knows, or check that they are current.

    python scripts/docs.py            # rewrite the generated blocks
    python scripts/docs.py --check    # exit 1 naming each block that is out of date (tests/test_docs.py runs it)

A generated block lies between ``<!-- BEGIN generated:NAME -->`` and ``<!-- END generated:NAME -->``; the text
around it is written by hand. The blocks: the README's gallery and recipe table (one line per recipe), and in
docs/recipes.md each recipe's heading and parameter table (Unity names from docs/reference-values.md). A recipe
with no section in docs/recipes.md gets one appended, to be written. No bpy: the registry is read as
``render.py --list`` reads it. ``scripts/build_demos.py`` runs this after writing the gallery's pictures.
"""

from __future__ import annotations

import pathlib
import re
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import _package  # noqa: E402
from _cli import ArgumentError, Parser, run_main  # noqa: E402

ROOT = _package.ROOT
README = ROOT / "README.md"
RECIPES_PAGE = ROOT / "docs" / "recipes.md"
REFERENCE_PAGE = ROOT / "docs" / "reference-values.md"
GALLERY = "docs/gallery"
GALLERY_COLUMNS = 2
BLOCK = re.compile(r"<!-- BEGIN generated:(?P<name>[\w:.-]+) -->\n(?P<body>.*?)<!-- END generated:(?P=name) -->",
                   re.S)
ENGINE_NAMES = {"eevee": "EEVEE", "cycles": "Cycles"}


def _registry():
    from importlib import import_module

    pkg = _package.load()
    return import_module(f"{pkg.__name__}.addon").load()


def block(name: str, body: str) -> str:
    return f"<!-- BEGIN generated:{name} -->\n{body.rstrip()}\n<!-- END generated:{name} -->"


def gallery(recipes) -> str:
    """The README's pictures: one cell per recipe, GALLERY_COLUMNS to a row, each linking to its full size."""
    rows = []
    for start in range(0, len(recipes), GALLERY_COLUMNS):
        cells = []
        for r in recipes[start:start + GALLERY_COLUMNS]:
            engines = " and ".join(ENGINE_NAMES[e] for e in r.engines)
            picture = f"{GALLERY}/{r.id}.jpg"
            cells.append(f'<td><a href="{picture}"><img src="{picture}" width="400" alt="{r.title}: {engines}">'
                         f'</a><br><b>{r.title}</b> (<code>{r.id}</code>)</td>')
        rows.append("<tr>\n" + "\n".join(cells) + "\n</tr>")
    return "<table>\n" + "\n".join(rows) + "\n</table>"


def recipe_table(recipes) -> str:
    lines = ["| id | recipe | e-book section | Blender technique |", "|---|---|---|---|"]
    for r in recipes:
        lines.append(f"| [`{r.id}`](docs/recipes.md#{r.id}) | {r.title} | {r.chapter} | {r.technique} |")
    return "\n".join(lines)


def counts(recipes) -> str:
    engines = sum(len(r.engines) for r in recipes)
    return f"{len(recipes)} recipes, {engines} demo renders (each recipe in every engine it lists)."


def unity_names(path: pathlib.Path = REFERENCE_PAGE) -> dict[tuple[str, str], str]:
    """(recipe id, parameter id) -> the Unity name docs/reference-values.md gives it ('—': Unity has none)."""
    names, recipe = {}, None
    if not path.exists():
        return names
    for line in path.read_text(encoding="utf-8").splitlines():
        heading = re.match(r"^## (\w+)\s*$", line)
        if heading:
            recipe = heading.group(1)
            continue
        row = re.match(r"^\|\s*`(\w+)`\s*\|([^|]*)\|", line)
        if row and recipe:
            names[(recipe, row.group(1))] = row.group(2).strip()
    return names


def _value(p) -> str:
    value = p.default
    if p.type in ("COLOR", "VECTOR"):
        return "(" + ", ".join(f"{v:.4g}" for v in value) + ")"
    if p.type == "FLOAT":
        return f"{value:.4g}"
    if p.type == "INT":
        return f"{value:,}"
    if p.type == "BOOL":
        return "on" if value else "off"
    if p.type == "ENUM":
        return f"`{value}`"
    if value in ("", None):
        return "—"
    return f"`{value}`" if isinstance(value, str) else str(value)


def _range(p) -> str:
    if p.type == "ENUM":
        return ", ".join(f"`{c[0]}`" for c in p.choices)
    if p.type == "PATH":
        return ("writes " if p.output else "reads ") + (", ".join(p.extensions) or "a file")
    if p.type in ("OBJECT", "COLLECTION"):
        return "a " + p.type.lower() + (f" ({', '.join(p.object_types)})" if p.object_types else "")
    if p.min is None and p.max is None:
        return ""
    return f"{_number(p.min)} – {_number(p.max)}"


def _number(value) -> str:
    if value is None:
        return "…"
    return f"{int(value):,}" if float(value).is_integer() and abs(value) < 1e15 else f"{value:g}"


def parameter_table(recipe, names) -> str:
    lines = ["| parameter | in Blender | in Unity | type | default | range | what it does |",
             "|---|---|---|---|---|---|---|"]
    for p in recipe.params:
        unity = names.get((recipe.id, p.id), "")
        text = p.description.replace("|", "\\|").replace("\n", " ")
        lines.append(f"| `{p.id}` | {p.name} | {unity} | {p.type.lower()} | {_value(p)} | {_range(p)} | {text} |")
    return "\n".join(lines)


def recipe_heading(recipe) -> str:
    engines = ", ".join(ENGINE_NAMES[e] for e in recipe.engines)
    acts = "the selected objects" if recipe.target == "OBJECTS" else "the scene"
    return (f'<a id="{recipe.id}"></a>\n\n## {recipe.title} (`{recipe.id}`)\n\n'
            f"*{recipe.chapter}* · {engines} · changes {acts} · "
            f"[picture](gallery/{recipe.id}.jpg)\n\n{recipe.description}.")


def blocks_of(recipes) -> dict[pathlib.Path, dict[str, str]]:
    names = unity_names()
    return {
        README: {"gallery": gallery(recipes), "recipe-table": recipe_table(recipes), "counts": counts(recipes)},
        RECIPES_PAGE: {**{f"recipe:{r.id}": recipe_heading(r) for r in recipes},
                       **{f"params:{r.id}": parameter_table(r, names) for r in recipes}},
    }


def _new_section(recipe, names) -> str:
    return "\n\n".join([block(f"recipe:{recipe.id}", recipe_heading(recipe)),
                        "**Unity**: (to write)", "**Blender**: (to write)",
                        block(f"params:{recipe.id}", parameter_table(recipe, names)),
                        "**In the engines**: (to write)"])


def render(path: pathlib.Path, text: str, wanted: dict[str, str], recipes) -> tuple[str, list[str]]:
    """The text with every generated block current, and the problems found (blocks missing, unknown, stale)."""
    problems = []
    present = {m.group("name") for m in BLOCK.finditer(text)}
    for name in sorted(present - set(wanted)):
        problems.append(f"{path.name}: block {name!r} names nothing the registry has")

    def replace(match):
        name = match.group("name")
        if name not in wanted:
            return match.group(0)
        new = block(name, wanted[name])
        if new != match.group(0):
            problems.append(f"{path.name}: block {name!r} is out of date")
        return new

    text = BLOCK.sub(replace, text)
    if path == RECIPES_PAGE:
        names = unity_names()
        for r in recipes:
            if f"recipe:{r.id}" not in present:
                problems.append(f"{path.name}: no section for recipe {r.id!r}")
                text = text.rstrip() + "\n\n" + _new_section(r, names) + "\n"
    else:
        for name in sorted(set(wanted) - present):
            problems.append(f"{path.name}: no block {name!r}")
    return text, problems


def update(check: bool = False, registry=None) -> list[str]:
    """Rewrite (or with ``check`` only compare) every generated block; returns the problems found."""
    registry = registry or _registry()
    recipes = registry.recipes()
    problems = []
    for path, wanted in blocks_of(recipes).items():
        text = path.read_text(encoding="utf-8")
        new, found = render(path, text, wanted, recipes)
        problems += found
        if not check and new != text:
            path.write_text(new, encoding="utf-8")
    return problems


def _parser():
    parser = Parser(prog="docs.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="change nothing; exit 1 if a block is out of date")
    return parser


def main(argv=None) -> int:
    try:
        args = _parser().parse_args(argv)
    except ArgumentError as exc:
        print(f"docs.py: error: {exc}", file=sys.stderr)
        return 2
    problems = update(check=args.check)
    for line in problems:
        print(("docs.py: error: " if args.check else "docs.py: updated: ") + line,
              file=sys.stderr if args.check else sys.stdout)
    if args.check and problems:
        print("docs.py: run scripts/docs.py to rewrite them", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    run_main(main, "docs.py")
