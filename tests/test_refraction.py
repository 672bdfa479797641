"""Refraction measured in renders: the stripes behind a sphere are bent (not at IOR 1, more at a higher IOR) and
the tint follows Opacity, in both engines."""

import math

import bpy
import numpy as np
import pytest

import helpers


@pytest.fixture
def stripes(fresh, applying, registry):
    """A wall 3 m behind a unit sphere, seen straight on by an orthographic camera, emitting its own x position
    ((x + 4) / 8): each pixel's value says which point of the wall its ray reached."""
    scene = fresh
    helpers.black_world(scene)
    wall = helpers.mesh_object(scene, "Wall", "plane", location=(0, 3, 0), size=8)
    wall.rotation_euler = (math.radians(90), 0, 0)
    mat = helpers.compat.new_material("Ruler")
    tree = mat.node_tree
    tree.nodes.clear()
    coords = tree.nodes.new("ShaderNodeTexCoord")
    split = tree.nodes.new("ShaderNodeSeparateXYZ")
    ruler = tree.nodes.new("ShaderNodeMapRange")
    ruler.inputs["From Min"].default_value, ruler.inputs["From Max"].default_value = -4.0, 4.0
    emit = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(coords.outputs["Object"], split.inputs[0])
    tree.links.new(split.outputs["X"], ruler.inputs["Value"])
    tree.links.new(ruler.outputs["Result"], emit.inputs["Color"])
    tree.links.new(emit.outputs[0], tree.nodes.new("ShaderNodeOutputMaterial").inputs[0])
    wall.data.materials.append(mat)
    ball = helpers.mesh_object(scene, "Ball", "sphere", size=1.0, color=(1, 1, 1))
    helpers.ortho_camera(scene, (0, -5, 0), (math.radians(90), 0, 0), 3.0)
    helpers.setup(scene, 48, 48)
    scene.render.film_transparent = False
    recipe = registry.get("refraction")

    def shot(engine, name, **values):
        applying.apply_recipe(recipe, scene, [ball], recipe.resolve({"normal_strength": 0.0, **values}))
        return helpers.render(scene, engine, samples=8 if engine == "cycles" else 2, name=name)[..., :3]

    y, x = np.mgrid[0:48, 0:48]
    inside = np.hypot(x - 23.5, y - 23.5) < 0.6 * 16  # well inside the sphere's 16-pixel radius
    straight = ((x + 0.5) / 48 * 3.0 - 1.5)[inside]  # the wall x a ray reaches without the sphere
    return shot, inside, straight


@pytest.mark.parametrize("engine", ["eevee", "cycles"])
def test_background_is_displaced_more_with_a_higher_ior(stripes, engine):
    shot, inside, straight = stripes

    def displacement(ior):
        seen = shot(engine, f"ior{ior}", ior=ior)[..., 0][inside] * 8.0 - 4.0
        return float(np.abs(seen - straight).mean())

    moved = {ior: displacement(ior) for ior in (1.0, 1.36, 3.0)}
    print(engine, "mean displacement on the wall (m):", {k: round(v, 3) for k, v in moved.items()})
    # IOR 1: straight through. EEVEE traces refraction in screen space through a sphere-thickness model, so
    # even IOR 1 moves a ray a little (about 0.085 m here).
    assert moved[1.0] < (0.01 if engine == "cycles" else 0.15)
    assert moved[1.36] > moved[1.0] + 0.1
    assert moved[3.0] > moved[1.36]


def test_tint_follows_opacity(stripes):
    shot, inside, _straight = stripes
    redness = []
    for opacity in (0.0, 0.5, 1.0):
        image = shot("cycles", f"tint{opacity}", opacity=opacity, color=(1.0, 0.0, 0.0))
        redness.append(float(image[inside][:, 0].mean() - image[inside][:, 1].mean()))
    assert redness[0] < 0.05 < redness[1] < redness[2]
    assert redness[2] == pytest.approx(1.0, abs=0.02)  # Opacity 1: only Color
