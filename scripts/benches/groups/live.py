"""sizes: count (particles or boids)

live RECIPE N, frame forward
                        Live mode's cost of one frame: scene.frame_set to the next frame, the live process's
                        step, the copy into the system's mesh and Blender evaluating what it draws
                        (addon/impl/compute_live.py), at the e-book's sizes: 1,000,000 particles, 1,000 boids,
                        2,000 skinned boids
                        anchors: the frame rate asked of it (33 ms: 30 fps for the particles; 16.7 ms: 60 fps
                        for the flocks), and the same frame_set and evaluation without a step (the frame
                        already shown: Blender's own share)
"""

from __future__ import annotations

from ..framework import Context, Figure, timing

ORDER = 85
CASES = (("particles", 1_000_000, 1 / 30), ("flocking", 1000, 1 / 60), ("flocking_skinned", 2000, 1 / 60))
RECIPES = tuple(case[0] for case in CASES)
WARM_FRAMES = 3  # steps before measuring: the live process started, numba's kernels loaded


def run(ctx: Context) -> list[Figure]:
    """Each compute recipe live at the e-book's size: ms per frame forward against the fps asked of it and
    against the frame_set of the frame already shown."""
    import bpy

    applying, live = ctx.applying(), ctx.source("addon.impl.compute_live")
    registry = ctx.source("addon.registry")
    figures = []
    for recipe_id, count, target in CASES:
        if not ctx.wants(recipe_id):
            continue
        bpy.ops.wm.read_factory_settings(use_empty=True)
        scene = bpy.context.scene
        recipe = registry.get(recipe_id)
        applying.apply_recipe(recipe, scene, [], recipe.resolve({"count": count, "frame_end": 100_000}))
        frame = [scene.frame_start]

        def show(step: int):
            frame[0] += step
            scene.frame_set(frame[0])
            live.on_frame_change(scene)  # the add-on's handler (not registered: the bench runs the repository)
            bpy.context.evaluated_depsgraph_get()  # Blender evaluates what the system now draws

        try:
            for _ in range(WARM_FRAMES):
                show(1)
            forward = ctx.measure(lambda: show(1))
            same = ctx.measure(lambda: show(0))
        finally:
            live.stop_all()
        label = f"live {recipe_id} {count:,}, frame forward"
        figures += [timing(label, forward, f"{round(1 / target)} fps", target, count=count),
                    timing(label, forward, "the same frame_set, no step", same, count=count)]
    return figures
