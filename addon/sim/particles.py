"""ParticleFun: particles pulled towards a target, respawning around it when their life runs out.

Each step, as the chapter's CSParticle kernel: life -= dt; velocity += normalize(target - position) (target at
z = 0); position += velocity × dt; a particle whose life fell below 0 respawns in a 0.8-radius disc around the
target at z = 0 with life 4 and no velocity, its offset drawn by Marsaglia's 32-bit xorshift.

The chapter seeds the xorshift with the particle's index alone, so particle 0 starts from state 0, which
xorshift never leaves: it respawns exactly on the target, where normalize(0) is NaN. Here the seed also mixes
in the step number (each respawn lands somewhere new) and a zero state is replaced, and normalize(0) is 0.
State is kept as separate float32 x, y, z arrays (faster than (N, 3) rows in numpy).
"""

from __future__ import annotations

from dataclasses import dataclass

RESPAWN_RADIUS = 0.8
RESPAWN_LIFE = 4.0
START_RADIUS = 5.0
START_LIFE = (1.0, 6.0)
GOLDEN = 0x9E3779B9  # mixes the step number into each respawn's seed


@dataclass
class State:
    """Particle arrays, each float32 of length count."""

    x: object
    y: object
    z: object
    vx: object
    vy: object
    vz: object
    life: object
    step: int = 0  # steps taken: part of the respawn seeds

    @property
    def count(self) -> int:
        return len(self.x)

    def copy(self) -> "State":
        return State(*(a.copy() for a in (self.x, self.y, self.z, self.vx, self.vy, self.vz, self.life)), self.step)


def initial(count: int, seed: int = 0) -> State:
    """Particles at rest, uniformly inside a sphere of START_RADIUS, lives uniform in START_LIFE."""
    import numpy as np

    rng = np.random.default_rng(seed)
    direction = rng.normal(size=(3, count))
    direction /= np.maximum(np.linalg.norm(direction, axis=0), 1e-12)
    radius = START_RADIUS * rng.random(count) ** (1.0 / 3.0)
    x, y, z = (direction * radius).astype(np.float32)
    zeros = np.zeros(count, np.float32)
    life = rng.uniform(*START_LIFE, count).astype(np.float32)
    return State(x, y, z, zeros.copy(), zeros.copy(), zeros.copy(), life)


def xorshift(state):
    """One step of Marsaglia's 32-bit xorshift on a uint32 array (in place), returning it."""
    state ^= state << 13
    state ^= state >> 17
    state ^= state << 5
    return state


def seeds(indices, step: int):
    """The xorshift states respawning particles start from: their index mixed with the step, never 0."""
    import numpy as np

    state = indices.astype(np.uint32) ^ np.uint32((step * GOLDEN) & 0xFFFFFFFF)
    state[state == 0] = np.uint32(GOLDEN)
    return state


def respawn_offsets(indices, step: int):
    """(dx, dy) float32 offsets in the RESPAWN_RADIUS disc, as the chapter draws them: a direction from two
    uniform numbers in [-0.5, 0.5), scaled by the radius and a third uniform number."""
    import numpy as np

    state = seeds(indices, step)
    scale = np.float32(1.0 / 4294967296.0)
    f0 = xorshift(state).astype(np.float32) * scale - np.float32(0.5)
    f1 = xorshift(state).astype(np.float32) * scale - np.float32(0.5)
    length = np.sqrt(f0 * f0 + f1 * f1)
    r = RESPAWN_RADIUS * xorshift(state).astype(np.float32) * scale / np.maximum(length, np.float32(1e-20))
    return (f0 * r).astype(np.float32), (f1 * r).astype(np.float32)


def step_numpy(s: State, target, dt: float) -> State:
    """One step in place (numpy); ``target`` is (x, y): the chapter's mouse position, z = 0."""
    import numpy as np

    tx, ty = np.float32(target[0]), np.float32(target[1])
    dt = np.float32(dt)
    s.life -= dt
    dx, dy, dz = tx - s.x, ty - s.y, -s.z
    length = np.sqrt(dx * dx + dy * dy + dz * dz)
    inv = np.divide(np.float32(1.0), length, out=np.zeros_like(length), where=length > 0)  # normalize(0) = 0
    s.vx += dx * inv
    s.vy += dy * inv
    s.vz += dz * inv
    s.x += s.vx * dt
    s.y += s.vy * dt
    s.z += s.vz * dt
    dead = np.flatnonzero(s.life < 0)
    if len(dead):
        ox, oy = respawn_offsets(dead, s.step)
        s.x[dead], s.y[dead], s.z[dead] = tx + ox, ty + oy, 0.0
        s.vx[dead] = s.vy[dead] = s.vz[dead] = 0.0
        s.life[dead] = RESPAWN_LIFE
    s.step += 1
    return s


def colors(life):
    """The chapter's colour: l = life × 0.25 → (1 - l + 0.1, l + 0.1, 1, l), (N, 4) float32."""
    import numpy as np

    lerp = np.asarray(life, np.float32) * np.float32(0.25)
    return np.stack([1.0 - lerp + 0.1, lerp + 0.1, np.ones_like(lerp), lerp], axis=-1).astype(np.float32)
