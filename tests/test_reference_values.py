"""Pure-Python tier: docs/reference-values.md, the page the code cites for its Unity values, against the registry
and the code. Every recipe has a section and every parameter one row, in the registry's order; a Unity-sourced
value equals the default; a row marked ``differs:`` really differs; each constant equals the code's."""

from __future__ import annotations

import re
from importlib import import_module

import pytest

from conftest import RECIPE_IDS, ROOT

PAGE = ROOT / "docs" / "reference-values.md"
CONSTANTS = "Constants"
COLUMNS = ["parameter", "Unity name", "value", "source"]  # the Constants table: "name" first
# A number as the page writes it: 1000000, 1,000,000, 0.094, -0.5, 1e-6.
NUMBER = r"[-+]?(?:\d{1,3}(?:,\d{3})+|\d+)(?:\.\d+)?(?:[eE][-+]?\d+)?"
TOL = {"rel": 1e-6, "abs": 1e-12}


def read_page() -> dict[str, list[list[str]]]:
    """Section heading -> its table's rows (four cells each); the text around the tables is skipped."""
    sections: dict[str, list[list[str]]] = {}
    current = None
    for number, line in enumerate(PAGE.read_text(encoding="utf-8").splitlines(), 1):
        heading = re.match(r"^## (.+?)\s*$", line)
        if heading:
            current = heading.group(1)
            assert current not in sections, f"l. {number}: a second section {current}"
            sections[current] = []
            continue
        if current is None or not line.startswith("|"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        assert len(cells) == 4, f"l. {number}: {len(cells)} cells, not 4: {line}"
        if set("".join(cells)) <= set("-: "):
            continue  # the header's rule
        expected = (["name"] if current == CONSTANTS else COLUMNS[:1]) + COLUMNS[1:]
        if cells[0] == expected[0]:
            assert cells == expected, f"l. {number}: columns {cells}"
            continue
        sections[current].append(cells)
    return sections


def parse_value(text: str):
    """(kind, value) of a value cell, or None for '—'. Kinds: bool, number, srgb (a display colour), tuple, text."""
    if text == "—":
        return None
    if text in ("true", "false"):
        return "bool", text == "true"
    if m := re.fullmatch(r"#([0-9A-Fa-f]{6})", text):
        return "srgb", tuple(int(m.group(1)[i:i + 2], 16) / 255.0 for i in (0, 2, 4))
    if m := re.fullmatch(r"(sRGB )?\((.+)\)", text):
        items = [s.strip() for s in m.group(2).split(",")]
        assert all(re.fullmatch(NUMBER, s) for s in items), f"unreadable tuple {text!r}"
        return ("srgb" if m.group(1) else "tuple"), tuple(float(s) for s in items)
    if m := re.fullmatch(r"`([^`]+)`", text):
        return "text", m.group(1)
    if re.fullmatch(NUMBER, text):
        return "number", float(text.replace(",", ""))
    raise AssertionError(f"unreadable value {text!r}")


def _linear(parsed, spec):
    kind, value = parsed
    return spec.srgb_to_linear(value) if kind == "srgb" else value


def same(param, parsed, spec) -> bool:
    """Whether the page's value is the parameter's default; AssertionError where the value cannot be one of its
    type's (so a ``differs:`` row cannot pass by being unreadable)."""
    kind, value = parsed
    default, where = param.default, f"{param.id}: {kind} value {value!r} for a {param.type} parameter"
    if param.type == "BOOL":
        assert kind == "bool", where
        return value == default
    if param.type in ("INT", "FLOAT"):
        assert kind == "number", where
        if param.type == "INT":
            assert value == int(value), where
            return int(value) == default
        return value == pytest.approx(default, **TOL)
    if param.type in ("COLOR", "VECTOR"):
        assert kind in (("srgb", "tuple") if param.type == "COLOR" else ("tuple",)), where
        value = _linear(parsed, spec)
        assert len(value) == len(default), where
        return tuple(value) == pytest.approx(tuple(default), **TOL)
    if param.type == "ENUM":
        assert kind == "text", where
        ids = {cid: cid for cid, _label, _d in param.choices} | {label: cid for cid, label, _d in param.choices}
        assert value in ids, f"{where}: not a choice (id or label) of {[c[0] for c in param.choices]}"
        return ids[value] == default
    assert kind == "text", where
    return value == default


@pytest.fixture(scope="module")
def page():
    return read_page()


@pytest.fixture(scope="module")
def spec(source):
    return import_module(source.__name__.rpartition(".addon")[0] + ".node_groups.spec")


def test_every_recipe_has_a_section_in_the_registrys_order(source, page):
    assert [s for s in page if s != CONSTANTS] == RECIPE_IDS == [r.id for r in source.recipes()]
    assert list(page)[-1] == CONSTANTS


@pytest.mark.parametrize("recipe_id", RECIPE_IDS)
def test_every_parameter_has_one_row_in_order(source, page, recipe_id):
    rows = page[recipe_id]
    ids = []
    for cells in rows:
        m = re.fullmatch(r"`(\w+)`", cells[0])
        assert m, f"{recipe_id}: the first cell {cells[0]!r} is no `parameter`"
        ids.append(m.group(1))
    assert ids == [p.id for p in source.get(recipe_id).params]
    for cells in rows:
        assert cells[1] and cells[3], f"{recipe_id}.{cells[0]}: a Unity name ('—' for none) and a source"


@pytest.mark.parametrize("recipe_id", RECIPE_IDS)
def test_unity_values_are_the_defaults(source, page, spec, recipe_id):
    """A row with a value and a Unity source: the registry's default is that value. ``differs:``: it is not."""
    params = {p.id: p for p in source.get(recipe_id).params}
    for cells in page[recipe_id]:
        param, parsed, cited = params.get(cells[0].strip("`")), parse_value(cells[2]), cells[3]
        assert param, f"{recipe_id}: {cells[0]} is no parameter of the recipe"
        if cited.startswith("differs:"):
            assert parsed is not None, f"{recipe_id}.{param.id}: differs from which value?"
            assert not same(param, parsed, spec), f"{recipe_id}.{param.id}: the default is Unity's {cells[2]} now"
        elif parsed is not None and not cited.startswith("ours:"):
            assert "sample project" in cited or "e-book l. " in cited, f"{recipe_id}.{param.id}: no source"
            assert same(param, parsed, spec), (f"{recipe_id}.{param.id}: default {param.default!r}, the page "
                                               f"{cells[2]} ({cited})")


def code_constants(source) -> dict:
    """The page's Constants by name: the code's value, or None for a row that only documents."""
    pkg = source.__name__.rpartition(".addon")[0]

    def mod(name):
        return import_module(f"{pkg}.{name}")

    compute, particles, flock = mod("addon.recipes.compute"), mod("addon.sim.particles"), mod("addon.sim.flocking")
    refraction, wood = mod("addon.recipes.refraction"), mod("addon.recipes.wood")
    wood_groups, water, cloud = mod("node_groups.wood"), mod("node_groups.water"), mod("node_groups.cloud")
    decal, grass = mod("addon.recipes.decal"), mod("addon.recipes.grass")
    field = {p.id: p.default for p in source.get("grass_instancing").params}
    return {
        "particles.count": compute.PARTICLE_COUNT,
        "particles.start_radius": particles.START_RADIUS,
        "particles.start_life": particles.START_LIFE,
        "particles.respawn_radius": particles.RESPAWN_RADIUS,
        "particles.respawn_life": particles.RESPAWN_LIFE,
        "flocking.count": compute.FLOCK_COUNT,
        "flocking_skinned.count": compute.SKINNED_COUNT,
        "flocking.rotation_speed": compute.ROTATION_SPEED,
        "flocking_skinned.speed_variation": compute.SKINNED_VARIATION,
        "flocking_skinned.frame_speed": compute.FRAME_SPEED,
        "flock.boid_speed": flock.SPEED,
        "flock.speed_variation": flock.VARIATION,
        "flock.neighbour_distance": flock.NEIGHBOUR_DISTANCE,
        "flock.spawn_radius": flock.SPAWN_RADIUS,
        "flock.direction_blend": flock.BLEND,
        "refraction.sphere_ior": refraction.SPHERE["ior"],
        "refraction.sphere_normal_strength": refraction.SPHERE["normal_strength"],
        "refraction.crystal_ior": refraction.CRYSTAL["ior"],
        "refraction.crystal_opacity": refraction.CRYSTAL["opacity"],
        "refraction.crystal_smoothness": refraction.CRYSTAL["smoothness"],
        **{f"wood.{kind.lower()}_{key}": value for kind, values in wood.PRESETS.items()
           for key, value in values.items()},
        "wood.light_color": wood_groups.LIGHT_COLOR[:3],
        "wood.gamma": wood_groups.wood_realistic().nodes["gamma"].inputs["Gamma"],
        "water.normal_scale_a": water.NORMAL_SCALE_A,
        "water.normal_scale_b": water.NORMAL_SCALE_B,
        "water.swell_scale": water.SWELL_SCALE,
        "cloud.offset": cloud.OFFSET,
        "cloud.sphere_step_density": cloud.SPHERE_STEP_DENSITY,
        "cloud.light_step_size": None,
        "decal.pivot": decal.PIVOT,
        "decal.surface_offset": decal.SURFACE_OFFSET,
        "terrain.offset_max": mod("node_groups.terrain").OFFSET_MAX,
        "terrain.scene_depth": None,
        "lut.size": mod("addon.color").DEFAULT_SIZE,
        "ssao.samples_low": mod("addon.recipes.ssao").SAMPLES["LOW"],
        "grass.cell_size": field["field_size"] / field["density"],
        "grass.blades": field["density"] ** 2,
        "grass.blade_triangles": len(grass.BLADE_FACES),
        "grass.fps_game_objects": None,
        "grass.fps_gpu_instancing": None,
        "grass.fps_render_mesh_primitives": None,
        "stencil.reference": None,
        "probe_volume.global_size": None,
    }


def test_constants_are_the_codes(source, page, spec):
    rows = {}
    for cells in page[CONSTANTS]:
        m = re.fullmatch(r"`([\w.]+)`", cells[0])
        assert m and m.group(1) not in rows, f"Constants: {cells[0]!r} is no `name`, or a second one"
        rows[m.group(1)] = cells
    code = code_constants(source)
    assert set(rows) == set(code), (f"only on the page: {sorted(set(rows) - set(code))}; only in code_constants: "
                                    f"{sorted(set(code) - set(rows))}")
    for name, cells in rows.items():
        parsed, cited = parse_value(cells[2]), cells[3]
        assert parsed is not None and ("sample project" in cited or "e-book l. " in cited), name
        if code[name] is None:
            assert "Documentation only" in cited, f"{name}: no code counterpart, so documentation only"
            continue
        value = _linear(parsed, spec)
        if isinstance(code[name], (tuple, list)):
            assert parsed[0] in ("tuple", "srgb") and tuple(value) == pytest.approx(tuple(code[name]), **TOL), name
        else:
            assert parsed[0] == "number" and value == pytest.approx(code[name], **TOL), (name, code[name])


@pytest.mark.parametrize("text, parsed", [
    ("—", None), ("true", ("bool", True)), ("1,000,000", ("number", 1e6)), ("0.094", ("number", 0.094)),
    ("`NIGHT`", ("text", "NIGHT")), ("(0.52, 0.5, 0.5)", ("tuple", (0.52, 0.5, 0.5))),
    ("sRGB (0.5, 1, 0)", ("srgb", (0.5, 1.0, 0.0))), ("#FF0000", ("srgb", (1.0, 0.0, 0.0))),
])
def test_the_pages_values_read_as_written(text, parsed):
    assert parse_value(text) == parsed
    with pytest.raises(AssertionError, match="unreadable"):
        parse_value("about 5")
