"""Live mode's simulation process and its client, with no ``bpy`` import: the bake's kernel loop (worker.py's
``_run``, the one loop both drivers run) stepped one frame at a time on Blender's request, each frame's arrays
handed to Blender through a memory-mapped file (docs/simulations.md, "Live mode").

Why a process of its own, as the bake's: numba's LLVM stays out of Blender's process (Blender's OSL, GPU drivers
or Mesa's software OpenGL load another LLVM: a known cause of crashes; and on Blender 4.5 a process that has run
a numba kernel and then written a million positions into a point cloud aborts at exit, ``munmap_chunk(): invalid
pointer``), and the kernels' memory stays out of Blender's. Why one process kept running, not one per frame: a
start costs a second or more (Python, numpy, numba's cached kernels), a step milliseconds. Why a mapped file and
not the pipe: a frame of 1,000,000 particles is 16 MB; written once into memory both processes map (/dev/shm
where there is one), Blender reads it in place into the mesh's attributes, with no copy through a pipe and no
``multiprocessing`` resource tracker in Blender's process. The same job and seed give the bake's frames bit for
bit: the same generator, the same kernels, the same targets.

The protocol: one JSON request a line on stdin, and one ``READY text`` line on stdout when it is done (``STEP done
total`` lines before it, one per step of a long request; ``ERROR text`` instead when it fails):

    {"op": "start", "job": {the bake's job, no "frames", "targets" or "staging"}, "map": path}
        the start state (the first frame) in the map
    {"op": "step", "targets": [[x, y], ...] (one per step; flocks: [x, y, z], or [] with no target),
     "set": {setting: value}}
        len(targets) steps (the settings changed before the first), the last frame in the map
    {"op": "state", "path": file}   the state's arrays (positions, velocities or directions, ...) into an .npz
    {"op": "stop"}

The process exits when its stdin closes (Blender quit or was killed), on SIGTERM, or on "stop".
"""

from __future__ import annotations

import json
import mmap
import os
import subprocess
import sys
import tempfile

from . import bakefile, budget, staging, worker

MAX_STEPS = budget.MAX_FRAMES  # the frames a live run holds: as many as a bake
# Below this many boids a live step runs numba's flock kernels on one thread: a single parallel step of 1000 boids
# took 230 ms on a busy 2-core machine (the threads' hand-over), one thread 2-6 ms. The threads share the boids,
# each boid's sums are its own, so the count of threads changes no result.
ONE_THREAD_BELOW = 20_000


def layout(kind: str, names: dict, count: int, skinned: bool = False) -> list:
    """[(name, type, offset, values)] of a frame in the map: ``budget.attributes``' order, each array after the
    one before, ``values`` = count × components."""
    out, offset = [], 0
    for name, kind_ in budget.attributes(kind, names, skinned):
        _dtype, components = bakefile.TYPES[kind_]
        out.append((name, kind_, offset, count * components))
        offset += count * components * 4
    return out


def map_bytes(kind: str, names: dict, count: int, skinned: bool = False) -> int:
    return sum(values * 4 for *_rest, values in layout(kind, names, count, skinned))


# ------------------------------------------------------------------------------------------- the process


class _Feed(list):
    """The targets ``_run`` reads by frame index: filled one step ahead by the requests."""


def _threads(job) -> None:
    from . import compiled

    if job["kind"] == "flock" and compiled.available():
        import numba

        numba.set_num_threads(1 if job["count"] < ONE_THREAD_BELOW else numba.config.NUMBA_NUM_THREADS)


def _serve(lines, out) -> int:
    import numpy as np

    run = job = view = None
    held = {}

    def reply(text):
        out.write(text + "\n")
        out.flush()

    def frame():
        count, arrays, text, state = next(run)
        for array, (dst, shape) in zip(arrays, held["views"]):
            if not np.may_share_memory(array, dst):  # the positions are written in the map already
                dst[:] = np.asarray(array, np.float32).reshape(-1)
        held["state"], held["arrays"] = state, arrays
        return text(0)

    for line in lines:
        request = json.loads(line)
        op = request["op"]
        try:
            if op == "stop":
                break
            if op == "start":
                job = dict(request["job"], frames=range(MAX_STEPS), targets=_Feed([[0.0, 0.0]]))
                if view is not None:
                    view.close()
                with open(request["map"], "r+b") as fh:
                    view = mmap.mmap(fh.fileno(), 0)
                skinned = bool(job.get("poses"))
                held["views"] = [(np.frombuffer(view, np.float32, values, offset), values)
                                 for _n, _k, offset, values in layout(job["kind"], job["names"], job["count"],
                                                                      skinned)]
                _threads(job)
                run = worker._run(job, out=held["views"][0][0])  # the first array: the positions
                next(run)  # the arrays it holds
                reply(f"READY {frame()}")
            elif op == "step":
                targets = request["targets"]
                if request.get("set"):
                    step = len(job["targets"])
                    job.setdefault("changes", {})[str(step)] = request["set"]
                text = ""
                for done, target in enumerate(targets, 1):
                    job["targets"].append(target)
                    text = frame()
                    if len(targets) > 1:
                        reply(f"STEP {done} {len(targets)}")
                reply(f"READY {text}")
            elif op == "state":
                arrays = {f"a{i}": np.array(a) for i, a in enumerate(held["arrays"])}
                np.savez(request["path"], **arrays, **held["state"]())
                reply("READY state")
            else:
                raise ValueError(f"unknown request {op!r}")
        except Exception as exc:  # the add-on shows this line in the sidebar's status
            reply(f"ERROR {type(exc).__name__}: {exc}")
    if view is not None:
        held.clear()
        try:
            view.close()
        except BufferError:  # a view still exported: the process ends anyway
            pass
    return 0


def main() -> int:
    from . import stop

    stop.on_signals()
    try:
        return _serve(sys.stdin, sys.stdout)
    except (stop.Terminated, BrokenPipeError) as exc:
        return exc.exit_code if isinstance(exc, stop.Terminated) else 1


# Blender's Python runs this file's package by path, as the bake's process (``python -c BOOT addon/sim``).
BOOT = worker.BOOT.replace("import worker", "import live").replace("worker.main()", "live.main()")


# -------------------------------------------------------------------------------------------- the client


class LiveError(RuntimeError):
    """The live process failed or died: the message is its last line."""


def map_folder() -> str:
    """Where the frame's mapped file goes: /dev/shm (memory) where there is one, else the temporary folder."""
    shm = "/dev/shm"
    return shm if os.path.isdir(shm) and os.access(shm, os.W_OK) else tempfile.gettempdir()


# A map's name holds the process that made it (Blender's): MAP_PREFIX, its pid, "-", a random part, MAP_SUFFIX. A
# Blender killed with SIGKILL (or by the OOM killer) cannot remove its maps, and /dev/shm is memory: the next
# live start removes the maps whose process is gone (``sweep_maps``).
MAP_PREFIX, MAP_SUFFIX = "urp_live-", ".frame"


def sweep_maps(folder: str | None = None) -> list:
    """Remove the maps in ``folder`` (``map_folder()``) left by processes that are gone; returns their paths. A map
    of a running process (this one's, another Blender's, another user's) is kept, and so is a file named otherwise."""
    folder = folder or map_folder()
    removed = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        if not (name.startswith(MAP_PREFIX) and name.endswith(MAP_SUFFIX)):
            continue
        pid, dash, _rest = name[len(MAP_PREFIX):].partition("-")
        # (Windows: nothing swept, as whether the process runs cannot be asked; the maps lie in the temporary
        # folder there, on disk, which the system cleans.)
        if not (dash and pid.isdigit()) or staging.process_alive(int(pid)) is not False:
            continue
        path = os.path.join(folder, name)
        try:
            os.remove(path)
        except OSError:
            continue
        removed.append(path)
    return removed


class Client:
    """One live simulation: its process, the mapped frame and the requests. ``argv``/``env`` start the process
    (Blender's Python running worker.py with "live"); ``job`` is the bake's job without frames and targets."""

    def __init__(self, argv, env, job: dict):
        import numpy as np

        self.job = job
        self.count = int(job["count"])
        skinned = bool(job.get("poses"))
        self.layout = layout(job["kind"], job["names"], self.count, skinned)
        size = map_bytes(job["kind"], job["names"], self.count, skinned)
        sweep_maps()
        fd, self.path = tempfile.mkstemp(prefix=f"{MAP_PREFIX}{os.getpid()}-", suffix=MAP_SUFFIX, dir=map_folder())
        self.process = self.errors = None
        try:
            os.ftruncate(fd, size)
            self.map = mmap.mmap(fd, size)
        finally:
            os.close(fd)
        self.views = [np.frombuffer(self.map, np.float32, values, offset) for _n, _k, offset, values in self.layout]
        self.errors = tempfile.TemporaryFile(mode="w+")
        try:
            self.process = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.errors,
                                            text=True, env=env, bufsize=1,
                                            creationflags=getattr(subprocess, "CREATE_NO_WINDOW", 0))
        except OSError as exc:
            self.close()
            raise LiveError(f"cannot start the simulation ({argv[0]}): {exc}") from None
        self.text = self._request({"op": "start", "job": job, "map": self.path})

    def arrays(self) -> list:
        """The frame's arrays in ``layout``'s order, read in place from the map: (name, type, float32 array)."""
        return [(name, kind, view) for (name, kind, _o, _v), view in zip(self.layout, self.views)]

    def step(self, targets, settings=None, progress=None) -> str:
        """len(targets) steps; ``settings`` changed before the first; ``progress(done, total)`` per step."""
        return self._request({"op": "step", "targets": [list(t) for t in targets], "set": settings or {}},
                             progress)

    def state(self, path: str) -> None:
        self._request({"op": "state", "path": path})

    def _request(self, request, progress=None) -> str:
        if self.process is None or self.process.poll() is not None:
            raise LiveError(self._died())
        try:
            self.process.stdin.write(json.dumps(request) + "\n")
            self.process.stdin.flush()
            for line in self.process.stdout:
                kind, _, rest = line.rstrip("\n").partition(" ")
                if kind == "READY":
                    return rest
                if kind == "ERROR":
                    raise LiveError(rest)
                if kind == "STEP" and progress is not None:
                    done, total = rest.split()
                    progress(int(done), int(total))
        except (BrokenPipeError, OSError):
            pass
        raise LiveError(self._died())

    def _died(self) -> str:
        code = self.process.wait() if self.process is not None else None
        last = ""
        if self.errors is not None:
            self.errors.seek(0)
            last = (self.errors.read().strip().splitlines() or [""])[-1]
        return f"the simulation process stopped (exit {code}){': ' + last if last else ''}"

    def close(self) -> None:
        process, self.process = self.process, None
        if process is not None:
            try:
                if process.poll() is None:
                    process.stdin.write(json.dumps({"op": "stop"}) + "\n")
                    process.stdin.flush()
                process.stdin.close()
                process.wait(timeout=2)
            except (OSError, ValueError, subprocess.TimeoutExpired):
                process.kill()
                process.wait()
            process.stdout.close()
        if self.errors is not None:
            self.errors.close()
            self.errors = None
        views, self.views = getattr(self, "views", []), []
        del views
        if getattr(self, "map", None) is not None:
            try:
                self.map.close()
            except BufferError:  # an array still reads it (a caller kept one): freed with it
                pass
            self.map = None
        try:
            os.unlink(self.path)
        except OSError:
            pass
