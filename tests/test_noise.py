"""The noise gallery's groups measured in renders of a tile (emission, one sample per pixel: the noise value
itself): amplitude scales, frequency shrinks features, octaves add detail, for each kind of noise."""

import numpy as np
import pytest

import helpers

KINDS = ["GRADIENT", "SIMPLE", "VORONOI", "FBM"]


@pytest.fixture
def tile(fresh, applying, registry):
    scene = fresh
    helpers.black_world(scene)
    plane = helpers.mesh_object(scene, "Tile", "plane", size=2.0)
    helpers.ortho_camera(scene, (0, 0, 5), (0, 0, 0), 1.9)
    helpers.setup(scene, 48, 48)
    scene.render.film_transparent = False
    recipe = registry.get("noise_gallery")

    def shot(name, **values):
        applying.apply_recipe(recipe, scene, [plane], recipe.resolve(values))
        scene.cycles.seed = 0
        return helpers.render(scene, "cycles", samples=1, name=name)[..., 0]

    return shot


def _detail(values):
    """Mean curvature over spread: grows with finer features."""
    return np.abs(np.diff(values, 2, axis=1)).mean() / values.std()


@pytest.mark.parametrize("kind", KINDS)
def test_frequency_amplitude_and_octaves(tile, kind):
    # 24 pixels per unit: frequencies up to 8 (octaves 1-3 at 2) stay above the pixel size.
    base = tile(f"{kind}_base", noise=kind, octaves=1, frequency=2.0)
    assert base.std() > 0.02 and 0.0 <= base.min() and base.max() <= 1.0 + 1e-6  # 0..1 noise, not flat
    half = tile(f"{kind}_half", noise=kind, octaves=1, frequency=2.0, amplitude=0.5)
    assert np.abs(half - 0.5 * base).max() < 1e-5  # amplitude multiplies the value
    finer = tile(f"{kind}_finer", noise=kind, octaves=1, frequency=4.0)
    assert _detail(finer) > 1.3 * _detail(base)  # twice the frequency: smaller features
    more = tile(f"{kind}_more", noise=kind, octaves=3, frequency=2.0)
    assert _detail(more) > 1.2 * _detail(base)  # more octaves: more fine detail
    lacunar = tile(f"{kind}_lacunar", noise=kind, octaves=3, frequency=2.0, lacunarity=1.5)
    assert _detail(lacunar) < _detail(more)  # octaves closer in frequency: less fine detail


def test_the_kinds_differ(tile):
    # Each at its demo tile's octaves (fBm of one octave is the gradient noise itself).
    octaves = {"GRADIENT": 1, "SIMPLE": 3, "VORONOI": 1, "FBM": 6}
    shots = [tile(f"kind_{k}", noise=k, octaves=octaves[k]) for k in KINDS]
    for i in range(len(KINDS)):
        for j in range(i + 1, len(KINDS)):
            assert np.abs(shots[i] - shots[j]).mean() > 0.02, (KINDS[i], KINDS[j])
