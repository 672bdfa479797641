"""scripts/render.py as a pipeline uses it: listing, exit codes, one-line errors, real renders."""

import importlib
import json
import math
import os
import subprocess
import sys

import bpy
import numpy as np
import OpenImageIO as oiio
import pytest

import helpers
from conftest import ROOT

CLI = str(ROOT / "scripts" / "render.py")


def cli(*args, timeout=300):
    return subprocess.run([sys.executable, CLI, *args], capture_output=True, text=True, timeout=timeout)


def test_list_json_describes_every_recipe(registry):
    run = cli("--list", "--json")
    assert run.returncode == 0, run.stderr
    listed = {r["id"]: r for r in json.loads(run.stdout)}
    assert set(listed) == {r.id for r in registry.recipes()}
    simple = listed["toon_simple"]
    assert simple["engines"] == ["eevee", "cycles"]
    shades = next(p for p in simple["parameters"] if p["id"] == "shades")
    assert (shades["type"], shades["default"], shades["min"], shades["max"]) == ("int", 3, 1, 32)
    outline = {p["id"]: p for p in listed["outline_hull"]["parameters"]}
    assert outline["thickness"]["default"] == pytest.approx(0.02)
    assert outline["color"]["default"] == [0.0, 0.0, 0.0]


def test_list_plain_names_recipes_and_parameters():
    run = cli("--list")
    assert run.returncode == 0
    assert "toon_ramp" in run.stdout and "shades=3" in run.stdout


@pytest.mark.parametrize(
    "args, names",
    [
        (["--recipe", "toon_nope", "--out", "x.png"], ["toon_simple", "toon_ramp", "outline_hull"]),
        (["--recipe", "toon_simple", "--set", "colour=1", "--out", "x.png"], ["shades"]),
        (["--recipe", "toon_simple", "--set", "shades=0", "--out", "x.png"], ["between 1 and 32"]),
        (["--recipe", "toon_simple", "--set", "shades=many", "--out", "x.png"], ["integer"]),
        (["--recipe", "outline_hull", "--set", "color=red", "--out", "x.png"], ["R,G,B"]),
        (["--recipe", "toon_simple", "--engine", "workbench", "--out", "x.png"], ["cycles", "eevee"]),
        (["--recipe", "toon_simple", "--resolution", "big", "--out", "x.png"], ["WxH"]),
        (["--recipe", "toon_simple", "--out", "x.gif"], [".png"]),
        (["--recipe", "toon_simple"], ["--out"]),
        (["--recipe", "toon_simple", "--blend", "/no/such.blend", "--out", "x.png"], ["not a file"]),
        (["--recipe", "toon_ramp", "--set", "bands=nan:#000000", "--out", "x.png"], ["finite"]),
        (["--recipe", "outline_hull", "--set", "thickness=inf", "--out", "x.png"], ["finite"]),
        (["--recipe", "toon_ramp", "--set", "bands=0:#ffffff,0.5:#000000", "--out", "x.png"],
         ["no band may be darker"]),
        (["--recipe", "toon_simple", "--engine", "cycles", "--samples", "99999999", "--out", "x.png"],
         ["--samples", "16777216"]),
        (["--recipe", "toon_simple", "--resolution", "2x3", "--out", "x.png"], ["4..65536"]),
        (["--recipe", "toon_simple", "--frame", "2000000", "--out", "x.png"], ["--frame", "1048574"]),
        (["--recipe", "particles", "--set", "frame_start=10", "--frame", "5", "--out", "x.png"],
         ["--frame 5", "frame_start 10"]),
        (["--recipe", "flocking", "--set", "frame_start=10", "--set", "frame_end=5", "--out", "x.png"],
         ["frame_end (5)", "frame_start (10)"]),
        (["--recipe", "toon_simple", "--out", "{tmp}/folder.png"], ["is a folder"]),
        (["--recipe", "toon_simple", "--out", "{tmp}/file/x.png"], ["is a file, not a folder"]),
        (["--recipe", "toon_simple", "--set", "shades=3", "--set", "shades=4", "--out", "x.png"],
         ["--set shades is given twice", "'3' and '4'"]),
        (["--recipe", "toon_simple", "--blend", "{tmp}/file", "--out", "x.png"], ["not a .blend file"]),
        (["--recipe", "toon_simple", "--objects", "Left", "--out", "x.png"], ["--objects", "--blend"]),
        (["--recipe", "toon_simple", "--objects", "Left,,Right", "--blend", "{tmp}/file", "--out", "x.png"],
         ["not a .blend file"]),
        # On a demo scene, a parameter the demo sets itself would be ignored: refused, naming it.
        (["--recipe", "cloud", "--set", "stage=2", "--out", "x.png"], ["cloud demo sets stage", "--blend"]),
        (["--recipe", "refraction", "--set", "ior=1.2", "--out", "x.png"], ["demo sets ior"]),
        (["--recipe", "terrain_heightmap", "--set", "export={tmp}/h.png", "--out", "{tmp}/t.png"],
         ["demo sets export"]),
        (["--recipe", "water", "--set", "bed=Rock", "--out", "x.png"], ["demo sets bed"]),
        (["--recipe", "stencil_xray", "--set", "lens=Glass", "--out", "x.png"], ["demo sets lens"]),
        (["--recipe", "grass_instancing", "--set", "cull_outside_camera=false", "--out", "x.png"],
         ["demo sets cull_outside_camera"]),
        (["--recipe", "noise_gallery", "--set", "noise=VALUE", "--set", "octaves=3", "--out", "x.png"],
         ["demo sets noise, octaves"]),
    ],
)
def test_bad_arguments_exit_2_with_one_line_naming_the_choices(args, names, tmp_path):
    (tmp_path / "file").write_text("not a folder")
    (tmp_path / "folder.png").mkdir()
    run = cli(*[a.replace("{tmp}", str(tmp_path)) for a in args])
    assert run.returncode == 2, run.stdout + run.stderr
    assert "[1/" not in run.stdout, "work started before the arguments were checked"
    lines = [line for line in run.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, run.stderr
    for name in names:
        assert name in lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file", "folder.png"]
    assert not any((tmp_path / "folder.png").iterdir())


def test_frame_bakes_the_simulation_up_to_it_with_progress_lines(tmp_path):
    out = tmp_path / "flock.png"
    run = cli("--recipe", "flocking", "--set", "count=150", "--frame", "12", "--engine", "cycles", "--samples", "2",
              "--resolution", "64x36", "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert "[1/12] frame 1" in run.stdout and "[12/12] frame 12: 150 boids" in run.stdout
    assert "[13/" not in run.stdout
    assert helpers.read(out)[..., :3].std() > 0.001


def test_render_demo_writes_the_image(tmp_path):
    out = tmp_path / "ramp.png"
    run = cli("--recipe", "toon_ramp", "--engine", "cycles", "--samples", "2", "--resolution", "64x36",
              "--set", "bands=0:#202030,0.5:#808080", "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert "[1/4]" in run.stdout and "[4/4]" in run.stdout
    spec = oiio.ImageBuf(str(out)).spec()
    assert (spec.width, spec.height) == (64, 36)


def _user_file(path, with_sun=True, selected="Left"):
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    helpers.black_world(scene)
    left = helpers.mesh_object(scene, "Left", "sphere", location=(-1.2, 0, 0), size=1.0, color=(1, 1, 1))
    right = helpers.mesh_object(scene, "Right", "sphere", location=(1.2, 0, 0), size=1.0, color=(1, 1, 1))
    if with_sun:
        helpers.sun(scene, (0.0, math.radians(90), 0.0))
    helpers.ortho_camera(scene, (0, -10, 0), (math.radians(90), 0, 0), 5.0)
    helpers.setup(scene, 200, 80)
    for ob in scene.objects:
        ob.select_set(ob.name == selected)
    bpy.ops.wm.save_as_mainfile(filepath=str(path))


def test_blend_applies_to_selected_meshes_only(fresh, tmp_path):
    blend = tmp_path / "user.blend"
    _user_file(blend)
    out = tmp_path / "user.exr"
    run = cli("--recipe", "toon_simple", "--blend", str(blend), "--samples", "4", "--engine", "cycles",
              "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert "1 mesh(es)" in run.stdout
    px = helpers.read(out)
    left, right = px[:, :100], px[:, 100:]

    def share(side):
        values = side[..., 0][side[..., 3] > 0.999]
        return helpers.share_near(values, [0, 1 / 3, 2 / 3, 1])

    assert share(left) > 0.9, "the selected sphere is not toon shaded"
    assert share(right) < 0.6, "the unselected sphere was changed"


def test_scene_without_sun_exits_1_with_a_message(fresh, tmp_path):
    blend = tmp_path / "dark.blend"
    _user_file(blend, with_sun=False)
    run = cli("--recipe", "toon_simple", "--blend", str(blend), "--out", str(tmp_path / "x.png"))
    assert run.returncode == 1
    assert "Sun" in run.stderr and "Traceback" not in run.stderr
    assert not (tmp_path / "x.png").exists()


def test_missing_object_parameter_in_the_file_exits_2(fresh, tmp_path):
    """An OBJECT parameter is checked once the file is open, before the recipe changes it."""
    blend = tmp_path / "user.blend"
    _user_file(blend)
    script = f"""
import sys
sys.path.insert(0, {str(ROOT / "scripts")!r})
import _package, render
from importlib import import_module
pkg = _package.load()
registry = import_module(pkg.__name__ + ".addon").load()
toon = registry.get("toon_simple")
registry.register_recipe(registry.Recipe("test_picks", "Picks", "Test", "Picks an object", ("cycles",),
    extra_params=(registry.Param("bed", "Bed", "OBJECT", "", object_types=("MESH",), description="A mesh"),),
    impl=toon.hooks))
sys.exit(render.main(["render.py", "--recipe", "test_picks", "--blend", {str(blend)!r}, "--set", "bed=Nowhere",
                      "--out", {str(tmp_path / "x.png")!r}]))
"""
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert run.returncode == 2, run.stdout + run.stderr
    assert "no object named 'Nowhere'" in run.stderr and "applying" not in run.stdout
    assert not (tmp_path / "x.png").exists()


def test_file_opened_by_blender_counts_as_blend(fresh, tmp_path):
    # What "blender -b user.blend --python scripts/render.py -- ..." does: the file is open, args follow "--".
    blend = tmp_path / "user.blend"
    _user_file(blend)
    out = tmp_path / "opened.exr"
    script = f"""
import sys, bpy
bpy.ops.wm.open_mainfile(filepath={str(blend)!r})
sys.path.insert(0, {str(ROOT / "scripts")!r})
import render
sys.exit(render.main(["blender", "-b", {str(blend)!r}, "--python", "scripts/render.py", "--",
                      "--recipe", "toon_simple", "--engine", "cycles", "--samples", "4", "--out", {str(out)!r}]))
"""
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "using the open file" in run.stdout and "1 mesh(es)" in run.stdout
    px = helpers.read(out)
    values = px[:, :100][..., 0][px[:, :100][..., 3] > 0.999]
    assert helpers.share_near(values, [0, 1 / 3, 2 / 3, 1]) > 0.9


def test_scene_recipe_acts_on_the_files_scene_and_bakes(fresh, tmp_path):
    """A scene recipe through --blend: it changes the file's scene (a compositor node halving the image), and
    its bake runs after the apply with one progress line per step."""
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    card = helpers.mesh_object(scene, "Card", "plane", size=4)
    mat = helpers.compat.new_material("White")
    mat.node_tree.nodes.clear()
    emit = mat.node_tree.nodes.new("ShaderNodeEmission")
    mat.node_tree.links.new(emit.outputs[0], mat.node_tree.nodes.new("ShaderNodeOutputMaterial").inputs[0])
    card.data.materials.append(mat)
    helpers.black_world(scene)
    helpers.ortho_camera(scene, (0, 0, 5), (0, 0, 0), 2.0)
    helpers.setup(scene, 8, 8)
    scene.cycles.use_denoising = False
    blend = tmp_path / "card.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    out = tmp_path / "card.exr"
    script = f"""
import sys
sys.path.insert(0, {str(ROOT / "scripts")!r})
import _package, render
from importlib import import_module
pkg = _package.load()
registry = import_module(pkg.__name__ + ".addon").load()
spec = import_module(pkg.__name__ + ".node_groups.spec")
half = spec.GroupSpec("URP Test Half", "CompositorNodeTree", 1,
    inputs=[spec.Socket("Image", "COLOR", default=(0, 0, 0, 1))], outputs=[spec.Socket("Image", "COLOR")],
    nodes={{"mix": spec.Node("ShaderNodeMix", props={{"data_type": "RGBA", "blend_type": "MULTIPLY"}},
                            inputs={{"Factor_Float": 1.0, "B_Color": (0.5, 0.5, 0.5, 1.0)}})}},
    links=[("in:Image", "mix:A_Color"), ("mix:Result_Color", "out:Image")])
def apply(scene, objects, params):
    builder = import_module(pkg.__name__ + ".node_groups.builder")
    compositor = import_module(pkg.__name__ + ".addon.compositor")
    compositor.place(scene, "test_half", builder.build(half), compositor.STAGES["color_grading"])
    return "halved " + scene.name
def bake(scene, params):
    for i in range(3):
        yield i + 1, 3, "baking"
registry.register_recipe(registry.Recipe("test_half", "Half", "Test", "Halves the image", ("cycles",),
    target="SCENE", impl=registry.Hooks(apply, lambda s, p: None, bake=bake)))
sys.exit(render.main(["render.py", "--recipe", "test_half", "--blend", {str(blend)!r}, "--engine", "cycles",
                      "--samples", "1", "--out", {str(out)!r}]))
"""
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert "applying test_half to the scene 'Scene'" in run.stdout and "halved Scene" in run.stdout
    assert "[3/3] baking" in run.stdout and "[5/5]" in run.stdout
    assert float(helpers.read(out)[..., 0].mean()) == pytest.approx(0.5, abs=1e-3)


# The CLI as a stock Blender runs it: colour-science cannot be imported, and PyOpenColorIO is not on sys.path (a
# real Blender has it in its bundled site-packages; the bpy module carries that folder off the path).
STOCK = ("import importlib.util, runpy, sys; sys.modules['colour'] = None; "
         "assert importlib.util.find_spec('PyOpenColorIO') is None, 'PyOpenColorIO is on sys.path'; "
         "sys.argv = sys.argv[1:]; runpy.run_path(sys.argv[0], run_name='__main__')")


@pytest.mark.parametrize("ext", ["cube", "3dl"])
def test_a_stock_blender_grades_a_users_file_through_a_lut_file(urp, fresh, tmp_path, ext):
    """`--set lut=invert.<ext> --set contribution=1` on a file of the user's, in a Python without colour-science:
    an inverting LUT turns a display colour c into 1 - c. colour-science writes the .cube (an independent
    writer); the .3dl is baked by OpenColorIO in this test process."""
    import colour

    scene = fresh
    card = helpers.mesh_object(scene, "Card", "plane", size=4)
    mat = helpers.compat.new_material("Card")
    tree = mat.node_tree
    tree.nodes.clear()
    emit = tree.nodes.new("ShaderNodeEmission")
    display = [0.2, 0.5, 0.8]
    emit.inputs["Color"].default_value = (*colour.cctf_decoding(display, function="sRGB"), 1.0)
    tree.links.new(emit.outputs[0], tree.nodes.new("ShaderNodeOutputMaterial").inputs[0])
    card.data.materials.append(mat)
    helpers.black_world(scene)
    helpers.ortho_camera(scene, (0, 0, 5), (0, 0, 0), 2.0)
    helpers.setup(scene, 16, 16)
    scene.render.film_transparent = False
    blend = tmp_path / "user.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    lut = tmp_path / f"invert.{ext}"
    inverse = colour.LUT3D(1 - colour.LUT3D.linear_table(17), name="invert")
    if ext == "cube":
        colour.io.write_LUT(inverse, str(lut))
    else:
        ocio = importlib.import_module(urp.__name__ + ".addon.color.ocio")
        ocio.write(str(lut), inverse.table)
    out = tmp_path / "graded.exr"
    run = subprocess.run([sys.executable, "-c", STOCK, CLI, "--recipe", "lut_grading", "--blend", str(blend),
                          "--set", f"lut={lut}", "--set", "contribution=1", "--engine", "cycles", "--samples", "1",
                          "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    graded = colour.cctf_encoding(helpers.read(out)[8, 8, :3], function="sRGB")
    assert np.abs(graded - (1 - np.array(display))).max() < 1 / 255
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    assert helpers.compat.compositor_tree(bpy.context.scene) is None  # the file on disk is unchanged


# ------------------------------------------------------------------------------------- what the user gave: exit 2

def _one_error_line(run):
    lines = [line for line in run.stderr.splitlines() if line.startswith("render.py: error:")]
    assert len(lines) == 1 and "Traceback" not in run.stderr, run.stderr[-2000:]
    return lines[0]


def test_out_is_never_the_input_file_whatever_its_name(fresh, tmp_path):
    """--out naming the --blend file (a .blend saved as .png, a link to it, a path through '..') is refused before
    anything is written: the file keeps every byte."""
    blend = tmp_path / "shot.png"  # a .blend whose name says PNG
    _user_file(tmp_path / "user.blend")
    (tmp_path / "user.blend").rename(blend)
    (tmp_path / "sub").mkdir()
    (tmp_path / "link.png").symlink_to(blend)
    os.link(blend, tmp_path / "hard.png")
    before = blend.read_bytes()
    for out in (blend, tmp_path / "link.png", tmp_path / "hard.png", tmp_path / "sub" / ".." / "shot.png"):
        run = cli("--recipe", "toon_simple", "--blend", str(blend), "--out", str(out))
        assert run.returncode == 2, run.stdout + run.stderr
        assert "the --blend file" in _one_error_line(run) and "[1/" not in run.stdout
        assert blend.read_bytes() == before


def test_out_is_never_the_file_blender_opened(fresh, tmp_path):
    blend = tmp_path / "opened.exr"
    _user_file(tmp_path / "user.blend")
    (tmp_path / "user.blend").rename(blend)
    before = blend.read_bytes()
    script = f"""
import sys, bpy
bpy.ops.wm.open_mainfile(filepath={str(blend)!r})
sys.path.insert(0, {str(ROOT / "scripts")!r})
import render
sys.exit(render.main(["blender", "-b", {str(blend)!r}, "--python", "scripts/render.py", "--",
                      "--recipe", "toon_simple", "--out", {str(blend)!r}]))
"""
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert run.returncode == 2, run.stdout + run.stderr
    assert "the open .blend file" in _one_error_line(run)
    assert blend.read_bytes() == before


def test_a_damaged_blend_exits_2_with_one_line(fresh, tmp_path):
    """A file that starts as a .blend but is cut short: Blender cannot open it, and that is the argument's fault."""
    whole = tmp_path / "whole.blend"
    _user_file(whole)
    cut = tmp_path / "cut.blend"
    cut.write_bytes(whole.read_bytes()[:200])
    run = cli("--recipe", "toon_simple", "--blend", str(cut), "--out", str(tmp_path / "x.png"))
    assert run.returncode == 2, run.stdout + run.stderr
    assert "Blender cannot open it" in _one_error_line(run)
    assert not (tmp_path / "x.png").exists() and cut.stat().st_size == 200


# Values the open file cannot take, and --objects: each exits 2 with one line before the file changes; run in one
# process (render.main once per case) to keep Blender's start-up out of every case.
FILE_CASES = [
    (["--recipe", "stencil_xray"], "Lens: pick the object"),  # a required OBJECT parameter left out
    (["--recipe", "water", "--set", "bed=Sun"], "is a light, not a mesh"),
    (["--recipe", "water", "--objects", "Left", "--set", "bed=Left"], "is the mesh the water would go on"),
    (["--recipe", "grass_instancing", "--set", "density_mask=Path"], "Density Mask: Left has no vertex group"),
    (["--recipe", "decal", "--set", "image={tmp}/junk.png"], "junk.png: not an image Blender can read"),
    (["--recipe", "toon_simple", "--objects", "Left,Nope"], "--objects: no object named 'Nope'"),
    (["--recipe", "toon_simple", "--objects", "Camera"], "--objects: 'Camera' is a camera, not a mesh"),
    (["--recipe", "lut_grading", "--objects", "Left"], "acts on the scene and uses no objects"),
    (["--recipe", "toon_simple", "--objects", "Left,"], "--objects needs object names"),
]


def test_values_the_file_cannot_take_exit_2_and_change_nothing(fresh, tmp_path):
    blend = tmp_path / "user.blend"
    _user_file(blend)
    before = blend.read_bytes()
    (tmp_path / "junk.png").write_bytes(b"\x89PNG\r\n\x1a\n but not really")
    cases = [[a.replace("{tmp}", str(tmp_path)) for a in args] for args, _ in FILE_CASES]
    results = helpers.render_main_runs(cases, blend, tmp_path / "x.png")
    for (args, message), (code, err, out) in zip(FILE_CASES, results):
        errors = [x for x in err.splitlines() if x.startswith("render.py: error:")]
        assert code == 2 and len(errors) == 1 and message in errors[0], (args, code, err, out[-500:])
        assert "Traceback" not in err and "rendering" not in out, (args, err, out)
    assert not (tmp_path / "x.png").exists()
    assert blend.read_bytes() == before


# ------------------------------------------------------------------------------------- what it acts on and where

def test_objects_names_the_meshes_an_object_recipe_acts_on(fresh, tmp_path):
    """The file's selection is Right; --objects Left toon-shades Left only."""
    blend = tmp_path / "user.blend"
    _user_file(blend, selected="Right")
    out = tmp_path / "user.exr"
    run = cli("--recipe", "toon_simple", "--blend", str(blend), "--objects", "Left", "--samples", "4",
              "--engine", "cycles", "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert "1 mesh(es): Left" in run.stdout
    px = helpers.read(out)

    def share(side):
        values = side[..., 0][side[..., 3] > 0.999]
        return helpers.share_near(values, [0, 1 / 3, 2 / 3, 1])

    assert share(px[:, :100]) > 0.9, "the named sphere is not toon shaded"
    assert share(px[:, 100:]) < 0.6, "the selected sphere was changed"


def _decal_file(path, principled=True):
    """A floor and a box seen from above by the camera; the box's material Principled (a decal shows) or
    Emission only (no decal can show on it)."""
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    helpers.black_world(scene)
    box = helpers.mesh_object(scene, "Box", "cube", location=(3, 0, 0.5), size=1.0, color=(1, 1, 1))
    if not principled:
        tree = box.data.materials[0].node_tree
        tree.nodes.clear()
        emit = tree.nodes.new("ShaderNodeEmission")
        tree.links.new(emit.outputs[0], tree.nodes.new("ShaderNodeOutputMaterial").inputs[0])
    helpers.sun(scene, (0.0, 0.0, 0.0))
    helpers.ortho_camera(scene, (0, 0, 10), (0, 0, 0), 10.0)
    helpers.setup(scene, 32, 32)
    bpy.ops.wm.save_as_mainfile(filepath=str(path))


@pytest.mark.parametrize("principled", [True, False])
def test_cli_decal_goes_on_the_named_object_facing_the_camera(fresh, tmp_path, principled):
    """Not at the invisible 3D cursor: on the box's top where the camera sees it; on a surface no decal can show
    on, the run says so in its last line."""
    blend = tmp_path / "decal.blend"
    _decal_file(blend, principled)
    out = tmp_path / "decal.png"
    run = cli("--recipe", "decal", "--blend", str(blend), "--objects", "Box", "--engine", "cycles", "--samples", "1",
              "--out", str(out))
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert "on 'Box' at (3, 0, 1) facing the camera" in run.stdout
    last = run.stdout.strip().splitlines()[-1]
    if principled:
        assert "1 material(s) receive it" in run.stdout and last.startswith("[4/4] wrote"), run.stdout
    else:
        assert last.startswith("warning: the decal") and "on no visible surface" in last, run.stdout
    assert out.is_file()


def test_grass_with_every_blade_off_the_mesh_says_so_last(fresh, tmp_path):
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    helpers.mesh_object(scene, "Patch", "plane", size=2.0)
    helpers.ortho_camera(scene, (0, 0, 10), (0, 0, 0), 4.0)
    helpers.setup(scene, 16, 16)
    blend = tmp_path / "patch.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    run = cli("--recipe", "grass_instancing", "--blend", str(blend), "--set", "field_size=40", "--set", "density=2",
              "--set", "cull_outside_camera=false", "--engine", "cycles", "--samples", "1",
              "--out", str(tmp_path / "g.png"))
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    last = run.stdout.strip().splitlines()[-1]
    assert last.startswith("warning: no grass blade lands on Patch"), run.stdout[-1000:]
