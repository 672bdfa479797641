"""sizes: count (particles or boids)

live RECIPE N, frame forward
                        Live mode's cost of one frame: scene.frame_set to the next frame, the live process's
                        step, the copy into the system's mesh and Blender evaluating what it draws (the add-on's
                        frame_change handlers, added for the run: addon/impl/compute_live.py), at the e-book's
                        sizes: 1,000,000 particles, 1,000 boids, 2,000 skinned boids
                        anchors: the frame rate asked of it (33 ms: 30 fps for the particles; 16.7 ms: 60 fps
                        for the flocks), and the same frame_set and evaluation without a step (the frame
                        already shown: Blender's own share)
live particles 1,000,000, frame forward, against the simulation zone
                        the same against its anchor: ParticleFun's rules (the e-book's CSParticle
                        kernel: life -= dt, velocity += normalize(target - position), position += velocity
                        × dt, a respawn within 0.8 of the target at life < 0) as a Geometry Nodes Simulation
                        Zone on the same 1,000,000 points (built here, bench only), stepped by Blender itself
                        with scene.frame_set frame by frame: ms per frame. The bake's per-frame cost is the
                        particles group's "particles, bake 100 frames" / 100 (not measured again here)
live particles 1,000,000, memory: Blender / the live process (RSS, shared)
                        while live: /proc/PID/status VmRSS of Blender's process and of the live process, and
                        their RssShmem (what each maps of shared memory: the frame's mapped file among it)
                        anchors: Blender's VmRSS before the system was applied; the frame's mapped file
enable add-on, startup, a live system in the scene
                        enabling the installed extension (the enable group's startup: modules compiled, not
                        imported; CPU time) with a live system of 1,000,000 particles in the open scene and no
                        session (as after opening the file); sizes say whether the enable imported numba or
                        started a process (both must stay 0)
                        anchor: the same enable in an empty scene
"""

from __future__ import annotations

import os
import statistics
import sys
import time

from ..framework import Context, Figure, timing

ORDER = 85
CASES = (("particles", 1_000_000, 1 / 30), ("flocking", 1000, 1 / 60), ("flocking_skinned", 2000, 1 / 60))
RECIPES = tuple(case[0] for case in CASES)
WARM_FRAMES = 3  # steps before measuring: the live process started, numba's kernels loaded
ZONE_COUNT = 1_000_000  # the simulation zone's points: the particles' e-book size


def run(ctx: Context) -> list[Figure]:
    """Each compute recipe live at the e-book's size: ms per frame forward against the fps asked of it and
    against the frame_set of the frame already shown."""
    import bpy

    applying, live = ctx.applying(), ctx.source("addon.impl.compute_live")
    tools = ctx.source("addon.impl.compute_live_tools")
    registry = ctx.source("addon.registry")
    figures = []
    for recipe_id, count, target in CASES:
        if not ctx.wants(recipe_id):
            continue
        bpy.ops.wm.read_factory_settings(use_empty=True)
        scene = bpy.context.scene
        recipe = registry.get(recipe_id)
        rss_before = _status(os.getpid())
        applying.apply_recipe(recipe, scene, [], recipe.resolve({"count": count, "frame_end": 100_000}))
        frame = [scene.frame_start]

        def show(step: int):
            frame[0] += step
            scene.frame_set(frame[0])  # the handlers step and write; Blender evaluates what the system draws
            bpy.context.evaluated_depsgraph_get()

        handlers = _handlers_on(tools)  # the add-on's, as enabling adds them (the bench runs the repository)
        try:
            for _ in range(WARM_FRAMES):
                show(1)
            forward = ctx.measure(lambda: show(1))
            same = ctx.measure(lambda: show(0))
            memory = _memory(live, rss_before) if recipe_id == "particles" else []
        finally:
            _handlers_off(handlers)
            live.stop_all()
        label = f"live {recipe_id} {count:,}, frame forward"
        figures += [timing(label, forward, f"{round(1 / target)} fps", target, count=count),
                    timing(label, forward, "the same frame_set, no step", same, count=count)]
        if recipe_id == "particles":
            zone = _zone_frame(ctx)
            figures.append(timing(f"{label}, against the simulation zone", forward,
                                  "Simulation Zone, the same rules, frame_set", zone, count=count))
            figures += [Figure(f"live {recipe_id} {count:,}, {name}", value, anchor, anchor_value, "MB",
                               {"count": count}) for name, value, anchor, anchor_value in memory]
            figures += _enable_figures(ctx, applying, recipe, count)
    return figures


# ------------------------------------------------------------------------------------------------ memory


def _status(pid: int) -> dict:
    """VmRSS and RssShmem of a process, MB (/proc/PID/status)."""
    out = {}
    with open(f"/proc/{pid}/status") as fh:
        for line in fh:
            key, _, rest = line.partition(":")
            if key in ("VmRSS", "RssShmem"):
                out[key] = int(rest.split()[0]) / 1024.0
    return out


def _memory(live, before) -> list:
    """(name, MB, anchor, anchor MB) of Blender's and the live process's memory while live."""
    (session,) = live.SESSIONS.values()
    client = session.client
    frame_mb = os.path.getsize(client.path) / 2**20
    blender, worker = _status(os.getpid()), _status(client.process.pid)
    return [("memory: Blender's RSS", blender["VmRSS"], "Blender's RSS before the apply", before["VmRSS"]),
            ("memory: Blender's shared (RssShmem)", blender["RssShmem"], "the frame's mapped file", frame_mb),
            ("memory: the live process's RSS", worker["VmRSS"], "the frame's mapped file", frame_mb),
            ("memory: the live process's shared (RssShmem)", worker["RssShmem"], "the frame's mapped file",
             frame_mb)]


# -------------------------------------------------------------------------------------- the zone anchor


def _zone_frame(ctx) -> float:
    """Seconds per frame of ParticleFun's rules as a Geometry Nodes Simulation Zone on ZONE_COUNT points (the
    live particles' start state, target at the origin), stepped by scene.frame_set."""
    import bpy
    import numpy as np

    particles = ctx.source("addon.sim.particles")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    s = particles.initial(ZONE_COUNT, seed=1)
    mesh = bpy.data.meshes.new("Zone points")
    mesh.vertices.add(s.count)
    mesh.attributes["position"].data.foreach_set("vector", np.stack([s.x, s.y, s.z], axis=1).ravel())
    mesh.attributes.new("life", "FLOAT", "POINT").data.foreach_set("value", s.life)
    mesh.attributes.new("velocity", "FLOAT_VECTOR", "POINT")  # zeros: at rest
    ob = bpy.data.objects.new("Zone points", mesh)
    scene.collection.objects.link(ob)
    mod = ob.modifiers.new("Zone", "NODES")
    mod.node_group = _zone_group(bpy.data.node_groups.new("ParticleFun zone", "GeometryNodeTree"), particles)
    frame = [scene.frame_start]

    def show():
        frame[0] += 1
        scene.frame_set(frame[0])
        bpy.context.evaluated_depsgraph_get()

    show()
    for _ in range(WARM_FRAMES):
        show()
    return ctx.measure(show)


def _zone_group(tree, particles):
    """Points > Simulation Zone (the CSParticle kernel per step, in its order) > out."""
    import bpy

    socket_type = bpy.types.NodeSocket
    nodes, links = tree.nodes, tree.links
    tree.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    group_in, group_out = nodes.new("NodeGroupInput"), nodes.new("NodeGroupOutput")
    points = nodes.new("GeometryNodeMeshToPoints")
    sim_in, sim_out = nodes.new("GeometryNodeSimulationInput"), nodes.new("GeometryNodeSimulationOutput")
    sim_in.pair_with_output(sim_out)
    links.new(group_in.outputs[0], points.inputs["Mesh"])
    links.new(points.outputs["Points"], sim_in.inputs["Geometry"])
    dt = sim_in.outputs["Delta Time"]

    def math(op, a, b, kind="ShaderNodeMath"):
        node = nodes.new(kind)
        node.operation = op
        for socket, value in zip(node.inputs, (a, b)):
            if isinstance(value, socket_type):
                links.new(value, socket)
            elif value is not None:
                socket.default_value = value
        return node.outputs[0] if kind == "ShaderNodeMath" else node.outputs["Vector"]

    def attribute(name, kind):
        node = nodes.new("GeometryNodeInputNamedAttribute")
        node.data_type = kind
        node.inputs["Name"].default_value = name
        return node.outputs["Attribute"]

    def store(geometry, name, kind, value, selection=None):
        node = nodes.new("GeometryNodeStoreNamedAttribute")
        node.data_type, node.domain = kind, "POINT"
        node.inputs["Name"].default_value = name
        links.new(geometry, node.inputs["Geometry"])
        if isinstance(value, socket_type):
            links.new(value, node.inputs["Value"])
        else:
            node.inputs["Value"].default_value = value
        if selection is not None:
            links.new(selection, node.inputs["Selection"])
        return node.outputs["Geometry"]

    position = nodes.new("GeometryNodeInputPosition").outputs[0]
    target = (0.0, 0.0, 0.0)  # the mouse at the origin, z = 0
    # velocity += normalize(target - position); position += velocity × dt; life -= dt
    direction = math("NORMALIZE", math("SUBTRACT", target, position, "ShaderNodeVectorMath"), None,
                     "ShaderNodeVectorMath")
    geometry = store(sim_in.outputs["Geometry"], "velocity", "FLOAT_VECTOR",
                     math("ADD", attribute("velocity", "FLOAT_VECTOR"), direction, "ShaderNodeVectorMath"))
    moved = nodes.new("GeometryNodeSetPosition")
    links.new(geometry, moved.inputs["Geometry"])
    scaled = nodes.new("ShaderNodeVectorMath")
    scaled.operation = "SCALE"
    links.new(attribute("velocity", "FLOAT_VECTOR"), scaled.inputs[0])
    links.new(dt, scaled.inputs["Scale"])
    links.new(scaled.outputs["Vector"], moved.inputs["Offset"])
    life = math("SUBTRACT", attribute("life", "FLOAT"), dt)
    geometry = store(moved.outputs["Geometry"], "life", "FLOAT", life)
    # life < 0: respawn within 0.8 of the target (a random direction × 0.8 × a random number), at rest, life 4
    dead = math("LESS_THAN", attribute("life", "FLOAT"), 0.0)
    seed = nodes.new("GeometryNodeInputSceneTime").outputs["Frame"]
    offsets = []
    for data_type in ("FLOAT_VECTOR", "FLOAT"):
        rnd = nodes.new("FunctionNodeRandomValue")
        rnd.data_type = data_type
        if data_type == "FLOAT_VECTOR":
            rnd.inputs["Min"].default_value = (-0.5, -0.5, 0.0)
            rnd.inputs["Max"].default_value = (0.5, 0.5, 0.0)
        links.new(seed, rnd.inputs["Seed"])
        offsets.append(next(o for o in rnd.outputs if o.enabled))
    spread = nodes.new("ShaderNodeVectorMath")
    spread.operation = "SCALE"
    links.new(math("NORMALIZE", offsets[0], None, "ShaderNodeVectorMath"), spread.inputs[0])
    links.new(math("MULTIPLY", offsets[1], particles.RESPAWN_RADIUS), spread.inputs["Scale"])
    respawn = nodes.new("GeometryNodeSetPosition")
    links.new(geometry, respawn.inputs["Geometry"])
    links.new(dead, respawn.inputs["Selection"])
    links.new(math("ADD", spread.outputs["Vector"], target, "ShaderNodeVectorMath"), respawn.inputs["Position"])
    geometry = store(respawn.outputs["Geometry"], "velocity", "FLOAT_VECTOR", (0.0, 0.0, 0.0), dead)
    geometry = store(geometry, "life", "FLOAT", particles.RESPAWN_LIFE, dead)  # still the old life here
    links.new(geometry, sim_out.inputs["Geometry"])
    links.new(sim_out.outputs["Geometry"], group_out.inputs[0])
    return tree


# ------------------------------------------------------------------------------------------- the enable


def _children() -> set:
    """The ids of this process's child processes."""
    found = set()
    me = str(os.getpid())
    for task in os.listdir(f"/proc/{me}/task"):
        try:
            with open(f"/proc/{me}/task/{task}/children") as fh:
                found.update(fh.read().split())
        except OSError:
            pass
    return found


def _enable_figures(ctx, applying, recipe, count) -> list:
    """Enabling the installed extension (the enable group's startup way) with a live system in the scene (no
    session: as after opening the file) against the same in an empty scene."""
    import addon_utils
    import bpy

    module = ctx.extension()
    lazy = os.environ.get("URP_COOKBOOK_LAZY")
    os.environ["URP_COOKBOOK_LAZY"] = "1"
    numba_before = "numba" in sys.modules

    def startup():
        for name in [m for m in sys.modules if m == module or m.startswith(module + ".")]:
            del sys.modules[name]
        before = _children()
        start = time.thread_time()
        addon_utils.enable(module, default_set=True)
        took = time.thread_time() - start
        started = len(_children() - before)
        imported = int(not numba_before and "numba" in sys.modules)
        addon_utils.disable(module, default_set=True)
        return took, started, imported

    def median(scene_setup):
        bpy.ops.wm.read_factory_settings(use_empty=True)
        scene_setup(bpy.context.scene)
        startup()  # the .pyc files written, the catalogue current
        runs = [startup() for _ in range(ctx.repeat)]
        return statistics.median(r[0] for r in runs), max(r[1] for r in runs), max(r[2] for r in runs)

    def with_live(scene):
        applying.apply_recipe(recipe, scene, [], recipe.resolve({"count": count, "frame_end": 100_000}))

    try:
        empty, _, _ = median(lambda scene: None)
        busy, processes, numba = median(with_live)
    finally:
        if lazy is None:
            os.environ.pop("URP_COOKBOOK_LAZY", None)
        else:
            os.environ["URP_COOKBOOK_LAZY"] = lazy
        bpy.ops.wm.read_factory_settings(use_empty=True)
    return [timing("enable add-on, startup, a live system in the scene", busy, "the same, an empty scene", empty,
                   count=count, processes_started=processes, numba_imported=numba,
                   numba_loaded_before=int(numba_before))]


def _handlers_on(tools) -> list:
    import bpy

    added = [(name, fn) for name, fn in tools.TOOLS.handlers.items() if name.startswith("frame_change")]
    for name, fn in added:
        getattr(bpy.app.handlers, name).append(fn)
    return added


def _handlers_off(added) -> None:
    import bpy

    for name, fn in added:
        handlers = getattr(bpy.app.handlers, name)
        while fn in handlers:
            handlers.remove(fn)
