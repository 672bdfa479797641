"""Compute-shader recipes as a user gets them: the baked file holds the simulation frame by frame (any frame, any
order, after a reload, next to the file or packed), a cancelled bake keeps the previous one, boids are drawn
facing their heading, skinned birds show the pose of their own frame, and the saved file renders the same
without the add-on."""

import importlib
import importlib.util
import math
import os
import re
import sys
import tempfile

import bpy
import numpy as np
import pytest

import helpers

from conftest import bake_folder

PARTICLES = bake_folder("URP Particles")  # the demo system's bake folder


@pytest.fixture
def sim(urp):
    return {name: importlib.import_module(f"{urp.__name__}.addon.sim.{name}")
            for name in ("particles", "flocking", "bird", "compiled")}


def _cloud(ob, frame, *names):
    """The evaluated point cloud's attributes at ``frame``: {name: array}."""
    bpy.context.scene.frame_set(frame)
    geo = ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).evaluated_geometry()
    pc = geo.pointcloud
    out = {}
    for name in names:
        attr = pc.attributes[name]
        vector = attr.data_type == "FLOAT_VECTOR"
        data = np.empty(len(pc.points) * (3 if vector else 1), np.float32)
        attr.data.foreach_get("vector" if vector else "value", data)
        out[name] = data.reshape(-1, 3) if vector else data
    return out


def _particles(scene, applying, registry, **values):
    recipe = registry.get("particles")
    params = recipe.resolve({"count": 3000, "frame_end": 40, **values})
    applying.apply_recipe(recipe, scene, [], params)
    applying.run_bake(recipe, scene, params, report=lambda line: None)
    return recipe, params, helpers.system(scene, "particles")


@pytest.fixture
def moving_target(fresh):
    """A target sweeping from (-2, 1) to (2, -1) over frames 1-40, parented to nothing, at 24 fps."""
    target = bpy.data.objects.new("Mouse", None)
    fresh.collection.objects.link(target)
    for frame, x, y in ((1, -2.0, 1.0), (40, 2.0, -1.0)):
        target.location = (x, y, 0.5)
        target.keyframe_insert("location", frame=frame)
    fresh.render.fps, fresh.render.fps_base = 24, 1.0
    return fresh, target


def test_particle_bake_is_the_simulation_at_every_frame_in_any_order(moving_target, applying, registry, sim):
    scene, target = moving_target
    _recipe, params, ob = _particles(scene, applying, registry, target="Mouse")
    # The chapter's kernel, stepped here with the target where the animation puts it each frame.
    expected, s = {}, sim["particles"].initial(3000, 0)
    for frame in range(1, 41):
        scene.frame_set(frame)
        if frame > 1:
            sim["particles"].step_numpy(s, tuple(target.matrix_world.translation)[:2], 1 / 24)
        if frame in (3, 17, 40):
            expected[frame] = (np.stack([s.x, s.y, s.z], axis=1), s.life.copy())
    respawned = expected[40][1] > 4.0 - 39 / 24
    assert respawned.sum() > 100  # lives start at 1-6 s: by frame 40 many have respawned around the target
    for frame in (40, 3, 17, 3):
        got = _cloud(ob, frame, "position", "life")
        assert np.array_equal(got["position"], expected[frame][0]), frame
        assert np.array_equal(got["life"], expected[frame][1]), frame
    # Nothing turned NaN (the disc and the lives of respawns are the kernel's tests, tests/test_sim.py).
    got = _cloud(ob, 40, "position", "life")
    assert np.isfinite(got["position"]).all()


def test_cancelled_bake_keeps_the_previous_bake_and_a_seed_repeats(fresh, applying, registry, tmp_path, monkeypatch):
    recipe, params, ob = _particles(fresh, applying, registry, frame_end=10)
    before = _cloud(ob, 8, "position")["position"]
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))  # staging of this test's bakes only, not of others'
    steps = recipe.hooks.bake(fresh, recipe.resolve({**params, "seed": 1}))
    for _ in range(4):
        next(steps)
    assert [n for n in os.listdir(tmp_path) if n.startswith("urp_bake_")], "the bake staged nowhere to look"
    steps.close()  # Esc
    assert not [n for n in os.listdir(tmp_path) if n.startswith("urp_bake_")], "the cancelled bake left its staging"
    assert np.array_equal(_cloud(ob, 8, "position")["position"], before)
    applying.run_bake(recipe, fresh, recipe.resolve({**params, "seed": 1}), report=lambda line: None)
    assert not np.array_equal(_cloud(ob, 8, "position")["position"], before)
    applying.run_bake(recipe, fresh, params, report=lambda line: None)
    assert np.array_equal(_cloud(ob, 8, "position")["position"], before)


def test_bake_next_to_the_file_survives_reload_and_rebakes_in_place(fresh, applying, registry, tmp_path):
    recipe = registry.get("particles")
    # Baked: nothing is drawn until a bake goes in (Live, the default, would draw the live state).
    params = recipe.resolve({"count": 500, "frame_end": 6, "storage": "DISK", "mode": "BAKED"})
    applying.apply_recipe(recipe, fresh, [], params)
    with pytest.raises(registry.RecipeError, match="Save the .blend"):
        applying.run_bake(recipe, fresh, params, report=lambda line: None)
    ob = helpers.system(fresh, "particles")
    bpy.context.scene.frame_set(3)
    assert ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).evaluated_geometry().pointcloud is None
    blend = tmp_path / "flock.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    applying.run_bake(recipe, fresh, params, report=lambda line: None)
    folder = tmp_path / "urp_bake" / PARTICLES
    assert sorted(os.listdir(folder / "meta")) == [f"{f:05d}_00000.json" for f in range(1, 7)]
    baked = _cloud(ob, 5, "position", "life")
    bpy.ops.wm.save_mainfile()
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    ob = helpers.system(bpy.context.scene, "particles")
    assert np.array_equal(_cloud(ob, 5, "position")["position"], baked["position"])
    applying.run_bake(recipe, bpy.context.scene, recipe.resolve({**params, "seed": 3}), report=lambda line: None)
    assert sorted(os.listdir(tmp_path / "urp_bake")) == [PARTICLES]  # no staging or previous folder left
    ob = helpers.system(bpy.context.scene, "particles")
    assert not np.array_equal(_cloud(ob, 5, "position")["position"], baked["position"])
    # Renamed, the system bakes into a folder of its new name and the old one goes; packed, no folder is left.
    ob.name = "Sparks"
    applying.run_bake(recipe, bpy.context.scene, params, report=lambda line: None)
    assert sorted(os.listdir(tmp_path / "urp_bake")) == [bake_folder("Sparks")]
    applying.run_bake(recipe, bpy.context.scene, recipe.resolve({**params, "storage": "PACKED"}), report=lambda line: None)
    assert not (tmp_path / "urp_bake").exists()  # staged beside the file, packed, and nothing left beside it
    assert np.array_equal(_cloud(helpers.system(bpy.context.scene, "particles"), 5, "position")["position"],
                          baked["position"])


def test_bake_before_apply_is_refused_naming_the_step(fresh, applying, registry):
    recipe = registry.get("flocking")
    with pytest.raises(registry.RecipeError, match="apply Flocking first"):
        applying.run_bake(recipe, fresh, recipe.resolve(), report=lambda line: None)
    assert len(bpy.data.objects) == 0


def _flock(scene, applying, registry, recipe_id, **values):
    recipe = registry.get(recipe_id)
    params = recipe.resolve({"count": 120, "frame_end": 30, **values})
    applying.apply_recipe(recipe, scene, [], params)
    applying.run_bake(recipe, scene, params, report=lambda line: None)
    return params, helpers.system(scene, recipe_id)


def _instances(ob, frame):
    bpy.context.scene.frame_set(frame)
    geo = ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).evaluated_geometry()
    pc = geo.instances_pointcloud()
    if pc is None or not len(pc.points):  # no instances (4.5 gives an empty cloud without attributes)
        return np.empty((0, 4, 4), np.float32)
    data = np.empty(len(pc.points) * 16, np.float32)
    pc.attributes["instance_transform"].data.foreach_get("value", data)
    return data.reshape(-1, 4, 4).transpose(0, 2, 1)  # Blender's column-major matrices, as rows


def test_boids_are_the_simulation_drawn_facing_their_heading(fresh, applying, registry, sim):
    fresh.render.fps, fresh.render.fps_base = 24, 1.0
    # Rotation Speed high: the drawn bird turns fully to its direction each frame.
    params, ob = _flock(fresh, applying, registry, "flocking", rotation_speed=1000.0)
    flocking = sim["flocking"]
    flock = flocking.initial(120, 0, params["spawn_radius"], speed=params["boid_speed"],
                             variation=params["speed_variation"], neighbour_distance=params["neighbour_distance"])
    for _ in range(29):
        flocking.step_numpy(flock, 1 / 24)
    m = _instances(ob, 30)
    assert len(m) == 120
    position = np.stack([flock.px, flock.py, flock.pz], axis=1)
    assert np.abs(m[:, :3, 3] - position).max() < 1e-3  # the compiled bake and the numpy path agree
    heading = np.stack([flock.dx, flock.dy, flock.dz], axis=1)
    heading /= np.linalg.norm(heading, axis=1, keepdims=True)
    forward = m[:, :3, 1] / np.linalg.norm(m[:, :3, 1], axis=1, keepdims=True)  # the bird's +Y
    assert np.einsum("ij,ij->i", forward, heading).min() > 0.9999
    up = m[:, :3, 2]
    assert (up[:, 2] > -1e-6).all()  # kept upright: +Z never points down


def _kabsch(rest, moved):
    """Rotation and translation taking ``rest`` points onto ``moved``."""
    a, b = rest.mean(0), moved.mean(0)
    u, _s, vt = np.linalg.svd((rest - a).T @ (moved - b))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    rotation = vt.T @ np.diag([1, 1, d]) @ u.T
    return rotation, b - rotation @ a


@pytest.mark.parametrize("interpolation", [False, True])
def test_skinned_birds_show_the_pose_of_their_own_frame(fresh, applying, registry, sim, interpolation):
    _params, ob = _flock(fresh, applying, registry, "flocking_skinned", count=60, frame_end=14,
                         frame_interpolation=interpolation)
    bird = sim["bird"]
    rest = np.array(bird.rest()[0], np.float32)
    v = len(rest)
    poses = bird.poses(32).reshape(32, v, 3)  # 24 fps x 1 s: 32 poses
    fixed = slice(0, len(bird.BODY) + len(bird.TAIL))  # body and tail: the same in every pose
    fresh.frame_set(14)
    geo = ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).evaluated_geometry()
    co = np.empty(len(geo.mesh.vertices) * 3, np.float32)
    geo.mesh.attributes["position"].data.foreach_get("vector", co)
    birds = co.reshape(60, v, 3)
    used, blended = set(), 0
    for verts in birds:
        rotation, move = _kabsch(rest[fixed], verts[fixed])
        local = (verts - move) @ rotation  # back into the bird's own space
        errors = np.abs(local[None] - poses).max(axis=(1, 2))
        if not interpolation:
            assert errors.min() < 1e-4, "a bird between poses with Frame Interpolation off"
            used.add(int(errors.argmin()))
            continue
        # Between pose k and k + 1 (wrapped) by some t: the least-squares t leaves no residual.
        fits = []
        for k in range(32):
            a, b = poses[k], poses[(k + 1) % 32]
            t = float(np.clip(((local - a) * (b - a)).sum() / max(((b - a) ** 2).sum(), 1e-12), 0, 1))
            fits.append((np.abs(local - (a + t * (b - a))).max(), t))
        residual, t = min(fits)
        assert residual < 1e-4
        blended += 0.02 < t < 0.98
    if interpolation:
        assert blended > 30  # most birds sit between two poses
    else:
        assert len(used) > 8  # birds are in many different poses


# Each system baked to frame 20 in a small scene of its own: (recipe, values, camera height).
SAVED = (("particles", {"count": 4000, "point_size": 4.0}, 14.0),
         ("flocking", {"count": 300, "bird_scale": 2.0}, 40.0),
         ("flocking_skinned", {"count": 300, "bird_scale": 2.0}, 40.0))


def test_saved_bakes_render_frame_20_the_same_without_the_addon(fresh, applying, registry, tmp_path):
    """Every system: baked, saved, rendered at frame 20 in both engines here and again in a fresh process with no
    add-on installed (one process for the three files, each handed to it when saved: it renders one system while
    this process bakes the next)."""
    before = {}
    reopener = helpers.Reopener(tmp_path, timeout=600)
    try:
        for recipe_id, values, height in SAVED:
            bpy.ops.wm.read_homefile(use_empty=True)
            scene = bpy.context.scene
            helpers.setup(scene, 64, 48)
            scene.render.film_transparent = False
            cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
            cam.location = (0.0, 0.0, height)
            scene.collection.objects.link(cam)
            scene.camera = cam
            helpers.black_world(scene)
            scene.world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.5, 0.5, 0.5, 1.0)
            helpers.sun(scene, (0.3, 0.2, 0.0))
            recipe = registry.get(recipe_id)
            params = recipe.resolve({**values, "frame_end": 20})
            applying.apply_recipe(recipe, scene, [], params)
            applying.run_bake(recipe, scene, params, report=lambda line: None)
            scene.frame_set(20)
            # As helpers.render sets them below. Both processes render the same settings and must agree exactly,
            # so EEVEE's one sample proves as much as more would (each costs seconds on llvmpipe).
            samples = {"cycles": 4, "eevee": 1}
            scene.cycles.samples, scene.eevee.taa_render_samples = samples["cycles"], samples["eevee"]
            scene.cycles.use_denoising = False
            scene.render.image_settings.file_format = "OPEN_EXR"
            scene.render.image_settings.color_depth = "32"
            blend = tmp_path / f"{recipe_id}.blend"
            bpy.ops.wm.save_as_mainfile(filepath=str(blend))
            reopener.add(blend, ("cycles", "eevee"))
            for engine in ("cycles", "eevee"):
                image = helpers.render(scene, engine, samples=samples[engine], name=f"{recipe_id}_saved")
                assert np.abs(image[..., :3] - 0.5).max() > 0.3, (recipe_id, engine)  # the system shows on grey
                before[recipe_id, engine] = image
    finally:
        run = reopener.finish()
    assert run.returncode == 0, run.stdout[-2000:]
    for (recipe_id, engine), image in before.items():
        after = helpers.read(tmp_path / f"reopened_{recipe_id}_{engine}.exr")
        assert np.abs(after - image).max() < 1e-5, (recipe_id, engine)


def test_particle_colour_follows_life_as_the_chapter(fresh, applying, registry):
    """One big particle per life value, frozen at frame 1 (no step): its rendered colour is the chapter's
    (1 - l + 0.1, l + 0.1, 1) with l = life / 4, clamped, blended over black by its alpha l (clamped)."""
    scene = fresh
    helpers.setup(scene, 48, 48)
    scene.render.film_transparent = False
    helpers.black_world(scene)
    cam = helpers.ortho_camera(scene, (0, 0, 10), (0, 0, 0), 2.0)
    del cam
    recipe, params, ob = _particles(scene, applying, registry, count=1, frame_end=1, point_size=40.0)
    life = float(_cloud(ob, 1, "life")["life"][0])
    pixels = helpers.render(scene, "cycles", samples=4, name="particle_colour")
    centre = pixels[20:28, 20:28, :3].reshape(-1, 3).mean(0)
    lerp = life / 4
    expected = np.clip([1 - lerp + 0.1, lerp + 0.1, 1.0], 0, 1) * min(lerp, 1.0)
    assert centre == pytest.approx(expected, abs=0.01)
    assert not math.isnan(life)


def test_the_simulation_runs_outside_blender_and_caches_its_kernels_in_the_extension_folder(fresh, applying, registry,
                                                                                            sim, urp):
    """The bake's kernels run in a process of their own (no numba, so no second LLVM, in Blender's), and numba
    keeps what it compiled in the extension's user folder."""
    if importlib.util.find_spec("numba") is None:
        pytest.skip("numba is not installed here")
    _particles(fresh, applying, registry, count=100, frame_end=3)
    assert "numba" not in sys.modules, "numba was imported into Blender's process (by the bake, or a test before)"
    cache = bpy.utils.extension_path_user(urp.__name__, path="numba_cache")
    assert cache.startswith(os.environ["BLENDER_USER_RESOURCES"]), cache
    assert any(name.endswith(".nbi") for _root, _dirs, files in os.walk(cache) for name in files)


def test_the_sidebar_says_what_is_baked_and_reapplying_keeps_it(fresh, applying, registry):
    recipe = registry.get("flocking")
    status = recipe.hooks.status
    assert status(fresh) == "No system yet: Apply to Scene creates Flocking"
    params = recipe.resolve({"count": 50, "frame_end": 5})
    applying.apply_recipe(recipe, fresh, [], params)
    applied = status(fresh).splitlines()[0]  # 5 frames of 50 positions and headings, and their meta files
    assert re.fullmatch(r"Applied: 50 boids, frames 1-5 \(bake: 8\.\d\d kB\)", applied), applied
    assert status(fresh).splitlines() == [applied, "URP Flock: not baked"]
    applying.run_bake(recipe, fresh, params, report=lambda line: None)
    assert status(fresh).splitlines() == [applied, "URP Flock: frames 1-5 baked, in .blend"]
    # Applying again changes the drawing and keeps the bake.
    before = _instances(helpers.system(fresh, "flocking"), 3)
    applying.apply_recipe(recipe, fresh, [], recipe.resolve({**params, "bird_scale": 2.0}))
    after = _instances(helpers.system(fresh, "flocking"), 3)
    assert len(after) == 50 and np.allclose(after[:, :3, :3], 2.0 * before[:, :3, :3], atol=1e-6)
    assert np.array_equal(after[:, :3, 3], before[:, :3, 3])
    bpy.ops.urp.clear(recipe="flocking")
    assert status(fresh).splitlines()[1] == "URP Flock: not baked"
    assert len(_instances(helpers.system(fresh, "flocking"), 3)) == 0  # the bake is gone from the render too


def test_a_failing_simulation_is_reported_and_keeps_the_previous_bake(fresh, applying, registry, urp, monkeypatch):
    recipe, params, ob = _particles(fresh, applying, registry, count=200, frame_end=4)
    before = _cloud(ob, 3, "position")["position"]
    compute = importlib.import_module(f"{urp.__name__}.addon.impl.compute")
    real = compute._job

    def broken(*args):
        job = real(*args)
        del job["targets"]  # the worker meets a job it cannot run
        return job

    monkeypatch.setattr(compute, "_job", broken)
    with pytest.raises(registry.RecipeError, match="The simulation failed: KeyError"):
        applying.run_bake(recipe, fresh, recipe.resolve({**params, "seed": 5}), report=lambda line: None)
    assert np.array_equal(_cloud(ob, 3, "position")["position"], before)


@pytest.mark.parametrize("recipe_id, values, message", [
    ("particles", {"target": "Nope"}, "Target: no object named 'Nope'"),
    ("flocking", {"bird": "Camera"}, "Bird: 'Camera' is a camera, not a mesh"),
    ("flocking_skinned", {"clip_length": "nan"}, "clip_length must be a finite number"),
    ("flocking", {"count": 0}, "count must be between 1"),
])
def test_bad_input_is_refused_naming_it_and_nothing_changes(fresh, applying, registry, recipe_id, values, message):
    fresh.collection.objects.link(bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera")))
    recipe = registry.get(recipe_id)
    before = {name: len(getattr(bpy.data, name)) for name in ("objects", "meshes", "node_groups", "materials")}
    with pytest.raises((registry.RecipeError, ValueError), match=message):
        applying.apply_recipe(recipe, fresh, [], recipe.resolve(values))
    assert {name: len(getattr(bpy.data, name)) for name in before} == before


def _bake_with_blender(scene, directory):
    """A 5-point cloud with a float ``life`` = index, baked by Blender itself through a Bake node: (the frame's
    meta JSON, its blob's bytes, the Bake node)."""
    import json

    ob = bpy.data.objects.new("Reference", bpy.data.meshes.new("Reference"))
    scene.collection.objects.link(ob)
    group = bpy.data.node_groups.new("Reference bake", "GeometryNodeTree")
    group.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    points = group.nodes.new("GeometryNodePoints")
    points.inputs["Count"].default_value = 5
    points.inputs["Radius"].default_value = 0.25
    position = group.nodes.new("ShaderNodeCombineXYZ")
    index = group.nodes.new("GeometryNodeInputIndex")
    store = group.nodes.new("GeometryNodeStoreNamedAttribute")
    store.data_type = "FLOAT"
    store.inputs["Name"].default_value = "life"
    bake = group.nodes.new("GeometryNodeBake")
    bake.bake_items.clear()
    bake.bake_items.new("GEOMETRY", "Geometry")
    out = group.nodes.new("NodeGroupOutput")
    group.links.new(index.outputs[0], position.inputs["X"])
    group.links.new(position.outputs[0], points.inputs["Position"])
    group.links.new(points.outputs[0], store.inputs[0])
    group.links.new(index.outputs[0], next(s for s in store.inputs if s.name == "Value" and s.enabled))
    group.links.new(store.outputs[0], bake.inputs[0])
    group.links.new(bake.outputs[0], out.inputs[0])
    mod = ob.modifiers.new("Reference", "NODES")
    mod.node_group = group
    item = mod.bakes[0]
    item.bake_mode = "ANIMATION"
    item.use_custom_simulation_frame_range = True
    item.frame_start = item.frame_end = 1
    item.use_custom_path = True
    item.directory = str(directory)
    item.bake_target = "DISK"
    with bpy.context.temp_override(object=ob, active_object=ob, selected_objects=[ob]):
        assert bpy.ops.object.geometry_node_bake_single(session_uid=ob.session_uid, modifier_name=mod.name,
                                                         bake_id=item.bake_id) == {"FINISHED"}
    meta = json.loads((directory / "meta" / "00001_00000.json").read_text())
    return meta, (directory / "blobs" / "00001_00000.blob").read_bytes(), bake


def test_our_bake_frames_are_what_this_blender_writes_itself(fresh, urp, tmp_path):
    """Blender's bake format is no interchange format and differs between versions (the item key, the name key,
    extra fields): the frame we write for the same point cloud equals, key for key and byte for byte, the frame
    this Blender bakes itself, except for the radius, which Blender stores and we leave to the drawing."""
    import json

    bakefile = importlib.import_module(f"{urp.__name__}.addon.sim.bakefile")
    compat = importlib.import_module(f"{urp.__name__}.compat")
    theirs, their_blob, bake = _bake_with_blender(fresh, tmp_path / "blender")
    xyz = np.zeros((5, 3), np.float32)
    xyz[:, 0] = np.arange(5)
    life = np.arange(5, dtype=np.float32)
    bakefile.write_frame(str(tmp_path / "ours"), 1, 5, [("position", "FLOAT_VECTOR", xyz), ("life", "FLOAT", life)],
                         layout=compat.bake_layout(bake))
    ours = json.loads((tmp_path / "ours" / "meta" / "00001_00000.json").read_text())
    our_blob = (tmp_path / "ours" / "blobs" / "00001_00000.blob").read_bytes()

    def without_radius(meta):
        (item,) = meta["items"].values()
        cloud = item["data"]["pointcloud"]
        cloud["attributes"] = [a for a in cloud["attributes"] if a["name"] != "radius"]
        return meta

    def arrays(meta, blob):
        (item,) = meta["items"].values()
        return {a["name"]: blob[a["data"]["start"]:a["data"]["start"] + a["data"]["size"]]
                for a in item["data"]["pointcloud"]["attributes"]}

    their_arrays, our_arrays = arrays(theirs, their_blob), arrays(ours, our_blob)
    assert {k: their_arrays[k] for k in our_arrays} == our_arrays  # the same bytes for position and life
    theirs, ours = without_radius(theirs), without_radius(ours)
    for meta in (theirs, ours):  # offsets into the blob differ by the radius Blender stores between
        (item,) = meta["items"].values()
        for a in item["data"]["pointcloud"]["attributes"]:
            del a["data"]["start"]
    assert ours == theirs
