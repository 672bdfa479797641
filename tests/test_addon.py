"""The installed add-on as a Blender user meets it: clean enable/disable, operators that refuse bad input."""

import os
import pathlib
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
    with pytest.raises(RuntimeError, match="must be below lit_threshold"):
        bpy.ops.urp.apply_toon_ramp(mid_threshold=0.9, lit_threshold=0.5)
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
