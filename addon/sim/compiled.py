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
