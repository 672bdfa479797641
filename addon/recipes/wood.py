"""Chapter "Procedural noise" > wood: the stylised wood Shader Graph, node for node, with its presets."""

from __future__ import annotations

from types import SimpleNamespace

from ...node_groups import wood as specs
from ..registry import Param, Recipe, register_recipe

CHAPTER = "Procedural noise"
# REFERENCE.md: Frequency / NoiseScale / PatternIntensity / Contrast of the sample's light and dark woods.
PRESETS = {
    "LIGHT": {"frequency": 11.5, "noise_scale": 10.7, "pattern_intensity": 0.78, "contrast": 3.1},
    "DARK": {"frequency": 30.0, "noise_scale": 1.0, "pattern_intensity": 0.6, "contrast": 3.21},
}
PRESET_CHOICES = (
    ("CUSTOM", "Custom", "Use Frequency, Noise Scale, Pattern Intensity and Contrast as set"),
    ("LIGHT", "Light Wood", "The sample's light wood: 11.5 / 10.7 / 0.78 / 3.1"),
    ("DARK", "Dark Wood", "The sample's dark wood: 30 / 1 / 0.6 / 3.21"),
)


def with_preset(params):
    """The parameters with the preset's four values in place (Custom keeps them)."""
    return {**params, **PRESETS.get(params["preset"], {})}


def _apply(scene, objects, params):
    from ...node_groups import builder
    from .. import kit

    params = with_preset(params)
    (group,) = builder.build_all(WOOD.groups())
    values = WOOD.socket_values(params)
    kit.require_inputs(group, list(values))

    def make(source):
        name = f"{source.name} (URP Wood)" if source is not None else "URP Wood"
        mat, node = kit.group_material(name, group, WOOD.id, {"ALL": "BSDF"}, source)
        kit.set_inputs(node, values)
        return mat

    made = kit.replace_materials(objects, make)
    preset = dict((c[0], c[1]) for c in PRESET_CHOICES)[params["preset"]]
    return f"URP Wood Stylised ({preset}): {len(objects)} object(s), {len(made)} material(s)"


def _plank(scene, name, location, size, color):
    from .. import kit

    return kit._mesh_object(scene, name, kit._box(name, size, uvs=True), location, name, color)


def _demo(scene, params):
    """Three planks: the graph's defaults, the light wood and the dark wood presets."""
    from .. import kit

    planks = [_plank(scene, f"Plank {label}", (x, 0, 0.5), (1.6, 1.6, 1.0), (0.5, 0.3, 0.1))
              for x, label in ((-2.0, "Default"), (0.0, "Light"), (2.0, "Dark"))]
    floor = _plank(scene, "Floor", (0, 0, -0.05), (12, 12, 0.1), (0.3, 0.3, 0.32))
    kit.demo_setting(scene, sun_energy=3.5, sun_rotation=(40, 0, 25), camera_location=(0, -8.5, 5.2),
                     camera_rotation=(58, 0, 0), world_name="URP Wood World", world_color=(0.3, 0.32, 0.36),
                     samples=(32, 16), view_transform="Standard")
    del floor
    for plank, preset in zip(planks, ("CUSTOM", "LIGHT", "DARK")):
        kit.apply_recipe(WOOD, scene, [plank], {**params, "preset": preset})


WOOD = register_recipe(
    Recipe(
        "wood_stylised",
        "Stylised Wood",
        f"{CHAPTER} > Examples of using procedural noise for a wood texture (stylised)",
        "Rings from UV: frac(V × Frequency + noise × NoiseScale), contrasted and raised to PatternIntensity, "
        "added to U and lerped between two colours (Unity: the 17-step stylised wood Shader Graph)",
        ("eevee", "cycles"),
        specs=(specs.wood_stylised,),
        extra_params=(
            Param("preset", "Preset", "ENUM", "CUSTOM", choices=PRESET_CHOICES,
                  description="The sample's light or dark wood, replacing the four pattern values"),
        ),
        apply=_apply,
        build_demo=_demo,
        hooks=SimpleNamespace(),
    )
)
