"""The gallery's images from scripts/build_demos.py, on synthetic tiles (no rendering): the contact sheet's grid
and the committed per-recipe pictures."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import OpenImageIO as oiio
import pytest

import build_demos

W, H = 64, 36


def _tiles(tmp_path, count, channels=3):
    """``count`` tiles (recipe, caption, path) of W x H, each one flat colour of its own."""
    tiles, colours = [], []
    for i in range(count):
        colour = (0.2 + 0.6 * (i % 4) / 3, 0.2 + 0.6 * (i // 4 % 4) / 3, 0.9 - 0.05 * (i // 16))
        buf = oiio.ImageBuf(oiio.ImageSpec(W, H, channels, oiio.UINT8))
        oiio.ImageBufAlgo.fill(buf, colour + (1.0,) * (channels - 3))
        path = tmp_path / f"tile{i}.png"
        assert buf.write(str(path))
        recipe = SimpleNamespace(id=f"recipe_{i // 2}", title=f"Recipe {i // 2}")
        tiles.append((recipe, ("EEVEE", "Cycles")[i % 2], path))
        colours.append(colour)
    return tiles, colours


def _pixels(path):
    return oiio.ImageBuf(str(path)).get_pixels(oiio.FLOAT)


@pytest.mark.parametrize("count", [1, 2, 7, 40, 41])
def test_contact_sheet_is_a_grid_without_empty_cells(tmp_path, count):
    tiles, colours = _tiles(tmp_path, count, channels=4 if count == 7 else 3)
    sheet = tmp_path / "sheet.png"
    width, height = build_demos.contact_sheet(tiles, sheet)
    cell_h = H + build_demos.LABEL_HEIGHT
    columns = build_demos.sheet_columns(count, W, cell_h)
    rows = -(-count // columns)
    assert (width, height) == (columns * W, rows * cell_h)
    assert rows * columns - count < columns  # only the last row has empty cells
    if count > 2:  # near square: neither side more than twice the other
        assert 0.5 <= width / height <= 2
    pixels = _pixels(sheet)
    assert pixels.shape == (height, width, 3)
    background = np.array(build_demos.BACKGROUND)
    for cell in range(rows * columns):
        x, y = cell % columns * W, cell // columns * cell_h
        picture = pixels[y:y + H, x:x + W]
        expected = np.array(colours[cell]) if cell < count else background
        assert np.abs(picture - expected).max() < 0.01, f"cell {cell} of {count}"
        label = pixels[y + H:y + cell_h, x:x + W]
        assert np.abs(label - background).max(axis=2).min() < 0.01  # the label strip is not the picture


def test_contact_sheet_columns():
    # the full gallery: 41 tiles of 640 x 360 with their labels -> 5 columns, 9 rows (3200 x 3492)
    assert build_demos.sheet_columns(41, 640, 360 + build_demos.LABEL_HEIGHT) == 5
    assert build_demos.sheet_columns(1, 640, 388) == 1
    assert build_demos.sheet_columns(4, 100, 100) == 2


def test_gallery_picture_is_the_engines_side_by_side(tmp_path):
    tiles, colours = _tiles(tmp_path, 3, channels=4)
    out = tmp_path / "gallery" / "recipe.jpg"
    size = build_demos.gallery_picture(tiles, out, size=(2 * W, 2 * H))  # scaled up to the gallery's size
    assert size == out.stat().st_size < 1_000_000
    assert out.read_bytes()[:3] == b"\xff\xd8\xff"  # a JPEG
    pixels = _pixels(out)
    assert pixels.shape == (2 * H + build_demos.GALLERY_LABEL_HEIGHT, 3 * 2 * W, 3)
    for i, colour in enumerate(colours):  # JPEG: compared inside each picture, away from its edges
        inner = pixels[8:2 * H - 8, i * 2 * W + 8:(i + 1) * 2 * W - 8]
        assert np.abs(inner - np.array(colour)).max() < 0.05, f"picture {i}"


@pytest.mark.parametrize("args, message", [
    (["--gallery-size", "nanxinf"], "--gallery-size must be WxH"),
    (["--gallery-size", "0x360"], "--gallery-size must be WxH"),
    (["--gallery-size", "640"], "--gallery-size must be WxH"),
    (["--resolution=-1x5"], "--resolution must be WxH"),
    (["--columns", "0"], "--columns must be at least 1"),
    (["--process-memory", "0"], "--process-memory must be at least 1"),
    (["--process-memory", "-5"], "--process-memory must be at least 1"),
    (["--process-memory", "nan"], "invalid int value"),
    (["--process-memory", "inf"], "invalid int value"),
    (["--process-memory", "1.5"], "invalid int value"),
    (["--columns", "two"], "invalid int value"),
    (["--recipes", "nope"], "unknown recipe 'nope'"),
])
def test_bad_options_are_refused_with_a_message_before_anything_is_built(registry, args, message):
    with pytest.raises(build_demos.ArgumentError) as refused:  # main says it in one line, exit 2
        build_demos.parse(args, registry)
    assert message in str(refused.value)


def _picture(value=0.3, h=72, w=128):
    """A picture with a soft gradient (not flat) around ``value``."""
    ramp = np.linspace(-0.1, 0.1, w)[None, :, None]
    return np.clip(np.full((h, w, 3), value) + ramp, 0, 1)


def test_a_good_picture_has_no_problems():
    assert build_demos.problems(_picture(), "toon_simple") == []
    dark = np.zeros((72, 128, 3))
    dark[20:50, 30:100] = 0.8  # a subject inside the frame, on black
    assert build_demos.problems(dark, "particles") == []


def test_a_flat_picture_is_flat():
    assert build_demos.problems(np.full((72, 128, 3), 0.4), "toon_simple")[0].startswith("flat")


def test_a_clipped_picture_is_clipped():
    rgb = _picture()
    rgb[:10] = 1.0  # 14 % white
    assert [p for p in build_demos.problems(rgb, "toon_simple") if p.startswith("clipped (14%")]
    rgb[:3] = 1.0
    rgb[3:10] = 0.9
    assert build_demos.problems(rgb, "toon_simple") == []  # 4 %: highlights, not clipping


def test_a_subject_cut_by_the_frame_is_found_where_it_should_be_whole():
    rgb = np.zeros((72, 128, 3))
    rgb[0:40, 30:60] = 0.8  # runs off the top: 30 lit pixels in row 0
    assert build_demos.problems(rgb, "particles") == ["cut by the frame (lit edge pixels: top 30)"]
    assert build_demos.problems(rgb, "toon_simple") == []  # a ground may run out of the frame


def test_engine_difference_is_per_block():
    a = _picture()
    assert build_demos.engine_difference(a, a) == (0.0, 0.0)
    b = a.copy()
    b[:8, :8] += 0.3  # one block of 16 x 9 brighter by 0.3: mean 0.3 / 144
    mean, largest = build_demos.engine_difference(a, b)
    assert largest == pytest.approx(0.3) and mean == pytest.approx(0.3 / 144)
    assert not build_demos.engines_agree((mean, largest))  # one block far off is a difference
    assert build_demos.engines_agree(build_demos.engine_difference(a, a + 0.03))
    assert not build_demos.engines_agree(build_demos.engine_difference(a, a + 0.05))


def test_a_demo_where_an_engine_cannot_agree_has_its_own_bound():
    a = _picture()
    difference = build_demos.engine_difference(a, a + 0.06)
    assert not build_demos.engines_agree(difference, "toon_simple")
    assert build_demos.engines_agree(difference, "water")  # EEVEE's blended surfaces: probes only
    assert not build_demos.engines_agree(build_demos.engine_difference(a, a + 0.2), "water")


def test_the_shadow_pool_grows_with_the_render_and_stops_at_the_largest_blender_offers():
    import bpy

    scene = bpy.context.scene
    choices = sorted(int(i.identifier) for i in scene.eevee.bl_rna.properties["shadow_pool_size"].enum_items)
    assert build_demos.shadow_pool(scene, (640, 360)) == str(build_demos.SHADOW_POOL_MB) == "128"
    assert build_demos.shadow_pool(scene, (1280, 720)) == "256"  # four times the pixels: twice the pool
    assert build_demos.shadow_pool(scene, (700, 360)) == "256"  # a little over: the next choice up
    assert build_demos.shadow_pool(scene, (160, 90)) == str(build_demos.SHADOW_POOL_LEAST) == "64"  # not 32 (16 MB)
    assert build_demos.shadow_pool(scene, (64, 36)) == "64"
    assert build_demos.shadow_pool(scene, (64000, 36000)) == str(choices[-1])  # 12 GB wanted: the largest there is
    scene.eevee.shadow_pool_size = build_demos.shadow_pool(scene, (1280, 720))  # a choice Blender takes
    assert scene.eevee.shadow_pool_size == "256"


def test_the_simulation_peak_is_the_largest_its_progress_lines_report_and_the_output_passes_through():
    import io

    out = io.StringIO()
    peaks = build_demos.SimulationPeaks(out)
    print("       [1/250] frame 1: 2,000 boids, polarisation 0.10, 157 MB peak", file=peaks)
    print("       [2/250] frame 2: 2,000 boids, polarisation 0.11, 251 MB peak\n", file=peaks)
    print("       [3/250] frame 3: 2,000 boids, polarisation 0.12, 158 MB peak", file=peaks)
    print("saved demo.blend (3000 MB)", file=peaks)  # not a progress line
    assert peaks.peak == 251
    assert out.getvalue().count("MB peak") == 3 and out.getvalue().endswith("(3000 MB)\n")


def test_the_memory_figures_are_this_process_own():
    peak, now = build_demos.memory_mb()
    held = bytearray(200 * 2**20)  # touched: 200 MB more resident
    held[::4096] = b"\1" * len(held[::4096])
    peak_held, now_held = build_demos.memory_mb()
    assert now is None or now_held - now > 150
    assert peak_held >= max(peak, now_held or 0) - 1
    del held
    build_demos.release_memory()


# A stand-in for the gallery's Blender processes: builds its recipes in turn (argv: part file, memory stop, crash
# recipe, recipes), writing each one's line as build_part does; crashes (SIGSEGV) on the crash recipe and stops after
# ``stop`` demos as a process over --process-memory does.
_PROCESS = """
import json, os, signal, sys
part, stop, crash, *recipes = sys.argv[1:]
for n, recipe in enumerate(recipes):
    if recipe == crash:
        os.kill(os.getpid(), signal.SIGSEGV)
    with open(part, "a") as f:
        f.write(json.dumps({"recipe": recipe, "built": 0.5, "times": {"eevee": 1.0, "cycles": 2.0},
                            "difference": [0.01, 0.02], "found": [], "tiles": [["EEVEE", recipe + ".png"]],
                            "bytes": 1000, "peak": 900.0 + 10 * len(recipe), "simulation": 0.0}) + "\\n")
    if n + 1 == int(stop) and n + 1 < len(recipes):
        break
"""


def test_the_gallery_goes_on_in_a_new_process_after_one_crashes_or_holds_too_much(registry, capsys):
    import sys

    ids = ["toon_simple", "toon_ramp", "outline_hull", "outline_sobel", "decal"]
    args = build_demos.parse(["--recipes", ",".join(ids)], registry)
    calls = []

    def command(args, recipes, part, done, total):
        calls.append(([r.id for r in recipes], done, total))
        return [sys.executable, "-c", _PROCESS, str(part), "2", "toon_ramp", *(r.id for r in recipes)]

    table, tiles, failed, processes, largest, simulation = build_demos.build(args, command)
    assert failed == ["toon_ramp"]  # lost with the process it crashed, reported, and nothing else
    assert "the process building toon_ramp ended with -11" in capsys.readouterr().err
    assert [row[0] for row in table] == ["toon_simple", "outline_hull", "outline_sobel", "decal"]
    assert calls == [(ids, 0, 10), (ids[2:], 4, 10), (ids[4:], 8, 10)]  # after the crash; after two demos
    assert processes == 3 and largest == 900.0 + 10 * len("outline_sobel") and simulation == 0.0
    assert [(t[0].id, t[1], t[2].name) for t in tiles][-1] == ("decal", "EEVEE", "decal.png")
    assert "toon_ramp" not in build_demos.summary(table)
