"""Live mode of the compute recipes as a user gets it (docs/simulations.md, "Live mode"): after Apply the system
steps as the frame advances, with no bake; the frames it shows are the frames a bake of the same values freezes,
bit for bit; going back to the start resets it; a sidebar edit takes effect at the next step (or resets); a jump
over the bake limit is refused with nothing changed; a dead simulation process is a status line, not a crash."""

import importlib
import os
import signal

import bpy
import numpy as np
import pytest

import helpers


@pytest.fixture
def live(urp):
    return importlib.import_module(f"{urp.__name__}.addon.impl.compute_live")


def _seen(ob, frame):
    """What the system draws at ``frame``: every attribute of its evaluated points, instances or mesh."""
    bpy.context.scene.frame_set(frame)
    geo = ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).evaluated_geometry()
    held = geo.instances_pointcloud()
    instances = geo.pointcloud is None and held is not None and len(held.points) > 0
    cloud = geo.pointcloud or (held if instances else geo.mesh)
    out = {}
    for attr in cloud.attributes:
        if attr.name.startswith(".") or attr.data_type not in ("FLOAT", "FLOAT_VECTOR", "FLOAT4X4", "INT"):
            continue
        if instances and attr.name == "position":  # 4.5's instances cloud reads no positions: the transforms hold them
            continue
        width = {"FLOAT": 1, "INT": 1, "FLOAT_VECTOR": 3, "FLOAT4X4": 16}[attr.data_type]
        data = np.empty(len(attr.data) * width, np.int32 if attr.data_type == "INT" else np.float32)
        attr.data.foreach_get("vector" if width == 3 else "value", data)
        out[attr.name] = data
    return out


def _same(a, b):
    """Bit for bit, over the attributes both draw (a bake's points carry no radius of their own)."""
    common = set(a) & set(b) - {"radius"}
    return bool(common) and all(a[k].tobytes() == b[k].tobytes() for k in common), sorted(common)


@pytest.fixture
def mouse(fresh):
    target = bpy.data.objects.new("Mouse", None)
    fresh.collection.objects.link(target)
    for frame, x, y in ((1, -2.0, 1.0), (30, 2.0, -1.0)):
        target.location = (x, y, 0.5)
        target.keyframe_insert("location", frame=frame)
    fresh.render.fps, fresh.render.fps_base = 24, 1.0
    return fresh


# A moving target (Mouse, keyed) steps in frame_change_post, after the frame's evaluation; a still one (the
# particles' own target, a flock with no Target) in frame_change_pre, before it (addon/impl/compute_live.py).
CASES = [("particles", {"count": 1000, "target": "Mouse"}, ("position", "life")),
         ("particles", {"count": 1000}, ("position", "life")),
         ("flocking", {"count": 100}, ("instance_transform", "heading")),
         ("flocking_skinned", {"count": 100}, ("position", "frame"))]
IDS = ["particles", "particles-still-target", "flocking", "flocking_skinned"]


@pytest.mark.parametrize("recipe_id, values, drawn", CASES, ids=IDS)
def test_live_frames_are_the_baked_frames_bit_for_bit(mouse, applying, registry, live, tmp_path, recipe_id, values,
                                                      drawn):
    scene = mouse
    recipe = registry.get(recipe_id)
    params = recipe.resolve({**values, "frame_end": 30})
    assert params["mode"] == "LIVE"  # the default after Apply
    applying.apply_recipe(recipe, scene, [], params)
    ob = helpers.system(scene, recipe_id)
    shown, states = {}, {}
    for frame in range(1, 31):  # each frame one step on: playback
        shown[frame] = _seen(ob, frame)
        if frame in (2, 17, 30):
            states[frame] = live.state(ob, str(tmp_path / f"state{frame}.npz"))
    assert "Live: frame 30" in recipe.hooks.status(scene)
    assert not [n for n in os.listdir(tmp_path) if not n.startswith("state")], "Live wrote files"
    assert set(drawn) <= set(shown[30]), sorted(shown[30])
    assert not shown[30][drawn[0]].tobytes() == shown[1][drawn[0]].tobytes()  # it moves
    # Back to the start: the seed's start state; playing again gives the same states (velocities, directions too).
    assert _same(_seen(ob, 1), shown[1])[0]
    for frame in range(2, 18):
        _seen(ob, frame)
    again = live.state(ob, str(tmp_path / "again.npz"))
    assert sorted(again) == sorted(states[17]) and all(np.array_equal(again[k], states[17][k]) for k in again)
    assert ("velocity" if recipe_id == "particles" else "direction") in again
    # Bake freezes the same frames and switches to Baked: the drawn geometry is the bake's now.
    applying.run_bake(recipe, scene, params, report=lambda line: None)
    assert not live.is_live(ob, recipe) and len(ob.data.vertices) == 0
    for frame in (30, 1, 17, 2, 29):
        same, names = _same(_seen(ob, frame), shown[frame])
        assert same and set(drawn) <= set(names), (frame, names)


def test_a_sidebar_edit_steps_on_and_the_bake_replays_it(fresh, applying, registry, live):
    scene = fresh
    recipe = registry.get("flocking")
    assert bpy.ops.urp.apply_flocking(count=100, frame_end=20) == {"FINISHED"}
    ob = helpers.system(scene, "flocking")
    shown = {frame: _seen(ob, frame) for frame in range(1, 11)}
    scene.urp.flocking.boid_speed = 2.0  # the sidebar, no Apply: the next step runs at this speed
    shown.update({frame: _seen(ob, frame) for frame in range(11, 21)})
    assert '"boid_speed": 2.0' in ob["urp_applied"]  # what Bake bakes, and the status line shows
    steps = np.diff([shown[f]["instance_transform"].reshape(-1, 4, 4)[:, 3, :3] for f in (9, 10, 19, 20)], axis=0)
    speed = np.linalg.norm(steps, axis=-1).mean(axis=1) * scene.render.fps
    assert speed[0] > 3 and speed[2] < 3, speed  # about 6 m/s before, 2 m/s after
    applying.run_bake(recipe, scene, registry.get("flocking").hooks.applied(scene), report=lambda line: None)
    for frame in (5, 11, 20):
        assert _same(_seen(ob, frame), shown[frame])[0], frame
    assert scene.urp.flocking.mode == "BAKED"  # Bake switched the sidebar's Mode too
    scene.urp.flocking.mode = "LIVE"  # and back, in the sidebar: live again at the next frame change
    assert len(_seen(ob, 12)["instance_transform"]) == 100 * 16 and live.is_live(ob, recipe)
    assert "Live: frame 12" in recipe.hooks.status(scene)
    # Count and seed reset: a new flock, from its start state to the frame shown.
    assert bpy.ops.urp.apply_flocking(count=100, frame_end=20, mode="LIVE") == {"FINISHED"}
    scene.urp.flocking.count = 40
    assert len(_seen(ob, 6)["instance_transform"]) == 40 * 16


def test_a_jump_over_the_budget_is_refused_and_nothing_changes(fresh, applying, registry, live, prefs):
    scene = fresh
    recipe = registry.get("particles")
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"count": 1000}))
    ob = helpers.system(scene, "particles")
    before = _seen(ob, 2)
    prefs.bake_limit = 0.001  # 1 MB: frames 3-200 of 1000 particles would bake 3.2 MB
    after = _seen(ob, 200)
    assert _same(after, before)[0]
    line = recipe.hooks.status(scene)
    assert "Refused frame 200: simulating frames 3-200 live (1,000 particles x 198 frames" in line, line
    assert "over the bake limit of 1 MB" in line and "Live: frame 2" in line
    prefs.bake_limit = 4.0
    assert not _same(_seen(ob, 3), before)[0]  # one step on from frame 2
    assert "Live: frame 3" in recipe.hooks.status(scene) and "Refused" not in recipe.hooks.status(scene)


def test_a_dead_simulation_is_a_status_line_and_the_frame_goes_on(fresh, applying, registry, live, capsys):
    scene = fresh
    recipe = registry.get("particles")
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"count": 500}))
    ob = helpers.system(scene, "particles")
    _seen(ob, 2)
    os.kill(live.SESSIONS[ob.session_uid].client.process.pid, signal.SIGKILL)
    _seen(ob, 3)
    _seen(ob, 4)
    assert "Live stopped: the simulation process stopped" in recipe.hooks.status(scene)
    assert capsys.readouterr().out.count("URP Live: Live stopped") == 1  # said once, no traceback each frame
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"count": 500}))  # applied again, it runs again
    assert len(_seen(ob, 5)["position"]) == 500 * 3


def test_a_live_start_removes_the_maps_killed_processes_left(fresh, applying, registry, live):
    """A Blender killed with SIGKILL leaves its frame map in /dev/shm (memory): the next live start removes the maps
    whose process is gone, and keeps a running process's and any other file."""
    import subprocess
    import sys

    folder = live.live.map_folder()
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()  # a pid no process has now (reused only after the kernel's pid range wraps)
    names = {"dead": f"{live.live.MAP_PREFIX}{gone.pid}-killed{live.live.MAP_SUFFIX}",
             "running": f"{live.live.MAP_PREFIX}{os.getppid()}-running{live.live.MAP_SUFFIX}",
             "other": f"{live.live.MAP_PREFIX}{gone.pid}.notes"}
    paths = {key: os.path.join(folder, name) for key, name in names.items()}
    for path in paths.values():
        with open(path, "wb") as fh:
            fh.write(b"\0" * 64)
    try:
        recipe = registry.get("particles")
        applying.apply_recipe(recipe, fresh, [], recipe.resolve({"count": 200}))
        ob = helpers.system(fresh, "particles")
        assert len(_seen(ob, 2)["position"]) == 200 * 3  # live: its process started, its map made
        assert not os.path.exists(paths["dead"])
        assert os.path.exists(paths["running"]) and os.path.exists(paths["other"])
        own = live.SESSIONS[ob.session_uid].client.path
        assert os.path.basename(own).startswith(f"{live.live.MAP_PREFIX}{os.getpid()}-") and os.path.exists(own)
    finally:
        for path in paths.values():
            if os.path.exists(path):
                os.remove(path)


def test_a_live_system_saved_opens_and_renders_without_the_addon(fresh, applying, registry, tmp_path):
    """A file saved while a system is live holds no live state (its mesh is emptied while saving, filled again
    after): opened where the add-on is not installed it renders nothing of the system, and no error."""
    scene = fresh
    helpers.setup(scene, 32, 24)
    scene.render.film_transparent = False
    helpers.black_world(scene)
    helpers.ortho_camera(scene, (0.0, 0.0, 30.0), (0.0, 0.0, 0.0), 40.0)
    recipe = registry.get("particles")
    applying.apply_recipe(recipe, scene, [], recipe.resolve({"count": 2000, "frame_end": 20}))
    ob = helpers.system(scene, "particles")
    for frame in range(1, 6):
        scene.frame_set(frame)
    assert len(ob.data.vertices) == 2000  # live: the system's mesh holds the state of frame 5
    blend = tmp_path / "live.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    assert len(ob.data.vertices) == 2000, "saving took the live state away from the open file"
    reopener = helpers.Reopener(tmp_path, timeout=300)
    reopener.add(blend, ["cycles"])
    run = reopener.finish()
    assert run.returncode == 0 and "RENDERED" in run.stdout and "Error" not in run.stdout, run.stdout[-2000:]
    image = helpers.read(tmp_path / "reopened_live_cycles.png")
    assert image[..., :3].max() < 0.02  # a black world and no particles: nothing of the live state was saved
    here = helpers.render(scene, "cycles", samples=1, name="live_here")  # the open file still draws them
    assert here[..., :3].max() > 0.1
