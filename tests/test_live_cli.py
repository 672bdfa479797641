"""scripts/render.py in Mode: Live (docs/cli.md, render.py): applied to a --blend file, a live simulation renders
--frame N by Live's own jump from the start state, with no bake and nothing written but --out; its picture is the
BAKED run's of the same frame; a jump past its bounds is refused with the estimate (exit 2) before it runs; a
signal during the jump exits 143/130; no simulation process outlives the run."""

import os
import signal
import subprocess
import sys
import uuid

import numpy as np

import helpers
from test_bake_cli import RENDER, _applied_file, _python, _tree

MARK = "URP_LIVE_CLI_RUN"  # in the run's environment, so its simulation processes are found (they inherit it)


def _env():
    return {**os.environ, MARK: uuid.uuid4().hex}


def _marked(env) -> list:
    """The processes still running with this run's mark in their environment (render.py's and its children's)."""
    token = f"{MARK}={env[MARK]}".encode()
    found = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/environ", "rb") as fh:
                if token in fh.read().split(b"\0"):
                    found.append(pid)
        except OSError:  # gone, or another user's
            pass
    return found


def _args(blend, out, *more):
    return [sys.executable, RENDER, "--blend", str(blend), "--recipe", "particles", "--engine", "cycles",
            "--samples", "1", "--resolution", "32x32", *more, "--out", str(out)]


def _render(blend, out, *more):
    env = _env()
    run = subprocess.run(_args(blend, out, *more), capture_output=True, text=True, timeout=300, env=env)
    assert not _marked(env), "a simulation process outlived the run"
    return run


def _errors(stderr):
    return [line for line in stderr.splitlines() if ": error:" in line]


def test_a_live_frame_renders_as_the_bake_of_it_and_writes_nothing_else(tmp_path):
    blend = tmp_path / "shot.blend"
    _applied_file(blend, {"count": 10, "frame_end": 2, "storage": "DISK"}, homefile="")  # the startup camera, light
    before = _tree(tmp_path)
    images = {}
    for name, more in (("live", ["--frame", "12"]), ("baked", ["--frame", "12", "--set", "mode=BAKED"]),
                       ("start", [])):  # no --frame: the scene's frame, the start frame: the seed's start state
        out = tmp_path / f"{name}.exr"
        run = _render(blend, out, "--set", "count=2000", "--set", "storage=DISK", *more)
        assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
        images[name] = helpers.read(out)
        out.unlink()
        assert _tree(tmp_path) == before, name  # no urp_bake/, no staging, the file byte for byte: only --out
        if name != "baked":
            assert "simulating particles live" in run.stdout and "baking" not in run.stdout, run.stdout
        if name == "live":  # one progress line a step, as a bake's
            assert "[1/11] frame 2: 2,000 particles live" in run.stdout, run.stdout
            assert "[11/11] frame 12: 2,000 particles live" in run.stdout, run.stdout
    live, baked, start = images["live"], images["baked"], images["start"]
    assert float(np.abs(live - baked).max()) < 1e-6
    assert float(np.abs(live - start).mean()) > 0.01  # the particles moved: what renders is the simulation's state


def test_a_live_jump_past_its_bounds_is_refused_with_the_estimate(tmp_path):
    blend = tmp_path / "shot.blend"
    _python(f"""
bpy.ops.wm.read_homefile()
applying = import_module(pkg.__name__ + ".addon.applying")
recipe = registry.get("particles")
applying.apply_recipe(recipe, bpy.context.scene, [], recipe.resolve({{"count": 10}}))
bpy.context.scene.frame_current = 40
bpy.ops.wm.save_as_mainfile(filepath={str(blend)!r})
print("[]")
""")
    before = _tree(tmp_path)
    cases = [  # --frame: checked before the file is opened; the scene's own frame: once open, before any step
        (["--set", "count=200000", "--frame", "12", "--bake-limit", "0.001"],
         "Refused frame 12: simulating frames 2-12 live (200,000 particles x 11 frames x 3.2 MB a frame = 35.2 MB, "
         "about 1 s) is over the bake limit of 1 MB"),
        (["--set", "count=200000", "--bake-limit", "0.01"],
         "Refused frame 40: simulating frames 2-40 live (200,000 particles x 39 frames x 3.2 MB a frame"),
        (["--set", "count=20", "--frame", "100005"], "goes past the 100,000 frames a bake can hold"),
    ]
    for more, message in cases:
        run = _render(blend, tmp_path / "x.png", *more)
        assert run.returncode == 2, (more, run.stdout[-1000:], run.stderr[-1000:])
        assert len(_errors(run.stderr)) == 1 and message in _errors(run.stderr)[0], (more, run.stderr[-1000:])
        assert "Traceback" not in run.stderr and "frame 2: " not in run.stdout, run.stdout[-1000:]
        assert _tree(tmp_path) == before, more


def test_a_signal_during_a_live_jump_stops_it_with_nothing_written(tmp_path):
    blend = tmp_path / "shot.blend"
    _applied_file(blend, {"count": 10}, homefile="")
    before = _tree(tmp_path)
    for signum, target, code in ((signal.SIGTERM, "render.py", 143), (signal.SIGINT, "group", 130)):
        env = _env()
        run = subprocess.Popen(_args(blend, tmp_path / "x.png", "--set", "count=200000", "--frame", "3000",
                                     "--bake-limit", "100"), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, env=env, start_new_session=True)
        for line in run.stdout:
            if "[3/2999] frame 4:" in line:
                break
        assert len(_marked(env)) >= 2, "render.py and its live simulation process, found by their mark"
        if target == "group":  # Ctrl-C in a terminal: the whole process group
            os.killpg(run.pid, signum)
        else:  # render.py alone: it stops its simulation process itself
            run.send_signal(signum)
        _out, err = run.communicate(timeout=60)
        assert run.returncode == code, (target, run.returncode, err[-2000:])
        assert len(_errors(err)) == 1 and "stopped by SIG" in _errors(err)[0] and "Traceback" not in err, err[-2000:]
        assert not _marked(env), "a simulation process outlived the run"
        assert _tree(tmp_path) == before, target
