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
    from . import kernels

    return kernels.particle_step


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
    from . import kernels

    _KERNELS["flock_dense"] = kernels.dense_sums
    return kernels.hashed_sums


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
