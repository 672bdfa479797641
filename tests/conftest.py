"""Test harness: build the extension zip, install it like a user into a sandboxed user folder, test that copy.

BLENDER_USER_RESOURCES must point at the sandbox before bpy is imported, so this runs at import time.
"""

from __future__ import annotations

import atexit
import importlib
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
PKG_ID = "urp_cookbook"
MODULE = f"bl_ext.user_default.{PKG_ID}"

_SANDBOX = tempfile.mkdtemp(prefix="urp_user_")
# The installed extension with its numba wheels is about 300 MB: removed when the run ends, whatever happened.
atexit.register(shutil.rmtree, _SANDBOX, ignore_errors=True)
os.environ["BLENDER_USER_RESOURCES"] = _SANDBOX

import bpy  # noqa: E402

sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "scripts"))

import _package  # noqa: E402


def source_package():
    """The repository's own package (``urp_cookbook``, not the installed copy): its registry and specs load
    without building or installing anything, for the pure-Python tier and for parametrising over recipes."""
    from importlib import import_module

    pkg = _package.load()
    import_module(f"{pkg.__name__}.addon").load()
    return pkg


def bake_folder(name: str) -> str:
    """The folder a simulation system named ``name`` bakes into, under urp_bake/ (addon/sim/staging.py)."""
    from importlib import import_module

    return import_module(f"{source_package().__name__}.addon.sim.staging").folder_name(name)


def _source_registry():
    from importlib import import_module

    return import_module(f"{source_package().__name__}.addon.registry")


# Every (recipe, engine) the registry lists: tests parametrised over these need no edit for a new recipe.
RECIPE_IDS = [r.id for r in _source_registry().recipes()]
RECIPE_ENGINES = [(r.id, e) for r in _source_registry().recipes() for e in r.engines]


def blender_ext_cli() -> pathlib.Path:
    return pathlib.Path(bpy.utils.system_resource("SCRIPTS")) / "addons_core" / "bl_pkg" / "cli" / "blender_ext.py"


@pytest.fixture(scope="session")
def extension_zip(tmp_path_factory) -> pathlib.Path:
    """The zip a user of this platform downloads: built by scripts/build_extension.py with its numba wheels, once
    per run: the suite's processes (pytest-xdist's workers, scripts/suite.sh) share the folder above their own
    temporary folders, and the first to get there builds it while the others wait on the lock."""
    import fcntl

    shared = tmp_path_factory.getbasetemp()
    shared = shared.parent if os.environ.get("PYTEST_XDIST_WORKER") else shared
    out = shared / "dist"
    with open(shared / "dist.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes, also if the build fails
        if not (out / "built").exists():
            shutil.rmtree(out, ignore_errors=True)
            out.mkdir()
            run = subprocess.run([sys.executable, str(blender_ext_cli()), "validate", str(ROOT)],
                                 capture_output=True, text=True)
            assert run.returncode == 0, run.stdout + run.stderr
            run = subprocess.run([sys.executable, str(ROOT / "scripts" / "build_extension.py"), "--platforms",
                                  "current", "--output-dir", str(out)], capture_output=True, text=True)
            assert run.returncode == 0, run.stdout + run.stderr
            (out / "built").touch()
    (zip_path,) = out.glob(f"{PKG_ID}-*.zip")
    return zip_path


@pytest.fixture(scope="session")
def urp(extension_zip):
    """The installed and enabled add-on's package (bl_ext.user_default.urp_cookbook)."""
    bpy.ops.wm.read_homefile(use_empty=True)
    result = bpy.ops.extensions.package_install_files(
        filepath=str(extension_zip), repo="user_default", enable_on_install=True
    )
    assert result == {"FINISHED"}
    installed = pathlib.Path(_SANDBOX)
    assert any(installed.rglob("blender_manifest.toml")), "the zip did not land in the sandboxed user folder"
    module = importlib.import_module(MODULE)
    assert pathlib.Path(module.__file__).is_relative_to(installed), module.__file__
    return module


@pytest.fixture(scope="module")
def lutmod(urp):
    """The installed copy's LUT tables module (addon/color/lut.py)."""
    return importlib.import_module(urp.__name__ + ".addon.color.lut")


@pytest.fixture(scope="module")
def ociomod(urp):
    """The installed copy's OpenColorIO module (addon/color/ocio.py)."""
    return importlib.import_module(urp.__name__ + ".addon.color.ocio")


@pytest.fixture
def fresh(urp):
    """An empty file for each test, with the add-on still enabled (read_homefile keeps preferences)."""
    bpy.ops.wm.read_homefile(use_empty=True)
    yield bpy.context.scene


@pytest.fixture
def prefs(urp):
    """The add-on's preferences, the Bake Limit put back after the test."""
    found = importlib.import_module(f"{urp.__name__}.addon.preferences").preferences()
    assert found is not None, "the add-on is not enabled"
    before = found.bake_limit
    yield found
    found.bake_limit = before


@pytest.fixture(scope="session")
def source():
    """(registry, spec module loader) of the repository's package, without bpy and without installing."""
    from importlib import import_module

    pkg = source_package()
    return import_module(f"{pkg.__name__}.addon.registry")


@pytest.fixture(scope="session")
def registry(urp):
    return importlib.import_module(f"{MODULE}.addon.registry")


@pytest.fixture(scope="session")
def builder(urp):
    return importlib.import_module(f"{MODULE}.node_groups.builder")


@pytest.fixture(scope="session")
def applying(urp):
    """The installed add-on's ``addon.applying``: apply_recipe, build_demo, run_bake as a user's script calls them."""
    return importlib.import_module(f"{MODULE}.addon.applying")


@pytest.fixture(scope="session")
def stage(urp):
    return importlib.import_module(f"{MODULE}.addon.stage")


@pytest.fixture(scope="session")
def spec(urp):
    return importlib.import_module(f"{MODULE}.node_groups.spec")


# Test files run out of alphabetical order: the light-probe bakes first, while this process's EEVEE is fresh
# (twice in seven fresh-clone runs, llvmpipe crashed in the EEVEE render right after a probe bake late in the
# suite, never when run early or alone), and the kernel tests that load numba into this process last, so no
# EEVEE render shares the process with numba's LLVM beside Mesa's (the add-on runs its bakes in a process of
# their own for the same reason).
FIRST, LAST = ("test_probe_volume.py",), ("test_sim.py",)


# The fast tier (scripts/suite.sh --fast), the edit loop: the registry, docs, layout, paths, parsers, node building
# and the UI's drawing, no EEVEE. The whole suite still runs before a commit.
FAST = ("test_registry.py", "test_reference_values.py", "test_docs.py", "test_layout.py", "test_staging.py",
        "test_paths.py", "test_lut_fuzz.py", "test_builder.py", "test_ui.py", "test_bad_input.py",
        "test_input_files.py", "test_cli_strict.py")


def pytest_addoption(parser):
    parser.addoption("--fast", action="store_true", help="run only the fast tier (FAST in tests/conftest.py)")


def pytest_ignore_collect(collection_path, config):
    if (config.getoption("--fast") and collection_path.name.startswith("test_") and collection_path.suffix == ".py"
            and collection_path.name not in FAST):
        return True
    return None


def pytest_collection_modifyitems(session, config, items):
    items.sort(key=lambda item: -1 if item.path.name in FIRST else 1 if item.path.name in LAST else 0)
