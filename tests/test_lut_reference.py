"""LUT files that read other files (CLF/CTF ``<Reference path="...">``), and Export LUT writing a file's 1D part as a
1D LUT before its 3D table: each checked against OpenColorIO applying the source file itself, within 1/1023.

The referencing files are written here, beside the files they reference; OpenColorIO's own reading of them (the
oracle) is given the top file's folder as its search path. The grades run the compositor on an image, no engine.
"""

import importlib
import os

import bpy
import numpy as np
import pytest

import fingerprint
import helpers
from test_lut import LUT_KINDS, _grade, _image_scene, _mixing_table, _rows, _test_image

_REFERENCE = '<Reference inBitDepth="32f" outBitDepth="32f" path="{}"/>\n'


@pytest.fixture(scope="module")
def recipe_module(urp):
    return importlib.import_module(urp.__name__ + ".addon.impl.lut")


def _clf(*ops):
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<ProcessList id="r" compCLFversion="3.0">\n' + "".join(ops)
            + "</ProcessList>\n")


def _references(*paths):
    return _clf(*(_REFERENCE.format(p) for p in paths))


def _one_d(size=33):
    x = np.linspace(0.0, 1.0, size)
    return f"LUT_1D_SIZE {size}\n" + "".join(f"{v ** 0.6:.7f} {v ** 1.3:.7f} {v ** 0.9:.7f}\n" for v in x)


def _three_d(size=9):
    return f"LUT_3D_SIZE {size}\n" + _rows(_mixing_table(size))


def _ocio_apply(ociomod, path, rgb):
    """OpenColorIO applying the file, a relative reference found on the file's folder as the search path."""
    ocio = ociomod.module()
    config = ocio.Config.CreateRaw()
    config.setSearchPath(os.path.dirname(str(path)))
    cpu = config.getProcessor(ocio.FileTransform(src=str(path), interpolation=ocio.INTERP_LINEAR))
    out = np.ascontiguousarray(rgb, dtype=np.float32).reshape(-1, 3).copy()
    cpu.getDefaultCPUProcessor().applyRGB(out)
    return out.reshape(np.shape(rgb)).astype(np.float64)


def _files(tmp_path, case):
    """The files of one case; returns the top file and every file it reads."""
    (tmp_path / "luts").mkdir()
    (tmp_path / "shaper.cube").write_text(_one_d())
    (tmp_path / "luts" / "table.cube").write_text(_three_d())
    if case == "cube":  # a CLF referencing a 1D and a 3D .cube (one in a subfolder, with a basePath: ignored)
        top = tmp_path / "grade.clf"
        body = _references("shaper.cube", "luts/table.cube")
        top.write_text(body.replace('path="luts', 'basePath="Shared" path="luts'))
        return top, [top, tmp_path / "shaper.cube", tmp_path / "luts" / "table.cube"]
    # a CLF referencing a CLF that references the .cube files, and a matrix of its own after them
    (tmp_path / "inner.clf").write_text(_references("shaper.cube", "luts/table.cube"))
    matrix = ('<Matrix inBitDepth="32f" outBitDepth="32f"><Array dim="3 3">0.9 0.05 0.05 0.05 0.9 0.05 0 0.1 0.9'
              "</Array></Matrix>\n")
    top = tmp_path / "outer.clf"
    top.write_text(_clf(_REFERENCE.format("inner.clf"), matrix))
    return top, [top, tmp_path / "inner.clf", tmp_path / "shaper.cube", tmp_path / "luts" / "table.cube"]


@pytest.mark.parametrize("case", ["cube", "clf"])
def test_a_referencing_clf_grades_as_opencolorio_applies_it(fresh, applying, registry, recipe_module, ociomod,
                                                          tmp_path, case, monkeypatch):
    top, inputs = _files(tmp_path, case)
    monkeypatch.chdir(tmp_path / "luts")  # relative paths are the file's folder's, not the working folder's
    assert sorted(map(os.path.realpath, recipe_module.input_files(str(top)))) == sorted(
        os.path.realpath(p) for p in inputs)
    parts = recipe_module.read_parts(str(top))
    assert "Lut1D" in parts.ops and "Lut3D" in parts.ops
    display = _test_image()
    expected = _ocio_apply(ociomod, top, display)
    assert np.abs(parts.apply(display) - expected).max() <= 1 / 1023
    _image_scene(fresh, display, tmp_path)
    graded = _grade(fresh, applying, registry, {"lut": str(top), "contribution": 1.0})
    error = np.abs(graded - np.clip(expected, 0.0, None)).max()
    print(f"{case}: ops {parts.ops}; compositor {error * 1023:.3f}/1023")
    assert error <= 1 / 1023
    assert np.abs(expected - display).max() > 0.05  # the references did grade


def test_a_changed_referenced_file_is_read_again(fresh, applying, registry, tmp_path):
    top, _ = _files(tmp_path, "cube")
    display = _test_image()[:8, :8]
    _image_scene(fresh, display, tmp_path)
    first = _grade(fresh, applying, registry, {"lut": str(top), "contribution": 1.0}, name="first")
    shaper = tmp_path / "shaper.cube"
    shaper.write_text(_one_d(17).replace("LUT_1D_SIZE 17\n0.0000000", "LUT_1D_SIZE 17\n0.2000000"))
    os.utime(shaper, ns=(os.stat(shaper).st_atime_ns, os.stat(shaper).st_mtime_ns + 10**9))
    second = _grade(fresh, applying, registry, {"lut": str(top), "contribution": 1.0}, name="second")
    assert np.abs(second - first).max() > 0.05


@pytest.mark.parametrize("body, fault", [
    (_references("gone.cube"),
     r'^top\.clf: <Reference path="gone\.cube"> names .*gone\.cube, which is not a file$'),
    (_clf('<Reference inBitDepth="32f" outBitDepth="32f" alias="look_a"/>\n'),
     r'^top\.clf: <Reference alias="look_a"> names a transform of an OpenColorIO config'),
    (_references("nested.clf"), r'^top\.clf: <Reference path="gone\.cube"> \(in nested\.clf\) names'),
    (_references("top.clf"), r"^top\.clf: <Reference> in top\.clf leads back to top\.clf: its references form a "
                             r"loop$"),
])
def test_a_reference_that_cannot_be_followed_is_refused_and_nothing_changes(fresh, applying, registry, tmp_path,
                                                                          body, fault):
    (tmp_path / "nested.clf").write_text(_references("gone.cube"))
    top = tmp_path / "top.clf"
    top.write_text(body)
    recipe = registry.get("lut_grading")
    before = fingerprint.take()
    with pytest.raises(registry.RecipeError, match=fault) as refused:
        applying.apply_recipe(recipe, fresh, [], recipe.resolve({"lut": str(top)}))
    assert "\n" not in str(refused.value)
    changed = fingerprint.diff(before, fingerprint.take())
    assert not changed, changed
    assert helpers.compat.compositor_tree(fresh) is None


def test_export_lut_never_writes_over_a_file_the_source_references(fresh, tmp_path):
    top, _ = _files(tmp_path, "clf")
    target = tmp_path / "luts" / "table.cube"
    before = target.read_bytes()
    with pytest.raises(RuntimeError, match="a file the Source file references"):
        bpy.ops.urp.export_lut(filepath=str(target), source=str(top))
    assert target.read_bytes() == before


# ------------------------------------------------------------------- Export LUT: a file's 1D part as a 1D LUT

def _ocio_points(ociomod, path):
    colours = ociomod.points()
    return colours, _ocio_apply(ociomod, path, colours)


def _error(ociomod, written, source):
    colours, expected = _ocio_points(ociomod, source)
    got = _ocio_apply(ociomod, written, colours)
    return float(np.max(np.abs(got - expected) / np.maximum(1.0, np.abs(expected))))


@pytest.mark.parametrize("name, ext", [("resolve.cube", "cube"), ("gamma.spi1d", "cube"), ("grade.cc", "clf"),
                                       ("log_matrix.clf", "ctf"), ("grade.clf", "cube")])
def test_export_lut_writes_a_1d_part_before_the_3d_table(fresh, recipe_module, ociomod, tmp_path, name, ext):
    """Exported with its 1D part as a 1D LUT, the file applies as the source does within 1/1023 over [0, 1];
    resampled on one lattice (the table Export LUT wrote before, in the same format) it did not."""
    if name == "grade.clf":
        source, _ = _files(tmp_path, "cube")
        plain = source
    else:
        source = tmp_path / name
        source.write_text(LUT_KINDS[name])
        plain = source
        if name.startswith("resolve"):  # OpenColorIO's Resolve reader refuses the TITLE Resolve writes
            plain = tmp_path / "plain.cube"
            plain.write_text("".join(line for line in LUT_KINDS[name].splitlines(True)
                                     if not line.startswith("TITLE")))
    shaped, lattice = tmp_path / f"shaped.{ext}", tmp_path / f"lattice.{ext}"
    assert bpy.ops.urp.export_lut(filepath=str(shaped), source=str(source), use_1d_part=True) == {"FINISHED"}
    # Off (the default: what game engines' .cube importers read), the same export is one 3D lattice.
    assert bpy.ops.urp.export_lut(filepath=str(lattice), source=str(source)) == {"FINISHED"}
    assert not any(word in lattice.read_text() for word in ("LUT_1D_SIZE", "<LUT1D"))
    text = shaped.read_text()
    words = ("LUT_1D_SIZE", "LUT_3D_SIZE") if ext == "cube" else ("<LUT1D", "<LUT3D")
    assert all(word in text for word in words)
    shaped_error, lattice_error = _error(ociomod, shaped, plain), _error(ociomod, lattice, plain)
    print(f"{name} -> .{ext}: 1D + 3D {shaped_error * 1023:.3f}/1023, one lattice {lattice_error * 1023:.2f}/1023")
    assert shaped_error <= 1 / 1023 < lattice_error


def test_export_lut_keeps_one_lattice_for_a_3d_only_file(fresh, ociomod, tmp_path):
    source = tmp_path / "table.cube"
    source.write_text(_three_d())
    written = tmp_path / "out.cube"
    assert bpy.ops.urp.export_lut(filepath=str(written), source=str(source), use_1d_part=True) == {"FINISHED"}
    text = written.read_text()
    assert "LUT_1D_SIZE" not in text and "LUT_3D_SIZE 9" in text
    assert _error(ociomod, written, source) <= 1e-5
