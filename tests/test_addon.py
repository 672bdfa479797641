"""The installed add-on as a Blender user meets it: clean enable/disable, operators that refuse bad input."""

import json
import os
import pathlib
import re
import subprocess
import sys

import addon_utils
import bpy
import pytest

import helpers
from conftest import MODULE


def _footprint():
    types = {name for name in dir(bpy.types) if "urp" in name.lower()}
    props = {name for name in ("urp",) if hasattr(bpy.types.Scene, name) or hasattr(bpy.types.Object, name)}
    handlers = {name: len(getattr(bpy.app.handlers, name)) for name in dir(bpy.app.handlers)
                if not name.startswith("_") and isinstance(getattr(bpy.app.handlers, name), list)}
    menus = (len(bpy.types.VIEW3D_MT_add._dyn_ui_initialize()), len(bpy.types.NODE_MT_add._dyn_ui_initialize()))
    return types, props, handlers, menus


def _data_counts():
    return {name: len(getattr(bpy.data, name)) for name in dir(bpy.data)
            if isinstance(getattr(bpy.data, name, None), bpy.types.bpy_prop_collection)}


def test_enable_disable_twice_leaves_nothing_behind(fresh):
    addon_utils.disable(MODULE, default_set=True)
    clean = _footprint()
    assert not clean[0] and not clean[1], clean
    for _ in range(2):
        addon_utils.enable(MODULE, default_set=True)
        assert hasattr(bpy.types.Scene, "urp") and hasattr(bpy.ops.urp, "apply_toon_simple")
        addon_utils.disable(MODULE, default_set=True)
        assert _footprint() == clean
    addon_utils.enable(MODULE, default_set=True)


def test_enabling_adds_no_data_to_the_open_file(fresh):
    addon_utils.disable(MODULE, default_set=True)
    before = _data_counts()
    addon_utils.enable(MODULE, default_set=True)
    assert _data_counts() == before


def test_enabling_imports_no_numpy_numba_or_colour_science(urp, extension_zip, tmp_path):
    # bpy itself may import numpy, so record the imports the add-on's own modules make.
    script = f"""
import builtins, os, sys
os.environ["BLENDER_USER_RESOURCES"] = {str(tmp_path)!r}
import bpy, addon_utils
bpy.ops.extensions.package_install_files(filepath={str(extension_zip)!r}, repo="user_default",
                                         enable_on_install=False)
heavy = []
real_import = builtins.__import__
def spy(name, globals=None, locals=None, fromlist=(), level=0):
    caller = (globals or {{}}).get("__name__", "")
    if caller.startswith({MODULE!r}) and name.split(".")[0] in ("numpy", "colour", "OpenImageIO", "numba"):
        heavy.append((caller, name))
    return real_import(name, globals, locals, fromlist, level)
builtins.__import__ = spy
addon_utils.enable({MODULE!r}, default_set=True)
builtins.__import__ = real_import
assert hasattr(bpy.types.Scene, "urp"), "not enabled"
print("HEAVY", heavy, "numba" in sys.modules, "llvmlite" in sys.modules)
"""
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "HEAVY [] False False" in run.stdout, run.stdout[-2000:]


def test_apply_operator_needs_a_selected_mesh(fresh):
    scene = fresh
    helpers.sun(scene, (0.5, 0, 0))
    assert not bpy.ops.urp.apply_toon_simple.poll()
    ob = helpers.mesh_object(scene, "Ball", "sphere", color=(1, 0, 0))
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob
    assert bpy.ops.urp.apply_toon_simple.poll()


def test_apply_without_a_sun_reports_and_changes_nothing(fresh):
    scene = fresh
    ob = helpers.mesh_object(scene, "Ball", "sphere", color=(1, 0, 0))
    ob.select_set(True)
    materials = set(bpy.data.materials.keys())
    with pytest.raises(RuntimeError, match="no Sun light"):
        bpy.ops.urp.apply_toon_simple()
    assert set(bpy.data.materials.keys()) == materials and ob.active_material.name == "Ball"
    assert not bpy.data.node_groups


def test_bad_ramp_thresholds_report_and_change_nothing(fresh):
    scene = fresh
    helpers.sun(scene, (0.5, 0, 0))
    ob = helpers.mesh_object(scene, "Ball", "sphere", color=(1, 0, 0))
    ob.select_set(True)
    with pytest.raises(RuntimeError, match="positions must increase"):
        bpy.ops.urp.apply_toon_ramp(bands="0:#202030,0.8:#808080,0.45:#ffffff")
    assert ob.active_material.name == "Ball" and not bpy.data.node_groups


def test_apply_keeps_the_original_material_and_reapplying_reuses_one(fresh):
    scene = fresh
    helpers.sun(scene, (0.5, 0, 0))
    ob = helpers.mesh_object(scene, "Ball", "sphere", color=(1, 0, 0))
    ob.select_set(True)
    assert bpy.ops.urp.apply_toon_simple(shades=4) == {"FINISHED"}
    assert bpy.ops.urp.apply_toon_simple(shades=5) == {"FINISHED"}
    assert bpy.ops.urp.apply_toon_ramp() == {"FINISHED"}
    toon = [m.name for m in bpy.data.materials if m.get("urp_recipe")]
    assert sorted(toon) == ["Ball (URP Toon Ramp)", "Ball (URP Toon Simple)"]
    assert ob.active_material.name == "Ball (URP Toon Ramp)"
    # The red base colour carried over; the original material is still there for a later re-apply.
    node = ob.active_material.node_tree.nodes["URP"]
    assert tuple(node.inputs["Base Color"].default_value)[:3] == pytest.approx((1, 0, 0))
    assert "Ball" in bpy.data.materials


def test_create_demo_scene_adds_a_scene_and_keeps_the_current_one(fresh):
    scene = fresh
    marker = helpers.mesh_object(scene, "Mine", "cube")
    assert bpy.ops.urp.create_demo_scene(recipe="outline_hull") == {"FINISHED"}
    assert "Mine" in scene.objects and len(bpy.data.scenes) == 2
    demo = next(s for s in bpy.data.scenes if s != scene)
    meshes = [ob for ob in demo.objects if ob.type == "MESH"]
    assert len(meshes) == 4 and demo.camera is not None
    assert sum(1 for ob in meshes if "URP Outline" in ob.modifiers) == 3


def test_installing_puts_numba_beside_the_extension(urp):
    """Blender installs the zip's wheels into the extensions' own site-packages, where the add-on imports them."""
    sandbox = pathlib.Path(os.environ["BLENDER_USER_RESOURCES"])
    found = {p.parent.name for p in sandbox.rglob("site-packages/*/__init__.py")}
    assert {"numba", "llvmlite"} <= found, found


def test_package_holds_only_the_extension(extension_zip):
    import zipfile

    names = zipfile.ZipFile(extension_zip).namelist()
    top = {name.split("/")[0] for name in names}
    assert top <= {"blender_manifest.toml", "__init__.py", "addon", "node_groups", "README.md", "LICENSE", "compat.py",
                   "wheels"}, top
    # numba and the llvmlite it needs, for this platform only, once per supported Python (3.11 for 4.5, 3.13 for
    # 5.2 and 5.3: Blender installs those of its own); numpy is Blender's own.
    wheels = sorted(name.split("/")[1] for name in names if name.startswith("wheels/"))
    assert sorted(w.split("-")[0] for w in wheels) == ["llvmlite", "llvmlite", "numba", "numba"], wheels
    assert {w.split("-")[2] for w in wheels} == {"cp311", "cp313"}, wheels
    assert {"addon/registry.py", "node_groups/builder.py", "blender_manifest.toml"} <= set(names)
    assert not any(name.endswith(".pyc") or "__pycache__" in name for name in names)


def test_manifest_asks_for_file_access_and_uses_blenders_tags(extension_zip):
    """The platform's moderation rules: an add-on that writes files says so in [permissions]; tags come from this
    Blender's own list; the zip's manifest is the repository's."""
    import tomllib
    import zipfile

    from _bpy_internal.extensions import tags

    manifest = tomllib.loads(zipfile.ZipFile(extension_zip).read("blender_manifest.toml").decode())
    assert set(manifest["permissions"]) == {"files"}, manifest.get("permissions")
    reason = manifest["permissions"]["files"]
    assert len(reason) <= 64 and reason[-1].isalnum(), reason  # Blender's own rule for a permission's reason
    assert set(manifest["tags"]) <= tags.addons, set(manifest["tags"]) - tags.addons
    assert {"Compositing", "Geometry Nodes", "Physics"} <= set(manifest["tags"])


def test_blenders_own_build_of_the_repository_holds_only_the_extension(extension_zip, tmp_path):
    """The README's wheel-less build (Blender's tool on the repository), after the wheels have been fetched into
    build/: the zip leaves the wheel cache, the tests and the scripts out."""
    import zipfile

    from conftest import ROOT, blender_ext_cli

    run = subprocess.run([sys.executable, str(blender_ext_cli()), "build", "--source-dir", str(ROOT),
                          "--output-dir", str(tmp_path)], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    (zip_path,) = tmp_path.glob("*.zip")
    top = {name.split("/")[0] for name in zipfile.ZipFile(zip_path).namelist()}
    assert top <= {"blender_manifest.toml", "__init__.py", "addon", "node_groups", "README.md", "LICENSE",
                   "compat.py"}, top
    assert (ROOT / "build" / "wheels").is_dir()  # the fetched wheels were there to leave out


def _ball_with_sun(scene):
    helpers.sun(scene, (0.5, 0, 0))
    ob = helpers.mesh_object(scene, "Ball", "sphere", color=(1, 0, 0))
    ob.select_set(True)
    return ob


def _refusal(recipe, pid, value):
    """Param.coerce's message for the value: what the CLI prints."""
    with pytest.raises(ValueError) as refused:
        recipe.param(pid).coerce(value)
    return str(refused.value)


@pytest.mark.parametrize("recipe_id, pid, value", [("toon_simple", "shades", 1000), ("toon_simple", "shades", 0),
                                                   ("outline_hull", "thickness", 11.0), ("particles", "count", 0)])
def test_operator_values_out_of_range_are_refused_not_clamped(fresh, registry, recipe_id, pid, value):
    ob = _ball_with_sun(fresh)
    recipe = registry.get(recipe_id)
    message = _refusal(recipe, pid, value)
    prop = getattr(bpy.ops.urp, "apply_" + recipe_id).get_rna_type().properties[pid]
    param = recipe.param(pid)
    assert (prop.soft_min, prop.soft_max) == pytest.approx((param.min, param.max))
    assert prop.hard_min < param.min and prop.hard_max > param.max  # Blender clamps nothing the add-on checks
    before = _data_counts()
    with pytest.raises(RuntimeError, match=re.escape(message)):
        getattr(bpy.ops.urp, "apply_" + recipe_id)(**{pid: value})
    assert _data_counts() == before and ob.active_material.name == "Ball" and not bpy.data.node_groups


def test_sidebar_values_out_of_range_are_kept_and_refused_where_they_are_read(fresh, registry, urp):
    import importlib

    properties = importlib.import_module(urp.__name__ + ".addon.properties")
    settings = fresh.urp.toon_simple
    settings.shades = 1000
    assert settings.shades == 1000  # not clamped to 32 without a word
    message = _refusal(registry.get("toon_simple"), "shades", 1000)
    with pytest.raises(ValueError, match=message):  # what the panel's Apply, Bake and the farm read
        properties.scene_params(bpy.context, registry.get("toon_simple"))
    scenes = len(bpy.data.scenes)
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.urp.create_demo_scene(recipe="toon_simple")  # the demo takes the sidebar's values
    assert len(bpy.data.scenes) == scenes and not bpy.data.node_groups
    settings.shades = 4
    assert properties.scene_params(bpy.context, registry.get("toon_simple"))["shades"] == 4


def test_a_pass_input_without_hide_value_is_a_declaration_error(urp, registry, spec):
    import importlib

    kinds = importlib.import_module(urp.__name__ + ".addon.kinds")

    def group(hidden):
        return lambda: spec.GroupSpec("Test Pass Group", "CompositorNodeTree", 1, inputs=[
            spec.Socket("Image", "COLOR", default=(0, 0, 0, 1)),
            spec.Socket("Depth", "FLOAT", default=0.0, hide_value=hidden)])

    for hidden in (True, False):
        recipe = registry.Recipe("test_pass", "Pass", "Test", "Reads a pass", ("cycles",), impl="none",
                                 specs=(group(hidden),), target="SCENE")
        make = lambda: kinds.compositor_stage(recipe, "ambient_occlusion", passes={"Depth": "Depth"},  # noqa: E731
                                              build_demo=lambda scene, params: None)
        if hidden:
            assert make().clear is not None and [p.id for p in recipe.params] == []
        else:
            with pytest.raises(TypeError, match="hide_value"):
                make()
    for recipe in registry.recipes():  # every compositor recipe's passes and images are inputs to link
        assert recipe.hooks is not None


CATALOGUE_SCRIPT = """
import json, os, sys, time
os.environ["BLENDER_USER_RESOURCES"] = {user!r}
import bpy, addon_utils
bpy.ops.extensions.package_install_files(filepath={zip!r}, repo="user_default", enable_on_install=False)
M = {module!r}
def fresh_start():  # as in a new Blender: none of our modules imported
    for name in [m for m in sys.modules if m == M or m.startswith(M + ".")]:
        del sys.modules[name]
    addon_utils.enable(M, default_set=True)
    return sorted(m[len(M):] for m in sys.modules if m.startswith(M + "."))
out = {{}}
addon_utils.enable(M, default_set=True)  # the first start writes the catalogue
catalogue = sys.modules[M + ".addon.catalogue"]
registry = sys.modules[M + ".addon.registry"]
path = os.path.join(catalogue.folder(), catalogue.FILE)
out["declared"] = [catalogue.entry_data(r) for r in registry.declared()]
out["written"] = [{{**r, "params": json.loads(r["params"])}} for r in catalogue.read(path)]  # params: JSON text
addon_utils.disable(M, default_set=True)
out["modules"] = fresh_start()
out["ops"] = sorted(n for n in dir(bpy.ops.urp) if n.startswith("apply_"))
out["shades"] = [bpy.ops.urp.apply_toon_simple.get_rna_type().properties["shades"].soft_max,
                 bpy.types.Scene.bl_rna.properties["urp"].fixed_type.properties["toon_simple"].fixed_type
                 .properties["shades"].soft_max]
bpy.ops.object.light_add(type="SUN")
bpy.ops.mesh.primitive_cube_add()
out["apply"] = list(bpy.ops.urp.apply_toon_simple(shades=4))  # the declaration loads now, on first use
out["loaded_after_apply"] = M + ".addon.recipes.toon" in sys.modules
addon_utils.disable(M, default_set=True)
with open(path, "w") as f:
    f.write("{{not json")
fresh_start()
catalogue = sys.modules[M + ".addon.catalogue"]
out["junk_rewritten"] = catalogue.read(path) is not None
out["junk_ops"] = len([n for n in dir(bpy.ops.urp) if n.startswith("apply_")])
addon_utils.disable(M, default_set=True)
toon = os.path.join(os.path.dirname(sys.modules[M].__file__), "addon", "recipes", "toon.py")
before = json.load(open(path))["key"]
stat = os.stat(toon)
os.utime(toon, ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))  # an updated declaration
fresh_start()
out["stale_rebuilt"] = json.load(open(path))["key"] != before
addon_utils.disable(M, default_set=True)
print("OUT" + json.dumps(out))
"""


def test_enabling_registers_from_the_catalogue_without_importing_declarations(urp, extension_zip, tmp_path):
    """A start after the first registers every recipe's settings, operators and panels from the cached
    catalogue: no declaration is imported (the recipes' tools look theirs up when they run), a recipe loads when
    first used, and a junk or stale catalogue is rebuilt."""
    script = CATALOGUE_SCRIPT.format(user=str(tmp_path), zip=str(extension_zip), module=MODULE)
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    out = json.loads(next(line for line in run.stdout.splitlines() if line.startswith("OUT"))[3:])
    assert out["written"] == out["declared"] and len(out["declared"]) >= 20
    ids = [e["id"] for e in out["declared"]]
    assert out["ops"] == sorted("apply_" + rid for rid in ids)
    declarations = {m for m in out["modules"] if m.startswith(".addon.recipes.")}  # the tools' neither
    assert not declarations, declarations
    assert ".node_groups.toon" not in out["modules"] and ".addon.farm" not in out["modules"]
    # Nor the registry, the node-group specs and builder, applying or the asset library: loaded on first use.
    heavy = {".addon.registry", ".node_groups.spec", ".node_groups.builder", ".addon.applying", ".addon.assets"}
    assert not heavy & set(out["modules"]), heavy & set(out["modules"])
    assert out["shades"] == [32, 32]
    assert out["apply"] == ["FINISHED"] and out["loaded_after_apply"]
    assert out["junk_rewritten"] and out["junk_ops"] == len(ids)
    assert out["stale_rebuilt"]


def test_a_file_system_refusal_during_apply_is_one_line(fresh, registry, urp):
    import importlib

    operators = importlib.import_module(urp.__name__ + ".addon.operators")

    def apply(scene, objects, params):
        raise OSError(28, "No space left on device", "/full/disk/out.png")

    recipe = registry.Recipe("test_full_disk", "Full Disk", "Test", "Writes a file", ("cycles",), target="SCENE",
                             impl=registry.Hooks(apply, lambda scene, params: None))
    cls = operators.apply_operator_class(recipe)
    bpy.utils.register_class(cls)
    try:
        with pytest.raises(RuntimeError, match="cannot write /full/disk/out.png: No space left on device") as refused:
            bpy.ops.urp.apply_test_full_disk()
        assert "Traceback" not in str(refused.value)
    finally:
        bpy.utils.unregister_class(cls)


LAZY_SCRIPT = """
import json, os, sys
os.environ["BLENDER_USER_RESOURCES"] = {user!r}
os.environ["URP_COOKBOOK_LAZY"] = "1"  # the interactive Blender's way, in this background process
import bpy, addon_utils
bpy.ops.extensions.package_install_files(filepath={zip!r}, repo="user_default", enable_on_install=False)
M = {module!r}
def fresh_start():
    for name in [m for m in sys.modules if m == M or m.startswith(M + ".")]:
        del sys.modules[name]
    addon_utils.enable(M, default_set=True)
    return sys.modules[M + ".addon.ui"]
def ops():
    return sorted(n[len("apply_"):] for n in dir(bpy.ops.urp) if n.startswith("apply_"))
class Layout:  # a UILayout's stand-in: records labels and props; only the section named OPEN is open
    def __init__(self, log): self.log = log
    def __getattr__(self, name):
        if name == "panel":
            return lambda idname, **k: (self, self if idname == "urp_" + OPEN else None)
        if name in ("row", "column", "box"):
            return lambda *a, **k: self
        return lambda *a, **k: self.log.append((name, a[1] if name == "prop" else k.get("text"))) or Dummy()
    def __setattr__(self, name, value):
        if name == "log": object.__setattr__(self, name, value)
class Dummy:
    def __setattr__(self, name, value): pass
def draw():
    log = []
    bpy.types.VIEW3D_PT_urp.draw(type("P", (), {{"layout": Layout(log)}})(), bpy.context)
    return log
out = {{}}
addon_utils.enable(M, default_set=True)  # the first start writes the catalogue
addon_utils.disable(M, default_set=True)
ui = fresh_start()
out["ops"] = ops()
out["registry"] = M + ".addon.registry" in sys.modules
scene = bpy.context.scene
scene.urp.toon_simple.shades = 5  # first use of the recipe's settings: registered now
out["shades"] = scene.urp.toon_simple.shades
path = os.path.join({user!r}, "settings.blend")
bpy.ops.wm.save_as_mainfile(filepath=path)
addon_utils.disable(M, default_set=True)
out["left"] = [n for n in dir(bpy.types) if "urp" in n.lower()]
ui = fresh_start()
bpy.ops.wm.open_mainfile(filepath=path)
out["reopened"] = bpy.context.scene.urp.toon_simple.shades
OPEN = "outline_hull"
out["first"] = draw()
out["loading"] = ui._REQUESTED.get(OPEN) is not None
ui._load_requested()  # what the timer the draw asked for does
out["after_timer"] = ops()
out["open"] = draw()
while ui._load_rest() is not None:  # the idle timer, tick after tick
    pass
out["all"] = ops()
bpy.ops.object.light_add(type="SUN")
bpy.ops.mesh.primitive_cube_add()
out["apply"] = list(bpy.ops.urp.apply_toon_ramp())
addon_utils.disable(M, default_set=True)
print("OUT" + json.dumps(out))
"""


def test_an_interactive_enable_registers_each_recipe_when_first_used(urp, extension_zip, tmp_path, registry):
    """In an interactive Blender (here URP_COOKBOOK_LAZY=1) enabling registers no recipe's settings or operator:
    a recipe's settings when first read, its section's classes when it first opens (from a timer), the rest from
    the idle timer; a file saved with a recipe's settings reopens with them."""
    script = LAZY_SCRIPT.format(user=str(tmp_path), zip=str(extension_zip), module=MODULE)
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    out = json.loads(next(line for line in run.stdout.splitlines() if line.startswith("OUT"))[3:])
    ids = [r.id for r in registry.recipes()]
    assert out["ops"] == [] and not out["registry"]
    assert out["shades"] == 5 and out["left"] == [] and out["reopened"] == 5
    titles = [text for kind, text in out["first"] if kind == "label" and text != "Loading..."][1:]
    assert titles == [r.title for r in registry.recipes()]  # every section's header
    assert ["label", "Loading..."] in out["first"] and out["loading"]  # the open one, not registered yet
    assert out["after_timer"] == ["outline_hull"]
    hull = registry.get("outline_hull")
    assert [name for kind, name in out["open"] if kind == "prop"] == [p.id for p in hull.params]
    assert out["all"] == sorted(ids) and out["apply"] == ["FINISHED"]
