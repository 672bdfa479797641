"""Chapter "Compute shaders": ParticleFun, instanced flocking and skinned flocking as baked simulations.

Unity runs these kernels in compute shaders every frame. Here applying a recipe creates the system (an object
whose geometry-nodes modifier draws a Bake node), and **Bake** runs the kernels of ``addon.sim`` (compiled with
numba where it imports, numpy otherwise) over the frame range in a process of its own (``sim/worker.py``: no
second LLVM in Blender's process, no simulation memory in it), writing each frame in Blender's own bake format
into a staging folder; after the last frame the bake goes in at once, packed into the .blend or in a folder
next to it. Blender reads it back, so the file renders any frame, in any order, on a machine without the
add-on; Esc (or closing the bake early) keeps the previous bake. Positions are in the system object's space:
the flock orbits the object's origin (or its Target's), and ParticleFun's plane z = 0 is the object's. What the
recipes do in Blender (apply, bake, clear, the sidebar's status line): addon/impl/compute.py; Export VAT, the bakes as vertex
animation textures for a game engine (docs/export.md): addon/impl/compute_tools.py and addon/impl/vat.py.
"""

from __future__ import annotations

from ...node_groups import compute as specs
from ..registry import Param, Recipe, ordered, register_recipe
from ..sim import flocking  # its constants; numpy loads inside its functions only

CHAPTER = "Compute shaders"
STORAGE = (("PACKED", "In .blend", "Pack the bake into the .blend file: one file to move, and a larger one"),
           ("DISK", "Next to .blend", "Write the bake into a urp_bake folder next to the saved .blend file "
            "(move the two together)"))
PARTICLE_COUNT, FLOCK_COUNT, SKINNED_COUNT = 1_000_000, 1000, 2000  # docs/reference-values.md
ROTATION_SPEED = 4.0  # docs/reference-values.md
# Bakes end at frame 100 for ParticleFun (1,000,000 particles: 16 MB a frame) and at Blender's default 250 for
# the flocks (a few kilobytes a frame; a flock takes seconds to form).
PARTICLE_FRAMES, FLOCK_FRAMES = 100, 250
SKINNED_VARIATION, FRAME_SPEED = 0.9, 10.0  # docs/reference-values.md
BIRD_COLOR = (0.035, 0.04, 0.05)  # dark, like starlings against the sky


# Live mode (docs/simulations.md, "Live mode"): the kernels step as the frame advances; Bake freezes them.
MODES = (("LIVE", "Live", "Simulate as the frame advances (playback, frame changes, scripts): nothing is written "
          "to disk; going back to the start resets it"),
         ("BAKED", "Baked", "Draw the bake: any frame in any order, and the file renders without the add-on"))


def _bake_params(end: int):
    return (
        Param("mode", "Mode", "ENUM", "LIVE", choices=MODES,
              description="Live: the simulation steps as the frame advances; Baked: it draws the bake (Bake "
              "switches to it)"),
        Param("frame_start", "Start", "INT", 1, min=0, max=1048574,
              description="First frame of the bake: the simulation starts here (Unity: Start)"),
        Param("frame_end", "End", "INT", end, min=0, max=1048574,
              description="Last frame of the bake (the CLI's --frame bakes at least up to the frame it renders)"),
        Param("storage", "Storage", "ENUM", "PACKED", choices=STORAGE,
              description="Where the bake goes: into the .blend, or a folder next to it"),
        Param("seed", "Seed", "INT", 0, min=0, max=2**31 - 1, description="Seed of the start state: the same "
              "seed gives the same bake"),
    )


def _flock_params(count, variation):
    return (
        Param("count", "Boids", "INT", count, min=1, max=1_000_000, description="Number of boids (Unity: Boids "
              "Count)"),
        Param("spawn_radius", "Spawn Radius", "FLOAT", flocking.SPAWN_RADIUS, min=0.0, max=10000.0,
              subtype="DISTANCE", description="Boids start inside a sphere of this radius (Unity: Spawn Radius)"),
        Param("boid_speed", "Boid Speed", "FLOAT", flocking.SPEED, min=0.0, max=1000.0,
              description="Speed of a boid, metres per second (Unity: Boid Speed)"),
        Param("neighbour_distance", "Neighbour Distance", "FLOAT", flocking.NEIGHBOUR_DISTANCE, min=0.001,
              max=1000.0, subtype="DISTANCE", description="Boids closer than this steer by each other (Unity: "
              "Neighbour Distance)"),
        Param("rotation_speed", "Rotation Speed", "FLOAT", ROTATION_SPEED, min=0.0, max=1000.0,
              description="How fast a drawn bird turns to its direction: the share turned per second (Unity: "
              "Rotation Speed)"),
        Param("speed_variation", "Speed Variation", "FLOAT", variation, min=0.0, max=1.0, subtype="FACTOR",
              description="Each boid's speed varies by up to this share around Boid Speed (Unity: Boid Speed "
              "Variation)"),
        Param("target", "Target", "OBJECT", "", description="The flock position (Unity: the flock's transform): "
              "the boids orbit this object's origin, its position in the system's space at each frame (animate "
              "it, or Follow Mouse); empty: the system's origin"),
    )


PARTICLES = register_recipe(
    Recipe(
        "particles",
        "Particles",
        f"{CHAPTER} > ParticleFun",
        "A million particles pulled towards a target, respawning around it when their life runs out, coloured "
        "by life; simulated and baked into the file, drawn as points (Unity: the ParticleFun compute shader and "
        "RenderPrimitives)",
        ("eevee", "cycles"),
        technique=("ParticleFun's kernel (numba or numpy) live as the frame plays or baked, drawn as points of a "
                   "pixel size faded by life"),
        impl="compute_live",
        tools="compute_live_tools",
        specs=(specs.particles, specs.particle_color),
        skip=("Material", specs.LIVE),
        extra_params=(
            Param("count", "Particles", "INT", PARTICLE_COUNT, min=1, max=50_000_000,
                  description="Number of particles (Unity: Particle Count)"),
            Param("target", "Target", "OBJECT", "", description="The object the particles are pulled towards "
                  "(Unity: the mouse position): animate it; its x and y in the system's space count; empty: "
                  "URP Particle Target"),
            *_bake_params(PARTICLE_FRAMES),
        ),
        target="SCENE",
        validate=ordered("frame_start", "frame_end"),
    )
)

FLOCKING = register_recipe(
    Recipe(
        "flocking",
        "Flocking",
        f"{CHAPTER} > Instanced flocking",
        "Boids by the chapter's separation, alignment and cohesion rules, simulated with a neighbour grid and "
        "baked into the file, drawn as instances of a bird mesh facing their heading (Unity: the "
        "InstancedFlocking compute shader and RenderMeshIndirect)",
        ("eevee", "cycles"),
        technique="The boid kernel on a neighbour grid, baked, drawn as bird instances turned to their heading",
        impl="compute_live",
        tools="compute_live_tools",
        specs=(specs.boids,),
        skip=("Bird", specs.LIVE),
        extra_params=(
            *_flock_params(FLOCK_COUNT, flocking.VARIATION),
            Param("bird", "Bird", "OBJECT", "", object_types=("MESH",),
                  description="The mesh drawn for every boid, facing +Y with +Z up (Unity: the boid prefab); "
                  "empty: the add-on's bird"),
            *_bake_params(FLOCK_FRAMES),
        ),
        target="SCENE",
        validate=ordered("frame_start", "frame_end"),
    )
)

SKINNED = register_recipe(
    Recipe(
        "flocking_skinned",
        "Skinned Flocking",
        f"{CHAPTER} > Skinned flocking",
        "The flock with a flapping bird: the wing-flap clip baked into poses once, each boid in the pose of its "
        "own frame, which it moves through faster the faster it flies (Unity: SkinnedFlocking and its "
        "vertexAnimation buffer)",
        ("eevee", "cycles"),
        technique="The flock with the bird's wing flap baked into poses; each boid's vertices take its frame's pose",
        impl="compute_live",
        tools="compute_live_tools",
        specs=(specs.skinned_boids,),
        skip=("Bird", "Poses", specs.LIVE),
        extra_params=(
            *_flock_params(SKINNED_COUNT, SKINNED_VARIATION),
            Param("frame_speed", "Frame Speed", "FLOAT", FRAME_SPEED, min=0.0, max=1000.0,
                  description="Animation frames per metre flown (Unity: Boid Frame Speed)"),
            Param("clip_length", "Clip Length", "FLOAT", 1.0, min=0.01, max=60.0, subtype="TIME_ABSOLUTE",
                  description="Length of the wing-flap clip in seconds: the poses baked are the power of two "
                  "nearest to the scene's fps × this (Unity: the FlapWings clip); your own Bird's clip is its "
                  "action's"),
            Param("bird", "Bird", "OBJECT", "", object_types=("MESH",),
                  description="Your own bird, facing +Y with +Z up: a mesh animated by an armature's action, "
                  "shape keys or any modifier; Apply samples its action's frame range into the power of two "
                  "nearest to its frames of poses, each the evaluated mesh (Unity: the boid prefab and its "
                  "FlapWings clip, baked by GenerateVertexAnimationBuffer); empty: the add-on's flapping bird"),
            *_bake_params(FLOCK_FRAMES),
        ),
        target="SCENE",
        validate=ordered("frame_start", "frame_end"),
    )
)
