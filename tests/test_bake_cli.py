"""scripts/bake.py, the farm's bake-only step, and the farm states it and the sidebar read (addon/farm.py), without a
farm: a file with particles applied, baked next to itself, then its folder lost."""

import importlib
import json
import subprocess
import sys

from conftest import ROOT, source_package

FOLDER = importlib.import_module(f"{source_package().__name__}.addon.sim.staging").folder_name("URP Particles")

BAKE = str(ROOT / "scripts" / "bake.py")

PREAMBLE = f"""
import json, shutil, sys, bpy
sys.path.insert(0, {str(ROOT / "scripts")!r})
import _package
from importlib import import_module
pkg = _package.load()
registry = import_module(pkg.__name__ + ".addon").load()
properties = import_module(pkg.__name__ + ".addon.properties")
farm = import_module(pkg.__name__ + ".addon.farm")
properties.register()
"""


def _python(script, timeout=300):
    run = subprocess.run([sys.executable, "-c", PREAMBLE + script + "\nproperties.unregister()\n"],
                         capture_output=True, text=True, timeout=timeout)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    return json.loads(run.stdout.strip().splitlines()[-1])


def _states(blend):
    return _python(f"""
bpy.ops.wm.open_mainfile(filepath={str(blend)!r})
recipe = registry.get("particles")
print(json.dumps([[s.where, s.problem, s.folder] for s in farm.states(bpy.context.scene)]
                 + [list(farm.panel_lines(bpy.context.scene, recipe))]))
""")


def test_bake_cli_bakes_the_files_particles_next_to_it_and_the_states_follow(tmp_path):
    blend = tmp_path / "shot.blend"
    _python(f"""
bpy.ops.wm.read_homefile(use_empty=True)
applying = import_module(pkg.__name__ + ".addon.applying")
recipe = registry.get("particles")
params = recipe.resolve({{"count": 100, "frame_end": 3, "storage": "DISK"}})
applying.apply_recipe(recipe, bpy.context.scene, [], params)
settings = bpy.context.scene.urp.particles
settings.count, settings.frame_end, settings.storage = 100, 3, "DISK"
bpy.ops.wm.save_as_mainfile(filepath={str(blend)!r})
print("[]")
""")
    *states, lines = _states(blend)
    assert states == [["in the .blend", "not baked", ""]]
    assert lines[0][1] is True and "not baked" in lines[0][0]

    run = subprocess.run([sys.executable, BAKE, "--blend", str(blend)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert "[1/1] baking particles" in run.stdout and "[3/3] frame 3: 100 particles" in run.stdout, run.stdout
    folder = FOLDER
    assert (tmp_path / "urp_bake" / folder).is_dir()
    *states, lines = _states(blend)
    assert states == [["next to the .blend", "", f"//urp_bake/{folder}"]]
    assert lines == [[f"Farm: bake next to the .blend (//urp_bake/{folder}): copy it with the file", False]]

    import shutil

    shutil.rmtree(tmp_path / "urp_bake")
    *states, lines = _states(blend)
    assert "lost its bake folder" in states[0][1] and lines[0][1] is True


def test_bake_cli_bad_arguments_exit_2_and_a_file_without_bakes_is_done(tmp_path):
    run = subprocess.run([sys.executable, BAKE, "--recipe", "toon_simple", "--blend", str(tmp_path / "none.blend")],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and "not a file" in run.stderr and len(run.stderr.strip().splitlines()) == 1
    blend = tmp_path / "empty.blend"
    _python(f"bpy.ops.wm.read_homefile(use_empty=True)\nbpy.ops.wm.save_as_mainfile(filepath={str(blend)!r})\n"
            "print('[]')")
    run = subprocess.run([sys.executable, BAKE, "--blend", str(blend), "--recipe", "toon_simple"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and "has no bake" in run.stderr.strip().splitlines()[-1], run.stderr
    run = subprocess.run([sys.executable, BAKE, "--blend", str(blend)], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0 and "nothing to bake" in run.stdout, run.stdout + run.stderr


def test_bad_arguments_exit_with_one_line_and_change_nothing(tmp_path):
    """What a farm or a user may get wrong: each refused with one line (no traceback), the file left as it was."""
    junk = tmp_path / "junk.blend"
    junk.write_bytes(b"not a blend file")
    cases = [
        (["--blend", str(tmp_path / "missing.blend")], 2, "is not a file"),
        (["--blend", str(junk), "--recipe", "nope"], 2, "unknown recipe 'nope'"),
        (["--blend", str(junk), "--recipe", "toon_simple"], 2, "recipe toon_simple has no bake"),
        (["--blend", str(junk)], 2, "cannot open"),
        (["--frames", "1-3"], 2, "unrecognized arguments"),
    ]
    for args, code, message in cases:
        run = subprocess.run([sys.executable, BAKE, *args], capture_output=True, text=True, timeout=300)
        lines = [line for line in run.stderr.splitlines() if line.startswith("bake.py: error:")]
        assert run.returncode == code, (args, run.stdout[-1000:], run.stderr[-1000:])
        assert len(lines) == 1 and message in lines[0], (args, run.stderr[-1000:])
        assert "Traceback" not in run.stderr, (args, run.stderr[-1000:])
    assert junk.read_bytes() == b"not a blend file"


RENDER = str(ROOT / "scripts" / "render.py")


def _applied_file(blend, values, sidebar=None, homefile="use_empty=True"):
    """A saved file with particles applied with ``values`` (a script's apply), its sidebar set to ``sidebar``."""
    _python(f"""
bpy.ops.wm.read_homefile({homefile})
applying = import_module(pkg.__name__ + ".addon.applying")
recipe = registry.get("particles")
applying.apply_recipe(recipe, bpy.context.scene, [], recipe.resolve({values!r}))
for key, value in {(sidebar or {})!r}.items():
    setattr(bpy.context.scene.urp.particles, key, value)
bpy.ops.wm.save_as_mainfile(filepath={str(blend)!r})
print("[]")
""")


def _frames(folder):
    """{frame file: point count} of a bake folder, read from its meta files."""
    out = {}
    for name in sorted((folder / "meta").iterdir()):
        item = next(iter(json.loads(name.read_text())["items"].values()))
        out[name.stem] = item["data"]["pointcloud"]["num_points"]
    return out


def test_bake_cli_bakes_the_values_applied_not_the_sidebars(tmp_path):
    blend = tmp_path / "shot.blend"
    _applied_file(blend, {"count": 200, "frame_end": 4, "storage": "DISK"},
                  sidebar={"count": 300, "frame_end": 6, "storage": "DISK"})
    run = subprocess.run([sys.executable, BAKE, "--blend", str(blend)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert "[4/4] frame 4: 200 particles" in run.stdout, run.stdout
    assert _frames(tmp_path / "urp_bake" / FOLDER) == {f"{f:05d}_00000": 200 for f in range(1, 5)}


def test_render_cli_bakes_the_values_it_set_without_touching_the_files_bakes(tmp_path):
    """render.py never saves the file, so its bake goes into a scratch folder removed at exit: the file's own
    bake folder is read, never replaced, and none is made beside a file that had none."""
    blend = tmp_path / "shot.blend"
    _applied_file(blend, {"count": 10, "frame_end": 2, "storage": "DISK"}, homefile="")  # the startup camera, light
    saved = blend.read_bytes()
    run = subprocess.run([sys.executable, RENDER, "--blend", str(blend), "--recipe", "particles", "--set", "count=200",
                          "--set", "frame_end=4", "--set", "storage=DISK", "--set", "mode=BAKED",  # Live bakes none
                          "--engine", "cycles", "--samples", "1", "--resolution", "32x32",
                          "--out", str(tmp_path / "p.png")],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert "[4/4] frame 4: 200 particles" in run.stdout, run.stdout
    assert not (tmp_path / "urp_bake").exists() and blend.read_bytes() == saved
    # A file with a bake of its own beside it: that bake stays byte for byte, whatever storage the run bakes with.
    run = subprocess.run([sys.executable, BAKE, "--blend", str(blend)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    before = _tree(tmp_path / "urp_bake")
    assert len(before) == 2 * 2, before.keys()  # frames 1-2, a meta and a blob each
    saved = blend.read_bytes()
    for storage in ("DISK", "PACKED"):
        run = subprocess.run([sys.executable, RENDER, "--blend", str(blend), "--recipe", "particles", "--set",
                              "count=50", "--set", "frame_end=3", "--set", f"storage={storage}", "--set",
                              "mode=BAKED", "--engine", "cycles", "--samples", "1", "--resolution", "16x16",
                              "--out", str(tmp_path / "q.png")],
                             capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
        assert _tree(tmp_path / "urp_bake") == before and blend.read_bytes() == saved, storage


def _tree(folder):
    """{relative path: bytes} of every file under ``folder``."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_bakes_over_the_limit_or_past_a_bakes_frames_are_refused_with_one_line(tmp_path):
    blend = tmp_path / "shot.blend"
    _applied_file(blend, {"count": 200_000, "frame_end": 10, "storage": "DISK"})
    saved = blend.read_bytes()
    cases = [
        ([BAKE, "--blend", str(blend), "--bake-limit", "0.01"],
         "The bake would write 32 MB (200,000 particles x 10 frames x 3.2 MB a frame = 32 MB, about"),
        ([BAKE, "--blend", str(blend), "--bake-limit", "nan"], "--bake-limit must be between 0.001 and 100000 GB"),
        ([RENDER, "--recipe", "particles", "--frame", "1048574", "--out", str(tmp_path / "x.png")],
         "(1,048,574 frames) is past the 100,000 frames a bake can hold"),
        ([RENDER, "--recipe", "flocking", "--bake-limit", "-1", "--out", str(tmp_path / "x.png")],
         "--bake-limit must be between"),
        ([RENDER, "--blend", str(blend), "--recipe", "particles", "--set", "count=200000", "--set", "frame_end=10",
          "--set", "mode=BAKED", "--bake-limit", "0.01", "--out", str(tmp_path / "x.png")],
         "over the bake limit of 10 MB"),
    ]
    for args, message in cases:
        run = subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=300)
        errors = [line for line in run.stderr.splitlines() if ": error:" in line]
        assert run.returncode == 2, (args, run.stdout[-1000:], run.stderr[-1000:])
        assert len(errors) == 1 and message in errors[0], (args, run.stderr[-1000:])
        assert "Traceback" not in run.stderr, run.stderr[-1000:]
    assert blend.read_bytes() == saved and not (tmp_path / "urp_bake").exists() and not (tmp_path / "x.png").exists()


def _tree(folder):
    """{relative path: bytes} of every file under ``folder``."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_a_bake_killed_by_sigterm_leaves_no_staging_and_keeps_the_previous_bake(tmp_path):
    import os
    import signal
    import time

    blend = tmp_path / "shot.blend"
    _applied_file(blend, {"count": 2000, "frame_end": 3, "storage": "DISK"})
    run = subprocess.run([sys.executable, BAKE, "--blend", str(blend)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    previous = _tree(tmp_path / "urp_bake")
    assert len(previous) == 6
    # Applied again for a long bake (100,000 particles, 2,000 frames: 3.2 GB), killed as a farm does: SIGTERM to
    # the task's process group (bake.py and its simulation process), a few frames in.
    _python(f"""
bpy.ops.wm.open_mainfile(filepath={str(blend)!r})
applying = import_module(pkg.__name__ + ".addon.applying")
recipe = registry.get("particles")
applying.apply_recipe(recipe, bpy.context.scene, [], recipe.resolve({{"count": 100000, "frame_end": 2000,
                                                                     "storage": "DISK", "seed": 4}}))
bpy.ops.wm.save_mainfile()
print("[]")
""")
    saved = blend.read_bytes()
    for target in ("group", "bake.py"):
        bake = subprocess.Popen([sys.executable, BAKE, "--blend", str(blend)], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, start_new_session=True)
        for line in bake.stdout:
            if "[3/2000] frame 3:" in line:
                break
        staged = [p.name for p in (tmp_path / "urp_bake").iterdir() if p.name.startswith(".staging-")]
        assert staged, "the bake stages next to where it goes"
        if target == "group":
            os.killpg(bake.pid, signal.SIGTERM)
        else:  # bake.py alone: it stops its simulation process itself
            bake.send_signal(signal.SIGTERM)
        _out, err = bake.communicate(timeout=60)
        assert bake.returncode == 143, (target, bake.returncode, err[-2000:])
        errors = [line for line in err.splitlines() if ": error:" in line]
        assert len(errors) == 1 and "stopped by SIGTERM" in errors[0] and "Traceback" not in err, err[-2000:]
        time.sleep(1.0)  # no process of the bake is left writing
        assert _tree(tmp_path / "urp_bake") == previous, target
        assert sorted(p.name for p in (tmp_path / "urp_bake").iterdir()) == [FOLDER]
        assert blend.read_bytes() == saved


# ------------------------------------------------------------------ the rule for a frame range's bake (no bpy)


def test_a_frame_range_bake_is_missing_stale_or_current_by_its_record_folder_and_range(tmp_path):
    farm = importlib.import_module(f"{source_package().__name__}.addon.farm")
    kept = tmp_path / "URP_Particles"
    (kept / "meta").mkdir(parents=True)
    (kept / "meta" / "00001_00000.json").write_text("{}")

    def state(record, path="", applied=None, settings=None):
        asked = []
        got = farm.frame_range_state("particles", "URP Particles", record, "//urp_bake/URP_Particles", str(path),
                                     applied=lambda: asked.append(1) or applied, settings=settings)
        return got, bool(asked)

    assert state("") == (farm.BakeState("particles", "URP Particles", farm.IN_FILE, "not baked"), False)
    assert state("1 4 ELSEWHERE")[0].problem == "not baked"
    packed, asked = state("1 4 PACKED", settings=(1, 4, "PACKED"))
    assert asked and packed == farm.BakeState("particles", "URP Particles", farm.IN_FILE, "", "", (1, 4))
    disk, _ = state("1 4 DISK", kept, applied=(1, 4, "DISK"), settings=(1, 9, "PACKED"))  # applied wins
    assert disk == farm.BakeState("particles", "URP Particles", farm.NEXT_TO_FILE, "", "//urp_bake/URP_Particles",
                                  (1, 4))
    assert state("1 4 DISK", kept)[0].problem == ""  # nothing says what it should be: current
    assert state("1 4 DISK", applied=(1, 4, "DISK"))[0].problem == \
        "has lost its bake folder //urp_bake/URP_Particles (keep it next to the .blend)"  # an unsaved file
    (tmp_path / "empty").mkdir()
    assert "lost its bake folder" in state("1 4 DISK", tmp_path / "empty")[0].problem
    assert state("1 4 DISK", kept, applied=(1, 6, "DISK"))[0].problem == \
        "is stale: baked frames 1-4 disk, it was applied with 1-6 disk"
    assert state("1 4 PACKED", settings=(1, 4, "DISK"))[0].problem == \
        "is stale: baked frames 1-4 packed, the settings say 1-4 disk"
