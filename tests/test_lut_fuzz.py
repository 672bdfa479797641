"""The LUT parsers under seeded mutation loops: .cube headers and tables, the number check of
the other text formats OpenColorIO reads, and strip images (texels set to NaN, inf or huge values; damaged bytes).
Every mutant must be read as a finite table or refused with one line naming the file (and the line, or the pixel),
with no other exception type escaping and no image left behind, quickly. The counts are printed (pytest -s)."""

import importlib
import math
import re
import time

import bpy
import numpy as np
import pytest

import helpers

HOSTILE = ["nan", "NaN", "-nan", "inf", "-inf", "+Infinity", "1e39", "-1e39", "3.4e38", "3.5e38", "1e309", "9" * 40,
           "1e-400", "-0", "0", "1", "2", "65", "66", "1.5", "-1", "1e10", "x", "", " ", "\n", "\t", "#", '"',
           "LUT_3D_SIZE", "LUT_1D_SIZE", "DOMAIN_MIN", "DOMAIN_MAX", "LUT_3D_INPUT_RANGE", "TITLE", "\x00", "\ufffd"]
FLOAT32_MAX = float(np.finfo(np.float32).max)
NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


@pytest.fixture(scope="module")
def recipe_module(urp):
    return importlib.import_module(urp.__name__ + ".addon.impl.lut")


def mutate(text: str, rng) -> str:
    """1-3 edits: characters deleted, a hostile token inserted or put in place of a character, a word replaced by
    one, a line deleted or repeated."""
    for _ in range(int(rng.integers(1, 4))):
        action = int(rng.integers(0, 6))
        token = HOSTILE[int(rng.integers(0, len(HOSTILE)))]
        if action < 3:
            chars = list(text)
            at = int(rng.integers(0, max(len(chars), 1)))
            if action == 0:
                chars[at:at + int(rng.integers(1, 6))] = []
            elif action == 1:
                chars[at:at] = list(token)
            else:
                chars[at:at + 1] = list(token)
            text = "".join(chars)
            continue
        lines = text.split("\n")
        row = int(rng.integers(0, len(lines)))
        if action == 3:
            words = lines[row].split(" ")
            words[int(rng.integers(0, len(words)))] = token
            lines[row] = " ".join(words)
        elif action == 4:
            del lines[row]
        else:
            lines.insert(row, lines[row])
        text = "\n".join(lines)
    return text


def _seed_cube(lutmod, size=3):
    rows = lutmod.look_table("NIGHT", size).transpose(2, 1, 0, 3).reshape(-1, 3)  # red fastest, as .cube rows go
    return (f'TITLE "night"\n# made for the fuzz\nLUT_3D_SIZE {size}\nDOMAIN_MIN 0 0 0\nDOMAIN_MAX 1 1 1\n'
            + "".join(" ".join(f"{v:.6f}" for v in row) + "\n" for row in rows))


def _one_line(exc, name):
    message = str(exc)
    assert "\n" not in message and name in message, message
    return message


def test_mutated_cube_files_pass_the_checker_only_with_finite_32_bit_numbers(lutmod, recipe_module, tmp_path):
    """check_cube (pure Python, before OpenColorIO) on 3000 mutants: each accepted file's table rows and headers
    are finite 32-bit numbers with a domain that is not empty; a sample of the accepted ones is then read whole
    (through OpenColorIO's child) as a finite table or refused with a RecipeError."""
    rng = np.random.default_rng(17)
    seed = _seed_cube(lutmod)
    counts = {"cases": 0, "accepted": 0, "refused": 0, "named_line": 0}
    accepted = []
    start = time.perf_counter()
    for case in range(3000):
        path = tmp_path / f"m{case}.cube"  # new names: overwriting a file flushes it on ext4
        text = mutate(seed, rng)
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        counts["cases"] += 1
        try:
            lutmod.check_cube(str(path))
        except lutmod.LUTError as exc:
            message = _one_line(exc, path.name)
            counts["refused"] += 1
            counts["named_line"] += ", line " in message
            continue
        counts["accepted"] += 1
        for line in text.splitlines():  # the oracle: what the checker let through holds only finite float32
            words = line.split()
            if words and all(NUMBER.fullmatch(w) for w in words):
                assert all(abs(float(w)) <= FLOAT32_MAX for w in words), line
            assert not (words and words[0].upper().startswith("DOMAIN") and any(w.lower().lstrip("+-") in ("nan", "inf", "infinity") for w in words)), line
        if len(accepted) < 12 and text != seed:
            accepted.append(text)
    elapsed = time.perf_counter() - start
    print(f"\n.cube checker: {counts} in {elapsed:.2f} s ({elapsed / counts['cases'] * 1e3:.2f} ms a case)")
    assert counts["refused"] > 1000 and counts["accepted"] > 50 and elapsed < 30
    read = refused = 0
    for i, text in enumerate(accepted):
        path = tmp_path / f"accepted{i}.cube"
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        try:
            table = recipe_module.read_table(str(path))
        except recipe_module.RecipeError as exc:
            _one_line(exc, path.name)
            refused += 1
            continue
        assert np.isfinite(table).all() and table.ndim == 4
        read += 1
    print(f".cube accepted by the checker, read whole: {read} read, {refused} refused by OpenColorIO")


@pytest.mark.parametrize("keyword, values", [
    ("LUT_3D_SIZE", ["inf", "nan", "-inf", "1e39", "1e400", "9" * 40, "1", "66", "2.5", "-3", "0x10", "1e10"]),
    ("DOMAIN_MAX", ["1 1 nan", "inf 1 1", "1e39 1 1", "0 0 0", "1 -1 1", "1 1", "1 1 1 1", "a b c"]),
    ("DOMAIN_MIN", ["1 1 1", "2 0 0", "-inf 0 0", "nan nan nan", "-1e39 0 0"]),
    ("LUT_3D_INPUT_RANGE", ["1 1", "1 0", "0 inf", "nan 1", "0", "0 1e39"]),
])
def test_each_hostile_cube_header_is_refused_naming_its_line(lutmod, recipe_module, tmp_path, keyword, values):
    """The hostile header values (LUT_3D_SIZE inf/nan/huge, empty or inverted domains, beyond float32), each
    refused naming the line through the recipe's reader, with no image made."""
    rows = "".join("0 0 0\n" for _ in range(8))
    images = len(bpy.data.images)
    for value in values:
        size = "" if keyword == "LUT_3D_SIZE" else "LUT_3D_SIZE 2\n"
        path = tmp_path / "header.cube"
        path.write_text(f"# hostile\n{size}{keyword} {value}\n{rows if size else ''}")
        with pytest.raises(recipe_module.RecipeError) as refused:
            recipe_module.read_table(str(path))
        line = 3 if size else 2
        assert _one_line(refused.value, "header.cube").startswith(f"header.cube, line {line}:"), refused.value
    assert len(bpy.data.images) == images


@pytest.mark.parametrize("name, body, fault", [
    ("empty.spi1d", "Version 1\nFrom 1.0 1.0\nLength 2\nComponents 1\n{\n 0\n 1\n}\n", "line 2: From needs its low end"),
    ("nan.spi1d", "Version 1\nFrom 0.0 1.0\nLength 2\nComponents 1\n{\n nan\n 1\n}\n", "line 6: not a finite number"),
    ("nan.spi3d", "SPILUT 1.0\n3 3\n2 2 2\n" + "0 0 0 nan 0 0\n" * 8, "line 4: not a finite number"),
    ("big.spi3d", "SPILUT 1.0\n3 3\n2 2 2\n" + "0 0 0 1e39 0 0\n" * 8, "line 4: not a finite 32-bit number"),
    ("inf.csp", "CSPLUTV100\n3D\n\n2\n0 1\n0 1\n2\n0 1\n0 1\n2\n0 1\n0 inf\n\n2 2 2\n" + "0 0 0\n" * 8,
     "line 12: not a finite number"),
])
def test_non_finite_numbers_in_other_formats_are_refused_naming_the_line(recipe_module, tmp_path, name, body, fault):
    """What OpenColorIO reads without a word (NaN read as 0, an empty From range grading all to 0)."""
    path = tmp_path / name
    path.write_text(body)
    with pytest.raises(recipe_module.RecipeError, match=f"^{re.escape(name)}, {fault}"):
        recipe_module.read_table(str(path))


def _seeds(ociomod, lutmod):
    """A valid file of every text format OpenColorIO writes here, and a 1D .spi1d."""
    table = lutmod.look_table("NIGHT", 3)
    files = {ext: ociomod.bake(table, ext) for ext in ("3dl", "csp", "spi3d", "cub", "clf", "itx")}
    files["spi1d"] = "Version 1\nFrom 0.0 1.0\nLength 4\nComponents 1\n{\n 0\n 0.2\n 0.6\n 1\n}\n"
    return files


def test_mutated_files_of_the_other_formats_pass_the_number_check_only_when_finite(ociomod, lutmod, tmp_path):
    """check_numbers on 300 mutants of each text format (60 of the long .cub): every line of numbers in an accepted file is finite and
    within float32, and every refusal names the file and the line."""
    rng = np.random.default_rng(23)
    totals = {}
    start = time.perf_counter()
    for ext, seed in _seeds(ociomod, lutmod).items():
        counts = totals[ext] = {"cases": 0, "accepted": 0, "refused": 0}
        for case in range(60 if ext == "cub" else 300):  # .cub: a 1024-entry shaper, 1061 lines a file
            path = tmp_path / f"m{case}.{ext}"
            text = mutate(seed, rng)
            path.write_text(text, encoding="utf-8", errors="surrogatepass")
            counts["cases"] += 1
            try:
                lutmod.check_numbers(str(path))
            except lutmod.LUTError as exc:
                assert re.search(r", line \d+: ", _one_line(exc, path.name)), exc
                counts["refused"] += 1
                continue
            counts["accepted"] += 1
            if "\x00" in text:
                continue  # not text: left to OpenColorIO's parser
            for line in text.splitlines():
                words = [w for w in re.split(r"[\s,;<>=\"'{}()\[\]]+", line) if w]
                if words and all(NUMBER.fullmatch(w) or w.lower().lstrip("+-") in ("nan", "inf", "infinity")
                                 for w in words):
                    assert all(NUMBER.fullmatch(w) and abs(float(w)) <= FLOAT32_MAX for w in words), line
    elapsed = time.perf_counter() - start
    cases = sum(c["cases"] for c in totals.values())
    print(f"\nnumber check: {totals} in {elapsed:.2f} s ({elapsed / cases * 1e3:.2f} ms a case)")
    assert all(c["refused"] > 5 and c["accepted"] > 20 for c in totals.values()) and elapsed < 30


def test_strip_images_with_nan_inf_or_huge_texels(fresh, lutmod, recipe_module, applying, registry, tmp_path):
    """60 float strips with 1-4 texels set to NaN, inf, -inf, 3e38 or out-of-[0, 1] values: refused exactly when
    one is not finite, naming that pixel (x from the left, y from the top), both when read and when applied (then
    nothing changes); the finite ones read as what the file holds."""
    rng = np.random.default_rng(29)
    specials = [math.nan, math.inf, -math.inf, 3e38, -3e38, -0.5, 2.0]
    recipe = registry.get("lut_grading")
    counts = {"cases": 0, "refused": 0, "read": 0}
    for case in range(60):
        strip = lutmod.neutral_strip(16)
        for _ in range(int(rng.integers(1, 5))):
            strip[int(rng.integers(0, 16)), int(rng.integers(0, 256)), int(rng.integers(0, 3))] = \
                specials[int(rng.integers(0, len(specials)))]
        path = tmp_path / f"strip{case}.exr"
        helpers.write_exr(path, strip[::-1])  # Blender's rows bottom first
        counts["cases"] += 1
        images = len(bpy.data.images)
        finite = np.isfinite(strip.astype(np.float32)).all()
        try:
            table = recipe_module.read_table(str(path))
        except recipe_module.RecipeError as exc:
            message = _one_line(exc, path.name)
            assert not finite, message
            x, y = (int(v) for v in re.search(r"pixel x (\d+), y (\d+) \(from the top left\)", message).groups())
            assert not np.isfinite(strip[15 - y, x]).all(), message
            counts["refused"] += 1
            if counts["refused"] <= 5:  # the recipe refuses it too, before any change
                with pytest.raises(registry.RecipeError, match=f"{path.name}: pixel x {x}, y {y}"):
                    applying.apply_recipe(recipe, fresh, [], recipe.resolve({"lut": str(path)}))
                assert helpers_compositor(fresh) is None
        else:
            assert finite
            assert np.array_equal(table, lutmod.strip_to_table(strip.astype(np.float32).astype(np.float64)))
            counts["read"] += 1
        assert len(bpy.data.images) == images
    print(f"\nstrip texels: {counts}")
    assert counts["refused"] > 20 and counts["read"] > 5


def helpers_compositor(scene):
    import helpers

    return helpers.compat.compositor_tree(scene)


@pytest.mark.parametrize("ext", ["exr", "png"])
def test_strip_files_with_damaged_bytes_are_read_or_refused(fresh, lutmod, recipe_module, tmp_path, ext):
    """80 byte-level mutants of a valid strip file (bytes flipped, cut, repeated): a finite table or a RecipeError
    naming the file, never another exception, never an image left in the file."""
    rng = np.random.default_rng(31)
    seed = tmp_path / f"seed.{ext}"
    recipe_module.export_lut(str(seed), lutmod.look_table("NIGHT", 16))
    data = seed.read_bytes()
    counts = {"cases": 0, "read": 0, "refused": 0}
    images = len(bpy.data.images)
    start = time.perf_counter()
    for case in range(80):
        mutant = bytearray(data)
        for _ in range(int(rng.integers(1, 6))):
            at = int(rng.integers(0, len(mutant)))
            action = int(rng.integers(0, 3))
            if action == 0:
                mutant[at] ^= 1 << int(rng.integers(0, 8))
            elif action == 1:
                del mutant[at:at + int(rng.integers(1, 64))]
            else:
                mutant[at:at] = mutant[at:at + int(rng.integers(1, 64))]
        path = tmp_path / f"b{case}.{ext}"
        path.write_bytes(bytes(mutant))
        counts["cases"] += 1
        try:
            table = recipe_module.read_table(str(path))
        except recipe_module.RecipeError as exc:
            _one_line(exc, path.name)
            counts["refused"] += 1
        else:
            assert np.isfinite(table).all() and table.shape == (16, 16, 16, 3)
            counts["read"] += 1
        assert len(bpy.data.images) == images
    elapsed = time.perf_counter() - start
    print(f"\n.{ext} strip bytes: {counts} in {elapsed:.2f} s")
    assert counts["refused"] > 0 and elapsed < 60


def test_script_functions_refuse_bad_arguments_in_one_line(fresh, recipe_module, lutmod, tmp_path):
    """read_table and export_lut as a script calls them: no path, a folder, a table of words or the wrong shape."""
    images = len(bpy.data.images)
    for call, fault in [(lambda: recipe_module.read_table(None), "a LUT file's path, not None"),
                        (lambda: recipe_module.read_table(str(tmp_path)), "no LUT file at"),
                        (lambda: recipe_module.export_lut(str(tmp_path / "a.cube"), "abc"), "table of numbers"),
                        (lambda: recipe_module.export_lut(str(tmp_path / "a.png"), np.zeros((4, 4, 3))),
                         r"shape \(N, N, N, 3\)"),
                        (lambda: recipe_module.export_lut(str(tmp_path / "a.exr"), np.full((4, 4, 4, 3), np.inf)),
                         "not finite numbers")]:
        with pytest.raises(recipe_module.RecipeError, match=fault) as refused:
            call()
        assert "\n" not in str(refused.value)
    assert list(tmp_path.iterdir()) == [] and len(bpy.data.images) == images
