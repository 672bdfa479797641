"""The README and docs/ stay true by construction (pure Python, no bpy): what the registry knows is generated
(scripts/docs.py) and current, and what is written by hand names only recipes, parameters and counts the registry
has, links only to files that exist, and sources only files inside the repository."""

from __future__ import annotations

import re

import pytest

from conftest import ROOT

import docs

README = ROOT / "README.md"
PAGES = sorted((ROOT / "docs").glob("*.md"))
# performance.md records measurements of their day (counts of that day included): history, not a claim of now.
HAND_WRITTEN = [README] + [p for p in PAGES if p.name != "performance.md"]
NUMBERS = {"one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8, "nine": 9,
           "ten": 10, "eleven": 11, "twelve": 12, "thirteen": 13, "fourteen": 14, "fifteen": 15, "sixteen": 16,
           "seventeen": 17, "eighteen": 18, "nineteen": 19, "twenty": 20, "twenty-one": 21, "twenty-two": 22,
           "thirty": 30}


@pytest.fixture(scope="module")
def recipes(source):
    return source.recipes()


def _prose(path) -> str:
    """The page without its generated blocks, fenced code and HTML comments: what a person wrote and keeps true."""
    text = docs.BLOCK.sub("", path.read_text(encoding="utf-8"))
    text = re.sub(r"```.*?```", "", text, flags=re.S)
    return re.sub(r"<!--.*?-->", "", text, flags=re.S)


def _commands(path):
    """Every command line of the page's code (fenced blocks and inline code), continuation lines joined."""
    text = path.read_text(encoding="utf-8")
    chunks = re.findall(r"```\w*\n(.*?)```", text, re.S) + re.findall(r"`([^`\n]+)`", text)
    for chunk in chunks:
        for line in chunk.replace("\\\n", " ").splitlines():
            yield re.sub(r"(^|\s)#.*$", "", line)  # a comment is prose


def test_the_generated_blocks_are_current(source):
    assert docs.update(check=True, registry=source) == [], "run: python scripts/docs.py"


def test_the_readme_is_a_front_door():
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) < 250, f"README.md has {len(lines)} lines: details go to docs/, figures to docs/performance.md"
    headings = [line for line in lines if line.startswith("## ")]
    assert headings == ["## Gallery", "## Set up", "## Install in Blender", "## Using it", "## Recipes",
                        "## Blender versions", "## Documentation", "## Licence"], headings


def test_the_readme_indexes_every_page_of_docs():
    text = README.read_text(encoding="utf-8")
    linked = set(re.findall(r"\]\(docs/([\w.-]+\.md)\)", text))
    assert linked == {p.name for p in PAGES}, (linked ^ {p.name for p in PAGES})


def test_every_recipe_has_its_gallery_picture_and_a_technique_line(recipes):
    pictures = {p.stem for p in (ROOT / "docs" / "gallery").glob("*.jpg")}
    ids = {r.id for r in recipes}
    assert ids - pictures == set(), "no picture: run scripts/build_demos.py --recipes " + ",".join(ids - pictures)
    assert pictures - ids == set(), f"pictures of no recipe: {sorted(pictures - ids)}"
    for r in recipes:
        assert 0 < len(r.technique) <= 120, f"{r.id}: the technique is the README's one line (at most 120 characters)"


def test_recipes_page_sections_are_written(recipes):
    """Every recipe's section has its Unity original and Blender technique written (not the generator's stub)."""
    text = docs.RECIPES_PAGE.read_text(encoding="utf-8")
    assert "(to write)" not in text, "docs/recipes.md has a section still to write"
    for r in recipes:
        start = text.index(f"<!-- BEGIN generated:recipe:{r.id} -->")
        end = text.find("<!-- BEGIN generated:recipe:", start + 1)
        section = text[start:end if end > 0 else len(text)]
        assert "**Unity**:" in section and "**Blender**:" in section, r.id


@pytest.mark.parametrize("page", HAND_WRITTEN, ids=lambda p: p.name)
def test_commands_name_real_recipes_and_parameters(source, page):
    ids = {r.id for r in source.recipes()}
    example = {"rim_light"}  # the worked example of adding-a-recipe.md, which its own test builds
    for line in _commands(page):
        named = re.findall(r"--recipe[= ](\w+)", line) + re.findall(r"--recipes[= ]([\w,]+)", line)
        for rid in [rid for group in named for rid in group.split(",")]:
            assert rid in ids | example | {"ID"}, f"{page.name}: {line.strip()!r} names no recipe {rid!r}"
        recipe = re.search(r"--recipe[= ](\w+)", line)
        if recipe and recipe.group(1) in ids:
            params = {p.id for p in source.get(recipe.group(1)).params}
            for key in re.findall(r"--set[= ](\w+)=", line):
                assert key in params, f"{page.name}: {line.strip()!r}: {recipe.group(1)} has no parameter {key!r}"
        for rid in re.findall(r"\burp\.apply_(\w+)", line) + re.findall(r"\bscene\.urp\.(\w+)", line):
            assert rid in ids | example | {"id"} or rid.startswith("<"), f"{page.name}: {line.strip()!r}"


@pytest.fixture(scope="module")
def known_names(source):
    """Every name a page may put in backticks as an identifier: the registry's recipes, parameters and choices, and
    the identifiers of the repository's code and manifest."""
    names = set()
    for path in [*ROOT.glob("addon/**/*.py"), *ROOT.glob("node_groups/*.py"), *ROOT.glob("scripts/**/*.py"),
                 *ROOT.glob("tests/*.py"), ROOT / "compat.py", ROOT / "blender_manifest.toml"]:
        names |= set(re.findall(r"[A-Za-z_]\w*", path.read_text(encoding="utf-8")))
    for r in source.recipes():
        names |= {r.id} | {p.id for p in r.params} | {c[0].lower() for p in r.params for c in p.choices}
    return names


@pytest.mark.parametrize("page", HAND_WRITTEN, ids=lambda p: p.name)
def test_identifiers_in_prose_name_something_real(known_names, page):
    """A `snake_case` name in a page's prose is a parameter, recipe, choice or identifier that exists: a renamed or
    removed parameter cannot linger in the docs."""
    for name in re.findall(r"`([a-z][a-z0-9]*(?:_[a-z0-9]+)+)`", _prose(page)):
        assert name in known_names, f"{page.name} names `{name}`, which neither the registry nor the code has"


@pytest.mark.parametrize("page", HAND_WRITTEN, ids=lambda p: p.name)
def test_counts_of_recipes_are_the_registrys(recipes, page):
    words = "|".join(sorted(NUMBERS, key=len, reverse=True))
    for match in re.finditer(rf"\b(\d+|{words})\s+(recipes|demo scenes)\b", _prose(page), re.I):
        count = match.group(1).lower()
        count = int(count) if count.isdigit() else NUMBERS[count]
        assert count == len(recipes), (f"{page.name}: {match.group(0)!r}, but the registry has {len(recipes)}: "
                                       "say it without the count, or generate it (scripts/docs.py)")


@pytest.mark.parametrize("page", [README] + PAGES, ids=lambda p: p.name)
def test_links_reach_files_of_the_repository(page):
    for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text(encoding="utf-8")) + \
            re.findall(r'(?:src|href)="([^"#]+)"', page.read_text(encoding="utf-8")):
        if re.match(r"\w+://", target):
            continue
        assert (page.parent / target).exists(), f"{page.name} links to {target}, which is not in the repository"


def test_sources_are_inside_the_repository():
    """Comments cite docs/reference-values.md or the e-book's section: never a file a clone lacks, nor an issue."""
    code = [p for folder in ("addon", "node_groups", "scripts", "tests") for p in (ROOT / folder).rglob("*.py")]
    code += [ROOT / "compat.py", ROOT / "__init__.py"]
    for path in code:
        text = path.read_text(encoding="utf-8")
        if path.name == "test_docs.py":
            continue
        for pattern in (r"(?<![\w/-])REFERENCE\.md", r"\.\./shared/(?!flamenco)", r"\bissue \d+"):
            found = re.search(pattern, text)
            assert not found, f"{path.relative_to(ROOT)} cites {found.group(0)!r}: cite a file of the repository"
