"""The worked example of docs/adding-a-recipe.md builds and renders as written: its three files and its import line
go into a copy of the package, and the copy's registry, builder and demo do the rest."""

from __future__ import annotations

import importlib.util
import pathlib
import re
import shutil
import sys

import bpy
import numpy as np
import pytest

import helpers
from conftest import ROOT

PAGE = ROOT / "docs" / "adding-a-recipe.md"
CHECKLIST = "\n## The checklist of a finished recipe"
MODULE_LINE = re.compile(r'`"(\w+)"`, at the end of `MODULES` in\s+`addon/recipes/__init__.py`')


def _example() -> tuple[dict[str, str], str]:
    """{path: code} of the section's Python blocks that start with their file's path, and the module name the
    section says to add to ``MODULES``."""
    text = PAGE.read_text()
    section = text[:text.index(CHECKLIST)]
    blocks = {}
    for block in re.findall(r"```python\n(.*?)```", section, re.S):
        code = "\n".join(line[3:] if line.startswith("   ") else line for line in block.splitlines())
        first = code.splitlines()[0]
        if first.startswith("# ") and first.endswith(".py"):
            blocks[first[2:]] = code + "\n"
    match = MODULE_LINE.search(section)
    assert match, "docs/adding-a-recipe.md no longer says which name a new recipe adds to MODULES"
    return blocks, match.group(1)


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    """The package copied under another name, with the page's recipe added to it, imported."""
    blocks, module_name = _example()
    assert sorted(blocks) == ["addon/impl/rim.py", "addon/recipes/rim.py", "node_groups/rim.py"]
    root = tmp_path_factory.mktemp("example") / "urp_worked_example"
    shutil.copytree(ROOT, root, ignore=shutil.ignore_patterns(".*", "tests", "scripts", "requirements", "build",
                                                              "__pycache__", "*.png", "*.blend"))
    for path, code in blocks.items():
        assert not (root / path).exists(), f"{path} exists already: the example must add new files"
        (root / path).write_text(code)
    init = root / "addon" / "recipes" / "__init__.py"
    text = init.read_text()
    modules = re.search(r"^MODULES = \((.*?)\)", text, re.S | re.M)
    assert modules, "addon/recipes/__init__.py has no MODULES tuple"
    init.write_text(text[:modules.end(1)] + f', "{module_name}"' + text[modules.end(1):])
    spec = importlib.util.spec_from_file_location(root.name, root / "__init__.py",
                                                  submodule_search_locations=[str(root)])
    package = importlib.util.module_from_spec(spec)
    sys.modules[root.name] = package
    spec.loader.exec_module(package)
    yield importlib.import_module(f"{root.name}.addon")
    for name in [m for m in sys.modules if m == root.name or m.startswith(root.name + ".")]:
        del sys.modules[name]


def test_the_example_recipe_takes_its_parameters_from_its_group(example):
    recipe = example.load().get("rim_light")
    assert [p.id for p in recipe.params] == ["rim_color", "rim_strength", "ior"]
    assert recipe.param("rim_strength").default == 4.0 and recipe.param("ior").max == 10.0


def test_the_example_recipe_renders_a_rim_brighter_than_the_middle(example, fresh):
    registry = example.load()
    applying = importlib.import_module(f"{example.__name__}.applying")
    recipe = registry.get("rim_light")
    scene = fresh
    applying.build_demo(recipe, scene, recipe.resolve())
    sphere = bpy.data.objects["Sphere"]
    assert sphere.active_material.node_tree.nodes["URP"].node_tree.name == "URP Rim Light"
    # The sphere alone, filling an orthographic view from the front: its edge faces away from the camera.
    for ob in [ob for ob in scene.objects if ob.type == "MESH" and ob is not sphere]:
        ob.hide_render = True
    helpers.black_world(scene)
    helpers.ortho_camera(scene, (sphere.location.x, -10, sphere.location.z), (np.pi / 2, 0, 0), 2.2)
    helpers.setup(scene, 44, 44)
    lit = helpers.render(scene, "cycles", samples=8, name="readme_rim")[..., :3]
    applying.apply_recipe(recipe, scene, [sphere], recipe.resolve({"rim_strength": 0.0}))
    plain = helpers.render(scene, "cycles", samples=8, name="readme_plain")[..., :3]
    rim = lit - plain  # the emitted rim alone
    yy, xx = np.mgrid[:44, :44]
    r = np.hypot(xx - 21.5, yy - 21.5) / 20.0  # 1 at the sphere's outline
    edge, middle = rim[(r > 0.8) & (r < 0.97)], rim[r < 0.4]
    # Facing the camera the rim is Fresnel's reflectance at normal incidence, ((n - 1) / (n + 1))², times the
    # strength and the colour; towards the outline it climbs to several times that.
    params = recipe.resolve()
    facing = ((params["ior"] - 1) / (params["ior"] + 1)) ** 2 * params["rim_strength"] * np.array(params["rim_color"])
    assert middle.mean(0) == pytest.approx(facing, rel=0.15, abs=0.005), (middle.mean(0), facing)
    assert edge[..., 0].mean() > 3 * middle[..., 0].mean(), (edge.mean(0), middle.mean(0))
    assert edge[..., 0].mean() > 2 * edge[..., 2].mean(), "the rim is not the Rim Color (orange)"
