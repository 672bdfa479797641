"""LUT colour grading: the compositor group against colour-science's own trilinear apply, the neutral strips as
the identity, Unity's strip layout, LUT files of every format through the OpenColorIO Blender ships (colour-science
only as the independent oracle), and bad LUT files refused before anything changes.

These run the compositor on an image (no Render Layers node), so no engine renders: each grade takes a moment.
"""

import importlib
import os

import bpy
import colour
import numpy as np
import OpenImageIO as oiio
import pytest

import helpers

RNG = np.random.default_rng(7)


@pytest.fixture(scope="module")
def formats(urp):
    color = importlib.import_module(urp.__name__ + ".addon.color")
    return color.LUT_FILE_FORMATS, color.LUT_WRITE_FORMATS


@pytest.fixture(scope="module")
def recipe_module(urp):
    return importlib.import_module(urp.__name__ + ".addon.impl.lut")


def _display_to_linear(display):
    return colour.cctf_decoding(display, function="sRGB")


def _linear_to_display(linear):
    return colour.cctf_encoding(np.clip(linear, 0, None), function="sRGB")


def _write_png(path, rgb):
    h, w = rgb.shape[:2]
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(w, h, 3, oiio.UINT8))
    out.write_image(np.round(np.clip(rgb, 0, 1) * 255).astype(np.uint8))
    out.close()


def _image_scene(scene, display, tmp_path):
    """The compositor reads a float image of the given display values (no render): returns the input node."""
    path = tmp_path / "input.exr"
    helpers.write_exr(path, _display_to_linear(display)[::-1])  # file rows top first, Blender rows bottom first
    image = bpy.data.images.load(str(path))
    tree = helpers.compat.new_compositor_tree(scene, "User Compositing")
    source = tree.nodes.new("CompositorNodeImage")
    source.image = image
    tree.links.new(source.outputs["Image"], helpers.compat.compositor_output(tree).inputs[0])
    helpers.setup(scene, display.shape[1], display.shape[0])
    scene.render.film_transparent = False
    return source


def _grade(scene, applying, registry, values, name="lut"):
    recipe = registry.get("lut_grading")
    applying.apply_recipe(recipe, scene, [], recipe.resolve(values))
    linear = helpers.render(scene, "cycles", samples=1, name=name)[::-1, :, :3]
    return _linear_to_display(linear)


def _colours(n=48):
    return RNG.random((n, n, 3))


@pytest.mark.parametrize("size", [16, 32])
def test_neutral_strip_is_the_identity(fresh, applying, registry, recipe_module, lutmod, tmp_path, size):
    strip = tmp_path / f"neutral{size}.png"
    recipe_module.export_lut(str(strip), lutmod.neutral(size))
    display = _colours()
    _image_scene(fresh, display, tmp_path)
    graded = _grade(fresh, applying, registry, {"lut": str(strip), "contribution": 1.0})
    print(f"neutral {size}: max abs error {np.abs(graded - display).max() * 255:.3f}/255")
    assert np.abs(graded - display).max() <= 1 / 255


def test_compositor_matches_colour_science_trilinear(fresh, applying, registry, tmp_path):
    # A smooth random LUT, written and applied by colour-science as the reference.
    rng = np.random.default_rng(3)
    table = colour.LUT3D.linear_table(17)
    phases = rng.random((3, 3)) * 2 * np.pi
    for c in range(3):
        table[..., c] += 0.08 * np.sin(2 * np.pi * table[..., (c + 1) % 3] + phases[c, 0]) * np.cos(
            np.pi * table[..., (c + 2) % 3] + phases[c, 1])
    reference = colour.LUT3D(np.clip(table, 0, 1), name="smooth random")
    path = tmp_path / "random.cube"
    colour.io.write_LUT(reference, str(path))
    display = _colours()
    _image_scene(fresh, display, tmp_path)
    graded = _grade(fresh, applying, registry, {"lut": str(path), "contribution": 1.0})
    expected = reference.apply(display, interpolator=colour.algebra.table_interpolation_trilinear)
    print(f"colour-science trilinear: max abs error {np.abs(graded - expected).max() * 255:.4f}/255")
    assert np.abs(graded - expected).max() <= 2 / 255
    assert np.abs(display - expected).max() > 0.05  # the LUT does change the image


def test_contribution_mixes_and_zero_is_the_identity(fresh, applying, registry, tmp_path):
    tmp = tmp_path
    display = _colours(32)
    _image_scene(fresh, display, tmp)
    none = _grade(fresh, applying, registry, {"look": "BLACK_WHITE", "contribution": 0.0}, "c0")
    full = _grade(fresh, applying, registry, {"look": "BLACK_WHITE", "contribution": 1.0}, "c1")
    half = _grade(fresh, applying, registry, {"look": "BLACK_WHITE", "contribution": 0.5}, "c5")
    assert np.abs(none - display).max() < 1e-4
    assert np.abs(full[..., 0] - full[..., 2]).max() < 1e-4  # black and white
    assert np.abs(half - (display + full) / 2).max() < 1e-4  # Contribution lerps in display space


def test_exported_neutral_strip_has_unitys_layout(fresh, recipe_module, lutmod, tmp_path):
    path = tmp_path / "NeutralLUT.png"
    recipe_module.export_lut(str(path), lutmod.neutral(32))
    buf = oiio.ImageBuf(str(path))
    assert (buf.spec().width, buf.spec().height) == (1024, 32)
    px = buf.get_pixels(oiio.UINT8)[..., :3].astype(int)  # file rows: top first
    step = lambda i: round(255 * i / 31)  # noqa: E731
    assert px[-1, 0].tolist() == [0, 0, 0]  # bottom-left: black
    assert px[0, 0].tolist() == [0, 255, 0]  # top row: green 1
    assert px[-1, 1].tolist() == [step(1), 0, 0]  # red along x inside a block
    assert px[-1, 32].tolist() == [0, 0, step(1)]  # the next block: blue
    assert px[-1, -1].tolist() == [255, 0, 255]


def test_unity_strip_file_is_read_with_its_layout(fresh, recipe_module, lutmod, tmp_path):
    # A graded strip as a paint program saves it: 8-bit, top row first; here the grade swaps red and blue.
    table = lutmod.neutral(16)[..., ::-1]
    strip = lutmod.table_to_strip(table)
    path = tmp_path / "swap.png"
    _write_png(path, strip[::-1])
    read = recipe_module.read_table(str(path))
    assert np.abs(read - table).max() <= 0.5 / 255


def test_cube_round_trip_and_conversion(fresh, recipe_module, lutmod, tmp_path):
    table = lutmod.look_table("NIGHT", 33)
    cube = tmp_path / "night.cube"
    recipe_module.export_lut(str(cube), table)
    assert np.abs(recipe_module.read_table(str(cube)) - table).max() < 1e-6
    assert colour.io.read_LUT(str(cube)).size == 33  # colour-science reads what we wrote
    # strip -> .cube -> strip keeps the table
    strip = tmp_path / "night16.exr"
    recipe_module.export_lut(str(strip), lutmod.look_table("NIGHT", 16))
    back = tmp_path / "night16.cube"
    recipe_module.export_lut(str(back), recipe_module.read_table(str(strip)))
    assert np.abs(recipe_module.read_table(str(back)) - lutmod.look_table("NIGHT", 16)).max() < 1e-6


@pytest.mark.parametrize("body, fault", [
    ("LUT_3D_SIZE 2\n0 0 0\n1 0 0\n0 1 x\n", "line 4"),
    ("TITLE \"t\"\nLUT_3D_SIZE 2\n0 0 0\n1 0\n", "line 4"),
    ("LUT_3D_SIZE 2\n" + "0 0 0\n" * 7, "7 table rows"),
    ("LUT_1D_SIZE 4\n0 0 0\n", "1 table rows, the sizes declared need 4"),
    ("LUT_3D_SIZE 1.5\n", "line 1"),
    ("LUT_3D_SIZE inf\n", "line 1.*finite"),
    ("LUT_3D_SIZE nan\n", "line 1.*finite"),
    ("# c\nLUT_3D_SIZE 2\n" + "0 0 0\n" * 5 + "1e39 0 0\n0 0 0\n", "line 8.*32-bit"),
    ("LUT_3D_SIZE 2\n" + "0 0 0\n" * 3 + "nan 0 0\n" + "0 0 0\n" * 4, "line 5"),
    ("LUT_3D_SIZE 2\nLUT_3D_SIZE 99\n", "line 2.*from 2 to 65"),
])
def test_malformed_cube_is_refused_with_the_line(fresh, applying, registry, tmp_path, body, fault):
    path = tmp_path / "bad.cube"
    path.write_text(body)
    recipe = registry.get("lut_grading")
    before = (len(bpy.data.images), len(bpy.data.node_groups))
    with pytest.raises(registry.RecipeError, match=fault):
        applying.apply_recipe(recipe, fresh, [], recipe.resolve({"lut": str(path)}))
    assert (len(bpy.data.images), len(bpy.data.node_groups)) == before
    assert helpers.compat.compositor_tree(fresh) is None


def test_strip_of_another_size_is_refused_and_nothing_changes(fresh, applying, registry, tmp_path):
    path = tmp_path / "odd.png"
    _write_png(path, RNG.random((37, 100, 3)))
    _image_scene(fresh, _colours(8), tmp_path)
    tree = helpers.compat.compositor_tree(fresh)
    nodes = sorted(n.name for n in tree.nodes)
    images = len(bpy.data.images)
    view = fresh.view_settings.view_transform
    recipe = registry.get("lut_grading")
    with pytest.raises(registry.RecipeError, match=r"odd\.png.*256 x 16 or 1024 x 32.*100 x 37"):
        applying.apply_recipe(recipe, fresh, [], recipe.resolve({"lut": str(path)}))
    assert sorted(n.name for n in tree.nodes) == nodes
    assert len(bpy.data.images) == images
    assert fresh.view_settings.view_transform == view


def test_lut_is_packed_so_the_file_stands_alone(fresh, applying, registry, recipe_module, lutmod, tmp_path):
    strip = tmp_path / "bw.png"
    recipe_module.export_lut(str(strip), lutmod.look_table("BLACK_WHITE", 32))
    display = _colours(16)
    _image_scene(fresh, display, tmp_path)
    before = _grade(fresh, applying, registry, {"lut": str(strip), "contribution": 1.0}, "pack0")
    blend = tmp_path / "graded.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    os.remove(strip)  # the strip file is gone: the packed copy in the .blend is what renders
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    scene = bpy.context.scene
    # the strip and the Shaper (here the 2 x 1 identity) both packed
    assert [im.packed_file is not None for im in bpy.data.images if im.get("urp_lut")] == [True, True]
    after = _linear_to_display(helpers.render(scene, "cycles", samples=1, name="pack1")[::-1, :, :3])
    assert np.abs(after - before).max() < 1e-6


def test_export_lut_operator_writes_strips_and_converts(fresh, lutmod, recipe_module, tmp_path):
    png = tmp_path / "neutral16.png"
    assert bpy.ops.urp.export_lut(filepath=str(png), look="NEUTRAL", size="16") == {"FINISHED"}
    assert np.abs(recipe_module.read_table(str(png)) - lutmod.neutral(16)).max() < 1e-6  # 16 steps are exact
    cube = tmp_path / "night.cube"
    assert bpy.ops.urp.export_lut(filepath=str(cube), look="NIGHT", size="32") == {"FINISHED"}
    strip = tmp_path / "night.png"
    assert bpy.ops.urp.export_lut(filepath=str(strip), source=str(cube)) == {"FINISHED"}
    # 8-bit: within half a step (plus the .cube file's seventh decimal)
    assert np.abs(recipe_module.read_table(str(strip)) - lutmod.look_table("NIGHT", 32)).max() <= 0.5 / 255 + 1e-6
    # A 33³ .cube has no strip layout: refused with a message, no file written.
    big = tmp_path / "big.cube"
    recipe_module.export_lut(str(big), lutmod.neutral(33))
    with pytest.raises(RuntimeError, match="33³ LUT"):
        bpy.ops.urp.export_lut(filepath=str(tmp_path / "big.png"), source=str(big))
    assert not (tmp_path / "big.png").exists()


# ------------------------------------------------------------------------------------------ through OpenColorIO


def test_every_format_offered_is_one_this_blenders_opencolorio_has(ociomod, formats):
    reads, writes = formats
    ocio = ociomod.module()
    print(f"OpenColorIO {ocio.__version__} from {ocio.__file__}")
    readable = {ext for _name, ext in ocio.FileTransform.getFormats()}
    bakers = dict(ocio.Baker.getFormats())
    assert set(reads) <= readable, set(reads) - readable
    assert all(bakers.get(name) == ext for ext, name in writes.items()), writes
    assert set(writes) <= set(reads)


@pytest.mark.parametrize("ext", ["cube", "3dl", "csp", "spi3d", "cub", "clf", "ctf", "itx"])
def test_every_written_format_reads_back_as_the_same_table(fresh, recipe_module, lutmod, formats, tmp_path, ext):
    assert ext in formats[1]
    table = lutmod.look_table("NIGHT", 17)
    path = tmp_path / f"night.{ext}"
    recipe_module.export_lut(str(path), table)
    back = recipe_module.read_table(str(path))
    # .3dl stores 12-bit integers: half a step of 4095; the others store floats (seven decimals in the text ones).
    tolerance = 0.5 / 4095 + 1e-6 if ext == "3dl" else 1e-6
    print(f".{ext}: {path.stat().st_size} bytes, max difference {np.abs(back - table).max():.2e}")
    assert back.shape == table.shape and np.abs(back - table).max() <= tolerance


@pytest.mark.parametrize("method, ext", [("Iridas Cube", "cube"), ("Resolve Cube", "cube"), ("Sony SPI3D", "spi3d"),
                                         ("Cinespace", "csp")])
def test_files_colour_science_writes_read_as_colour_science_reads_them(recipe_module, tmp_path, method, ext):
    """colour-science, an independent implementation, writes a graded 33³ LUT; OpenColorIO's reading of it is the
    same table, and so is its trilinear apply of random colours."""
    table = np.clip(colour.LUT3D.linear_table(33) + RNG.normal(0.0, 0.05, (33, 33, 33, 3)), 0.0, 1.0)
    path = tmp_path / f"graded.{ext}"
    colour.io.write_LUT(colour.LUT3D(table, name="graded"), str(path), method=method)
    reference = colour.io.read_LUT(str(path))
    ours = recipe_module.read_table(str(path))
    print(f"{method}: max difference from colour-science {np.abs(ours - reference.table).max():.2e}")
    assert np.abs(ours - reference.table).max() < 1e-6
    display = RNG.random((500, 3))
    expected = reference.apply(display, interpolator=colour.algebra.table_interpolation_trilinear)
    from_ocio = recipe_module.lut.apply_trilinear(ours, display)
    assert np.abs(from_ocio - expected).max() < 1e-6


def test_a_1d_lut_and_a_domain_are_applied_as_opencolorio_applies_them(recipe_module, lutmod, tmp_path):
    """A Resolve-style 1D .cube (a gamma curve) becomes a 3D table whose lattice is the curve; a 3D .cube with
    DOMAIN_MAX 2 is read over the display range [0, 1] (its first half)."""
    curve = np.linspace(0.0, 1.0, 1024) ** 2.2
    one_d = tmp_path / "gamma.cube"
    one_d.write_text("LUT_1D_SIZE 1024\n" + "".join(f"{v:.7f} {v:.7f} {v:.7f}\n" for v in curve))
    table = recipe_module.read_table(str(one_d))
    lattice = lutmod.neutral(table.shape[0])
    assert np.abs(table - lattice ** 2.2).max() < 2e-3  # the 1D LUT's own linear interpolation
    domain = tmp_path / "domain.cube"
    rows = lutmod.neutral(2).transpose(2, 1, 0, 3).reshape(-1, 3) * 2.0  # the identity over [0, 2]
    domain.write_text("LUT_3D_SIZE 2\nDOMAIN_MIN 0 0 0\nDOMAIN_MAX 2 2 2\n"
                      + "".join(" ".join(f"{v:g}" for v in row) + "\n" for row in rows))
    assert np.abs(recipe_module.read_table(str(domain)) - lutmod.neutral(2)).max() < 1e-6


@pytest.mark.parametrize("name, body, fault", [
    ("junk.3dl", "this is not a LUT\n", "junk.3dl: OpenColorIO cannot read it"),
    ("short.spi3d", "SPILUT 1.0\n3 3\n2 2 2\n0 0 0 0 0 0\n", "short.spi3d: OpenColorIO cannot read it"),
    ("empty.csp", "", "empty.csp: OpenColorIO cannot read it"),
    ("note.txt", "LUT_3D_SIZE 2\n", "lut must be a"),
])
def test_malformed_lut_files_of_other_formats_are_refused(fresh, applying, registry, tmp_path, name, body, fault):
    path = tmp_path / name
    path.write_text(body)
    recipe = registry.get("lut_grading")
    before = (len(bpy.data.images), len(bpy.data.node_groups))
    with pytest.raises((registry.RecipeError, ValueError), match=fault) as refused:
        applying.apply_recipe(recipe, fresh, [], recipe.resolve({"lut": str(path)}))
    assert (len(bpy.data.images), len(bpy.data.node_groups)) == before
    if isinstance(refused.value, registry.RecipeError):
        assert str(tmp_path) not in str(refused.value)  # OCIO's message, with the file's name for its full path


@pytest.mark.parametrize("ext", ["cube", "3dl", "csp", "spi3d"])
def test_mutated_lut_files_give_a_table_or_a_lut_error_never_a_hang(recipe_module, ociomod, lutmod, tmp_path,
                                                                    monkeypatch, ext):
    """A seeded mutation loop over a valid file: each mutant is either read as a finite table or refused with a
    RecipeError naming the file, whatever bytes it holds. (This loop found a .csp whose damaged END METADATA line
    makes OpenColorIO's parser loop forever: files are read in a child with a time limit, shortened here.)"""
    monkeypatch.setattr(ociomod, "READ_TIMEOUT", 5.0)
    seed = tmp_path / f"seed.{ext}"
    ociomod.write(str(seed), lutmod.look_table("NIGHT", 3))
    text = seed.read_text()
    rng = np.random.default_rng(11)
    tokens = ["nan", "inf", "-inf", "1e39", "-1", "0", "65", "1e300", "x", "", " ", "\n", "LUT_3D_SIZE", "#",
              "DOMAIN_MAX", "3.5", "\x00", "9" * 40]
    outcomes = {"read": 0, "refused": 0}
    for case in range(60):
        chars = list(text)
        for _ in range(rng.integers(1, 4)):
            at = int(rng.integers(0, len(chars)))
            action = rng.integers(0, 3)
            if action == 0:
                chars[at:at + int(rng.integers(1, 6))] = []
            elif action == 1:
                chars[at:at] = list(tokens[int(rng.integers(0, len(tokens)))])
            else:
                chars[at:at + 1] = list(tokens[int(rng.integers(0, len(tokens)))])
        path = tmp_path / f"m{case}.{ext}"
        path.write_text("".join(chars), encoding="utf-8", errors="surrogatepass")
        try:
            table = recipe_module.read_table(str(path))
        except recipe_module.RecipeError as exc:
            assert path.name in str(exc) and str(tmp_path) not in str(exc), exc
            outcomes["refused"] += 1
            continue
        assert np.isfinite(table).all() and table.ndim == 4 and table.shape[-1] == 3
        outcomes["read"] += 1
    print(f".{ext} mutants: {outcomes}")
    assert outcomes["refused"] > 0


@pytest.mark.parametrize("name, fault", [
    ("night.txt", r"Export LUT: 'night.txt' must be a .png or .exr or .cube or .3dl"),
    ("no_such_folder/night.cube", "Export LUT: cannot write .*night.cube: no folder .*no_such_folder$"),
    ("no_such_folder/night.3dl", "Export LUT: cannot write .*night.3dl: no folder"),
])
def test_export_to_a_path_that_cannot_take_it_is_refused_and_writes_nothing(recipe_module, lutmod, tmp_path, name,
                                                                              fault):
    with pytest.raises(recipe_module.RecipeError, match=fault):
        recipe_module.export_lut(str(tmp_path / name), lutmod.look_table("NIGHT", 5))
    assert list(tmp_path.rglob("*")) == []


def test_a_table_with_nan_or_the_wrong_shape_is_not_baked(ociomod, lutmod, tmp_path):
    table = lutmod.neutral(5)
    table[1, 2, 3] = np.nan
    with pytest.raises(lutmod.LUTError, match="not finite"):
        ociomod.write(str(tmp_path / "nan.cube"), table)
    with pytest.raises(lutmod.LUTError, match=r"shape \(N, N, N, 3\)"):
        ociomod.write(str(tmp_path / "flat.cube"), np.zeros((5, 5, 3)))
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------- a file's 1D and 3D parts, as OpenColorIO applies it

def _rows(table):
    """(N, N, N, 3) table -> .cube rows (red fastest)."""
    return "".join("%.7f %.7f %.7f\n" % tuple(r) for r in table.transpose(2, 1, 0, 3).reshape(-1, 3))


def _mixing_table(size, low=0.0, high=1.0):
    axis = np.linspace(low, high, size)
    r, g, b = np.meshgrid(axis, axis, axis, indexing="ij")
    return np.clip(np.stack([0.6 * r + 0.3 * g + 0.1 * b, 0.2 * r + 0.7 * g + 0.1 * b + 0.05 * np.sin(6 * b),
                             0.1 * r + 0.2 * g + 0.7 * b], axis=-1), 0.0, 1.0)


def _half_values(curve):
    """Every half float in bit order, through ``curve`` where finite (NaN and inf entries stay as they are)."""
    halves = np.arange(65536, dtype=np.uint16).view(np.float16).astype(np.float64)
    out = halves.copy()
    finite = np.isfinite(halves)
    out[finite] = curve(halves[finite])
    return out


def _half_clf(curve):
    words = ["nan" if np.isnan(v) else ("inf" if v > 0 else "-inf") if np.isinf(v) else repr(float(v))
             for v in _half_values(curve)]
    body = "\n".join(f"{w} {w} {w}" for w in words)
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<ProcessList id="half" compCLFversion="3.0">\n'
            '<LUT1D inBitDepth="16f" outBitDepth="16f" halfDomain="true">\n'
            f'<Array dim="65536 3">\n{body}\n</Array>\n</LUT1D>\n</ProcessList>\n')


def _clf(*ops):
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<ProcessList id="p" compCLFversion="3.0">\n' + "".join(ops)
            + '</ProcessList>\n')


_LOG = ('<Log inBitDepth="32f" outBitDepth="32f" style="linToLog"><LogParams base="2" linSideSlope="1" '
        'linSideOffset="{offset}" logSideSlope="0.1" logSideOffset="0.8"/></Log>\n')
_MATRIX = ('<Matrix inBitDepth="32f" outBitDepth="32f"><Array dim="3 3">0.8 0.1 0.1 0.1 0.8 0.1 0.05 0.05 0.9'
           '</Array></Matrix>\n')
_SHAPER = np.linspace(0.0, 1.0, 64) ** 0.45
LUT_KINDS = {
    # a 1D .cube on a domain beyond [0, 1] (Iridas, TITLE): a matrix and a 1D LUT in OpenColorIO
    "1d_domain.cube": 'TITLE "1D on a domain"\nLUT_1D_SIZE 5\nDOMAIN_MIN -0.1 -0.1 -0.1\nDOMAIN_MAX 1.2 1.2 1.2\n'
                      + "".join(f"{v:.7f} {v * v:.7f} {v ** 0.5:.7f}\n" for v in np.linspace(0, 1, 5)),
    "gamma.spi1d": "Version 1\nFrom 0.0 1.0\nLength 1024\nComponents 1\n{\n"
                   + "".join(f" {v:.8f}\n" for v in np.linspace(0, 1, 1024) ** (1 / 2.2)) + "}\n",
    "grade.cc": '<ColorCorrection id="grade"><SOPNode><Slope>1.3 1 0.8</Slope><Offset>0.0 0.02 0.01</Offset>'
                '<Power>0.6 1.4 2.2</Power></SOPNode><SatNode><Saturation>1.4</Saturation></SatNode>'
                '</ColorCorrection>',
    # DaVinci Resolve's layout: a TITLE, a 1D shaper and a 3D table in one file
    "resolve.cube": 'TITLE "Resolve shaper"\nLUT_1D_SIZE 64\nLUT_1D_INPUT_RANGE 0 1\nLUT_3D_SIZE 9\n'
                    'LUT_3D_INPUT_RANGE 0 1\n' + "".join(f"{v:.7f} {v:.7f} {v:.7f}\n" for v in _SHAPER)
                    + _rows(_mixing_table(9)),
    # Resolve's layout with one table: a 1D curve on an input range, a 3D table on one
    "resolve_1d.cube": 'TITLE "Resolve 1D"\nLUT_1D_SIZE 32\nLUT_1D_INPUT_RANGE 0 1\n'
                       + "".join(f"{v:.7f} {v ** 1.2:.7f} {v ** 0.8:.7f}\n" for v in np.linspace(0, 1, 32)),
    "resolve_3d.cube": 'TITLE "Resolve 3D"\nLUT_3D_SIZE 9\nLUT_3D_INPUT_RANGE 0 1\n' + _rows(_mixing_table(9)),
    "domain.cube": 'LUT_3D_SIZE 8\nDOMAIN_MIN -0.25 -0.25 -0.25\nDOMAIN_MAX 1.5 1.5 1.5\n'
                   + _rows(_mixing_table(8, -0.25, 1.5)),
    "half_identity.clf": _half_clf(lambda x: x),
    "half_gamma.clf": _half_clf(lambda x: np.abs(x) ** (1 / 2.2) * np.sign(x)),
    "log_matrix.clf": _clf(_LOG.format(offset=0.01), _MATRIX),
}


def _ocio_apply(ociomod, path, rgb):
    ocio = ociomod.module()
    cpu = ocio.Config.CreateRaw().getProcessor(ocio.FileTransform(src=str(path), interpolation=ocio.INTERP_LINEAR))
    out = np.ascontiguousarray(rgb, dtype=np.float32).reshape(-1, 3).copy()
    cpu.getDefaultCPUProcessor().applyRGB(out)
    return out.reshape(np.shape(rgb)).astype(np.float64)


def _test_image():
    """64 x 64 display colours: a grey ramp, a ramp near black, each channel alone, and random colours."""
    display = RNG.random((64, 64, 3))
    display[0] = np.linspace(0.0, 1.0, 64)[:, None]
    display[1] = np.geomspace(1e-4, 0.05, 64)[:, None]
    for c in range(3):
        display[2 + c] = 0.5
        display[2 + c, :, c] = np.linspace(0.0, 1.0, 64)
    return display


@pytest.mark.parametrize("name", list(LUT_KINDS))
def test_each_lut_file_kind_grades_as_opencolorio_applies_it(fresh, applying, registry, recipe_module, ociomod,
                                                            tmp_path, name):
    """Each kind of file through the compositor group (its 1D part as the Shaper, its 3D part on its own lattice)
    matches OpenColorIO applying the file itself to the same display colours within 1/1023."""
    path = tmp_path / name
    path.write_text(LUT_KINDS[name])
    parts = recipe_module.read_parts(str(path))
    display = _test_image()
    if not name.startswith("resolve"):  # OpenColorIO's Resolve reader refuses the TITLE Resolve writes
        expected = _ocio_apply(ociomod, path, display)
        assert np.abs(parts.apply(display) - expected).max() <= 1 / 1023
    else:
        plain = tmp_path / "plain.cube"
        plain.write_text("".join(line for line in LUT_KINDS[name].splitlines(True) if not line.startswith("TITLE")))
        expected = _ocio_apply(ociomod, plain, display)
    _image_scene(fresh, display, tmp_path)
    graded = _grade(fresh, applying, registry, {"lut": str(path), "contribution": 1.0})
    expected = np.clip(expected, 0.0, None)  # _linear_to_display reads negative display values back as 0
    error = np.abs(graded - expected).max()
    print(f"{name}: ops {parts.ops}, shaper {parts.shaper.shape[0]} (power {parts.power:g}), lattice "
          f"{parts.table.shape[0]}³; read {parts.error * 1023:.3f}/1023, compositor {error * 1023:.3f}/1023")
    assert error <= 1 / 1023
    assert np.abs(expected - display).max() > 0.01 or name == "half_identity.clf"


@pytest.mark.parametrize("name, body, fault", [
    ("steep.clf", _clf(_MATRIX, _LOG.format(offset=1e-5), _MATRIX),
     r"^steep\.clf: its Matrix, LogAffine op\(s\) cannot be applied here within 1/1023 of OpenColorIO"),
    ("inf_inside.clf", _half_clf(lambda x: np.where((x > 0.4) & (x < 0.6), np.inf, x)),
     r"^inf_inside\.clf: the LUT gives a value that is not a finite number over \[0, 1\]"),
])
def test_a_file_no_lookup_applies_exactly_is_refused_naming_it_and_nothing_changes(fresh, applying, registry,
                                                                                   tmp_path, name, body, fault):
    path = tmp_path / name
    path.write_text(body)
    recipe = registry.get("lut_grading")
    before = (len(bpy.data.images), len(bpy.data.node_groups))
    with pytest.raises(registry.RecipeError, match=fault) as refused:
        applying.apply_recipe(recipe, fresh, [], recipe.resolve({"lut": str(path)}))
    assert "\n" not in str(refused.value)
    assert (len(bpy.data.images), len(bpy.data.node_groups)) == before
    assert helpers.compat.compositor_tree(fresh) is None
