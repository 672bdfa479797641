"""The demo stage: meshes, lights, cameras and worlds the recipes' demos are built from."""

from __future__ import annotations

import math

import bmesh
import bpy

from .. import compat

def principled_material(name, color):
    mat = compat.new_material(name)
    bsdf = mat.node_tree.nodes.get("Principled BSDF")
    bsdf.inputs["Base Color"].default_value = (*color, 1.0)
    mat.diffuse_color = (*color, 1.0)
    return mat


def mesh_object(scene, name, mesh, location, material_name, color, collection=None):
    ob = bpy.data.objects.new(name, mesh)
    ob.location = location
    mesh.materials.append(principled_material(material_name, color))
    (collection or scene.collection).objects.link(ob)
    return ob


def box(name, size, uvs=False):
    """A box mesh of ``size`` (x, y, z) centred on its origin; ``uvs``: each face's UVs 0..1."""
    bm = bmesh.new()
    if uvs:
        bm.loops.layers.uv.new("UVMap")  # calc_uvs fills an existing UV layer
    bmesh.ops.create_cube(bm, size=1.0, calc_uvs=uvs)
    bmesh.ops.scale(bm, vec=size, verts=bm.verts)
    mesh = bpy.data.meshes.new(name)
    bm.to_mesh(mesh)
    bm.free()
    return mesh


def uv_sphere(name, radius=1.0, segments=64, rings=32):
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=segments, v_segments=rings, radius=radius, calc_uvs=True)
    mesh = bpy.data.meshes.new(name)
    bm.to_mesh(mesh)
    bm.free()
    mesh.shade_smooth()
    return mesh


def torus(name, major=0.8, minor=0.3, major_segments=64, minor_segments=24):
    verts, faces = [], []
    for i in range(major_segments):
        a = 2 * math.pi * i / major_segments
        for j in range(minor_segments):
            b = 2 * math.pi * j / minor_segments
            r = major + minor * math.cos(b)
            verts.append((r * math.cos(a), r * math.sin(a), minor * math.sin(b)))
    for i in range(major_segments):
        for j in range(minor_segments):
            i2, j2 = (i + 1) % major_segments, (j + 1) % minor_segments
            faces.append((i * minor_segments + j, i2 * minor_segments + j, i2 * minor_segments + j2,
                          i * minor_segments + j2))
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.shade_smooth()
    return mesh


def monkey(name):
    bm = bmesh.new()
    bmesh.ops.create_monkey(bm)
    bmesh.ops.subdivide_edges(bm, edges=bm.edges[:], cuts=1, use_smooth_even=True, smooth=1.0)
    mesh = bpy.data.meshes.new(name)
    bm.to_mesh(mesh)
    bm.free()
    mesh.shade_smooth()
    return mesh


def plane(name, size):
    h = size / 2
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([(-h, -h, 0), (h, -h, 0), (h, h, 0), (-h, h, 0)], [], [(0, 1, 2, 3)])
    return mesh


DEMO_RESOLUTION = (640, 360)  # the gallery's size


def demo_setting(scene, *, sun_energy, sun_rotation, camera_location, camera_rotation, world_name, world_color,
                 lens=None, clip_end=None, sun_angle=None, samples=None, view_transform="AgX"):
    """A demo's sun, camera, world and gallery render settings. Rotations in degrees; ``samples`` (Cycles,
    EEVEE) or None to keep the scene's. Returns the camera."""
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
    sun.data.energy = sun_energy
    if sun_angle is not None:
        sun.data.angle = math.radians(sun_angle)
    sun.rotation_euler = tuple(math.radians(a) for a in sun_rotation)
    scene.collection.objects.link(sun)
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location = camera_location
    cam.rotation_euler = tuple(math.radians(a) for a in camera_rotation)
    if lens is not None:
        cam.data.lens = lens
    if clip_end is not None:
        cam.data.clip_end = clip_end
    scene.collection.objects.link(cam)
    scene.camera = cam
    world = compat.new_world(world_name)
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (*world_color, 1.0)
    scene.world = world
    scene.render.resolution_x, scene.render.resolution_y = DEMO_RESOLUTION
    if samples is not None:
        scene.cycles.samples, scene.eevee.taa_render_samples = samples
    scene.view_settings.view_transform = view_transform
    return cam


def demo_stage(scene):
    """The e-book's toon scene in miniature: sphere, torus and a monkey on a ground plane, one sun, a camera.

    Returns (objects, ground): the three shapes and the ground plane.
    """
    sphere = mesh_object(scene, "Sphere", uv_sphere("Sphere"), (-2.4, 0, 1), "Coral", (0.9, 0.3, 0.2))
    ring = mesh_object(scene, "Torus", torus("Torus"), (0, 0, 0.9), "Teal", (0.1, 0.6, 0.55))
    ring.rotation_euler = (math.radians(70), 0, math.radians(15))
    suzanne = mesh_object(scene, "Suzanne", monkey("Suzanne"), (2.4, 0, 1), "Gold", (0.95, 0.7, 0.15))
    suzanne.rotation_euler = (0, 0, math.radians(-20))
    ground = mesh_object(scene, "Ground", plane("Ground", 14), (0, 0, 0), "Ground", (0.7, 0.7, 0.72))

    sun_data = bpy.data.lights.new("Sun", "SUN")
    sun_data.energy = 3.0
    sun_data.angle = math.radians(2.0)
    sun = bpy.data.objects.new("Sun", sun_data)
    sun.rotation_euler = (math.radians(40), 0, math.radians(-55))
    scene.collection.objects.link(sun)

    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location = (0, -9.0, 3.2)
    cam.rotation_euler = (math.radians(76), 0, 0)
    cam.data.lens = 40
    scene.collection.objects.link(cam)
    scene.camera = cam

    world = compat.new_world("URP Demo World")
    world.color = (0.05, 0.05, 0.06)
    bg = world.node_tree.nodes.get("Background")
    bg.inputs["Color"].default_value = (0.05, 0.05, 0.06, 1.0)
    # The background is seen but lights nothing, as Unity's toon recipes take only the main light.
    path = world.node_tree.nodes.new("ShaderNodeLightPath")
    path.location = (bg.location.x - 220, bg.location.y)
    world.node_tree.links.new(path.outputs["Is Camera Ray"], bg.inputs["Strength"])
    scene.world = world

    scene.render.resolution_x, scene.render.resolution_y = 640, 360
    scene.render.resolution_percentage = 100
    # Toon bands are display values: keep them as they are instead of tone mapping them.
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.cycles.samples = 16  # flat toon bands converge fast; the denoiser does the rest
    scene.eevee.taa_render_samples = 8
    return [sphere, ring, suzanne], ground

