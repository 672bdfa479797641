"""scripts/render.py as a pipeline uses it: listing, exit codes, one-line errors, real renders."""

import importlib
import json
import math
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
        (["--recipe", "toon_ramp", "--set", "shadow_value=nan", "--out", "x.png"], ["finite"]),
        (["--recipe", "outline_hull", "--set", "thickness=inf", "--out", "x.png"], ["finite"]),
        (["--recipe", "toon_ramp", "--set", "mid_threshold=0.8", "--out", "x.png"], ["below lit_threshold"]),
        (["--recipe", "toon_simple", "--engine", "cycles", "--samples", "99999999", "--out", "x.png"],
         ["--samples", "16777216"]),
        (["--recipe", "toon_simple", "--resolution", "2x3", "--out", "x.png"], ["4..65536"]),
        (["--recipe", "toon_simple", "--frame", "2000000", "--out", "x.png"], ["--frame", "1048574"]),
        (["--recipe", "particles", "--set", "frame_start=10", "--frame", "5", "--out", "x.png"],
         ["--frame 5", "frame_start 10"]),
        (["--recipe", "flocking", "--set", "frame_start=10", "--set", "frame_end=5", "--out", "x.png"],
         ["frame_end (5)", "frame_start (10)"]),
        (["--recipe", "toon_simple", "--out", "{tmp}"], ["is a folder"]),
        (["--recipe", "toon_simple", "--out", "{tmp}/file/x.png"], ["is a file, not a folder"]),
    ],
)
def test_bad_arguments_exit_2_with_one_line_naming_the_choices(args, names, tmp_path):
    (tmp_path / "file").write_text("not a folder")
    run = cli(*[a.replace("{tmp}", str(tmp_path)) for a in args])
    assert run.returncode == 2, run.stdout + run.stderr
    assert "[1/" not in run.stdout, "work started before the arguments were checked"
    lines = [line for line in run.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, run.stderr
    for name in names:
        assert name in lines[0]
    assert [p.name for p in tmp_path.iterdir()] == ["file"]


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
              "--set", "mid_value=0.5", "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert "[1/4]" in run.stdout and "[4/4]" in run.stdout
    spec = oiio.ImageBuf(str(out)).spec()
    assert (spec.width, spec.height) == (64, 36)


def _user_file(path, with_sun=True):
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
        ob.select_set(ob is left)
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
