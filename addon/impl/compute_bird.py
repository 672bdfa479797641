"""Your own bird for Skinned Flocking: a mesh object's animation sampled into poses (docs/simulations.md, "Your own
bird").

The e-book's GenerateVertexAnimationBuffer (Compute shaders > Skinned flocking) plays the FlapWings clip with an
Animator and, for each of its numOfFrames sample times, bakes the skinned mesh (BakeMesh) and keeps its vertices.
Here the clip is the bird's animation over its action's frame range (``clip``), the sample times are
``sim/bird.clip_samples``' and each pose is the bird's evaluated mesh at one of them (``sample``: the scene set to
the time, subframes included, and read through the depsgraph in the bird's own space), so an armature, shape keys
and any modifier stack are what the poses show. The scene's frame is put back afterwards; the bird itself is only
read. addon/impl/compute.py draws the result exactly as it draws the add-on's bird and its flap.
"""

from __future__ import annotations

import math

import bpy
import numpy as np

from ..registry import RecipeError
from ..sim import bird as bird_sim
from ..sim import budget

WHAT = "Bird"  # the parameter, as its refusals name it


def clip(ob):
    """(what it is, start, end) of the animation ``ob``'s poses are sampled from: the first of an Armature
    modifier's armature's action, its shape keys' action, its own action and its mesh's action that spans a frame
    or more; None if none does."""
    found = []
    for mod in ob.modifiers:
        if mod.type == "ARMATURE" and mod.object is not None:
            found.append((f"the action of its armature {mod.object.name!r}", mod.object.animation_data))
    keys = getattr(ob.data, "shape_keys", None)
    if keys is not None:
        found.append(("its shape keys' action", keys.animation_data))
    found += [("its action", ob.animation_data), ("its mesh's action", ob.data.animation_data)]
    for what, animation in found:
        action = animation.action if animation is not None else None
        if action is None:
            continue
        start, end = action.frame_range
        if bird_sim.clip_samples(start, end):
            return f"{what} {action.name!r}", float(start), float(end)
    return None


def _depsgraph():
    return bpy.context.evaluated_depsgraph_get()


def sample(scene, view_layer, ob):
    """``ob``'s animation sampled into poses: (a mesh of its geometry at the clip's start, its name a temporary one,
    poses (count, vertices, 3) float32 in its own space, a line saying what was sampled). Refused (RecipeError,
    nothing made, the scene's frame as it was) for no animation, a bird outside ``view_layer``, no vertices, poses
    past ``budget.POSE_LIMIT``, a vertex count that changes over the clip or an animation that moves no vertex."""
    found = clip(ob)
    if found is None:
        raise RecipeError(f"{WHAT}: {ob.name!r} has no animation to sample: give it an Armature modifier whose "
                          f"armature has an action, a shape-key action or an action of its own")
    what, start, end = found
    times = bird_sim.clip_samples(start, end)
    with bpy.context.temp_override(scene=scene, view_layer=view_layer):
        evaluated = ob.evaluated_get(_depsgraph())
        if not evaluated.is_evaluated:
            raise RecipeError(f"{WHAT}: {ob.name!r} is not in the view layer {view_layer.name!r} of the scene "
                              f"{scene.name!r} (or is disabled there): its animation is sampled there")
        vertices = len(evaluated.data.vertices)
        if not vertices:
            raise RecipeError(f"{WHAT}: {ob.name!r} has no vertices")
        try:
            budget.check_poses(vertices, len(times))  # before anything is sampled
        except budget.BakeTooLarge as exc:
            raise RecipeError(f"{WHAT}: {ob.name!r}: {exc}") from None
        here, sub = scene.frame_current, scene.frame_subframe
        poses = np.empty((len(times), vertices, 3), np.float32)
        rest = None
        try:
            for k, time in enumerate(times):
                whole = math.floor(time)
                scene.frame_set(int(whole), subframe=time - whole)
                evaluated = ob.evaluated_get(_depsgraph())
                mesh = evaluated.to_mesh()
                try:
                    if len(mesh.vertices) != vertices:
                        raise RecipeError(f"{WHAT}: {ob.name!r} changes its vertex count over its animation "
                                          f"({vertices:,} at frame {here}, {len(mesh.vertices):,} at frame "
                                          f"{time:g}): each pose needs the same vertices")
                    mesh.vertices.foreach_get("co", poses[k].reshape(-1))
                finally:
                    evaluated.to_mesh_clear()
                if rest is None:
                    rest = bpy.data.meshes.new_from_object(evaluated)  # faces, UVs, materials: what is drawn
            if not np.abs(poses - poses[0]).max() > 0:
                raise RecipeError(f"{WHAT}: {ob.name!r} has no animation to sample: {what} (frames {start:g}-"
                                  f"{end:g}) moves none of its vertices")
        except BaseException:
            if rest is not None:
                bpy.data.meshes.remove(rest)
            raise
        finally:
            scene.frame_set(here, subframe=sub)
    return rest, poses, f"{what}, frames {start:g}-{end:g}"
