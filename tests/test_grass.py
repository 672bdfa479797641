"""Grass instancing measured on the evaluated geometry: counts, instances kept as instances, wind that moves tips
and not bases, camera culling against Blender's own camera projection, terrain and the density mask."""

import math

import bpy
import numpy as np
import pytest
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Vector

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
