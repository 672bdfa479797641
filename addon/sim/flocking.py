"""Flocking, the chapter's boids: separation, alignment and cohesion over the neighbours within a distance.

For each boid, over the other boids closer than the neighbour distance (the count starts at 1, for itself):
separation += offset × (1 / max(dist, 1e-6) - 1 / neighbour distance), alignment += their direction, cohesion
(starting at the flock position) += their position; then alignment and cohesion are averaged over the count,
cohesion = normalize(cohesion - position), and direction = lerp(alignment + separation + cohesion,
normalize(direction), 0.94); position += direction × speed × dt, the speed varying per boid by up to
± Speed Variation around Boid Speed (a smooth per-boid noise in time).

``step_reference`` is the chapter's O(N²) loop in numpy (chunked); ``step_numpy`` (numpy) and
``compiled.step_flock`` (numba) find neighbours in a uniform grid of cells one neighbour distance wide (only
the 27 cells around a boid can hold a neighbour) and give the same result. Every boid reads the others' state
of the step before, as the compute shader's threads do.
"""

from __future__ import annotations

from dataclasses import dataclass

BLEND = 0.94  # the share of the current direction kept each step
MIN_DIST = 1e-6
# The sample project's flock (docs/reference-values.md, flock.*): boid speed, speed variation, neighbour
# distance, spawn radius.
SPEED, VARIATION, NEIGHBOUR_DISTANCE, SPAWN_RADIUS = 6.0, 0.8, 2.0, 10.0


@dataclass
class Flock:
    """Boid arrays (float32, length count) and the flock's settings."""

    px: object
    py: object
    pz: object
    dx: object
    dy: object
    dz: object
    offset: object  # each boid's noise offset (Unity: noise_offset)
    speed: float = SPEED
    variation: float = VARIATION
    neighbour_distance: float = NEIGHBOUR_DISTANCE
    centre: tuple = (0.0, 0.0, 0.0)  # the flock position
    time: float = 0.0

    @property
    def count(self) -> int:
        return len(self.px)

    def arrays(self):
        return self.px, self.py, self.pz, self.dx, self.dy, self.dz

    def copy(self) -> "Flock":
        return Flock(*(a.copy() for a in (*self.arrays(), self.offset)), self.speed, self.variation,
                     self.neighbour_distance, self.centre, self.time)


def initial(count: int, seed: int = 0, spawn_radius: float = SPAWN_RADIUS, **settings) -> Flock:
    """Boids inside a sphere of ``spawn_radius`` around the flock position, heading in random directions."""
    import numpy as np

    rng = np.random.default_rng(seed)
    unit = rng.normal(size=(3, count))
    unit /= np.maximum(np.linalg.norm(unit, axis=0), 1e-12)
    radius = spawn_radius * rng.random(count) ** (1.0 / 3.0)
    centre = settings.get("centre", (0.0, 0.0, 0.0))
    px, py, pz = (unit * radius + np.array(centre)[:, None]).astype(np.float32)
    heading = rng.normal(size=(3, count))
    heading /= np.maximum(np.linalg.norm(heading, axis=0), 1e-12)
    dx, dy, dz = heading.astype(np.float32)
    offset = (rng.random(count) * 1000.0).astype(np.float32)
    return Flock(px, py, pz, dx, dy, dz, offset, **settings)


def speeds(flock: Flock):
    """Each boid's speed now: Boid Speed × (1 + Speed Variation × n), n in [-1, 1] a smooth noise of its offset
    and the time."""
    import numpy as np

    n = np.sin((np.float32(flock.time) * np.float32(0.1) + flock.offset) * np.float32(2 * np.pi))
    return (np.float32(flock.speed) * (np.float32(1.0) + np.float32(flock.variation) * n)).astype(np.float32)


def finish(flock: Flock, sx, sy, sz, ax, ay, az, cx, cy, cz, count, dt: float) -> Flock:
    """The step after the neighbour sums (shared by both paths): averages, the blend, the move."""
    import numpy as np

    inv = np.float32(1.0) / count.astype(np.float32)
    ax, ay, az = ax * inv, ay * inv, az * inv
    hx, hy, hz = cx * inv - flock.px, cy * inv - flock.py, cz * inv - flock.pz
    hl = np.sqrt(hx * hx + hy * hy + hz * hz)
    hinv = np.divide(np.float32(1.0), hl, out=np.zeros_like(hl), where=hl > 0)
    tx, ty, tz = ax + sx + hx * hinv, ay + sy + hy * hinv, az + sz + hz * hinv
    dl = np.sqrt(flock.dx * flock.dx + flock.dy * flock.dy + flock.dz * flock.dz)
    dinv = np.divide(np.float32(1.0), dl, out=np.zeros_like(dl), where=dl > 0)
    keep, take = np.float32(BLEND), np.float32(1.0 - BLEND)
    flock.dx = (take * tx + keep * flock.dx * dinv).astype(np.float32)
    flock.dy = (take * ty + keep * flock.dy * dinv).astype(np.float32)
    flock.dz = (take * tz + keep * flock.dz * dinv).astype(np.float32)
    move = speeds(flock) * np.float32(dt)
    flock.px = (flock.px + flock.dx * move).astype(np.float32)
    flock.py = (flock.py + flock.dy * move).astype(np.float32)
    flock.pz = (flock.pz + flock.dz * move).astype(np.float32)
    flock.time += dt
    return flock


def sums_reference(flock: Flock, chunk: int = 1024):
    """The neighbour sums by the chapter's loop over every other boid (numpy, O(N²) in chunks)."""
    import numpy as np

    n, nd = flock.count, np.float32(flock.neighbour_distance)
    out = [np.zeros(n, np.float32) for _ in range(9)]
    count = np.ones(n, np.int64)
    centre = np.asarray(flock.centre, np.float32)
    for c in range(3):
        out[6 + c][:] = centre[c]
    pos = np.stack([flock.px, flock.py, flock.pz], axis=1)
    dirs = np.stack([flock.dx, flock.dy, flock.dz], axis=1)
    for start in range(0, n, chunk):
        block = pos[start:start + chunk]
        offset = block[:, None, :] - pos[None, :, :]  # (chunk, n, 3): me - other
        dist = np.sqrt((offset * offset).sum(-1))
        near = dist < nd
        near[np.arange(len(block)), np.arange(start, start + len(block))] = False  # not myself
        weight = np.where(near, np.float32(1.0) / np.maximum(dist, np.float32(MIN_DIST)) - np.float32(1.0) / nd, 0)
        sep = (offset * weight[..., None].astype(np.float32)).sum(1)
        ali = near.astype(np.float32) @ dirs
        coh = near.astype(np.float32) @ pos
        rows = slice(start, start + len(block))
        for c in range(3):
            out[c][rows] = sep[:, c]
            out[3 + c][rows] = ali[:, c]
            out[6 + c][rows] += coh[:, c]
        count[rows] += near.sum(1)
    return (*out, count)


def sums_grid(flock: Flock):
    """The neighbour sums of ``sums_reference`` from a uniform grid in numpy (the fallback when numba is
    missing): boids sorted by cell key, and for each of the 27 cells around a boid, the candidates found with
    searchsorted, their pairs filtered by distance and summed with bincount."""
    import numpy as np

    n, nd = flock.count, np.float32(flock.neighbour_distance)
    px, py, pz, dx, dy, dz = flock.arrays()
    cell = np.floor(np.stack([px, py, pz]) / nd).astype(np.int64)
    cell -= cell.min(axis=1, keepdims=True) - 1  # one empty cell of margin: no key aliases another row
    dims = cell.max(axis=1) + 2
    key = (cell[0] * dims[1] + cell[1]) * dims[2] + cell[2]
    order = np.argsort(key, kind="stable")
    keys = key[order]
    idx = np.arange(n)
    sums = [np.zeros(n, np.float64) for _ in range(9)]
    count = np.ones(n, np.int64)
    inv_nd = np.float32(1.0) / nd
    for oi in (-1, 0, 1):
        for oj in (-1, 0, 1):
            for ok in (-1, 0, 1):
                target = key + (oi * dims[1] + oj) * dims[2] + ok
                lo, hi = np.searchsorted(keys, target, "left"), np.searchsorted(keys, target, "right")
                length = hi - lo
                total = int(length.sum())
                if total == 0:
                    continue
                i = np.repeat(idx, length)
                first = np.repeat(lo - np.cumsum(length) + length, length)
                j = order[first + np.arange(total)]
                ox, oy, oz = px[i] - px[j], py[i] - py[j], pz[i] - pz[j]
                dist = np.sqrt(ox * ox + oy * oy + oz * oz)
                keep = (dist < nd) & (i != j)
                i, j, ox, oy, oz, dist = i[keep], j[keep], ox[keep], oy[keep], oz[keep], dist[keep]
                w = np.float32(1.0) / np.maximum(dist, np.float32(MIN_DIST)) - inv_nd
                for k, values in enumerate((ox * w, oy * w, oz * w, dx[j], dy[j], dz[j], px[j], py[j], pz[j])):
                    sums[k] += np.bincount(i, weights=values, minlength=n)
                count += np.bincount(i, minlength=n)
    centre = np.asarray(flock.centre, np.float64)
    for c in range(3):
        sums[6 + c] += centre[c]
    return (*(s.astype(np.float32) for s in sums), count)


def step_numpy(flock: Flock, dt: float) -> Flock:
    """One step with the numpy grid (the fallback path)."""
    return finish(flock, *sums_grid(flock), dt)


def step_reference(flock: Flock, dt: float) -> Flock:
    """One step by the O(N²) loop: the reference the grid is measured against."""
    return finish(flock, *sums_reference(flock), dt)


def polarisation(flock: Flock) -> float:
    """|mean unit direction|: 0 for boids heading every way, 1 for a flock flying as one."""
    import numpy as np

    d = np.stack([flock.dx, flock.dy, flock.dz], axis=1).astype(np.float64)
    d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    return float(np.linalg.norm(d.mean(axis=0)))


def local_polarisation(flock: Flock) -> float:
    """Mean over boids of |mean unit direction of the boid and its neighbours|: how much each boid flies with
    those around it (1: in step). The whole flock orbiting its centre scores high here and low globally."""
    import numpy as np

    d = np.stack([flock.dx, flock.dy, flock.dz], axis=1).astype(np.float64)
    d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    pos = np.stack([flock.px, flock.py, flock.pz], axis=1).astype(np.float64)
    scores = []
    for start in range(0, flock.count, 512):
        block = pos[start:start + 512]
        near = ((block[:, None, :] - pos[None, :, :]) ** 2).sum(-1) < flock.neighbour_distance ** 2
        mean = (near[..., None] * d[None, :, :]).sum(1) / near.sum(1, keepdims=True)
        scores.append(np.linalg.norm(mean, axis=1))
    return float(np.concatenate(scores).mean())


# ------------------------------------------------------------------------------------ skinned flocking frames

def frame_count(fps: float, clip_seconds: float) -> int:
    """Poses baked from the flap clip: the power of two nearest to fps × clip length, halfway rounding up
    (24 frames: 32), at least 1."""
    import math

    frames = max(fps * clip_seconds, 1.0)
    low = 2 ** math.floor(math.log2(frames))
    return int(low * 2 if frames - low >= low * 2 - frames else low)  # a tie rounds up


def advance_frames(frame, speed, dt: float, frame_speed: float, frames: int):
    """Each boid's animation frame moved on by its speed × dt × Frame Speed, wrapped into [0, frames): faster
    boids flap faster. ``frame`` is updated in place (float32) and returned."""
    import numpy as np

    frame += np.asarray(speed, np.float32) * np.float32(dt * frame_speed)
    np.mod(frame, np.float32(frames), out=frame)
    return frame
