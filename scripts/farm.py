#!/usr/bin/env python3
"""Render a .blend on a Flamenco farm with the URP Cookbook job type (farm/urp_cookbook.js).

    python scripts/farm.py install-job-type /opt/flamenco/scripts
    python scripts/farm.py submit --manager http://farm:8080 --blend shot.blend --frames 1-120 --chunk-size 10
    python scripts/farm.py submit --manager http://farm:8080 --blend shot.blend --recipe particles --set count=50000
    blender -b --python scripts/farm.py -- submit --manager http://farm:8080 --blend shot.blend

submit copies the file (and its urp_bake folder) into a folder of its own on the shared storage, with
--recipe/--set applied to that copy as render.py --blend does (your file is never changed), decides whether the
job bakes first (--bake auto: when the file holds URP bakes that are missing or stale), submits the job with every
setting over the Manager's REST API, and follows it: one line per task state change. A failed job prints the end of
its failing task's log. Ctrl-C or SIGTERM cancels the job.

Exit status: 0 the job completed, 1 it failed or was cancelled (or the recipe refused the file), 2 bad arguments or
an unreachable Manager (one line naming the problem), 130 stopped by Ctrl-C and 143 by SIGTERM (the job cancelled
once submitted, nothing left on the shared storage before). HTTP goes through urllib only, so this runs in
Blender's Python as well as with the bpy module.
"""

from __future__ import annotations

import datetime
import getpass
import json
import os
import pathlib
import re
import shutil
import signal
import sys
import time
import urllib.error
import urllib.request
import uuid
from importlib import import_module

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import _package  # noqa: E402
from _cli import (FRAMES as BLENDER_FRAMES, ArgumentError, Parser, check_blend, check_objects,  # noqa: E402
                  last_line, number, pick_objects, run_main, script_args, set_values, url)

PROG = "farm.py"
JOB_TYPE_FILE = HERE.parent / "farm" / "urp_cookbook.js"
JOB_TYPE = "urp-cookbook"  # the Manager names a job type after its file: urp_cookbook.js
BAKE_SCRIPT = HERE / "bake.py"
FORMATS = ("PNG", "JPEG", "OPEN_EXR", "OPEN_EXR_MULTILAYER", "TIFF")
FRAMES = re.compile(r"^\s*\d+(\s*-\s*\d+)?(\s*,\s*\d+(\s*-\s*\d+)?)*\s*$")
JOBS_FOLDER = "urp-cookbook-jobs"  # on the shared storage: one folder per job
FINAL = {"completed", "failed", "canceled"}
LAST_FRAME = BLENDER_FRAMES[1]  # a scene's frame_end stops there: no job renders past it
DEFAULT_MANAGER = "http://localhost:8080"
POLL = (0.01, 3600.0)  # seconds between status checks: at most an hour (time.sleep refuses an infinity)


class JobError(Exception):
    """The work failed after it started: exit 1."""


class Interrupted(Exception):
    """SIGINT (Ctrl-C) or SIGTERM: the job is cancelled, and the exit status is 128 + the signal's number."""

    def __init__(self, signum):
        self.signum = int(signum)
        super().__init__(signal.Signals(signum).name)


def _parser():
    parser = Parser(prog=PROG, description="Render a .blend on a Flamenco farm with the URP Cookbook job type.")
    commands = parser.add_subparsers(dest="command", parser_class=Parser)
    install = commands.add_parser("install-job-type", help="copy the job type into a Manager's scripts folder")
    install.add_argument("folder", help="the scripts folder beside the flamenco-manager executable")
    submit = commands.add_parser("submit", help="submit a job and follow it")
    submit.add_argument("--manager", help=f"the Manager's URL (default: $FLAMENCO_MANAGER or {DEFAULT_MANAGER})")
    submit.add_argument("--blend", required=True, help="the .blend file to render (never changed)")
    submit.add_argument("--frames", help="frames, e.g. 1-120 or 1,5,10-20 (default: the scene's range)")
    submit.add_argument("--chunk-size", type=int, default=1, help="frames per render task (default 1)")
    submit.add_argument("--output", help="output path with ###### for the frame number (default: "
                        "frames/###### in the job's folder)")
    submit.add_argument("--format", default="PNG", help=f"image format: {', '.join(FORMATS)} (default PNG)")
    submit.add_argument("--bake", default="auto", choices=("auto", "always", "never"),
                        help="bake first: auto (when the file's URP bakes are missing or stale), always, never")
    submit.add_argument("--recipe", help="apply this recipe to the job's copy first, as render.py --blend does")
    submit.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a --recipe parameter")
    submit.add_argument("--objects", metavar="NAME[,NAME...]",
                        help="the meshes --recipe acts on in the job's copy (default: the file's selection, or all)")
    submit.add_argument("--shared", help="the shared storage as this machine sees it (default: the Manager's)")
    submit.add_argument("--name", help="job name (default: the file's name and the time)")
    submit.add_argument("--priority", type=int, default=50, help="job priority, 0-100 (default 50)")
    submit.add_argument("--install-job-type", metavar="DIR", help="first copy the job type into this scripts folder")
    submit.add_argument("--poll", type=float, default=1.0, help="seconds between status checks (default 1)")
    return parser


def parse(argv):
    args = _parser().parse_args(argv)
    if args.command is None:
        raise ArgumentError("give a command: submit or install-job-type")
    if args.command == "install-job-type":
        return args
    if args.manager is not None:
        args.manager = url(args.manager, "--manager")
    elif "FLAMENCO_MANAGER" in os.environ:  # set but wrong is said as such, not replaced by the default
        args.manager = url(os.environ["FLAMENCO_MANAGER"], "$FLAMENCO_MANAGER")
    else:
        args.manager = DEFAULT_MANAGER
    check_blend(args.blend)
    if args.frames is not None:
        frame_ranges(args.frames)
    number(args.chunk_size, "--chunk-size", 1, LAST_FRAME)
    args.format = args.format.upper()
    if args.format not in FORMATS:
        raise ArgumentError(f"--format must be one of {', '.join(FORMATS)}, not {args.format!r}")
    number(args.priority, "--priority", 0, 100)
    number(args.poll, "--poll", *POLL, " seconds")
    if args.output is not None and "#" not in args.output:
        raise ArgumentError(f"--output needs #s for the frame number, e.g. {args.output.rstrip('/')}/######")
    if (args.set or args.objects is not None) and not args.recipe:
        raise ArgumentError(f"{'--set' if args.set else '--objects'} needs --recipe")
    args.values = {}
    if args.recipe:
        registry = import_module(f"{_package.load().__name__}.addon").load()
        try:
            args.recipe = registry.get(args.recipe)
        except KeyError as exc:
            raise ArgumentError(exc.args[0]) from None
        args.values = set_values(args.set, args.recipe)
        args.objects = check_objects(args.objects, args.recipe, args.blend)
        try:
            args.params = args.recipe.resolve(args.values, str(pathlib.Path(args.blend).resolve().parent))
        except KeyError as exc:
            raise ArgumentError(exc.args[0]) from None
        except ValueError as exc:
            raise ArgumentError(str(exc)) from None
    return args


def frame_ranges(frames: str) -> list[tuple[int, int]]:
    """--frames as (first, last) ranges, checked: each range upwards, within Blender's frames, and no frame twice
    (it would be rendered twice). Never a list of every frame: 1-99999999999 is refused, not counted out."""
    if not FRAMES.match(frames):
        raise ArgumentError(f"--frames must be like 1-120 or 1,5,10-20, not {frames!r}")
    ranges = []
    for part in frames.split(","):
        low, _sep, high = part.strip().partition("-")
        first, last = int(low), int(high or low)
        if last < first:
            raise ArgumentError(f"--frames {part.strip()} runs backwards: give {last}-{first}")
        if last > LAST_FRAME:
            raise ArgumentError(f"--frames {part.strip()} goes past frame {LAST_FRAME:,}, Blender's last")
        ranges.append((first, last))
    ordered = sorted(ranges)
    for (a, b), (c, d) in zip(ordered, ordered[1:]):
        if c <= b:
            raise ArgumentError(f"--frames gives frames {c}-{min(b, d)} twice ({a}-{b} and {c}-{d}): give each once")
    return ranges


# ------------------------------------------------------------------------------------------------ the Manager


class Manager:
    """The Manager's REST API (/api/v3), JSON in and out, through urllib."""

    def __init__(self, address: str, timeout: float = 15.0):
        self.url, self.timeout = url(address, "--manager"), timeout

    def call(self, method: str, path: str, body=None, text=False):
        data = json.dumps(body).encode() if body is not None else None
        request = urllib.request.Request(f"{self.url}/api/v3{path}", data=data, method=method,
                                         headers={"Content-Type": "application/json", "Accept": "application/json"})
        try:
            with urllib.request.urlopen(request, timeout=self.timeout) as response:
                raw = response.read().decode("utf-8", "replace")
        except urllib.error.HTTPError as exc:
            raw = exc.read().decode("utf-8", "replace")
            try:
                message = json.loads(raw).get("message", raw)
            except ValueError:
                message = raw.strip() or exc.reason
            raise JobError(f"the Manager answered {method} {path} with {exc.code}: {message}") from None
        except (urllib.error.URLError, OSError) as exc:
            reason = getattr(exc, "reason", exc)
            raise ArgumentError(f"cannot reach the Flamenco Manager at {self.url}: {reason}") from None
        if text:
            return raw
        return json.loads(raw) if raw.strip() else None


def install_job_type(folder) -> pathlib.Path:
    folder = pathlib.Path(folder)
    if not folder.is_dir():
        raise ArgumentError(f"install-job-type: {str(folder)!r} is not a folder (the Manager's scripts folder, "
                            "beside flamenco-manager; make it first)")
    target = folder / JOB_TYPE_FILE.name
    try:
        shutil.copyfile(JOB_TYPE_FILE, target)
    except OSError as exc:
        raise ArgumentError(f"install-job-type: cannot write {target}: {exc.strerror}") from None
    print(f"installed the job type {JOB_TYPE} as {target} (a running Manager lists it after a restart)", flush=True)
    return target


def _platform() -> str:
    return {"win32": "windows", "darwin": "darwin"}.get(sys.platform, "linux")


# ------------------------------------------------------------------------------------------------ the job's copy


def _job_folder(shared: pathlib.Path, blend: pathlib.Path) -> pathlib.Path:
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    safe = "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in blend.stem)
    folder = shared / JOBS_FOLDER / f"{safe}-{stamp}-{uuid.uuid4().hex[:6]}"
    folder.mkdir(parents=True)
    return folder


def prepare(args, folder: pathlib.Path) -> dict:
    """The job's copy of the file in ``folder`` (the recipe applied, when given) and what the job needs of it:
    {blend, frames, bake, notes}. Uses bpy to read the file; without it only --bake always/never work."""
    source = pathlib.Path(args.blend).resolve()
    target = folder / source.name
    bake_folder = source.parent / "urp_bake"
    try:
        import bpy
    except ImportError:
        bpy = None
    if bpy is None:
        if args.recipe or args.bake == "auto" or args.frames is None:
            raise ArgumentError("reading the .blend needs Blender's bpy (run this in Blender or with the bpy "
                                "module); without it give --frames and --bake always or never, and no --recipe")
        shutil.copy2(source, target)
        if bake_folder.is_dir():
            shutil.copytree(bake_folder, folder / "urp_bake")
        return {"blend": target, "frames": args.frames, "bake": args.bake == "always", "notes": []}
    pkg = _package.load()
    registry = import_module(f"{pkg.__name__}.addon").load()
    properties = import_module(f"{pkg.__name__}.addon.properties")
    farm = import_module(f"{pkg.__name__}.addon.farm")
    registered = not hasattr(bpy.types.Scene, "urp")
    if registered:
        properties.register()  # the sidebar settings, which the farm's bake reads (and --recipe writes)
    try:
        return _prepare(args, bpy, pkg, registry, farm, source, target, bake_folder, folder)
    finally:
        if registered:  # 4.5's bpy module hangs at exit with classes of ours still registered
            properties.unregister()


def _prepare(args, bpy, pkg, registry, farm, source, target, bake_folder, folder):
    if bake_folder.is_dir():  # a bake next to the file travels with it; relative paths stay as they are
        shutil.copytree(bake_folder, folder / "urp_bake")
    shutil.copy2(source, target)
    try:
        bpy.ops.wm.open_mainfile(filepath=str(target))
    except RuntimeError as exc:  # a damaged file that starts as a .blend: still the argument's fault
        raise ArgumentError(f"--blend {str(source)!r}: Blender cannot open it ({last_line(exc)})") from None
    scene = bpy.context.scene
    notes = []
    if args.recipe:
        applying = import_module(f"{pkg.__name__}.addon.applying")
        recipe = args.recipe
        try:
            applying.require_objects(recipe, args.params)
        except registry.RecipeError as exc:
            raise ArgumentError(str(exc)) from None
        view_layer = bpy.context.view_layer
        targets = (pick_objects(args.objects, recipe, view_layer, applying, registry) if args.objects is not None
                   else applying.file_targets(recipe, view_layer))
        try:
            notes.append(applying.apply_recipe(recipe, scene, targets, args.params))
        except registry.ParamError as exc:  # a value the file cannot take (refused before any change)
            raise ArgumentError(f"{recipe.id}: {exc}") from None
        except registry.RecipeError as exc:
            raise JobError(f"{recipe.id}: {exc}") from None
        properties = import_module(f"{pkg.__name__}.addon.properties")
        properties.store(getattr(scene.urp, recipe.id), recipe, args.params)  # what the farm's bake reads
        bpy.ops.wm.save_mainfile()
    frames = args.frames or f"{scene.frame_start}-{scene.frame_end}"
    states = farm.states(scene)
    ranges = frame_ranges(frames)
    first, last = min(r[0] for r in ranges), max(r[1] for r in ranges)
    for state in states:
        if state.problem:
            notes.append(f"{state.recipe}: {state.name} {state.problem}")
        if state.frames and (first < state.frames[0] or last > state.frames[1]):
            notes.append(f"{state.recipe}: frames {frames} reach past its bake's frames "
                         f"{state.frames[0]}-{state.frames[1]}")
    bake = {"always": True, "never": False}.get(args.bake, any(s.problem for s in states))
    if bake:
        shutil.copyfile(BAKE_SCRIPT, folder / BAKE_SCRIPT.name)
    return {"blend": target, "frames": frames, "bake": bake, "notes": notes}


# ------------------------------------------------------------------------------------------------ following


def _raise_interrupted(signum, frame):
    raise Interrupted(signum)


def follow(manager: Manager, job_id: str, poll: float) -> str:
    """Print one line per job and task state change until the job ends; returns its final status."""
    seen, status = {}, None
    while True:
        job = manager.call("GET", f"/jobs/{job_id}")
        tasks = manager.call("GET", f"/jobs/{job_id}/tasks").get("tasks", [])
        for task in sorted(tasks, key=lambda t: t["index_in_job"]):
            if seen.get(task["id"]) != task["status"]:
                seen[task["id"]] = task["status"]
                worker = task.get("worker") or {}
                on = f" on {worker['name']}" if worker.get("name") and task["status"] != "queued" else ""
                print(f"task {task['name']}: {task['status']}{on}", flush=True)
        if job["status"] != status:
            status = job["status"]
            print(f"job {job['name']}: {status}", flush=True)
        if status in FINAL:
            return status
        time.sleep(poll)


def _failure(manager: Manager, job_id: str) -> str:
    """The failing task's name, the last error line of its log, and its log's tail."""
    tasks = manager.call("GET", f"/jobs/{job_id}/tasks").get("tasks", [])
    failed = [t for t in tasks if t["status"] == "failed"] or [t for t in tasks if t["status"] == "soft-failed"]
    if not failed:
        return "no task failed (the job was failed by hand?)", ""
    task = failed[0]
    tail = manager.call("GET", f"/tasks/{task['id']}/logtail", text=True) or ""
    errors = [line for line in tail.splitlines() if "error" in line.lower()]
    reason = errors[-1].split("> ", 1)[-1].strip() if errors else "see its log"
    return f"task {task['name']} failed: {reason}", tail


def submit(args) -> int:
    manager = Manager(args.manager)
    version = manager.call("GET", "/version")
    types = {t["name"]: t for t in manager.call("GET", "/jobs/types").get("job_types", [])}
    if JOB_TYPE not in types:
        raise ArgumentError(f"the Manager at {manager.url} (Flamenco {version.get('version', '?')}) has no job type "
                            f"{JOB_TYPE}: install it with --install-job-type <its scripts folder> and restart it")
    if args.shared:
        shared = pathlib.Path(args.shared)
    else:
        location = manager.call("GET", f"/configuration/shared-storage/users/{_platform()}")
        shared = pathlib.Path(location["location"])
    if not shared.is_dir() or not os.access(shared, os.W_OK | os.X_OK):
        raise ArgumentError(f"the shared storage {str(shared)!r} is not a folder this machine can write (give "
                            "--shared as this machine mounts it)")
    folder = _job_folder(shared, pathlib.Path(args.blend))
    try:
        job = prepare(args, folder)
    except BaseException:
        shutil.rmtree(folder, ignore_errors=True)  # nothing of a refused job stays on the shared storage
        raise
    for note in job["notes"]:
        print(f"note: {note}", flush=True)
    output = args.output or str(folder / "frames" / "######")
    settings = {"blendfile": str(job["blend"]), "frames": job["frames"], "chunk_size": args.chunk_size,
                "render_output_path": output, "format": args.format, "bake": job["bake"],
                "bake_script": str(folder / BAKE_SCRIPT.name)}
    name = args.name or f"{pathlib.Path(args.blend).stem} {datetime.datetime.now():%Y-%m-%d %H:%M:%S}"
    body = {"name": name, "type": JOB_TYPE, "type_etag": types[JOB_TYPE]["etag"], "priority": args.priority,
            "submitter_platform": _platform(), "settings": settings,
            "metadata": {"user.name": getpass.getuser(), "project": "URP Cookbook"}}
    made = manager.call("POST", "/jobs", body)
    job_id = made["id"]
    print(f"submitted job {job_id} ({name}): frames {job['frames']} in chunks of {args.chunk_size}"
          f"{', baking first' if job['bake'] else ''}; output {output}", flush=True)
    try:
        status = follow(manager, job_id, args.poll)
    except Interrupted as exc:
        signal.signal(signal.SIGINT, signal.SIG_DFL)  # a second Ctrl-C ends this at once
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        print(f"{exc.args[0]}: cancelling job {job_id}", flush=True)
        manager.call("POST", f"/jobs/{job_id}/setstatus",
                     {"status": "cancel-requested", "reason": f"{PROG} was interrupted ({exc.args[0]})"})
        status = follow(manager, job_id, min(args.poll, 0.5))
        print(f"{PROG}: error: stopped by {exc.args[0]}: job {name} {status}", file=sys.stderr, flush=True)
        return 128 + exc.signum
    if status == "completed":
        print(f"done: frames {job['frames']} in {os.path.dirname(output)}", flush=True)
        return 0
    if status == "failed":
        reason, tail = _failure(manager, job_id)
        if tail:
            print("the end of its log:", file=sys.stderr)
            print("\n".join("    " + line for line in tail.rstrip().splitlines()), file=sys.stderr, flush=True)
        raise JobError(f"job {name} failed: {reason}")
    raise JobError(f"job {name} {status}")


def main(argv=None) -> int:
    argv = sys.argv if argv is None else argv
    previous = {s: signal.signal(s, _raise_interrupted) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        args = parse(script_args(argv))
        if args.command == "install-job-type":
            install_job_type(args.folder)
            return 0
        if args.install_job_type:
            install_job_type(args.install_job_type)
        return submit(args)
    except ArgumentError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr, flush=True)
        return 2
    except JobError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr, flush=True)
        return 1
    except Interrupted as exc:  # before the job was submitted: nothing to cancel, nothing left on the shared storage
        print(f"{PROG}: error: stopped by {exc.args[0]} before the job was submitted", file=sys.stderr, flush=True)
        return 128 + exc.signum
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


if __name__ == "__main__":
    run_main(main, PROG)
