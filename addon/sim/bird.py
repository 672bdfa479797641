"""The add-on's bird for the flocking recipes, and its wing-flap clip baked into poses, with no ``bpy`` import.

The bird faces +Y with +Z up, SIZE (1 m) across the wings: a diamond body, a tail, and two wings of an inner
and an outer segment. The flap (Unity: the FlapWings clip) raises and lowers each wing about the body's axis
by FLAP × sin(2π phase), its tip by half as much again. ``poses(count)`` samples the clip at
``count`` evenly spaced phases, every pose's vertices one after another, as the sample's
GenerateVertexAnimationBuffer does with Animator.Play and BakeMesh. ``clip_samples`` is the same rule for the
user's own bird (docs/simulations.md, "Your own bird"): the scene frames its animation is sampled at.
"""

from __future__ import annotations

import math

SIZE = 1.0  # wingspan, metres: the shapes below are drawn 0.62 across and scaled to it
FLAP = math.radians(40.0)  # the wings' swing each way
ROOT_X = 0.04  # where a wing meets the body (its hinge), each side

# (x, y, z) of the right half; the left wing mirrors it. Body: nose, tail, top, bottom, right, left.
BODY = [(0.0, 0.22, 0.0), (0.0, -0.16, 0.0), (0.0, 0.02, 0.045), (0.0, 0.02, -0.04), (ROOT_X, 0.02, 0.0),
        (-ROOT_X, 0.02, 0.0)]
TAIL = [(-0.07, -0.27, 0.0), (0.07, -0.27, 0.0)]
WING = [(ROOT_X, 0.07, 0.0), (ROOT_X, -0.06, 0.0), (0.17, 0.05, 0.0), (0.17, -0.08, 0.0), (0.31, -0.07, 0.0)]
BODY_FACES = [(0, 4, 2), (0, 2, 5), (0, 3, 4), (0, 5, 3), (1, 2, 4), (1, 5, 2), (1, 4, 3), (1, 3, 5)]
TAIL_FACES = [(1, 6, 7)]
WING_FACES = [(0, 1, 3, 2), (2, 3, 4)]  # inner quad, outer triangle, indices into WING


def _wings():
    right = list(WING)
    left = [(-x, y, z) for x, y, z in WING]
    return right, left


def rest():
    """(vertices, faces) of the bird at rest, wings level."""
    right, left = _wings()
    verts = [(x * _SCALE, y * _SCALE, z * _SCALE) for x, y, z in BODY + TAIL + right + left]
    base_r, base_l = len(BODY) + len(TAIL), len(BODY) + len(TAIL) + len(WING)
    faces = BODY_FACES + TAIL_FACES
    faces += [tuple(base_r + i for i in f) for f in WING_FACES]
    faces += [tuple(base_l + i for i in reversed(f)) for f in WING_FACES]
    return verts, faces


_SCALE = SIZE / 0.62


def pose(phase: float):
    """The bird's vertices at ``phase`` (0..1) of the flap clip, (V, 3) float32."""
    import numpy as np

    verts = np.array(rest()[0], np.float64)
    angle = FLAP * math.sin(2.0 * math.pi * phase)
    start = len(BODY) + len(TAIL)
    for side, first in ((1.0, start), (-1.0, start + len(WING))):
        for i in range(first, first + len(WING)):
            x, y, z = verts[i]
            reach = side * x - ROOT_X * _SCALE  # distance from the hinge along the wing
            if reach <= 0:
                continue
            turn = angle * (1.5 if i - first == 4 else 1.0)  # the tip swings further: the wing bends
            verts[i] = (side * (ROOT_X * _SCALE + reach * math.cos(turn)), y, reach * math.sin(turn))
    return verts.astype(np.float32)


def poses(count: int):
    """``count`` poses at phases 0, 1/count, ... of the clip, stacked: (count × V, 3) float32."""
    import numpy as np

    return np.concatenate([pose(k / count) for k in range(count)])


def clip_samples(start: float, end: float) -> list:
    """The scene frames a clip of frames ``start``..``end`` is sampled at for its poses, as the e-book's
    GenerateVertexAnimationBuffer samples FlapWings (Compute shaders > Skinned flocking): numOfFrames =
    ClosestPowerOfTwo((int)(frameRate × length)) poses, frameRate × length being the clip's frames here
    (``flocking.frame_count``), one every length / numOfFrames from the clip's start (its sampleTime += perFrameTime),
    so the clip's end, a loop's start again, is not sampled. Empty for a clip shorter than a frame."""
    from . import flocking

    frames = end - start
    if not frames >= 1.0:  # NaN too
        return []
    count = flocking.frame_count(1.0, float(int(frames + 1e-6)))  # (int): whole frames, a key's float error kept
    return [start + k * frames / count for k in range(count)]
