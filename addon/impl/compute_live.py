"""Live mode of the compute recipes (docs/simulations.md, "Live mode"): the kernels step as the frame advances.

A system in Live mode (its modifier's Live input on) draws its own mesh, whose vertices this module rewrites
at each frame change (``sync``, from the frame_change_pre handler of addon/impl/compute_live_tools.py where the
system and its target are still, so the frame is evaluated once, else from its frame_change_post handler) with
the state of a simulation process kept running for it (addon/sim/live.py: the bake's kernel loop, worker.py's
``_run``, driven a frame at a time; its arrays handed over in a mapped file). A frame one on from the state's is one
step; the start frame or one before it is the seed's start state; a jump forward (or back, past the start) simulates
the frames in between, bounded as a bake of them is (``budget.check_jump``; refused, nothing changes); in the user
interface a jump runs from a modal operator a few steps a timer tick, with progress, and Esc stops it. Nothing is
written to disk. The simulation runs the values the system was applied with (a script's, the redo panel's) and
those changed in the sidebar since: speeds and distances at the next step, count, seed, start frame, spawn radius
and the clip by resetting. Each change is kept by the step it came in at (``Session.changes``) and Bake replays them,
so a bake freezes exactly the frames Live showed (the same job, kernel and targets: bit for bit).

Why a process and not numba in Blender's own: addon/sim/live.py. Where the process dies, the sidebar's status line
says so and the handler does nothing for that system until it is applied again.
"""

from __future__ import annotations

import dataclasses
import json
import os
import sys

import bpy
import numpy as np

from ... import compat
from ...node_groups import builder
from ...node_groups import compute as specs
from .. import ownership, preferences, properties
from ..recipes.compute import FLOCKING, PARTICLES, SKINNED
from ..registry import RecipeError
from ..sim import budget, live, worker
from . import compute

RECIPES = (PARTICLES, FLOCKING, SKINNED)
# The job's settings that change at the next step; every other key of the job (count, seed, spawn radius, poses,
# dt) and the start frame reset the simulation.
STEP_KEYS = ("speed", "variation", "neighbour_distance", "rotation_speed", "frame_speed")
JUMP_TICK_SECONDS = 0.05  # a jump in the user interface: about this much simulation per timer tick

SESSIONS: dict = {}  # system's session_uid -> Session
SIDEBAR: dict = {}  # system's session_uid -> the sidebar's values when last seen (an edit since is taken)
NOTES: dict = {}  # system's session_uid -> a refused jump's message, with no session to hold it
_BUSY = [False]  # a sync is running (its own frame changes, reading targets, must not sync again)
JUMP: dict = {}  # the jump the user interface is running: {"uid", "frames", "done"}


class Session:
    """One system's live simulation: its process, the frame its state is of, the settings it runs."""

    def __init__(self, recipe, ob, job, key, start):
        self.recipe, self.key, self.start, self.frame = recipe, key, start, start
        self.job = job
        self.settings = {k: job[k] for k in STEP_KEYS if k in job}
        self.changes: dict = {}
        self.error = self.note = ""
        self.client = None
        argv, env = _process()
        self.client = live.Client(argv, env, {k: v for k, v in job.items() if k != "frames"})

    def close(self):
        if self.client is not None:
            self.client.close()
            self.client = None


def _process():
    """Blender's Python running addon/sim/worker.py in live mode, as the bake starts it (compute._worker)."""
    sim_dir = os.path.dirname(os.path.abspath(worker.__file__))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p),
           "NUMBA_CACHE_DIR": compute._numba_cache()}
    return [sys.executable, "-c", live.BOOT, sim_dir], env


# --------------------------------------------------------------------------------------------- systems


def _modifier(ob, recipe):
    return compute.shading.find_group_modifier(ob, builder.find(recipe.groups()[0]))


def set_live(ob, recipe, on: bool) -> None:
    """Switch the system's drawing between its own mesh (live) and the bake."""
    mod = _modifier(ob, recipe)
    if mod is None:
        return
    ids = builder.socket_identifiers(mod.node_group)
    if specs.LIVE in ids and compat.modifier_input(mod, ids[specs.LIVE]) != on:
        compat.set_modifier_input(mod, ids[specs.LIVE], on)
        ob.update_tag()


def is_live(ob, recipe) -> bool:
    mod = _modifier(ob, recipe)
    if mod is None:
        return False
    ids = builder.socket_identifiers(mod.node_group)
    return specs.LIVE in ids and bool(compat.modifier_input(mod, ids[specs.LIVE]))


def _systems(scene):
    for ob in scene.objects:
        if ob.type != "MESH":
            continue
        for recipe in RECIPES:
            if ownership.is_ours(ob, recipe.id):
                yield ob, recipe


def _params(scene, ob, recipe):
    """The values the system runs: those it was applied with, and the sidebar's edits since (kept as applied)."""
    try:
        stored = json.loads(ob[compute.APPLIED_KEY])
    except (KeyError, TypeError, ValueError):
        stored = None
    if not isinstance(stored, dict):
        raise RecipeError(f"{ob.name} keeps no record of its apply: apply {recipe.title} again")
    known = {p.id for p in recipe.params}
    params = recipe.resolve({k: v for k, v in stored.items() if k in known}, properties.base_dir(), given=())
    settings = getattr(scene.urp, recipe.id, None) if hasattr(scene, "urp") else None
    if settings is None:
        return params
    sidebar = properties.values_of(settings, recipe)
    seen = SIDEBAR.setdefault(ob.session_uid, sidebar)
    edits = {k: v for k, v in sidebar.items() if seen.get(k) != v}
    if edits:
        SIDEBAR[ob.session_uid] = sidebar
        params = recipe.resolve({**params, **edits}, properties.base_dir(), given=())
        compute._record(ob, params)
    return params


def _target(ob, params):
    target = bpy.data.objects.get(params["target"]) if params["target"] else ob.get(compute.TARGET_KEY)
    if target is None:
        raise RecipeError("The particles have no target: set Target or apply Particles again")
    return target


def _job(recipe, scene, ob, params) -> dict:
    """The bake's job (compute._job) for these values, with no frames or targets: the live process is fed those."""
    if recipe is PARTICLES:
        _target(ob, params)
        return {"dt": scene.render.fps_base / scene.render.fps, "count": params["count"], "seed": params["seed"],
                "names": {"life": specs.LIFE, "heading": specs.HEADING, "frame": specs.FRAME}, "kind": "particles"}
    job = compute._job(recipe, scene, ob, params, [])
    job.pop("frames", None)
    job.pop("targets", None)  # fed a step at a time
    return job


def _early_targets(ob, recipe, params) -> bool:
    """Whether the step's target can be read before the frame is evaluated: the system and its target ``_still``
    (a flock with no Target orbits its origin)."""
    target = _target(ob, params) if recipe is PARTICLES else compute.flock_target_of(params)
    return _still(ob) and (target is None or _still(target))


def _targets(scene, ob, params, recipe, frames) -> list:
    """Each step's target: the particles' (x, y), a flock's position (x, y, z), in the system's space at its
    frame, as the bake reads them (compute._targets: the same arithmetic, so the same bits); [] for a flock with
    no Target (it orbits the system's origin)."""
    axes = 2
    if recipe is PARTICLES:
        target = _target(ob, params)
    else:
        target, axes = compute.flock_target_of(params), 3
        if target is None:
            return [[] for _ in frames]
    if list(frames) == [scene.frame_current]:
        if _still(ob) and _still(target):  # read before the frame's evaluation too (frame_change_pre)
            local = ob.matrix_basis.inverted() @ target.matrix_basis.translation
        else:
            local = ob.matrix_world.inverted() @ target.matrix_world.translation
        return [tuple(float(v) for v in local[:axes])]
    _BUSY[0] = True
    try:
        return compute._targets(scene, ob, target, frames, axes=axes)
    finally:
        _BUSY[0] = False


def _write(ob, session) -> None:
    """The session's frame into the system's mesh: one vertex per point, the attributes a bake frame holds."""
    mesh = ob.data
    n = session.client.count
    if len(mesh.vertices) != n or len(mesh.edges) or len(mesh.polygons):
        mesh.clear_geometry()
        mesh.vertices.add(n)
    for name, kind, array in session.client.arrays():
        attr = mesh.attributes.get(name)
        if attr is not None and (attr.data_type != kind or attr.domain != "POINT"):
            mesh.attributes.remove(attr)
            attr = None
        if attr is None:
            attr = mesh.attributes.new(name, kind, "POINT")
        attr.data.foreach_set("vector" if kind == "FLOAT_VECTOR" else "value", array)
    mesh.update()


def _clear_mesh(ob) -> None:
    if ob.type == "MESH" and len(ob.data.vertices):
        ob.data.clear_geometry()
        ob.data.update()


def stop(ob, clear=True) -> None:
    """End the system's live session (Baked, cleared, removed): its process stops, its mesh is emptied."""
    session = SESSIONS.pop(ob.session_uid, None)
    if session is not None:
        session.close()
    NOTES.pop(ob.session_uid, None)
    if clear:
        _clear_mesh(ob)


def stop_all() -> None:
    for session in SESSIONS.values():
        session.close()
    SESSIONS.clear()
    SIDEBAR.clear()
    NOTES.clear()
    JUMP.clear()


# ------------------------------------------------------------------------------------------------ sync


def on_frame_change(scene) -> None:
    """The frame_change_post handler's work: every live system of ``scene`` to the scene's frame."""
    if _BUSY[0] or JUMP:
        return
    if not bpy.app.background and bpy.app.is_job_running("RENDER"):
        return  # a render of the interface runs in a thread of its own: no data is changed under it (bake first)
    for ob, recipe in list(_systems(scene)):
        if is_live(ob, recipe) or _mode_edited(scene, ob, recipe):
            sync(scene, ob, recipe)
        elif ob.session_uid in SESSIONS:
            stop(ob, clear=False)


def on_frame_change_pre(scene) -> None:
    """The frame_change_pre handler's work: a live system one step behind the new frame whose target is still
    (``_still``) steps and is written here, before the frame is evaluated, so that Blender evaluates what it
    draws once a frame (written after, in frame_change_post, the frame's evaluation runs on the old state first,
    then again on the new: the group's render-width drivers re-evaluate the system at every frame change). Every
    other case (a moving target, a reset, a jump, an edit of the mode) is left to ``on_frame_change``."""
    if _BUSY[0] or JUMP:
        return
    if not bpy.app.background and bpy.app.is_job_running("RENDER"):
        return
    for ob, recipe in list(_systems(scene)):
        session = SESSIONS.get(ob.session_uid)
        if session is None or session.client is None or session.error or scene.frame_current != session.frame + 1:
            continue
        if is_live(ob, recipe):
            sync(scene, ob, recipe, early=True)


def _still(ob) -> bool:
    """Whether ``ob``'s world matrix is its own transform (no animation, parent or constraint): then
    ``matrix_basis`` is the matrix the frame's evaluation gives it, the same bits, before that evaluation."""
    return ob.animation_data is None and ob.parent is None and len(ob.constraints) == 0


def _mode_edited(scene, ob, recipe) -> bool:
    """Mode set to Live in the sidebar since it was last seen (a baked system, which ``sync`` would not see)."""
    settings = getattr(scene.urp, recipe.id, None) if hasattr(scene, "urp") else None
    if settings is None:
        return False
    seen = SIDEBAR.get(ob.session_uid)
    if seen is None:  # first seen (a file opened): what the sidebar says now is no edit
        SIDEBAR[ob.session_uid] = properties.values_of(settings, recipe)
        return False
    return settings.mode == "LIVE" and seen.get("mode") != "LIVE"


def _report(session_or_uid, text) -> None:
    """A refusal or failure: into the status line, and printed once (no traceback, no repeat each frame)."""
    holder = session_or_uid if isinstance(session_or_uid, Session) else None
    old = holder.note if holder else NOTES.get(session_or_uid, "")
    if holder:
        holder.note = text
    else:
        NOTES[session_or_uid] = text
    if text and text != old:
        print(f"URP Live: {text}", flush=True)


def sync(scene, ob, recipe, progress=None, early=False) -> None:
    """The system's state to the scene's frame (see the module's text). Errors go to the status line. ``early``:
    from frame_change_pre, only a step of an unchanged session whose target and system are ``_still``."""
    uid = ob.session_uid
    session = SESSIONS.get(uid)
    try:
        params = _params(scene, ob, recipe)
        if params["mode"] != "LIVE":
            set_live(ob, recipe, False)
            stop(ob)
            return
        set_live(ob, recipe, True)  # Mode set to Live in the sidebar
        job = _job(recipe, scene, ob, params)
    except (RecipeError, ValueError, KeyError) as exc:
        _report(session or uid, str(exc))
        return
    start = params["frame_start"]
    key = json.dumps({**{k: v for k, v in job.items() if k not in STEP_KEYS}, "start": start}, sort_keys=True)
    if session is not None and session.error and session.key == key:
        return  # its process died: nothing until applied again or reset
    want = max(scene.frame_current, start)
    fresh = session is None or session.key != key or bool(session.error) or want < session.frame
    origin = start if fresh else session.frame
    steps = want - origin
    if early:
        try:
            if fresh or steps != 1 or not _early_targets(ob, recipe, params):
                return
        except RecipeError:
            return  # said by frame_change_post's sync
    if steps > 1:
        try:
            budget.check_jump(job["kind"], job["count"], origin + 1, want, job["names"], bool(job.get("poses")),
                              *preferences.bake_limit())
        except budget.BakeTooLarge as exc:
            _report(session or uid, str(exc))
            return
    if steps > 1 and not bpy.app.background and progress is None and _start_jump(ob, origin, want, fresh):
        return
    try:
        if fresh:
            if session is not None:
                session.close()
            session = SESSIONS[uid] = Session(recipe, ob, job, key, start)
            NOTES.pop(uid, None)
        _report(session, "")
        if fresh or want != session.frame:  # the handler runs once per recipe: a second call finds the frame done
            _advance(scene, ob, recipe, params, session, job, want, progress)
            _write(ob, session)
    except live.LiveError as exc:
        session = SESSIONS.get(uid)
        if session is None:
            NOTES[uid] = f"Live stopped: {exc}"
            print(f"URP Live: {NOTES[uid]}", flush=True)
            return
        session.error = f"Live stopped: {exc}"
        session.close()
        print(f"URP Live: {session.error}", flush=True)


def _advance(scene, ob, recipe, params, session, job, want, progress=None) -> None:
    """Step the session from its frame to ``want``, the settings changed since its last step going in first."""
    steps = want - session.frame
    if steps <= 0:
        return
    settings = {k: job[k] for k in STEP_KEYS if k in job}
    changed = {k: v for k, v in settings.items() if session.settings.get(k) != v}
    frames = range(session.frame + 1, want + 1)
    targets = _targets(scene, ob, params, recipe, frames)
    session.client.step(targets, changed, progress)
    if changed:
        session.changes[str(session.frame + 1 - session.start)] = changed
        session.settings.update(changed)
    session.frame = want


# ---------------------------------------------------------------------------------- jumps in the interface


def _start_jump(ob, origin, want, fresh) -> bool:
    """Run a jump from the modal operator (a few steps a tick, progress, Esc stops it): False where it cannot
    start (no window), and the jump runs here at once."""
    wm = bpy.context.window_manager
    window = wm.windows[0] if wm is not None and len(wm.windows) else None
    if window is None:
        return False
    JUMP.update(uid=ob.session_uid, name=ob.name, want=want, fresh=fresh)

    def begin():
        if not hasattr(bpy.types, URP_OT_live_jump.__name__):  # registered when first needed: no sidebar button
            bpy.utils.register_class(URP_OT_live_jump)
        with bpy.context.temp_override(window=window):
            if bpy.ops.urp.live_jump("INVOKE_DEFAULT") != {"RUNNING_MODAL"}:
                JUMP.clear()
        return None

    bpy.app.timers.register(begin, first_interval=0.0)
    return True


def jump_tick(context):
    """One tick of the interface's jump: (done, total, text), or None when it is over."""
    scene = context.scene
    ob = next((o for o, _r in _systems(scene) if o.session_uid == JUMP.get("uid")), None)
    if ob is None:
        JUMP.clear()
        return None
    recipe = next(r for o, r in _systems(scene) if o == ob)
    uid, want = ob.session_uid, JUMP["want"]
    try:
        params = _params(scene, ob, recipe)
        job = _job(recipe, scene, ob, params)
        session = SESSIONS.get(uid)
        if JUMP.pop("fresh", False) or session is None:
            if session is not None:
                session.close()
            key = json.dumps({**{k: v for k, v in job.items() if k not in STEP_KEYS},
                              "start": params["frame_start"]}, sort_keys=True)
            session = SESSIONS[uid] = Session(recipe, ob, job, key, params["frame_start"])
            JUMP["from"] = session.frame
        JUMP.setdefault("from", session.frame)
        per_step = budget.live_seconds(job["kind"], job["count"], 1)
        chunk = max(1, int(JUMP_TICK_SECONDS / max(per_step, 1e-6)))
        here = min(want, session.frame + chunk)
        _BUSY[0] = True
        try:
            _advance(scene, ob, recipe, params, session, job, here)
        finally:
            _BUSY[0] = False
        total, done = want - JUMP["from"], here - JUMP["from"]
        if here >= want:
            _write(ob, session)
            JUMP.clear()
            return None
        return done, total, f"{ob.name}: frame {here} of {want}"
    except (RecipeError, ValueError, KeyError, live.LiveError) as exc:
        session = SESSIONS.get(uid)
        if session is not None:
            session.error = f"Live stopped: {exc}"
            session.close()
        JUMP.clear()
        return None


def jump_stopped(context) -> None:
    """Esc: the state stays at the frame the jump reached, drawn; the scene's frame is left as it is."""
    uid = JUMP.get("uid")
    JUMP.clear()
    session = SESSIONS.get(uid)
    ob = next((o for o, _r in _systems(context.scene) if o.session_uid == uid), None)
    if session is not None and ob is not None and session.client is not None:
        _write(ob, session)
        session.note = f"Jump stopped at frame {session.frame}: step on from there, or go back to the start"


# ------------------------------------------------------------------------------------ what others call


def applied(scene, ob, recipe, params) -> None:
    """After an apply: the sidebar seen now (its later edits are taken live), the drawing switched by Mode, and
    the current state drawn again (an apply from the redo panel undid the mesh's last frame first)."""
    settings = getattr(scene.urp, recipe.id, None) if hasattr(scene, "urp") else None
    if settings is not None:
        SIDEBAR[ob.session_uid] = properties.values_of(settings, recipe)
    on = params["mode"] == "LIVE"
    set_live(ob, recipe, on)
    session = SESSIONS.get(ob.session_uid)
    if not on:
        stop(ob)
    elif session is not None and session.client is not None:
        session.error = ""
        _write(ob, session)
    elif session is not None:  # its process had died: applied again, it starts anew at the next frame change
        stop(ob, clear=False)


def replay(ob, job, params) -> dict:
    """A bake's job made to freeze what Live showed: the settings at the live run's start, and its changes by
    step (only where the live run is of the same job)."""
    session = SESSIONS.get(ob.session_uid)
    if session is None or not session.changes or session.start != params["frame_start"]:
        return job
    base = {k: v for k, v in session.job.items() if k != "frames"}
    if any(job.get(k) != base.get(k) for k in base if k not in STEP_KEYS and k != "targets"):
        return job
    return {**job, **{k: base[k] for k in STEP_KEYS if k in base}, "changes": dict(session.changes)}


def to_baked(scene, ob, recipe) -> None:
    """A bake went in, or Clear removed it: the system draws the bake (Mode: Baked; after Clear, nothing until a
    bake or Mode: Live), its live session ends."""
    try:
        stored = json.loads(ob[compute.APPLIED_KEY])
        stored["mode"] = "BAKED"
        ob[compute.APPLIED_KEY] = json.dumps(stored)
    except (KeyError, TypeError, ValueError):
        pass
    settings = getattr(scene.urp, recipe.id, None) if hasattr(scene, "urp") else None
    if settings is not None:  # the sidebar shows Baked too (its Apply keeps the bake drawn)
        settings.mode = "BAKED"
        if ob.session_uid in SIDEBAR:
            SIDEBAR[ob.session_uid] = properties.values_of(settings, recipe)
    set_live(ob, recipe, False)
    stop(ob)


def status_line(ob) -> str:
    """The sidebar's line for a live system ("" for a baked one)."""
    session = SESSIONS.get(ob.session_uid)
    if session is None:  # nothing stepped yet (or refused before a first state): the Mode field says Live
        return NOTES.get(ob.session_uid, "")
    if session.error:
        return session.error
    line = f"Live: frame {session.frame}, {session.client.count:,} points"
    return f"{line}\n{session.note}" if session.note else line


def state(ob, path: str) -> dict:
    """The live state's arrays (positions, velocities or directions, ...): for tests and scripts."""
    session = SESSIONS.get(ob.session_uid)
    if session is None or session.client is None:
        raise RecipeError(f"{ob.name} has no live state")
    session.client.state(path)
    with np.load(path) as data:
        return {k: data[k].copy() for k in data.files}


def before_save() -> None:
    """The live meshes are emptied before the file is saved (nothing of a live run goes to disk)..."""
    for uid, session in SESSIONS.items():
        for ob in bpy.data.objects:
            if ob.session_uid == uid:
                _clear_mesh(ob)


def after_save() -> None:
    """... and drawn again after."""
    for uid, session in SESSIONS.items():
        if session.client is None:
            continue
        for ob in bpy.data.objects:
            if ob.session_uid == uid:
                _write(ob, session)


# ------------------------------------------------------------------------------------- the command line


def check_frame(recipe, params, frame) -> None:
    """Refuse a live run from ``params``' start state to ``frame`` past a jump's bounds (``budget.check_jump``:
    100,000 frames, the Bake Limit, the time; a BakeTooLarge with the estimate), from the values alone:
    scripts/render.py checks it before it opens a file, ``run_to`` again for each live system before any steps."""
    start = params["frame_start"]
    if frame - start > 1:  # one step is no jump (``sync``)
        budget.check_jump("particles" if recipe is PARTICLES else "flock", params["count"], start + 1, frame,
                          {"life": specs.LIFE, "heading": specs.HEADING, "frame": specs.FRAME}, recipe is SKINNED,
                          *preferences.bake_limit())


def run_to(scene, frame, report=print) -> list:
    """scripts/render.py's Live frame (docs/cli.md): every live system of ``scene`` simulated from its start state
    to ``frame`` in one jump, as a frame change in background mode runs it, with every jump's bound checked before
    any system steps (``check_frame``: BakeTooLarge raised), ``report(line)`` once a step ("[3/11] frame 4: 2,000
    particles live") and a failure raised (RecipeError) instead of only said. The scene's frame is set to ``frame``
    (no frame change: the next ``frame_set(frame)`` finds every state there). Nothing is written to disk;
    ``stop_all`` ends the processes. Returns the names of the systems run."""
    plans = []
    for ob, recipe in list(_systems(scene)):
        if not is_live(ob, recipe):
            continue
        params = _params(scene, ob, recipe)
        if params["mode"] != "LIVE":
            continue
        _job(recipe, scene, ob, params)  # a system that cannot run (no target) refused before any steps
        check_frame(recipe, params, frame)
        plans.append((ob, recipe, params["frame_start"]))
    scene.frame_current = frame
    for ob, recipe, start in plans:
        stop(ob, clear=False)  # from the start state
        what = "particles" if recipe is PARTICLES else "boids"

        def progress(done, total, ob=ob, start=start, what=what):
            count = SESSIONS[ob.session_uid].client.count
            report(f"[{done}/{total}] frame {start + done}: {count:,} {what} live")

        sync(scene, ob, recipe, progress=progress)
        session = SESSIONS.get(ob.session_uid)
        if session is None or session.error or session.frame != max(frame, start):
            problem = (session.error or session.note) if session is not None else NOTES.get(ob.session_uid, "")
            raise RecipeError(f"{ob.name}: {problem or f'Live did not reach frame {frame}'}")
    return [ob.name for ob, _recipe, _start in plans]


class URP_OT_live_jump(bpy.types.Operator):
    """Simulate a Live system's frames up to the frame gone to, a few steps a tick, with progress; Esc stops"""

    bl_idname = "urp.live_jump"
    bl_label = "Live Jump"
    bl_options = {"INTERNAL"}

    def invoke(self, context, event):
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.001, window=context.window)
        self._started = False
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def _finish(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)

    def modal(self, context, event):
        if event.type == "ESC":
            jump_stopped(context)
            self._finish(context)
            self.report({"WARNING"}, "Live jump stopped")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        tick = jump_tick(context)
        if tick is None:
            self._finish(context)
            for area in context.screen.areas if context.screen is not None else ():
                area.tag_redraw()
            return {"FINISHED"}
        done, total, text = tick
        wm = context.window_manager
        if not self._started:
            wm.progress_begin(0, max(total, 1))
            self._started = True
        wm.progress_update(done)
        if context.workspace is not None:
            context.workspace.status_text_set(f"Live: {text} ({done}/{total}), Esc to stop")
        return {"RUNNING_MODAL"}


# ------------------------------------------------------------------------------------------------ hooks


def _hooks(recipe):
    """addon/impl/compute.py's hooks with Live mode's part: the apply switches the drawing by Mode, a bake
    replays what Live showed and switches to Baked, the status line says the live state."""
    base = compute.HOOKS[recipe.id]

    def apply(scene, objects, params):
        message = base.apply(scene, objects, params)
        ob = compute.system(scene, recipe.id)
        if ob is not None:
            applied(scene, ob, recipe, params)
        if params["mode"] == "LIVE":
            message = message.replace("; Bake simulates frames", "; live as the frame advances, Bake freezes frames")
        return message

    def bake(scene, params):
        steps = base.bake(scene, params)  # every check first, as compute's bake
        return _then_baked(steps, scene)

    def _then_baked(steps, scene):
        yield from steps
        ob = compute.system(scene, recipe.id)
        if ob is not None:
            to_baked(scene, ob, recipe)

    def status(scene):
        line = base.status(scene)
        ob = compute.system(scene, recipe.id)
        live_line = status_line(ob) if ob is not None and is_live(ob, recipe) else ""
        if live_line:
            line = f"{line}\n{live_line}"
        return line

    def clear(scene):
        message = base.clear(scene)
        ob = compute.system(scene, recipe.id)
        if ob is not None:
            to_baked(scene, ob, recipe)
        return message

    return dataclasses.replace(base, apply=apply, bake=bake, clear=clear, status=status)


compute.REPLAY[0] = replay
HOOKS = {recipe.id: _hooks(recipe) for recipe in RECIPES}
