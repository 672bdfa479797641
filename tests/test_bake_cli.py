"""scripts/bake.py, the farm's bake-only step, and the farm states it and the sidebar read (addon/farm.py), without a
farm: a file with particles applied, baked next to itself, then its folder lost."""

import json
import subprocess
import sys

from conftest import ROOT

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
    assert (tmp_path / "urp_bake" / "URP_Particles").is_dir()
    *states, lines = _states(blend)
    assert states == [["next to the .blend", "", "//urp_bake/URP_Particles"]]
    assert lines == [["Farm: bake next to the .blend (//urp_bake/URP_Particles): copy it with the file", False]]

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
        (["--blend", str(junk)], 1, "cannot open"),
        (["--frames", "1-3"], 2, "unrecognized arguments"),
    ]
    for args, code, message in cases:
        run = subprocess.run([sys.executable, BAKE, *args], capture_output=True, text=True, timeout=300)
        lines = [line for line in run.stderr.splitlines() if line.startswith("bake.py: error:")]
        assert run.returncode == code, (args, run.stdout[-1000:], run.stderr[-1000:])
        assert len(lines) == 1 and message in lines[0], (args, run.stderr[-1000:])
        assert "Traceback" not in run.stderr, (args, run.stderr[-1000:])
    assert junk.read_bytes() == b"not a blend file"
