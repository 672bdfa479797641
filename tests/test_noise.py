"""The noise gallery's groups measured in renders of a tile (emission, one sample per pixel: the noise value
itself): amplitude scales, frequency shrinks features, octaves add detail, for each kind of noise; the simplex
groups against a numpy simplex noise written from the published algorithm (Gustavson, "Simplex noise
demystified", 2005), at points Blender reads exactly from a mesh's face attribute; the gain between octaves."""

import bpy
import numpy as np
import pytest

import helpers

KINDS = ["GRADIENT", "SIMPLEX", "VORONOI", "FBM"]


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
@pytest.mark.parametrize("dimensions", ["3D", "2D"])
def test_frequency_amplitude_and_octaves(tile, kind, dimensions):
    def shot(name, **values):
        return tile(f"{kind}_{dimensions}_{name}", noise=kind, dimensions=dimensions, **values)

    # 24 pixels per unit: frequencies up to 8 (octaves 1-3 at 2) stay above the pixel size.
    base = shot("base", octaves=1, frequency=2.0)
    assert base.std() > 0.02 and 0.0 <= base.min() and base.max() <= 1.0 + 1e-6  # 0..1 noise, not flat
    half = shot("half", octaves=1, frequency=2.0, amplitude=0.5)
    assert np.abs(half - 0.5 * base).max() < 1e-5  # amplitude multiplies the value
    finer = shot("finer", octaves=1, frequency=4.0)
    assert _detail(finer) > 1.3 * _detail(base)  # twice the frequency: smaller features
    more = shot("more", octaves=3, frequency=2.0)
    assert _detail(more) > 1.2 * _detail(base)  # more octaves: more fine detail
    lacunar = shot("lacunar", octaves=3, frequency=2.0, lacunarity=1.5)
    assert _detail(lacunar) < _detail(more)  # octaves closer in frequency: less fine detail


def test_the_kinds_differ(tile):
    # Each at its demo tile's octaves (fBm of one octave is the gradient noise itself).
    octaves = {"GRADIENT": 1, "SIMPLEX": 1, "VORONOI": 1, "FBM": 6}
    shots = [tile(f"kind_{k}", noise=k, octaves=octaves[k]) for k in KINDS]
    for i in range(len(KINDS)):
        for j in range(i + 1, len(KINDS)):
            assert np.abs(shots[i] - shots[j]).mean() > 0.02, (KINDS[i], KINDS[j])


# ------------------------------------------------------------------------------------------------ simplex
# The reference, written from Gustavson's "Simplex noise demystified" (2005) in float64: its skew factors, its
# simplex ranking (the six branches), its twelve gradients grad3 and its nested permutation lookup
# perm[ii + perm[jj + perm[kk]]] % 12, with the permutation table made of the polynomial (34x² + x) mod 289
# that the groups evaluate (node_groups/noise.py), and its contributions (r0² - |d|²)^4 (g · d) scaled by 70
# (2D, r0² = 0.5) and 32 (3D, r0² = 0.6).

PERM = (34 * np.arange(289) ** 2 + np.arange(289)) % 289
GRAD3 = np.array([(1, 1, 0), (-1, 1, 0), (1, -1, 0), (-1, -1, 0), (1, 0, 1), (-1, 0, 1), (1, 0, -1), (-1, 0, -1),
                  (0, 1, 1), (0, -1, 1), (0, 1, -1), (0, -1, -1)], dtype=np.float64)


def _gradient(*cell):
    """grad3[perm[ii + perm[jj + perm[kk]]] % 12] of integer corner coordinates (any sign, any size)."""
    h = np.zeros(np.shape(cell[0]), dtype=np.int64)
    for c in reversed(cell):
        h = PERM[(np.asarray(c, dtype=np.int64) + h) % 289]
    return GRAD3[h % 12]


def _contribution(radius_squared, cell, offset):
    g = _gradient(*cell)
    t = radius_squared - sum(d * d for d in offset)
    return np.where(t < 0, 0.0, t ** 4 * sum(g[..., a] * d for a, d in enumerate(offset)))


def simplex2(x, y):
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    f2, g2 = 0.5 * (np.sqrt(3.0) - 1.0), (3.0 - np.sqrt(3.0)) / 6.0
    s = (x + y) * f2
    i, j = np.floor(x + s), np.floor(y + s)
    t = (i + j) * g2
    x0, y0 = x - (i - t), y - (j - t)
    i1 = np.where(x0 > y0, 1, 0)
    j1 = 1 - i1
    n = _contribution(0.5, (i, j), (x0, y0))
    n = n + _contribution(0.5, (i + i1, j + j1), (x0 - i1 + g2, y0 - j1 + g2))
    n = n + _contribution(0.5, (i + 1, j + 1), (x0 - 1.0 + 2.0 * g2, y0 - 1.0 + 2.0 * g2))
    return 70.0 * n


def simplex3(x, y, z):
    x, y, z = (np.asarray(v, np.float64) for v in (x, y, z))
    f3, g3 = 1.0 / 3.0, 1.0 / 6.0
    s = (x + y + z) * f3
    i, j, k = np.floor(x + s), np.floor(y + s), np.floor(z + s)
    t = (i + j + k) * g3
    x0, y0, z0 = x - (i - t), y - (j - t), z - (k - t)
    steps = np.zeros((6,) + x0.shape, dtype=np.int64)  # i1, j1, k1, i2, j2, k2
    for cond, step in (
            ((x0 >= y0) & (y0 >= z0), (1, 0, 0, 1, 1, 0)),
            ((x0 >= y0) & (y0 < z0) & (x0 >= z0), (1, 0, 0, 1, 0, 1)),
            ((x0 >= y0) & (y0 < z0) & (x0 < z0), (0, 0, 1, 1, 0, 1)),
            ((x0 < y0) & (y0 < z0), (0, 0, 1, 0, 1, 1)),
            ((x0 < y0) & (y0 >= z0) & (x0 < z0), (0, 1, 0, 0, 1, 1)),
            ((x0 < y0) & (y0 >= z0) & (x0 >= z0), (0, 1, 0, 1, 1, 0))):
        steps[:, cond] = np.array(step)[:, None]
    i1, j1, k1, i2, j2, k2 = steps
    n = _contribution(0.6, (i, j, k), (x0, y0, z0))
    n = n + _contribution(0.6, (i + i1, j + j1, k + k1), (x0 - i1 + g3, y0 - j1 + g3, z0 - k1 + g3))
    n = n + _contribution(0.6, (i + i2, j + j2, k + k2),
                          (x0 - i2 + 2.0 * g3, y0 - j2 + 2.0 * g3, z0 - k2 + 2.0 * g3))
    n = n + _contribution(0.6, (i + 1, j + 1, k + 1), (x0 - 1.0 + 3.0 * g3, y0 - 1.0 + 3.0 * g3, z0 - 1.0 + 3.0 * g3))
    return 32.0 * n


def test_the_reference_reads_the_paper():
    # The polynomial permutes 0..288, and the reference's range is the paper's "about -1..1".
    assert sorted(PERM) == list(range(289))
    rng = np.random.default_rng(3)
    for noise, n in ((simplex2, 2), (simplex3, 3)):
        values = noise(*rng.uniform(-40, 40, (n, 200_000)))
        assert 0.9 < -values.min() <= 1.0 and 0.9 < values.max() <= 1.0
    # 2D is continuous across the simplices' edges (r0² = 0.5 reaches no corner of the next one): both sides of
    # a diagonal x0 = y0 agree.
    eps = 1e-9
    a = rng.uniform(-5, 5, 1000)
    assert np.abs(simplex2(a + eps, a) - simplex2(a, a + eps)).max() < 1e-6


def _points(dimensions):
    """Sample points, float32, as (x, y, z): the cells' corners (s = 0: x + y (+ z) = 0 with integer
    coordinates), ties of the ranking (x0 = y0, x0 = y0 = z0: the earlier axis wins), far cells (±289, ±578,
    ±12345: the hash's wrap, negative cells) placed where i + j (+ k) = 0, so that the cell's origin and its
    offsets stay exact in float32 as far out, then random points in -8..8. The 2D noise ignores Z: it gets one."""
    rng = np.random.default_rng(11 if dimensions == "2D" else 12)
    points = [(0.0, 0.0, 0.0)]
    for a in (1, -1, 2, -3, 5):
        points += [(a, -a, 0.0), (a + 1e-3, -a, 0.0), (a - 1e-3, -a, 0.0)]
        if dimensions == "3D":
            points += [(0.0, a, -a), (a, 0.0, -a)]
    for c in (0.35, -1.7, 2.25, -0.05):
        points += [(c, c, c), (c, c, -0.2 * c), (0.4 * c, c, c), (c, 0.3 * c, c)]
    for a in (289, -289, 290, -290, 578, -578, 12345, -12345):
        if dimensions == "2D":  # x + y = 0.5: s = 0.5 F2 leaves both floors at (a, -a)
            u = rng.uniform(0.0, 0.5)
            points.append((a + u, -a + 0.5 - u, 0.0))
        else:  # x + y + z = 0.75: s = 0.25 leaves the floors at (a, 7 - a, -7)
            u, v = rng.uniform(0.0, 0.375, 2)
            points.append((a + u, 7 - a + v, -7 + 0.75 - u - v))
    points = np.vstack([np.array(points), rng.uniform(-8.0, 8.0, (RANDOM_POINTS, 3))]).astype(np.float32)
    if dimensions == "2D":
        points[:, 2] = rng.uniform(-5.0, 5.0, len(points))
    return points


RANDOM_POINTS = 400


def render_at_points(scene, applying, recipe, name, points, engine="cycles", **values):
    """Render the recipe's material on a grid of faces, each reading its own point from a face attribute (exact:
    Cycles passes a face's value through unchanged) as the group's Vector, and its index beside the value: the
    group's Value at each point (NaN where no pixel saw its face), with Frequency 1."""
    side = int(np.ceil(np.sqrt(len(points))))
    verts, faces = [], []
    for f in range(side * side):
        x, y = f % side, f // side
        faces.append([len(verts) + c for c in range(4)])
        verts += [(x, y, 0), (x + 1, y, 0), (x + 1, y + 1, 0), (x, y + 1, 0)]
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    padded = np.zeros((side * side, 3), np.float32)
    padded[:len(points)] = points
    mesh.attributes.new("urp_point", "FLOAT_VECTOR", "FACE").data.foreach_set("vector", padded.ravel())
    index = np.arange(1, side * side + 1, dtype=np.float32)
    index[len(points):] = 0.0
    mesh.attributes.new("urp_index", "FLOAT", "FACE").data.foreach_set("value", index)
    ob = bpy.data.objects.new(name, mesh)
    ob.location = (-side / 2, -side / 2, 0)
    scene.collection.objects.link(ob)
    helpers.ortho_camera(scene, (0, 0, 5), (0, 0, 0), side)
    helpers.setup(scene, 3 * side, 3 * side)  # 3 pixels a face: the middle one's sample lies in it
    scene.render.film_transparent = False
    applying.apply_recipe(recipe, scene, [ob], recipe.resolve({"frequency": 1.0, **values}))
    tree = ob.active_material.node_tree
    group = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeGroup")
    emit = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeEmission")
    point = tree.nodes.new("ShaderNodeAttribute")
    point.attribute_name = "urp_point"
    number = tree.nodes.new("ShaderNodeAttribute")
    number.attribute_name = "urp_index"
    both = tree.nodes.new("ShaderNodeCombineXYZ")
    tree.links.new(point.outputs["Vector"], group.inputs["Vector"])
    tree.links.new(group.outputs["Value"], both.inputs["X"])
    tree.links.new(number.outputs["Fac"], both.inputs["Y"])
    tree.links.new(both.outputs["Vector"], emit.inputs["Color"])
    pixels = helpers.render(scene, engine, samples=1, name=name)
    bpy.data.objects.remove(ob)
    seen = np.rint(pixels[..., 1]).astype(int).ravel()
    value = pixels[..., 0].ravel()
    out = np.full(len(points), np.nan)
    for i in np.unique(seen[seen > 0]):
        values = value[seen == i]
        assert np.ptp(values) == 0.0, f"face {i} rendered different values"
        out[i - 1] = values[0]
    return out


@pytest.fixture
def at_points(fresh, applying, registry):
    helpers.black_world(fresh)
    recipe = registry.get("noise_gallery")
    return lambda name, points, **values: render_at_points(fresh, applying, recipe, name, points, **values)


@pytest.mark.parametrize("dimensions", ["2D", "3D"])
def test_simplex_matches_the_published_algorithm(at_points, dimensions):
    points = _points(dimensions)
    value = at_points(f"simplex_{dimensions}", points, noise="SIMPLEX", dimensions=dimensions, octaves=1)
    seen = np.isfinite(value)
    assert seen.all(), "every face was rendered"
    noise = simplex2(*points.T[:2]) if dimensions == "2D" else simplex3(*points.T)
    error = np.abs(2.0 * (value - 0.5) - noise)  # the group's Value is 0.5 + 0.5 × noise
    assert error.max() < 1e-5, (error.max(), points[error.argmax()])
    print(f"simplex {dimensions}: {seen.sum()} points, max |error| {error.max():.2e}")


@pytest.mark.parametrize("dimensions", ["2D", "3D"])
def test_simplex_gain_weighs_octaves(at_points, dimensions):
    # Two octaves at Lacunarity 2: (n(p) + gain × n(2p)) / (1 + gain), as the fractal sum says.
    points = _points(dimensions)[-100:]
    noise = simplex2 if dimensions == "2D" else simplex3
    n = 2 if dimensions == "2D" else 3
    first, second = noise(*points.T[:n]), noise(*(2.0 * points.T[:n]))
    for gain in (0.0, 0.3, 0.8):
        value = at_points(f"gain_{dimensions}_{gain}", points, noise="SIMPLEX", dimensions=dimensions, octaves=2,
                          lacunarity=2.0, gain=gain)
        expected = 0.5 + 0.5 * (first + gain * second) / (1.0 + gain)
        assert np.abs(value - expected).max() < 0.5e-5, gain  # NaN (a face not rendered) fails too


def test_simplex_range(tile):
    for dimensions in ("2D", "3D"):
        noise = 2.0 * tile(f"range_{dimensions}", noise="SIMPLEX", dimensions=dimensions, octaves=1,
                           frequency=12.0) - 1.0
        assert -1.0 <= noise.min() < -0.6 and 0.6 < noise.max() <= 1.0, dimensions
        assert abs(np.median(noise)) < 0.1


@pytest.mark.parametrize("kind", ["FBM", "GRADIENT", "VORONOI"])
def test_gain_is_blenders_roughness(tile, kind):
    # Blender's fractal sum, normalised: value = 0.5 + 0.5 (n1 + gain n2) / (1 + gain) for two octaves (the
    # Voronoi's: its distance sum over the amplitudes). Gain 0 shows n1, gain 1 their mean, so any other gain
    # follows from those two renders.
    def shot(gain):
        return tile(f"{kind}_gain_{gain}", noise=kind, octaves=2, frequency=2.0, gain=gain)

    assert np.abs(shot(1.0) - shot(0.0)).mean() > 0.01  # the gain reaches the texture
    if kind == "VORONOI":
        n1, mean = shot(0.0), shot(1.0)
        n2 = 2.0 * mean - n1
        for gain in (0.25, 0.7):
            assert np.abs(shot(gain) - (n1 + gain * n2) / (1.0 + gain)).max() < 1e-5, gain
        return
    n1 = 2.0 * shot(0.0) - 1.0
    n2 = 2.0 * (2.0 * shot(1.0) - 1.0) - n1
    for gain in (0.25, 0.7):
        assert np.abs(shot(gain) - (0.5 + 0.5 * (n1 + gain * n2) / (1.0 + gain))).max() < 1e-5, gain


def test_dimensions_pick_the_group(fresh, applying, registry):
    # Applying again with the other dimensions keeps the object's material and swaps its group.
    recipe = registry.get("noise_gallery")
    plane = helpers.mesh_object(fresh, "Tile", "plane", size=2.0)
    for kind, dimensions, name in (("SIMPLEX", "3D", "URP Simplex Noise"), ("SIMPLEX", "2D", "URP Simplex Noise 2D"),
                                   ("GRADIENT", "2D", "URP Gradient Noise 2D"), ("SIMPLEX", "3D", "URP Simplex Noise")):
        applying.apply_recipe(recipe, fresh, [plane], recipe.resolve({"noise": kind, "dimensions": dimensions}))
        group = next(n for n in plane.active_material.node_tree.nodes if n.bl_idname == "ShaderNodeGroup")
        assert group.node_tree.name == name
    assert sorted(m.name for m in bpy.data.materials if m.users) == ["URP Simplex Noise"]
