"""The opt-in node group asset library, as a user meets it: the preference lists the library once and unlists it,
the library holds every recipe's groups as assets in their chapter's catalog, and a group dropped in from it is
the add-on's own and up to date."""

import importlib
import json
import os
import sys
import uuid

import addon_utils
import bpy
import pytest

from conftest import MODULE

NAME = "URP Cookbook"


def _assets():
    return importlib.import_module(f"{MODULE}.addon.assets")


def _prefs():
    return bpy.context.preferences.addons[MODULE].preferences


def _libraries():
    return bpy.context.preferences.filepaths.asset_libraries


def _ours(folder):
    return [lib for lib in _libraries() if os.path.realpath(lib.path) == os.path.realpath(folder)]


@pytest.fixture
def library(urp):
    """The preference switched on (the library built the first time); off again afterwards."""
    prefs = _prefs()
    prefs.use_asset_library = True
    yield _assets().folder(create=False)
    _prefs().use_asset_library = False


def _catalogs(folder) -> dict:
    """The catalog file as Blender reads it: catalog id -> path."""
    with open(os.path.join(folder, "blender_assets.cats.txt"), encoding="utf-8") as fh:
        lines = [line.strip() for line in fh if line.strip() and not line.startswith("#")]
    assert lines[0] == "VERSION 1", lines[:1]
    return {cid: path for cid, path, _simple in (line.split(":") for line in lines[1:])}


def _drawn(use_asset_library: bool) -> list:
    """What the add-on's preferences show, as (text, icon) of each label (the switch itself as its property)."""
    shown = []

    class Layout:
        def column(self, **_kw):
            return self

        def prop(self, _data, name, **_kw):
            shown.append((name, "PROP"))

        def label(self, text="", icon="NONE"):
            shown.append((text, icon))

    fake = type("Fake", (), {"layout": Layout(), "use_asset_library": use_asset_library})()
    type(_prefs()).draw(fake, bpy.context)
    return shown


def _append(folder, names, link=False):
    with bpy.data.libraries.load(os.path.join(folder, "urp_cookbook_node_groups.blend"), link=link) as (src, dst):
        missing = [n for n in names if n not in src.node_groups]
        dst.node_groups = list(names)
    assert not missing, missing
    return {g.name: g for g in dst.node_groups}


def test_switching_on_lists_the_library_once_and_off_unlists_it(library):
    (entry,) = _ours(library)
    assert entry.name == NAME
    # Dropped-in groups are appended (the file's own, for Update Node Groups); 5.2 and later default to Pack.
    assert entry.import_method in ("APPEND", "APPEND_REUSE")
    for name in ("urp_cookbook_node_groups.blend", "blender_assets.cats.txt"):
        assert os.path.getsize(os.path.join(library, name)) > 0, name
    assert _drawn(True) == [("bake_limit", "PROP"), ("use_asset_library", "PROP"), (f'{len(_assets().assets())} node groups in "{NAME}"',
                                                             "ASSET_MANAGER"), (library, "FILE_FOLDER")]
    _prefs().use_asset_library = True  # again: no second entry
    _prefs().use_asset_library = False
    assert not _ours(library)
    _prefs().use_asset_library = True
    assert len(_ours(library)) == 1


def test_every_recipe_group_is_an_asset_in_its_chapters_catalog(fresh, library, registry):
    catalogs = _catalogs(library)
    namespace = uuid.uuid5(uuid.NAMESPACE_URL, "urp-cookbook-for-blender/asset-catalogs")
    for cid, path in catalogs.items():  # ids derived from the path: the same in every build, on every machine
        assert cid == str(uuid.uuid5(namespace, path)), path
    with bpy.data.libraries.load(os.path.join(library, "urp_cookbook_node_groups.blend"), assets_only=True) as (src, _):
        listed = set(src.node_groups)
    wanted = {spec.name: (spec, recipe) for recipe in registry.recipes() for spec in recipe.groups()}
    assert listed == set(wanted)
    groups = _append(library, sorted(wanted))
    for name, (spec, recipe) in wanted.items():
        group, chapter = groups[name], recipe.chapter.split(" > ")[0]
        data = group.asset_data
        assert data is not None, f"{name} is no asset"
        assert catalogs[data.catalog_id] == f"{NAME}/{chapter}", name
        assert data.description == (spec.description or recipe.description)
        tags = {t.name for t in data.tags}
        assert {recipe.id, chapter} <= tags, (name, tags)
        if spec.tree_type == "GeometryNodeTree":
            assert group.is_modifier == spec.modifier, name
        assert tuple(group.preview.image_size) == (128, 128), name
        pixels = group.preview.image_pixels_float[:]
        assert len(set(pixels[::97])) > 3, f"{name}: a blank preview"


def test_a_group_appended_from_the_library_is_ours_and_current(fresh, library, registry, builder):
    operators = importlib.import_module(f"{MODULE}.addon.operators")
    specs = {s.name: s for r in registry.recipes() for s in r.groups()}
    names = ["URP Toon Simple", "URP Sobel Outline", "URP Grass Field"]  # a shader, compositor, geometry group
    groups = _append(library, names)
    for name in names:
        assert builder.find(specs[name]) == groups[name], name
        assert builder.status(groups[name], specs[name]) == "current", name
        assert builder.build(specs[name]) == groups[name]  # reused as it is, not rebuilt beside it
    assert not operators.stale_groups()
    count = len(bpy.data.node_groups)
    tree = groups["URP Toon Simple"]
    tree.nodes.remove(next(n for n in tree.nodes if n.bl_idname not in ("NodeFrame", "NodeGroupInput",
                                                                         "NodeGroupOutput")))  # an edit is noticed
    assert [(g.name, state) for g, _spec, state in operators.stale_groups()] == [("URP Toon Simple", "modified")]
    assert len(bpy.data.node_groups) == count


def test_a_linked_group_is_the_librarys_not_ours(fresh, library, builder, registry):
    spec = next(s for r in registry.recipes() for s in r.groups() if s.name == "URP Toon Ramp")
    group = _append(library, [spec.name], link=True)[spec.name]
    assert group.library is not None
    assert builder.find(spec) is None  # Update Node Groups leaves it to the library file


def test_the_preference_leaves_the_users_own_libraries_alone(urp, tmp_path):
    mine = _libraries().new(name=NAME, directory=str(tmp_path / "mine"))
    other = _libraries().new(name="Textures", directory=str(tmp_path / "textures"))
    try:
        _prefs().use_asset_library = True
        folder = _assets().folder(create=False)
        (entry,) = _ours(folder)
        assert entry.name != NAME  # Blender made the name unique; the user's keeps its own
        _prefs().use_asset_library = False
        assert not _ours(folder)
        assert [(lib.name, lib.path) for lib in _libraries() if lib.name in (NAME, "Textures")] == \
            [(NAME, str(tmp_path / "mine")), ("Textures", str(tmp_path / "textures"))]
    finally:
        _prefs().use_asset_library = False
        for lib in (mine, other):
            _libraries().remove(lib)


def test_disabling_the_addon_unlists_the_library_and_enabling_lists_it_again(library):
    # Without default_set the add-on's preferences stay, as when Blender quits and starts again.
    addon_utils.disable(MODULE)
    assert not _ours(library)
    addon_utils.enable(MODULE)
    assert _prefs().use_asset_library and len(_ours(library)) == 1
    addon_utils.disable(MODULE, default_set=True)  # the user turns the add-on off
    assert not _ours(library)
    addon_utils.enable(MODULE, default_set=True)
    assert not _prefs().use_asset_library and not _ours(library)


def test_a_library_from_another_version_is_rebuilt(library):
    stamp = os.path.join(library, "library.json")
    with open(stamp, "w", encoding="utf-8") as fh:
        json.dump({"format": 1, "blender": "4.2.0", "groups": {}}, fh)
    _prefs().use_asset_library = False
    _prefs().use_asset_library = True
    with open(stamp, encoding="utf-8") as fh:
        assert json.load(fh)["blender"] == bpy.app.version_string
    assert len(_ours(library)) == 1


def test_a_library_that_cannot_be_built_says_why_and_stays_off(library, monkeypatch):
    assets = _assets()
    preferences = importlib.import_module(f"{MODULE}.addon.preferences")
    _prefs().use_asset_library = False
    monkeypatch.setattr(assets, "is_current", lambda path: False)
    monkeypatch.setattr(assets, "_command", lambda path: [sys.executable, "-c", "raise SystemExit('no disk')"])
    _prefs().use_asset_library = True
    assert not _prefs().use_asset_library and not _ours(library)
    assert preferences._STATE["error"].startswith("Could not build the node group library")
    assert preferences._STATE["error"].endswith("no disk")
    assert _drawn(False) == [("bake_limit", "PROP"), ("use_asset_library", "PROP"), (preferences._STATE["error"], "ERROR")]
    monkeypatch.undo()
    _prefs().use_asset_library = True
    assert preferences._STATE["error"] == "" and len(_ours(library)) == 1
