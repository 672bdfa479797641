"""The registry's parameter checks, which the panel, operators and CLI all rely on (no rendering)."""

import pytest


def test_every_recipe_is_complete(registry):
    ids = [r.id for r in registry.recipes()]
    assert ids == ["toon_simple", "toon_ramp", "outline_hull"]
    for r in registry.recipes():
        assert r.title and r.chapter.startswith("Toon and outline shading") and set(r.engines) <= {"eevee", "cycles"}
        for p in r.params:
            assert p.coerce(p.default) == p.default, p.id
            assert p.description, p.id


def test_defaults_are_the_sample_projects(registry):
    assert registry.get("toon_simple").resolve() == {"shades": 3}
    ramp = registry.get("toon_ramp").resolve()
    assert ramp == {"shadow_value": 0.094, "mid_threshold": 0.118, "mid_value": 0.604, "lit_threshold": 0.656,
                    "lit_value": 1.0}
    assert registry.get("outline_hull").resolve() == {"thickness": 0.02, "color": (0.0, 0.0, 0.0)}


@pytest.mark.parametrize(
    "recipe, values, message",
    [
        ("toon_simple", {"shades": "2.5"}, "integer"),
        ("toon_simple", {"shades": 99}, "between 1 and 32"),
        ("toon_simple", {"steps": 3}, "choices: shades"),
        ("outline_hull", {"thickness": -1}, "between"),
        ("outline_hull", {"color": "1,0"}, "three values"),
        ("outline_hull", {"color": "#zz0000"}, "R,G,B"),
    ],
)
def test_bad_values_are_refused_with_the_reason(registry, recipe, values, message):
    with pytest.raises((KeyError, ValueError), match=message):
        registry.get(recipe).resolve(values)


def test_text_values_from_the_cli(registry):
    outline = registry.get("outline_hull")
    assert outline.resolve({"color": "1,0.5,0"})["color"] == (1.0, 0.5, 0.0)
    red = outline.resolve({"color": "#FF0000"})["color"]
    assert red == pytest.approx((1.0, 0.0, 0.0))
    grey = outline.resolve({"color": "#808080"})["color"]  # sRGB 128 is linear 0.216
    assert grey[0] == pytest.approx(0.2158, abs=1e-3)
    assert registry.get("toon_simple").resolve({"shades": "7"})["shades"] == 7


def test_unknown_recipe_names_the_choices(registry):
    with pytest.raises(KeyError, match="toon_simple, toon_ramp, outline_hull"):
        registry.get("sobel")
