"""Grass instancing measured on the evaluated geometry: counts, instances kept as instances, wind that bends each
blade by height (the Grass Wave's lerp by V: bases fixed, tips the most), camera culling against Blender's own
camera projection, terrain and the density mask; the Texture parameter in a tiny Cycles render, and its hostile
files refused with nothing changed."""

import math
import struct
import zlib

import bpy
import numpy as np
import OpenImageIO as oiio
import pytest
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Vector

import fingerprint
import helpers


@pytest.fixture
def field(fresh, applying, registry):
    scene = fresh
    ground = helpers.mesh_object(scene, "Ground", "plane", size=40)
    recipe = registry.get("grass_instancing")

    def apply(ob=ground, **values):
        applying.apply_recipe(recipe, scene, [ob], recipe.resolve(values))
        return ob

    return scene, ground, apply


def instances(ob):
    """(translations (N, 3), matrices (N, 4, 4)) of the evaluated instances, in the object's space."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    geo = ob.evaluated_get(depsgraph).evaluated_geometry()
    cloud = geo.instances_pointcloud()
    if cloud is None or not len(cloud.points):  # 4.5 gives an empty cloud without attributes
        return np.zeros((0, 3)), np.zeros((0, 4, 4)), geo
    data = cloud.attributes["instance_transform"].data
    flat = np.empty(len(data) * 16, dtype=np.float32)
    data.foreach_get("value", flat)
    matrices = flat.reshape(-1, 4, 4).transpose(0, 2, 1)  # stored column by column
    return matrices[:, :3, 3].copy(), matrices, geo


def test_one_blade_per_cell_following_density_and_field_size(field):
    scene, ground, apply = field
    apply(density=50)
    base, _, geo = instances(ground)
    assert len(base) == 50 * 50
    assert len(geo.instance_references()) == 1  # every blade is the one mesh: instances, never realised
    assert np.abs(base[:, :2]).max() <= 20.0
    cell = np.floor((base[:, :2] + 20.0) / 0.8).astype(int)  # 40 m / 50 = 0.8 m cells, each holding one blade
    assert len({tuple(c) for c in cell}) == 2500
    apply(density=60, field_size=20.0)
    base, _, _ = instances(ground)
    assert len(base) == 3600 and np.abs(base[:, :2]).max() <= 10.0 and np.abs(base[:, :2]).max() > 9.5


def test_wind_moves_tips_not_bases_and_a_frame_renders_the_same_twice(field):
    scene, ground, apply = field
    apply(density=40)
    tip = np.array([0.0, 0.0, 0.45, 1.0])  # the add-on's blade is 45 cm tall

    def at(frame):
        scene.frame_set(frame)
        base, matrices, _ = instances(ground)
        return base, matrices @ tip

    base1, tips1 = at(1)
    base2, tips2 = at(25)
    again, tips_again = at(1)
    assert np.abs(base1 - base2).max() < 1e-6  # the base stays put
    moved = np.linalg.norm(tips1[:, :3] - tips2[:, :3], axis=1)
    assert np.median(moved) > 0.005 and moved.max() < 2 * 0.15 + 1e-3  # within twice Wind Strength
    assert np.array_equal(tips1, tips_again)


def test_camera_culling_keeps_exactly_the_blades_in_view(field):
    scene, ground, apply = field
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location = (3.0, -12.0, 2.0)
    cam.rotation_euler = (math.radians(80), 0, math.radians(20))
    scene.collection.objects.link(cam)
    scene.camera = cam
    scene.render.resolution_x, scene.render.resolution_y = 320, 180
    apply(density=120)
    base, _, _ = instances(ground)
    # Blender's own projection of each base into the camera's view (x, y in 0..1 and in front).
    views = [world_to_camera_view(scene, cam, ground.matrix_world @ Vector(p)) for p in base]
    inside = {tuple(np.round(p, 5)) for p, v in zip(base, views) if 0.0 <= v.x <= 1.0 and 0.0 <= v.y <= 1.0 and v.z > 0}
    apply(density=120, cull_outside_camera=True)
    kept, _, _ = instances(ground)
    kept = {tuple(np.round(p, 5)) for p in kept}
    assert 1000 < len(kept) < len(base)
    assert kept == inside


def test_blades_follow_a_terrain_and_its_density_mask(field, fresh):
    scene, _, apply = field
    slope = helpers.mesh_object(scene, "Slope", "plane", size=10)
    group = slope.vertex_groups.new(name="Lawn")
    for v in slope.data.vertices:
        v.co.z = v.co.x / 2  # a slope: z = x / 2
        if v.co.x > 0:
            group.add([v.index], 1.0, "REPLACE")  # weight 1 on the +x side, 0 on the -x side, linear between
    slope.data.update()
    apply(slope, density=40, field_size=10.0)
    base, _, _ = instances(slope)
    assert len(base) == 1600
    assert np.abs(base[:, 2] - base[:, 0] / 2).max() < 1e-4  # on the surface
    apply(slope, density=40, field_size=10.0, density_mask="Lawn")
    masked, _, _ = instances(slope)
    weight = (masked[:, 0] + 5) / 10  # the chance each blade had
    assert 0.4 * 1600 < len(masked) < 0.6 * 1600
    assert (weight > 0.5).sum() > 2.5 * (weight < 0.5).sum()  # more blades where the weight is higher


def test_bad_picks_are_refused_before_any_change(field, registry):
    scene, ground, apply = field
    with pytest.raises(registry.RecipeError, match="needs a camera"):
        apply(cull_outside_camera=True)
    with pytest.raises(registry.RecipeError, match="no vertex group or attribute 'Meadow'"):
        apply(density_mask="Meadow")
    assert not ground.modifiers


def blade_vertices(ob, blade):
    """Every evaluated blade's vertices in the object's space, (N, V, 3), as the render gets them: each instance's
    transform applied to the blade mesh; and each vertex's V (its UV's second coordinate), (V,)."""
    _, matrices, _ = instances(ob)
    mesh = blade.data
    co = np.array([v.co for v in mesh.vertices])
    v = np.zeros(len(co))
    for loop in mesh.loops:
        v[loop.vertex_index] = mesh.uv_layers.active.data[loop.index].uv[1]
    points = np.einsum("nij,vj->nvi", matrices[:, :3, :3], co) + matrices[:, None, :3, 3]
    return points, v


def noise_fac(scene, points, scale, w):
    """Blender's 4D Noise Texture (Detail 0) Fac at ``points``, from a geometry-nodes probe of the test's own."""
    group = bpy.data.node_groups.new("Noise Probe", "GeometryNodeTree")
    group.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    group.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    nodes, links = group.nodes, group.links
    noise = nodes.new("ShaderNodeTexNoise")
    noise.noise_dimensions = "4D"
    noise.inputs["Detail"].default_value = 0.0
    noise.inputs["Scale"].default_value = scale
    noise.inputs["W"].default_value = w
    store = nodes.new("GeometryNodeStoreNamedAttribute")
    store.data_type = "FLOAT"
    store.inputs["Name"].default_value = "fac"
    links.new(nodes.new("NodeGroupInput").outputs[0], store.inputs["Geometry"])
    links.new(noise.outputs["Fac"], store.inputs["Value"])
    links.new(store.outputs["Geometry"], nodes.new("NodeGroupOutput").inputs[0])
    mesh = bpy.data.meshes.new("Probe")
    mesh.from_pydata([tuple(p) for p in points], [], [])
    probe = bpy.data.objects.new("Probe", mesh)
    scene.collection.objects.link(probe)
    probe.modifiers.new("Probe", "NODES").node_group = group
    evaluated = probe.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    fac = np.empty(len(points), dtype=np.float32)
    evaluated.attributes["fac"].data.foreach_get("value", fac)
    bpy.data.objects.remove(probe)
    return fac


def test_wind_bends_each_vertex_by_its_v_base_fixed_tip_by_the_grass_wave_offset(field, registry):
    scene, ground, apply = field
    blade = registry.get("grass_instancing").implementation.blade_object()
    scene.render.fps, scene.render.fps_base = 24, 1.0
    scene.frame_set(30)  # 1.25 s
    strength, speed, shift = 0.2, 0.6, 1.7
    values = {"density": 20, "field_size": 10.0, "wind_speed": speed, "wind_shift_strength": shift}
    apply(**values, wind_strength=0.0)
    calm, v = blade_vertices(ground, blade)
    bases = instances(ground)[0]  # each blade's origin: where the wind's noise is read
    apply(**values, wind_strength=strength)
    windy, _ = blade_vertices(ground, blade)
    assert sorted(np.round(v, 4)) == [0.0, 0.0, 0.55, 1.0]  # the add-on's blade: two base vertices, a middle, a tip
    moved = windy - calm
    base, tip = v == 0.0, v == 1.0
    assert np.abs(moved[:, base]).max() < 1e-6  # the base stays put
    assert np.abs(moved[..., 1:]).max() < 1e-6  # along X only (the Grass Wave perturbs X)
    # The tip moves by the Grass Wave's offset, Wind Strength x (2 noise(base x Wind Shift Strength, time x
    # Wind Speed) - 1), the noise read at each blade's base by a probe of Blender's own Noise Texture.
    expected = strength * (2.0 * noise_fac(scene, bases, shift, 1.25 * speed) - 1.0)
    assert np.abs(expected).max() > 0.5 * strength  # a wind worth measuring
    assert np.abs(moved[:, tip, 0][:, 0] - expected).max() < 1e-4
    # Every vertex by the fraction V of it (the lerp by V): the middle vertex by 0.55 of the tip's.
    assert np.abs(moved[..., 0] - v[None, :] * expected[:, None]).max() < 1e-4
    # No wind, no offset: the calm blades are the blade turned and scaled upright, whatever the time.
    scene.frame_set(90)
    apply(**values, wind_strength=0.0)
    later, _ = blade_vertices(ground, blade)
    assert np.abs(later - calm).max() < 1e-6
    _, matrices, _ = instances(ground)
    assert np.abs(matrices[:, :2, 2]).max() < 1e-6  # the blade's up axis stays vertical


def _png(path, width, height, rows):
    """A PNG of ``rows`` (top first, each a bytes row of RGB) written by hand, so a 0 x 0 one can be made too."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    raw = b"".join(b"\x00" + row for row in rows)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
                     + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
    return path


def _two_colour(path, bottom, top, width=4, height=16):
    """A texture whose lower half is ``bottom`` and upper half ``top`` (8-bit sRGB), as a file stores it."""
    rows = [bytes(top) * width] * (height // 2) + [bytes(bottom) * width] * (height - height // 2)
    return _png(path, width, height, rows)


def _exr(path, value):
    pixels = np.full((4, 4, 3), 0.5, dtype=np.float32)
    pixels[1, 2] = value
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(4, 4, 3, oiio.FLOAT))
    out.write_image(pixels)
    out.close()
    return path


def test_texture_colours_the_blades_by_their_v_in_cycles(field, tmp_path):
    scene, ground, apply = field
    world = helpers.compat.new_world("White")
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    scene.world = world
    # Side on, orthographic: the 45 cm blades fill the frame from z = -0.05 to 0.5.
    helpers.ortho_camera(scene, (0.0, -5.0, 0.225), (math.radians(90), 0, 0), 0.55)
    helpers.setup(scene, 48, 48)
    texture = _two_colour(tmp_path / "red_under_blue.png", bottom=(230, 20, 20), top=(20, 20, 230))
    values = {"density": 6, "field_size": 0.8, "wind_strength": 0.0, "height_variation": 0.0}
    z = 0.5 - (np.arange(48) + 0.5) / 48 * 0.55  # each pixel row's height, rows top first

    def colours(**extra):
        apply(**values, **extra)
        rgba = helpers.render(scene, "cycles", samples=4, name="grass_texture")
        out = []
        for low, high in ((0.03, 0.16), (0.27, 0.38)):  # V 0.07-0.36 (the red half), V 0.6-0.84 (the blue half)
            band = rgba[(z > low) & (z < high)]
            weight = band[..., 3:]
            assert weight.sum() > 3.0, "too few blade pixels in the band"
            out.append((band[..., :3] * weight).sum(axis=(0, 1)) / weight.sum())
        return out

    near_base, near_tip = colours(texture=str(texture))
    assert near_base[0] > 3 * near_base[2] and near_base[0] > 3 * near_base[1]  # red near the base
    assert near_tip[2] > 3 * near_tip[0] and near_tip[2] > 3 * near_tip[1]  # blue near the tip
    base_green, tip_green = colours(texture="")  # empty: the add-on's greens again
    assert base_green[1] > 2 * base_green[0] and tip_green[1] > 2 * tip_green[2]


def _write(path, data):
    path.write_bytes(data)
    return path


HOSTILE_TEXTURES = {
    "missing": (lambda d: d / "no_such.png", "no file at"),
    "folder": (lambda d: d, "must be a"),
    "folder named like an image": (lambda d: (d / "x.png").mkdir() or d / "x.png", "no file at"),
    "wrong extension": (lambda d: _write(d / "blade.txt", b"grass"), "must be a"),
    "junk bytes": (lambda d: _write(d / "junk.png", bytes(range(256)) * 8), "not an image Blender can read"),
    "0 x 0": (lambda d: _png(d / "empty.png", 0, 0, []), "not an image Blender can read|0 x 0"),
    "1 x 16": (lambda d: _png(d / "column.png", 1, 16, [b"\x10\x80\x10"] * 16), "1 x 16 pixels"),
    "16 x 1": (lambda d: _png(d / "row.png", 16, 1, [b"\x10\x80\x10" * 16]), "16 x 1 pixels"),
    "NaN pixel": (lambda d: _exr(d / "nan.exr", math.nan), r"1 pixel\(s\) hold.*first at \(2, 2\)"),
    "inf pixel": (lambda d: _exr(d / "inf.exr", (math.inf, 0.5, 0.5)), r"1 pixel\(s\) hold.*first at \(2, 2\)"),
}


@pytest.mark.parametrize("case", HOSTILE_TEXTURES)
def test_a_hostile_texture_is_refused_and_changes_nothing(field, registry, tmp_path, case):
    scene, ground, apply = field
    make, message = HOSTILE_TEXTURES[case]
    folder = tmp_path / "files"
    folder.mkdir()
    path = make(folder)
    apply(density=10)  # a field already there, which the refusal must leave as it is
    fingerprint.take()  # on 4.5 a new mesh's UV map reads back otherwise (as "<seen>") the second time only
    before = fingerprint.take()
    images = len(bpy.data.images)
    with pytest.raises((registry.RecipeError, ValueError), match=message):
        apply(density=20, texture=str(path))
    assert len(bpy.data.images) == images
    assert not fingerprint.diff(before, fingerprint.take())
    assert len(instances(ground)[0]) == 100
