"""The Perlin terrain on its evaluated mesh: 256² samples, heights in [0, depth], seeds, live changes, fBm, and
heightmaps exported as 16-bit PNG and Unity RAW that read back as the mesh's heights."""

import importlib

import bpy
import numpy as np
import OpenImageIO as oiio
import pytest


@pytest.fixture
def terrain(fresh, applying, registry, urp):
    module = importlib.import_module(urp.__name__ + ".addon.impl.terrain")
    mesh = bpy.data.meshes.new("Terrain")
    ob = bpy.data.objects.new("Terrain", mesh)
    fresh.collection.objects.link(ob)
    recipe = registry.get("terrain_heightmap")

    def apply(**values):
        applying.apply_recipe(recipe, fresh, [ob], recipe.resolve(values))
        bpy.context.view_layer.update()
        return module.heights(ob)[0]

    return ob, apply, module


def test_grid_heights_seeds_and_live_changes(terrain):
    ob, apply, module = terrain
    first = apply()
    assert first.shape == (256, 256)
    mesh = ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    assert len(mesh.vertices) == 256 * 256
    assert first.min() >= 0.0 and first.max() <= 20.0 and first.std() > 1.0  # hills within [0, depth]
    assert np.array_equal(apply(), first)  # the same seed, the same terrain
    other = apply(seed=7)
    assert np.abs(other - first).mean() > 1.0
    wide = apply(scale=5.0)  # a parameter change regenerates at once
    assert np.abs(wide - first).mean() > 1.0
    # Broader hills: neighbouring samples differ less at scale 5 than at 20.
    assert np.abs(np.diff(wide, axis=1)).mean() < 0.5 * np.abs(np.diff(first, axis=1)).mean()
    deep = apply(depth=40.0)
    assert np.allclose(deep, 2 * first, atol=1e-3)
    fractal = apply(octaves=5)
    assert fractal.min() >= 0.0 and fractal.max() <= 20.0
    curvature = lambda h: np.abs(np.diff(h, 2, axis=1)).mean() / h.std()  # noqa: E731  (fine detail)
    assert curvature(fractal) > 2 * curvature(first)


def test_sections_of_an_endless_terrain_meet_without_a_seam(terrain):
    """Offset X and Y (metres) move the sampled section: a section Size further with an offset larger by Size
    shares its edge heights with the first within 1e-6 m, and its inside is other terrain, not a copy."""
    ob, apply, module = terrain
    size, res = 50.0, 33
    home = apply(size=size, resolution=res, scale=4.0, seed=3)
    east = apply(size=size, resolution=res, scale=4.0, seed=3, offset_x=size)
    north = apply(size=size, resolution=res, scale=4.0, seed=3, offset_y=size)
    far = apply(size=size, resolution=res, scale=4.0, seed=3, offset_x=-2 * size, offset_y=size)
    west = apply(size=size, resolution=res, scale=4.0, seed=3, offset_x=-3 * size, offset_y=size)
    assert home.std() > 0.5 and np.abs(east - home).mean() > 1.0  # another section, not the same heights
    # Rows run along +Y (row 0 at -Y), columns along +X (column 0 at -X).
    seams = {"east": np.abs(home[:, -1] - east[:, 0]).max(), "north": np.abs(home[-1, :] - north[0, :]).max(),
             "far west": np.abs(west[:, -1] - far[:, 0]).max()}
    print("seam differences (m):", seams)
    assert max(seams.values()) <= 1e-6
    assert np.abs(home[:, -2] - east[:, 1]).mean() > 1e-3  # the edge is shared, the columns beside it are not


def test_exported_png_and_raw_read_back_as_the_mesh_heights(terrain, tmp_path):
    ob, apply, module = terrain
    png, raw = tmp_path / "heights.png", tmp_path / "heights.raw"
    grid = apply(seed=3, export=str(raw))  # the CLI path: --set export=heights.raw
    expected = np.rint(np.clip(grid / 20.0, 0, 1) * 65535)
    bpy.context.view_layer.objects.active = ob
    assert bpy.ops.urp.export_heightmap(filepath=str(png)) == {"FINISHED"}
    buf = oiio.ImageBuf(str(png))
    assert (buf.spec().width, buf.spec().height, buf.spec().format) == (256, 256, oiio.UINT16)
    image = buf.get_pixels(oiio.UINT16)[..., 0].astype(float)[::-1]  # file rows: top (+Y) first
    assert np.array_equal(image, expected)
    assert raw.stat().st_size == 257 * 257 * 2
    data = np.fromfile(raw, dtype="<u2").reshape(257, 257).astype(float)
    resampled = np.rint(module.unity_resample(np.clip(grid / 20.0, 0, 1)) * 65535)
    assert np.abs(data - resampled).max() <= 1
    assert data[0, 0] == expected[0, 0] and data[-1, -1] == expected[-1, -1]  # the corners are the same samples


def test_exported_exr_holds_the_mesh_heights_in_metres(terrain, tmp_path):
    """The float heightmap an engine takes: one 32-bit channel of the evaluated mesh's heights in metres (top row
    +Y, as the PNG), its range, size and Depth in the metadata."""
    ob, apply, _module = terrain
    exr = tmp_path / "heights.exr"
    grid = apply(seed=5, export=str(exr))
    image = oiio.ImageInput.open(str(exr))
    spec = image.spec()
    heights = image.read_image(oiio.FLOAT)[..., 0][::-1].astype(np.float64)
    image.close()
    assert (spec.width, spec.height, spec.nchannels, spec.format) == (256, 256, 1, oiio.FLOAT)
    assert np.abs(heights - grid).max() <= 1e-6 and np.ptp(grid) > 1.0  # a terrain, not a flat plane
    assert spec.getattribute("urp:height_min") == pytest.approx(grid.min(), abs=1e-6)
    assert spec.getattribute("urp:height_max") == pytest.approx(grid.max(), abs=1e-6)
    assert spec.getattribute("urp:depth") == pytest.approx(20.0) and spec.getattribute("urp:units") == "m"


def test_bad_export_paths_are_refused_before_any_change(terrain, registry):
    ob, apply, module = terrain
    with pytest.raises(ValueError, match="must be a .png or .raw or .exr"):  # the parameter is an output path
        apply(export="/tmp/heights.tif")
    with pytest.raises(ValueError, match="no folder"):
        apply(export="/no/such/folder/h.raw")
    assert not ob.modifiers
