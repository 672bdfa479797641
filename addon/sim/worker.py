"""The bake's simulation, run in its own process: a job in, frames in Blender's bake format out, progress lines.

The add-on starts this with Blender's Python and waits on its progress. Running it in another process keeps
numba's LLVM out of Blender's own process, where a second LLVM can crash (Blender's OSL and GPU drivers, or
Mesa's software OpenGL, load one too). It also keeps the kernels' memory out of Blender.

The job is JSON on stdin:

    {"kind": "particles" | "flock", "frames": [first, ..., last], "dt": seconds, "count": n, "seed": s,
     "staging": folder, "names": {"life": ..., "heading": ..., "frame": ...} (the attributes to write),
     particles: "targets": [[x, y] per frame],
     flock: "spawn_radius", "speed", "variation", "neighbour_distance", "rotation_speed",
            "targets": [[x, y, z] per frame] (the flock position; absent, or [] for a frame: the origin),
            skinned flocks also "poses" (the pose count) and "frame_speed"}

stdout gets one ``FRAME done total text`` line per frame written, and ``ERROR text`` if the job fails.

Stopped from outside (SIGTERM: a farm's or a timeout's kill of the process group) or left behind by the add-on
(its end of the progress pipe closes: Blender was killed), the process removes its staging folder and exits, so
nothing half written is left next to the bake and no orphan keeps writing.
"""

from __future__ import annotations

import json
import shutil
import sys

from . import bakefile, budget, compiled, flocking, particles, stop
from .memory import peak_mb


def simulate(job, emit) -> None:
    """Run ``job`` (the dict above), calling ``emit(done, total, text)`` after each frame is written."""
    frames, staging = job["frames"], job["staging"]
    run = _run(job)
    next(run)  # the state
    written = budget.attributes(job["kind"], job["names"], skinned=bool(job.get("poses")))
    for i, (count, arrays, text, _state) in enumerate(run):
        size = bakefile.write_frame(staging, frames[i], count, [(*a, v) for a, v in zip(written, arrays)],
                                    layout=job.get("layout"))
        emit(i + 1, len(frames), text(size))


def state_bytes(job) -> int:
    """The bytes of the arrays ``job``'s simulation carries from frame to frame (its state: particles' or boids'
    arrays, the birds' headings and animation frames, the frame's interleaved positions). With one frame's bytes
    (``budget.estimate``'s frame_bytes) this is what a bake holds beyond the process's fixed cost (Python, numpy,
    numba and the kernels): the anchor of the bench's peak figures."""
    run = _run(job)
    held = next(run)
    run.close()
    return sum(a.nbytes for a in held)


def _changes(job, i) -> None:
    """Settings changed at step ``i`` (``job["changes"]``: {"i": {setting: value}}, what Live mode's sidebar edits
    recorded: addon/sim/live.py) go into the job before that step, so a bake replays a live run exactly."""
    job.update(job.get("changes", {}).get(str(i)) or {})


def _run(job, out=None):
    """The simulation of ``job`` as a generator: first the arrays it holds for the whole bake (``state_bytes``),
    then per frame (count, the arrays written in ``budget.attributes``' order, the progress text given the bytes
    written, a function returning the state's other arrays by name: velocities, directions). Each frame's arrays
    are rewritten in place by the next: one frame is held at a time. The one kernel loop of both drivers: the
    bake (``simulate``) and Live mode (addon/sim/live.py), which feeds ``job["targets"]`` a frame ahead and may
    add ``job["changes"]`` as it goes (the settings are read again at every step). ``out``: a float32 array of
    count × 3 for the interleaved positions (Live mode's mapped frame: written there once, not copied after)."""
    import numpy as np

    frames, dt = job["frames"], float(job["dt"])
    fast = compiled.available()
    if job["kind"] == "particles":
        s = particles.initial(job["count"], job["seed"])
        xyz = _positions(out, s.count)
        step = compiled.step_particles if fast else particles.step_numpy
        yield (s.x, s.y, s.z, s.vx, s.vy, s.vz, s.life, xyz)
        def state():
            return {"velocity": np.stack([s.vx, s.vy, s.vz], axis=1)}

        for i in range(len(frames)):
            if i:
                _changes(job, i)
                step(s, job["targets"][i], dt)
            xyz[:, 0], xyz[:, 1], xyz[:, 2] = s.x, s.y, s.z
            yield s.count, (xyz, s.life), lambda size: f"{s.count:,} particles, {size / 1e6:.1f} MB", state
        return
    f = flocking.initial(job["count"], job["seed"], job["spawn_radius"], speed=job["speed"],
                         variation=job["variation"], neighbour_distance=job["neighbour_distance"])
    n = f.count
    heading = np.stack([f.dx, f.dy, f.dz], axis=1)
    xyz = _positions(out, n)
    turn = float(job["rotation_speed"])
    poses = job.get("poses")
    animation = None
    if poses:
        rng = np.random.default_rng(job["seed"] + 1)
        animation = (rng.random(n) * poses).astype(np.float32)
    step = compiled.step_flock if fast else flocking.step_numpy
    yield (*f.arrays(), f.offset, heading, xyz) + (() if animation is None else (animation,))
    def state():
        return {"direction": np.stack([f.dx, f.dy, f.dz], axis=1)}

    targets = job.get("targets")  # the flock position per frame, in the system's space (none: its origin)
    for i in range(len(frames)):
        if i:
            _changes(job, i)
            if targets is not None:
                f.centre = tuple(float(v) for v in targets[i]) if len(targets[i]) else (0.0, 0.0, 0.0)
            f.speed, f.variation = job["speed"], job["variation"]
            f.neighbour_distance, turn = job["neighbour_distance"], float(job["rotation_speed"])
            speed = flocking.speeds(f)  # this step's speed per boid (the kernel moves by the same)
            step(f, dt)
            # The drawn bird turns towards the boid's direction at Rotation Speed (the sample's Slerp by
            # rotationSpeed × deltaTime), normalised.
            direction = np.stack([f.dx, f.dy, f.dz], axis=1)
            direction /= np.maximum(np.linalg.norm(direction, axis=1, keepdims=True), 1e-12)
            heading += (direction - heading) * np.float32(min(1.0, turn * dt))
            heading /= np.maximum(np.linalg.norm(heading, axis=1, keepdims=True), 1e-12)
            if animation is not None:
                flocking.advance_frames(animation, speed, dt, job["frame_speed"], poses)
        xyz[:, 0], xyz[:, 1], xyz[:, 2] = f.px, f.py, f.pz
        arrays = (xyz, heading) if animation is None else (xyz, heading, animation)
        yield n, arrays, lambda size: f"{n:,} boids, polarisation {flocking.polarisation(f):.2f}", state


def _positions(out, count):
    import numpy as np

    return np.empty((count, 3), np.float32) if out is None else out.reshape(count, 3)


def main() -> int:
    def emit(done, total, text):
        peak = peak_mb()
        print(f"FRAME {done} {total} {text}" + (f", {peak:.0f} MB peak" if peak else ""), flush=True)

    stop.on_signals()  # a Ctrl-C reaches this process too (it is in the terminal's process group)
    job = {}
    try:
        job = json.load(sys.stdin)
        simulate(job, emit)
    except (stop.Terminated, BrokenPipeError) as exc:  # killed, or the add-on's end is gone: leave nothing behind
        if job.get("staging"):
            shutil.rmtree(job["staging"], ignore_errors=True)
        return exc.exit_code if isinstance(exc, stop.Terminated) else 1
    except Exception as exc:  # the add-on shows this line to the user
        print(f"ERROR {type(exc).__name__}: {exc}", flush=True)
        return 1
    return 0


# Blender's Python runs this file's package by path (``python -c BOOT addon/sim``): see ``BOOT``.
BOOT = ("import importlib.util, sys\n"
        "spec = importlib.util.spec_from_file_location('urp_sim', sys.argv[1] + '/__init__.py', "
        "submodule_search_locations=[sys.argv[1]])\n"
        "pkg = importlib.util.module_from_spec(spec)\n"
        "sys.modules['urp_sim'] = pkg\n"
        "spec.loader.exec_module(pkg)\n"
        "from urp_sim import worker\n"
        "sys.exit(worker.main())\n")
