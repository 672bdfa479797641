"""Bakes as a user gets them: Bake bakes what was applied (a script's or the redo panel's values, not
the sidebar's), the sidebar says what was applied, a bake's estimate is the bytes it writes, a bake over the
Bake Limit or past the frames a bake holds is refused before anything is made, and staging left by a killed
bake is removed by the next one."""

import importlib
import json
import os
import re
import socket
import subprocess
import sys

import bpy
import pytest

import helpers

from conftest import bake_folder

PARTICLES = bake_folder("URP Particles")  # the demo system's bake folder


@pytest.fixture
def compute(urp):
    return importlib.import_module(f"{urp.__name__}.addon.impl.compute")


@pytest.fixture
def budget(urp):
    return importlib.import_module(f"{urp.__name__}.addon.sim.budget")


def _points(ob, frame):
    bpy.context.scene.frame_set(frame)
    geometry = ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).evaluated_geometry()
    cloud = geometry.pointcloud
    return 0 if cloud is None else len(cloud.points)


def _folder_bytes(folder):
    return sum(os.path.getsize(os.path.join(root, name)) for root, _dirs, names in os.walk(folder) for name in names)


def test_bake_bakes_the_values_a_script_applied_not_the_sidebars(fresh, registry):
    settings = fresh.urp.particles
    settings.count, settings.frame_end = 300, 6  # the sidebar says otherwise (its defaults would be 1.6 GB)
    assert bpy.ops.urp.apply_particles(count=200, frame_end=4) == {"FINISHED"}
    ob = helpers.system(fresh, "particles")
    status = registry.get("particles").hooks.status
    # 200 x 16 bytes a frame and its meta file (its keys differ a little between Blender versions)
    assert re.fullmatch(r"Applied: 200 particles, frames 1-4 \(bake: 14\.\d kB\)", status(fresh).splitlines()[0])
    assert bpy.ops.urp.bake(recipe="particles") == {"FINISHED"}
    assert ob["urp_baked"] == "1 4 PACKED"
    assert [_points(ob, f) for f in (1, 4)] == [200, 200]
    assert status(fresh).splitlines()[1] == "URP Particles: frames 1-4 baked, in .blend"
    # The redo panel (the operator run again with other values) is an apply too: Bake follows it.
    assert bpy.ops.urp.apply_particles(count=150, frame_end=3, seed=2) == {"FINISHED"}
    assert bpy.ops.urp.bake(recipe="particles") == {"FINISHED"}
    assert ob["urp_baked"] == "1 3 PACKED" and _points(ob, 3) == 150
    assert json.loads(ob["urp_applied"])["seed"] == 2


def test_a_target_renamed_after_the_apply_is_still_the_bakes(fresh, registry):
    target = bpy.data.objects.new("Mouse", None)
    fresh.collection.objects.link(target)
    assert bpy.ops.urp.apply_particles(count=50, frame_end=2, target="Mouse") == {"FINISHED"}
    target.name = "Cat"
    assert bpy.ops.urp.bake(recipe="particles") == {"FINISHED"}
    assert _points(helpers.system(fresh, "particles"), 2) == 50


@pytest.mark.parametrize("recipe_id, values", [
    ("particles", {"count": 200, "frame_end": 4}),
    ("flocking_skinned", {"count": 30, "frame_start": 3, "frame_end": 7}),  # three attributes a frame
])
def test_the_estimate_is_the_bytes_the_bake_writes(fresh, applying, registry, compute, tmp_path, recipe_id, values):
    recipe = registry.get(recipe_id)
    params = recipe.resolve({**values, "storage": "DISK"})
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "shot.blend"))
    applying.apply_recipe(recipe, bpy.context.scene, [], params)
    ob = helpers.system(bpy.context.scene, recipe_id)
    mod = next(m for m in ob.modifiers if m.type == "NODES")
    estimate = compute._estimate(recipe, params, compute.compat.bake_layout(compute._bake_node(mod)))
    applying.run_bake(recipe, bpy.context.scene, params, report=lambda line: None)
    folder = tmp_path / "urp_bake" / bake_folder(ob.name)
    written = _folder_bytes(folder)
    print(f"{recipe_id} {values}: estimate {estimate.bytes} bytes ({estimate.describe()}), written {written}")
    assert written == estimate.bytes
    assert len(os.listdir(folder / "meta")) == estimate.frames == values["frame_end"] - values.get("frame_start", 1) + 1


def test_a_bake_over_the_limit_is_refused_before_anything_is_made(fresh, applying, registry, budget, prefs, tmp_path):
    recipe = registry.get("particles")
    small = recipe.resolve({"count": 100, "frame_end": 2, "storage": "DISK"})
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "shot.blend"))
    applying.apply_recipe(recipe, bpy.context.scene, [], small)
    applying.run_bake(recipe, bpy.context.scene, small, report=lambda line: None)
    before = sorted(os.listdir(tmp_path / "urp_bake" / PARTICLES / "meta"))
    ob = helpers.system(bpy.context.scene, "particles")
    big = recipe.resolve({"count": 200_000, "frame_end": 10, "storage": "DISK"})  # 3.2 MB a frame, 32 MB
    prefs.bake_limit = 0.01
    with pytest.raises(budget.BakeTooLarge) as refused:
        applying.run_bake(recipe, bpy.context.scene, big, report=lambda line: None)
    message = str(refused.value)
    assert message.startswith("The bake would write 32 MB (200,000 particles x 10 frames x 3.2 MB a frame = 32 MB, "
                              "about "), message
    assert "over the bake limit of 10 MB" in message and "Preferences > Add-ons > URP Cookbook > Bake Limit" in message
    # The sidebar's Bake says the same and changes nothing.
    applying.apply_recipe(recipe, bpy.context.scene, [], big)
    with pytest.raises(RuntimeError, match="over the bake limit of 10 MB"):
        bpy.ops.urp.bake(recipe="particles")
    assert sorted(os.listdir(tmp_path / "urp_bake")) == [PARTICLES]  # no staging was made
    assert sorted(os.listdir(tmp_path / "urp_bake" / PARTICLES / "meta")) == before
    assert ob["urp_baked"] == "1 2 DISK"
    prefs.bake_limit = 0.04  # raised, it bakes
    assert bpy.ops.urp.bake(recipe="particles") == {"FINISHED"}
    assert ob["urp_baked"] == "1 10 DISK"


def test_a_bake_past_the_frames_a_bake_holds_is_refused(fresh, applying, registry, budget):
    recipe = registry.get("flocking")
    params = recipe.resolve({"count": 1, "frame_end": budget.MAX_FRAMES + 1})  # 43 MB: under the limit
    applying.apply_recipe(recipe, fresh, [], params)
    with pytest.raises(budget.BakeTooLarge, match=r"frames 1-100001 \(100,001 frames, 1 boid x 100,001 frames x "
                                                  r"4\d\d bytes a frame = 4\d.\d MB, about .*\) is past the 100,000 "
                                                  r"frames a bake can hold"):
        applying.run_bake(recipe, fresh, params, report=lambda line: None)
    assert "urp_baked" not in helpers.system(fresh, "flocking")


def test_the_next_bake_removes_staging_that_killed_bakes_left(fresh, applying, registry, tmp_path):
    recipe = registry.get("particles")
    params = recipe.resolve({"count": 100, "frame_end": 2, "storage": "DISK"})
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "shot.blend"))
    applying.apply_recipe(recipe, bpy.context.scene, [], params)
    folder = tmp_path / "urp_bake"
    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    host = socket.gethostname()
    killed = folder / f".staging-{host}-{int(gone.stdout)}-abc123"  # its process has ended: stale
    running = folder / f".staging-{host}-{os.getpid()}-def456"  # a bake of a process still running: kept
    elsewhere = folder / ".staging-farm-node-7-77-ghi789"  # another machine's, untouched for two days: stale
    fresh_elsewhere = folder / ".staging-farm-node-7-78-jkl012"  # another machine's, changed now: kept
    for staging in (killed, running, elsewhere, fresh_elsewhere):
        (staging / "meta").mkdir(parents=True)
        (staging / "meta" / "00001_00000.json").write_text("{}")
    old = os.path.getmtime(elsewhere) - 2 * 86400
    for path in (elsewhere, elsewhere / "meta"):
        os.utime(path, (old, old))
    applying.run_bake(recipe, bpy.context.scene, params, report=lambda line: None)
    assert sorted(os.listdir(folder)) == sorted([PARTICLES, running.name, fresh_elsewhere.name])
    # A bake folder's ".previous" (the bake it replaced, kept during the swap) left by a kill is removed too.
    (folder / (PARTICLES + ".previous") / "meta").mkdir(parents=True)
    applying.run_bake(recipe, bpy.context.scene, params, report=lambda line: None)
    assert PARTICLES + ".previous" not in os.listdir(folder)
    assert _points(helpers.system(bpy.context.scene, "particles"), 2) == 100
