"""Input files are read as their format allows and refused only where it does not: a .cube with a UTF-8 byte-order
mark or a Latin-1 TITLE is read as OpenColorIO reads it; a damaged number OpenColorIO would read as NaN
("nan00000") is refused naming its line in every text LUT format; a PNG or JPEG cut short is refused ("ends early")
by every image parameter and by the image loader, not loaded partly filled."""

from __future__ import annotations

import importlib

import bpy
import numpy as np
import OpenImageIO as oiio
import pytest

from conftest import MODULE


def _cube(size=2, title="Identity", prefix=b"", encoding="utf-8") -> bytes:
    rows = [f"{r / (size - 1):.6f} {g / (size - 1):.6f} {b / (size - 1):.6f}"
            for b in range(size) for g in range(size) for r in range(size)]
    text = f'TITLE "{title}"\nLUT_3D_SIZE {size}\n' + "\n".join(rows) + "\n"
    return prefix + text.encode(encoding)


@pytest.mark.parametrize("case", ["bom", "latin-1 title", "bom and latin-1 title"])
def test_a_cube_with_a_bom_or_a_latin_1_title_is_read_as_opencolorio_reads_it(lutmod, ociomod, tmp_path, case):
    plain = tmp_path / "plain.cube"
    plain.write_bytes(_cube())
    odd = tmp_path / "odd.cube"
    odd.write_bytes(_cube(title="Café grade" if "latin" in case else "Identity",
                          prefix=b"\xef\xbb\xbf" if "bom" in case else b"",
                          encoding="latin-1" if "latin" in case else "utf-8"))
    assert lutmod.check_cube(str(odd)) == 2
    assert np.array_equal(ociomod.read(str(odd)), ociomod.read(str(plain)))


# One line of table numbers in each text format the number check reads, with the damaged word in it.
DAMAGED = {".cube": "LUT_3D_SIZE 2\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 {bad}\n0 1 1\n1 1 1\n",
           ".csp": "CSPLUTV100\n3D\n\n2\n0.0 1.0\n2\n0.0 1.0\n2\n0.0 1.0\n\n2 2 2\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n"
                   "0 0 1\n1 0 {bad}\n0 1 1\n1 1 1\n",
           ".spi3d": "SPILUT 1.0\n3 3\n2 2 2\n0 0 0 0 0 0\n1 0 0 1 0 {bad}\n",
           ".3dl": "0 1023\n0 0 0\n4095 {bad} 0\n"}


@pytest.mark.parametrize("ext", sorted(DAMAGED))
@pytest.mark.parametrize("bad", ["nan00000", "-nan0", "inf0", "1.#QNAN0", "NaN"])
def test_a_damaged_number_is_refused_naming_its_line(lutmod, tmp_path, ext, bad):
    path = tmp_path / f"damaged{ext}"
    text = DAMAGED[ext].format(bad=bad)
    path.write_text(text)
    line = next(i for i, row in enumerate(text.splitlines(), 1) if bad in row)
    check = lutmod.check_cube if ext == ".cube" else lutmod.check_numbers
    with pytest.raises(lutmod.LUTError, match=f"line {line}"):
        check(str(path))


def test_words_that_start_like_a_non_finite_number_are_words(lutmod, tmp_path):
    path = tmp_path / "titled.csp"
    path.write_text("CSPLUTV100\n3D\n\nBEGIN METADATA\nInfo\nnancy\nEND METADATA\n")
    lutmod.check_numbers(str(path))  # no line of numbers holds a non-finite one


def _image(path, width=64, height=16):
    rgb = np.random.default_rng(0).random((height, width, 3)).astype(np.float32)
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(width, height, 3, "uint8"))
    out.write_image(rgb)
    out.close()
    return path


def _cut(path, keep=0.6):
    data = path.read_bytes()
    path.write_bytes(data[:int(len(data) * keep)])
    return path


@pytest.mark.parametrize("ext", [".png", ".jpg"])
def test_an_image_cut_short_is_refused_by_every_image_parameter(source, tmp_path, ext):
    whole = _image(tmp_path / f"whole{ext}")
    cut = _cut(_image(tmp_path / f"cut{ext}"))
    params = [(r.id, p) for r in source.recipes() for p in r.params
              if p.type == "PATH" and not p.output and ext in p.extensions]
    assert params, f"no recipe parameter reads {ext}"
    for recipe_id, p in params:
        assert p.coerce(str(whole)) == str(whole)
        with pytest.raises(ValueError, match="ends early"):
            p.coerce(str(cut))


def test_the_image_loader_refuses_an_image_cut_short_and_keeps_nothing(urp, fresh, tmp_path):
    shading = importlib.import_module(f"{MODULE}.addon.shading")
    registry = importlib.import_module(f"{MODULE}.addon.registry")
    cut = _cut(_image(tmp_path / "strip.png", 256, 16))
    images = len(bpy.data.images)
    with pytest.raises(registry.ParamError, match="ends early"):
        shading.load_image(str(cut))
    assert len(bpy.data.images) == images
