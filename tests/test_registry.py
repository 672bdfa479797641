"""Pure-Python tier: the registry, parameter checks and group specs, read from the repository without bpy and
without building or installing the extension."""

import json
import subprocess
import sys

import pytest

from conftest import RECIPE_IDS, ROOT


def test_every_recipe_is_complete(source):
    assert RECIPE_IDS and [r.id for r in source.recipes()] == RECIPE_IDS
    for r in source.recipes():
        assert r.title and r.chapter and r.description and set(r.engines) <= set(source.ENGINES)
        assert r.target in source.TARGETS
        for p in r.params:
            assert p.coerce(p.default) == p.default or p.type == "PATH", p.id
            assert p.description, f"{r.id}.{p.id} has no tooltip"
        assert r.resolve() == {p.id: p.default for p in r.params}


@pytest.mark.parametrize("recipe_id", RECIPE_IDS)
def test_parameters_come_from_the_groups_inputs(source, recipe_id):
    """One source of truth: a parameter that sets a group input has that input's name, default and range."""
    recipe = source.get(recipe_id)
    if not recipe.specs:
        pytest.skip("no node group")
    main = recipe.groups()[0]
    inputs = {s.name: s for spec in recipe.groups()[:recipe.param_groups] for s in spec.inputs}
    for p in recipe.params:
        if p.socket is None:
            continue
        sock = inputs[p.socket]
        assert (p.name, p.min, p.max, p.description) == (sock.name, sock.min, sock.max, sock.description)
        default = sock.default[:3] if p.type == "COLOR" else sock.default
        assert p.default == pytest.approx(default)
    assert recipe.groups() is not recipe.groups() and recipe.groups()[0] is main  # specs are made once


@pytest.mark.parametrize("recipe_id", RECIPE_IDS)
@pytest.mark.parametrize("bad", ["nan", "inf", "-inf", float("nan"), float("inf")])
def test_numbers_refuse_nan_and_infinity(source, recipe_id, bad):
    numeric = [p for p in source.get(recipe_id).params if p.type in ("INT", "FLOAT")]
    for p in numeric:
        with pytest.raises(ValueError, match=p.id):
            p.coerce(bad)
    for p in [p for p in source.get(recipe_id).params if p.type in ("COLOR", "VECTOR")]:
        with pytest.raises(ValueError, match=p.id):
            p.coerce((bad, 0, 0) if isinstance(bad, float) else f"{bad},0,0")


@pytest.mark.parametrize(
    "recipe, values, message",
    [
        ("toon_simple", {"shades": "2.5"}, "integer"),
        ("toon_simple", {"shades": 99}, "between 1 and 32"),
        ("toon_simple", {"steps": 3}, "choices: shades"),
        ("outline_hull", {"thickness": -1}, "between"),
        ("outline_hull", {"color": "1,0"}, "three values"),
        ("outline_hull", {"color": "#zz0000"}, "R,G,B"),
        ("toon_ramp", {"bands": "0:#202030,0.8:#808080,0.45:#ffffff"}, "positions must increase"),
    ],
)
def test_bad_values_are_refused_with_the_reason(source, recipe, values, message):
    with pytest.raises((KeyError, ValueError), match=message):
        source.get(recipe).resolve(values)


def test_text_values_from_the_cli(source):
    outline = source.get("outline_hull")
    assert outline.resolve({"color": "1,0.5,0"})["color"] == (1.0, 0.5, 0.0)
    assert outline.resolve({"color": "#FF0000"})["color"] == pytest.approx((1.0, 0.0, 0.0))
    grey = outline.resolve({"color": "#808080"})["color"]  # sRGB 128 is linear 0.216
    assert grey[0] == pytest.approx(0.2158, abs=1e-3)
    assert source.get("toon_simple").resolve({"shades": "7"})["shades"] == 7


def test_enum_path_object_and_string_parameters(source, tmp_path):
    Param = source.Param
    look = Param("look", "Look", "ENUM", "day", choices=(("day", "Day", ""), ("night", "Night", "")),
                 description="Scenario")
    assert look.coerce("NIGHT") == "night" and look.coerce("Day") == "day"
    with pytest.raises(ValueError, match="one of day, night"):
        look.coerce("dusk")
    lut = Param("lut", "LUT", "PATH", "", extensions=(".cube", ".png"), description="Strip or .cube file")
    cube = tmp_path / "grade.cube"
    cube.write_text("LUT_3D_SIZE 2\n")
    assert lut.coerce(str(cube)) == str(cube) and lut.coerce("") == ""
    assert lut.coerce("//grade.cube", base_dir=str(tmp_path)) == str(cube)
    with pytest.raises(ValueError, match="save the file first"):
        lut.coerce("//grade.cube")
    with pytest.raises(ValueError, match="no file at"):
        lut.coerce(str(tmp_path / "missing.cube"))
    with pytest.raises(ValueError, match=r"\.cube or \.png"):
        lut.coerce(str(tmp_path))
    bed = Param("bed", "Bed", "OBJECT", "", object_types=("MESH",), description="Bed mesh")
    assert bed.coerce(" Ground ") == "Ground"
    with pytest.raises(ValueError, match="one line"):
        bed.coerce("a\nb")
    name = Param("label", "Label", "STRING", "x", description="Text")
    assert name.coerce("Hello") == "Hello"
    described = look.describe()
    assert described["choices"] == ["day", "night"] and described["type"] == "enum"
    with pytest.raises(TypeError, match="not one of its choices"):
        Param("bad", "Bad", "ENUM", "x", choices=(("a", "A", ""),))


def test_unknown_recipe_names_the_choices(source):
    with pytest.raises(KeyError, match=", ".join(RECIPE_IDS)):
        source.get("sobel")


def test_registry_specs_and_recipes_load_without_bpy():
    """The CLI and tools read recipes and specs without Blender: no bpy import on the way, and none of the
    recipes' implementations (addon/impl) loaded."""
    script = f"""
import builtins, json, sys
real = builtins.__import__
def guard(name, *a, **k):
    if name.split(".")[0] == "bpy":
        raise ImportError("bpy imported while loading recipes")
    return real(name, *a, **k)
builtins.__import__ = guard
sys.path.insert(0, {str(ROOT / "scripts")!r})
import _package
from importlib import import_module
pkg = _package.load()
registry = import_module(pkg.__name__ + ".addon").load()
for recipe in registry.recipes():
    recipe.resolve()
print(json.dumps([[r.id, len(r.params), [s.name for s in r.groups()]] for r in registry.recipes()]))
print(json.dumps(sorted(m for m in sys.modules if ".addon.impl" in m)))
"""
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr[-2000:]
    listed, loaded = (json.loads(line) for line in run.stdout.splitlines()[-2:])
    assert [row[0] for row in listed] == RECIPE_IDS
    assert loaded == []



@pytest.mark.parametrize("recipe_id", RECIPE_IDS)
def test_every_parameter_refuses_out_of_range_and_wrong_types(source, recipe_id, tmp_path):
    """Each parameter kind, for every recipe: out of range, the wrong type, a missing file, an unknown choice,
    each refused naming the parameter (what the CLI's --set and scripts hand in)."""
    for p in source.get(recipe_id).params:
        bad = {"INT": ["abc", 2.5, [1]], "FLOAT": ["abc", None, [1.0]], "BOOL": ["maybe", "2"],
               "COLOR": ["red", (1, 0), (2, 0, 0)], "VECTOR": ["up", (1, 0), "1,2", ("a", 0, 0)],
               "ENUM": ["NO_SUCH_CHOICE", 3],
               "PATH": [str(tmp_path / "no_folder" / "missing.png"), 7], "OBJECT": [7], "COLLECTION": [7],
               "STRING": [7, "a\nb"]}[p.type]
        if p.type in ("INT", "FLOAT"):
            bad += [v for v in (p.min - 1 if p.min is not None else None, p.max + 1 if p.max is not None else None)
                    if v is not None]
        if p.type == "PATH" and p.extensions:
            wrong = tmp_path / "file.wrong"
            wrong.write_text("x")
            bad.append(str(wrong))
        for value in bad:
            with pytest.raises(ValueError, match=p.id):
                p.coerce(value)


def _compositor_recipes(source):
    return [r for r in source.recipes() if r.specs and r.groups()[0].tree_type == "CompositorNodeTree"]


def test_inputs_to_link_are_never_parameters(source):
    """Render passes, images, coordinates (inputs with hide_value) and a compositor group's chain input are
    linked, not set: no recipe has a parameter for one, whatever its skip says."""
    assert _compositor_recipes(source)
    for r in source.recipes():
        linked = [s.name for spec in r.groups()[:r.param_groups] for s in spec.linked_inputs()]
        sockets = [p.socket for p in r.params if p.socket]
        assert not set(linked) & set(sockets), r.id
    for r in _compositor_recipes(source):
        spec = r.groups()[0]
        assert spec.linked_inputs()[0] is spec.inputs[0]  # the chain's Image
        assert not {source.snake(s.name) for s in spec.linked_inputs()} & {p.id for p in r.params}, r.id


def test_a_pass_input_is_no_parameter_by_rule(source):
    spec_module = sys.modules[source.__name__.rpartition(".addon")[0] + ".node_groups.spec"]
    Socket, GroupSpec = spec_module.Socket, spec_module.GroupSpec

    def group():
        return GroupSpec("Test Pass", "CompositorNodeTree", 1, inputs=[
            Socket("Image", "COLOR", default=(0, 0, 0, 1)),
            Socket("Depth", "FLOAT", default=0.0, hide_value=True, description="The Depth pass"),
            Socket("Tint", "COLOR", default=(1, 1, 1, 1), hide_value=True),
            Socket("Strength", "FLOAT", default=0.5, min=0.0, max=1.0, description="How much")])

    recipe = source.Recipe("test_pass", "Pass", "Test", "Reads a pass", ("cycles",), impl="none", specs=(group,),
                           target="SCENE")
    assert [p.id for p in recipe.params] == ["strength"]
    assert [s.name for s in group().value_inputs()] == ["Strength"]
    shader = GroupSpec("Test Shader", "ShaderNodeTree", 1, inputs=[Socket("Image", "COLOR", default=(0, 0, 0, 1))])
    assert [s.name for s in shader.linked_inputs()] == []  # only a compositor group's first input is the chain's


def test_the_cli_lists_no_pass_input():
    run = subprocess.run([sys.executable, str(ROOT / "scripts" / "render.py"), "--list", "--json"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    listed = {r["id"]: [p["id"] for p in r["parameters"]] for r in json.loads(run.stdout)}
    passes = {"image", "occlusion", "depth", "normal", "diffuse_direct", "diffuse_color", "glossy_direct",
              "glossy_color", "emission", "lookup_texture", "without_see_through", "mask"}
    for rid in ("outline_sobel", "lut_grading", "ssao", "stencil_xray"):
        assert listed[rid] and not passes & set(listed[rid]), (rid, listed[rid])


def test_recipes_keep_their_order_whichever_declaration_loads_first():
    """A recipe's tools import its declaration alone when the add-on is enabled; the registry then loads the
    rest when first asked, in the declarations' order, with a script's own recipe after them."""
    script = f"""
import json, sys
sys.path.insert(0, {str(ROOT / "scripts")!r})
import _package
from importlib import import_module
pkg = _package.load()
import_module(pkg.__name__ + ".addon.recipes.terrain")
import_module(pkg.__name__ + ".addon.recipes.decal")
registry = import_module(pkg.__name__ + ".addon.registry")
early = [r.id for r in registry.registered()]
mine = registry.register_recipe(registry.Recipe("mine", "Mine", "Test", "A script's own", ("cycles",), impl="x"))
print(json.dumps([early, registry.loaded(), [r.id for r in registry.recipes()], [r.id for r in registry.declared()]]))
"""
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr[-2000:]
    early, loaded, listed, declared = json.loads(run.stdout.splitlines()[-1])
    assert early == ["terrain_heightmap", "decal"] and not loaded  # nothing more was imported
    assert listed == RECIPE_IDS + ["mine"] and declared == RECIPE_IDS
