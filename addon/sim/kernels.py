"""The numba kernels, as module-level functions: numba caches a function by its code and closure, and a
kernel that closes over another compiled function gets a new cache key in every process (a recompile each
time: about 5 s for the flock here), while module-level ones load from the cache. Importing this module
imports numba; ``compiled`` imports it on the first simulation only.
"""

import numba
import numpy as np

from . import flocking, particles

RADIUS, RESPAWN_LIFE, GOLDEN = np.float32(particles.RESPAWN_RADIUS), np.float32(particles.RESPAWN_LIFE), \
    particles.GOLDEN
SCALE = np.float32(1.0 / 4294967296.0)
HALF, ONE, ZERO, TINY = np.float32(0.5), np.float32(1.0), np.float32(0.0), np.float32(1e-20)
MIN_DIST = np.float32(flocking.MIN_DIST)


@numba.njit(cache=True, nogil=True)
def rand(state):
    state = (state ^ (state << 13)) & 0xFFFFFFFF
    state = state ^ (state >> 17)
    return (state ^ (state << 5)) & 0xFFFFFFFF


@numba.njit(cache=True, nogil=True, parallel=True)
def particle_step(x, y, z, vx, vy, vz, life, tx, ty, dt, salt):
    # Each particle's step reads and writes only its own values, and its respawn's random numbers come from its
    # index and the step's salt, not from a sequence: the threads' split changes no bit (docs/simulations.md).
    for i in numba.prange(x.shape[0]):
        life[i] -= dt
        dx, dy, dz = tx - x[i], ty - y[i], -z[i]
        length = np.float32(np.sqrt(dx * dx + dy * dy + dz * dz))
        inv = ONE / length if length > ZERO else ZERO
        vx[i] += dx * inv
        vy[i] += dy * inv
        vz[i] += dz * inv
        x[i] += vx[i] * dt
        y[i] += vy[i] * dt
        z[i] += vz[i] * dt
        if life[i] < ZERO:
            state = np.uint64(i) ^ salt
            if state == 0:
                state = np.uint64(GOLDEN)
            state = rand(state)
            f0 = np.float32(state) * SCALE - HALF
            state = rand(state)
            f1 = np.float32(state) * SCALE - HALF
            state = rand(state)
            norm = np.float32(np.sqrt(f0 * f0 + f1 * f1))
            r = RADIUS * np.float32(state) * SCALE / max(norm, TINY)  # the numpy path's order
            x[i], y[i], z[i] = tx + f0 * r, ty + f1 * r, ZERO
            vx[i] = vy[i] = vz[i] = ZERO
            life[i] = RESPAWN_LIFE


@numba.njit(cache=True, nogil=True)
def bucket_of(i, j, k, mask):
    return ((i * 73856093) ^ (j * 19349663) ^ (k * 83492791)) & mask


@numba.njit(cache=True, nogil=True)
def sort_by(home, slots):
    """Counting sort of the boids by slot (hash bucket or cell): each slot's first index, and the order."""
    start = np.zeros(slots + 1, np.int64)
    for b in range(home.shape[0]):
        start[home[b] + 1] += 1
    for b in range(slots):
        start[b + 1] += start[b]
    fill = start[:-1].copy()
    order = np.empty(home.shape[0], np.int64)
    for b in range(home.shape[0]):
        order[fill[home[b]]] = b
        fill[home[b]] += 1
    return start, order


# The neighbour loop stays written out in both kernels below: a shared helper measured 12 % slower at
# 100,000 boids (98 against 88 ms per step).
@numba.njit(cache=True, nogil=True, parallel=True)
def hashed_sums(px, py, pz, dx, dy, dz, nd, cx0, cy0, cz0):
    n = px.shape[0]
    size = 1
    while size < 2 * n:
        size *= 2
    mask = size - 1
    ci = np.empty(n, np.int64)
    cj = np.empty(n, np.int64)
    ck = np.empty(n, np.int64)
    home = np.empty(n, np.int64)
    for b in range(n):
        ci[b], cj[b], ck[b] = int(np.floor(px[b] / nd)), int(np.floor(py[b] / nd)), int(np.floor(pz[b] / nd))
        home[b] = bucket_of(ci[b], cj[b], ck[b], mask)
    start, order = sort_by(home, size)
    # The boids in bucket order: a bucket's boids sit side by side in memory.
    sx_, sy_, sz_ = px[order], py[order], pz[order]
    sdx, sdy, sdz = dx[order], dy[order], dz[order]
    out = np.zeros((9, n), np.float32)
    count = np.ones(n, np.int64)
    inv_nd = np.float32(1.0) / nd
    nd2 = nd * nd
    for q in numba.prange(n):
        i = order[q]
        xi, yi, zi = sx_[q], sy_[q], sz_[q]
        seen = np.empty(27, np.int64)
        nseen = 0
        sx = sy = sz = ax = ay = az = np.float32(0.0)
        hx, hy, hz = cx0, cy0, cz0
        c = 1
        for oi in range(-1, 2):
            for oj in range(-1, 2):
                for ok in range(-1, 2):
                    b = bucket_of(ci[i] + oi, cj[i] + oj, ck[i] + ok, mask)
                    repeat = False
                    for t in range(nseen):
                        if seen[t] == b:
                            repeat = True
                    if repeat:
                        continue
                    seen[nseen] = b
                    nseen += 1
                    for r in range(start[b], start[b + 1]):
                        ox, oy, oz = xi - sx_[r], yi - sy_[r], zi - sz_[r]
                        d2 = ox * ox + oy * oy + oz * oz
                        if d2 < nd2 and r != q:
                            dist = np.float32(np.sqrt(d2))
                            if dist < nd:
                                w = np.float32(1.0) / max(dist, MIN_DIST) - inv_nd
                                sx += ox * w
                                sy += oy * w
                                sz += oz * w
                                ax += sdx[r]
                                ay += sdy[r]
                                az += sdz[r]
                                hx += sx_[r]
                                hy += sy_[r]
                                hz += sz_[r]
                                c += 1
        out[0, i], out[1, i], out[2, i] = sx, sy, sz
        out[3, i], out[4, i], out[5, i] = ax, ay, az
        out[6, i], out[7, i], out[8, i] = hx, hy, hz
        count[i] = c
    return out, count


@numba.njit(cache=True, nogil=True, parallel=True)
def dense_sums(px, py, pz, dx, dy, dz, nd, cx0, cy0, cz0, sub):
    """The same sums from a dense grid over the flock's bounds with cells nd / sub wide (no hashing)."""
    n = px.shape[0]
    cs = nd / sub
    lo_x, lo_y, lo_z = px.min(), py.min(), pz.min()
    ci = np.empty(n, np.int64)
    cj = np.empty(n, np.int64)
    ck = np.empty(n, np.int64)
    for b in range(n):
        ci[b] = int((px[b] - lo_x) / cs) + sub
        cj[b] = int((py[b] - lo_y) / cs) + sub
        ck[b] = int((pz[b] - lo_z) / cs) + sub
    nx, ny, nz = ci.max() + sub + 1, cj.max() + sub + 1, ck.max() + sub + 1
    cells = nx * ny * nz
    home = (ci * ny + cj) * nz + ck
    start, order = sort_by(home, cells)
    sx_, sy_, sz_ = px[order], py[order], pz[order]
    sdx, sdy, sdz = dx[order], dy[order], dz[order]
    out = np.zeros((9, n), np.float32)
    count = np.ones(n, np.int64)
    inv_nd = np.float32(1.0) / nd
    nd2 = nd * nd
    for q in numba.prange(n):
        i = order[q]
        xi, yi, zi = sx_[q], sy_[q], sz_[q]
        sx = sy = sz = ax = ay = az = np.float32(0.0)
        hx, hy, hz = cx0, cy0, cz0
        c = 1
        for oi in range(-sub, sub + 1):
            for oj in range(-sub, sub + 1):
                row = ((ci[i] + oi) * ny + cj[i] + oj) * nz + ck[i]
                for r in range(start[row - sub], start[row + sub + 1]):  # the cells along z, one run
                    ox, oy, oz = xi - sx_[r], yi - sy_[r], zi - sz_[r]
                    d2 = ox * ox + oy * oy + oz * oz
                    if d2 < nd2 and r != q:
                        dist = np.float32(np.sqrt(d2))
                        if dist < nd:
                            w = np.float32(1.0) / max(dist, MIN_DIST) - inv_nd
                            sx += ox * w
                            sy += oy * w
                            sz += oz * w
                            ax += sdx[r]
                            ay += sdy[r]
                            az += sdz[r]
                            hx += sx_[r]
                            hy += sy_[r]
                            hz += sz_[r]
                            c += 1
        out[0, i], out[1, i], out[2, i] = sx, sy, sz
        out[3, i], out[4, i], out[5, i] = ax, ay, az
        out[6, i], out[7, i], out[8, i] = hx, hy, hz
        count[i] = c
    return out, count
