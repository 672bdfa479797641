"""The raymarched cloud's three stages measured in renders of a unit cube seen straight on, in both engines:
a round silhouette (stage 1), a shape that is not round and moves with Offset (stage 2), a sun side brighter
than the far side (stage 3)."""

import math

import numpy as np
import pytest

import helpers

SIZE = 64  # pixels across the view
VIEW = 1.2  # metres across the view: the unit cube fills 53 pixels


@pytest.fixture
def cube(fresh, applying, registry):
    scene = fresh
    helpers.black_world(scene)
    box = helpers.mesh_object(scene, "Domain", "cube", size=1.0)
    # Perspective, from far with a long lens (EEVEE 5.0 lights no volume seen through an orthographic camera).
    camera = helpers.ortho_camera(scene, (0, -5, 0), (math.radians(90), 0, 0), VIEW)
    camera.data.type, camera.data.lens = "PERSP", camera.data.sensor_width / VIEW * 5.0  # VIEW wide at the cube
    helpers.setup(scene, SIZE, SIZE)
    scene.eevee.volumetric_tile_size = "2"  # froxels of 2 pixels: a sharp enough silhouette at 64 pixels
    recipe = registry.get("cloud")

    def shot(engine, name, samples=4, **values):
        applying.apply_recipe(recipe, scene, [box], recipe.resolve(values))
        return helpers.render(scene, engine, samples=samples, name=f"cloud_{name}")

    return scene, shot


def _radius():
    """Each pixel's distance from the view's centre, in metres."""
    c = (np.arange(SIZE) + 0.5) / SIZE * VIEW - VIEW / 2
    return np.hypot(*np.meshgrid(c, c))


def _ring_spread(alpha):
    """Mean over rings 2 pixels wide of the alpha's spread within the ring: 0 for a round shape."""
    r = _radius() / (VIEW / SIZE)
    rings = [alpha[(r >= a) & (r < a + 2)] for a in range(0, 24, 2)]
    return float(np.mean([ring.std() for ring in rings]))


@pytest.mark.parametrize("engine", ["eevee", "cycles"])
def test_stage_1_is_a_round_sphere_inside_the_cube(cube, engine):
    _scene, shot = cube
    alpha = shot(engine, "stage1", stage=1)[..., 3]
    r = _radius()
    inside, outside = r < 0.40, (r > 0.50) & (r < 0.6)  # the sphere's radius is 0.45
    print(f"{engine}: alpha inside {alpha[inside].mean():.3f}, just outside {alpha[outside].mean():.4f}, "
          f"spread within rings {_ring_spread(alpha):.4f}")
    assert alpha[inside].min() > 0.1 and alpha[outside].max() < 0.03  # a disc, and the cube's corners empty
    # Thicker through the middle: the chord through a sphere, 0.1 × Density Scale / Step Size per metre.
    chord = 2 * np.sqrt(np.maximum(0.45 ** 2 - r ** 2, 0))
    expected = 1 - np.exp(-0.55 * chord)
    print(f"{engine}: alpha at the centre {alpha[r < 0.05].mean():.3f}, the chord predicts {expected[r < 0.05].mean():.3f}")
    assert abs(alpha[r < 0.05].mean() - expected[r < 0.05].mean()) < 0.05
    assert _ring_spread(alpha) < 0.03  # round: the same all round each ring


def _centroid_x(alpha):
    x = (np.arange(SIZE) + 0.5) / SIZE * VIEW - VIEW / 2
    return float((alpha.sum(axis=0) * x).sum() / alpha.sum())


@pytest.mark.parametrize("engine", ["eevee", "cycles"])
def test_stage_2_is_shaped_by_the_texture_and_moves_with_offset(cube, engine):
    _scene, shot = cube
    base = shot(engine, "stage2", stage=2)[..., 3]
    moved = shot(engine, "stage2_moved", stage=2, offset=(0.62, 0.5, 0.5))[..., 3]
    print(f"{engine}: spread within rings {_ring_spread(base):.4f}; centroid x {_centroid_x(base):.3f} m, "
          f"offset x + 0.1: {_centroid_x(moved):.3f} m; mean change {np.abs(moved - base).mean():.4f}")
    assert base.max() > 0.5 and _ring_spread(base) > 0.05  # a cloud, not a round sphere
    assert np.abs(moved - base).mean() > 0.02
    # Sampling at p + offset: a larger offset x brings what lay further along +x back to p, so the cloud
    # moves towards -x.
    assert _centroid_x(moved) < _centroid_x(base) - 0.03


@pytest.mark.parametrize("engine", ["eevee", "cycles"])
def test_stage_3_is_brighter_on_the_suns_side(cube, engine):
    scene, shot = cube
    helpers.sun(scene, (0, math.radians(90), 0), strength=4 * math.pi)  # shining along -x: the sun is at +x
    image = shot(engine, "stage3", samples=8, stage=3)
    luma, alpha = image[..., :3].mean(axis=-1), image[..., 3]
    x = (np.arange(SIZE) + 0.5) / SIZE * VIEW - VIEW / 2
    cloud = alpha > 0.5
    sun_side = cloud & (x[None, :] > 0.1)
    far_side = cloud & (x[None, :] < -0.1)
    print(f"{engine}: mean brightness on the sun's side {luma[sun_side].mean():.3f}, far side "
          f"{luma[far_side].mean():.3f}")
    assert sun_side.sum() > 50 and far_side.sum() > 50
    assert luma[sun_side].mean() > 1.2 * luma[far_side].mean()
