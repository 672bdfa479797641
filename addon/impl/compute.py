"""The compute-shader recipes in Blender: a system object per recipe, its bake run by the simulation process.

Applying makes (or reuses) the system, marked as the recipe's (``ownership``), whose geometry-nodes modifier
draws a Bake node. The bake hook starts addon/sim/worker.py in a process of its own, turns each frame it writes
into a progress step, and after the last one puts the staged frames in as the modifier's bake (packed, or in a
folder next to the .blend; the staging folders are addon/sim/staging.py's). The three recipes share every hook but
their apply and demo (``_hooks``). Skinned Flocking's own bird (its Bird parameter) is sampled into poses by
addon/impl/compute_bird.py and drawn through the same Bird and Poses inputs as the add-on's bird. Live mode (the
kernels stepped as the frame advances, the default after Apply) wraps these hooks: addon/impl/compute_live.py.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

import bpy
import numpy as np

from ... import compat
from ...node_groups import builder
from ...node_groups import compute as specs
from .. import applying, farm, ownership, preferences, properties, shading, stage
from ..recipes.compute import BIRD_COLOR, FLOCKING, PARTICLES, SKINNED, STORAGE
from ..registry import Hooks, RecipeError
from ..sim import bird as bird_sim
from ..sim import bakefile, budget, flocking, staging, stop, worker
from . import compute_bird, compute_points

TARGET_KEY = "urp_target"  # on a particle system: the target object it was applied with
BAKED_KEY = "urp_baked"  # on a system: "START END STORAGE" of its bake, set when a bake goes in
APPLIED_KEY = "urp_applied"  # on a system: JSON of the parameters it was last applied with (what Bake bakes)
ROLE_KEY = "urp_role"  # on the objects a system draws: "bird", "poses <count>"; "bird: <name>", "poses: <name>"
# for the user's bird of that name (its copy and its sampled poses)
BAKE_FOLDER = "urp_bake"  # next to the .blend: one folder per system
# The gallery's ParticleFun: a tenth of the default count, baked to frame 96 (4 s at 24 fps: every particle of the
# start sphere has fallen through the target, most have respawned by it and swirl after it), 1.6 MB a frame.
DEMO_PARTICLES = 100_000
DEMO_FRAME = {"particles": 96, "flocking": 240}  # the frame the demos show (ParticleFun's bake ends there)
DEMO_ORBIT = (2.0, 48)  # the demo target's circle: radius (m) and frames per turn


def _numba_cache() -> str:
    """Where the simulation process keeps numba's compiled kernels: the extension's user folder (a temporary
    one when the add-on runs from a source tree, not installed)."""
    try:
        return bpy.utils.extension_path_user(__package__.rsplit(".", 2)[0], path="numba_cache", create=True)
    except (ValueError, KeyError, AttributeError):
        return os.path.join(tempfile.gettempdir(), "urp_cookbook_numba_cache")


# ------------------------------------------------------------------------------------------------ systems


def system(scene, recipe_id):
    """The recipe's system object in ``scene`` (the active one if it is one), or None."""
    active = bpy.context.view_layer.objects.active if bpy.context.scene == scene else None
    if ownership.is_ours(active, recipe_id) and active.type == "MESH":
        return active
    return next((ob for ob in scene.objects if ownership.is_ours(ob, recipe_id) and ob.type == "MESH"), None)


def _make_system(scene, recipe, name, group, values):
    """The recipe's system object (made at the world origin when the scene has none), its modifier's inputs
    set from ``values``."""
    ob = system(scene, recipe.id)
    if ob is None:
        ob = ownership.mark(bpy.data.objects.new(name, bpy.data.meshes.new(name)), recipe.id)
        scene.collection.objects.link(ob)
    shading.group_modifier(ob, group, name, values)
    return ob


def _record(ob, params) -> None:
    """Keep on the system what it was applied with: Bake bakes these (not the sidebar's values, which take
    effect when applied), and the sidebar shows them."""
    ob[APPLIED_KEY] = json.dumps({k: list(v) if isinstance(v, tuple) else v for k, v in params.items()})


def _applied(recipe):
    """The ``applied`` hook: the parameters the scene's system was last applied with, checked again (None: no
    system, or one applied by an add-on that kept no record)."""

    def applied(scene):
        ob = system(scene, recipe.id)
        try:
            stored = json.loads(ob[APPLIED_KEY]) if ob is not None and APPLIED_KEY in ob else None
        except (TypeError, ValueError):
            return None
        if not isinstance(stored, dict):
            return None
        known = {p.id for p in recipe.params}
        params = recipe.resolve({k: v for k, v in stored.items() if k in known}, properties.base_dir())
        if recipe is PARTICLES:
            params["target"] = ""  # the target it was applied with (TARGET_KEY) even if renamed since
        return params

    return applied


def applied_line(recipe, params, layout=None) -> str:
    """The sidebar's line for what was applied: "Applied: 200 particles, frames 1-4 (bake: 14.5 kB)"."""
    what = ("particle" if recipe is PARTICLES else "boid") + ("s" if params["count"] != 1 else "")
    est = _estimate(recipe, params, layout)
    return (f"Applied: {params['count']:,} {what}, frames {params['frame_start']}-{params['frame_end']} "
            f"(bake: {budget.size(est.bytes)})")


def _hidden_object(name, data, recipe_id, role):
    """An object outside every scene that a system draws (the bird, its poses), made once per file and found
    again by its markers, whatever it is called now."""
    ob = ownership.find(bpy.data.objects, recipe_id, **{ROLE_KEY: role})
    if ob is None:
        ob = ownership.mark(bpy.data.objects.new(name, data()), recipe_id, **{ROLE_KEY: role})
    return ob


def _vertex_index(mesh):
    """Each vertex's index as the VERTEX attribute, which the skinned drawing keeps through Realize Instances."""
    if mesh.attributes.get(specs.VERTEX) is not None:
        mesh.attributes.remove(mesh.attributes[specs.VERTEX])
    index = mesh.attributes.new(specs.VERTEX, "INT", "POINT")
    index.data.foreach_set("value", np.arange(len(mesh.vertices), dtype=np.int32))
    return mesh


def _bird_mesh(name="URP Bird"):
    verts, faces = bird_sim.rest()
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    _vertex_index(mesh)
    mat = stage.principled_material(name, BIRD_COLOR)
    mat.node_tree.nodes["Principled BSDF"].inputs["Roughness"].default_value = 0.6
    mesh.materials.append(mat)
    return mesh


def _pose_mesh(count: int):
    """The flap clip baked into ``count`` poses: a mesh of points only, pose p's vertex v at p × V + v."""
    return _points_mesh(f"URP Bird Poses ({count})", bird_sim.poses(count))


def _points_mesh(name, positions):
    """A mesh of points only at ``positions`` ((N, 3), or (poses, V, 3): pose p's vertex v at p × V + v)."""
    positions = np.ascontiguousarray(positions, np.float32).reshape(-1, 3)
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(positions))
    mesh.attributes["position"].data.foreach_set("vector", positions.ravel())
    return mesh


def _own_bird(scene, recipe, source):
    """The user's bird for the skinned flock (docs/simulations.md, "Your own bird"): its animation sampled into
    poses (addon/impl/compute_bird.py, every refusal before anything is made), drawn as the add-on's bird is, by a
    copy of its mesh at the clip's start (with the VERTEX index) and a mesh of the poses, both outside every scene,
    made once per bird and given the new meshes at each apply. Returns (bird, poses, their pose count, what was
    sampled, the meshes they held before, which ``_drop_meshes`` removes once the system draws the new ones)."""
    view_layer = bpy.context.view_layer if scene == bpy.context.scene else scene.view_layers[0]
    rest, positions, what = compute_bird.sample(scene, view_layer, source)
    count = len(positions)
    rest.name = f"URP Bird ({source.name})"
    meshes = {"bird": _vertex_index(rest),
              "poses": _points_mesh(f"URP Bird Poses ({source.name}, {count})", positions)}
    made = {role: _hidden_object(mesh.name, lambda mesh=mesh: mesh, recipe.id, f"{role}: {source.name}")
            for role, mesh in meshes.items()}
    before = {role: ob.data for role, ob in made.items()}
    for role, ob in made.items():
        ob.data = meshes[role]
    return made["bird"], made["poses"], count, what, before


def _drop_meshes(before, objects) -> None:
    """Remove the meshes the own bird's objects held before this apply, now that nothing uses them, and give the
    new ones the names they took (made while those held them: "URP Bird (Bird).001")."""
    for ob, mesh in zip(objects, before.values()):
        if mesh is not None and mesh != ob.data and mesh.users == 0:
            name = mesh.name
            bpy.data.meshes.remove(mesh)
            ob.data.name = name


def _particle_target(scene):
    """The add-on's target: an empty at the world origin (animate it: Unity's mouse position)."""
    ob = next((o for o in scene.objects if ownership.is_ours(o, PARTICLES.id) and o.type == "EMPTY"), None)
    if ob is None:
        ob = ownership.mark(bpy.data.objects.new("URP Particle Target", None), PARTICLES.id)
        ob.empty_display_type, ob.empty_display_size = "SPHERE", 0.3
        scene.collection.objects.link(ob)
    return ob


# ------------------------------------------------------------------------------------------------ apply


def _apply_particles(scene, objects, params):
    target = bpy.data.objects[params["target"]] if params["target"] else None
    draw, color = builder.build_all(PARTICLES.groups())
    material, _node = shading.group_material("URP Particles", color, PARTICLES.id, {"ALL": "Shader"})
    compute_points.drive_render_width(draw)  # points of Point Size pixels, blended by life: compute_points.py
    compute_points.blended(material)
    target = target or _particle_target(scene)
    ob = _make_system(scene, PARTICLES, "URP Particles", draw,
                      {**PARTICLES.socket_values(params), "Material": material})
    ob[TARGET_KEY] = target
    compute_points.unshadowed(ob)
    _record(ob, params)
    return (f"URP Particles: {params['count']:,} particles pulled towards {target.name}; Bake simulates frames "
            f"{params['frame_start']}-{params['frame_end']}")


def _pose_count(scene, params) -> int:
    """How many poses the flap clip is baked into: the power of two nearest to the scene's fps × its length."""
    return flocking.frame_count(scene.render.fps / scene.render.fps_base, params["clip_length"])


def _apply_flock(recipe):
    skinned = recipe is SKINNED

    def apply(scene, objects, params):
        given = params.get("bird")
        own, before = skinned and bool(given), {}
        if own:  # sampled first: a refusal leaves everything as it was
            bird, poses, count, what, before = _own_bird(scene, recipe, bpy.data.objects[given])
        else:
            bird = bpy.data.objects[given] if given else _hidden_object("URP Bird", _bird_mesh, recipe.id, "bird")
        (draw,) = builder.build_all(recipe.groups())
        values = {**recipe.socket_values(params), "Bird": bird}
        if skinned and not own:
            count = _pose_count(scene, params)
            poses = _hidden_object(f"URP Bird Poses ({count})", lambda: _pose_mesh(count), recipe.id,
                                   f"poses {count}")
        if skinned:
            values["Poses"] = poses
        try:
            ob = _make_system(scene, recipe, "URP Flock" if not skinned else "URP Skinned Flock", draw, values)
        except BaseException:
            if own:  # the own bird's objects hold their meshes of before again (the new ones are removed)
                bird.data, poses.data = before["bird"], before["poses"]
            raise
        _record(ob, params)
        if own:
            _drop_meshes(before, (bird, poses))
        flap = f", the flap baked into {count} poses" if skinned else ""
        if own:
            flap = f", {given}'s animation ({what}) sampled into {count} poses"
        return (f"{recipe.title}: {params['count']:,} boids{flap}; Bake simulates frames "
                f"{params['frame_start']}-{params['frame_end']}")

    return apply


# ------------------------------------------------------------------------------------------------ bake


def _folder(ob) -> str:
    """The bake folder of a system next to the .blend, relative (//) as Blender stores paths; in a run that does
    not save the file (``staging.scratch``), the folder of the same name in its scratch folder."""
    scratch = staging.scratch_folder()
    if scratch:
        return os.path.join(scratch, staging.folder_name(ob.name))
    return f"//{BAKE_FOLDER}/{staging.folder_name(ob.name)}"


def _require_system(scene, recipe):
    """The system and its modifier (the one drawing the recipe's first group), or a RecipeError."""
    ob = system(scene, recipe.id)
    mod = shading.find_group_modifier(ob, builder.find(recipe.groups()[0])) if ob is not None else None
    if mod is None or not mod.bakes:
        raise RecipeError(f"No {recipe.title} system in the scene: apply {recipe.title} first")
    return ob, mod


def _fresh_modifier(ob, mod):
    """A new modifier in place of ``mod`` with the same group and inputs: Blender keeps each modifier's loaded
    bake frames, and only a new one reads a replaced bake (a new modifier, a reopened file)."""
    index = list(ob.modifiers).index(mod)
    name, group, shown = mod.name, mod.node_group, (mod.show_viewport, mod.show_render)
    inputs = compat.modifier_inputs(mod)
    ob.modifiers.remove(mod)
    new = ob.modifiers.new(name, "NODES")
    new.node_group = group
    compat.copy_modifier_inputs(inputs, new)
    new.show_viewport, new.show_render = shown
    ob.modifiers.move(len(ob.modifiers) - 1, index)
    return new


def _commit(ob, mod, staged, params):
    """Put the staged frames in as the system's bake (replacing the previous one)."""
    previous = mod.bakes[0].directory if mod.bakes[0].bake_target == "DISK" else ""
    mod = _fresh_modifier(ob, mod)
    bake = mod.bakes[0]
    bake.bake_mode = "ANIMATION"
    bake.use_custom_simulation_frame_range = True
    bake.frame_start, bake.frame_end = params["frame_start"], params["frame_end"]
    bake.use_custom_path = True
    bake.bake_target = "DISK"
    scratch = staging.scratch_folder()  # a run that does not save the file: the file's own folders stay
    if params["storage"] == "DISK":
        staging.move_in(staged, bpy.path.abspath(_folder(ob)))
        bake.directory = _folder(ob)
        if not scratch:
            _drop_folder(previous, keep=_folder(ob))
    else:
        if not scratch:
            _drop_folder(previous, keep="")
        bake.directory = staged
        with bpy.context.temp_override(object=ob, active_object=ob):
            bpy.ops.object.geometry_node_bake_pack_single(session_uid=ob.session_uid, modifier_name=mod.name,
                                                           bake_id=bake.bake_id)
        shutil.rmtree(staged, ignore_errors=True)
        bake.use_custom_path = False
    ob[BAKED_KEY] = f"{params['frame_start']} {params['frame_end']} {params['storage']}"


def _drop_folder(directory: str, keep: str) -> None:
    """Remove a previous bake's folder next to the .blend (the system was renamed, or its bake is packed now):
    only one of ours, under urp_bake/."""
    if not directory.startswith(f"//{BAKE_FOLDER}/") or directory == keep or not bpy.data.filepath:
        return
    shutil.rmtree(bpy.path.abspath(directory), ignore_errors=True)


def _staging_parent(params):
    """Where the bake's frames are staged, and the prefix of staging folders there: beside the bake's folder
    (urp_bake/ next to the .blend), also for a bake that is then packed into a saved file; an unsaved file's
    packed bake has only the temporary folder; a run that does not save the file, its scratch folder."""
    if staging.scratch_folder():
        return staging.scratch_folder(), staging.PREFIX["TEMP"]
    if bpy.data.filepath:
        return bpy.path.abspath(f"//{BAKE_FOLDER}"), staging.PREFIX["DISK"]
    if params["storage"] == "DISK":
        raise RecipeError("Save the .blend file first: a bake next to it needs its folder (or choose "
                          "Storage: In .blend)")
    return tempfile.gettempdir(), staging.PREFIX["TEMP"]


def _staging(params) -> str:
    """A new folder for the frames being baked, next to where the bake goes (so a DISK bake moves in at once, and
    a killed bake's staging is found and removed by the next one)."""
    parent, prefix = _staging_parent(params)
    try:
        return staging.make(parent, prefix)
    except OSError as exc:
        raise RecipeError(f"Cannot write the bake next to the .blend file: {exc}") from None


def _targets(scene, ob, target, frames, axes=2) -> list:
    """The target's (x, y) in the system's space at each frame (``axes`` 3: (x, y, z), a flock's position): one
    frame change per frame only if it moves."""
    moving = target.animation_data is not None or target.parent is not None or len(target.constraints) > 0 \
        or ob.animation_data is not None
    here, out = scene.frame_current, []
    for frame in frames:
        if moving:
            scene.frame_set(frame)
        local = ob.matrix_world.inverted() @ target.matrix_world.translation
        out.append(tuple(float(v) for v in local[:axes]))
    if moving:
        scene.frame_set(here)
    return out


def flock_target_of(params):
    """A flock's Target object, or None (the flock orbits the system's origin); RecipeError where it is gone."""
    if not params.get("target"):
        return None
    target = bpy.data.objects.get(params["target"])
    if target is None:
        raise RecipeError(f"The flock's target {params['target']!r} is gone: set Target, or clear it")
    return target


def _bake_node(mod):
    """The Bake node the system's modifier reads its frames through."""
    return next(n for n in mod.node_group.nodes if n.bl_idname == "GeometryNodeBake")


def _job(recipe, scene, ob, params, frames) -> dict:
    """The worker's job (addon/sim/worker.py) for this system and its parameters."""
    job = {"frames": list(frames), "dt": scene.render.fps_base / scene.render.fps, "count": params["count"],
           "seed": params["seed"], "names": {"life": specs.LIFE, "heading": specs.HEADING, "frame": specs.FRAME}}
    if recipe is PARTICLES:
        target = bpy.data.objects.get(params["target"]) if params["target"] else ob.get(TARGET_KEY)
        if target is None:
            raise RecipeError("The particles have no target: set Target or apply Particles again")
        return {**job, "kind": "particles", "targets": _targets(scene, ob, target, frames)}
    job.update(kind="flock", spawn_radius=params["spawn_radius"], speed=params["boid_speed"],
               variation=params["speed_variation"], neighbour_distance=params["neighbour_distance"],
               rotation_speed=params["rotation_speed"])
    flock_target = flock_target_of(params)
    if flock_target is not None and frames:  # the flock position at each frame (else the system's origin)
        job["targets"] = _targets(scene, ob, flock_target, frames, axes=3)
    if recipe is SKINNED:
        job.update(poses=_drawn_pose_count(ob) or _pose_count(scene, params), frame_speed=params["frame_speed"])
    return job


def _drawn_pose_count(ob):
    """How many poses the skinned system draws: its Poses object's points over its Bird's vertices (the user's
    bird's sampled clip, or the flap as applied), or None where it draws none."""
    mod = shading.find_group_modifier(ob, builder.find(SKINNED.groups()[0]))
    if mod is None:
        return None
    ids = builder.socket_identifiers(mod.node_group)
    poses, bird = (compat.modifier_input(mod, ids[name]) for name in ("Poses", "Bird"))
    if poses is None or bird is None or poses.type != "MESH" or bird.type != "MESH" or not len(bird.data.vertices):
        return None
    count, rest = divmod(len(poses.data.vertices), len(bird.data.vertices))
    return count if count and not rest else None


def _estimate(recipe, params, layout=None) -> budget.Estimate:
    """What baking ``params`` writes (``budget``: exactly the bytes addon/sim/bakefile.py writes for ``layout``,
    this Blender's bake format; without it the default's, whose meta files differ by a few bytes a frame) and
    takes."""
    names = {"life": specs.LIFE, "heading": specs.HEADING, "frame": specs.FRAME}
    return budget.estimate("particles" if recipe is PARTICLES else "flock", params["count"], params["frame_start"],
                           params["frame_end"], names, skinned=recipe is SKINNED, layout=layout)


def _worker(job):
    """Start the simulation process: Blender's Python running addon/sim/worker.py on ``job``. Returns the
    process and the file its error output goes to."""
    sim_dir = os.path.dirname(os.path.abspath(worker.__file__))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p), "NUMBA_CACHE_DIR": _numba_cache()}
    errors = tempfile.TemporaryFile(mode="w+")
    try:
        process = subprocess.Popen([sys.executable, "-c", worker.BOOT, sim_dir], stdin=subprocess.PIPE,
                                   stdout=subprocess.PIPE, stderr=errors, text=True, env=env,
                                   creationflags=getattr(subprocess, "CREATE_NO_WINDOW", 0))  # Windows: no console
    except OSError as exc:
        errors.close()
        raise RecipeError(f"Cannot start the simulation ({sys.executable}): {exc}") from None
    process.stdin.write(json.dumps(job))
    process.stdin.close()
    return process, errors


# Live mode (addon/impl/compute_live.py) puts its function here: a bake's job made to replay the settings a live
# run changed as it went, so Bake freezes what Live showed.
REPLAY = [lambda ob, job, params: job]


def _baker(recipe):
    """The bake hook: every check when called (no system, no saved file for a bake next to it, a bake over the
    limit: ``budget``), then the steps: the worker simulates and writes each frame into the staging folder, one
    progress step per frame; after the last, the frames go in as the bake. Closing it early (Esc, SIGTERM) stops
    the worker, removes the staging and keeps the previous bake."""

    def bake(scene, params):
        ob, mod = _require_system(scene, recipe)
        layout = compat.bake_layout(_bake_node(mod))
        budget.check(_estimate(recipe, params, layout), *preferences.bake_limit(), first=params["frame_start"])
        _staging_parent(params)
        frames = range(params["frame_start"], params["frame_end"] + 1)
        job = REPLAY[0](ob, {**_job(recipe, scene, ob, params, frames), "layout": layout}, params)
        return _steps(ob, mod, params, frames, job)

    return bake


def _steps(ob, mod, params, frames, job):
    """The bake's steps (``_baker``), its job checked."""
    staged = job["staging"] = _staging(params)
    committed, process, errors = False, None, None
    try:
        process, errors = _worker(job)
        for line in process.stdout:
            kind, _, rest = line.rstrip("\n").partition(" ")
            if kind == "FRAME":
                done, total, text = rest.split(" ", 2)
                yield int(done), int(total), f"frame {frames[int(done) - 1]}: {text}"
            elif kind == "ERROR":
                raise RecipeError(f"The simulation failed: {rest}")
        if process.wait() != 0:
            errors.seek(0)
            last = (errors.read().strip().splitlines() or ["no message"])[-1]
            raise RecipeError(f"The simulation stopped (exit {process.returncode}): {last}")
        problem = bakefile.incomplete(staged, frames)  # a full disk the worker did not see
        if problem:
            raise RecipeError(f"The bake was not written whole ({problem}): the previous bake is kept")
        with stop.critical():  # a SIGTERM now stops the run once the bake is in place, not half way
            _commit(ob, mod, staged, params)
            committed = True
    finally:
        if process is not None and process.poll() is None:
            process.kill()
            process.wait()
        if process is not None:
            process.stdout.close()
        if errors is not None:
            errors.close()
        if not committed:
            shutil.rmtree(staged, ignore_errors=True)
        if bpy.data.filepath and params["storage"] == "PACKED" and not staging.scratch_folder():
            staging.drop_empty(os.path.dirname(staged))


def _clear(recipe):
    def clear(scene):
        ob, mod = _require_system(scene, recipe)
        bake = mod.bakes[0]
        with bpy.context.temp_override(object=ob, active_object=ob):
            bpy.ops.object.geometry_node_bake_delete_single(session_uid=ob.session_uid, modifier_name=mod.name,
                                                            bake_id=bake.bake_id)
        _fresh_modifier(ob, mod)
        ob.pop(BAKED_KEY, None)
        return f"Cleared the bake of {ob.name}"

    return clear


def _status(recipe):
    def status(scene):
        ob = system(scene, recipe.id)
        if ob is None:
            return f"No system yet: Apply to Scene creates {recipe.title}"
        baked = ob.get(BAKED_KEY, "").split()
        if len(baked) != 3:
            line = f"{ob.name}: not baked"
        else:
            where = dict((k, v) for k, v, _d in STORAGE)[baked[2]].lower()
            line = f"{ob.name}: frames {baked[0]}-{baked[1]} baked, {where}"
        try:
            params = _applied(recipe)(scene)
            layout = compat.bake_layout(_bake_node(_require_system(scene, recipe)[1]))
        except (ValueError, KeyError, RecipeError, StopIteration):
            return line
        return line if params is None else f"{applied_line(recipe, params, layout)}\n{line}"

    return status


def _bake_states(recipe):
    """The ``bake_states`` hook: what a farm needs of the system's bake, by the rule of ``farm.frame_range_state``
    (the sidebar's values where the system keeps no record of what it was applied with)."""

    def bake_states(scene):
        try:
            ob, mod = _require_system(scene, recipe)
        except RecipeError:  # nothing baked: no system
            return []
        folder = mod.bakes[0].directory
        settings = getattr(getattr(scene, "urp", None), recipe.id, None)
        return [farm.frame_range_state(
            recipe.id, ob.name, ob.get(BAKED_KEY, ""), folder, bpy.path.abspath(folder) if bpy.data.filepath else "",
            applied=lambda: _applied_range(recipe, scene),
            settings=None if settings is None else (settings.frame_start, settings.frame_end, settings.storage))]

    return bake_states


def _applied_range(recipe, scene):
    """(frame_start, frame_end, storage) the system was last applied with, or None where it keeps no record."""
    try:
        applied = _applied(recipe)(scene)
    except (ValueError, KeyError):
        return None
    return None if applied is None else (applied["frame_start"], applied["frame_end"], applied["storage"])


# ------------------------------------------------------------------------------------------------ demos


def _demo_storage(params):
    """A demo built in a saved file keeps its bake next to it (Storage left at its default: Next to .blend), so
    the .blend stays small; an unsaved one packs it."""
    if params["storage"] == STORAGE[0][0] and bpy.data.filepath:
        return {**params, "storage": "DISK"}
    return params


def _demo_particle_values(params):
    """The values the particles demo builds with: its own count and last frame where they are left at their
    defaults (a million particles would be a bake of minutes for a picture)."""
    for key, value in (("count", DEMO_PARTICLES), ("frame_end", DEMO_FRAME["particles"])):
        if params[key] == PARTICLES.param(key).default:  # left at their defaults: the demo's own
            params = {**params, key: value}
    return params


def _demo_particles(scene, params):
    """The e-book's view: particles swirling about a target moving in a circle over the XY plane (Unity's
    mouse), seen from above on black, the circle in the middle of the frame."""
    params = _demo_storage(_demo_particle_values(params))
    target = _particle_target(scene)
    radius, turn = DEMO_ORBIT
    for frame in range(params["frame_start"], params["frame_end"] + 4, 2):
        a = 2 * math.pi * frame / turn
        target.location = (radius * math.cos(a), radius * math.sin(a), 0.0)
        target.keyframe_insert("location", frame=frame)
    stage.demo_setting(scene, sun_energy=0.0, sun_rotation=(0, 0, 0), camera_location=(0.0, 0.0, 20.0),
                       camera_rotation=(0, 0, 0), lens=22, world_name="URP Black", world_color=(0.0, 0.0, 0.0),
                       samples=(4, 4), view_transform="Standard")
    applying.apply_recipe(PARTICLES, scene, [], params)
    applying.run_bake(PARTICLES, scene, params, report=_progress)
    scene.frame_current = params["frame_end"]


def _demo_flock(recipe):
    def demo(scene, params):
        stage.demo_setting(scene, sun_energy=4.0, sun_rotation=(40, 0, 30), camera_location=(0.0, -22.0, 13.0),
                           camera_rotation=(60, 0, 0), lens=30, world_name="URP Sky",
                           world_color=(0.6, 0.75, 1.0), samples=(8, 8), view_transform="AgX")
        params = _demo_storage(params)
        applying.apply_recipe(recipe, scene, [], params)
        applying.run_bake(recipe, scene, params, report=_progress)
        scene.frame_current = min(DEMO_FRAME["flocking"], params["frame_end"])

    return demo


def _progress(line):
    print("       " + line, flush=True)


# ------------------------------------------------------------------------------------------------ hooks


def _hooks(recipe, apply, build_demo, demo_values=None) -> Hooks:
    """What every simulation has besides its apply and demo: bake, clear, the sidebar's status line, what a farm
    needs of the bake and its estimate from the parameters (the frame range's rule is the declaration's
    ``validate``)."""
    return Hooks(apply, build_demo, bake=_baker(recipe), clear=_clear(recipe), status=_status(recipe),
                 bake_states=_bake_states(recipe), applied=_applied(recipe), demo_values=demo_values,
                 estimate=lambda params: _estimate(recipe, params))


HOOKS = {
    PARTICLES.id: _hooks(PARTICLES, _apply_particles, _demo_particles, _demo_particle_values),
    FLOCKING.id: _hooks(FLOCKING, _apply_flock(FLOCKING), _demo_flock(FLOCKING)),
    SKINNED.id: _hooks(SKINNED, _apply_flock(SKINNED), _demo_flock(SKINNED)),
}
