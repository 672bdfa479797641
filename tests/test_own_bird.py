"""Skinned Flocking with your own bird (docs/simulations.md, "Your own bird"): a mesh animated by shape keys, or by
an armature under a modifier stack, is sampled into the power of two nearest to its clip's frames of poses, each
the evaluated mesh at its sample time; the flock bakes and draws every bird in a pose of its own; a bird with no
animation, a non-mesh, a bird too big for the pose budget and one whose vertex count changes are refused with
nothing changed; the user's bird, its animation and the scene's frame are left as they were."""

import importlib
import math

import bpy
import numpy as np
import pytest

import fingerprint


@pytest.fixture
def bird_sim(urp):
    return importlib.import_module(f"{urp.__name__}.addon.sim.bird")


def _wing_mesh(name):
    """A small bird facing +Y: a body edge and a wing of two quads out along +X (6 vertices)."""
    me = bpy.data.meshes.new(name)
    verts = [(0, -0.2, 0), (0, 0.2, 0), (0.3, -0.2, 0), (0.3, 0.2, 0), (0.6, -0.2, 0), (0.6, 0.2, 0)]
    me.from_pydata(verts, [], [(0, 2, 3, 1), (2, 4, 5, 3)])
    return me


def shape_key_bird(scene):
    """The wing raised by a shape key keyed 0 -> 1 -> 0 over frames 1-25 (24 frames: 32 poses)."""
    ob = bpy.data.objects.new("Shape Bird", _wing_mesh("Shape Bird"))
    scene.collection.objects.link(ob)
    ob.shape_key_add(name="Basis")
    up = ob.shape_key_add(name="Up")
    for i, z in ((2, 0.2), (3, 0.2), (4, 0.5), (5, 0.5)):
        up.data[i].co.z = z
    for frame, value in ((1, 0.0), (13, 1.0), (25, 0.0)):
        up.value = value
        up.keyframe_insert("value", frame=frame)
    return ob, 32


def armature_bird(scene):
    """The wing bent by a bone whose action turns it 0 -> 0.8 -> 0 rad over frames 1-17 (16 poses), under a
    Subdivision Surface modifier: the poses are the whole stack's."""
    arm = bpy.data.objects.new("Rig", bpy.data.armatures.new("Rig"))
    scene.collection.objects.link(arm)
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="EDIT")
    bone = arm.data.edit_bones.new("Wing")
    bone.head, bone.tail = (0.3, 0.0, 0.0), (0.3, 0.4, 0.0)  # along the wing's hinge at x = 0.3
    bpy.ops.object.mode_set(mode="OBJECT")
    ob = bpy.data.objects.new("Rig Bird", _wing_mesh("Rig Bird"))
    scene.collection.objects.link(ob)
    group = ob.vertex_groups.new(name="Wing")
    group.add([4, 5], 1.0, "REPLACE")
    ob.modifiers.new("Armature", "ARMATURE").object = arm
    ob.modifiers.new("Subdivision", "SUBSURF").levels = 1
    pose = arm.pose.bones["Wing"]
    pose.rotation_mode = "XYZ"
    for frame, angle in ((1, 0.0), (9, 0.8), (17, 0.0)):
        pose.rotation_euler = (0.0, angle, 0.0)
        pose.keyframe_insert("rotation_euler", frame=frame)
    return ob, 16


def _evaluated(scene, ob, time):
    whole = math.floor(time)
    scene.frame_set(int(whole), subframe=time - whole)
    evaluated = ob.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    co = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    evaluated.to_mesh_clear()
    return co.reshape(-1, 3)


def _drawn(urp, ob, name):
    """The object the system's modifier draws as its input ``name`` (Bird, Poses)."""
    compat = importlib.import_module(f"{urp.__name__}.compat")
    builder = importlib.import_module(f"{urp.__name__}.node_groups.builder")
    mod = next(m for m in ob.modifiers if m.type == "NODES")
    return compat.modifier_input(mod, builder.socket_identifiers(mod.node_group)[name])


def _users_state(names):
    """The fingerprint's entries of the user's own datablocks (``names``) and of the scene's frame."""
    taken = fingerprint.take()
    return {k: v for k, v in taken.items()
            if any(k.startswith(f"{kind}[{name!r}]") for kind, name in names)
            or (k.startswith("scenes[") and ("frame_current" in k or "frame_subframe" in k))}


def _attribute(mesh, name, width):
    attr = mesh.attributes[name]
    data = np.empty(len(mesh.vertices) * width, np.float32)
    attr.data.foreach_get({1: "value", 3: "vector", 4: "value"}[width], data)
    return data.reshape(-1, width) if width > 1 else data


@pytest.mark.parametrize("make", [shape_key_bird, armature_bird], ids=["shape keys", "armature"])
def test_own_bird_is_sampled_into_poses_and_the_flock_draws_them(fresh, urp, applying, registry, bird_sim, make,
                                                                   tmp_path):
    scene = fresh
    scene.render.fps, scene.render.fps_base = 30, 1.0  # the clip's frames count, not the fps
    source, expected = make(scene)
    scene.frame_set(5)
    users = [("objects", o.name) for o in bpy.data.objects] + [("meshes", m.name) for m in bpy.data.meshes] + \
        [("actions", a.name) for a in bpy.data.actions] + [("armatures", a.name) for a in bpy.data.armatures] + \
        [("shape_keys", k.name) for k in bpy.data.shape_keys]
    before = _users_state(users)
    recipe = registry.get("flocking_skinned")
    params = recipe.resolve({"bird": source.name, "count": 12, "frame_end": 6, "frame_interpolation": False})
    message = applying.apply_recipe(recipe, scene, [], params)
    assert f"sampled into {expected} poses" in message, message
    assert scene.frame_current == 5 and scene.frame_subframe == 0.0
    assert fingerprint.diff(before, _users_state(users)) == ""  # the bird, its animation and the frame as they were
    system = next(o for o in scene.objects if o.get("urp_recipe") == "flocking_skinned" and o.type == "MESH")
    bird, poses = _drawn(urp, system, "Bird"), _drawn(urp, system, "Poses")
    assert bird is not source and bird.users_scene == () and poses.users_scene == ()
    start, end = (1.0, 25.0) if expected == 32 else (1.0, 17.0)
    times = bird_sim.clip_samples(start, end)
    assert len(times) == expected and times[1] - times[0] == (end - start) / expected  # subframes: 0.75 and 1
    v = len(bird.data.vertices)
    co = np.empty(len(poses.data.vertices) * 3, np.float32)
    poses.data.vertices.foreach_get("co", co)
    table = co.reshape(expected, v, 3)
    for k, time in enumerate(times):
        assert np.abs(table[k] - _evaluated(scene, source, time)).max() < 1e-5, (k, time)
    assert np.abs(table - table[0]).max() > 0.1  # the wing moves
    # The flock bakes and draws each bird in the pose of its own frame (Frame Interpolation off).
    scene.frame_set(5)
    applying.run_bake(recipe, scene, params, report=lambda line: None)
    scene.frame_set(6)
    geometry = system.evaluated_get(bpy.context.evaluated_depsgraph_get()).evaluated_geometry()
    mesh = geometry.mesh
    drawn = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", drawn)
    birds = drawn.reshape(12, v, 3)
    frames = _attribute(mesh, "frame", 1).reshape(12, v)[:, 0]
    assert ((frames >= 0) & (frames < expected)).all()  # the bake wraps each boid's frame at this clip's poses
    origin = _attribute(mesh, "urp_boid_position", 3).reshape(12, v, 3)[:, 0]
    turn = _attribute(mesh, "urp_boid_rotation", 4).reshape(12, v, 4)[:, 0]
    from mathutils import Quaternion

    used = set()
    for verts, frame, at, q in zip(birds, frames, origin, turn):
        back = np.array(Quaternion(q).inverted().to_matrix(), np.float32)
        local = (verts - at) @ back.T
        assert np.abs(local - table[int(frame)]).max() < 1e-4
        used.add(int(frame))
    assert len(used) > 3  # birds in different poses
    # Export VAT writes the sampled poses as the add-on's bird's.
    vat = importlib.import_module(f"{urp.__name__}.addon.impl.vat")
    vat.export(system, str(tmp_path), "exr")
    (sidecar,) = tmp_path.glob("*_vat.json")
    content = vat.load_sidecar(str(sidecar))
    assert (content["poses"], content["bird_vertices"]) == (expected, v)
    # Applying again samples again, and keeps no mesh of before.
    meshes = len(bpy.data.meshes)
    applying.apply_recipe(recipe, scene, [], params)
    assert len(bpy.data.meshes) == meshes


def test_the_pose_count_is_the_power_of_two_nearest_to_the_clips_frames(bird_sim):
    assert [len(bird_sim.clip_samples(1, 1 + n)) for n in (24, 16, 20, 47.9, 48, 90, 2, 1)] == \
        [32, 16, 16, 32, 64, 64, 2, 1]
    assert bird_sim.clip_samples(1, 1.5) == [] and bird_sim.clip_samples(0, 0) == []
    assert bird_sim.clip_samples(10, 34) == [10 + 0.75 * k for k in range(32)]  # the clip's end is not sampled


def _static(scene):
    ob = bpy.data.objects.new("Still", _wing_mesh("Still"))
    scene.collection.objects.link(ob)
    return ob.name


def _camera(scene):
    ob = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
    scene.collection.objects.link(ob)
    return ob.name


def _too_big(scene):
    """50,001 vertices and an object action over frames 1-129 (128 poses): past 50,000 x 128."""
    me = bpy.data.meshes.new("Big")
    me.vertices.add(50_001)
    ob = bpy.data.objects.new("Big", me)
    scene.collection.objects.link(ob)
    for frame in (1, 129):
        ob.location.x = frame
        ob.keyframe_insert("location", index=0, frame=frame)
    ob.location.x = 0.0
    return ob.name


def _welding(scene):
    """A row of vertices 0.1 apart and a Weld modifier whose distance is keyed 0 -> 0.5: fewer vertices later."""
    me = bpy.data.meshes.new("Weld")
    me.from_pydata([(0.1 * i, 0, 0) for i in range(8)], [(i, i + 1) for i in range(7)], [])
    ob = bpy.data.objects.new("Weld", me)
    scene.collection.objects.link(ob)
    weld = ob.modifiers.new("Weld", "WELD")
    weld.merge_threshold = 0.0
    for frame, distance in ((1, 0.0), (9, 0.5)):
        weld.merge_threshold = distance
        ob.keyframe_insert('modifiers["Weld"].merge_threshold', frame=frame)
    scene.frame_set(3)
    return ob.name


@pytest.mark.parametrize("make, message", [
    (_static, r"Bird: 'Still' has no animation to sample"),
    (_camera, r"Bird: 'Cam' is a camera, not a mesh"),
    (_too_big, r"Bird: 'Big': its poses would take 76\.8 MB \(50,001 vertices x 128 poses x 12 bytes\), over "
               r"the 76\.8 MB"),
    (_welding, r"Bird: 'Weld' changes its vertex count over its animation \(8 at frame 3, \d at frame"),
], ids=["no animation", "not a mesh", "too big", "changing vertex count"])
def test_a_bird_that_cannot_be_sampled_is_refused_and_nothing_changes(fresh, applying, registry, make, message):
    name = make(fresh)
    fresh.frame_set(3)
    recipe = registry.get("flocking_skinned")
    before = fingerprint.take()
    with pytest.raises((registry.RecipeError, ValueError), match=message):
        applying.apply_recipe(recipe, fresh, [], recipe.resolve({"bird": name, "count": 10, "frame_end": 3}))
    assert fingerprint.diff(before, fingerprint.take()) == ""
    assert fresh.frame_current == 3


def test_an_animation_that_moves_no_vertex_is_refused(fresh, applying, registry):
    """An action that moves nothing (a key of the object's location only) is no animation of the bird's."""
    ob = bpy.data.objects.new("Moved", _wing_mesh("Moved"))
    fresh.collection.objects.link(ob)
    for frame in (1, 9):
        ob.location.y = frame
        ob.keyframe_insert("location", index=1, frame=frame)
    fresh.frame_set(2)
    before = fingerprint.take()
    recipe = registry.get("flocking_skinned")
    with pytest.raises(registry.RecipeError, match=r"'Moved' has no animation to sample: its action '[^']+' "
                                                   r"\(frames 1-9\) moves none of its vertices"):
        applying.apply_recipe(recipe, fresh, [], recipe.resolve({"bird": "Moved", "count": 10, "frame_end": 3}))
    assert fingerprint.diff(before, fingerprint.take()) == ""
