"""The compiled (numba) path of the kernels, the same arithmetic as the numpy one, one particle per loop turn.

``available()`` says whether numba imports; the callers fall back to numpy otherwise. numba caches compiled
kernels where NUMBA_CACHE_DIR points (the add-on points it at its user folder before the first import).
"""

from __future__ import annotations

from . import particles

_KERNELS = {}


def available() -> bool:
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def _particle_kernel():
    if "particles" in _KERNELS:
        return _KERNELS["particles"]
    import numba
    import numpy as np

    radius, respawn_life, golden = np.float32(particles.RESPAWN_RADIUS), np.float32(particles.RESPAWN_LIFE), \
        particles.GOLDEN
    scale = np.float32(1.0 / 4294967296.0)
    half, one, zero, tiny = np.float32(0.5), np.float32(1.0), np.float32(0.0), np.float32(1e-20)

    @numba.njit(cache=True, nogil=True)
    def rand(state):
        state = (state ^ (state << 13)) & 0xFFFFFFFF
        state = state ^ (state >> 17)
        return (state ^ (state << 5)) & 0xFFFFFFFF

    @numba.njit(cache=True, nogil=True)
    def step(x, y, z, vx, vy, vz, life, tx, ty, dt, salt):
        for i in range(x.shape[0]):
            life[i] -= dt
            dx, dy, dz = tx - x[i], ty - y[i], -z[i]
            length = np.float32(np.sqrt(dx * dx + dy * dy + dz * dz))
            inv = one / length if length > zero else zero
            vx[i] += dx * inv
            vy[i] += dy * inv
            vz[i] += dz * inv
            x[i] += vx[i] * dt
            y[i] += vy[i] * dt
            z[i] += vz[i] * dt
            if life[i] < zero:
                state = np.uint64(i) ^ salt
                if state == 0:
                    state = np.uint64(golden)
                state = rand(state)
                f0 = np.float32(state) * scale - half
                state = rand(state)
                f1 = np.float32(state) * scale - half
                state = rand(state)
                norm = np.float32(np.sqrt(f0 * f0 + f1 * f1))
                r = radius * np.float32(state) * scale / max(norm, tiny)  # the numpy path's order
                x[i], y[i], z[i] = tx + f0 * r, ty + f1 * r, zero
                vx[i] = vy[i] = vz[i] = zero
                life[i] = respawn_life

    _KERNELS["particles"] = step
    return step


def step_particles(s: "particles.State", target, dt: float) -> "particles.State":
    """One ParticleFun step in place, compiled; the same result as ``particles.step_numpy``."""
    import numpy as np

    kernel = _particle_kernel()
    salt = np.uint64((s.step * particles.GOLDEN) & 0xFFFFFFFF)
    kernel(s.x, s.y, s.z, s.vx, s.vy, s.vz, s.life, np.float32(target[0]), np.float32(target[1]), np.float32(dt),
           salt)
    s.step += 1
    return s


def _flock_kernel():
    if "flock" in _KERNELS:
        return _KERNELS["flock"]
    import numba
    import numpy as np

    from . import flocking

    min_dist = np.float32(flocking.MIN_DIST)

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
    def sums(px, py, pz, dx, dy, dz, nd, cx0, cy0, cz0):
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
                                    w = np.float32(1.0) / max(dist, min_dist) - inv_nd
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
                                w = np.float32(1.0) / max(dist, min_dist) - inv_nd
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

    _KERNELS["flock"] = sums
    _KERNELS["flock_dense"] = dense_sums
    return sums


DENSE_SUB = 2  # dense grid cells are the neighbour distance / this wide
DENSE_CELLS_PER_BOID = 16  # above this many cells per boid (a sparse, spread flock) the hashed grid is used


def flock_sums(flock):
    """The neighbour sums of ``flocking.sums_reference``: from a dense grid of cells half the neighbour distance
    wide over the flock's bounds (the runs of cells along z read as one), or, for a flock spread so thin the
    dense grid would be mostly empty, from the hashed grid of cells one neighbour distance wide."""
    import numpy as np

    centre = [np.float32(v) for v in flock.centre]
    nd = np.float32(flock.neighbour_distance)
    kernel = _flock_kernel()
    extent = [(float(a.max()) - float(a.min())) / (nd / DENSE_SUB) + 2 * DENSE_SUB + 1 for a in flock.arrays()[:3]]
    if extent[0] * extent[1] * extent[2] <= DENSE_CELLS_PER_BOID * max(flock.count, 64):
        out, count = _KERNELS["flock_dense"](*flock.arrays(), nd, *centre, DENSE_SUB)
    else:
        out, count = kernel(*flock.arrays(), nd, *centre)
    return (*out, count)


def step_flock(flock, dt: float):
    """One flocking step, compiled: the grid sums, then the shared finish."""
    from . import flocking

    return flocking.finish(flock, *flock_sums(flock), dt)
