"""The farm, for real: a Flamenco Manager and two Workers on loopback run scripts/farm.py's jobs with the job type
farm/urp_cookbook.js. The one stand-in is Blender itself (no binary here): the Workers' `blender` is a wrapper
running tests/fake_blender.py on the bpy module. The "baker" Worker takes only urp-bake tasks and its Blender has
the extension; the "plain" one takes only blender (render) tasks and has none.

The executables come from $URP_FLAMENCO_DIR or ../shared/flamenco beside the repository (flamenco-manager and
flamenco-worker, plain or .xz); with neither, the test is skipped.
"""

from __future__ import annotations

import json
import lzma
import math
import os
import pathlib
import queue
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.request

import bpy
import numpy as np
import pytest

import helpers
from conftest import ROOT

FARM = str(ROOT / "scripts" / "farm.py")
FRAMES_A = (1, 2, 3, 4)


def _flamenco_dir() -> pathlib.Path | None:
    given = os.environ.get("URP_FLAMENCO_DIR")
    for folder in ([pathlib.Path(given)] if given else []) + [ROOT.parent / "shared" / "flamenco"]:
        if all((folder / n).is_file() or (folder / f"{n}.xz").is_file() for n in ("flamenco-manager", "flamenco-worker")):
            return folder
    return None


FLAMENCO = _flamenco_dir()
pytestmark = pytest.mark.skipif(FLAMENCO is None, reason="no Flamenco executables: set URP_FLAMENCO_DIR to a folder "
                                "with flamenco-manager and flamenco-worker (or their .xz), or put them in "
                                "../shared/flamenco beside the repository")


def _executable(name: str, folder: pathlib.Path) -> pathlib.Path:
    """``name`` unpacked (from its .xz) into ``folder``, executable."""
    target = folder / name
    plain, packed = FLAMENCO / name, FLAMENCO / f"{name}.xz"
    if plain.is_file():
        shutil.copyfile(plain, target)
    else:
        with lzma.open(packed) as src, open(target, "wb") as dst:
            shutil.copyfileobj(src, dst, 1 << 20)
    target.chmod(0o755)
    return target


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _peak_kib(pid: int) -> int | None:
    try:
        for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    except OSError:
        return None
    return None


def _stop(process: subprocess.Popen, grace: float = 10.0) -> None:
    """SIGTERM (to its process group when it leads one), then SIGKILL after ``grace`` seconds."""
    if process.poll() is not None:
        return
    group = os.getpgid(process.pid) == process.pid
    for sig, wait in ((signal.SIGTERM, grace), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(process.pid, sig) if group else process.send_signal(sig)
        except ProcessLookupError:
            return
        try:
            process.wait(wait)
            break
        except subprocess.TimeoutExpired:
            continue
    if group:  # what it started (a stand-in Blender) goes with it
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


class Lines:
    """A process's stdout, read line by line in a thread: wait for a line, keep all of them."""

    def __init__(self, process):
        self.process, self.lines, self._queue = process, [], queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.process.stdout:
            self._queue.put(line.rstrip("\n"))
        self._queue.put(None)

    def wait_for(self, text: str, timeout: float) -> str:
        for line in self.lines:
            if text in line:
                return line
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            try:
                line = self._queue.get(timeout=max(0.05, end - time.monotonic()))
            except queue.Empty:
                break
            if line is None:
                self._queue.put(None)
                break
            self.lines.append(line)
            if text in line:
                return line
        raise AssertionError(f"no line with {text!r} in {timeout} s; got:\n" + "\n".join(self.lines[-30:]))

    def rest(self, timeout: float) -> str:
        try:
            self.wait_for("\0never\0", timeout)
        except AssertionError:
            pass
        return "\n".join(self.lines)


class Farm:
    def __init__(self, root: pathlib.Path):
        self.root, self.processes, self.port = root, [], _free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.shared = root / "shared"
        self.shared.mkdir()
        self.peak = {}

    def api(self, path, body=None):
        request = urllib.request.Request(f"{self.url}/api/v3{path}", method="POST" if body is not None else "GET",
                                         data=json.dumps(body).encode() if body is not None else None,
                                         headers={"Content-Type": "application/json"})
        with urllib.request.urlopen(request, timeout=10) as response:
            raw = response.read().decode()
        return json.loads(raw) if raw.strip().startswith(("{", "[")) else raw

    def start(self, args, cwd, env=None, name="process"):
        log = open(self.root / f"{name}.log", "w")
        process = subprocess.Popen(args, cwd=cwd, stdout=log, stderr=subprocess.STDOUT, env=env,
                                   start_new_session=True)
        process.name = name
        self.processes.append(process)
        return process

    def start_manager(self, blender: pathlib.Path):
        folder = self.root / "manager"
        (folder / "scripts").mkdir(parents=True)
        exe = _executable("flamenco-manager", folder)
        run = subprocess.run([sys.executable, FARM, "install-job-type", str(folder / "scripts")], capture_output=True,
                             text=True, timeout=60)
        assert run.returncode == 0, run.stderr
        (folder / "flamenco-manager.yaml").write_text(json.dumps({
            "_meta": {"version": 3}, "manager_name": "URP test farm", "database": "flamenco-manager.sqlite",
            "listen": f"127.0.0.1:{self.port}", "autodiscoverable": False,
            "local_manager_storage_path": str(folder / "local"), "shared_storage_path": str(self.shared),
            "shaman": {"enabled": False}, "task_timeout": "5m", "worker_timeout": "1m", "blocklist_threshold": 3,
            "task_fail_after_softfail_count": 1,
            "variables": {"blender": {"values": [{"platform": "all", "value": str(blender)}]},
                          "blenderArgs": {"values": [{"platform": "all", "value": "-b -y"}]}},
        }))  # YAML is a superset of JSON
        self.manager = self.start([str(exe)], folder, name="manager")
        end = time.monotonic() + 30
        while True:
            try:
                self.api("/version")
                return
            except OSError:
                assert self.manager.poll() is None, (self.root / "manager.log").read_text()[-3000:]
                assert time.monotonic() < end, "the Manager did not answer in 30 s"
                time.sleep(0.2)

    def start_worker(self, name, task_types, env):
        folder = self.root / name
        folder.mkdir()
        exe = _executable("flamenco-worker", self.root) if not (self.root / "flamenco-worker").exists() \
            else self.root / "flamenco-worker"
        (folder / "flamenco-worker.yaml").write_text(json.dumps({
            "manager_url": self.url + "/", "worker_name": name, "task_types": task_types}))
        env = {**os.environ, **env, "HOME": str(folder), "XDG_CONFIG_HOME": str(folder / "config"),
               "XDG_DATA_HOME": str(folder / "data"), "XDG_CACHE_HOME": str(folder / "cache")}
        return self.start([str(exe)], folder, env=env, name=name)

    def logs(self, lines=15) -> str:
        """The end of each Worker's and the Manager's log, for a failure's message."""
        out = []
        for name in ("baker", "plain", "manager"):
            path = self.root / f"{name}.log"
            if path.is_file():
                out.append(f"--- {name}.log\n" + "\n".join(path.read_text(errors="replace").splitlines()[-lines:]))
        return "\n".join(out)

    def stop(self):
        for process in reversed(self.processes):
            if process.poll() is None:
                self.peak[process.name] = _peak_kib(process.pid)
        for process in reversed(self.processes):
            _stop(process)


@pytest.fixture(scope="module")
def farm(tmp_path_factory):
    root = tmp_path_factory.mktemp("farm")
    blender = root / "blender"
    blender.write_text(f"#!/bin/sh\nexec {sys.executable!r} {str(ROOT / 'tests' / 'fake_blender.py')!r} \"$@\"\n")
    blender.chmod(0o755)
    farm = Farm(root)
    farm.blender = blender
    try:
        farm.start_manager(blender)
        yield farm
    finally:
        farm.stop()
        if farm.peak:
            print("\npeak memory (VmHWM): " + ", ".join(f"{k} {v / 1024:.0f} MiB" for k, v in farm.peak.items()
                                                        if v))
        report = os.environ.get("URP_FARM_METRICS")
        if report:
            pathlib.Path(report).write_text(json.dumps({**getattr(farm, "metrics", {}), "peak_kib": farm.peak}))


def _scene_file(path, engine_samples=2, size=(64, 36), frames=(1, 4)):
    """A small scene: a camera over the XY plane (where the particles fly), a grey card and a sun, Cycles."""
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    helpers.black_world(scene)
    helpers.mesh_object(scene, "Card", "plane", location=(0, 0, -0.5), size=3.0, color=(0.3, 0.3, 0.3))
    helpers.sun(scene, (0.3, 0.2, 0.0))
    helpers.ortho_camera(scene, (0, 0, 10), (0, 0, 0), 6.0)
    helpers.setup(scene, *size)
    scene.render.engine = "CYCLES"
    scene.cycles.samples = engine_samples
    scene.cycles.use_denoising = False
    scene.frame_start, scene.frame_end = frames
    bpy.ops.wm.save_as_mainfile(filepath=str(path))


def _broken_file(source, path):
    """Particles applied, then their target deleted: the file has a system to bake that cannot be baked."""
    script = f"""
import sys, bpy
sys.path.insert(0, {str(ROOT / "scripts")!r})
import _package
from importlib import import_module
pkg = _package.load()
registry = import_module(pkg.__name__ + ".addon").load()
applying = import_module(pkg.__name__ + ".addon.applying")
bpy.ops.wm.open_mainfile(filepath={str(source)!r})
recipe = registry.get("particles")
applying.apply_recipe(recipe, bpy.context.scene, [], recipe.resolve({{"count": 50, "frame_end": 2}}))
bpy.data.objects.remove(bpy.data.objects["URP Particle Target"])
for ob in bpy.data.objects:
    ob.pop("urp_target", None)
bpy.ops.wm.save_as_mainfile(filepath={str(path)!r})
"""
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]


def _submit(farm, *args):
    process = subprocess.Popen([sys.executable, FARM, "submit", "--manager", farm.url, "--poll", "0.3", *args],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    farm.processes.append(process)
    process.name = "farm.py"
    lines = Lines(process)
    try:
        line = lines.wait_for("submitted job ", 240)
    except AssertionError:
        process.wait(30)
        raise AssertionError("\n".join(lines.lines) + process.stderr.read()) from None
    return process, lines, line.split()[2]


def test_bake_then_chunked_renders_a_broken_bake_fails_and_a_cancel_stops(farm, tmp_path):
    base = tmp_path / "shot.blend"
    _scene_file(base)
    slow = tmp_path / "slow.blend"
    _scene_file(slow, engine_samples=16, size=(160, 90), frames=(1, 40))
    broken = tmp_path / "broken.blend"
    _broken_file(base, broken)

    # Every job is queued before the Workers start: an idle Worker asks for work only every ~20 s.
    started = time.monotonic()
    good, good_out, good_id = _submit(farm, "--blend", str(base), "--recipe", "particles", "--set", "count=400",
                                      "--set", "frame_end=4", "--set", "storage=DISK", "--frames", "1-4",
                                      "--chunk-size", "2", "--priority", "60")
    submitted_good = time.monotonic()
    job = farm.api(f"/jobs/{good_id}")
    job_blend = pathlib.Path(job["settings"]["blendfile"])
    assert job["settings"]["bake"] is True and job_blend.is_relative_to(farm.shared)
    local = tmp_path / "local"
    local.mkdir()
    shutil.copy2(job_blend, local / job_blend.name)  # the job's copy before the farm bakes it
    assert not list(base.parent.glob("urp_bake")), "the user's file got a bake folder"
    bad, bad_out, bad_id = _submit(farm, "--blend", str(broken), "--frames", "1", "--priority", "55")
    assert farm.api(f"/jobs/{bad_id}")["settings"]["bake"] is True
    cancel, cancel_out, cancel_id = _submit(farm, "--blend", str(slow), "--priority", "40")
    assert farm.api(f"/jobs/{cancel_id}")["settings"]["bake"] is False  # nothing to bake: renders only

    extension = {"URP_FAKE_BLENDER_EXTENSION": str(ROOT)}
    workers_started = time.monotonic()
    farm.start_worker("baker", ["urp-bake"], extension)
    farm.start_worker("plain", ["blender"], {})

    try:
        code = good.wait(150)
    except subprocess.TimeoutExpired:
        code = None
    assert code == 0, good_out.rest(1) + "\n" + farm.logs()
    done = time.monotonic()
    farm_seconds, worker_seconds = done - submitted_good, done - workers_started
    text = good_out.rest(1)
    assert "task bake: active on baker" in text and "task bake: completed" in text, text
    assert "task render-1,2: completed" in text and "task render-3,4: completed" in text, text
    assert "on plain" in text and "job " in text and ": completed" in text, text
    tasks = farm.api(f"/jobs/{good_id}/tasks")["tasks"]
    assert {t["name"]: t["task_type"] for t in tasks} == {"bake": "urp-bake", "render-1,2": "blender",
                                                           "render-3,4": "blender"}
    frames_dir = job_blend.parent / "frames"
    farm_frames = {f: frames_dir / f"{f:06d}.png" for f in FRAMES_A}
    assert all(p.is_file() for p in farm_frames.values()), sorted(frames_dir.iterdir())
    assert (job_blend.parent / "urp_bake").is_dir(), "the DISK bake is not next to the job's .blend"

    assert bad.wait(120) == 1
    err = bad.stderr.read()
    assert "task bake failed" in err and "The particles have no target" in err, err
    assert "Traceback" not in err.splitlines()[-1]
    bad_tasks = farm.api(f"/jobs/{bad_id}/tasks")["tasks"]
    assert farm.api(f"/jobs/{bad_id}")["status"] == "failed"
    bake_task = next(t for t in bad_tasks if t["name"] == "bake")
    assert "The particles have no target" in farm.api(f"/tasks/{bake_task['id']}/logtail")

    cancel_out.wait_for(": active on plain", 120)
    deadline = time.monotonic() + 60  # wait for a render of the cancel job that starts after the good job's
    seen = len(cancel_out.lines)
    while time.monotonic() < deadline:
        more = [line for line in cancel_out.lines[seen:] if ": active on plain" in line]
        if more:
            break
        try:
            cancel_out.wait_for("\0", 0.5)
        except AssertionError:
            pass
    cancel.send_signal(signal.SIGINT)
    assert cancel.wait(60) == 130  # 128 + SIGINT, after the cancel
    cancel_text = cancel_out.rest(1)
    assert "SIGINT: cancelling job" in cancel_text and ": canceled" in cancel_text, cancel_text
    assert farm.api(f"/jobs/{cancel_id}")["status"] == "canceled"
    statuses = {t["status"] for t in farm.api(f"/jobs/{cancel_id}/tasks")["tasks"]}
    assert "active" not in statuses and "queued" not in statuses, statuses
    rendered = len(list((pathlib.Path(farm.api(f"/jobs/{cancel_id}")["settings"]["blendfile"]).parent / "frames")
                        .glob("*.png")))
    assert rendered < 40

    # The same frames in one local loop: bake, then render them all in one process.
    env = {**os.environ, "URP_FAKE_BLENDER_EXTENSION": str(ROOT)}
    local_blend = local / job_blend.name
    begin = time.monotonic()
    run = subprocess.run([str(farm.blender), "-b", str(local_blend), "--python-exit-code", "1", "--python",
                          str(ROOT / "scripts" / "bake.py"), "--"], env=env, capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    run = subprocess.run([str(farm.blender), "-b", str(local_blend), "--render-output", str(local / "######"),
                          "--render-format", "PNG", "--render-frame", "1..4"], capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    local_seconds = time.monotonic() - begin
    for frame, path in farm_frames.items():
        mine = helpers.read(local / f"{frame:06d}.png")
        theirs = helpers.read(path)
        assert mine.shape == theirs.shape == (36, 64, 4)
        assert np.abs(mine - theirs).max() <= 1 / 255 + 1e-6, f"frame {frame} differs from the local render"
    assert not math.isclose(float(helpers.read(farm_frames[4])[..., :3].std()), 0.0)
    farm.metrics = {"farm_submit_to_done_s": round(farm_seconds, 1), "workers_start_to_done_s":
                    round(worker_seconds, 1), "local_loop_s": round(local_seconds, 1),
                    "test_s": round(time.monotonic() - started, 1)}
    print(f"\nfarm job (bake + 2 chunks of 2 frames): submit to done {farm_seconds:.1f} s (two more submissions "
          f"and the Workers' start included), Workers' start to done {worker_seconds:.1f} s; the same bake and "
          f"frames in one local loop: {local_seconds:.1f} s")


def test_bad_arguments_and_an_unreachable_manager_exit_2_with_one_line(farm, tmp_path):
    blend = tmp_path / "x.blend"
    blend.write_bytes(b"BLENDER-v405" + bytes(32))  # starts as a .blend does: the checks after that one are tried
    junk = tmp_path / "junk.blend"
    junk.write_bytes(b"")
    for args, words in (
        (["submit", "--manager", farm.url, "--blend", str(junk)], ["not a .blend file"]),
        (["submit", "--manager", farm.url, "--blend", str(blend), "--recipe", "particles", "--set", "count=5",
          "--set", "count=6"], ["--set count is given twice"]),
        (["submit", "--manager", farm.url, "--blend", str(blend), "--objects", "Cube"], ["--objects needs --recipe"]),
        (["submit", "--manager", farm.url, "--blend", str(blend), "--recipe", "lut_grading", "--objects", "Cube"],
         ["uses no objects"]),
        (["submit", "--manager", farm.url, "--blend", str(tmp_path / "none.blend")], ["not a file"]),
        (["submit", "--manager", farm.url, "--blend", str(blend), "--frames", "1-x"], ["--frames"]),
        (["submit", "--manager", farm.url, "--blend", str(blend), "--format", "GIF"], ["PNG"]),
        (["submit", "--manager", farm.url, "--blend", str(blend), "--recipe", "nope"], ["particles"]),
        (["submit", "--manager", farm.url, "--blend", str(blend), "--recipe", "particles", "--set", "count=0"],
         ["count"]),
        (["submit", "--manager", f"http://127.0.0.1:{_free_port()}", "--blend", str(blend), "--frames", "1",
          "--bake", "never"], ["cannot reach the Flamenco Manager"]),
        (["install-job-type", str(tmp_path / "no_such_folder")], ["not a folder"]),
        (["submit", "--manager", farm.url, "--blend", str(blend), "--chunk-size", "0"], ["--chunk-size"]),
        (["submit", "--manager", farm.url, "--blend", str(blend), "--priority", "101"], ["--priority"]),
        (["submit", "--manager", farm.url, "--blend", str(blend), "--poll", "nan"], ["--poll"]),
        (["submit", "--manager", farm.url, "--blend", str(blend), "--output", "/tmp/frames"], ["--output needs #"]),
        (["submit", "--manager", farm.url, "--blend", str(blend), "--recipe", "particles", "--set",
          "point_size=inf"], ["point_size"]),
    ):
        run = subprocess.run([sys.executable, FARM, *args], capture_output=True, text=True, timeout=120)
        assert run.returncode == 2, (args, run.stdout, run.stderr)
        lines = [line for line in run.stderr.splitlines() if line.strip()]
        assert len(lines) == 1 and all(w in lines[0] for w in words), (args, run.stderr)
