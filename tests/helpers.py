"""Small scenes with known geometry, rendering to linear float pixels, and pixel statistics."""

from __future__ import annotations

import contextlib
import math
import pathlib
import sys
import tempfile
from importlib import import_module

import bpy
import numpy as np
import OpenImageIO as oiio

if str(pathlib.Path(__file__).resolve().parent.parent / "scripts") not in sys.path:  # scripts run alone
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "scripts"))
import _package  # noqa: E402

# The version differences, from the repository's compat module (the tests ask it, as the add-on does).
compat = import_module(f"{_package.load().__name__}.compat")
ENGINES = compat.ENGINES
_OUT = pathlib.Path(tempfile.mkdtemp(prefix="urp_renders_"))


def sun(scene, rotation, strength=math.pi, color=(1.0, 1.0, 1.0), angle=0.0):
    data = bpy.data.lights.new("Sun", "SUN")
    data.energy = strength
    data.color = color
    data.angle = angle
    ob = bpy.data.objects.new("Sun", data)
    ob.rotation_euler = rotation
    scene.collection.objects.link(ob)
    return ob


def ortho_camera(scene, location, rotation, scale):
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.data.type = "ORTHO"
    cam.data.ortho_scale = scale
    cam.location = location
    cam.rotation_euler = rotation
    scene.collection.objects.link(cam)
    scene.camera = cam
    return cam


def black_world(scene):
    world = compat.new_world("Black")
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    scene.world = world


def mesh_object(scene, name, kind="sphere", location=(0, 0, 0), size=1.0, color=None):
    if kind == "sphere":
        bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32, radius=size, location=location)
    elif kind == "plane":
        bpy.ops.mesh.primitive_plane_add(size=size, location=location)
    elif kind == "cube":
        bpy.ops.mesh.primitive_cube_add(size=size, location=location)
    ob = bpy.context.active_object
    ob.name = name
    if kind == "sphere":
        ob.data.shade_smooth()
    if color is not None:
        mat = compat.new_material(name)
        mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (*color, 1.0)
        ob.data.materials.append(mat)
    if ob.users_collection[0] is not scene.collection:
        for coll in ob.users_collection:
            coll.objects.unlink(ob)
        scene.collection.objects.link(ob)
    return ob


def emitter(name, color):
    """A material of plain emission in ``color``: its pixels are the colour in any light."""
    mat = compat.new_material(name)
    tree = mat.node_tree
    tree.nodes.clear()
    emit = tree.nodes.new("ShaderNodeEmission")
    emit.inputs["Color"].default_value = (*color, 1.0)
    tree.links.new(emit.outputs[0], tree.nodes.new("ShaderNodeOutputMaterial").inputs[0])
    return mat


def plate(scene, name, collection, size, location, color):
    """An emitting plane of ``color`` in ``collection`` only."""
    ob = mesh_object(scene, name, "plane", location=location, size=size)
    ob.data.materials.append(emitter(name, color))
    scene.collection.objects.unlink(ob)
    collection.objects.link(ob)
    return ob


def system(scene, recipe_id):
    """A compute recipe's system object in ``scene``."""
    return next(ob for ob in scene.objects if ob.get("urp_recipe") == recipe_id and ob.type == "MESH")


def side_lit_sphere(scene, size=96):
    """Unit sphere seen from -Y by an orthographic camera, lit from +X, so N·L runs from -1 to 1 across it."""
    black_world(scene)
    sphere = mesh_object(scene, "Sphere", "sphere")
    sun(scene, (0.0, math.radians(90), 0.0))
    ortho_camera(scene, (0, -10, 0), (math.radians(90), 0, 0), 2.4)
    setup(scene, size, size)
    return sphere


def ball_over_ground(scene, sun_color=(1.0, 1.0, 1.0)):
    """A 0.5 ball 1.5 above an 8 x 8 ground, a strength-pi sun tilted 30° about x (the shadow falls
    1.5 tan 30° = 0.87 along +y), seen from above by an orthographic camera covering x, y in [-3, 3]."""
    black_world(scene)
    ground = mesh_object(scene, "Ground", "plane", size=8, color=(0.8, 0.8, 0.8))
    ball = mesh_object(scene, "Ball", "sphere", location=(0, 0, 1.5), size=0.5, color=(0.2, 0.4, 0.9))
    sun(scene, (math.radians(30), 0, 0), strength=math.pi, color=sun_color)
    ortho_camera(scene, (0, 0, 10), (0, 0, 0), 6.0)
    setup(scene, 96, 96)
    return ground, ball


def setup(scene, width, height):
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = True
    scene.view_settings.view_transform = "Standard"


def render(scene, engine, samples=8, name="render"):
    """Render ``scene`` to a float EXR and return linear RGBA pixels, shape (H, W, 4)."""
    scene.render.engine = ENGINES[engine]
    if engine == "cycles":
        scene.cycles.samples = samples
        scene.cycles.use_denoising = False
        scene.cycles.device = "CPU"
    else:
        scene.eevee.taa_render_samples = samples
    settings = scene.render.image_settings
    compat.set_file_format(settings, "OPEN_EXR")
    settings.color_depth = "32"
    path = _OUT / f"{name}_{engine}.exr"
    scene.render.filepath = str(path)
    scene.render.use_file_extension = False
    with coarse_shadows(scene, engine):
        bpy.ops.render.render(write_still=True, scene=scene.name)
    return read(path)


# EEVEE's shadows at the tests' sizes: a light's Resolution Limit (shadow_maximum_resolution, 1 mm by default) makes
# EEVEE render shadow tiles far finer than a test's pixels (centimetres at 96 px across a room), half of each
# render's time on llvmpipe; at 1 cm the demo room's render changes by 0.0002 on average (docs/testing.md).
SHADOW_LIMIT = 0.01


@contextlib.contextmanager
def coarse_shadows(scene, engine):
    """During an EEVEE render of ``scene``, each light's Resolution Limit at least ``SHADOW_LIMIT``; restored after."""
    lights = ({ob.data for ob in scene.objects if ob.type == "LIGHT" and hasattr(ob.data, "shadow_maximum_resolution")}
              if engine == "eevee" else set())
    before = {light: light.shadow_maximum_resolution for light in lights}
    try:
        for light, limit in before.items():
            light.shadow_maximum_resolution = max(limit, SHADOW_LIMIT)
        yield
    finally:
        for light, limit in before.items():
            light.shadow_maximum_resolution = limit


def render_layers(scene, engine, name, samples=4):
    """Render and return {'Composite': HxWx4, 'Combined': HxWx4, 'Depth': HxW, 'Normal': HxWx3, an AOV's name:
    ...}, rows top first, from one multilayer EXR (the composite and the view layer's passes)."""
    scene.render.engine = ENGINES[engine]
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False
    scene.cycles.seed = 0
    scene.eevee.taa_render_samples = samples
    settings = scene.render.image_settings
    compat.set_file_format(settings, "OPEN_EXR_MULTILAYER")
    settings.color_depth = "32"
    path = _OUT / f"{name}_{engine}.exr"
    scene.render.filepath = str(path)
    scene.render.use_file_extension = False
    with coarse_shadows(scene, engine):
        bpy.ops.render.render(write_still=True, scene=scene.name)
    compat.set_file_format(settings, "OPEN_EXR")
    out = {}
    inp = oiio.ImageInput.open(str(path))
    try:
        index = 0
        while inp.seek_subimage(index, 0):  # 5.x writes a part per pass, 4.5 one part with every channel
            names = inp.spec().channelnames
            pixels = inp.read_image(index, 0, 0, len(names), oiio.FLOAT)
            passes: dict = {}
            for channel, name in enumerate(names):
                layer, kind = name.split(".")[:2]
                passes.setdefault(kind if layer != "Composite" else "Composite", []).append(channel)
            for key, channels in passes.items():
                key = compat.pass_name(key)
                out[key] = pixels[..., channels[0]] if len(channels) == 1 else pixels[..., channels]
            index += 1
    finally:
        inp.close()
    return out


def read(path) -> np.ndarray:
    buf = oiio.ImageBuf(str(path))
    pixels = buf.get_pixels(oiio.FLOAT)
    assert pixels is not None and pixels.size, oiio.geterror()
    return pixels


def levels(values: np.ndarray, tolerance=0.02, min_share=0.01) -> list[float]:
    """Distinct brightness levels: histogram peaks holding at least ``min_share`` of the values."""
    bins = np.round(values / tolerance).astype(int)
    ids, counts = np.unique(bins, return_counts=True)
    peaks = []
    for i, c in sorted(zip(ids, counts), key=lambda t: -t[1]):
        if c < min_share * len(values):
            break
        if all(abs(i - p) > 1 for p in peaks):
            peaks.append(i)
    return sorted(p * tolerance for p in peaks)


def share_near(values: np.ndarray, targets, tolerance=0.02) -> float:
    """Fraction of values within ``tolerance`` of one of ``targets``: 1.0 means no gradient in between."""
    d = np.min(np.abs(values[:, None] - np.asarray(targets)[None, :]), axis=1)
    return float(np.mean(d <= tolerance))


@contextlib.contextmanager
def node_editor(tree):
    """Run operators as from a node editor showing ``tree`` (the 3D View's area, turned and turned back)."""
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "VIEW_3D")
    area.type = "NODE_EDITOR"
    area.ui_type = tree.bl_idname
    space = area.spaces.active
    space.pin = True
    space.node_tree = tree
    region = next(r for r in area.regions if r.type == "WINDOW")
    try:
        with bpy.context.temp_override(window=window, area=area, region=region, space_data=space):
            yield tree
    finally:
        area.type = "VIEW_3D"


def write_exr(path, rgb):
    """A float RGBA EXR of ``rgb`` (rows top first, as files store them), alpha 1."""
    height, width = rgb.shape[:2]
    rgba = np.concatenate([rgb, np.ones((height, width, 1))], axis=-1).astype(np.float32)
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(width, height, 4, oiio.FLOAT))
    out.write_image(rgba)
    out.close()


class Reopener:
    """tests/render_saved_file.py in a fresh process without the add-on, taking saved files as they are handed
    over (``add``), so it renders one while the test builds the next. ``finish`` waits for it and returns its
    CompletedProcess (output in stdout). A process that has died takes nothing more; its output and exit status
    tell the test why."""

    def __init__(self, out_dir, timeout=1200):
        import subprocess

        self.timeout = timeout
        self.log = tempfile.TemporaryFile("w+", encoding="utf-8")
        self.process = subprocess.Popen(
            [sys.executable, str(pathlib.Path(__file__).with_name("render_saved_file.py")), str(out_dir), "-"],
            stdin=subprocess.PIPE, stdout=self.log, stderr=subprocess.STDOUT, text=True)

    def add(self, blend, engines):
        try:
            self.process.stdin.write(f"{blend}={','.join(engines)}\n")
            self.process.stdin.flush()
        except (BrokenPipeError, OSError):
            pass

    def finish(self):
        import subprocess

        try:
            self.process.stdin.close()
        except (BrokenPipeError, OSError):
            pass
        try:
            returncode = self.process.wait(timeout=self.timeout)
        except subprocess.TimeoutExpired:
            self.process.kill()
            returncode = self.process.wait()
        self.log.seek(0)
        output = self.log.read()
        self.log.close()
        return subprocess.CompletedProcess(self.process.args, returncode, output, "")


def hostile_scene(collection: str, materials: bool = False):
    """The scene the registry-driven tiers apply every recipe to (tests/hostile_cases.py's SCENE), in an empty file:
    the selected, active mesh Ball, Blade under it (a water bed, a blade, a lens, a bird: a shape key animates it),
    Wall in ``collection``,
    a camera and a sun; with ``materials``, each mesh has a Principled BSDF material (a decal receiver). Returns
    (scene, Ball)."""
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    root = scene.collection

    def box(size):
        s = size / 2
        return ([(x, y, z) for x in (-s, s) for y in (-s, s) for z in (-s, s)],
                [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)])

    def mesh(name, verts, faces, where, location):
        me = bpy.data.meshes.new(name)
        me.from_pydata(verts, [], faces)
        if materials:
            me.materials.append(compat.new_material(name))
        ob = bpy.data.objects.new(name, me)
        ob.location = location
        where.objects.link(ob)
        return ob

    ball = mesh("Ball", *box(1.0), root, (0, 0, 0.5))
    blade = mesh("Blade", [(-4, -4, 0), (4, -4, 0), (4, 4, 0), (-4, 4, 0)], [(0, 1, 2, 3)], root, (0, 0, -1.0))
    blade.shape_key_add(name="Basis")  # a corner that lifts over frames 1 to 9: an animation a bird's poses sample
    lift = blade.shape_key_add(name="Lift")
    lift.data[0].co.z += 1.0
    for frame, value in ((1, 0.0), (9, 1.0)):
        lift.value = value
        lift.keyframe_insert("value", frame=frame)
    props = bpy.data.collections.new(collection)
    root.children.link(props)
    mesh("Wall", *box(0.5), props, (0, 3, 0.5))
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location, cam.rotation_euler = (0, -12, 3), (math.radians(78), 0, 0)
    root.objects.link(cam)
    scene.camera = cam
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
    sun.rotation_euler = (0.6, 0.2, 0)
    root.objects.link(sun)
    ball.select_set(True)
    bpy.context.view_layer.objects.active = ball
    return scene, ball


def render_main_runs(cases, blend, out) -> list:
    """``scripts/render.py``'s main run once per argument list in ``cases`` on ``blend`` with ``--out out``, all in
    one fresh Python (one Blender start for them all): [(exit status, stderr, stdout)] in order."""
    import json
    import subprocess

    script = f"""
import contextlib, io, json, sys
sys.path.insert(0, {str(pathlib.Path(__file__).resolve().parent.parent / "scripts")!r})
import render
results = []
for args in {[list(args) for args in cases]!r}:
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        code = render.main(["render.py", *args, "--blend", {str(blend)!r}, "--out", {str(out)!r}])
    results.append((code, err.getvalue(), out.getvalue()))
print("RESULTS" + json.dumps(results))
"""
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    line = next((x for x in run.stdout.splitlines() if x.startswith("RESULTS")), None)
    assert line is not None, run.stdout[-2000:] + run.stderr[-2000:]
    return json.loads(line[len("RESULTS"):])
