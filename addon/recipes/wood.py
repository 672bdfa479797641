"""Chapter "Procedural noise" > wood: the stylised wood Shader Graph node for node with its presets, and the
realistic wood (the chapter's custom function, ported onto Blender's noise nodes)."""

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


def _wood_materials(recipe, objects, params) -> int:
    """Give the objects the recipe's wood material (one per original material); returns how many were made."""
    from ...node_groups import builder
    from .. import kit

    (group,) = builder.build_all(recipe.groups())
    values = recipe.socket_values(params)
    kit.require_inputs(group, list(values))

    def make(source):
        name = kit.material_name(group.name, source)
        mat, node = kit.group_material(name, group, recipe.id, {"ALL": "BSDF"}, source)
        kit.set_inputs(node, values)
        return mat

    return len(kit.replace_materials(objects, make))


def _apply(scene, objects, params):
    made = _wood_materials(WOOD, objects, with_preset(params))
    preset = dict((c[0], c[1]) for c in PRESET_CHOICES)[params["preset"]]
    return f"URP Wood Stylised ({preset}): {len(objects)} object(s), {made} material(s)"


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


def _apply_realistic(scene, objects, params):
    made = _wood_materials(WOOD_REALISTIC, objects, params)
    return f"URP Wood Realistic: {len(objects)} object(s), {made} material(s), scale {params['scale']:.3g}"


def _demo_realistic(scene, params):
    """A standing board, a plank lying along x and a block: the grain runs along each object's own z."""
    import math

    from .. import kit

    board = _plank(scene, "Board", (-1.7, 0.3, 1.0), (1.2, 0.12, 2.0), (0.5, 0.3, 0.1))
    plank = _plank(scene, "Plank", (0.7, -0.2, 0.15), (0.5, 0.3, 2.6), (0.5, 0.3, 0.1))
    plank.rotation_euler = (0, math.radians(90), math.radians(10))
    block = _plank(scene, "Block", (1.0, 0.9, 0.85), (0.8, 0.8, 0.8), (0.5, 0.3, 0.1))
    block.rotation_euler = (0, 0, math.radians(30))
    _plank(scene, "Floor", (0, 0, -0.05), (12, 12, 0.1), (0.3, 0.3, 0.32))
    kit.demo_setting(scene, sun_energy=3.5, sun_rotation=(45, 0, 30), camera_location=(0, -6.2, 2.6),
                     camera_rotation=(75, 0, 0), lens=40, world_name="URP Wood World", world_color=(0.3, 0.32, 0.36),
                     samples=(32, 16), view_transform="Standard")
    kit.apply_recipe(WOOD_REALISTIC, scene, [board, plank, block], params)


WOOD_REALISTIC = register_recipe(
    Recipe(
        "wood_realistic",
        "Realistic Wood",
        f"{CHAPTER} > Examples of using procedural noise for a wood texture (realistic)",
        "Distorted fBm along an x-stretched object position, a musgrave fBm of it, wave-noise dirt and fine "
        "grain pick between the grain, wood and light colours, then a 0.4545 gamma (Unity: the wood_float "
        "custom function in a Shader Graph)",
        ("eevee", "cycles"),
        specs=(specs.wood_realistic,),
        apply=_apply_realistic,
        build_demo=_demo_realistic,
        hooks=SimpleNamespace(),
    )
)
