"""The woods in Blender: two material recipes on planks and boards."""

from __future__ import annotations

import math

from .. import applying, kinds, stage
from ..recipes.wood import PRESET_CHOICES, WOOD, WOOD_REALISTIC, with_preset


def _plank(scene, name, location, size, color):
    return stage.mesh_object(scene, name, stage.box(name, size, uvs=True), location, name, color)


def _demo(scene, params):
    """Three planks: the graph's defaults, the light wood and the dark wood presets."""
    planks = [_plank(scene, f"Plank {label}", (x, 0, 0.5), (1.6, 1.6, 1.0), (0.5, 0.3, 0.1))
              for x, label in ((-2.0, "Default"), (0.0, "Light"), (2.0, "Dark"))]
    _plank(scene, "Floor", (0, 0, -0.05), (12, 12, 0.1), (0.3, 0.3, 0.32))
    stage.demo_setting(scene, sun_energy=3.5, sun_rotation=(40, 0, 25), camera_location=(0, -8.5, 5.2),
                       camera_rotation=(58, 0, 0), world_name="URP Wood World", world_color=(0.3, 0.32, 0.36),
                       samples=(16, 8), view_transform="Standard")
    for plank, preset in zip(planks, ("CUSTOM", "LIGHT", "DARK")):
        applying.apply_recipe(WOOD, scene, [plank], {**params, "preset": preset})


def _demo_realistic(scene, params):
    """A standing board, a plank lying along x and a block: the grain runs along each object's own z."""
    board = _plank(scene, "Board", (-1.7, 0.3, 1.0), (1.2, 0.12, 2.0), (0.5, 0.3, 0.1))
    plank = _plank(scene, "Plank", (0.7, -0.2, 0.15), (0.5, 0.3, 2.6), (0.5, 0.3, 0.1))
    plank.rotation_euler = (0, math.radians(90), math.radians(10))
    block = _plank(scene, "Block", (1.0, 0.9, 0.85), (0.8, 0.8, 0.8), (0.5, 0.3, 0.1))
    block.rotation_euler = (0, 0, math.radians(30))
    _plank(scene, "Floor", (0, 0, -0.05), (12, 12, 0.1), (0.3, 0.3, 0.32))
    stage.demo_setting(scene, sun_energy=3.5, sun_rotation=(45, 0, 30), camera_location=(0, -6.2, 2.6),
                       camera_rotation=(75, 0, 0), lens=40, world_name="URP Wood World",
                       world_color=(0.3, 0.32, 0.36), samples=(16, 8), view_transform="Standard")
    applying.apply_recipe(WOOD_REALISTIC, scene, [board, plank, block], params)


_PRESET_NAMES = {c[0]: c[1] for c in PRESET_CHOICES}

HOOKS = {
    WOOD.id: kinds.material(WOOD, outputs={"ALL": "BSDF"}, prepare=with_preset, build_demo=_demo,
                            summary=lambda p: f", {_PRESET_NAMES[p['preset']]}",
                            demo_fixed=("preset",)),  # the demo shows every preset
    WOOD_REALISTIC.id: kinds.material(WOOD_REALISTIC, outputs={"ALL": "BSDF"}, build_demo=_demo_realistic,
                                      summary=lambda p: f", scale {p['scale']:.3g}"),
}
