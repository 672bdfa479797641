"""The parameters a demo scene sets itself (Hooks.demo_fixed), which render.py refuses on a demo: each declared
one has no effect on the demo, a parameter not declared does, and every declared name is a parameter.

They were found by building each demo with each parameter changed and comparing fingerprints of the file; this
repeats that for the declared ones of the demos that build in well under a second, and for one undeclared
parameter each, so a demo that starts honouring a value (or a fingerprint that sees nothing) fails here."""

import math

import bpy
import pytest

import fingerprint
import helpers
from conftest import RECIPE_IDS

CHEAP = ["cloud", "refraction", "terrain_heightmap", "wood_stylised", "noise_gallery", "grass_instancing"]


def _other_value(p, tmp_path):
    """A valid value of ``p`` other than its default."""
    d = p.default
    if p.type == "INT":
        return d + 1 if p.max is None or d + 1 <= p.max else d - 1
    if p.type == "FLOAT":
        bounded = p.min is not None and p.max is not None and math.isfinite(p.max - p.min)
        step = 0.1 * (p.max - p.min) if bounded else 0.1
        return d + step if p.max is None or d + step <= p.max else d - step
    if p.type == "BOOL":
        return not d
    if p.type == "ENUM":
        return next(c[0] for c in p.choices if c[0] != d)
    if p.type == "COLOR":
        return tuple(0.9 if c < 0.5 else 0.1 for c in d)
    if p.type == "PATH" and getattr(p, "output", False):
        return str(tmp_path / f"out{p.extensions[0] if p.extensions else ''}")
    return None


def _demo(recipe, applying, values):
    bpy.ops.wm.read_homefile(use_empty=True)
    applying.build_demo(recipe, bpy.context.scene, recipe.resolve(values))
    bpy.context.view_layer.update()
    taken = dict(fingerprint.take())
    # Geometry-nodes modifier inputs, read through compat (5.x keeps them in mod.properties.inputs, which the
    # generic fingerprint does not reach there).
    for ob in bpy.data.objects:
        for mod in (m for m in ob.modifiers if m.type == "NODES"):
            taken[f"{ob.name}.{mod.name}.inputs"] = repr(sorted(helpers.compat.modifier_inputs(mod).items()))
    return taken


@pytest.mark.parametrize("rid", RECIPE_IDS)
def test_declared_demo_parameters_are_parameters(registry, rid):
    recipe = registry.get(rid)
    ids = {p.id for p in recipe.params}
    assert set(recipe.hooks.demo_fixed) <= ids, (rid, recipe.hooks.demo_fixed)


@pytest.mark.parametrize("rid", CHEAP)
def test_a_demo_ignores_the_parameters_it_declares_and_honours_another(fresh, registry, applying, tmp_path, rid):
    recipe = registry.get(rid)
    fixed = recipe.hooks.demo_fixed
    assert fixed, f"{rid} declares no demo_fixed"
    base = _demo(recipe, applying, {})
    for pid in fixed:
        changed = _demo(recipe, applying, {pid: _other_value(recipe.param(pid), tmp_path)})
        assert changed == base, f"{rid}: the demo uses {pid}: {fingerprint.diff(base, changed) or 'modifier inputs'}"
    other = next(p for p in recipe.params if p.id not in fixed and _other_value(p, tmp_path) is not None)
    changed = _demo(recipe, applying, {other.id: _other_value(other, tmp_path)})
    assert changed != base, f"{rid}: {other.id} changed nothing in the demo's fingerprint"
    assert not list(tmp_path.iterdir()), "a demo wrote a file"
